//! Code emission: the simplified (and optionally the full) model as a `no_std` Rust module
//! of flat, straight-line functions, rendered with syn/quote/prettyplease.
//!
//! A module is planned, then rendered. [`emit_with_budget`] registers the base parameters
//! in the constants table, asks `plan.rs` for every decision, and hands the plan to
//! `render.rs`, which writes the items and assembles the files (`assemble.rs`). Where each
//! decision is made:
//!
//! - which of step 3's negligible parameters each recursive function drops, and what that
//!   costs per output: `simplify::drop` (`Dropped::negligible`);
//! - the pruning to an error budget: `recursive_set.rs`, `Set::budgeted`;
//! - the form of `mass_matrix`, `h_vector` and `torque`: `plan.rs`, `pick_forms` (by
//!   [`Form`]; `auto` through `forms::choose`), and the fused pair's in `fused_of`;
//! - the form of `gravity`: `plan.rs`, `gravity_plan`; of `with_params`' functions:
//!   `with_params_plan`; of `mod f32`'s: `f32_plan`;
//! - the bounds a module states: the chosen functions' in the plan, and `mod f32`'s
//!   rounding added in `f32.rs`.
//!
//! The renderers (`render.rs`, `submodules.rs`, `f32.rs`) read the plan and choose nothing.

mod assemble;
mod box_tests;
pub(crate) mod budget;
mod christoffel;
pub(crate) mod constants;
mod context;
mod derivatives;
mod emitted;
mod f32;
mod f32_box;
pub(crate) mod forms;
mod forward;
mod forward_bound;
mod friction;
mod functions;
pub(crate) mod graph;
mod harmonic_fns;
mod header;
pub(crate) mod ir;
mod kernel;
mod lanes;
mod lanes_support;
mod literals;
mod lower;
mod plan;
pub(crate) mod recursive;
mod recursive_set;
pub mod regressor;
mod render;
mod runtime;
mod submodules;
mod trig;
mod wrench;

pub use assemble::Files;
pub use budget::{Amount, BudgetResult, ErrorBudget};
pub use context::Context;
pub use derivatives::{DerivativeForm, DerivativeSummary};

/// What the top level's derivatives would take, leave out and bound, without emitting the
/// module (what `simplify` reports).
pub fn derivative_summary(ctx: &Context, fma: bool) -> DerivativeSummary {
    recursive_set::top_derivatives(ctx, fma)
}
pub use emitted::{Emitted, OpReport};
#[cfg(feature = "cli")]
pub(crate) use forms::GraphFn;
pub use forms::{Form, FunctionForm};
pub use ir::Ops;
pub use lanes::MAX_LANES;
pub use lower::F32_SINCOS_ERROR;
pub use wrench::ToolJacobian;

// what the header reads (`header.rs` imports this module's names)
use crate::params::BaseModel;
use crate::robot::Robot;
use crate::simplify::Simplified;

/// Which optional parts to emit (build from [`Default`], then set fields).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct EmitOptions {
    /// Also emit the exact model in harmonic form in `mod full`; off by default.
    pub full: bool,
    /// Emit `coriolis_matrix` (harmonic form, as large as the full model's `H`: the pipeline
    /// turns it off above `pipeline::FULL_MODEL_TERM_LIMIT` terms).
    pub coriolis: bool,
    /// Also emit single-precision versions in `mod f32`.
    pub f32: bool,
    /// The form of the top-level functions.
    pub form: Form,
    /// Write a product that only one sum reads as the kernel's `mul_add` (one fused multiply-add
    /// where the build targets FMA, `a * b + c` elsewhere), and emit the kernel's FMA and
    /// AVX2 code; off, the kernel's portable code only.
    pub fma: bool,
    /// Also emit `mod lanes`: the top level's recursive functions over this many states at
    /// once (structure of arrays), and their slice drivers; off (`None`) by default.
    pub lanes: Option<usize>,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            full: false,
            coriolis: true,
            f32: true,
            form: Form::Auto,
            fma: true,
            lanes: None,
        }
    }
}

/// Renders the module of `ctx`.
pub fn emit(ctx: &Context, options: EmitOptions) -> Emitted {
    emit_with_budget(ctx, options, None)
}

/// As [`emit`], the recursive form pruned to `budget` (see [`ErrorBudget`]): the top-level
/// `torque` (and `mass_matrix`, `h_vector` where the budget gives theirs) is the cheapest
/// code found whose bound over the box is proven within it.
pub fn emit_with_budget(
    ctx: &Context,
    options: EmitOptions,
    budget: Option<&ErrorBudget>,
) -> Emitted {
    // every name the code reads is written once, in the module's constants table
    let collect = constants::Collect::start();
    let base = ctx.base;
    for (name, value) in base
        .all_parameter_names()
        .iter()
        .zip(base.all_parameter_values())
    {
        constants::leaf(name, value);
    }
    let plan = plan::plan(ctx, options, budget);
    render::render(ctx, options, budget, &plan, collect)
}
