//! `mod lanes` (opt-in): the top level's recursive functions over `LANES` states at once,
//! for the callers that evaluate many states (horizons of a predictive controller,
//! identification, validation).
//!
//! Layout: structure of arrays. An input `q: &[[f64; LANES]; N]` holds joint `j` of state
//! `l` at `q[j][l]`, and so do the results (`M` at `m[i][j][l]`): each statement of a body
//! then reads and writes `LANES` neighbouring values, what vector registers hold.
//!
//! Each function is the scalar function's own body, statement for statement, with every
//! value a lane value `V` whose operations are the scalar ones lane by lane
//! (`lanes_support`): each lane computes the bits the scalar function computes (with the same
//! fused multiply-adds), and the bounds of the scalar functions hold unchanged. The slice
//! drivers (`torque_batch`, …) take one array per state and handle a tail shorter than
//! `LANES`.

use proc_macro2::{Group, Ident, TokenStream, TokenTree};
use quote::{format_ident, quote};

use super::assemble::Module;
use super::forms::Function;
use super::forward::acceleration_statements;
use super::ir::Float;
use super::lanes_support::support_items;
use super::literals::usize_lit;
use super::plan::ModulePlan;
use super::submodules::Shared;

/// The most lanes `--lanes` accepts (16 `f64` lanes are two AVX-512 registers).
pub const MAX_LANES: usize = 16;

/// `mod lanes` of `lanes` states at once, when the options ask for it.
pub(super) fn lanes_module(sh: &Shared, plan: &ModulePlan) -> Option<Module> {
    let lanes = sh.options.lanes?;
    let (dof, friction) = (sh.dof, sh.fr.is_modelled());
    let mut items = support_items(lanes);
    // each function with a graph (the recursive form): a harmonic one is left out
    let add = |items: &mut TokenStream, f: &Function, name: &str, public: bool| {
        if f.graph.is_none() {
            return false;
        }
        let (code, batch) = lane_function(&f.code, name, dof, public);
        items.extend(code);
        items.extend(batch);
        true
    };
    let chosen = &plan.chosen;
    add(&mut items, &chosen[0], "mass_matrix", true);
    add(&mut items, &chosen[1], "h_vector", true);
    if friction {
        if add(&mut items, &chosen[2], "rigid_body_torque", false) {
            items.extend(torque_with_friction(dof));
        }
    } else {
        add(&mut items, &chosen[2], "torque", true);
    }
    let fused = add(&mut items, &plan.fused, "mass_matrix_and_h_vector", true);
    if plan.gravity.recursive {
        add(&mut items, &plan.reduced.gravity, "gravity", true);
    }
    let derivatives = &plan.reduced.torque_derivatives;
    add(&mut items, derivatives, "torque_derivatives", true);
    if fused {
        items.extend(forward_dynamics(dof, friction));
    }
    Some(Module::f64(
        "lanes",
        "The top level's functions over `LANES` states at once, for many states (a horizon,\nidentification samples, validation). Structure of arrays: `q[j][l]` is joint `j` of state\n`l`, and so are the results (`m[i][j][l]`). Each lane is bit for bit the top-level\nfunction's result at that state (the same statements, lane by lane), so the top level's\nbounds hold. The `_batch` functions take one array per state, any number of them.",
        items,
    ))
}

/// The lane version of the scalar function item `code`, named `name`, and its slice driver.
fn lane_function(
    code: &TokenStream,
    name: &str,
    dof: usize,
    public: bool,
) -> (TokenStream, TokenStream) {
    let mut item: syn::ItemFn = match syn::parse2(renamed_kernel(code.clone())) {
        Ok(f) => f,
        // built by this crate as one function item
        Err(e) => unreachable!("a scalar function does not parse: {e}"),
    };
    let scalar_name = item.sig.ident.to_string();
    let args: Vec<Ident> = item
        .sig
        .inputs
        .iter()
        .filter_map(|a| match a {
            syn::FnArg::Typed(t) => match &*t.pat {
                syn::Pat::Ident(p) => Some(p.ident.clone()),
                _ => None,
            },
            syn::FnArg::Receiver(_) => None,
        })
        .collect();
    let shapes = match &item.sig.output {
        syn::ReturnType::Type(_, ty) => shapes_of(ty),
        syn::ReturnType::Default => Vec::new(),
    };
    let sig = &item.sig;
    item.sig = match syn::parse2(lane_types(quote!(#sig))) {
        Ok(s) => s,
        Err(e) => unreachable!("a lane signature does not parse: {e}"),
    };
    item.sig.ident = format_ident!("{name}");
    item.vis = if public {
        syn::parse_quote!(pub)
    } else {
        syn::Visibility::Inherited
    };
    item.attrs.retain(|a| !a.path().is_ident("doc"));
    let doc = format!(
        " `super::{scalar_name}` of `LANES` states at once (`[j][l]`: joint `j`, state `l`), each lane bit for bit the scalar result."
    );
    item.attrs.insert(0, syn::parse_quote!(#[doc = #doc]));
    // the results' types read as what they are: `[[[f64; LANES]; n]; n]` pairs
    item.attrs
        .push(syn::parse_quote!(#[allow(clippy::type_complexity)]));
    if let Some(syn::Stmt::Expr(tail, None)) = item.block.stmts.last_mut() {
        *tail = lane_leaves(tail);
    }
    let stmts = &item.block.stmts;
    let body = quote! {{
        #(let #args = &#args.map(V);)*
        let out = { #(#stmts)* };
        out.unlane()
    }};
    item.block = match syn::parse2(body) {
        Ok(b) => b,
        Err(e) => unreachable!("a lane body does not parse: {e}"),
    };
    let batch = batch_driver(name, dof, &args, &shapes, public);
    (quote!(#item), batch)
}

/// What a result is made of, for the slice drivers.
#[derive(Clone, Copy)]
enum Shape {
    Vector,
    Matrix,
}

/// `[f64; n]` → a vector, `[[f64; n]; n]` → a matrix, and a tuple of them.
fn shapes_of(ty: &syn::Type) -> Vec<Shape> {
    match ty {
        syn::Type::Tuple(t) => t.elems.iter().flat_map(shapes_of).collect(),
        syn::Type::Array(a) => match &*a.elem {
            syn::Type::Array(_) => vec![Shape::Matrix],
            _ => vec![Shape::Vector],
        },
        _ => Vec::new(),
    }
}

/// The scalar kernel's calls (`kernel::…`, and `mul_add`, which the bodies call by name) as
/// the lane kernel's (`lane::…`).
fn renamed_kernel(tokens: TokenStream) -> TokenStream {
    tokens
        .into_iter()
        .flat_map(|t| -> Vec<TokenTree> {
            match t {
                TokenTree::Ident(i) if i == "kernel" => {
                    vec![TokenTree::Ident(Ident::new("lane", i.span()))]
                }
                TokenTree::Ident(i) if i == "mul_add" => {
                    quote!(lane::mul_add).into_iter().collect()
                }
                TokenTree::Group(g) => {
                    let mut inner = Group::new(g.delimiter(), renamed_kernel(g.stream()));
                    inner.set_span(g.span());
                    vec![TokenTree::Group(inner)]
                }
                t => vec![t],
            }
        })
        .collect()
}

/// Every `f64` of a signature as `[f64; LANES]`.
fn lane_types(tokens: TokenStream) -> TokenStream {
    tokens
        .into_iter()
        .flat_map(|t| -> TokenStream {
            match t {
                TokenTree::Ident(i) if i == "f64" => quote!([f64; LANES]),
                TokenTree::Group(g) => {
                    let mut inner = Group::new(g.delimiter(), lane_types(g.stream()));
                    inner.set_span(g.span());
                    TokenTree::Group(inner).into()
                }
                t => t.into(),
            }
        })
        .collect()
}

/// The result expression with each entry a lane value (an entry the scalar code writes as a
/// constant is the same in every lane).
fn lane_leaves(e: &syn::Expr) -> syn::Expr {
    match e {
        syn::Expr::Array(a) => {
            let elems = a.elems.iter().map(lane_leaves);
            syn::parse_quote!([#(#elems),*])
        }
        syn::Expr::Tuple(t) => {
            let elems = t.elems.iter().map(lane_leaves);
            syn::parse_quote!((#(#elems),*))
        }
        // a statement's name (`tau3`, `m4_2`) is a lane value already, negated or not
        syn::Expr::Unary(u) if matches!(u.op, syn::UnOp::Neg(_)) && is_lane_value(&u.expr) => {
            syn::parse_quote!(#e)
        }
        e if is_lane_value(e) => syn::parse_quote!(#e),
        // a literal or a named constant (`ZZ6`): the same in every lane
        e => syn::parse_quote!(V::from(#e)),
    }
}

/// Whether `e` names a statement of the body (lower case), not a constant (upper case).
fn is_lane_value(e: &syn::Expr) -> bool {
    match e {
        syn::Expr::Path(p) => p
            .path
            .get_ident()
            .is_some_and(|i| i.to_string().starts_with(|c: char| c.is_ascii_lowercase())),
        syn::Expr::Paren(p) => is_lane_value(&p.expr),
        _ => false,
    }
}

/// `name_batch`: the lane function over slices of states, `LANES` at a time, the last group
/// padded; returns how many states it wrote (the shortest slice's length).
fn batch_driver(
    name: &str,
    dof: usize,
    args: &[Ident],
    shapes: &[Shape],
    public: bool,
) -> TokenStream {
    if !public {
        return quote!();
    }
    let n = usize_lit(dof);
    let f = format_ident!("{name}");
    let batch = format_ident!("{name}_batch");
    let outs: Vec<Ident> = (0..shapes.len())
        .map(|k| {
            if shapes.len() == 1 {
                format_ident!("out")
            } else {
                format_ident!("out{}", k + 1)
            }
        })
        .collect();
    let out_types = shapes.iter().map(|s| match s {
        Shape::Vector => quote!(&mut [[f64; #n]]),
        Shape::Matrix => quote!(&mut [[[f64; #n]; #n]]),
    });
    let chunk = |x: &Ident, mutable: bool| {
        if mutable {
            quote!(#x.chunks_mut(LANES))
        } else {
            quote!(#x.chunks(LANES))
        }
    };
    let mut iter = chunk(&outs[0], true);
    let mut pattern = {
        let o = &outs[0];
        quote!(#o)
    };
    for o in outs.iter().skip(1) {
        let c = chunk(o, true);
        iter = quote!(#iter.zip(#c));
        pattern = quote!((#pattern, #o));
    }
    for a in args {
        let c = chunk(a, false);
        iter = quote!(#iter.zip(#c));
        pattern = quote!((#pattern, #a));
    }
    let results: Vec<Ident> = (0..shapes.len()).map(|k| format_ident!("r{k}")).collect();
    let bind = if results.len() == 1 {
        quote!(#(#results)*)
    } else {
        quote!((#(#results),*))
    };
    let scatters = shapes
        .iter()
        .zip(&results)
        .zip(&outs)
        .map(|((s, r), o)| match s {
            Shape::Vector => quote!(scatter_vector(&#r, #o, count);),
            Shape::Matrix => quote!(scatter_matrix(&#r, #o, count);),
        });
    let lens = outs.iter().chain(args).map(|x| quote!(#x.len()));
    let doc = format!(
        " `{name}` of every state of the slices (element `k` of each is state `k`), `LANES` at a time, into `{}`; returns how many states were written: the shortest slice's length.",
        outs.iter().map(|o| o.to_string()).collect::<Vec<_>>().join("`, `")
    );
    quote! {
        #[doc = #doc]
        pub fn #batch(#(#args: &[[f64; #n]],)* #(#outs: #out_types),*) -> usize {
            let mut written = 0;
            for #pattern in #iter {
                // where the slices' lengths differ, so do the last groups' lengths
                let count = [#(#lens),*].into_iter().min().unwrap_or(0);
                let #bind = #f(#(&gather(#args)),*);
                #(#scatters)*
                written += count;
            }
            written
        }
    }
}

/// `torque` with friction: the lanes' rigid-body torque plus the scalar `friction` of each
/// state, added as the scalar `torque` adds them.
fn torque_with_friction(dof: usize) -> TokenStream {
    let n = usize_lit(dof);
    quote! {
        /// `super::torque` of `LANES` states at once (`[j][l]`: joint `j`, state `l`), each
        /// lane bit for bit the scalar result.
        #[inline]
        pub fn torque(
            q: &[[f64; LANES]; #n],
            qd: &[[f64; LANES]; #n],
            qdd: &[[f64; LANES]; #n],
        ) -> [[f64; LANES]; #n] {
            let mut t = rigid_body_torque(q, qd, qdd);
            let mut each = [[0.0; #n]; LANES];
            scatter_vector(qd, &mut each, LANES);
            let fr = gather(&each.map(|qd| super::friction(&qd)));
            for (t, fr) in t.iter_mut().zip(fr) {
                for (t, fr) in t.iter_mut().zip(fr) {
                    *t += fr;
                }
            }
            t
        }
    }
}

/// `forward_dynamics`: `M` and `H` over the lanes, then each state's factorisation and
/// solves, the scalar function's statements (a state's pivot can fail alone).
fn forward_dynamics(dof: usize, friction: bool) -> TokenStream {
    let n = usize_lit(dof);
    let (body, xs) = acceleration_statements(dof, Float::F64, friction);
    let (fr_arg, fr_each, fr_call) = if friction {
        (
            quote!(, fr: &[f64; #n]),
            quote!(let mut qd_each = [[0.0; #n]; LANES]; scatter_vector(qd, &mut qd_each, LANES);),
            quote!(, &super::friction(qd)),
        )
    } else {
        (quote!(), quote!(), quote!())
    };
    let (fr_zip, fr_pat) = if friction {
        (quote!(.zip(&qd_each)), quote!((((o, m), h), tau), qd))
    } else {
        (quote!(), quote!((((o, m), h), tau)))
    };
    quote! {
        /// `super::forward_dynamics` of `LANES` states at once: `M` and `H` over the lanes,
        /// then each state's LDLᵀ solve; `None` for a state whose pivot is not positive.
        pub fn forward_dynamics(
            q: &[[f64; LANES]; #n],
            qd: &[[f64; LANES]; #n],
            tau: &[[f64; LANES]; #n],
        ) -> [Option<[f64; #n]>; LANES] {
            let (m, h) = mass_matrix_and_h_vector(q, qd);
            let mut m_each = [[[0.0; #n]; #n]; LANES];
            let mut h_each = [[0.0; #n]; LANES];
            let mut tau_each = [[0.0; #n]; LANES];
            scatter_matrix(&m, &mut m_each, LANES);
            scatter_vector(&h, &mut h_each, LANES);
            scatter_vector(tau, &mut tau_each, LANES);
            #fr_each
            let mut out = [None; LANES];
            for #fr_pat in out.iter_mut().zip(&m_each).zip(&h_each).zip(&tau_each) #fr_zip {
                *o = solve(m, h, tau #fr_call);
            }
            out
        }

        /// `forward_dynamics` of every state of the slices, `LANES` at a time; returns how many
        /// states were written: the shortest slice's length.
        pub fn forward_dynamics_batch(
            q: &[[f64; #n]],
            qd: &[[f64; #n]],
            tau: &[[f64; #n]],
            out: &mut [Option<[f64; #n]>],
        ) -> usize {
            let mut written = 0;
            for (((out, q), qd), tau) in out
                .chunks_mut(LANES)
                .zip(q.chunks(LANES))
                .zip(qd.chunks(LANES))
                .zip(tau.chunks(LANES))
            {
                let count = [out.len(), q.len(), qd.len(), tau.len()]
                    .into_iter()
                    .min()
                    .unwrap_or(0);
                let r = forward_dynamics(&gather(q), &gather(qd), &gather(tau));
                for (o, r) in out.iter_mut().zip(r).take(count) {
                    *o = r;
                }
                written += count;
            }
            written
        }

        /// The scalar `forward_dynamics` after `M` and `H`: the right-hand side, the LDLᵀ
        /// factorisation and the two solves, statement for statement.
        #[inline]
        fn solve(m: &[[f64; #n]; #n], h: &[f64; #n], tau: &[f64; #n] #fr_arg) -> Option<[f64; #n]> {
            #(#body)*
            Some([#(#xs),*])
        }
    }
}
