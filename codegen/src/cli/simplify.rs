//! `dynsimp simplify ROBOT --kt K --kp K`: term counts before → after, negligible
//! parameters and guaranteed error bounds.

use std::io::Write;
use std::path::PathBuf;

use crate::emit::{emit_with_budget, BudgetResult, Context, EmitOptions, ErrorBudget};
use crate::params::BaseModel;
use crate::report::summary::{summary, Summary};
use crate::robot::Robot;
use crate::simplify::Simplified;
use crate::Error;

use super::thresholds::{run_simplification, BoxArgs, BudgetArgs, ThresholdArgs};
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
        Some(b) => budget_results(&robot, &base, &s, &b)?,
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

/// An error naming the budget when absolute values do not fit the robot's joints.
pub fn check_budget(robot: &Robot, budget: &ErrorBudget) -> Result<(), Error> {
    budget.check(robot.dof())
}

/// Emits the module with `budget` (as `generate` would) and returns what it reached.
pub fn budget_results(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    budget: &ErrorBudget,
) -> Result<Vec<BudgetResult>, Error> {
    check_budget(robot, budget)?;
    let options = EmitOptions {
        full: false,
        coriolis: false,
        f32: false,
        ..EmitOptions::default()
    };
    let ctx = Context::new(robot, base, s);
    Ok(emit_with_budget(&ctx, options, Some(budget))
        .budget()
        .to_vec())
}
