//! The top level's trade-off: `torque` emitted at a series of error budgets (as
//! `generate --budget` would), each validated along the report's trajectory: its operations,
//! its guaranteed bound, and the errors it makes. What a controller engineer chooses a budget
//! from, as the `k_t, k_p` sweep is what the paper's harmonic form is chosen from.

use crate::emit::{emit_with_budget, Context, EmitOptions, ErrorBudget};
use crate::error::Error;
use crate::params::BaseModel;
use crate::report::forms::top_level_evaluation;
use crate::robot::Robot;
use crate::simplify::Simplified;
use crate::trajectory::Trajectory;
use crate::validate::{Evaluation, Validation};

/// The budgets the report sweeps by default: none (the exact recursion with nothing pruned)
/// up to 5 % of each joint's largest `|Γ_i|` over the box.
pub const DEFAULT_BUDGETS: [&str; 6] = ["0%", "0.1%", "0.5%", "1%", "2%", "5%"];

/// `torque` at one budget.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BudgetPoint {
    /// The budget as given (`1%`).
    pub budget: String,
    /// Operations (mul + add) of the emitted `torque`.
    pub operations: usize,
    /// The guaranteed bound per joint over the box (N·m or N), friction included.
    pub bound: Vec<f64>,
    /// Global `e_RMS(Γ)` along the trajectory (%).
    pub e_rms_percent: f64,
    /// Per joint, the largest `|Γ_i − Γ_s,i|` along the trajectory over the bound (≤ 1 where
    /// the trajectory stays in the box).
    pub error_over_bound: Vec<f64>,
}

/// The sweep, and the exact recursive form's operations for comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BudgetSweep {
    /// One point per budget, in the order given.
    pub points: Vec<BudgetPoint>,
    /// Operations of `exact::torque`.
    pub exact_operations: usize,
}

/// `torque` emitted at each of `budgets` over `s`'s box and validated along `traj`;
/// `harmonic` is the harmonic form's evaluation along it (which holds the full model's
/// values). An unreadable budget is an option error naming `option`.
pub fn budget_sweep(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    harmonic: &Evaluation,
    traj: &Trajectory,
    budgets: &[String],
    option: &str,
) -> Result<BudgetSweep, Error> {
    let options = EmitOptions {
        full: false,
        coriolis: false,
        f32: false,
        ..EmitOptions::default()
    };
    let parsed: Vec<ErrorBudget> = budgets
        .iter()
        .map(|b| {
            b.parse().map_err(|reason: String| Error::Option {
                option: option.to_string(),
                reason: format!("{b}: {reason}"),
            })
        })
        .collect::<Result<_, _>>()?;
    let (dof, state_box) = (s.dof, &s.state_box);
    // the budgets side by side on the cores, each emitted and validated on its own
    let jobs: Vec<(&String, &ErrorBudget)> = budgets.iter().zip(&parsed).collect();
    let runs = crate::parallel::map_in_order(&jobs, |&(asked, b)| {
        let emitted = emit_with_budget(&Context::new(robot, base, s), options, Some(b));
        let top = top_level_evaluation(&emitted, harmonic, traj);
        let m = vec![0.0; dof * (dof + 1) / 2];
        let v = Validation::with_bounds(
            &top,
            [&m, &vec![0.0; dof], &emitted.bounds[2]],
            state_box,
            traj,
        );
        let error_over_bound = v
            .tau
            .iter()
            .map(|c| {
                if c.bound > 0.0 {
                    c.max_error / c.bound
                } else {
                    0.0
                }
            })
            .collect();
        let point = BudgetPoint {
            budget: asked.clone(),
            operations: emitted.simplified_ops.torque.total(),
            bound: emitted.bounds[2].clone(),
            e_rms_percent: v.global.tau,
            error_over_bound,
        };
        (emitted.exact_ops.torque.total(), point)
    });
    let exact_operations = runs.first().map_or(0, |r| r.0);
    let points = runs.into_iter().map(|(_, p)| p).collect();
    Ok(BudgetSweep {
        points,
        exact_operations,
    })
}
