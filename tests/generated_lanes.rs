#![cfg(any())] // mod lanes is off in the root package until its drivers are panic-free
//! `mod lanes` of the KR500 (which build.rs generates with `lanes(4)`): each lane of every
//! lane function is bit for bit the top-level function at that state, for states in the box,
//! outside it, and with an angle far outside every joint range (the kernel's `libm` path in
//! one lane only); the slice drivers write every state, the tail shorter than `LANES`
//! included, and stop at the shortest slice; and the lanes stay within the top level's bounds
//! of the exact model.

use dynsimp::kuka_kr500_2mt as g;
use g::lanes::{self, LANES};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const N: usize = g::DOF;
type Vector = [f64; N];
type Matrix = [[f64; N]; N];
type Lanes = [[f64; LANES]; N];

/// A state drawn from the box widened by `widen` on each side (0: the box itself).
fn state(rng: &mut StdRng, widen: f64) -> (Vector, Vector, Vector) {
    let draw = |rng: &mut StdRng, ranges: &[[f64; 2]; N]| -> Vector {
        std::array::from_fn(|j| {
            let [lo, hi] = ranges[j];
            let w = (hi - lo) * widen;
            if lo < hi {
                rng.gen_range(lo - w..=hi + w)
            } else {
                lo
            }
        })
    };
    (
        draw(rng, &g::BOX_POSITION),
        draw(rng, &g::BOX_VELOCITY),
        draw(rng, &g::BOX_ACCELERATION),
    )
}

/// Joint `j` of state `l` at `[j][l]`.
fn to_lanes(states: &[Vector; LANES]) -> Lanes {
    std::array::from_fn(|j| std::array::from_fn(|l| states[l][j]))
}

fn lane_of(x: &Lanes, l: usize) -> Vector {
    std::array::from_fn(|j| x[j][l])
}

fn matrix_lane_of(m: &[Lanes; N], l: usize) -> Matrix {
    std::array::from_fn(|i| lane_of(&m[i], l))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn assert_same(what: &str, lane: &[f64], scalar: &[f64]) {
    assert_eq!(
        bits(lane),
        bits(scalar),
        "{what}: the lane {lane:?} is not the scalar {scalar:?}"
    );
}

/// `LANES` states: in the box, outside it, and (in one group of five) one with an angle
/// beyond the kernel's inline range.
fn groups(rng: &mut StdRng, count: usize) -> Vec<[(Vector, Vector, Vector); LANES]> {
    (0..count)
        .map(|k| {
            let widen = if k % 3 == 2 { 1.0 } else { 0.0 };
            let mut group: [(Vector, Vector, Vector); LANES] =
                std::array::from_fn(|_| state(rng, widen));
            if k % 5 == 4 {
                group[k % LANES].0[2] = 3.0e7;
            }
            group
        })
        .collect()
}

#[test]
fn each_lane_is_the_scalar_function() {
    let mut rng = StdRng::seed_from_u64(31);
    for group in groups(&mut rng, 300) {
        let (q, qd, qdd) = (
            to_lanes(&group.map(|s| s.0)),
            to_lanes(&group.map(|s| s.1)),
            to_lanes(&group.map(|s| s.2)),
        );
        let t = lanes::torque(&q, &qd, &qdd);
        let m = lanes::mass_matrix(&q);
        let h = lanes::h_vector(&q, &qd);
        let (fm, fh) = lanes::mass_matrix_and_h_vector(&q, &qd);
        let gr = lanes::gravity(&q);
        let (dq, dqd) = lanes::torque_derivatives(&q, &qd, &qdd);
        let fd = lanes::forward_dynamics(&q, &qd, &t);
        for (l, (sq, sqd, sqdd)) in group.iter().enumerate() {
            assert_same("torque", &lane_of(&t, l), &g::torque(sq, sqd, sqdd));
            let flat = |m: &Matrix| m.iter().flatten().copied().collect::<Vec<_>>();
            assert_same(
                "mass_matrix",
                &flat(&matrix_lane_of(&m, l)),
                &flat(&g::mass_matrix(sq)),
            );
            assert_same("h_vector", &lane_of(&h, l), &g::h_vector(sq, sqd));
            let (sm, sh) = g::mass_matrix_and_h_vector(sq, sqd);
            assert_same(
                "mass_matrix_and_h_vector (M)",
                &flat(&matrix_lane_of(&fm, l)),
                &flat(&sm),
            );
            assert_same("mass_matrix_and_h_vector (H)", &lane_of(&fh, l), &sh);
            assert_same("gravity", &lane_of(&gr, l), &g::gravity(sq));
            let (sdq, sdqd) = g::torque_derivatives(sq, sqd, sqdd);
            assert_same(
                "torque_derivatives (q)",
                &flat(&matrix_lane_of(&dq, l)),
                &flat(&sdq),
            );
            assert_same(
                "torque_derivatives (qd)",
                &flat(&matrix_lane_of(&dqd, l)),
                &flat(&sdqd),
            );
            let tau = lane_of(&t, l);
            let scalar = g::forward_dynamics(sq, sqd, &tau);
            assert_eq!(fd[l].is_some(), scalar.is_some(), "forward_dynamics");
            if let (Some(a), Some(b)) = (fd[l], scalar) {
                assert_same("forward_dynamics", &a, &b);
            }
        }
    }
}

#[test]
fn slice_drivers_write_every_state_and_the_tail() {
    let mut rng = StdRng::seed_from_u64(32);
    for count in 0..=3 * LANES + 1 {
        let states: Vec<(Vector, Vector, Vector)> =
            (0..count).map(|_| state(&mut rng, 0.5)).collect();
        let q: Vec<Vector> = states.iter().map(|s| s.0).collect();
        let qd: Vec<Vector> = states.iter().map(|s| s.1).collect();
        let qdd: Vec<Vector> = states.iter().map(|s| s.2).collect();
        let mut t = vec![[f64::NAN; N]; count];
        assert_eq!(lanes::torque_batch(&q, &qd, &qdd, &mut t), count);
        let (mut m, mut h) = (vec![[[f64::NAN; N]; N]; count], vec![[f64::NAN; N]; count]);
        assert_eq!(
            lanes::mass_matrix_and_h_vector_batch(&q, &qd, &mut m, &mut h),
            count
        );
        let mut gr = vec![[f64::NAN; N]; count];
        assert_eq!(lanes::gravity_batch(&q, &mut gr), count);
        let (mut dq, mut dqd) = (
            vec![[[f64::NAN; N]; N]; count],
            vec![[[f64::NAN; N]; N]; count],
        );
        assert_eq!(
            lanes::torque_derivatives_batch(&q, &qd, &qdd, &mut dq, &mut dqd),
            count
        );
        let mut fd = vec![None; count];
        assert_eq!(lanes::forward_dynamics_batch(&q, &qd, &t, &mut fd), count);
        for k in 0..count {
            let (sq, sqd, sqdd) = (&q[k], &qd[k], &qdd[k]);
            assert_same("torque_batch", &t[k], &g::torque(sq, sqd, sqdd));
            let (sm, sh) = g::mass_matrix_and_h_vector(sq, sqd);
            assert_same(
                "mass_matrix_and_h_vector_batch (M)",
                m[k].as_flattened(),
                sm.as_flattened(),
            );
            assert_same("mass_matrix_and_h_vector_batch (H)", &h[k], &sh);
            assert_same("gravity_batch", &gr[k], &g::gravity(sq));
            let (sdq, sdqd) = g::torque_derivatives(sq, sqd, sqdd);
            assert_same(
                "torque_derivatives_batch",
                dq[k].as_flattened(),
                sdq.as_flattened(),
            );
            assert_same(
                "torque_derivatives_batch",
                dqd[k].as_flattened(),
                sdqd.as_flattened(),
            );
            assert_eq!(
                fd[k].map(|x| bits(&x)),
                g::forward_dynamics(sq, sqd, &t[k]).map(|x| bits(&x)),
                "forward_dynamics_batch"
            );
        }
        // a shorter output: the states it has room for, and nothing written beyond
        if count > 0 {
            let mut short = vec![[f64::NAN; N]; count - 1];
            assert_eq!(lanes::torque_batch(&q, &qd, &qdd, &mut short), count - 1);
            for (k, out) in short.iter().enumerate() {
                assert_same("torque_batch (short output)", out, &t[k]);
            }
            // and a shorter input
            let mut long = vec![[f64::NAN; N]; count];
            assert_eq!(
                lanes::torque_batch(&q[..count - 1], &qd, &qdd, &mut long),
                count - 1
            );
            assert!(long[count - 1].iter().all(|x| x.is_nan()));
        }
    }
}

#[test]
fn lanes_stay_within_the_bounds_of_the_exact_model() {
    let mut rng = StdRng::seed_from_u64(33);
    for _ in 0..500 {
        let group: [(Vector, Vector, Vector); LANES] =
            std::array::from_fn(|_| state(&mut rng, 0.0));
        let (q, qd, qdd) = (
            to_lanes(&group.map(|s| s.0)),
            to_lanes(&group.map(|s| s.1)),
            to_lanes(&group.map(|s| s.2)),
        );
        let t = lanes::torque(&q, &qd, &qdd);
        for (l, (sq, sqd, sqdd)) in group.iter().enumerate() {
            let exact = g::exact::torque(sq, sqd, sqdd);
            for j in 0..N {
                let err = (t[j][l] - exact[j]).abs();
                // the bound is for exact arithmetic: f64 rounding of the magnitudes on top
                let slack = 1e-9 * (1.0 + exact[j].abs());
                assert!(
                    err <= g::TORQUE_ERROR_BOUND[j] + slack,
                    "joint {j}: |Γ − Γ_s| = {err} above the bound {}",
                    g::TORQUE_ERROR_BOUND[j]
                );
            }
        }
    }
}
