//! Validation of every emitted form, not only the paper's: the top-level functions a
//! controller compiles (in whichever form the emitter chose), `mod exact` (zero error, a
//! check of the comparison itself) and `mod harmonic` (the paper's form, for the comparison
//! with its figures). A recursive function is evaluated through the expression graph its code
//! is lowered from, so what is measured is what the emitted code computes.

use std::sync::Arc;

use serde::Serialize;

use crate::emit::{Emitted, FunctionForm, GraphFn};
use crate::robot::StateBox;
use crate::trajectory::Trajectory;
use crate::validate::{Evaluation, Series, Validation};

/// One form's errors along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FormValidation {
    /// `top level`, `exact` or `harmonic`.
    pub name: String,
    /// The form of `mass_matrix`, `h_vector`, `torque` (`recursive` or `harmonic`).
    pub forms: [String; 3],
    /// Operations (mul + add) of `mass_matrix`, `h_vector`, `torque`.
    pub ops: [usize; 3],
    /// The form's errors along the trajectory.
    pub validation: Validation,
}

/// The series of `harmonic` with, for each of `M`, `H`, `Γ` that has a graph, the graph's
/// values along `traj` instead (the full model's values kept).
fn replaced(
    harmonic: &Evaluation,
    graphs: &[Option<Arc<GraphFn>>; 3],
    traj: &Trajectory,
) -> Evaluation {
    let mut e = harmonic.clone();
    let none: Vec<f64> = Vec::new();
    for (k, graph) in graphs.iter().enumerate() {
        let Some(g) = graph else { continue };
        let values: Vec<Vec<f64>> = (0..traj.len())
            .map(|t| match k {
                0 => g.eval(&traj.q[t], &none, &none),
                1 => g.eval(&traj.q[t], &traj.qd[t], &none),
                _ => g.eval(&traj.q[t], &traj.qd[t], &traj.qdd[t]),
            })
            .collect();
        let series: &mut Vec<Series> = match k {
            0 => &mut e.m,
            1 => &mut e.h,
            _ => &mut e.tau,
        };
        for (c, s) in series.iter_mut().enumerate() {
            s.simplified = values.iter().map(|v| v[c]).collect();
        }
    }
    e
}

/// `M` bounds (row-major, full matrix) as the lower triangle of the validation.
fn lower_triangle(full: &[f64], dof: usize) -> Vec<f64> {
    (0..dof)
        .flat_map(|i| (0..=i).map(move |j| full[i * dof + j]))
        .collect()
}

/// What the top-level functions compute along `traj`, next to the full model; `harmonic`
/// is the evaluation of the simplified harmonic model.
pub fn top_level_evaluation(
    emitted: &Emitted,
    harmonic: &Evaluation,
    traj: &Trajectory,
) -> Evaluation {
    replaced(harmonic, &emitted.top_graphs, traj)
}

/// The top level (`top`, from [`top_level_evaluation`]), `exact` and `harmonic`, in that
/// order. `harmonic` is the evaluation of the simplified harmonic model, and
/// `harmonic_validation` its validation.
pub fn validate_forms(
    emitted: &Emitted,
    top: &Evaluation,
    harmonic: &Evaluation,
    harmonic_validation: &Validation,
    state_box: &StateBox,
    traj: &Trajectory,
) -> Vec<FormValidation> {
    let dof = harmonic.dof;
    let m_top = lower_triangle(&emitted.bounds[0], dof);
    let top_v = Validation::with_bounds(
        top,
        [&m_top, &emitted.bounds[1], &emitted.bounds[2]],
        state_box,
        traj,
    );
    let exact = replaced(harmonic, &emitted.exact_graphs, traj);
    let zeros = |n: usize| vec![0.0; n];
    let exact_v = Validation::with_bounds(
        &exact,
        [&zeros(dof * (dof + 1) / 2), &zeros(dof), &zeros(dof)],
        state_box,
        traj,
    );
    let ops =
        |o: &crate::emit::OpReport| [o.mass_matrix.total(), o.h_vector.total(), o.torque.total()];
    let names = |f: [FunctionForm; 3]| f.map(|x| x.to_string());
    vec![
        FormValidation {
            name: "top level".into(),
            forms: names(emitted.forms),
            ops: ops(&emitted.simplified_ops),
            validation: top_v,
        },
        FormValidation {
            name: "exact".into(),
            forms: names([FunctionForm::Recursive; 3]),
            ops: ops(&emitted.exact_ops),
            validation: exact_v,
        },
        FormValidation {
            name: "harmonic".into(),
            forms: names([FunctionForm::Harmonic; 3]),
            ops: ops(&emitted.harmonic_ops),
            validation: harmonic_validation.clone(),
        },
    ]
}
