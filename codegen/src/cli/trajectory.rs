//! `dynsimp trajectory ROBOT [--box NAME --period 0.0012 --duration 10] [--exciting] --out
//! FILE.csv`: a smooth periodic motion inside a box (a finite Fourier series, see
//! `crate::trajectory`), as CSV `t,q1..qn,qd1..qdn,qdd1..qddn` in radians; with
//! `--exciting`, the one whose stacked regressor is best conditioned
//! (`crate::identify::excitation`), to run on the robot for identification.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::emit::regressor::Regressor;
use crate::identify::excitation::{exciting_motion, ExcitationOptions};
use crate::trajectory::{synthesize, validation_box, Synthesis, Trajectory};
use crate::{pipeline, Error};

use super::emit;
use super::thresholds::chosen_box;

/// The flags that shape a synthesized motion (shared with `dynsimp report`).
#[derive(Debug, Clone, clap::Args)]
pub struct SynthesisArgs {
    /// Sampling period of the synthesized motion (s); the paper's observer runs at 1.2 ms.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0012)]
    pub period: f64,
    /// Length of the synthesized motion (s).
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub duration: f64,
    /// Base period of the Fourier series (s): the motion repeats after it.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub base_period: f64,
    /// Harmonics per joint.
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// Seed of the Fourier coefficients (same seed, same motion).
    #[arg(long, default_value_t = 2014)]
    pub seed: u64,
}

/// A positive, finite duration given on the command line.
pub fn check_duration(file: &Path, flag: &str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::input(
            file,
            flag,
            format!("{x} is not a positive number of seconds"),
        ))
    }
}

impl SynthesisArgs {
    /// The synthesis the flags ask for, checked.
    pub fn spec(&self, robot: &Path) -> Result<Synthesis, Error> {
        let sample_period = check_duration(robot, "--period", self.period)?;
        let duration = check_duration(robot, "--duration", self.duration)?;
        let base_period = check_duration(robot, "--base-period", self.base_period)?;
        if duration / sample_period > crate::trajectory::MAX_SAMPLES as f64 {
            return Err(Error::input(
                robot,
                "--duration",
                format!(
                    "{duration} s every {sample_period} s is more than {} samples",
                    crate::trajectory::MAX_SAMPLES
                ),
            ));
        }
        if self.harmonics == 0 || self.harmonics > 1000 {
            return Err(Error::input(
                robot,
                "--harmonics",
                format!("{} is not between 1 and 1000", self.harmonics),
            ));
        }
        Ok(Synthesis {
            harmonics: self.harmonics,
            base_period,
            sample_period,
            duration,
            seed: self.seed,
        })
    }
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML).
    pub robot: PathBuf,
    /// The box to stay inside: a named box of the robot file or `workspace` (default: the
    /// motion `dynsimp report` validates with: `fsw_test` within the workspace if the robot
    /// has that box, else the workspace; with --exciting, the workspace).
    #[arg(long = "box", value_name = "NAME")]
    pub box_name: Option<String>,
    #[command(flatten)]
    pub synthesis: SynthesisArgs,
    /// Optimise the motion for identification: the Fourier coefficients that minimise the
    /// condition number of the stacked regressor (columns scaled to unit norm), by a (1+1)
    /// evolution strategy started from the seeded motion; the motion stays inside the box.
    #[arg(long)]
    pub exciting: bool,
    /// With --exciting: candidate motions to evaluate.
    #[arg(long, value_name = "N", default_value_t = ExcitationOptions::default().evaluations)]
    pub evaluations: usize,
    /// The CSV file to write (default: standard output).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let inputs = super::target::robot_inputs(&args.robot);
    let target = match &args.out {
        Some(p) => Some(super::target::checked(
            p,
            "--out",
            super::target::Shape::File,
            &inputs,
        )?),
        None => None,
    };
    let spec = args.synthesis.spec(&args.robot)?;
    let (robot, base) = pipeline::load_base_model(&args.robot)?;
    let (label, b) = match &args.box_name {
        Some(name) => {
            let (label, b) = chosen_box(&robot, Some(name))?;
            (label, b.clone())
        }
        // identification wants all the motion the robot may make
        None if args.exciting => ("workspace".to_string(), robot.workspace.clone()),
        None => validation_box(&robot, &robot.workspace, "workspace"),
    };
    let traj = if args.exciting {
        exciting(args, &robot, &base, &b, &spec, &label)?
    } else {
        synthesize(&b, &spec, &robot.source, &label)?
    };
    match &target {
        Some(path) => {
            traj.write_csv(path)?;
            let _ = writeln!(
                std::io::stderr(),
                "wrote {}: {} samples over {} s inside box {label}",
                path.display(),
                traj.len(),
                traj.duration()
            );
            Ok(())
        }
        None => emit(out, &traj.to_csv()),
    }
}

/// The exciting motion, sampled; its condition number before and after on standard error.
fn exciting(
    args: &Args,
    robot: &crate::robot::Robot,
    base: &crate::params::BaseModel,
    b: &crate::robot::StateBox,
    spec: &Synthesis,
    label: &str,
) -> Result<Trajectory, Error> {
    let regressor = Regressor::new(robot, base);
    let options = ExcitationOptions {
        evaluations: args.evaluations,
        ..ExcitationOptions::default()
    };
    let e = exciting_motion(&regressor, b, spec, &robot.source, label, &options)?;
    let _ = writeln!(
        std::io::stderr(),
        "exciting motion: condition number of the column-scaled regressor {:.4e} \
         (seeded start {:.4e}) after {} candidates, {} columns",
        e.condition_number,
        e.initial_condition_number,
        e.evaluations,
        regressor.columns.names.len()
    );
    e.motion.sample(spec.sample_period, spec.duration)
}
