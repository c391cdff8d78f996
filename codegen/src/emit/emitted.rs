//! What emitting a module returns: its text and files, and what was counted and bounded
//! on the way (operation counts, forms, bounds, the graphs validation evaluates).

use super::assemble;
use super::budget::BudgetResult;
use super::forms::{FunctionForm, GraphFn};
use super::ir::Ops;
use super::regressor;

/// Operation counts of the emitted functions.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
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
pub struct Emitted {
    /// The module in one file, for `include!`.
    pub code: String,
    /// The same as files (`generated/<robot>/`), each text as it appears in `code`.
    pub files: assemble::Files,
    /// Operations of the top-level (simplified) functions, in the chosen forms.
    pub simplified_ops: OpReport,
    /// The form of `mass_matrix`, `h_vector`, `torque`: `harmonic` or `recursive`.
    pub forms: [FunctionForm; 3],
    /// Operations of the exact recursive functions (`mod exact`).
    pub exact_ops: OpReport,
    /// Bounds of the top-level functions (M row-major, H, Γ) and of the harmonic form's,
    /// which `k_t`, `k_p` asked for.
    pub bounds: [Vec<f64>; 3],
    /// The same of `mod harmonic`.
    pub harmonic_bounds: [Vec<f64>; 3],
    /// Operations of the simplified harmonic functions (`mod harmonic`).
    pub harmonic_ops: OpReport,
    /// Operations of the full harmonic functions (`mod full`).
    pub full_ops: Option<OpReport>,
    /// Forms and operations of `mod f32`, when emitted.
    pub f32_forms: [FunctionForm; 3],
    /// Operations of `mod f32`'s functions, when emitted.
    pub f32_ops: Option<OpReport>,
    /// What the top-level `mass_matrix`, `h_vector`, `torque` compute, where they took the
    /// recursive form (`None`: the harmonic form, the simplified model's own), and the same
    /// of `mod exact`: for validation without compiling.
    pub top_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// The same of `mod exact`.
    pub exact_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// What the functions with an error budget reached (empty without a budget).
    pub budget: Vec<BudgetResult>,
    /// The top-level `gravity`: its graph where it took the recursive form (`None`: the
    /// simplified harmonic form), its bound and operations.
    pub gravity_graph: Option<std::sync::Arc<GraphFn>>,
    /// The top-level `gravity`'s bound per joint.
    pub gravity_bound: Vec<f64>,
    /// The top-level `gravity`'s operations.
    pub gravity_ops: Ops,
    /// Operations of `jacobian` (base frame).
    pub jacobian_ops: Ops,
    /// Operations of `regressor` and `regressor_reduced`.
    pub regressor_ops: regressor::RegressorOps,
}
