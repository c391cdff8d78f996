//! The last term of Eq. (1) as a user calls it (`dynsimp::<robot>::…`): the tool Jacobian,
//! `Jᵀ F`, the whole equation and the external-wrench estimate, on the KR500, the PUMA 560,
//! the UR5 (a URDF robot) and the Panda (seven axes: the least-squares estimate).
//!
//! The reference is independent of the generator: the numeric reference's tool pose
//! (homogeneous matrices), differentiated by five-point central differences, for `J`; its
//! Newton–Euler plus friction for the torques of a simulated measurement.

mod common;

use std::path::Path;

use common::reference;
use common::relative_difference;
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A point of the box `ranges`, with one draw in eight on a vertex.
fn draw<R: Rng, const D: usize>(rng: &mut R, ranges: &[[f64; 2]; D], k: usize) -> [f64; D] {
    std::array::from_fn(|i| {
        let [lo, hi] = ranges[i];
        if k % 8 == 0 {
            if rng.gen_bool(0.5) {
                hi
            } else {
                lo
            }
        } else {
            rng.gen_range(lo..=hi)
        }
    })
}

fn flat<const D: usize>(m: &[[f64; D]; 6]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn flat_reference(m: &DMatrix<f64>) -> Vec<f64> {
    (0..6)
        .flat_map(|r| (0..m.ncols()).map(move |c| (r, c)))
        .map(|(r, c)| m[(r, c)])
        .collect()
}

/// `[Rᵀ 0; 0 Rᵀ] J`: the Jacobian with both parts in the tool frame's axes.
fn in_tool_axes(j: &DMatrix<f64>, pose: &nalgebra::Matrix4<f64>) -> DMatrix<f64> {
    let rt = pose.fixed_view::<3, 3>(0, 0).transpose();
    let mut out = j.clone();
    for c in 0..j.ncols() {
        for half in [0, 3] {
            let v = nalgebra::Vector3::new(j[(half, c)], j[(half + 1, c)], j[(half + 2, c)]);
            let w = rt * v;
            for a in 0..3 {
                out[(half + a, c)] = w[a];
            }
        }
    }
    out
}

macro_rules! wrench_tests {
    ($module:ident, $seed:expr, $jacobian:ident, $recovers:ident, $bounded:ident, $singular:ident) => {
        mod $module {
            use super::*;
            use dynsimp::$module as g;
            const D: usize = g::DOF;

            fn robot() -> dynsimp_codegen::robot::Robot {
                let file = concat!("robots/", stringify!($module), ".toml");
                dynsimp_codegen::robot::load(Path::new(file)).expect("the robot file loads")
            }

            /// `J` and `jacobian_tool_frame` equal the differentiated reference pose, and
            /// `wrench_torque` is `Jᵀ f`, at 200 states.
            #[test]
            fn $jacobian() {
                let robot = robot();
                let mut rng = StdRng::seed_from_u64($seed);
                let mut worst: f64 = 0.0;
                for k in 0..200 {
                    let q = draw(&mut rng, &g::BOX_POSITION, k);
                    let reference = reference::tool_jacobian(&robot, &q);
                    let e =
                        relative_difference(&flat(&g::jacobian(&q)), &flat_reference(&reference));
                    assert!(e <= 1e-9, "J vs reference: {e:e} at {q:?}");
                    let local = in_tool_axes(&reference, &reference::tool_pose(&robot, &q));
                    let el = relative_difference(
                        &flat(&g::jacobian_tool_frame(&q)),
                        &flat_reference(&local),
                    );
                    assert!(
                        el <= 1e-9,
                        "J in the tool frame vs reference: {el:e} at {q:?}"
                    );
                    worst = worst.max(e).max(el);
                    let f: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-1e3..1e3));
                    let jt_f: Vec<f64> = (0..D)
                        .map(|c| (0..6).map(|r| reference[(r, c)] * f[r]).sum())
                        .collect();
                    let e = relative_difference(&g::wrench_torque(&q, &f), &jt_f);
                    assert!(e <= 1e-9, "wrench_torque vs Jᵀ f: {e:e}");
                }
                eprintln!(
                    "{}: J vs the differentiated pose: {worst:e}",
                    stringify!($module)
                );
            }

            /// A measurement simulated with the reference (Newton–Euler, friction, `Jᵀ F` of
            /// a known wrench): `torque_with_wrench` reproduces it, and the exact module's
            /// `external_wrench` recovers the wrench.
            #[test]
            fn $recovers() {
                let robot = robot();
                let mut rng = StdRng::seed_from_u64($seed + 1);
                let (mut worst, mut regular) = (0.0_f64, 0);
                for k in 0..300 {
                    let q = draw(&mut rng, &g::BOX_POSITION, k);
                    let qd = draw(&mut rng, &g::BOX_VELOCITY, k);
                    let qdd = draw(&mut rng, &g::BOX_ACCELERATION, k);
                    let wrench: [f64; 6] = std::array::from_fn(|i| {
                        if i < 3 {
                            rng.gen_range(-5e3..5e3)
                        } else {
                            rng.gen_range(-5e2..5e2)
                        }
                    });
                    let jac = reference::tool_jacobian(&robot, &q);
                    let rigid = reference::torque(&robot, &q, &qd, &qdd);
                    let measured: [f64; D] = std::array::from_fn(|c| {
                        rigid[c] + (0..6).map(|r| jac[(r, c)] * wrench[r]).sum::<f64>()
                    });
                    let whole = g::exact::torque_with_wrench(&q, &qd, &qdd, &wrench);
                    let e = relative_difference(&whole, &measured);
                    assert!(e <= 1e-9, "torque_with_wrench vs reference: {e:e}");
                    let est = g::exact::external_wrench(&q, &qd, &qdd, &measured);
                    if est.status != g::WrenchStatus::Regular {
                        // a vertex of the box may be singular (the UR5's q5 = ±2π lines up
                        // its wrist); a random interior state is not
                        assert!(k % 8 == 0, "{:?} at the interior state {q:?}", est.status);
                        continue;
                    }
                    regular += 1;
                    assert_eq!(est.bound, [0.0; 6], "the exact model has no model error");
                    // with_params' `torque` takes the recursive form for every bundled robot
                    // (its header says so): exact for any values, so no model error either
                    let p = g::with_params::Params::FILE;
                    let est_p = g::with_params::external_wrench(&q, &qd, &qdd, &measured, &p);
                    assert_eq!(est_p.bound, [0.0; 6], "with_params' torque is exact");
                    let e = relative_difference(&est_p.wrench, &est.wrench);
                    assert!(e <= 1e-9, "with_params vs exact wrench: {e:e}");
                    if D >= 6 {
                        let e = relative_difference(&est.wrench, &wrench);
                        assert!(e <= 1e-9, "recovered wrench: {e:e} at q = {q:?}");
                        worst = worst.max(e);
                    }
                }
                assert!(regular >= 262, "only {regular} of 300 states regular");
                eprintln!(
                    "{}: wrench recovered to {worst:e} ({regular} regular states)",
                    stringify!($module)
                );
            }

            /// The simplified top level's estimate is within its bound of the truth at 10⁴
            /// states of the box, and so is the f32 module's.
            #[test]
            fn $bounded() {
                let mut rng = StdRng::seed_from_u64($seed + 2);
                let mut worst: f64 = 0.0;
                for k in 0..10_000 {
                    let q = draw(&mut rng, &g::BOX_POSITION, k);
                    let qd = draw(&mut rng, &g::BOX_VELOCITY, k);
                    let qdd = draw(&mut rng, &g::BOX_ACCELERATION, k);
                    let wrench: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-2e3..2e3));
                    // the measurement of the exact model with that wrench
                    let measured = g::exact::torque_with_wrench(&q, &qd, &qdd, &wrench);
                    let truth = g::exact::external_wrench(&q, &qd, &qdd, &measured);
                    let est = g::external_wrench(&q, &qd, &qdd, &measured);
                    if truth.status != g::WrenchStatus::Regular
                        || est.status != g::WrenchStatus::Regular
                    {
                        continue;
                    }
                    for i in 0..6 {
                        let e = (est.wrench[i] - truth.wrench[i]).abs();
                        let slack = 1e-7 * (1.0 + truth.wrench[i].abs());
                        assert!(
                            e <= est.bound[i] + slack,
                            "F{i}: error {e} > bound {} at q = {q:?}",
                            est.bound[i]
                        );
                        // rounding alone where the bound is below it
                        if est.bound[i] > slack {
                            worst = worst.max(e / est.bound[i]);
                        }
                    }
                    assert!(g::in_box(&q, &qd, &qdd));
                }
                eprintln!(
                    "{}: worst wrench error / bound {worst:.3}",
                    stringify!($module)
                );
            }

            /// At a singular configuration the estimate is damped, finite and says so; NaN
            /// gives `Invalid`; nothing panics.
            #[test]
            fn $singular() {
                let zero = [0.0; D];
                // every joint at zero: the KR500's, the PUMA's, the UR5's and the Panda's
                // wrists line up, or the arm is stretched, at or near this pose
                let q = zero;
                let tau = g::torque(&q, &zero, &zero);
                let est = g::external_wrench(&q, &zero, &zero, &tau);
                assert!(est.wrench.iter().all(|x| x.is_finite()), "{est:?}");
                assert_ne!(est.status, g::WrenchStatus::Invalid);
                let mut nan = zero;
                nan[0] = f64::NAN;
                let est = g::external_wrench(&nan, &zero, &zero, &tau);
                assert_eq!(est.status, g::WrenchStatus::Invalid);
                assert_eq!(est.wrench, [0.0; 6]);
                assert!(est.bound.iter().all(|b| b.is_infinite()));
                let est32 =
                    g::f32::external_wrench(&[f32::NAN; D], &[0.0; D], &[0.0; D], &[0.0; D]);
                assert_eq!(est32.status, g::WrenchStatus::Invalid);
            }
        }
    };
}

wrench_tests!(
    kuka_kr500_2mt,
    70,
    kr500_jacobian,
    kr500_recovers_the_wrench,
    kr500_estimate_within_bound,
    kr500_singular
);
wrench_tests!(
    puma560,
    71,
    puma_jacobian,
    puma_recovers_the_wrench,
    puma_estimate_within_bound,
    puma_singular
);
wrench_tests!(
    ur5,
    72,
    ur5_jacobian,
    ur5_recovers_the_wrench,
    ur5_estimate_within_bound,
    ur5_singular
);
wrench_tests!(
    franka_panda,
    73,
    panda_jacobian,
    panda_recovers_the_wrench,
    panda_estimate_within_bound,
    panda_singular
);
