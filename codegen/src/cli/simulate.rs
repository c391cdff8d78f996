//! `dynsimp simulate ROBOT --trajectory T.csv [--torque-noise 0.015] [--encoder-counts N]
//! --out DATA.csv`: the measurements a robot with exactly this file's parameters would give
//! along a motion (the exact model's torques, friction included, plus noise; positions
//! quantised like an encoder's), in the format `identify --data` reads. For trying the
//! identification loop, and for checking it against known values.

use std::io::Write;
use std::path::PathBuf;

use crate::emit::regressor::ExactTorque;
use crate::identify::{simulate, Noise};
use crate::trajectory::Trajectory;
use crate::{pipeline, Error};

use super::emit;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML): the parameters the measurements are simulated with.
    pub robot: PathBuf,
    /// The motion: CSV `t,q1..qn,qd1..qdn,qdd1..qddn` (what `dynsimp trajectory` writes).
    #[arg(long, value_name = "T.csv")]
    pub trajectory: PathBuf,
    /// Standard deviation of the Gaussian torque noise, as a fraction of each joint's torque
    /// range along the motion (0.015 is 1.5 %).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.0)]
    pub torque_noise: f64,
    /// Encoder counts per revolution: positions are rounded to multiples of 2π / counts
    /// (default: exact positions).
    #[arg(long, value_name = "N")]
    pub encoder_counts: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the (exact) velocities.
    #[arg(long)]
    pub with_velocities: bool,
    /// The CSV file to write (default: standard output).
    #[arg(long, value_name = "DATA.csv")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let mut inputs = super::target::robot_inputs(&args.robot);
    inputs.push(args.trajectory.clone());
    let target = match &args.out {
        Some(p) => Some(super::target::checked(
            p,
            "--out",
            super::target::Shape::File,
            &inputs,
        )?),
        None => None,
    };
    if !(args.torque_noise.is_finite() && (0.0..1.0).contains(&args.torque_noise)) {
        return Err(Error::Option {
            option: "--torque-noise".into(),
            reason: format!("{} is not a fraction in [0, 1)", args.torque_noise),
        });
    }
    if let Some(c) = args.encoder_counts {
        if !(c.is_finite() && c >= 1.0) {
            return Err(Error::Option {
                option: "--encoder-counts".into(),
                reason: format!("{c} is not a count of at least 1"),
            });
        }
    }
    let (robot, base) = pipeline::load_base_model(&args.robot)?;
    let traj = Trajectory::read_csv(&args.trajectory, Some(robot.dof()))?;
    let exact = ExactTorque::new(&robot, &base);
    let torque = |q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]| {
        exact.eval_into(q, qd, qdd, tau);
    };
    let noise = Noise {
        torque_fraction: args.torque_noise,
        encoder_counts_per_rev: args.encoder_counts,
        seed: args.seed,
    };
    let m = simulate(
        &traj.t,
        &traj.q,
        &traj.qd,
        &traj.qdd,
        &torque,
        &noise,
        args.with_velocities,
    );
    match &target {
        Some(path) => {
            m.write_csv(path)?;
            let _ = writeln!(
                std::io::stderr(),
                "wrote {}: {} samples of {}",
                path.display(),
                m.len(),
                robot.name
            );
            Ok(())
        }
        None => emit(out, &m.to_csv()),
    }
}
