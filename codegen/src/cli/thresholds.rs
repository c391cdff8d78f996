//! Options shared by the simplification subcommands, and the run they all start with.

use std::path::Path;

use dynsimp_codegen::params::BaseModel;
use dynsimp_codegen::pipeline::load_base_model;
use dynsimp_codegen::robot::Robot;
use dynsimp_codegen::simplify::{simplify, Reference, Simplified, Thresholds};
use dynsimp_codegen::Error;

#[derive(Debug, Clone, clap::Args)]
pub struct BoxArgs {
    /// The map g of Eq. (16): max (the paper's), sum or rms of the varying terms' norms.
    #[arg(long, default_value = "max")]
    pub g: Reference,
    /// What one term of H holds: paper (the rule of docs/design.md, the default) or velocity (one term
    /// per frequency and velocity monomial, which lets small couplings go).
    #[arg(long, default_value = "paper")]
    pub split: dynsimp_codegen::harmonic::Split,
    /// A named box of the robot file (default: the workspace box).
    #[arg(long = "box", value_name = "NAME")]
    pub box_name: Option<String>,
}

pub use dynsimp_codegen::pipeline::check_fraction;

/// Loads the robot and its base model and simplifies it over the chosen box.
pub fn run_simplification(
    robot_path: &Path,
    kt: f64,
    kp: f64,
    args: &BoxArgs,
) -> Result<(Robot, BaseModel, Simplified), Error> {
    let kt = check_fraction(robot_path, "--kt", kt)?;
    let kp = check_fraction(robot_path, "--kp", kp)?;
    let (robot, base) = load_base_model(robot_path)?;
    super::print_warnings(robot_path, &robot.notes);
    let (name, state_box) = chosen_box(&robot, args.box_name.as_deref())?;
    let s = simplify(
        &base,
        state_box,
        &name,
        Thresholds {
            kt,
            kp,
            g: args.g,
            split: args.split,
        },
    );
    dynsimp_codegen::pipeline::check_magnitudes(&robot, &base, &s)?;
    Ok((robot, base, s))
}

/// The chosen box, or an error naming `--box`.
pub fn chosen_box<'a>(
    robot: &'a Robot,
    name: Option<&str>,
) -> Result<(String, &'a dynsimp_codegen::robot::StateBox), Error> {
    dynsimp_codegen::pipeline::state_box(robot, name, "--box")
}
