//! `dynsimp simplify ROBOT --kt K --kp K`: term counts before → after, negligible
//! parameters and guaranteed error bounds.

use std::io::Write;
use std::path::PathBuf;

use crate::emit::{
    derivative_summary, emit_with_budget, BudgetResult, Context, DerivativeSummary, EmitOptions,
    ErrorBudget,
};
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

/// The summary, the top level's derivatives and, with a budget, what each function reached.
#[derive(serde::Serialize)]
struct Report<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    derivatives: &'a DerivativeSummary,
    #[serde(skip_serializing_if = "Option::is_none")]
    budget: Option<&'a [BudgetResult]>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let (robot, base, s) = run_simplification(&args.robot, &args.thresholds, &args.boxes)?;
    let report = summary(&robot.name, &base, &s);
    let budget = match args.budget.error_budget() {
        Some(b) => budget_results(&robot, &base, &s, &b)?,
        None => Vec::new(),
    };
    let derivatives = derivative_summary(&Context::new(&robot, &base, &s), true);
    if args.json {
        emit_json(
            out,
            &Report {
                summary: &report,
                derivatives: &derivatives,
                budget: args.budget.budget.is_some().then_some(&budget[..]),
            },
        )
    } else {
        let mut text = report.text();
        text.push_str(&derivatives.text());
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
