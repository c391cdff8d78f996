//! The regressor `W(q, q̇, q̈)` of `Γ = W χ` (the graph the emitted `regressor` is lowered
//! from) against the independent numeric reference (RNEA with nalgebra, friction added): the
//! KR500, the PUMA 560, the KR500 on its track (prismatic first axis), the UR5 (URDF), a URDF
//! chain whose first joint is prismatic, and random chains mixing both kinds of joint.

mod common;

use std::path::Path;

use common::chains::random_chain_with;
use common::reference;
use common::{random_state, relative_difference};
use dynsimp_codegen::emit::regressor::{Column, Regressor};
use dynsimp_codegen::params::{base_model, FrictionKind};
use dynsimp_codegen::robot::{JointKind, Robot};
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::SeedableRng;

fn load(path: &str) -> Robot {
    dynsimp_codegen::robot::load(Path::new(path)).expect("robot file")
}

fn regressor_of(robot: &Robot) -> Regressor {
    let model = dynsimp_codegen::model::Model::derive(robot).expect("model");
    let base = base_model(robot, model).expect("base parameters");
    Regressor::new(robot, &base)
}

/// Largest relative difference between `W χ` (χ the file's values) and the reference's
/// `M q̈ + H + F_fr` over `states` random states of the workspace.
fn worst_against_reference(robot: &Robot, states: usize, seed: u64) -> f64 {
    let w = regressor_of(robot);
    let (n, nb) = (robot.dof(), w.columns.names.len());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut row = vec![0.0; n * nb];
    let mut worst: f64 = 0.0;
    for _ in 0..states {
        let (q, qd, qdd) = random_state(robot, &mut rng);
        w.eval_into(&q, &qd, &qdd, &mut row);
        let tau: Vec<f64> = (0..n)
            .map(|i| (0..nb).map(|c| row[i * nb + c] * w.columns.values[c]).sum())
            .collect();
        let want = reference::torque(robot, &q, &qd, &qdd);
        worst = worst.max(relative_difference(&tau, want.as_slice()));
    }
    worst
}

#[test]
fn regressor_times_parameters_is_the_reference_torque() {
    for file in [
        "../robots/kuka_kr500_2mt.toml",
        "../robots/puma560.toml",
        "../robots/kuka_kr500_2mt_track.toml",
        "../robots/ur5.toml",
        "tests/data/lift_arm.toml",
    ] {
        let robot = load(file);
        let err = worst_against_reference(&robot, 300, 14);
        assert!(err < 1e-12, "{file}: relative error {err:e}");
    }
}

#[test]
fn regressor_of_mixed_chains_is_the_reference_torque() {
    use JointKind::{Prismatic as P, Revolute as R};
    for (seed, kinds) in [
        (31, vec![P, R, R, P]),
        (32, vec![R, P, R]),
        (33, vec![R, R, P, R, R]),
    ] {
        let robot = random_chain_with(seed, &kinds);
        let err = worst_against_reference(&robot, 200, seed);
        assert!(err < 1e-12, "chain {seed}: relative error {err:e}");
    }
}

#[test]
fn friction_columns_are_per_joint_and_sign_of_zero_is_zero() {
    let robot = load("../robots/kuka_kr500_2mt.toml");
    let w = regressor_of(&robot);
    let (n, nb) = (robot.dof(), w.columns.names.len());
    let inertial = w
        .columns
        .kinds
        .iter()
        .filter(|k| matches!(k, Column::Inertial(_)))
        .count();
    assert_eq!(inertial, 36, "the KR500's base parameters");
    assert_eq!(nb, inertial + 3 * n);
    assert_eq!(
        &w.columns.names[inertial..inertial + 3],
        ["FV1", "FS1", "OFF1"]
    );
    let q = [0.1, -0.4, 0.3, 0.2, -0.5, 0.7];
    let qd = [0.0, -0.3, 0.2, 0.0, 0.1, -0.2];
    let mut row = vec![0.0; n * nb];
    w.eval_into(&q, &qd, &[0.0; 6], &mut row);
    for (c, kind) in w.columns.kinds.iter().enumerate() {
        let Column::Friction(j, k) = *kind else {
            continue;
        };
        for i in 0..n {
            let want = match k {
                _ if i != j => 0.0,
                FrictionKind::Viscous => qd[j],
                FrictionKind::Coulomb if qd[j] == 0.0 => 0.0,
                FrictionKind::Coulomb => qd[j].signum(),
                FrictionKind::Offset => 1.0,
            };
            assert_eq!(
                row[i * nb + c],
                want,
                "row {i}, column {}",
                w.columns.names[c]
            );
        }
    }
}

/// The base parameters are identifiable: the stacked regressor of random states has full
/// column rank (each column scaled to unit norm, the smallest singular value is not lost in
/// round-off).
#[test]
fn stacked_regressor_has_full_column_rank() {
    for file in [
        "../robots/kuka_kr500_2mt.toml",
        "../robots/puma560.toml",
        "tests/data/lift_arm.toml",
    ] {
        let robot = load(file);
        let w = regressor_of(&robot);
        let (n, nb) = (robot.dof(), w.columns.names.len());
        let states = 200;
        let mut rng = StdRng::seed_from_u64(5);
        let mut stacked = DMatrix::zeros(states * n, nb);
        let mut row = vec![0.0; n * nb];
        for s in 0..states {
            let (q, qd, qdd) = random_state(&robot, &mut rng);
            w.eval_into(&q, &qd, &qdd, &mut row);
            for i in 0..n {
                for c in 0..nb {
                    stacked[(s * n + i, c)] = row[i * nb + c];
                }
            }
        }
        for mut col in stacked.column_iter_mut() {
            let norm = col.norm();
            assert!(norm > 0.0, "{file}: a zero column");
            col /= norm;
        }
        let sv = stacked.singular_values();
        let ratio = sv.min() / sv.max();
        assert!(
            ratio > 1e-8,
            "{file}: smallest/largest singular value {ratio:e}"
        );
    }
}
