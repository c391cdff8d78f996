//! The symbolic model against the independent numeric reference (CRBA and RNEA, nalgebra).

mod common;

use common::chains::{random_chain, random_chain_with};
use common::reference;
use common::{random_state, relative_difference};
use dynsimp_codegen::model::{standard, Model};
use dynsimp_codegen::robot::{Inertials, JointKind, Robot};
use rand::rngs::StdRng;
use rand::SeedableRng;

fn standard_values(robot: &Robot) -> Vec<f64> {
    let Inertials::Standard(links) = &robot.inertials else {
        panic!("standard parameters needed")
    };
    // as_array() is Khalil's order of the PER_LINK parameters: the layout of standard ids
    links.iter().flat_map(|l| l.as_array()).collect()
}

/// Max relative error of M, H and τ over `states` random states of the workspace.
fn check_against_reference(robot: &Robot, states: usize, seed: u64) -> f64 {
    let model = Model::derive(robot).expect("model");
    let evaluator = model.evaluator();
    let params = standard_values(robot);
    let mut rng = StdRng::seed_from_u64(seed);
    let drawn: Vec<_> = (0..states).map(|_| random_state(robot, &mut rng)).collect();
    // the states side by side on the cores (a dense seven-joint model has 1.6 M terms)
    let errors = dynsimp_codegen::parallel::map_in_order(&drawn, |(q, qd, qdd)| {
        let (m, h) = evaluator.eval(q, qd, &params);
        let m_ref = reference::crba(robot, q);
        let h_ref = reference::h_vector(robot, q, qd);
        let tau_ref = reference::rnea(robot, q, qd, qdd);
        let n = q.len();
        let m_flat: Vec<f64> = m.iter().flatten().copied().collect();
        let m_ref_flat: Vec<f64> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| m_ref[(i, j)])
            .collect();
        let tau: Vec<f64> = (0..n)
            .map(|i| h[i] + (0..n).map(|j| m[i][j] * qdd[j]).sum::<f64>())
            .collect();
        relative_difference(&m_flat, &m_ref_flat)
            .max(relative_difference(&h, h_ref.as_slice()))
            .max(relative_difference(&tau, tau_ref.as_slice()))
    });
    // a NaN anywhere fails the caller's `err < tol`
    errors.into_iter().fold(
        0.0,
        |w: f64, e| if e.is_nan() { f64::NAN } else { w.max(e) },
    )
}

#[test]
fn generic_seven_joint_chain_matches_reference() {
    // twists that are not multiples of π/2 make every entry dense (1.6 M terms in all)
    let robot = without_offsets(random_chain(7, 7));
    let err = check_against_reference(&robot, 1000, 7);
    assert!(err < 1e-9, "relative error {err:e}");
}

#[test]
fn kr500_matches_reference() {
    let robot = dynsimp_codegen::robot::load(std::path::Path::new("../robots/kuka_kr500_2mt.toml"))
        .unwrap();
    let err = check_against_reference(&robot, 1000, 1);
    assert!(err < 1e-9, "relative error {err:e}");
}

#[test]
fn puma560_matches_reference() {
    let robot =
        dynsimp_codegen::robot::load(std::path::Path::new("../robots/puma560.toml")).unwrap();
    let err = check_against_reference(&robot, 1000, 2);
    assert!(err < 1e-9, "relative error {err:e}");
}

#[test]
fn chains_with_offsets_match_reference() {
    for seed in 20..23 {
        let robot = random_chain(seed, 5);
        let err = check_against_reference(&robot, 300, seed);
        assert!(err < 1e-9, "chain {seed}: relative error {err:e}");
    }
}

#[test]
fn chains_with_prismatic_joints_match_reference() {
    use JointKind::*;
    let robot = random_chain_with(11, &[Prismatic, Revolute, Revolute, Prismatic, Revolute]);
    let err = check_against_reference(&robot, 400, 5);
    assert!(err < 1e-9, "relative error {err:e}");
}

/// The chain with every joint offset set to zero (offsets double a joint's trigonometric
/// terms; the twists stay generic).
fn without_offsets(mut robot: Robot) -> Robot {
    for f in &mut robot.frames {
        if f.kind == JointKind::Revolute {
            f.offset = dynsimp_codegen::robot::Constant::number(0.0);
            if let Some(dh) = &mut f.dh {
                dh.theta = f.offset.clone();
            }
        }
    }
    robot
}

/// The base-parameter model (Khalil's rules plus the exact rank analysis, which folds the
/// dependencies of prismatic joints and rotor inertias) evaluated at the base values.
#[test]
fn base_models_with_prismatic_joints_and_rotors_match_reference() {
    use JointKind::*;
    for (seed, kinds) in [
        (31, vec![Prismatic, Revolute, Revolute, Revolute]),
        (32, vec![Revolute, Prismatic, Revolute, Prismatic, Revolute]),
        (33, vec![Revolute, Revolute, Revolute, Revolute, Revolute]),
    ] {
        let robot = random_chain_with(seed, &kinds);
        let base =
            dynsimp_codegen::params::base_model(&robot, Model::derive(&robot).unwrap()).unwrap();
        let evaluator = base.model.evaluator();
        let mut rng = StdRng::seed_from_u64(seed);
        for _ in 0..200 {
            let (q, qd, _) = random_state(&robot, &mut rng);
            let (m, h) = evaluator.eval(&q, &qd, &base.values);
            let m_ref = reference::crba(&robot, &q);
            let h_ref = reference::h_vector(&robot, &q, &qd);
            let n = q.len();
            let m_flat: Vec<f64> = m.iter().flatten().copied().collect();
            let m_ref_flat: Vec<f64> = (0..n * n).map(|k| m_ref[(k / n, k % n)]).collect();
            let err = relative_difference(&m_flat, &m_ref_flat)
                .max(relative_difference(&h, h_ref.as_slice()));
            assert!(err < 1e-9, "chain {seed}: {err:e}");
        }
        // fewer base parameters than modelled standard ones, all of them independent
        assert!(base.params.len() < n_standard(&robot));
    }
}

fn n_standard(robot: &Robot) -> usize {
    robot.dof() * standard::PER_LINK
}
