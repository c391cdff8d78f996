//! The numeric reference's derivatives (dual numbers through its RNEA, CRBA and solve)
//! checked against central finite differences of its values, and the forward dynamics'
//! derivatives (`−M⁻¹ ∂Γ/∂x` at `Γ` fixed) against the dual-number derivative of the solve
//! itself, on every robot of `robots/` and on random chains with prismatic joints.

mod common;

use common::chains::random_chain_with;
use common::reference::dual::{constants, seeded, Dual};
use common::reference::{
    crba, forward_dynamics, forward_dynamics_derivatives, forward_dynamics_generic,
    gravity_derivative, gravity_vector, jacobian_by_duals, torque, torque_derivatives,
    torque_generic,
};
use common::robots::robot_files;
use common::{random_state, State};
use dynsimp_codegen::robot::{self, JointKind, Robot};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// The bundled robots and a few random chains, some joints prismatic.
fn robots() -> Vec<Robot> {
    let mut robots: Vec<Robot> = robot_files()
        .iter()
        .map(|f| robot::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display())))
        .collect();
    assert!(robots.len() >= 6, "the bundled robots are found");
    use JointKind::{Prismatic as P, Revolute as R};
    for (seed, kinds) in [(1, vec![R, P, R, R]), (2, vec![P, R, R, P, R, R])] {
        robots.push(random_chain_with(seed, &kinds));
    }
    assert!(robots
        .iter()
        .any(|r| r.name == "kuka_kr500_2mt_track" && r.joints().any(|f| f.kind == P)));
    robots
}

/// States of the box whose velocities stay clear of 0, where the Coulomb term jumps (a
/// finite difference across it would measure the jump, not `FV`).
fn states(robot: &Robot, seed: u64, count: usize) -> Vec<State> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let state = random_state(robot, &mut rng);
        if state.1.iter().all(|v| v.abs() > 1e-3) {
            out.push(state);
        }
    }
    out
}

/// Central differences of `f` in each input: column `j` is `(f(x + h e_j) − f(x − h e_j)) / 2h`.
fn central_differences(x: &[f64], f: impl Fn(&[f64]) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let mut jac = DMatrix::zeros(f(x).len(), n);
    for j in 0..n {
        let h = 1e-5 * x[j].abs().max(1.0);
        let at = |t: f64| {
            let mut y = x.to_vec();
            y[j] += t;
            f(&y)
        };
        jac.set_column(j, &((at(h) - at(-h)) / (2.0 * h)));
    }
    jac
}

/// `max |a − b| / max |entry|` over both matrices (0 when both vanish).
fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    common::relative_difference(a.as_slice(), b.as_slice())
}

#[track_caller]
fn agree(what: &str, robot: &Robot, a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> f64 {
    let e = relative(a, b);
    assert!(
        e <= tol,
        "{}: {what} differ by {e:e} relative (tolerance {tol:e})\n{a}\n{b}",
        robot.name
    );
    e
}

#[test]
fn torque_derivatives_match_finite_differences() {
    for robot in robots() {
        let mut worst = 0.0f64;
        for (q, qd, qdd) in states(&robot, 1, 8) {
            let (dq, dqd) = torque_derivatives(&robot, &q, &qd, &qdd);
            let fd_q = central_differences(&q, |x| torque(&robot, x, &qd, &qdd));
            let fd_qd = central_differences(&qd, |x| torque(&robot, &q, x, &qdd));
            worst = worst.max(agree("∂Γ/∂q and its differences", &robot, &dq, &fd_q, 1e-6));
            worst = worst.max(agree(
                "∂Γ/∂q̇ and its differences",
                &robot,
                &dqd,
                &fd_qd,
                1e-6,
            ));
        }
        eprintln!("{}: ∂Γ vs central differences, worst {worst:e}", robot.name);
    }
}

#[test]
fn gravity_derivative_matches_finite_differences_and_the_torque_derivative() {
    for robot in robots() {
        let zero = vec![0.0; robot.dof()];
        for (q, _, _) in states(&robot, 2, 8) {
            let dg = gravity_derivative(&robot, &q);
            let fd = central_differences(&q, |x| gravity_vector(&robot, x));
            agree("∂G/∂q and its differences", &robot, &dg, &fd, 1e-6);
            // at rest, Γ = G + OFF: the same derivative through torque (friction included)
            let (dq, _) = torque_derivatives(&robot, &q, &zero, &zero);
            agree("∂G/∂q and ∂Γ/∂q at rest", &robot, &dg, &dq, 1e-13);
        }
    }
}

/// `∂Γ/∂q̈` by duals through the RNEA is the CRBA's `M`: two separate kinematics agree.
#[test]
fn torque_derivative_in_acceleration_is_the_crba_mass_matrix() {
    for robot in robots() {
        for (q, qd, qdd) in states(&robot, 3, 4) {
            let (q0, qd0) = (constants(&q), constants(&qd));
            let dqdd = jacobian_by_duals(robot.dof(), |j| {
                torque_generic(&robot, &q0, &qd0, &seeded(&qdd, j))
            });
            agree("∂Γ/∂q̈ and M", &robot, &dqdd, &crba(&robot, &q), 1e-12);
        }
    }
}

/// The torque of a state, so that the forward dynamics at it gives that state's `q̈`.
fn torque_of(robot: &Robot, (q, qd, qdd): &State) -> Vec<f64> {
    torque(robot, q, qd, qdd).as_slice().to_vec()
}

#[test]
fn forward_dynamics_inverts_the_torque() {
    for robot in robots() {
        for state in states(&robot, 4, 8) {
            let tau = torque_of(&robot, &state);
            let qdd = forward_dynamics(&robot, &state.0, &state.1, &tau).expect("M is invertible");
            let e = common::relative_difference(qdd.as_slice(), &state.2);
            assert!(
                e < 1e-9,
                "{}: forward dynamics gives q̈ back to {e:e}",
                robot.name
            );
        }
    }
}

/// `−M⁻¹ ∂Γ/∂(q, q̇)` and `M⁻¹` against the duals carried through the solve of the forward
/// dynamics itself, `Γ` held fixed.
#[test]
fn forward_dynamics_derivatives_match_the_differentiated_solve() {
    for robot in robots() {
        let n = robot.dof();
        let mut worst = 0.0f64;
        for state in states(&robot, 5, 8) {
            let (q, qd) = (&state.0, &state.1);
            let tau = torque_of(&robot, &state);
            let (dq, dqd, m_inv) =
                forward_dynamics_derivatives(&robot, q, qd, &tau).expect("M is invertible");
            let (q0, qd0, tau0) = (constants(q), constants(qd), constants(&tau));
            let solve = |q: &[Dual], qd: &[Dual], tau: &[Dual]| {
                forward_dynamics_generic(&robot, q, qd, tau).expect("solves")
            };
            let by_q = jacobian_by_duals(n, |j| solve(&seeded(q, j), &qd0, &tau0));
            let by_qd = jacobian_by_duals(n, |j| solve(&q0, &seeded(qd, j), &tau0));
            let by_tau = jacobian_by_duals(n, |j| solve(&q0, &qd0, &seeded(&tau, j)));
            worst = worst.max(agree("∂q̈/∂q and the solve's", &robot, &dq, &by_q, 1e-10));
            worst = worst.max(agree("∂q̈/∂q̇ and the solve's", &robot, &dqd, &by_qd, 1e-10));
            worst = worst.max(agree("M⁻¹ and ∂q̈/∂Γ", &robot, &m_inv, &by_tau, 1e-10));
        }
        eprintln!(
            "{}: ∂q̈ vs the differentiated solve, worst {worst:e}",
            robot.name
        );
    }
}

/// The friction's share of `∂Γ/∂q̇` is exactly `FV` on the diagonal, whatever the Coulomb
/// and offset terms: the KR500 with and without the friction of `kr500_friction`.
#[test]
fn friction_adds_fv_to_the_velocity_derivative() {
    let bare = robot::load(&common::robot_file("kuka_kr500_2mt.toml")).expect("the KR500 loads");
    let (with, _) = common::kr500_friction::kr500_with_friction();
    assert!(with
        .friction
        .iter()
        .any(|f| f.viscous != 0.0 && f.coulomb != 0.0));
    for (q, qd, qdd) in states(&bare, 6, 4) {
        let (_, d_bare) = torque_derivatives(&bare, &q, &qd, &qdd);
        let (_, d_with) = torque_derivatives(&with, &q, &qd, &qdd);
        let fv = DMatrix::from_diagonal(&DVector::from_iterator(
            bare.dof(),
            with.friction.iter().map(|f| f.viscous),
        ));
        agree(
            "∂Γ/∂q̇ with friction and FV + ∂Γ/∂q̇ without",
            &with,
            &d_with,
            &(d_bare + fv),
            1e-14,
        );
    }
}
