//! The recursive form with the parameters read at run time (`with_params`): composite rigid
//! bodies and Newton–Euler as in `recursive`, every base parameter an input read from
//! `p: &Params` instead of a constant baked in. Nothing is removed, so these functions are the
//! exact model for any parameter values (identified, or adapted on line), not only for the
//! file's; the price is the products of parameters and lengths that baking in would have
//! folded.

use proc_macro2::TokenStream;
use quote::quote;

use super::forms::parameter_names;
use super::graph::Graph;
use super::ir::{ident, Float, Ops};
use super::literals::usize_lit;
use super::lower;
use super::recursive::Recursive;
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};

/// The name of the input (and of the local variable) that holds base parameter `name`:
/// `p_xx2r`, as the harmonic variant names it.
pub(super) fn input_name(name: &str) -> String {
    format!("p_{}", name.to_lowercase())
}

/// One function of the variant and its operations.
pub(super) struct RuntimeFn {
    pub(super) code: TokenStream,
    pub(super) ops: Ops,
}

/// `mass_matrix`, `h_vector`, `torque` (rigid body: friction is added by the caller) and
/// `mass_matrix_and_h_vector`, each taking `p: &Params` last.
pub(super) struct RuntimeFns {
    pub(super) mass_matrix: RuntimeFn,
    pub(super) h_vector: RuntimeFn,
    pub(super) torque: RuntimeFn,
    pub(super) mass_matrix_and_h_vector: RuntimeFn,
}

/// What the recursion of `base` reads at run time: every base parameter, by standard id.
fn inputs(base: &BaseModel) -> Vec<Option<String>> {
    let mut inputs = vec![None; base.values.len()];
    for p in &base.params {
        inputs[usize::from(p.id)] = Some(input_name(&p.name));
    }
    inputs
}

/// `let Params { xx2r: p_xx2r, .. } = *p;` for the parameters the body reads.
fn read_params(base: &BaseModel, used: &std::collections::BTreeSet<String>) -> TokenStream {
    let fields = base.params.iter().filter_map(|p| {
        let local = input_name(&p.name);
        used.contains(&local).then(|| {
            let (field, local) = (ident(&p.name.to_lowercase()), ident(&local));
            quote!(#field: #local)
        })
    });
    quote!(let Params { #(#fields,)* .. } = *p;)
}

/// The four functions (docs in the order `M`, `H`, `Γ`, fused).
pub(super) fn runtime_fns(
    robot: &Robot,
    base: &BaseModel,
    fma: bool,
    state_box: &StateBox,
    docs: [&str; 4],
) -> RuntimeFns {
    let dof = robot.dof();
    let recursive = Recursive::with_runtime_parameters(robot, parameter_names(base), inputs(base));
    let n = usize_lit(dof);
    let m_rows = |outs: &[TokenStream]| lower::mass_matrix_rows(outs, dof);
    let function = |name: &str,
                    build: &dyn Fn(&mut Graph) -> (Vec<crate::emit::graph::Id>, usize),
                    args: &[&str],
                    ret: TokenStream,
                    result: &dyn Fn(&[TokenStream], usize) -> TokenStream,
                    doc: &str| {
        let mut g = Graph::default();
        let (outputs, split) = build(&mut g);
        let read = |used: &std::collections::BTreeSet<String>| read_params(base, used);
        let l = lower::lower_reading(&g, &outputs, args, Float::F64, fma, state_box, &read);
        let (sig, destructure, stmts) = (&l.sig, &l.destructure, &l.stmts);
        let body = result(&l.outs, split);
        let (name, doc) = (ident(name), format!(" {doc}"));
        RuntimeFn {
            code: quote! {
                #[doc = #doc]
                #[inline]
                pub fn #name(#sig, p: &Params) -> #ret {
                    #destructure
                    #stmts
                    #body
                }
            },
            ops: l.ops,
        }
    };
    let vector = |outs: &[TokenStream], _: usize| quote!([#(#outs),*]);
    let matrix = |outs: &[TokenStream], _: usize| {
        let rows = m_rows(outs);
        quote!([#(#rows),*])
    };
    let both = |outs: &[TokenStream], split: usize| {
        let rows = m_rows(&outs[..split]);
        let h = &outs[split..];
        quote!(([#(#rows),*], [#(#h),*]))
    };
    RuntimeFns {
        mass_matrix: function(
            "mass_matrix",
            &|g| (recursive.crba(g), 0),
            &["q"],
            quote!([[f64; #n]; #n]),
            &matrix,
            docs[0],
        ),
        h_vector: function(
            "h_vector",
            &|g| (recursive.newton_euler(g, false), 0),
            &["q", "qd"],
            quote!([f64; #n]),
            &vector,
            docs[1],
        ),
        torque: function(
            "torque",
            &|g| (recursive.newton_euler(g, true), 0),
            &["q", "qd", "qdd"],
            quote!([f64; #n]),
            &vector,
            docs[2],
        ),
        // M and H in one body: the joints' sines, cosines and rotations are shared
        mass_matrix_and_h_vector: function(
            "mass_matrix_and_h_vector",
            &|g| {
                let mut out = recursive.crba(g);
                let split = out.len();
                out.extend(recursive.newton_euler(g, false));
                (out, split)
            },
            &["q", "qd"],
            quote!(([[f64; #n]; #n], [f64; #n])),
            &both,
            docs[3],
        ),
    }
}
