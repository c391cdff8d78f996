//! The recursive form's functions of one module: `mass_matrix` by composite rigid bodies,
//! `h_vector`, `torque` and `gravity` by Newton–Euler, and the fused
//! `mass_matrix_and_h_vector`, each with the parameters [`Dropped`] names left out or pruned
//! to an error budget, lowered, with its bounds.

use std::collections::BTreeSet;

use quote::quote;

use super::budget::{
    largest_magnitudes, prune_to, resolve, Amount, BudgetResult, Enclosure, ErrorBudget,
};
use super::context::Context;
use super::derivatives::{
    gravity_derivative_function, gravity_jacobian, magnitudes_over, torque_derivatives_function,
    torque_jacobians, DerivativeSummary,
};
use super::forms::{parameter_names, Function};
use super::friction::Friction;
use super::graph::{Graph, Id};
use super::ir::Float;
use super::lower::{input_range, lower, mass_matrix_rows, recursive_function, Lowered};
use super::recursive::Recursive;
use crate::interval::Interval;
use crate::params::FrictionKind;
use crate::simplify::drop::{values_of, values_without, Dropped, Removal};
use crate::symbolic::ParamId;
use crate::triangle::unpacked;

/// The recursive functions `mass_matrix`, `h_vector`, `torque` and the fused
/// `mass_matrix_and_h_vector` with the given parameters removed (none: the exact model).
pub(crate) struct RecursiveSet {
    pub(crate) mass_matrix: Function,
    pub(crate) h_vector: Function,
    pub(crate) torque: Function,
    pub(crate) mass_matrix_and_h_vector: Function,
    /// `G(q)` by Newton–Euler at rest.
    pub(crate) gravity: Function,
    /// `(∂Γ/∂q, ∂Γ/∂q̇)`, `torque`'s parameters dropped.
    pub(crate) torque_derivatives: Function,
    /// `∂G/∂q`, `gravity`'s parameters dropped.
    pub(crate) gravity_derivative: Function,
    /// What each function with a budget reached (`mass_matrix`, `h_vector`, `torque` order).
    pub(crate) budget: Vec<BudgetResult>,
}

impl RecursiveSet {
    /// The budget of function `k` (`mass_matrix`, `h_vector`, `torque`) in the layout of its
    /// bounds (M: the full matrix, row-major), if it has one.
    pub(crate) fn budget_of(&self, k: usize) -> Option<Vec<f64>> {
        let name = ["mass_matrix", "h_vector", "torque"][k];
        let b = self.budget.iter().find(|b| b.function == name)?;
        if k > 0 {
            return Some(b.budget.clone());
        }
        let dof = self.h_vector.bounds.len();
        Some(unpacked(&b.budget, dof))
    }
}

/// What a recursive set is built with.
pub(super) struct SetOptions<'a> {
    /// The parameters each function leaves out ([`Dropped::nothing`]: the exact model).
    pub(super) dropped: &'a Dropped,
    /// Prune to this budget instead of dropping `dropped`'s parameters.
    pub(super) budget: Option<&'a ErrorBudget>,
    pub(super) float: Float,
    pub(super) fma: bool,
    /// Docs of `mass_matrix`, `h_vector`, `torque`, the fused pair and `gravity`.
    pub(super) docs: [&'a str; 5],
    /// Docs of `torque_derivatives` and `gravity_derivative`.
    pub(super) derivative_docs: [&'a str; 2],
    /// Whether the friction is the simplified one (its dropped terms bounded) or every term.
    pub(super) simplified_friction: bool,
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

/// A graph built into a fresh graph, and its outputs.
fn built(build: &dyn Fn(&mut Graph) -> Vec<Id>) -> (Graph, Vec<Id>) {
    let mut g = Graph::default();
    let out = build(&mut g);
    (g, out)
}

/// One function's graph as emitted (parameters dropped, or pruned to a budget), its outputs
/// and its bounds in the layout of its outputs.
type Built = (Graph, Vec<Id>, Vec<f64>);

/// The recursive set of one module being built.
struct Set<'a> {
    ctx: &'a Context<'a>,
    removal: &'a Removal<'a>,
    options: &'a SetOptions<'a>,
    dof: usize,
    names: Vec<String>,
}

impl Set<'_> {
    /// The recursion with `removed` zeroed.
    fn with(&self, removed: &BTreeSet<ParamId>) -> Recursive<'_> {
        Recursive::named(
            self.ctx.robot,
            values_without(self.ctx.base, removed),
            self.names.clone(),
        )
    }

    fn lower(&self, g: &Graph, outputs: &[Id], args: &[&str]) -> Lowered {
        let (float, fma) = (self.options.float, self.options.fma);
        lower(g, outputs, args, float, fma, self.ctx.state_box())
    }

    /// One function pruned to `amount`: whole parameters dropped first while their bound
    /// fits in a share of the budget, then the recursion's nodes pruned within what is left.
    /// The two bounds add up (triangle inequality: exact → parameters dropped → pruned).
    fn budgeted(
        &self,
        name: &str,
        moves: &Moves,
        amount: &Amount,
        joint_of: &dyn Fn(usize) -> usize,
        arg_names: &[&str],
    ) -> Budgeted {
        let state_box = self.ctx.state_box();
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
        let ops = |g: &Graph, o: &[Id]| {
            lower(g, o, arg_names, Float::F64, self.options.fma, state_box).ops
        };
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

    /// `M` by composite rigid bodies (bounds: the full matrix, row-major).
    fn mass_matrix_graph(&self, results: &mut Vec<BudgetResult>) -> Built {
        let (dof, dropped) = (self.dof, self.options.dropped);
        match self.options.budget.and_then(|b| b.mass_matrix.as_ref()) {
            Some(a) => {
                // the lower triangle's entry k is on row `row_of(k)`
                let row_of = |k: usize| (0..dof).find(|&i| k < (i + 1) * (i + 2) / 2).unwrap_or(0);
                let moves = Moves {
                    build: &|p| built(&|g| self.with(p).crba(g)),
                    param_bound: &|p| self.removal.mass_matrix_lower(p),
                    params: self.ctx.simplified.negligible_m.clone(),
                };
                let b = self.budgeted("mass_matrix", &moves, a, &row_of, &["q"]);
                results.push(b.result);
                (b.graph, b.outputs, unpacked(&b.bounds, dof))
            }
            None => {
                let (g, out) = built(&|g| self.with(&dropped.mass_matrix).crba(g));
                (g, out, dropped.mass_matrix_bound.clone())
            }
        }
    }

    /// `H` by Newton–Euler.
    fn h_vector_graph(&self, results: &mut Vec<BudgetResult>) -> Built {
        let dropped = self.options.dropped;
        match self.options.budget.and_then(|b| b.h_vector.as_ref()) {
            Some(a) => {
                let moves = Moves {
                    build: &|p| built(&|g| self.with(p).newton_euler(g, false)),
                    param_bound: &|p| self.removal.h_vector(p),
                    params: self.ctx.simplified.negligible_h.clone(),
                };
                let b = self.budgeted("h_vector", &moves, a, &|k| k, &["q", "qd"]);
                results.push(b.result);
                (b.graph, b.outputs, b.bounds)
            }
            None => {
                let (g, out) = built(&|g| self.with(&dropped.h_vector).newton_euler(g, false));
                (g, out, dropped.h_vector_bound.clone())
            }
        }
    }

    /// `Γ` in one Newton–Euler pass, and its doc.
    fn torque_graph(&self, results: &mut Vec<BudgetResult>) -> (Built, String) {
        let (s, base, dropped) = (self.ctx.simplified, self.ctx.base, self.options.dropped);
        let doc = self.options.docs[2];
        match self.options.budget {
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
                    build: &|p| built(&|g| self.with(p).newton_euler(g, true)),
                    param_bound: &|p| self.removal.torque(p),
                    params,
                };
                let b = self.budgeted("torque", &moves, &b.torque, &|k| k, &["q", "qd", "qdd"]);
                let doc = format!(
                    "{doc} Pruned to an error budget ({}): {} parameters dropped and {} nodes of \
                     the Newton–Euler pass removed, each proven negligible by interval analysis \
                     over the box.",
                    b.result.asked, b.result.parameters_dropped, b.result.removed
                );
                results.push(b.result);
                ((b.graph, b.outputs, b.bounds), doc)
            }
            None => {
                let (g, out) = built(&|g| self.with(&dropped.torque).newton_euler(g, true));
                let doc = with_dropped(doc, self.ctx, &dropped.torque);
                ((g, out, dropped.torque_bound.clone()), doc)
            }
        }
    }

    /// `torque_derivatives` and `gravity_derivative` with the parameters `torque` and
    /// `gravity` leave out, each bounded by the derivative of what the dropped parameters
    /// contribute (see `derivatives`).
    fn derivatives(&self) -> (Function, Function) {
        let (dof, dropped, float) = (self.dof, self.options.dropped, self.options.float);
        let friction = Friction::new(self.ctx.base, self.ctx.simplified);
        let (kept, left_out) = friction.split(self.options.simplified_friction);
        let (g, outs) = built(&|g| torque_jacobians(g, &self.with(&dropped.torque), dof, &kept));
        let l = self.lower(&g, &outs, &["q", "qd", "qdd"]);
        let mut bounds =
            self.dropped_bound(&dropped.torque, &|g, r| torque_jacobians(g, r, dof, &[]));
        for p in left_out.iter().filter(|p| p.kind == FrictionKind::Viscous) {
            let d = dof * dof + p.joint * dof + p.joint;
            bounds[d] = crate::interval::add_up(bounds[d], p.value.abs());
        }
        let docs = self.options.derivative_docs;
        let torque = torque_derivatives_function(&l, dof, float, docs[0], bounds);
        let (g, outs) = built(&|g| gravity_jacobian(g, &self.with(&dropped.gravity), dof));
        let l = self.lower(&g, &outs, &["q"]);
        let bounds = self.dropped_bound(&dropped.gravity, &|g, r| gravity_jacobian(g, r, dof));
        let gravity = gravity_derivative_function(&l, dof, float, docs[1], bounds);
        (torque, gravity)
    }

    /// The bound over the box of what leaving out `removed` changes in the outputs `build`
    /// makes of a recursion: the recursion is linear in the parameters, so that change is
    /// the recursion on `removed`'s values alone.
    fn dropped_bound(
        &self,
        removed: &BTreeSet<ParamId>,
        build: &dyn Fn(&mut Graph, &Recursive) -> Vec<Id>,
    ) -> Vec<f64> {
        let only = Recursive::new(self.ctx.robot, values_of(self.ctx.base, removed));
        let (g, outs) = built(&|g| build(g, &only));
        if removed.is_empty() {
            return vec![0.0; outs.len()];
        }
        magnitudes_over(&g, &outs, self.ctx.state_box())
    }

    /// A function returning one value per joint from its lowered graph.
    fn per_joint(&self, name: &str, l: &Lowered, doc: &str, bounds: Vec<f64>) -> Function {
        let f = self.options.float.ty();
        let n = proc_macro2::Literal::usize_unsuffixed(self.dof);
        let items = &l.outs;
        recursive_function(
            name,
            quote!([#f; #n]),
            quote!([#(#items),*]),
            l,
            doc,
            bounds,
            l.rounding.clone(),
        )
    }

    /// `M` and `H` in one body: the joints' sines, cosines and rotations are shared.
    fn fused(&self, m: &Built, h: &Built) -> Function {
        let (dof, dropped, budget) = (self.dof, self.options.dropped, self.options.budget);
        let (f, n) = (
            self.options.float.ty(),
            proc_macro2::Literal::usize_unsuffixed(dof),
        );
        let mut g = Graph::default();
        let pruned = budget.is_some_and(|b| b.mass_matrix.is_some() || b.h_vector.is_some());
        // the two (pruned) graphs copied into one, which shares what they have in common
        let mut both = if pruned {
            m.0.copied_into(&mut g, &m.1)
        } else {
            self.with(&dropped.mass_matrix).crba(&mut g)
        };
        if pruned {
            both.extend(h.0.copied_into(&mut g, &h.1));
        } else {
            both.extend(self.with(&dropped.h_vector).newton_euler(&mut g, false));
        }
        let l = self.lower(&g, &both, &["q", "qd"]);
        let nm = m.1.len();
        let rows = mass_matrix_rows(&l.outs[..nm], dof);
        let items = &l.outs[nm..];
        let mut fused_bounds = m.2.clone();
        fused_bounds.extend(&h.2);
        let mut fused_rounding = unpacked(&l.rounding[..nm], dof);
        fused_rounding.extend(&l.rounding[nm..]);
        recursive_function(
            "mass_matrix_and_h_vector",
            quote!(([[#f; #n]; #n], [#f; #n])),
            quote!(([#(#rows),*], [#(#items),*])),
            &l,
            self.options.docs[3],
            fused_bounds,
            fused_rounding,
        )
    }
}

/// `doc`, with the parameters `dropped` leaves out named.
fn with_dropped(doc: &str, ctx: &Context, dropped: &BTreeSet<ParamId>) -> String {
    let names: Vec<String> = dropped.iter().map(|&id| ctx.base.param_name(id)).collect();
    if names.is_empty() {
        doc.to_string()
    } else {
        format!("{doc} Parameters dropped: {}.", names.join(", "))
    }
}

/// The recursive functions of `ctx`'s model as `options` asks: the parameters of
/// `options.dropped` left out, or pruned to `options.budget`.
pub(super) fn recursive_set(
    ctx: &Context,
    removal: &Removal,
    options: &SetOptions,
) -> RecursiveSet {
    let set = Set {
        ctx,
        removal,
        options,
        dof: ctx.simplified.dof,
        names: parameter_names(ctx.base),
    };
    let (dof, docs) = (set.dof, options.docs);
    let (f, n) = (
        options.float.ty(),
        proc_macro2::Literal::usize_unsuffixed(dof),
    );
    let mut results = Vec::new();

    let m = set.mass_matrix_graph(&mut results);
    let l = set.lower(&m.0, &m.1, &["q"]);
    let rows = mass_matrix_rows(&l.outs, dof);
    let mass_matrix = recursive_function(
        "mass_matrix",
        quote!([[#f; #n]; #n]),
        quote!([#(#rows),*]),
        &l,
        docs[0],
        m.2.clone(),
        unpacked(&l.rounding, dof),
    );

    let h = set.h_vector_graph(&mut results);
    let l = set.lower(&h.0, &h.1, &["q", "qd"]);
    let h_vector = set.per_joint("h_vector", &l, docs[1], h.2.clone());

    let ((g, t_out, t_bounds), doc) = set.torque_graph(&mut results);
    let l = set.lower(&g, &t_out, &["q", "qd", "qdd"]);
    let torque = set.per_joint("torque", &l, &doc, t_bounds);

    // G(q) = Γ(q, 0, 0) with the parameters `dropped` chose for it
    let dropped = &options.dropped.gravity;
    let (g, g_out) = built(&|g| set.with(dropped).gravity(g));
    let l = set.lower(&g, &g_out, &["q"]);
    let doc = with_dropped(docs[4], ctx, dropped);
    let gravity_bound = options.dropped.gravity_bound.clone();
    let gravity = set.per_joint("gravity", &l, &doc, gravity_bound);

    let mass_matrix_and_h_vector = set.fused(&m, &h);
    let (torque_derivatives, gravity_derivative) = set.derivatives();
    RecursiveSet {
        torque_derivatives,
        gravity_derivative,
        mass_matrix,
        h_vector,
        torque,
        mass_matrix_and_h_vector,
        gravity,
        budget: results,
    }
}

/// The top level's `torque_derivatives` and `gravity_derivative` alone, for what reports
/// them without emitting the module (`simplify`).
pub(super) fn top_derivatives(ctx: &Context, fma: bool) -> DerivativeSummary {
    let removal = Removal::new(ctx.base, ctx.simplified);
    let dropped = Dropped::negligible(&removal);
    let options = SetOptions {
        dropped: &dropped,
        budget: None,
        float: Float::F64,
        fma,
        docs: [""; 5],
        derivative_docs: [""; 2],
        simplified_friction: true,
    };
    let set = Set {
        ctx,
        removal: &removal,
        options: &options,
        dof: ctx.simplified.dof,
        names: parameter_names(ctx.base),
    };
    let (torque, gravity) = set.derivatives();
    DerivativeSummary::of(&torque, &gravity, &dropped, ctx.base)
}
