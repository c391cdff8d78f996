//! The choice of form for each top-level function.

use super::forms::{self, FunctionForm};
use super::harmonic_fns::fused_by_calls;
use super::ir::Float;

/// The top-level candidates by `form`: harmonic, recursive, or per function the cheaper one
/// within the harmonic form's bounds.
pub(super) fn pick_forms(
    form: forms::Form,
    harmonic: &[forms::Function; 3],
    recursive: &forms::RecursiveSet,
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
    recursive: &forms::RecursiveSet,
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
