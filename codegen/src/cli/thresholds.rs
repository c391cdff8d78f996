//! Options shared by the simplification subcommands, and the run they all start with.

use std::path::Path;

use crate::emit::{Amount, ErrorBudget};
use crate::params::BaseModel;
use crate::pipeline::{simplify_file, Options, ThresholdNames};
use crate::robot::Robot;
use crate::simplify::{Reference, Simplified};
use crate::Error;

#[derive(Debug, Clone, clap::Args)]
pub struct BoxArgs {
    /// The map g of Eq. (16): max (the paper's), sum or rms of the varying terms' norms.
    #[arg(long, default_value_t = Options::default().g)]
    pub g: Reference,
    /// What one term of H holds: paper (the rule of docs/design.md, the default) or velocity (one term
    /// per frequency and velocity monomial, which lets small couplings go).
    #[arg(long, default_value_t = Options::default().split)]
    pub split: crate::harmonic::Split,
    /// A named box of the robot file (default: the workspace box).
    #[arg(long = "box", value_name = "NAME")]
    pub box_name: Option<String>,
}

pub use crate::pipeline::check_fraction_option;

/// The thresholds of steps 2 and 3, declared once for every subcommand that simplifies, with
/// the defaults of `crate::pipeline::Options` (what `generate` emits). The paper's
/// Section III figures: `--kt 0.05 --kp 0.05`.
#[derive(Debug, Clone, clap::Args)]
pub struct ThresholdArgs {
    /// Step 2 threshold k_t (Eq. 16), a fraction: 0.03 is 3 % (the paper's Section IV; its
    /// Section III uses 0.05).
    #[arg(long, default_value_t = Options::DEFAULT_KT)]
    pub kt: f64,
    /// Step 3 threshold k_p (Eq. 17), a fraction (Section IV: 0.01; Section III: 0.05).
    #[arg(long, default_value_t = Options::DEFAULT_KP)]
    pub kp: f64,
}

impl ThresholdArgs {
    /// The options of the pipeline these arguments and `boxes` describe.
    pub fn options(&self, boxes: &BoxArgs) -> Options {
        Options {
            kt: self.kt,
            kp: self.kp,
            g: boxes.g,
            split: boxes.split,
            box_name: boxes.box_name.clone(),
            ..Options::default()
        }
    }
}

/// The error budget of the recursive form (`generate`, `simplify`, `report`).
#[derive(Debug, Clone, clap::Args)]
pub struct BudgetArgs {
    /// Error budget of `torque`, proven over the box: a percentage of each joint's largest
    /// |Γ_i| (`1%`), N·m (N) at every joint (`20`), or per joint (`20,20,10,5,2,1`). The
    /// recursive form is pruned to the cheapest code found within it.
    #[arg(long, value_name = "BUDGET")]
    pub budget: Option<Amount>,
    /// Error budget of `mass_matrix` (a percentage of each entry's largest |M_ij|, or kg·m²);
    /// without it `mass_matrix` is emitted as without a budget.
    #[arg(long, value_name = "BUDGET", requires = "budget")]
    pub budget_m: Option<Amount>,
    /// Error budget of `h_vector`, as `--budget`.
    #[arg(long, value_name = "BUDGET", requires = "budget")]
    pub budget_h: Option<Amount>,
}

impl BudgetArgs {
    pub fn error_budget(&self) -> Option<ErrorBudget> {
        self.budget
            .clone()
            .map(|torque| ErrorBudget::new(torque, self.budget_m.clone(), self.budget_h.clone()))
    }
}

/// Loads the robot and its base model and simplifies it over the chosen box: the pipeline's
/// own stages, with the options as `--kt`, `--kp` and `--box` name them.
pub fn run_simplification(
    robot_path: &Path,
    thresholds: &ThresholdArgs,
    args: &BoxArgs,
) -> Result<(Robot, BaseModel, Simplified), Error> {
    let s = simplify_file(
        robot_path,
        &thresholds.options(args),
        ThresholdNames::COMMAND_LINE,
    )?;
    super::print_warnings(robot_path, &s.robot.notes);
    Ok((s.robot, s.base, s.simplified))
}

/// The chosen box, or an error naming `--box`.
pub fn chosen_box<'a>(
    robot: &'a Robot,
    name: Option<&str>,
) -> Result<(String, &'a crate::robot::StateBox), Error> {
    crate::pipeline::named_box(robot, name, "--box")
}
