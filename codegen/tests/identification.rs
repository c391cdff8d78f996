//! The identification loop on the KR500 with friction added: an exciting motion inside the
//! workspace, measurements simulated from the exact model (Newton–Euler, not the regressor)
//! at 1.2 ms, identification by IDIM-WLS through the regressor.
//!
//! - noise-free measurements: every parameter recovered to 1e-6 relative;
//! - torque noise of 1.5 % of each joint's range and a 2^20-count encoder, three seeds: every
//!   identified value within 3σ of the truth;
//! - the reduced set (negligible parameters left out) identifies the kept ones;
//! - `dynsimp identify` on bad files: each class of error, and nothing written.

use std::path::Path;
use std::process::Command;

use dynsimp_codegen::emit::regressor::{ExactTorque, Regressor};
use dynsimp_codegen::params::BaseModel;
use dynsimp_codegen::pipeline;
use dynsimp_codegen::robot::Robot;
use dynsimp_codegen::test_support::identify::{exciting_motion, ExcitationOptions};
use dynsimp_codegen::test_support::identify::{
    identify, simulate, FilterOptions, Identification, Noise,
};
use dynsimp_codegen::test_support::trajectory::{Synthesis, Trajectory};

const KR500: &str = "../robots/kuka_kr500_2mt.toml";

mod common;
use common::kr500_friction::kr500_with_friction;
use common::scratch;

/// The exciting motion of the workspace that `dynsimp trajectory --exciting` gives (default
/// optimiser settings, seed 2014), sampled at 1.2 ms for `duration` seconds.
fn motion(robot: &Robot, regressor: &Regressor, duration: f64) -> Trajectory {
    let spec = Synthesis {
        duration,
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
    e.motion
        .sample(spec.sample_period, duration)
        .expect("samples")
}

fn run(
    robot: &Robot,
    base: &BaseModel,
    traj: &Trajectory,
    noise: &Noise,
    keep: &[usize],
) -> Identification {
    let regressor = Regressor::new(robot, base);
    let exact = ExactTorque::new(robot, base);
    let torque = |q: &[f64], qd: &[f64], qdd: &[f64], t: &mut [f64]| exact.eval_into(q, qd, qdd, t);
    let m = simulate(&traj.t, &traj.q, &traj.qd, &traj.qdd, &torque, noise, false);
    let kept = regressor.keeping(robot, keep);
    let columns = |q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]| kept.eval_into(q, qd, qdd, w);
    let names: Vec<String> = keep
        .iter()
        .map(|&c| regressor.columns.names[c].clone())
        .collect();
    identify(
        &m,
        Path::new("(simulated)"),
        &columns,
        &names,
        &FilterOptions::default(),
    )
    .expect("identifies")
}

#[test]
fn noise_free_measurements_give_the_truth() {
    let (robot, base) = kr500_with_friction();
    let regressor = Regressor::new(&robot, &base);
    let truth = regressor.columns.values.clone();
    let traj = motion(&robot, &regressor, 40.0);
    let all: Vec<usize> = (0..truth.len()).collect();
    let id = run(&robot, &base, &traj, &Noise::default(), &all);
    let scale = truth.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (k, name) in id.names.iter().enumerate() {
        let err = (id.values[k] - truth[k]).abs();
        // relative to the value; for parameters a thousand times smaller than the largest
        // (zero ones among them), relative to a thousandth of the largest
        let allowed = 1e-6 * truth[k].abs().max(1e-3 * scale);
        assert!(
            err <= allowed,
            "{name}: {} against {} (error {err:e})",
            id.values[k],
            truth[k]
        );
    }
}

#[test]
fn noisy_measurements_give_the_truth_within_three_sigma() {
    let (robot, base) = kr500_with_friction();
    let regressor = Regressor::new(&robot, &base);
    let truth = regressor.columns.values.clone();
    let traj = motion(&robot, &regressor, 60.0);
    let all: Vec<usize> = (0..truth.len()).collect();
    for seed in [1, 2, 3] {
        let noise = Noise {
            torque_fraction: 0.015,
            encoder_counts_per_rev: Some(f64::from(1u32 << 20)),
            seed,
        };
        let id = run(&robot, &base, &traj, &noise, &all);
        let mut worst = (0.0f64, String::new());
        for (k, name) in id.names.iter().enumerate() {
            let z = (id.values[k] - truth[k]).abs() / id.std_dev[k];
            if z > worst.0 {
                worst = (z, name.clone());
            }
            assert!(
                z <= 3.0,
                "seed {seed}: {name} = {} ± {} against {} ({z:.2} σ)",
                id.values[k],
                id.std_dev[k],
                truth[k]
            );
        }
        eprintln!(
            "seed {seed}: worst {:.2} σ ({}), condition number {:.1}",
            worst.0, worst.1, id.condition_number_scaled
        );
    }
}

/// Noise-free, the reduced set fits the torques no worse than its true values would: the
/// least-squares residual (weighted as `identify` weights it) is at most the torque of the
/// parameters left out, which is what the true kept values leave.
#[test]
fn reduced_set_fits_as_well_as_its_true_values() {
    let (robot, base) = kr500_with_friction();
    let regressor = Regressor::new(&robot, &base);
    let truth = regressor.columns.values.clone();
    let s = dynsimp_codegen::simplify::simplify(
        &base,
        &robot.workspace,
        "workspace",
        pipeline::Options::default()
            .thresholds(pipeline::ThresholdNames::OPTIONS)
            .expect("thresholds"),
    );
    let keep = regressor.columns.reduced(&s);
    assert!(keep.len() < truth.len(), "some parameters are negligible");
    let traj = motion(&robot, &regressor, 40.0);
    let id = run(&robot, &base, &traj, &Noise::default(), &keep);
    assert_eq!(id.names.len(), keep.len());
    // the torque of the left-out parameters along the motion, per joint (RMS)
    let (dof, nb) = (robot.dof(), truth.len());
    let mut w = vec![0.0; dof * nb];
    let mut left = vec![0.0; dof];
    for k in 0..traj.len() {
        regressor.eval_into(&traj.q[k], &traj.qd[k], &traj.qdd[k], &mut w);
        for (i, l) in left.iter_mut().enumerate() {
            let d: f64 = (0..nb)
                .filter(|c| !keep.contains(c))
                .map(|c| w[i * nb + c] * truth[c])
                .sum();
            *l += d * d / traj.len() as f64;
        }
    }
    let weighted = |rms2: &dyn Fn(usize) -> f64| -> f64 {
        (0..dof).map(|j| rms2(j) / id.joint_sigma[j].powi(2)).sum()
    };
    let fit = weighted(&|j| id.residual_rms[j].powi(2));
    let true_values = weighted(&|j| left[j]);
    assert!(fit > 0.0, "the left-out parameters leave a residual");
    // 5 %: the residual is taken over the filtered, decimated samples, the torque of the
    // left-out parameters over all of them
    assert!(
        fit <= 1.05 * true_values,
        "weighted residual {fit:e} against {true_values:e}"
    );
}

fn dynsimp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dynsimp"))
}

/// Each class of bad measurements file gives its error, names the place, and writes nothing.
#[test]
fn bad_data_gives_its_error_and_writes_nothing() {
    let dir = scratch("bad");
    let header = "t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6";
    let row = |t: f64, x: &str| format!("{t},0.1,0.2,0.3,0.4,0.5,{x},1,2,3,4,5,6");
    let good_rows: Vec<String> = (0..3000).map(|i| row(i as f64 * 0.0012, "0.6")).collect();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "nan",
            format!("{header}\n{}\n{}\n", good_rows[0], row(0.0012, "NaN")),
            "row 3",
        ),
        (
            "columns",
            format!("{header}\n{}\n0.0012,1,2,3\n", good_rows[0]),
            "row 3",
        ),
        ("header", format!("t,q1,q2\n{}\n", good_rows[0]), "header"),
        (
            "few",
            format!("{header}\n{}\n", good_rows[..20].join("\n")),
            "samples",
        ),
        (
            "constant motion",
            format!("{header}\n{}\n", good_rows.join("\n")),
            "excitation",
        ),
    ];
    for (what, text, expected) in cases {
        let data = dir.join(format!("{}.csv", what.replace(' ', "_")));
        std::fs::write(&data, text).expect("write data");
        let out = dir.join(format!("{}_id.toml", what.replace(' ', "_")));
        let o = dynsimp()
            .args(["identify", KR500, "--data"])
            .arg(&data)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{what}: {err}");
        assert!(
            err.contains(&*data.to_string_lossy()),
            "{what}: names the file: {err}"
        );
        assert!(
            err.contains(expected),
            "{what}: {expected} expected in: {err}"
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(!out.exists(), "{what}: wrote {}", out.display());
    }
}

/// The loop through the command line: trajectory --exciting, simulate, identify --out, and
/// the identified file generates.
#[test]
fn command_line_loop_writes_a_robot_file_that_generates() {
    let dir = scratch("loop");
    let puma = "../robots/puma560.toml";
    let (traj, data, id_file) = (
        dir.join("t.csv"),
        dir.join("d.csv"),
        dir.join("puma_id.toml"),
    );
    let ok = |c: &mut Command| {
        let o = c.output().expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    ok(dynsimp()
        .args([
            "trajectory",
            puma,
            "--exciting",
            "--evaluations",
            "100",
            "--duration",
            "30",
            "--out",
        ])
        .arg(&traj));
    ok(dynsimp()
        .args(["simulate", puma, "--torque-noise", "0.01", "--trajectory"])
        .arg(&traj)
        .arg("--out")
        .arg(&data));
    let o = ok(dynsimp()
        .args(["identify", puma, "--json", "--data"])
        .arg(&data)
        .arg("--out")
        .arg(&id_file));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let params = json["parameters"].as_array().expect("parameters");
    assert_eq!(params.len(), 54);
    // the PUMA's ZZ1R is well excited: within 1 % of the file's value
    let zz1r = params.iter().find(|p| p["name"] == "ZZ1R").expect("ZZ1R");
    let (v, f) = (
        zz1r["value"].as_f64().unwrap(),
        zz1r["file_value"].as_f64().unwrap(),
    );
    assert!((v - f).abs() <= 0.01 * f.abs(), "ZZ1R {v} against {f}");
    let text = std::fs::read_to_string(&id_file).expect("robot file written");
    assert!(
        text.starts_with("# Identified by dynsimp identify"),
        "{text}"
    );
    assert!(text.contains("[base_parameters]"));
    let out_dir = dir.join("generated");
    ok(dynsimp()
        .args(["generate"])
        .arg(&id_file)
        .arg("--out-dir")
        .arg(&out_dir));
    assert!(out_dir.join("puma560").join("mod.rs").exists());
}
