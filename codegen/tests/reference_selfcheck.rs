//! The numeric reference checked against itself and against physics, so that the symbolic
//! model can be trusted when it agrees with it.

mod common;

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;

use common::chains::{random_chain, random_chain_with};
use common::reference::{crba, gravity_vector, h_vector, kinetic_energy, potential_energy, rnea};
use common::{random_state, relative_difference};
use dynsimp_codegen::robot::{
    Constant, Elementary, Frame, Inertials, JointKind, LinkInertia, Range, Robot, StateBox,
};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Random chains of 3..=8 joints, about a third of the joints prismatic in every other one.
fn test_chains() -> Vec<Robot> {
    let mut rng = StdRng::seed_from_u64(0x5eed);
    let mut robots = Vec::new();
    for seed in 0..24u64 {
        let n = 3 + (seed as usize % 6);
        if seed % 2 == 0 {
            robots.push(random_chain(seed, n));
        } else {
            let kinds: Vec<JointKind> = (0..n)
                .map(|_| {
                    if rng.gen_bool(0.35) {
                        JointKind::Prismatic
                    } else {
                        JointKind::Revolute
                    }
                })
                .collect();
            robots.push(random_chain_with(seed, &kinds));
        }
    }
    assert!(robots
        .iter()
        .any(|r| r.frames.iter().any(|f| f.kind == JointKind::Prismatic)));
    robots
}

fn states(robot: &Robot, seed: u64, count: usize) -> Vec<common::State> {
    let mut rng = StdRng::seed_from_u64(seed ^ 0xa5a5_a5a5);
    (0..count).map(|_| random_state(robot, &mut rng)).collect()
}

fn unit(n: usize, i: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = 1.0;
    e
}

fn axpy(a: f64, x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).map(|(x, y)| a * x + y).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn crba_equals_rnea_columns() {
    for robot in test_chains() {
        let n = robot.dof();
        for (q, _, _) in states(&robot, 1, 4) {
            let m = crba(&robot, &q);
            let zero = vec![0.0; n];
            let g = rnea(&robot, &q, &zero, &zero);
            let mut from_rnea = DMatrix::zeros(n, n);
            for i in 0..n {
                let col = rnea(&robot, &q, &zero, &unit(n, i)) - &g;
                from_rnea.set_column(i, &col);
            }
            let err = relative_difference(m.as_slice(), from_rnea.as_slice());
            assert!(err < 1e-10, "{}: crba vs rnea columns {err:e}", robot.name);
        }
    }
}

#[test]
fn rnea_is_linear_in_acceleration() {
    // Γ(q, q̇, q̈) = M(q) q̈ + H(q, q̇), with H from h_vector.
    for robot in test_chains() {
        for (q, qd, qdd) in states(&robot, 2, 3) {
            let tau = rnea(&robot, &q, &qd, &qdd);
            let model =
                crba(&robot, &q) * DVector::from_column_slice(&qdd) + h_vector(&robot, &q, &qd);
            let err = relative_difference(tau.as_slice(), model.as_slice());
            assert!(err < 1e-10, "{}: Γ vs M q̈ + H {err:e}", robot.name);
        }
    }
}

#[test]
fn mass_matrix_symmetric_positive_definite() {
    for robot in test_chains() {
        for (q, _, _) in states(&robot, 3, 4) {
            let m = crba(&robot, &q);
            let asym = relative_difference(m.as_slice(), m.transpose().as_slice());
            assert!(asym < 1e-14, "{}: M not symmetric {asym:e}", robot.name);
            let eig = m.clone().symmetric_eigenvalues();
            let (lo, hi) = (eig.min(), eig.max());
            assert!(
                lo > 0.0 && lo > 1e-12 * hi,
                "{}: eigenvalues {eig}",
                robot.name
            );
            assert!(m.cholesky().is_some(), "{}: Cholesky failed", robot.name);
        }
    }
}

#[test]
fn kinetic_energy_is_half_qd_m_qd() {
    for robot in test_chains() {
        for (q, qd, _) in states(&robot, 4, 4) {
            let qd_v = DVector::from_column_slice(&qd);
            let from_m = 0.5 * qd_v.dot(&(crba(&robot, &q) * &qd_v));
            let t = kinetic_energy(&robot, &q, &qd);
            assert!(t > 0.0);
            let err = (t - from_m).abs() / t;
            assert!(
                err < 1e-12,
                "{}: T {t} vs ½q̇ᵀMq̇ {from_m} ({err:e})",
                robot.name
            );
        }
    }
}

#[test]
fn coriolis_power_is_half_qd_mdot_qd() {
    // q̇ᵀ (H − G) = ½ q̇ᵀ Ṁ q̇, Ṁ = dM/dt along q̇ by central differences.
    let h = 1e-5;
    for robot in test_chains() {
        for (q, qd, _) in states(&robot, 5, 3) {
            let hv = h_vector(&robot, &q, &qd);
            let g = gravity_vector(&robot, &q);
            let c: Vec<f64> = (hv - g).iter().copied().collect();
            let lhs = dot(&qd, &c);
            let scale: f64 = qd.iter().zip(&c).map(|(a, b)| (a * b).abs()).sum();
            let m_dot =
                (crba(&robot, &axpy(h, &qd, &q)) - crba(&robot, &axpy(-h, &qd, &q))) / (2.0 * h);
            let qd_v = DVector::from_column_slice(&qd);
            let rhs = 0.5 * qd_v.dot(&(m_dot * &qd_v));
            let err = (lhs - rhs).abs() / scale;
            assert!(
                err < 1e-6,
                "{}: q̇ᵀC = {lhs}, ½q̇ᵀṀq̇ = {rhs} ({err:e})",
                robot.name
            );
        }
    }
}

#[test]
fn power_equals_rate_of_total_energy() {
    // Along q(t) = q + q̇ t + ½ q̈ t²: q̇ᵀ Γ(q, q̇, q̈) = d/dt (T + U) at t = 0.
    let h = 1e-5;
    for robot in test_chains() {
        for (q, qd, qdd) in states(&robot, 6, 3) {
            let energy = |t: f64| {
                let qt: Vec<f64> = (0..q.len())
                    .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                    .collect();
                let qdt = axpy(t, &qdd, &qd);
                kinetic_energy(&robot, &qt, &qdt) + potential_energy(&robot, &qt)
            };
            let rate = (energy(h) - energy(-h)) / (2.0 * h);
            let tau: Vec<f64> = rnea(&robot, &q, &qd, &qdd).iter().copied().collect();
            let power = dot(&qd, &tau);
            let scale: f64 = qd.iter().zip(&tau).map(|(a, b)| (a * b).abs()).sum();
            let err = (power - rate).abs() / scale;
            assert!(
                err < 1e-6,
                "{}: power {power} vs dE/dt {rate} ({err:e})",
                robot.name
            );
        }
    }
}

#[test]
fn gravity_is_gradient_of_potential() {
    let h = 1e-5;
    for robot in test_chains() {
        let n = robot.dof();
        for (q, _, _) in states(&robot, 7, 3) {
            let g = gravity_vector(&robot, &q);
            let grad: Vec<f64> = (0..n)
                .map(|i| {
                    let e = unit(n, i);
                    (potential_energy(&robot, &axpy(h, &e, &q))
                        - potential_energy(&robot, &axpy(-h, &e, &q)))
                        / (2.0 * h)
                })
                .collect();
            let err = relative_difference(g.as_slice(), &grad);
            assert!(
                err < 1e-7,
                "{}: G vs ∂U/∂q {err:e}\n{g}\n{grad:?}",
                robot.name
            );
        }
    }
}

#[test]
fn fixed_frames_are_constant_transforms() {
    use JointKind::{Fixed, Prismatic, Revolute};
    let kinds = [
        Revolute, Revolute, Fixed, Revolute, Prismatic, Fixed, Revolute, Fixed,
    ];
    for seed in 100..106 {
        let robot = random_chain_with(seed, &kinds);
        assert_eq!(robot.dof(), 5);
        // The same chain with each fixed frame folded into the next frame's placement
        // (a trailing tool frame dropped).
        let mut merged = robot.clone();
        merged.frames.clear();
        let mut pending: Vec<Elementary> = Vec::new();
        for frame in &robot.frames {
            if frame.kind == Fixed {
                pending.extend(frame.placement.iter().cloned());
            } else {
                let mut frame = frame.clone();
                frame.placement = pending.drain(..).chain(frame.placement).collect();
                merged.frames.push(frame);
            }
        }
        for (q, qd, qdd) in states(&robot, seed, 3) {
            let a = rnea(&robot, &q, &qd, &qdd);
            let b = rnea(&merged, &q, &qd, &qdd);
            assert!(relative_difference(a.as_slice(), b.as_slice()) < 1e-12);
            let a = crba(&robot, &q);
            let b = crba(&merged, &q);
            assert!(relative_difference(a.as_slice(), b.as_slice()) < 1e-12);
            let (ua, ub) = (potential_energy(&robot, &q), potential_energy(&merged, &q));
            assert!((ua - ub).abs() <= 1e-12 * ua.abs().max(1.0));
        }
    }
}

#[test]
fn general_placements_agree_across_kinematics() {
    // Placements using all six elementary motions (not only the DH ones): the link-frame
    // family (rnea, kinetic energy) and the base-frame family (crba, potential energy)
    // compose them independently, so any disagreement shows up here.
    let mut rng = StdRng::seed_from_u64(77);
    for seed in 200..210 {
        let mut robot = random_chain_with(
            seed,
            &[
                JointKind::Revolute,
                JointKind::Prismatic,
                JointKind::Fixed,
                JointKind::Revolute,
                JointKind::Revolute,
            ],
        );
        for frame in &mut robot.frames {
            let mut extra = vec![
                Elementary::RotY(number(rng.gen_range(-PI..PI))),
                Elementary::TransY(number(rng.gen_range(-1.0..1.0))),
                Elementary::RotZ(number(rng.gen_range(-PI..PI))),
                Elementary::TransZ(number(rng.gen_range(-1.0..1.0))),
                Elementary::RotX(number(rng.gen_range(-PI..PI))),
                Elementary::TransX(number(rng.gen_range(-1.0..1.0))),
            ];
            let k = rng.gen_range(0..extra.len());
            extra.rotate_left(k);
            frame.placement.splice(0..0, extra);
        }
        let n = robot.dof();
        for (q, qd, _) in states(&robot, seed, 3) {
            let m = crba(&robot, &q);
            let zero = vec![0.0; n];
            let g = gravity_vector(&robot, &q);
            let mut from_rnea = DMatrix::zeros(n, n);
            for i in 0..n {
                from_rnea.set_column(i, &(rnea(&robot, &q, &zero, &unit(n, i)) - &g));
            }
            assert!(relative_difference(m.as_slice(), from_rnea.as_slice()) < 1e-10);
            let qd_v = DVector::from_column_slice(&qd);
            let t = kinetic_energy(&robot, &q, &qd);
            assert!((t - 0.5 * qd_v.dot(&(&m * &qd_v))).abs() < 1e-12 * t);
            let h = 1e-5;
            let grad: Vec<f64> = (0..n)
                .map(|i| {
                    let e = unit(n, i);
                    (potential_energy(&robot, &axpy(h, &e, &q))
                        - potential_energy(&robot, &axpy(-h, &e, &q)))
                        / (2.0 * h)
                })
                .collect();
            assert!(relative_difference(g.as_slice(), &grad) < 1e-7);
        }
    }
}

#[test]
fn random_chains_are_well_formed() {
    for robot in test_chains() {
        let Inertials::Standard(links) = &robot.inertials else {
            panic!("standard inertials expected")
        };
        assert_eq!(links.len(), robot.dof());
        assert_eq!(robot.workspace.position.len(), robot.dof());
        let g = robot.gravity;
        assert!(((g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt() - 9.81).abs() < 1e-12);
        for frame in &robot.frames {
            let dh = frame.dh.as_ref().unwrap();
            let a = dh.alpha.value / FRAC_PI_2;
            assert!(
                (a - a.round()).abs() > 1e-3,
                "twist {} too special",
                dh.alpha.value
            );
            assert!(frame.placement.iter().all(|e| !matches!(e,
                Elementary::RotX(c) | Elementary::RotY(c) | Elementary::RotZ(c)
                | Elementary::TransX(c) | Elementary::TransY(c) | Elementary::TransZ(c)
                if c.is_zero())));
        }
        for l in links {
            assert!((1.0..=50.0).contains(&l.m));
            let ms = nalgebra::Vector3::new(l.mx, l.my, l.mz);
            assert!(ms.norm() / l.m <= 0.3 + 1e-12);
            let c = ms / l.m;
            let j = nalgebra::Matrix3::new(l.xx, l.xy, l.xz, l.xy, l.yy, l.yz, l.xz, l.yz, l.zz);
            let about_com =
                j - l.m * (c.norm_squared() * nalgebra::Matrix3::identity() - c * c.transpose());
            let eig = about_com.symmetric_eigenvalues();
            assert!(eig.min() > 0.0);
            for k in 0..3 {
                assert!(eig[k] <= eig[(k + 1) % 3] + eig[(k + 2) % 3] + 1e-12);
            }
            assert!(l.ia >= 0.0);
        }
    }
}

#[test]
#[should_panic(expected = "standard inertial parameters")]
fn base_parameters_are_rejected() {
    let mut robot = random_chain(1, 3);
    robot.inertials = Inertials::Base(BTreeMap::from([("ZZ1R".to_string(), 1.0)]));
    let _ = crba(&robot, &[0.0; 3]);
}

// ---------------------------------------------------------------------------------------
// Closed forms
// ---------------------------------------------------------------------------------------

fn number(value: f64) -> Constant {
    Constant::number(value)
}

fn frame(kind: JointKind, placement: Vec<Elementary>, offset: f64) -> Frame {
    Frame {
        name: String::new(),
        kind,
        actuated: kind != JointKind::Fixed,
        placement,
        offset: number(offset),
        dh: None,
        link: None,
    }
}

fn robot(gravity: [f64; 3], frames: Vec<Frame>, links: Vec<LinkInertia>) -> Robot {
    let n = links.len();
    Robot {
        name: "closed form".into(),
        source: PathBuf::from("<closed form>"),
        gravity,
        lengths: BTreeMap::new(),
        frames,
        workspace: StateBox {
            position: vec![Range { lo: -PI, hi: PI }; n],
            velocity: vec![Range { lo: -2.0, hi: 2.0 }; n],
            acceleration: vec![Range { lo: -5.0, hi: 5.0 }; n],
        },
        boxes: BTreeMap::new(),
        inertials: Inertials::Standard(links),
        notes: Vec::new(),
        friction: vec![Default::default(); n],
        inputs: Vec::new(),
    }
}

/// Khalil's parameters of a body of mass `m`, centre of mass `c` (in the link frame) and
/// diagonal inertia `i_com` about its centre of mass, in the link axes.
fn body(m: f64, c: [f64; 3], i_com: [f64; 3], ia: f64) -> LinkInertia {
    let [x, y, z] = c;
    LinkInertia {
        xx: i_com[0] + m * (y * y + z * z),
        yy: i_com[1] + m * (x * x + z * z),
        zz: i_com[2] + m * (x * x + y * y),
        xy: -m * x * y,
        xz: -m * x * z,
        yz: -m * y * z,
        mx: m * x,
        my: m * y,
        mz: m * z,
        m,
        ia,
    }
}

#[test]
fn single_pendulum_closed_form() {
    // Horizontal axis (z1 = −y0 after Rot(x, π/2)), pivot at d = 0.3 m, offset −π/2 so that
    // q = 0 hangs straight down: Γ = (I_zz,G + m l² + Ia) q̈ + m g l sin q. The centre of
    // mass also sits 0.2 m along the axis, which must not matter.
    let (m, l, izz, ia, g) = (3.0, 0.4, 0.09, 0.25, 9.81);
    let pendulum = robot(
        [0.0, 0.0, -g],
        vec![frame(
            JointKind::Revolute,
            vec![
                Elementary::RotX(number(FRAC_PI_2)),
                Elementary::TransX(number(0.3)),
            ],
            -FRAC_PI_2,
        )],
        vec![body(m, [l, 0.0, 0.2], [0.05, 0.07, izz], ia)],
    );
    for (q, qd, qdd) in states(&pendulum, 11, 20) {
        let expected = (izz + m * l * l + ia) * qdd[0] + m * g * l * q[0].sin();
        let tau = rnea(&pendulum, &q, &qd, &qdd)[0];
        assert!(
            (tau - expected).abs() < 1e-12 * expected.abs().max(1.0),
            "{tau} vs {expected}"
        );
        let m11 = crba(&pendulum, &q)[(0, 0)];
        assert!((m11 - (izz + m * l * l + ia)).abs() < 1e-12);
        let u = potential_energy(&pendulum, &q);
        assert!((u - (-m * g * l * q[0].cos())).abs() < 1e-12);
        let t = kinetic_energy(&pendulum, &q, &qd);
        assert!((t - 0.5 * (izz + m * l * l + ia) * qd[0] * qd[0]).abs() < 1e-12);
    }
}

#[test]
fn single_prismatic_closed_form() {
    // A slider along z1, tilted by Rot(x, 0.7): Γ = (m + Ia) q̈ + m g cos 0.7.
    let (m, ia, g, alpha) = (7.0, 0.5, 9.81, 0.7);
    let slider = robot(
        [0.0, 0.0, -g],
        vec![frame(
            JointKind::Prismatic,
            vec![
                Elementary::RotX(number(alpha)),
                Elementary::RotZ(number(0.4)),
            ],
            0.2,
        )],
        vec![body(m, [0.1, -0.2, 0.3], [0.05, 0.07, 0.09], ia)],
    );
    for (q, qd, qdd) in states(&slider, 12, 20) {
        let expected = (m + ia) * qdd[0] + m * g * alpha.cos();
        let tau = rnea(&slider, &q, &qd, &qdd)[0];
        assert!(
            (tau - expected).abs() < 1e-12 * expected.abs().max(1.0),
            "{tau} vs {expected}"
        );
        assert!((crba(&slider, &q)[(0, 0)] - (m + ia)).abs() < 1e-12);
    }
}

#[test]
fn two_link_planar_arm_closed_form() {
    // Spong's two-link arm in the vertical x–y plane (gravity −y), joint axes along z0:
    //   M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2 + Ia1
    //   M12 = m2 (lc2² + l1 lc2 cos q2) + I2,   M22 = m2 lc2² + I2 + Ia2
    //   C q̇ = [−h (2 q̇1 q̇2 + q̇2²), h q̇1²],   h = m2 l1 lc2 sin q2
    //   G  = [(m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2), m2 lc2 g cos(q1 + q2)]
    let (m1, m2, l1, lc1, lc2, i1, i2, ia1, ia2, g) =
        (5.0, 3.0, 0.8, 0.35, 0.3, 0.2, 0.12, 0.4, 0.0, 9.81);
    let arm = robot(
        [0.0, -g, 0.0],
        vec![
            frame(JointKind::Revolute, vec![], 0.0),
            frame(
                JointKind::Revolute,
                vec![Elementary::TransX(number(l1))],
                0.0,
            ),
        ],
        vec![
            body(m1, [lc1, 0.0, 0.0], [0.01, 0.2, i1], ia1),
            body(m2, [lc2, 0.0, 0.0], [0.02, 0.1, i2], ia2),
        ],
    );
    for (q, qd, qdd) in states(&arm, 13, 20) {
        let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2 + ia1;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2 + ia2;
        let mass = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
        let h = m2 * l1 * lc2 * s2;
        let coriolis = DVector::from_vec(vec![
            -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            h * qd[0] * qd[0],
        ]);
        let gravity = DVector::from_vec(vec![
            (m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12,
            m2 * lc2 * g * c12,
        ]);

        let m_ref = crba(&arm, &q);
        assert!(
            relative_difference(m_ref.as_slice(), mass.as_slice()) < 1e-13,
            "M {m_ref} vs {mass}"
        );
        let h_expected = &coriolis + &gravity;
        let h_ref = h_vector(&arm, &q, &qd);
        assert!(
            relative_difference(h_ref.as_slice(), h_expected.as_slice()) < 1e-13,
            "H {h_ref} vs {h_expected}"
        );
        let tau_expected = &mass * DVector::from_column_slice(&qdd) + &h_expected;
        let tau = rnea(&arm, &q, &qd, &qdd);
        assert!(relative_difference(tau.as_slice(), tau_expected.as_slice()) < 1e-13);
    }
}
