//! The second emission form (customised recursive code), its error bounds, and the choice
//! between forms.

use std::collections::BTreeSet;
use std::sync::Arc;

use proc_macro2::TokenStream;
use quote::quote;

use super::budget::{
    largest_magnitudes, prune_to, resolve, Amount, BudgetResult, Enclosure, ErrorBudget,
};
use super::graph::{Graph, Id};
use super::ir::{collect_vars, ident, Block, Expr, Float, Ops};
use super::recursive::Recursive;
use crate::interval::Interval;
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::enclose::BoxIntervals;
use crate::simplify::{difference_range, Simplified};
use crate::symbolic::ParamId;
use crate::triangle::{packed_index, unpacked};

/// Which form the top-level functions take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Form {
    /// The simplified harmonic form of the paper.
    Harmonic,
    /// Customised recursive code without the negligible parameters.
    Recursive,
    /// Per function, the form with the fewest operations whose bound does not exceed the
    /// harmonic form's (what `k_t`, `k_p` asked for).
    #[default]
    Auto,
}

impl std::fmt::Display for Form {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Form::Harmonic => "harmonic",
            Form::Recursive => "recursive",
            Form::Auto => "auto",
        })
    }
}

impl std::str::FromStr for Form {
    type Err = String;
    fn from_str(s: &str) -> Result<Form, String> {
        match s {
            "harmonic" => Ok(Form::Harmonic),
            "recursive" => Ok(Form::Recursive),
            "auto" => Ok(Form::Auto),
            _ => Err(format!(
                "unknown form `{s}`: expected harmonic, recursive or auto"
            )),
        }
    }
}

/// The form an emitted function takes (what [`Form::Auto`] chose).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FunctionForm {
    /// The paper's harmonic form (a sum of trigonometric terms).
    Harmonic,
    /// Customised recursive code (composite rigid bodies, Newton–Euler).
    Recursive,
}

impl std::fmt::Display for FunctionForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FunctionForm::Harmonic => "harmonic",
            FunctionForm::Recursive => "recursive",
        })
    }
}

/// One emitted function of some form: its code, operation count and bounds.
#[derive(Debug, Clone)]
pub struct Function {
    pub form: FunctionForm,
    pub code: TokenStream,
    pub ops: Ops,
    /// Bound per output entry in exact arithmetic (M: full matrix row-major; H, Γ: per
    /// joint): what the form's simplification costs, and what `auto` compares.
    pub bounds: Vec<f64>,
    /// What rounding adds per entry (zero for f64, whose rounding is of order 1e-16
    /// relative; the f32 forms' own analysis otherwise).
    pub rounding: Vec<f64>,
    /// The expression graph the recursive form's code is lowered from (`None` for the
    /// harmonic form): what the emitted function computes, for validation without compiling.
    pub graph: Option<Arc<GraphFn>>,
}

/// A recursive function's (re-associated) expression graph and its outputs, in the order of
/// the function's results (`M`: lower triangle, row by row).
#[derive(Debug, Clone)]
pub struct GraphFn {
    pub(crate) graph: Graph,
    pub(crate) outputs: Vec<Id>,
}

impl GraphFn {
    /// The outputs at one state (`qd`, `qdd` may be shorter than the joints: missing ones are 0).
    pub fn eval(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let at = |v: &[f64], j: &str| -> f64 {
            j.parse::<usize>()
                .ok()
                .and_then(|j| j.checked_sub(1))
                .and_then(|j| v.get(j))
                .copied()
                .unwrap_or(0.0)
        };
        let input = |name: &str| -> f64 {
            if let Some(j) = name.strip_prefix("qdd") {
                at(qdd, j)
            } else if let Some(j) = name.strip_prefix("qd") {
                at(qd, j)
            } else if let Some(j) = name.strip_prefix('q') {
                at(q, j)
            } else {
                0.0
            }
        };
        self.graph.eval(&input, &self.outputs)
    }
}

impl Function {
    /// The bound the emitted code states: simplification plus rounding.
    pub fn stated_bounds(&self) -> Vec<f64> {
        self.bounds
            .iter()
            .zip(&self.rounding)
            .map(|(b, r)| b + r)
            .collect()
    }
}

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

/// The parameter vector of the recursive form: base values, negligible ones zeroed.
/// The name of every standard parameter, its base parameter's where it is one (`XX6R`).
pub(super) fn parameter_names(base: &BaseModel) -> Vec<String> {
    (0..base.values.len())
        .map(|id| base.param_name(id as ParamId))
        .collect()
}

fn values_without(base: &BaseModel, removed: &BTreeSet<ParamId>) -> Vec<f64> {
    let mut v = base.values.clone();
    for &id in removed {
        v[usize::from(id)] = 0.0;
    }
    v
}

/// Bound on what zeroing `removed` costs in one component: the range of its pieces of those
/// parameters, frequency by frequency.
fn removed_bound(
    bx: &BoxIntervals,
    form: &crate::harmonic::HarmonicForm,
    removed: &BTreeSet<ParamId>,
    values: &[f64],
) -> Interval {
    let pieces = form
        .terms
        .iter()
        .flat_map(|t| {
            t.pieces
                .iter()
                .filter(|p| removed.contains(&p.param))
                .map(|p| (t.k.clone(), p.clone()))
        })
        .collect();
    difference_range(bx, pieces, values)
}

/// The recursive functions `mass_matrix`, `h_vector`, `torque` and the fused
/// `mass_matrix_and_h_vector` with the given parameters removed (none: the exact model).
pub struct RecursiveSet {
    pub mass_matrix: Function,
    pub h_vector: Function,
    pub torque: Function,
    pub mass_matrix_and_h_vector: Function,
    /// `G(q)` by Newton–Euler at rest.
    pub gravity: Function,
    /// What each function with a budget reached (`mass_matrix`, `h_vector`, `torque` order).
    pub budget: Vec<BudgetResult>,
}

impl RecursiveSet {
    /// The budget of function `k` (`mass_matrix`, `h_vector`, `torque`) in the layout of its
    /// bounds (M: the full matrix, row-major), if it has one.
    pub fn budget_of(&self, k: usize) -> Option<Vec<f64>> {
        let name = ["mass_matrix", "h_vector", "torque"][k];
        let b = self.budget.iter().find(|b| b.function == name)?;
        if k > 0 {
            return Some(b.budget.clone());
        }
        let dof = self.h_vector.bounds.len();
        Some(unpacked(&b.budget, dof))
    }
}

/// One exact recursive function pruned to a budget: the pruned graph, its outputs and
/// bounds, and what was reached.
struct Budgeted {
    graph: Graph,
    outputs: Vec<Id>,
    bounds: Vec<f64>,
    result: BudgetResult,
}

/// The graph of a recursion with a set of parameters zeroed, and its outputs.
type BuildWithout<'a> = dyn Fn(&BTreeSet<ParamId>) -> (Graph, Vec<Id>) + 'a;

/// How one function is built and what dropping parameters costs it: the graph of the
/// recursion with a set of parameters zeroed, the bound per output of zeroing them (from the
/// harmonic form, frequency by frequency), and the parameters worth trying.
struct Moves<'a> {
    build: &'a BuildWithout<'a>,
    param_bound: &'a dyn Fn(&BTreeSet<ParamId>) -> Vec<f64>,
    params: Vec<ParamId>,
}

/// The enclosure of the pruning's node values: affine arithmetic intersected with the
/// intervals (never looser than either). Measured on the KR500 at budgets 0.1 %, 1 %, 5 %:
/// the same operations as intervals alone, the pruning's looseness being in how a removed
/// value travels through the rotations rather than in the nodes' ranges.
const ENCLOSURE: Enclosure = Enclosure::Affine;

/// Shares of the budget the parameter step may take before the pruning gets the rest; the
/// cheapest result is kept.
const PARAMETER_SHARES: [f64; 3] = [0.0, 0.5, 1.0];

/// One function pruned to `amount`: whole parameters dropped first while their bound fits in a
/// share of the budget, then the recursion's nodes pruned within what is left. The two bounds
/// add up (triangle inequality: exact → parameters dropped → pruned).
#[allow(clippy::too_many_arguments)]
fn budgeted(
    name: &str,
    moves: &Moves,
    amount: &Amount,
    joint_of: &dyn Fn(usize) -> usize,
    arg_names: &[&str],
    dof: usize,
    fma: bool,
    state_box: &StateBox,
) -> Budgeted {
    // the pruning starts from what the code computes, with no budget spent on identities
    let build = |p: &BTreeSet<ParamId>| {
        let (g, o) = (moves.build)(p);
        g.without_identities(&o)
    };
    let (g, outs) = build(&BTreeSet::new());
    let want = resolve(
        amount,
        &|| largest_magnitudes(&g, &outs, state_box),
        outs.len(),
        joint_of,
    );
    let range = |name: &str| -> Interval { input_range(state_box, name) };
    let ops = |g: &Graph, o: &[Id]| lower(g, o, arg_names, dof, Float::F64, fma, state_box).ops;
    let exact_operations = ops(&g, &outs).total();
    let mut best: Option<(usize, Budgeted)> = None;
    // the parameters cheapest alone first: the share of the budget each takes on its own
    let cost = |p: ParamId| -> f64 {
        let b = (moves.param_bound)(&BTreeSet::from([p]));
        b.iter()
            .zip(&want)
            .map(|(x, w)| if *x == 0.0 { 0.0 } else { x / w })
            .fold(0.0, f64::max)
    };
    let mut params: Vec<(f64, ParamId)> = moves.params.iter().map(|&p| (cost(p), p)).collect();
    params.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for share in PARAMETER_SHARES {
        let cap: Vec<f64> = want.iter().map(|w| w * share).collect();
        let mut dropped = BTreeSet::new();
        let mut param_bounds = vec![0.0; outs.len()];
        for &(_, p) in &params {
            let mut with_p = dropped.clone();
            with_p.insert(p);
            let b = (moves.param_bound)(&with_p);
            if b.iter().zip(&cap).all(|(x, c)| x <= c) {
                dropped = with_p;
                param_bounds = b;
            }
        }
        let left: Vec<f64> = want
            .iter()
            .zip(&param_bounds)
            .map(|(w, b)| (w - b).max(0.0))
            .collect();
        let (g1, o1) = build(&dropped);
        let (graph, outputs, pruned, removed) = prune_to(&g1, &o1, &range, &left, ENCLOSURE);
        let bounds: Vec<f64> = param_bounds
            .iter()
            .zip(&pruned)
            .map(|(a, b)| crate::interval::add_up(*a, *b))
            .collect();
        let total = ops(&graph, &outputs).total();
        if best.as_ref().is_some_and(|(t, _)| *t <= total) {
            continue;
        }
        let result = BudgetResult {
            function: name.to_string(),
            asked: amount.to_string(),
            budget: want.clone(),
            bound: bounds.clone(),
            operations: total,
            exact_operations,
            removed,
            parameters_dropped: dropped.len(),
        };
        best = Some((
            total,
            Budgeted {
                graph,
                outputs,
                bounds,
                result,
            },
        ));
    }
    match best {
        Some((_, b)) => b,
        None => unreachable!("PARAMETER_SHARES is not empty"),
    }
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
    graph: Arc<GraphFn>,
}

/// A function of the recursive form: `pub fn name(…) -> ret { …; result }` from the lowered
/// graph `l`, with its bounds (exact arithmetic) and what rounding adds.
fn recursive_function(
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
    dof: usize,
    float: Float,
    fma: bool,
    state_box: &StateBox,
) -> Lowered {
    lower_reading(g, outputs, arg_names, dof, float, fma, state_box, &|_| {
        TokenStream::new()
    })
}

/// [`lower`], with more reads after the trigonometry: `read(used)` gives the statements
/// that bind the other inputs the body uses (`with_params`' parameters).
#[allow(clippy::too_many_arguments)]
pub(super) fn lower_reading(
    g: &Graph,
    outputs: &[Id],
    arg_names: &[&str],
    dof: usize,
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
    let (sig, mut destructures) = args(arg_names, dof, &used, float);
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

#[allow(clippy::too_many_arguments)]
pub fn recursive_set(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    state_box: &StateBox,
    remove_negligible: bool,
    float: Float,
    fma: bool,
    docs: [&str; 5],
    budget: Option<&ErrorBudget>,
) -> RecursiveSet {
    let dof = s.dof;
    let none = BTreeSet::new();
    let (rm_m, rm_h): (BTreeSet<ParamId>, BTreeSet<ParamId>) = if remove_negligible {
        (
            s.negligible_m.iter().copied().collect(),
            s.negligible_h.iter().copied().collect(),
        )
    } else {
        (none.clone(), none.clone())
    };
    let bx = BoxIntervals::new(&base.model.chain, state_box);
    let torque_removed = |removed: &BTreeSet<ParamId>| -> Vec<f64> {
        (0..dof)
            .map(|i| {
                let mut e = removed_bound(&bx, &s.h[i].compressed, removed, &base.values);
                for (j, a) in bx.qdd.iter().enumerate() {
                    e +=
                        removed_bound(&bx, &s.m_entry(i, j).compressed, removed, &base.values) * *a;
                }
                // the friction terms the simplification dropped (`torque` adds `friction`)
                if let Some(f) = s.friction.get(i) {
                    e += f.error;
                }
                e.norm()
            })
            .collect()
    };
    // Γ in one pass drops what both M and H may drop (step 3 found them negligible in both),
    // and then, one by one, each parameter negligible in one of them, as long as Γ's bound
    // stays within the harmonic form's (what `k_t`, `k_p` asked for)
    let mut rm_tau: BTreeSet<ParamId> = rm_m.intersection(&rm_h).copied().collect();
    let mut t_removed = torque_removed(&rm_tau);
    for &p in rm_m.symmetric_difference(&rm_h) {
        let mut with_p = rm_tau.clone();
        with_p.insert(p);
        let bounds = torque_removed(&with_p);
        if bounds.iter().zip(&s.tau_bounds).all(|(b, r)| b <= r) {
            rm_tau = with_p;
            t_removed = bounds;
        }
    }
    let f = float.ty();
    let n = proc_macro2::Literal::usize_unsuffixed(dof);
    let names = parameter_names(base);
    let with = |removed: &BTreeSet<ParamId>| {
        Recursive::named(robot, values_without(base, removed), names.clone())
    };
    let m_rows = |outs: &[TokenStream]| mass_matrix_rows(outs, dof);
    // bounds of the removed parameters, exact arithmetic
    let m_removed: Vec<f64> = (0..dof)
        .flat_map(|i| (0..dof).map(move |j| (i, j)))
        .map(|(i, j)| removed_bound(&bx, &s.m_entry(i, j).compressed, &rm_m, &base.values).norm())
        .collect();
    let h_removed: Vec<f64> =
        s.h.iter()
            .map(|c| removed_bound(&bx, &c.compressed, &rm_h, &base.values).norm())
            .collect();

    let mut results = Vec::new();
    // the lower triangle's entry k is on row `row_of(k)`
    let row_of = |k: usize| (0..dof).find(|&i| k < (i + 1) * (i + 2) / 2).unwrap_or(0);
    let joint = |k: usize| k;
    let exact_graph = |build: &dyn Fn(&mut Graph) -> Vec<Id>| {
        let mut g = Graph::default();
        let out = build(&mut g);
        (g, out)
    };

    // M by composite rigid bodies
    let (g, m_out, m_removed) = match budget.and_then(|b| b.mass_matrix.as_ref()) {
        Some(a) => {
            let moves = Moves {
                build: &|p| exact_graph(&|g| with(p).crba(g)),
                param_bound: &|p| {
                    (0..dof)
                        .flat_map(|i| (0..=i).map(move |j| (i, j)))
                        .map(|(i, j)| {
                            removed_bound(&bx, &s.m_entry(i, j).compressed, p, &base.values).norm()
                        })
                        .collect()
                },
                params: s.negligible_m.clone(),
            };
            let b = budgeted(
                "mass_matrix",
                &moves,
                a,
                &row_of,
                &["q"],
                dof,
                fma,
                state_box,
            );
            results.push(b.result);
            (b.graph, b.outputs, unpacked(&b.bounds, dof))
        }
        None => {
            let (g, out) = exact_graph(&|g| with(&rm_m).crba(g));
            (g, out, m_removed)
        }
    };
    let l = lower(&g, &m_out, &["q"], dof, float, fma, state_box);
    let rows = m_rows(&l.outs);
    let mass_matrix = recursive_function(
        "mass_matrix",
        quote!([[#f; #n]; #n]),
        quote!([#(#rows),*]),
        &l,
        docs[0],
        m_removed.clone(),
        unpacked(&l.rounding, dof),
    );

    let g_m = g;

    // H and Γ by Newton–Euler
    let (g, h_out, h_removed) = match budget.and_then(|b| b.h_vector.as_ref()) {
        Some(a) => {
            let moves = Moves {
                build: &|p| exact_graph(&|g| with(p).newton_euler(g, false)),
                param_bound: &|p| {
                    s.h.iter()
                        .map(|c| removed_bound(&bx, &c.compressed, p, &base.values).norm())
                        .collect()
                },
                params: s.negligible_h.clone(),
            };
            let b = budgeted(
                "h_vector",
                &moves,
                a,
                &joint,
                &["q", "qd"],
                dof,
                fma,
                state_box,
            );
            results.push(b.result);
            (b.graph, b.outputs, b.bounds)
        }
        None => {
            let (g, out) = exact_graph(&|g| with(&rm_h).newton_euler(g, false));
            (g, out, h_removed)
        }
    };
    let l = lower(&g, &h_out, &["q", "qd"], dof, float, fma, state_box);
    let items = &l.outs;
    let h_vector = recursive_function(
        "h_vector",
        quote!([#f; #n]),
        quote!([#(#items),*]),
        &l,
        docs[1],
        h_removed.clone(),
        l.rounding.clone(),
    );

    let g_h = g;
    let args_t = ["q", "qd", "qdd"];
    let (g, t_out, t_removed, doc) = match budget {
        Some(b) => {
            // every base parameter is a move, those step 3 found negligible first
            let mut params: Vec<ParamId> = s
                .negligible_m
                .iter()
                .chain(&s.negligible_h)
                .copied()
                .collect();
            params.extend(base.params.iter().map(|p| p.id));
            let mut seen = BTreeSet::new();
            params.retain(|p| seen.insert(*p));
            let moves = Moves {
                build: &|p| exact_graph(&|g| with(p).newton_euler(g, true)),
                param_bound: &torque_removed,
                params,
            };
            let b = budgeted(
                "torque", &moves, &b.torque, &joint, &args_t, dof, fma, state_box,
            );
            let doc = format!(
                "{} Pruned to an error budget ({}): {} parameters dropped and {} nodes of the \
                 Newton–Euler pass removed, each proven negligible by interval analysis over \
                 the box.",
                docs[2], b.result.asked, b.result.parameters_dropped, b.result.removed
            );
            results.push(b.result);
            (b.graph, b.outputs, b.bounds, doc)
        }
        None => {
            let (g, out) = exact_graph(&|g| with(&rm_tau).newton_euler(g, true));
            let dropped: Vec<String> = rm_tau.iter().map(|&id| base.param_name(id)).collect();
            let doc = if dropped.is_empty() {
                docs[2].to_string()
            } else {
                format!("{} Parameters dropped: {}.", docs[2], dropped.join(", "))
            };
            (g, out, t_removed, doc)
        }
    };
    let l = lower(&g, &t_out, &args_t, dof, float, fma, state_box);
    let items = &l.outs;
    let torque = recursive_function(
        "torque",
        quote!([#f; #n]),
        quote!([#(#items),*]),
        &l,
        &doc,
        t_removed,
        l.rounding.clone(),
    );

    // G(q) = Γ(q, 0, 0): each parameter negligible in H dropped as long as G's bound stays
    // within the harmonic form's (what `k_t`, `k_p` asked for)
    let g_removed = |removed: &BTreeSet<ParamId>| -> Vec<f64> {
        s.gravity
            .iter()
            .map(|c| removed_bound(&bx, &c.compressed, removed, &base.values).norm())
            .collect()
    };
    let g_requested: Vec<f64> = s.gravity.iter().map(|c| c.error_bound()).collect();
    let mut rm_g = BTreeSet::new();
    let mut gravity_bounds = vec![0.0; dof];
    for &p in &rm_h {
        // a parameter G does not hold (an inertia tensor entry) is not a move
        if g_removed(&BTreeSet::from([p])).iter().all(|&b| b == 0.0) {
            continue;
        }
        let mut with_p = rm_g.clone();
        with_p.insert(p);
        let bounds = g_removed(&with_p);
        if bounds.iter().zip(&g_requested).all(|(b, r)| b <= r) {
            rm_g = with_p;
            gravity_bounds = bounds;
        }
    }
    let (g, g_out) = exact_graph(&|g| with(&rm_g).gravity(g));
    let l = lower(&g, &g_out, &["q"], dof, float, fma, state_box);
    let items = &l.outs;
    let dropped: Vec<String> = rm_g.iter().map(|&id| base.param_name(id)).collect();
    let doc = if dropped.is_empty() {
        docs[4].to_string()
    } else {
        format!("{} Parameters dropped: {}.", docs[4], dropped.join(", "))
    };
    let gravity = recursive_function(
        "gravity",
        quote!([#f; #n]),
        quote!([#(#items),*]),
        &l,
        &doc,
        gravity_bounds,
        l.rounding.clone(),
    );

    // M and H in one body: the joints' sines, cosines and rotations are shared
    let mut g = Graph::default();
    let mut both = if budget.is_some_and(|b| b.mass_matrix.is_some() || b.h_vector.is_some()) {
        // the two (pruned) graphs copied into one, which shares what they have in common
        g_m.copied_into(&mut g, &m_out)
    } else {
        with(&rm_m).crba(&mut g)
    };
    if budget.is_some_and(|b| b.mass_matrix.is_some() || b.h_vector.is_some()) {
        both.extend(g_h.copied_into(&mut g, &h_out));
    } else {
        both.extend(with(&rm_h).newton_euler(&mut g, false));
    }
    let l = lower(&g, &both, &["q", "qd"], dof, float, fma, state_box);
    let nm = m_out.len();
    let rows = m_rows(&l.outs[..nm]);
    let items = &l.outs[nm..];
    let mut fused_bounds = m_removed;
    fused_bounds.extend(&h_removed);
    let mut fused_rounding = unpacked(&l.rounding[..nm], dof);
    fused_rounding.extend(&l.rounding[nm..]);
    let mass_matrix_and_h_vector = recursive_function(
        "mass_matrix_and_h_vector",
        quote!(([[#f; #n]; #n], [#f; #n])),
        quote!(([#(#rows),*], [#(#items),*])),
        &l,
        docs[3],
        fused_bounds,
        fused_rounding,
    );
    RecursiveSet {
        mass_matrix,
        h_vector,
        torque,
        mass_matrix_and_h_vector,
        gravity,
        budget: results,
    }
}

/// `auto`: the candidate with the fewest operations among those whose bounds do not exceed
/// `requested` entry by entry (the first candidate is the reference and always qualifies).
pub fn choose<'a>(candidates: &[&'a Function], requested: &[f64]) -> &'a Function {
    let mut best = candidates[0];
    for c in &candidates[1..] {
        let within = c.bounds.iter().zip(requested).all(|(b, r)| b <= r);
        if within && c.ops.total() + 10 * c.ops.trig < best.ops.total() + 10 * best.ops.trig {
            best = c;
        }
    }
    best
}
