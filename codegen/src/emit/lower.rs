//! Lowering a recursive function's graph to a function body: the signature and argument
//! destructuring, the statements, the operation count and, in single precision, the
//! rounding bound of each output.

use std::collections::BTreeSet;
use std::sync::Arc;

use proc_macro2::TokenStream;
use quote::quote;

use super::forms::{Function, FunctionForm, GraphFn};
use super::graph::{Graph, Id};
use super::ir::{collect_vars, ident, Block, Expr, Float, Ops};
use crate::interval::Interval;
use crate::robot::StateBox;
use crate::triangle::packed_index;

/// The signature and, argument by argument, the `let [..] = *arg;` that names its elements.
fn args(
    names: &[&str],
    dof: usize,
    used: &BTreeSet<String>,
    float: Float,
) -> (TokenStream, Vec<TokenStream>) {
    let f = float.ty();
    let n = proc_macro2::Literal::usize_unsuffixed(dof);
    let mut sig = Vec::new();
    let mut destructures = Vec::new();
    for a in names {
        let arg = ident(a);
        sig.push(quote!(#arg: &[#f; #n]));
        let vars: Vec<String> = (1..=dof).map(|i| format!("{a}{i}")).collect();
        destructures.push(if vars.iter().any(|v| used.contains(v)) {
            let pats = vars.iter().map(|v| {
                if used.contains(v) {
                    let i = ident(v);
                    quote!(#i)
                } else {
                    quote!(_)
                }
            });
            quote!(let [#(#pats),*] = *#arg;)
        } else {
            quote!(let _ = #arg;)
        });
    }
    (quote!(#(#sig),*), destructures)
}

fn used_names(block: &Block, outs: &[Expr]) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for stmt in &block.stmts {
        match stmt {
            super::ir::Stmt::Let { expr, .. } => collect_vars(expr, &mut used),
            super::ir::Stmt::SinCos { angle, .. } => {
                used.insert(angle.clone());
            }
        }
    }
    outs.iter().for_each(|e| collect_vars(e, &mut used));
    used
}

/// Worst absolute error of the single-precision `sincosf` the emitted code calls, with
/// margin over what `tests/sincos_kernel.rs` holds the kernel to.
pub const F32_SINCOS_ERROR: f64 = 3.0e-7;

/// One graph lowered to a function body: statements, output expressions, the signature and
/// argument destructuring, operation count and the rounding bound of each output.
pub(super) struct Lowered {
    pub(super) stmts: TokenStream,
    pub(super) outs: Vec<TokenStream>,
    pub(super) sig: TokenStream,
    pub(super) destructure: TokenStream,
    pub(super) ops: Ops,
    pub(super) rounding: Vec<f64>,
    pub(super) graph: Arc<GraphFn>,
}

/// A function of the recursive form: `pub fn name(…) -> ret { …; result }` from the lowered
/// graph `l`, with its bounds (exact arithmetic) and what rounding adds.
pub(super) fn recursive_function(
    name: &str,
    ret: TokenStream,
    result: TokenStream,
    l: &Lowered,
    doc: &str,
    bounds: Vec<f64>,
    rounding: Vec<f64>,
) -> Function {
    let (sig, destructure, stmts) = (&l.sig, &l.destructure, &l.stmts);
    let (name, doc) = (ident(name), format!(" {doc}"));
    Function {
        form: FunctionForm::Recursive,
        code: quote! {
            #[doc = #doc]
            #[inline]
            pub fn #name(#sig) -> #ret {
                #destructure
                #stmts
                #result
            }
        },
        ops: l.ops,
        bounds,
        rounding,
        graph: Some(l.graph.clone()),
    }
}

/// The rows `[M_i1, …, M_in]` of the full matrix from the lower triangle's entries (row by
/// row, as the recursive graphs give them), mirrored above the diagonal.
pub(super) fn mass_matrix_rows(lower: &[TokenStream], dof: usize) -> Vec<TokenStream> {
    (0..dof)
        .map(|i| {
            let cols = (0..dof).map(|j| &lower[packed_index(i, j)]);
            quote!([#(#cols),*])
        })
        .collect()
}

pub(super) fn lower(
    g: &Graph,
    outputs: &[Id],
    arg_names: &[&str],
    float: Float,
    fma: bool,
    state_box: &StateBox,
) -> Lowered {
    lower_reading(g, outputs, arg_names, float, fma, state_box, &|_| {
        TokenStream::new()
    })
}

/// [`lower`], with more reads after the trigonometry: `read(used)` gives the statements
/// that bind the other inputs the body uses (`with_params`' parameters). The box has a range
/// per joint: its length is the number of joints.
pub(super) fn lower_reading(
    g: &Graph,
    outputs: &[Id],
    arg_names: &[&str],
    float: Float,
    fma: bool,
    state_box: &StateBox,
    read: &dyn Fn(&BTreeSet<String>) -> TokenStream,
) -> Lowered {
    // what no output depends on is not computed (an exact identity, see `graph::identity`)
    let (g, outputs) = g.without_identities(outputs);
    let (reassociated, outputs) = g.reassociated(&outputs);
    let (g, outputs) = (&reassociated, &outputs[..]);
    let (block, outs) = g.lower(outputs, fma);
    let used = used_names(&block, &outs);
    let (sig, mut destructures) = args(arg_names, state_box.position.len(), &used, float);
    // q first, which the sines and cosines read; the velocities and accelerations (and any
    // other input) after them, so that their loads do not live across the trigonometry in
    // registers or on the stack
    let mut later: TokenStream = destructures.drain(1..).collect();
    later.extend(read(&used));
    let destructure: TokenStream = destructures.into_iter().collect();
    // f64 bounds are stated for exact arithmetic (rounding is of order 1e-16 relative);
    // single precision adds its rounding to every bound
    let rounding = match float {
        Float::F64 => vec![0.0; outputs.len()],
        Float::F32 => {
            let range = |name: &str| -> Interval { input_range(state_box, name) };
            g.rounding_bound(float, &range, F32_SINCOS_ERROR, outputs)
                .into_iter()
                .map(|e| e * 1.01)
                .collect()
        }
    };
    Lowered {
        stmts: block.tokens_with(float, later),
        outs: outs.iter().map(|e| e.tokens(float)).collect(),
        sig,
        destructure,
        ops: block.ops(),
        rounding,
        graph: Arc::new(GraphFn {
            graph: g.clone(),
            outputs: outputs.to_vec(),
        }),
    }
}

/// The box range of an argument `q3`, `qd3` or `qdd3`.
pub(crate) fn input_range(state_box: &StateBox, name: &str) -> Interval {
    let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let prefix = &name[..name.len() - digits.len()];
    let r = digits
        .parse::<usize>()
        .ok()
        .and_then(|j| j.checked_sub(1))
        .and_then(|j| match prefix {
            "q" => state_box.position.get(j),
            "qd" => state_box.velocity.get(j),
            "qdd" => state_box.acceleration.get(j),
            _ => None,
        });
    r.and_then(|r| Interval::new(r.lo, r.hi))
        .unwrap_or(Interval::ENTIRE)
}
