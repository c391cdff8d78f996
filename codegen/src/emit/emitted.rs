//! What emitting a module returns: its text and files, and what was counted and bounded
//! on the way (operation counts, forms, bounds, the graphs validation evaluates).

use super::assemble;
use super::budget::BudgetResult;
use super::derivatives::DerivativeSummary;
use super::forms::{FunctionForm, GraphFn};
use super::ir::Ops;
use super::regressor;

/// Operation counts of the emitted functions.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct OpReport {
    /// Of `mass_matrix`.
    pub mass_matrix: Ops,
    /// Of `h_vector`.
    pub h_vector: Ops,
    /// Of `torque`.
    pub torque: Ops,
    /// Of `mass_matrix_and_h_vector`.
    pub mass_matrix_and_h_vector: Ops,
}

/// The emitted module and what was counted while emitting it.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Emitted {
    /// The module in one file, for `include!`.
    pub code: String,
    /// The same as files (`generated/<robot>/`), each text as it appears in `code`.
    pub files: assemble::Files,
    /// Operations of the top-level (simplified) functions, in the chosen forms.
    pub(crate) simplified_ops: OpReport,
    /// The form of `mass_matrix`, `h_vector`, `torque`: `harmonic` or `recursive`.
    pub(crate) forms: [FunctionForm; 3],
    /// Operations of the exact recursive functions (`mod exact`).
    pub(crate) exact_ops: OpReport,
    /// Bounds of the top-level functions (M row-major, H, Γ) and of the harmonic form's,
    /// which `k_t`, `k_p` asked for.
    pub(crate) bounds: [Vec<f64>; 3],
    /// The same of `mod harmonic`.
    pub(crate) harmonic_bounds: [Vec<f64>; 3],
    /// Operations of the simplified harmonic functions (`mod harmonic`).
    pub(crate) harmonic_ops: OpReport,
    /// Operations of the full harmonic functions (`mod full`).
    pub(crate) full_ops: Option<OpReport>,
    /// Forms and operations of `mod f32`, when emitted.
    pub(crate) f32_forms: [FunctionForm; 3],
    /// Operations of `mod f32`'s functions, when emitted.
    pub(crate) f32_ops: Option<OpReport>,
    /// What the top-level `mass_matrix`, `h_vector`, `torque` compute, where they took the
    /// recursive form (`None`: the harmonic form, the simplified model's own), and the same
    /// of `mod exact`: for validation without compiling.
    pub(crate) top_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// The same of `mod exact`.
    pub(crate) exact_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// What the functions with an error budget reached (empty without a budget).
    pub(crate) budget: Vec<BudgetResult>,
    /// The top-level `gravity`: its graph where it took the recursive form (`None`: the
    /// simplified harmonic form), its bound and operations.
    // read by the report (the `cli` feature)
    #[cfg_attr(not(feature = "cli"), allow(dead_code))]
    pub(crate) gravity_graph: Option<std::sync::Arc<GraphFn>>,
    /// The top-level `gravity`'s bound per joint.
    pub(crate) gravity_bound: Vec<f64>,
    /// The top-level `gravity`'s operations.
    pub(crate) gravity_ops: Ops,
    /// Operations of `jacobian` (base frame).
    pub(crate) jacobian_ops: Ops,
    /// Operations of `regressor` and `regressor_reduced`.
    pub(crate) regressor_ops: regressor::RegressorOps,
    /// What the top level's derivatives take, leave out and bound.
    pub(crate) derivatives: DerivativeSummary,
    /// What the top level's and `mod exact`'s `torque_derivatives` and `gravity_derivative`
    /// compute (`[top, exact]`, each `[torque, gravity]`).
    pub(crate) derivative_graphs: [[Option<std::sync::Arc<GraphFn>>; 2]; 2],
}

impl Emitted {
    /// Operations of the top-level (simplified) functions, in the forms chosen.
    pub fn simplified_ops(&self) -> &OpReport {
        &self.simplified_ops
    }

    /// The forms of `mass_matrix`, `h_vector`, `torque`.
    pub fn forms(&self) -> [FunctionForm; 3] {
        self.forms
    }

    /// Operations of the exact recursive functions (`mod exact`).
    pub fn exact_ops(&self) -> &OpReport {
        &self.exact_ops
    }

    /// Bounds of the top-level `M` (row-major), `H`, `Γ` in the forms chosen.
    pub fn bounds(&self) -> &[Vec<f64>; 3] {
        &self.bounds
    }

    /// The same of `mod harmonic`, what `k_t`, `k_p` asked for.
    pub fn harmonic_bounds(&self) -> &[Vec<f64>; 3] {
        &self.harmonic_bounds
    }

    /// Operations of `mod harmonic`'s functions.
    pub fn harmonic_ops(&self) -> &OpReport {
        &self.harmonic_ops
    }

    /// Operations of `mod full`'s functions, when emitted.
    pub fn full_ops(&self) -> Option<&OpReport> {
        self.full_ops.as_ref()
    }

    /// The forms of `mod f32`'s `mass_matrix`, `h_vector`, `torque`.
    pub fn f32_forms(&self) -> [FunctionForm; 3] {
        self.f32_forms
    }

    /// Operations of `mod f32`'s functions, when emitted.
    pub fn f32_ops(&self) -> Option<&OpReport> {
        self.f32_ops.as_ref()
    }

    /// What the functions with an error budget reached (empty without a budget).
    pub fn budget(&self) -> &[BudgetResult] {
        &self.budget
    }

    /// The top-level `gravity`'s bound per joint.
    pub fn gravity_bound(&self) -> &[f64] {
        &self.gravity_bound
    }

    /// The top-level `gravity`'s operations.
    pub fn gravity_ops(&self) -> Ops {
        self.gravity_ops
    }

    /// Operations of `jacobian` (base frame).
    pub fn jacobian_ops(&self) -> Ops {
        self.jacobian_ops
    }

    /// Operations of `regressor` and `regressor_reduced`.
    pub fn regressor_ops(&self) -> &regressor::RegressorOps {
        &self.regressor_ops
    }

    /// What the top level's derivatives take, leave out and bound.
    pub fn derivatives(&self) -> &DerivativeSummary {
        &self.derivatives
    }
}
