//! Forward dynamics with a guaranteed bound on `|q̈ − q̈_s|`, computed at the state.
//!
//! With `M q̈ = r` (exact) and `M_s q̈_s = r_s` (simplified), `d = q̈ − q̈_s` solves
//! `M_s d = (r − r_s) − (M − M_s) q̈`, so with `X = M_s⁻¹`:
//! `|d| ≤ |X| (b_H + b_F + b_M |q̈_s|) + |X| b_M |d|`, where `b_M`, `b_H`, `b_F` are the
//! module's bounds on `|M − M_s|`, `|H − H_s|`, `|F_fr − F_fr,s|`. Writing `u` for the first
//! term and `G = |X| b_M`, whenever `‖G‖∞ < 1`: `‖d‖∞ ≤ ‖u‖∞ / (1 − ‖G‖∞)` and, row by row,
//! `|d_i| ≤ u_i + (Σ_j G_ij) ‖d‖∞`. `X` comes from the same LDLᵀ factors as `q̈_s` (n more
//! triangular solves). Where `‖G‖∞ ≥ 1` the simplification's error in `M` is too large
//! against `M_s`'s smallest eigenvalues for this argument and the bound is infinite.
//!
//! A bound over the whole box from an interval lower bound on `λ_min(M)` (Weyl's inequality on
//! sub-boxes) was the alternative; for the KR500 the entries of `M` span four orders of
//! magnitude, so the perturbation of a sub-box outweighs the wrist's eigenvalue until the
//! sub-boxes are about 10⁻⁴ rad wide, far too many in five dimensions.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::forward::{ldlt_factor, ldlt_solve};
use super::ir::Float;

/// `forward_dynamics_with_bound(q, qd, tau) -> Option<([f64; n], [f64; n])>` of the top
/// level (f64, the module's own bound constants).
pub(super) fn forward_dynamics_with_bound_fn(dof: usize, friction: bool) -> TokenStream {
    let float = Float::F64;
    let n = super::literals::usize_lit(dof);
    let idx = |i: usize| proc_macro2::Literal::usize_unsuffixed(i);
    let zero = float.lit(0.0);
    let mut body = Vec::new();
    let r: Vec<TokenStream> = (0..dof)
        .map(|i| {
            let (k, ri) = (idx(i), format_ident!("r{}", i + 1));
            let fr = if friction { quote!(- fr[#k]) } else { quote!() };
            body.push(quote!(let #ri = tau[#k] - h[#k] #fr;));
            quote!(#ri)
        })
        .collect();
    body.extend(ldlt_factor(dof, float, &quote!(m), &quote!(), &zero));
    let qdd = ldlt_solve(dof, &r, "", &mut body);
    // X = M_s⁻¹ column by column: `xinv{c}_{i}` = X[i][c]
    let mut inverse = Vec::new();
    for c in 0..dof {
        let e: Vec<TokenStream> = (0..dof)
            .map(|i| if i == c { float.lit(1.0) } else { zero.clone() })
            .collect();
        inverse.push(ldlt_solve(dof, &e, &format!("inv{}_", c + 1), &mut body));
    }
    let a = |i: usize, c: usize| format_ident!("a{}_{}", i + 1, c + 1);
    for i in 0..dof {
        for (c, column) in inverse.iter().enumerate() {
            let (aic, x) = (a(i, c), &column[i]);
            body.push(quote!(let #aic = abs(#x);));
        }
    }
    // e_j: the bound on the right-hand side's error, j-th row
    for j in 0..dof {
        let (ej, jj) = (format_ident!("e{}", j + 1), idx(j));
        let fb = if friction {
            quote!(+ FRICTION_ERROR_BOUND[#jj])
        } else {
            quote!()
        };
        let mq = qdd.iter().enumerate().map(|(k, x)| {
            let kk = idx(k);
            quote!(+ MASS_MATRIX_ERROR_BOUND[#jj][#kk] * abs(#x))
        });
        body.push(quote!(let #ej = H_VECTOR_ERROR_BOUND[#jj] #fb #(#mq)*;));
    }
    for i in 0..dof {
        let (ui, gi) = (format_ident!("u{}", i + 1), format_ident!("g{}", i + 1));
        let u = (0..dof).map(|j| {
            let (aij, ej) = (a(i, j), format_ident!("e{}", j + 1));
            quote!(#aij * #ej)
        });
        let g = (0..dof).map(|k| {
            let (aik, kk) = (a(i, k), idx(k));
            let row = (0..dof).map(|j| {
                let jj = idx(j);
                quote!(MASS_MATRIX_ERROR_BOUND[#kk][#jj])
            });
            quote!(#aik * (#(#row)+*))
        });
        body.push(quote!(let #ui = #(#u)+*;));
        body.push(quote!(let #gi = #(#g)+*;));
    }
    let max_of = |prefix: &str| {
        let first = format_ident!("{prefix}1");
        let rest = (2..=dof).map(|i| {
            let x = format_ident!("{prefix}{i}");
            quote!(.max(#x))
        });
        quote!(#first #(#rest)*)
    };
    let (g_max, u_max) = (max_of("g"), max_of("u"));
    let bounds = (1..=dof).map(|i| {
        let (ui, gi) = (format_ident!("u{i}"), format_ident!("g{i}"));
        quote!(#ui + #gi * d_max)
    });
    let fr_call = if friction {
        quote!(let fr = friction(qd);)
    } else {
        quote!()
    };
    quote! {
        /// `forward_dynamics`, and a guaranteed bound on `|q̈_i − q̈_s,i|` (the exact model's
        /// acceleration under the same torques) for `(q, q̇)` in the box (`in_box_q_qd`),
        /// computed at the state from the bounds of `M`, `H` (and friction) and `M_s⁻¹`: see
        /// the crate's design notes. The bound is for exact arithmetic (the solve's own
        /// rounding, of order `cond(M)·1e-16` relative, comes on top), and infinite where
        /// the simplification's error in `M` is too large against `M_s` to prove one.
        /// `None` when a pivot is not positive, as `forward_dynamics`.
        pub fn forward_dynamics_with_bound(q: &[f64; #n], qd: &[f64; #n], tau: &[f64; #n]) -> Option<([f64; #n], [f64; #n])> {
            // `f64::abs` without std: clear the sign bit
            fn abs(x: f64) -> f64 {
                f64::from_bits(x.to_bits() & !(1u64 << 63))
            }
            let (m, h) = mass_matrix_and_h_vector(q, qd);
            #fr_call
            #(#body)*
            let qdd = [#(#qdd),*];
            let g_max = #g_max;
            if g_max.is_nan() || g_max >= 1.0 {
                return Some((qdd, [f64::INFINITY; #n]));
            }
            let d_max = (#u_max) / (1.0 - g_max);
            Some((qdd, [#(#bounds),*]))
        }
    }
}
