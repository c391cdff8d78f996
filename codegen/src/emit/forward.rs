//! Forward dynamics `q̈ = M⁻¹ (Γ − H − F_fr)` as straight-line code: the module's own `M`
//! and `H`, an unrolled LDLᵀ factorisation of `M` and the two triangular solves. No loop,
//! no index computed at run time, no panic: a pivot that is not positive (a matrix that is
//! not numerically positive definite, or NaN in the input) returns `None`.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::ir::Float;

/// `forward_dynamics(q, qd, tau [, p]) -> Option<[f; n]>` calling the module's
/// `mass_matrix_and_h_vector` (and `friction` when the robot has it).
pub fn forward_dynamics_fn(
    dof: usize,
    float: Float,
    runtime: bool,
    friction: bool,
    doc: &str,
) -> TokenStream {
    let f = float.ty();
    let n = super::literals::usize_lit(dof);
    let (pa, pc) = if runtime {
        (quote!(, p: &Params), quote!(, p))
    } else {
        (quote!(), quote!())
    };
    let (body, xs) = acceleration_statements(dof, float, friction);
    let fr_call = if friction {
        quote!(let fr = friction(qd #pc);)
    } else {
        quote!()
    };
    let doc = format!(" {doc}");
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn forward_dynamics(q: &[#f; #n], qd: &[#f; #n], tau: &[#f; #n] #pa) -> Option<[#f; #n]> {
            let (m, h) = mass_matrix_and_h_vector(q, qd #pc);
            #fr_call
            #(#body)*
            Some([#(#xs),*])
        }
    }
}

/// The statements from `m`, `h` (and `fr`) to `q̈`: the right-hand side `r = Γ − H (− F_fr)`,
/// the factorisation `M = L D Lᵀ` and the two triangular solves; returns them and the names
/// of `q̈`'s entries. A pivot that is not positive returns `None` from the enclosing function.
pub(super) fn acceleration_statements(
    dof: usize,
    float: Float,
    friction: bool,
) -> (Vec<TokenStream>, Vec<Ident>) {
    let zero = float.lit(0.0);
    let idx = |i: usize| proc_macro2::Literal::usize_unsuffixed(i);
    let mut body = Vec::new();
    for i in 0..dof {
        let r = format_ident!("r{}", i + 1);
        let k = idx(i);
        let fr = if friction { quote!(- fr[#k]) } else { quote!() };
        body.push(quote!(let #r = tau[#k] - h[#k] #fr;));
    }
    body.extend(ldlt_factor(dof, float, &quote!(m), &quote!(), &zero));
    // L y = r, then Lᵀ x = D⁻¹ y
    let r: Vec<TokenStream> = (1..=dof)
        .map(|i| {
            let r = format_ident!("r{i}");
            quote!(#r)
        })
        .collect();
    let xs = ldlt_solve(dof, &r, "", &mut body);
    (body, xs)
}

/// The unrolled factorisation `a + shift·1 = L D Lᵀ` of the symmetric `dim × dim` matrix
/// named `a` (read from its lower triangle), column by column, as statements binding
/// `d{j}`, `inv_d{j}`, `u{i}_{j}` and `l{i}_{j}` (1-based); a pivot not above `min_pivot` (NaN
/// included) returns `None` from the enclosing function. `shift` is `+ x` or empty.
///
/// Each column is first formed undivided, `u_ij = a_ij − Σ_k u_ik l_jk` (`= l_ij d_j`), and
/// then scaled by `1/d_j`: one product per term of the sums instead of the two of
/// `l_ik l_jk d_k`, and the first column's `u` is `a` itself.
pub(super) fn ldlt_factor(
    dim: usize,
    float: Float,
    a: &TokenStream,
    shift: &TokenStream,
    min_pivot: &TokenStream,
) -> Vec<TokenStream> {
    let one = float.lit(1.0);
    let idx = |i: usize| proc_macro2::Literal::usize_unsuffixed(i);
    let l = |i: usize, j: usize| format_ident!("l{}_{}", i + 1, j + 1);
    let d = |j: usize| format_ident!("d{}", j + 1);
    let inv = |j: usize| format_ident!("inv_d{}", j + 1);
    // the undivided entry u_ik: column 0 is the matrix's own
    let u = |i: usize, k: usize| -> TokenStream {
        if k == 0 {
            let ii = idx(i);
            quote!(#a[#ii][0])
        } else {
            let name = format_ident!("u{}_{}", i + 1, k + 1);
            quote!(#name)
        }
    };
    let mut body = Vec::new();
    for j in 0..dim {
        let (dj, ij, jj) = (d(j), inv(j), idx(j));
        let sub = (0..j).map(|k| {
            let (ujk, ljk) = (u(j, k), l(j, k));
            quote!(- #ujk * #ljk)
        });
        body.push(quote! {
            let #dj = #a[#jj][#jj] #shift #(#sub)*;
            // a NaN pivot fails too
            if #dj.is_nan() || #dj <= #min_pivot {
                return None;
            }
            let #ij = #one / #dj;
        });
        for i in j + 1..dim {
            let (lij, ii) = (l(i, j), idx(i));
            if j == 0 {
                body.push(quote!(let #lij = #a[#ii][0] * #ij;));
                continue;
            }
            let sub = (0..j).map(|k| {
                let (uik, ljk) = (u(i, k), l(j, k));
                quote!(- #uik * #ljk)
            });
            let uij = u(i, j);
            body.push(quote! {
                let #uij = #a[#ii][#jj] #(#sub)*;
                let #lij = #uij * #ij;
            });
        }
    }
    body
}

/// The two triangular solves `L y = rhs`, `Lᵀ x = D⁻¹ y` after [`ldlt_factor`], appended to
/// `body` as statements binding `y{tag}{i}` and `x{tag}{i}` (1-based); returns the `x`.
pub(super) fn ldlt_solve(
    dim: usize,
    rhs: &[TokenStream],
    tag: &str,
    body: &mut Vec<TokenStream>,
) -> Vec<Ident> {
    let l = |i: usize, j: usize| format_ident!("l{}_{}", i + 1, j + 1);
    let inv = |j: usize| format_ident!("inv_d{}", j + 1);
    let y = |i: usize| format_ident!("y{}{}", tag, i + 1);
    let x = |i: usize| format_ident!("x{}{}", tag, i + 1);
    for (i, r) in rhs.iter().enumerate().take(dim) {
        let yi = y(i);
        let sub = (0..i).map(|p| {
            let (lip, yp) = (l(i, p), y(p));
            quote!(- #lip * #yp)
        });
        body.push(quote!(let #yi = #r #(#sub)*;));
    }
    for i in (0..dim).rev() {
        let (xi, yi, ii) = (x(i), y(i), inv(i));
        let sub = (i + 1..dim).map(|p| {
            let (lpi, xp) = (l(p, i), x(p));
            quote!(- #lpi * #xp)
        });
        body.push(quote!(let #xi = #yi * #ii #(#sub)*;));
    }
    (0..dim).map(x).collect()
}
