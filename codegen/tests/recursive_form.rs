//! The customised recursive form (composite rigid bodies for M, Newton–Euler for H and Γ)
//! against the independent numeric reference, before any code is compiled: its expression
//! graph is evaluated directly.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::chains::random_chain_with;
use common::{random_state, reference, relative_difference};
use dynsimp_codegen::model::Model;
use dynsimp_codegen::params::base_model;
use dynsimp_codegen::robot::{load, JointKind, Robot};
use dynsimp_codegen::test_support::Graph;
use dynsimp_codegen::test_support::Recursive;
use rand::rngs::StdRng;
use rand::SeedableRng;

fn inputs(q: &[f64], qd: &[f64], qdd: &[f64]) -> HashMap<String, f64> {
    let mut m = HashMap::new();
    for i in 0..q.len() {
        m.insert(format!("q{}", i + 1), q[i]);
        m.insert(format!("qd{}", i + 1), qd[i]);
        m.insert(format!("qdd{}", i + 1), qdd[i]);
    }
    m
}

/// The recursion on the base-parameter vector (eliminated parameters zero) equals the
/// reference on the standard parameters: the regrouping is exact.
fn check(robot: &Robot, states: usize, seed: u64) {
    let base = base_model(robot, Model::derive(robot).unwrap()).unwrap();
    let rec = Recursive::new(robot, base.values.clone());
    let mut g = Graph::default();
    let m_lower = rec.crba(&mut g);
    let tau = rec.newton_euler(&mut g, true);
    let h = {
        let mut gh = Graph::default();
        let out = rec.newton_euler(&mut gh, false);
        (gh, out)
    };
    // what the emitter lowers: the same graphs with their sums re-associated
    let (g_m, m_lower) = g.reassociated(&m_lower);
    let (g_t, tau) = g.reassociated(&tau);
    let h = h.0.reassociated(&h.1);
    let n = robot.dof();
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..states {
        let (q, qd, qdd) = random_state(robot, &mut rng);
        let inp = inputs(&q, &qd, &qdd);
        let get = |name: &str| inp.get(name).copied().unwrap_or(0.0);
        let m = g_m.eval(&get, &m_lower);
        let t = g_t.eval(&get, &tau);
        let hv = h.0.eval(&get, &h.1);
        let m_ref = reference::crba(robot, &q);
        let lower_ref: Vec<f64> = (0..n)
            .flat_map(|i| (0..=i).map(move |j| (i, j)))
            .map(|(i, j)| m_ref[(i, j)])
            .collect();
        let e_m = relative_difference(&m, &lower_ref);
        let e_t = relative_difference(&t, reference::rnea(robot, &q, &qd, &qdd).as_slice());
        let e_h = relative_difference(&hv, reference::h_vector(robot, &q, &qd).as_slice());
        assert!(
            e_m < 1e-9 && e_t < 1e-9 && e_h < 1e-9,
            "{}: M {e_m:e} tau {e_t:e} H {e_h:e}",
            robot.name
        );
    }
}

/// Re-associating the sums shortens the longest dependency chain of the KR500's Newton–Euler
/// code (in the latency model the lowering uses) and never lengthens one: each sum adds its
/// terms in the order they are ready.
#[test]
fn reassociated_sums_shorten_the_critical_path() {
    for (file, shorter) in [
        ("../robots/kuka_kr500_2mt.toml", true),
        ("../robots/puma560.toml", false),
    ] {
        let robot = load(Path::new(file)).unwrap();
        let base = base_model(&robot, Model::derive(&robot).unwrap()).unwrap();
        let rec = Recursive::new(&robot, base.values.clone());
        for with_acceleration in [false, true] {
            let mut g = Graph::default();
            let out = rec.newton_euler(&mut g, with_acceleration);
            let (r, r_out) = g.reassociated(&out);
            let (before, after) = (g.latency(&out), r.latency(&r_out));
            eprintln!(
                "{}: Newton–Euler latency {before} → {after} cycles",
                robot.name
            );
            assert!(after <= before, "{}: {before} → {after}", robot.name);
            if shorter {
                assert!(after < before, "{}: {before} → {after}", robot.name);
            }
        }
        let mut g = Graph::default();
        let out = rec.crba(&mut g);
        let (r, r_out) = g.reassociated(&out);
        assert!(r.latency(&r_out) <= g.latency(&out), "{}: CRBA", robot.name);
    }
}

#[test]
fn recursive_form_of_the_kr500_and_puma_matches_reference() {
    for file in ["../robots/kuka_kr500_2mt.toml", "../robots/puma560.toml"] {
        check(&load(Path::new(file)).unwrap(), 1000, 3);
    }
}

#[test]
fn recursive_form_of_chains_with_prismatic_joints_and_rotors_matches_reference() {
    use JointKind::*;
    check(
        &random_chain_with(41, &[Prismatic, Revolute, Revolute, Prismatic, Revolute]),
        300,
        4,
    );
    check(&random_chain_with(42, &[Revolute; 7]), 300, 5);
    check(
        &random_chain_with(43, &[Revolute, Fixed, Revolute, Revolute, Fixed]),
        300,
        6,
    );
}

/// The forward-mode derivative of the Newton–Euler graph (what `torque_derivatives` and
/// `gravity_derivative` are lowered from) against central differences of the numeric
/// reference's RNEA, for every bundled robot (the track's prismatic joint among them).
#[test]
fn derivatives_of_the_newton_euler_graph_match_differences_of_the_reference() {
    for file in common::robots::robot_files() {
        let robot = load(&file).unwrap();
        let base = base_model(&robot, Model::derive(&robot).unwrap()).unwrap();
        let rec = Recursive::new(&robot, base.values.clone());
        let n = robot.dof();
        let names = |p: &str| -> Vec<String> { (1..=n).map(|j| format!("{p}{j}")).collect() };
        let mut g = Graph::default();
        let tau = rec.newton_euler(&mut g, true);
        let by_q = g.jacobian(&tau, &names("q"));
        let by_qd = g.jacobian(&tau, &names("qd"));
        let mut rng = StdRng::seed_from_u64(29);
        for _ in 0..20 {
            let (q, qd, qdd) = random_state(&robot, &mut rng);
            let inp = inputs(&q, &qd, &qdd);
            let get = |name: &str| inp.get(name).copied().unwrap_or(0.0);
            let (dq, dqd) = (g.eval(&get, &by_q), g.eval(&get, &by_qd));
            for (which, d) in [(0, &dq), (1, &dqd)] {
                let scale = d.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for j in 0..n {
                    let h = 1e-6;
                    let at = |s: f64| {
                        let (mut q, mut qd) = (q.clone(), qd.clone());
                        if which == 0 {
                            q[j] += s
                        } else {
                            qd[j] += s
                        }
                        reference::rnea(&robot, &q, &qd, &qdd)
                    };
                    let diff = (at(h) - at(-h)) / (2.0 * h);
                    for i in 0..n {
                        let e = (d[i * n + j] - diff[i]).abs() / scale;
                        assert!(
                            e < 1e-7,
                            "{}: d tau{}/d {}{} is {} against {} by differences",
                            robot.name,
                            i + 1,
                            ["q", "qd"][which],
                            j + 1,
                            d[i * n + j],
                            diff[i]
                        );
                    }
                }
            }
        }
    }
}
