//! The paper's claim about identification, measured: "the identified inertia parameters will
//! be more precise as the negligible inertia parameters are removed" (its Section IV).
//!
//! The KR500 of `robots/kuka_kr500_2mt.toml`, its parameters taken as the truth, friction
//! added (estimated values: the file has none), is simulated with the exact model
//! (Newton–Euler) along an exciting motion of its workspace (`dynsimp trajectory
//! --exciting`) sampled at 1.2 ms; torque noise of 1.5 % of each joint's range and a 2^20
//! count encoder are added. The parameters are identified by IDIM-WLS twice: with every base
//! parameter, and with the reduced set (the parameters negligible for the torque over the
//! workspace at k_t = 3 %, k_p = 1 % left out). For each seed it prints the condition
//! numbers, %σ, the errors to the truth and the torque prediction error on a second motion.
//!
//! `cargo run --release -p dynsimp-codegen --example identification_claim [-- SEEDS DURATION]`
//! (default: 10 seeds, 60 s).

use std::path::Path;

use dynsimp_codegen::emit::regressor::{Column, ExactTorque, Regressor};
use dynsimp_codegen::params::BaseModel;
use dynsimp_codegen::pipeline;
use dynsimp_codegen::robot::Robot;
use dynsimp_codegen::test_support::identify::{exciting_motion, ExcitationOptions};
use dynsimp_codegen::test_support::identify::{
    identify, simulate, FilterOptions, Identification, Noise,
};
use dynsimp_codegen::test_support::trajectory::{Synthesis, Trajectory};

#[path = "../tests/common/kr500_friction.rs"]
mod kr500_friction;
use kr500_friction::kr500_with_friction;

fn motion(robot: &Robot, regressor: &Regressor, duration: f64, seed: u64) -> (Trajectory, f64) {
    let spec = Synthesis {
        duration,
        seed,
        ..Synthesis::default()
    };
    let e = exciting_motion(
        regressor,
        &robot.workspace,
        &spec,
        &robot.source,
        "workspace",
        &ExcitationOptions::default(),
    )
    .expect("exciting motion");
    (
        e.motion
            .sample(spec.sample_period, duration)
            .expect("samples"),
        e.condition_number,
    )
}

struct Run {
    id: Identification,
    /// RMS over the joints and samples of the second motion of `Γ_true − W χ̂` (N·m).
    prediction_rms: f64,
}

fn identify_set(
    robot: &Robot,
    base: &BaseModel,
    traj: &Trajectory,
    check: &Trajectory,
    noise: &Noise,
    keep: &[usize],
) -> Run {
    let regressor = Regressor::new(robot, base);
    let exact = ExactTorque::new(robot, base);
    let torque = |q: &[f64], qd: &[f64], qdd: &[f64], t: &mut [f64]| exact.eval_into(q, qd, qdd, t);
    let m = simulate(&traj.t, &traj.q, &traj.qd, &traj.qdd, &torque, noise, false);
    let nb = regressor.columns.names.len();
    let dof = robot.dof();
    let kept = regressor.keeping(robot, keep);
    let columns = |q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]| kept.eval_into(q, qd, qdd, w);
    let names: Vec<String> = keep
        .iter()
        .map(|&c| regressor.columns.names[c].clone())
        .collect();
    let id = identify(
        &m,
        Path::new("(simulated)"),
        &columns,
        &names,
        &FilterOptions::default(),
    )
    .expect("identifies");
    let mut chi = vec![0.0; nb];
    for (k, &c) in keep.iter().enumerate() {
        chi[c] = id.values[k];
    }
    let (mut sum, mut count) = (0.0, 0usize);
    let mut w = vec![0.0; dof * nb];
    let mut t = vec![0.0; dof];
    for s in (0..check.len()).step_by(10) {
        regressor.eval_into(&check.q[s], &check.qd[s], &check.qdd[s], &mut w);
        exact.eval_into(&check.q[s], &check.qd[s], &check.qdd[s], &mut t);
        for i in 0..dof {
            let p: f64 = (0..nb).map(|c| w[i * nb + c] * chi[c]).sum();
            sum += (t[i] - p).powi(2);
            count += 1;
        }
    }
    Run {
        id,
        prediction_rms: (sum / count as f64).sqrt(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(10);
    let duration: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let (robot, base) = kr500_with_friction();
    let regressor = Regressor::new(&robot, &base);
    let truth = regressor.columns.values.clone();
    let names = regressor.columns.names.clone();
    let s = dynsimp_codegen::simplify::simplify(
        &base,
        &robot.workspace,
        "workspace",
        pipeline::Options::default()
            .thresholds(pipeline::ThresholdNames::OPTIONS)
            .expect("thresholds"),
    );
    let reduced = regressor.columns.reduced(&s);
    let all: Vec<usize> = (0..names.len()).collect();
    // the negligible inertial parameters left out, every friction parameter kept
    let inertial_reduced: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&c| {
            reduced.contains(&c) || matches!(regressor.columns.kinds[c], Column::Friction(..))
        })
        .collect();
    let left_out: Vec<&str> = all
        .iter()
        .filter(|c| !reduced.contains(c))
        .map(|&c| names[c].as_str())
        .collect();
    println!(
        "KR500 + friction: {} parameters, reduced set {} (left out: {})",
        names.len(),
        reduced.len(),
        left_out.join(" ")
    );
    let (traj, cond) = motion(&robot, &regressor, duration, 2014);
    let (check, _) = motion(&robot, &regressor, 20.0, 7);
    println!("exciting motion: {duration} s at 1.2 ms, column-scaled condition number {cond:.1}");
    let exact = ExactTorque::new(&robot, &base);
    let mut t = vec![0.0; robot.dof()];
    let mut sum = vec![0.0; robot.dof()];
    for s in 0..check.len() {
        exact.eval_into(&check.q[s], &check.qd[s], &check.qdd[s], &mut t);
        for (a, x) in sum.iter_mut().zip(&t) {
            *a += x * x / check.len() as f64;
        }
    }
    let rms: Vec<String> = sum.iter().map(|x| format!("{:.0}", x.sqrt())).collect();
    println!(
        "check motion (20 s, another seed): torque RMS per joint {} N·m",
        rms.join(", ")
    );
    println!(
        "\n| seed | set | cond (scaled) | median %σ of kept | max |error|/σ | median error of kept (%) | prediction RMS (N·m) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut zs = Vec::new();
    for seed in 1..=seeds {
        let noise = Noise {
            torque_fraction: 0.015,
            encoder_counts_per_rev: Some(f64::from(1u32 << 20)),
            seed,
        };
        for (label, keep) in [
            ("all", &all),
            ("reduced, friction kept", &inertial_reduced),
            ("reduced", &reduced),
        ] {
            let r = identify_set(&robot, &base, &traj, &check, &noise, keep);
            // statistics over the parameters both sets identify, with a value that matters
            let mut pct = Vec::new();
            let mut rel = Vec::new();
            let mut zmax: f64 = 0.0;
            for (k, &c) in keep.iter().enumerate() {
                let z = (r.id.values[k] - truth[c]).abs() / r.id.std_dev[k];
                zmax = zmax.max(z);
                if label == "all" {
                    zs.push(z);
                }
                if reduced.contains(&c) && truth[c].abs() > 0.0 {
                    pct.push(r.id.relative_std_percent[k]);
                    rel.push(((r.id.values[k] - truth[c]) / truth[c]).powi(2));
                }
            }
            pct.sort_by(f64::total_cmp);
            let median = pct.get(pct.len() / 2).copied().unwrap_or(f64::NAN);
            rel.sort_by(f64::total_cmp);
            let median_rel = rel.get(rel.len() / 2).map_or(f64::NAN, |x| x.sqrt());
            println!(
                "| {seed} | {label} | {:.1} | {median:.3} | {zmax:.2} | {:.3} | {:.3} |",
                r.id.condition_number_scaled,
                100.0 * median_rel,
                r.prediction_rms
            );
        }
    }
    let n = zs.len() as f64;
    let over3 = zs.iter().filter(|&&z| z > 3.0).count();
    let rms_z = (zs.iter().map(|z| z * z).sum::<f64>() / n).sqrt();
    println!(
        "\nall parameters, {} estimates: RMS of (error / σ) {rms_z:.3} (1 if σ is honest), {over3} beyond 3σ ({:.2} expected)",
        zs.len(),
        0.0027 * n
    );
}
