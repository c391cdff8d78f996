//! Every decision for one module, made once before anything is rendered: the parameters
//! each recursive function drops, the candidates of each form, the form each top-level
//! function takes, its bound, and what the error budget reached.
//!
//! A candidate is lowered to code before the choice, because `auto` compares what each form
//! costs in operations of its emitted body; the renderers only read the chosen functions.

use proc_macro2::TokenStream;

use super::budget::{BudgetResult, ErrorBudget};
use super::context::Context;
use super::derivatives::DerivativeSummary;
use super::emitted::OpReport;
use super::f32::f32_allowance;
use super::forms::{self, Function, FunctionForm};
use super::harmonic_fns::{fused_by_calls, Variant};
use super::ir::{Float, Ops};
use super::recursive_set::{recursive_set, RecursiveSet, SetOptions};
use super::runtime::{self, RuntimeFns};
use super::EmitOptions;
use crate::harmonic::HarmonicForm;
use crate::simplify::drop::{Dropped, Removal};
use crate::triangle::packed_index;

/// The decisions for one module.
pub(super) struct ModulePlan<'a> {
    /// The simplified model in harmonic form, f64.
    pub(super) simplified: Variant<'a>,
    /// The harmonic form's `M`, `H`, `Γ` (what `mod harmonic` holds).
    pub(super) harmonic: [Function; 3],
    /// The recursive form with step 3's parameters dropped, or pruned to the budget.
    pub(super) reduced: RecursiveSet,
    /// The exact recursive form (`mod exact`).
    pub(super) exact: RecursiveSet,
    /// The top-level `M`, `H`, `Γ` in the forms chosen.
    pub(super) chosen: [Function; 3],
    /// The top-level `mass_matrix_and_h_vector`.
    pub(super) fused: Function,
    /// The top-level `gravity`.
    pub(super) gravity: GravityPlan,
    /// `mod with_params`' candidates and choices.
    pub(super) with_params: WithParamsPlan<'a>,
    /// `mod f32`'s, when emitted.
    pub(super) f32: Option<F32Plan>,
    /// What the top level's derivatives take and leave out.
    pub(super) derivatives: DerivativeSummary,
}

impl ModulePlan<'_> {
    /// What the functions with an error budget reached (empty without a budget).
    pub(super) fn budget(&self) -> &[BudgetResult] {
        &self.reduced.budget
    }

    /// The forms of the top-level `mass_matrix`, `h_vector`, `torque`.
    pub(super) fn forms(&self) -> [FunctionForm; 3] {
        [
            self.chosen[0].form,
            self.chosen[1].form,
            self.chosen[2].form,
        ]
    }
}

/// The top-level `gravity`: the harmonic form or Newton–Euler at rest, chosen like `M`, `H`
/// and `Γ`.
pub(super) struct GravityPlan {
    /// Whether it takes the recursive form (`reduced.gravity`).
    pub(super) recursive: bool,
    /// The harmonic form's code and operations.
    pub(super) harmonic: (TokenStream, Ops),
    /// The harmonic form's bound per joint (what `k_t`, `k_p` asked for).
    pub(super) harmonic_bound: Vec<f64>,
    /// The bound of the form taken.
    pub(super) bound: Vec<f64>,
}

/// `mod with_params`: per function, the recursive form with the parameters read at run time
/// (exact for any values) where it costs no more than the harmonic form of the simplified
/// structure (`auto`), else the harmonic form; `form = harmonic` keeps the harmonic form.
pub(super) struct WithParamsPlan<'a> {
    /// The simplified structure with the parameters read at run time.
    pub(super) variant: Variant<'a>,
    /// The recursive candidates.
    pub(super) recursive: RuntimeFns,
    /// The harmonic candidates `M`, `H`, `Γ`, code and operations.
    pub(super) harmonic: [(TokenStream, Ops); 3],
    /// Per function, whether it takes the recursive form.
    pub(super) takes_recursive: [bool; 3],
}

/// `mod f32`: the simplified model in single precision, its forms chosen as the top level's.
pub(super) struct F32Plan {
    /// The recursive candidates (and `gravity`).
    pub(super) reduced: RecursiveSet,
    /// `M`, `H`, `Γ` in the forms chosen.
    pub(super) chosen: [Function; 3],
    /// `mass_matrix_and_h_vector`.
    pub(super) fused: Function,
}

impl F32Plan {
    /// The forms of `M`, `H`, `Γ`.
    pub(super) fn forms(&self) -> [FunctionForm; 3] {
        [
            self.chosen[0].form,
            self.chosen[1].form,
            self.chosen[2].form,
        ]
    }

    /// The operations of the four functions.
    pub(super) fn ops(&self) -> OpReport {
        OpReport {
            mass_matrix: self.chosen[0].ops,
            h_vector: self.chosen[1].ops,
            torque: self.chosen[2].ops,
            mass_matrix_and_h_vector: self.fused.ops,
        }
    }
}

/// The box as the functions' docs name it.
pub(super) fn box_doc(ctx: &Context) -> String {
    format!(
        "the box `{}` (`BOX_POSITION`, `BOX_VELOCITY`, `BOX_ACCELERATION`)",
        ctx.simplified.box_name
    )
}

/// The top-level gravity's doc.
pub(super) fn gravity_doc(box_doc: &str) -> String {
    format!("The simplified gravity torques `G_s(q)` (`H` at `q̇ = 0`: gravity compensation). Over {box_doc}, `|G_i − G_s,i| ≤ GRAVITY_ERROR_BOUND[i]`.")
}

/// The convention every derivative's doc states.
const DERIVATIVE_LAYOUT: &str = "Entry `[i][j]` is the derivative of output `i` with respect to input `j` (row = output, column = input); `∂Γ/∂q̈` is `mass_matrix`. Friction enters `∂Γ/∂q̇` as `FV` on the diagonal: the derivative of `FS sign(q̇)` is taken as zero (also at `q̇ = 0`, where it does not exist).";

const EXACT_GRAVITY_DERIVATIVE_DOC: &str = "`∂G/∂q` of the exact model, the Newton–Euler pass at rest differentiated in forward mode; entry `[i][j]` is `∂G_i/∂q_j`.";

/// The top level's `torque_derivatives` and `gravity_derivative` docs.
fn derivative_docs(box_doc: &str) -> [String; 2] {
    [
        format!("`(∂Γ_s/∂q, ∂Γ_s/∂q̇)`: the Newton–Euler pass of `torque` (its parameters dropped) differentiated in forward mode, as straight-line code. Over {box_doc}, `|∂Γ_i/∂q_j − ∂Γ_s,i/∂q_j| ≤ TORQUE_DERIVATIVES_ERROR_BOUND.0[i][j]` and the same for `q̇` with `.1`. {DERIVATIVE_LAYOUT}"),
        format!("`∂G_s/∂q`: the Newton–Euler pass at rest of `gravity`'s recursive form differentiated in forward mode; entry `[i][j]` is `∂G_s,i/∂q_j`. Over {box_doc}, `|∂G_i/∂q_j − ∂G_s,i/∂q_j| ≤ GRAVITY_DERIVATIVE_ERROR_BOUND[i][j]`."),
    ]
}

/// The bound per entry of `M`'s harmonic form, the full matrix by rows.
pub(super) fn harmonic_m_bound(ctx: &Context) -> Vec<Vec<f64>> {
    let s = ctx.simplified;
    (0..s.dof)
        .map(|i| (0..s.dof).map(|j| s.m_entry(i, j).error_bound()).collect())
        .collect()
}

/// The harmonic form's bounds of `M` (the full matrix by rows), `H` and `Γ`: what `k_t`,
/// `k_p` asked for.
fn harmonic_bounds(ctx: &Context) -> [Vec<f64>; 3] {
    let s = ctx.simplified;
    let m: Vec<f64> = harmonic_m_bound(ctx).into_iter().flatten().collect();
    let h: Vec<f64> = s.h.iter().map(|c| c.error_bound()).collect();
    [m, h, s.tau_bounds.clone()]
}

/// Every decision for `ctx`'s module under `options` and `budget`.
pub(super) fn plan<'a>(
    ctx: &Context<'a>,
    options: EmitOptions,
    budget: Option<&ErrorBudget>,
) -> ModulePlan<'a> {
    let (base, s) = (ctx.base, ctx.simplified);
    let dof = s.dof;
    let removal = Removal::new(base, s);
    let dropped = Dropped::negligible(&removal);
    let simplified = Variant::simplified(base, s);
    let box_doc = box_doc(ctx);
    let docs = [
        format!("The simplified inertia matrix `M_s(q)` (both triangles). Over {box_doc}, `|M_ij − M_s,ij| ≤ MASS_MATRIX_ERROR_BOUND[i][j]`."),
        format!("The simplified centrifugal, Coriolis and gravity torques `H_s(q, q̇)`. Over {box_doc}, `|H_i − H_s,i| ≤ H_VECTOR_ERROR_BOUND[i]`."),
        format!("The simplified joint torques `Γ_s(q, q̇, q̈)` (in the recursive form one Newton–Euler pass, which may differ from `M_s q̈ + H_s` within their bounds). Over {box_doc}, `|Γ_i − Γ_s,i| ≤ TORQUE_ERROR_BOUND[i]`."),
    ];
    // the harmonic form, and the recursive forms (negligible parameters removed, and exact)
    let zeros = |n: usize| vec![0.0; n];
    let harmonic = simplified.functions(
        Float::F64,
        [&docs[0], &docs[1], &docs[2]],
        harmonic_bounds(ctx),
        [zeros(dof * dof), zeros(dof), zeros(dof)],
    );
    let gravity_doc = gravity_doc(&box_doc);
    let derivative_docs = derivative_docs(&box_doc);
    let exact_torque_derivatives_doc = format!("`(∂Γ/∂q, ∂Γ/∂q̇)` of the exact model: the Newton–Euler pass of `torque` differentiated in forward mode, as straight-line code. {DERIVATIVE_LAYOUT}");
    let fused_doc = "`(M_s(q), H_s(q, q̇))` in one body sharing the joints' trigonometry and rotations, with the bounds of `mass_matrix` and `h_vector`.";
    let reduced = recursive_set(
        ctx,
        &removal,
        &SetOptions {
            dropped: &dropped,
            budget,
            float: Float::F64,
            fma: options.fma,
            docs: [&docs[0], &docs[1], &docs[2], fused_doc, &gravity_doc],
            derivative_docs: [&derivative_docs[0], &derivative_docs[1]],
            simplified_friction: true,
        },
    );
    let exact = recursive_set(
        ctx,
        &removal,
        &SetOptions {
            dropped: &Dropped::nothing(&removal),
            budget: None,
            float: Float::F64,
            fma: options.fma,
            docs: [
                "The exact inertia matrix `M(q)`, customised recursive form (composite rigid bodies).",
                "The exact `H(q, q̇)`, customised recursive form (Newton–Euler).",
                "The exact `Γ = M(q) q̈ + H(q, q̇)` in one Newton–Euler pass.",
                "The exact `(M(q), H(q, q̇))` in one body sharing the joints' trigonometry and rotations.",
                "The exact gravity torques `G(q)`: the rigid-body `Γ(q, 0, 0)` without friction (`torque(q, 0, 0)` adds the friction offsets `OFF`), customised recursive form (Newton–Euler at rest).",
            ],
            derivative_docs: [&exact_torque_derivatives_doc, EXACT_GRAVITY_DERIVATIVE_DOC],
            simplified_friction: false,
        },
    );
    let chosen = pick_forms(options.form, &harmonic, &reduced);
    let fused = fused_of(&chosen, &reduced, Float::F64, dof);
    let gravity = gravity_plan(ctx, options, &simplified, &reduced, &gravity_doc);
    let with_params = with_params_plan(ctx, options);
    let f32 = options.f32.then(|| {
        let (removal, dropped) = (&removal, &dropped);
        f32_plan(
            ctx,
            removal,
            &simplified,
            dropped,
            budget,
            options,
            &box_doc,
        )
    });
    let derivatives = DerivativeSummary::new(&reduced, &dropped, base);
    ModulePlan {
        derivatives,
        simplified,
        harmonic,
        reduced,
        exact,
        chosen,
        fused,
        gravity,
        with_params,
        f32,
    }
}

/// The top-level `gravity`'s form: the recursive one where it is allowed, within the harmonic
/// form's bound and cheaper.
fn gravity_plan(
    ctx: &Context,
    options: EmitOptions,
    simplified: &Variant,
    reduced: &RecursiveSet,
    doc: &str,
) -> GravityPlan {
    let s = ctx.simplified;
    let g_s: Vec<HarmonicForm> = s.gravity.iter().map(|c| c.simplified.clone()).collect();
    let harmonic_bound: Vec<f64> = s.gravity.iter().map(|c| c.error_bound()).collect();
    let harmonic = simplified.gravity(&g_s, Float::F64, doc);
    let recursive = match options.form {
        forms::Form::Harmonic => false,
        forms::Form::Recursive => true,
        forms::Form::Auto => {
            let cost = |o: &Ops| o.total() + 10 * o.trig;
            let within = reduced
                .gravity
                .bounds
                .iter()
                .zip(&harmonic_bound)
                .all(|(b, r)| b <= r);
            within && cost(&reduced.gravity.ops) < cost(&harmonic.1)
        }
    };
    let bound = if recursive {
        reduced.gravity.bounds.clone()
    } else {
        harmonic_bound.clone()
    };
    GravityPlan {
        recursive,
        harmonic,
        harmonic_bound,
        bound,
    }
}

/// `mod with_params`' candidates, and per function the form it takes.
fn with_params_plan<'a>(ctx: &Context<'a>, options: EmitOptions) -> WithParamsPlan<'a> {
    let variant = Variant::with_params(ctx.base, ctx.simplified);
    let exact = "Recursive form: the exact model (nothing removed) for any values of `p`.";
    let harmonic = "Harmonic form: the terms selected for the file's values.";
    let rdocs = [
        format!("`M(q)` with the base parameters read from `p`. {exact}"),
        format!("`H(q, q̇)` with the base parameters read from `p`. {exact}"),
        format!("`Γ` with the base parameters read from `p`. {exact}"),
        format!("`(mass_matrix(q, p), h_vector(q, qd, p))` in one body. {exact}"),
    ];
    let recursive = runtime::runtime_fns(
        ctx.robot,
        ctx.base,
        options.fma,
        ctx.state_box(),
        [&rdocs[0], &rdocs[1], &rdocs[2], &rdocs[3]],
    );
    let pdocs = [
        "`M_s(q)` with the base parameters read from `p` (the structure simplified for the file's values).",
        "`H_s(q, q̇)` with the base parameters read from `p`.",
        "`Γ_s` with the base parameters read from `p`.",
    ];
    let hdocs: Vec<String> = pdocs.iter().map(|d| format!("{d} {harmonic}")).collect();
    let harmonic = [
        variant.mass_matrix(Float::F64, &hdocs[0]),
        variant.h_vector(Float::F64, &hdocs[1]),
        variant.torque(Float::F64, &hdocs[2]),
    ];
    let cost = |o: &Ops| o.total() + 10 * o.trig;
    let recursive_allowed = options.form != forms::Form::Harmonic;
    let candidates = [
        &recursive.mass_matrix,
        &recursive.h_vector,
        &recursive.torque,
    ];
    let takes_recursive = std::array::from_fn(|k| {
        recursive_allowed && cost(&candidates[k].ops) <= cost(&harmonic[k].1)
    });
    WithParamsPlan {
        variant,
        recursive,
        harmonic,
        takes_recursive,
    }
}

/// `mod f32`'s candidates and forms: the harmonic form with the rounding of single-precision
/// evaluation added to its bounds, and the recursive form with its own rounding analysis.
fn f32_plan(
    ctx: &Context,
    removal: &Removal,
    simplified: &Variant,
    dropped: &Dropped,
    budget: Option<&ErrorBudget>,
    options: EmitOptions,
    box_doc: &str,
) -> F32Plan {
    let (base, s, state_box) = (ctx.base, ctx.simplified, ctx.state_box());
    let dof = s.dof;
    let am = f32_allowance(base, state_box, &simplified.m);
    let ah = f32_allowance(base, state_box, &simplified.h);
    let round_m = crate::triangle::unpacked(&am, dof);
    let round_t: Vec<f64> = (0..dof)
        .map(|i| {
            let qdd_max = |j: usize| {
                state_box.acceleration[j]
                    .lo
                    .abs()
                    .max(state_box.acceleration[j].hi.abs())
            };
            let extra: f64 = (0..dof).map(|j| am[packed_index(i, j)] * qdd_max(j)).sum();
            ah[i] + extra * 1.01
        })
        .collect();
    let docs32 = [
        format!("`M_s(q)` in single precision; over {box_doc}, `|M_ij − M_s,ij| ≤ MASS_MATRIX_ERROR_BOUND[i][j]`, f32 rounding included."),
        format!("`H_s(q, q̇)` in single precision; over {box_doc}, `|H_i − H_s,i| ≤ H_VECTOR_ERROR_BOUND[i]`, f32 rounding included."),
        format!("`Γ_s` in single precision; over {box_doc}, `|Γ_i − Γ_s,i| ≤ TORQUE_ERROR_BOUND[i]`, f32 rounding included."),
    ];
    let harmonic32 = simplified.functions(
        Float::F32,
        [&docs32[0], &docs32[1], &docs32[2]],
        harmonic_bounds(ctx),
        [round_m, ah, round_t],
    );
    let set = SetOptions {
        dropped,
        budget,
        float: Float::F32,
        fma: options.fma,
        docs: [
            &docs32[0],
            &docs32[1],
            &docs32[2],
            "`(M_s(q), H_s(q, q̇))` in single precision, with the bounds of `mass_matrix` and `h_vector`.",
            "`G_s(q)` in single precision; `|G_i − G_s,i| ≤ GRAVITY_ERROR_BOUND[i]` over the box, f32 rounding included.",
        ],
        derivative_docs: [
            "`(∂Γ_s/∂q, ∂Γ_s/∂q̇)` in single precision: `torque_derivatives` of the top level, each entry within `TORQUE_DERIVATIVES_ERROR_BOUND` over the box, f32 rounding included.",
            "`∂G_s/∂q` in single precision: `gravity_derivative` of the top level, each entry within `GRAVITY_DERIVATIVE_ERROR_BOUND` over the box, f32 rounding included.",
        ],
        simplified_friction: true,
    };
    let reduced = recursive_set(ctx, removal, &set);
    let chosen = pick_forms(options.form, &harmonic32, &reduced);
    let fused = fused_of(&chosen, &reduced, Float::F32, dof);
    F32Plan {
        reduced,
        chosen,
        fused,
    }
}

/// The top-level candidates by `form`: harmonic, recursive, or per function the cheaper one
/// within the harmonic form's bounds.
pub(super) fn pick_forms(
    form: forms::Form,
    harmonic: &[forms::Function; 3],
    recursive: &RecursiveSet,
) -> [forms::Function; 3] {
    let r = [
        &recursive.mass_matrix,
        &recursive.h_vector,
        &recursive.torque,
    ];
    std::array::from_fn(|k| match (form, recursive.budget_of(k)) {
        (forms::Form::Harmonic, _) => harmonic[k].clone(),
        (forms::Form::Recursive, _) => r[k].clone(),
        // within a budget: the pruned function (within it by construction), or the harmonic
        // form where it is cheaper and within it too
        (forms::Form::Auto, Some(budget)) => forms::choose(&[r[k], &harmonic[k]], &budget).clone(),
        (forms::Form::Auto, None) => {
            forms::choose(&[&harmonic[k], r[k]], &harmonic[k].bounds).clone()
        }
    })
}

/// The fused `mass_matrix_and_h_vector`: one recursive body when both functions took the
/// recursive form, otherwise the two calls.
pub(super) fn fused_of(
    chosen: &[forms::Function; 3],
    recursive: &RecursiveSet,
    float: Float,
    dof: usize,
) -> forms::Function {
    if chosen[0].form == FunctionForm::Recursive && chosen[1].form == FunctionForm::Recursive {
        recursive.mass_matrix_and_h_vector.clone()
    } else {
        let mut ops = chosen[0].ops;
        ops += chosen[1].ops;
        let mut bounds = chosen[0].bounds.clone();
        bounds.extend(&chosen[1].bounds);
        let mut rounding = chosen[0].rounding.clone();
        rounding.extend(&chosen[1].rounding);
        forms::Function {
            form: chosen[0].form,
            code: fused_by_calls(float, dof, false),
            ops,
            bounds,
            rounding,
            graph: None,
        }
    }
}
