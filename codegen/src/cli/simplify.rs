//! `dynsimp simplify ROBOT --kt K --kp K`: term counts before → after, negligible
//! parameters and guaranteed error bounds.

use std::io::Write;
use std::path::PathBuf;

use crate::emit::budget::check;
use crate::emit::{emit_with_budget, BudgetResult, EmitOptions, ErrorBudget};
use crate::params::BaseModel;
use crate::report::summary::{summary, Summary};
use crate::robot::Robot;
use crate::simplify::Simplified;
use crate::Error;

use super::thresholds::{chosen_box, run_simplification, BoxArgs, BudgetArgs, ThresholdArgs};
use super::{emit, emit_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML).
    pub robot: PathBuf,
    #[command(flatten)]
    pub thresholds: ThresholdArgs,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The summary and, with a budget, what each function reached.
#[derive(serde::Serialize)]
struct WithBudget<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    budget: &'a [BudgetResult],
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let (robot, base, s) = run_simplification(&args.robot, &args.thresholds, &args.boxes)?;
    let report = summary(&robot.name, &base, &s);
    let budget = match args.budget.error_budget() {
        Some(b) => budget_results(
            &args.robot,
            &robot,
            &base,
            &s,
            args.boxes.box_name.as_deref(),
            &b,
        )?,
        None => Vec::new(),
    };
    if args.json {
        if args.budget.budget.is_some() {
            emit_json(
                out,
                &WithBudget {
                    summary: &report,
                    budget: &budget,
                },
            )
        } else {
            emit_json(out, &report)
        }
    } else {
        let mut text = report.text();
        for b in &budget {
            text.push_str(&format!(
                "budget of {} ({}): {} operations (exact {}); per output budget ≤ bound reached:\n",
                b.function, b.asked, b.operations, b.exact_operations
            ));
            for (k, (w, r)) in b.budget.iter().zip(&b.bound).enumerate() {
                text.push_str(&format!("  {}: {w:.4} ≥ {r:.4}\n", k + 1));
            }
        }
        emit(out, &text)
    }
}

/// An error naming `--budget` when absolute values do not fit the robot's joints.
pub fn check_budget(
    path: &std::path::Path,
    robot: &Robot,
    budget: &ErrorBudget,
) -> Result<(), Error> {
    for a in [
        Some(&budget.torque),
        budget.mass_matrix.as_ref(),
        budget.h_vector.as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        check(a, robot.dof()).map_err(|e| Error::input(path, "--budget", e))?;
    }
    Ok(())
}

/// Emits the module with `budget` (as `generate` would) and returns what it reached.
pub fn budget_results(
    path: &std::path::Path,
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    box_name: Option<&str>,
    budget: &ErrorBudget,
) -> Result<Vec<BudgetResult>, Error> {
    check_budget(path, robot, budget)?;
    let (_, state_box) = chosen_box(robot, box_name)?;
    let options = EmitOptions {
        full: false,
        f32: false,
        ..EmitOptions::default()
    };
    Ok(emit_with_budget(robot, base, s, state_box, options, Some(budget)).budget)
}
