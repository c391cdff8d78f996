//! The `f32` module's own box and bounds, for every bundled robot: its box (`f32::BOX_*`) lies
//! inside the top level's double-precision box with nothing of `f32` between the two ends,
//! its `*_ERROR_BOUND_F32` are at least the double-precision bounds with no `f32` between,
//! and `f32::in_box` says of an `f32` state what the top level's `in_box` says of the same
//! values in `f64`, at states drawn on, next to and across the box's faces.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// `lo32..=hi32` is the set of `f32` values in `[lo, hi]`.
fn check_inward(what: &str, f32_box: &[[f32; 2]], f64_box: &[[f64; 2]]) {
    assert_eq!(f32_box.len(), f64_box.len());
    for (j, (r32, r)) in f32_box.iter().zip(f64_box).enumerate() {
        let (lo, hi) = (f64::from(r32[0]), f64::from(r32[1]));
        assert!(
            lo >= r[0] && hi <= r[1],
            "{what}[{j}]: {r32:?} outside {r:?}"
        );
        assert!(
            f64::from(r32[0].next_down()) < r[0] && f64::from(r32[1].next_up()) > r[1],
            "{what}[{j}]: {r32:?} is not the tightest inside {r:?}"
        );
    }
}

/// Each `f32` entry is the smallest `f32` at or above the `f64` one.
fn check_upward(what: &str, b32: &[f32], b: &[f64]) {
    assert_eq!(b32.len(), b.len());
    for (i, (&u, &v)) in b32.iter().zip(b).enumerate() {
        assert!(f64::from(u) >= v, "{what}[{i}]: {u} below {v}");
        assert!(
            f64::from(u.next_down()) < v,
            "{what}[{i}]: {u} is not the smallest f32 at or above {v}"
        );
    }
}

/// A value of `[lo, hi]` in `f32`, or next to one of its ends (just inside or outside, as
/// `f32` sees it), or beyond it.
fn draw(rng: &mut StdRng, r: [f64; 2]) -> f32 {
    let end = if rng.gen_bool(0.5) { r[0] } else { r[1] };
    let near = end as f32;
    match rng.gen_range(0..6) {
        0 => rng.gen_range(r[0]..=r[1]) as f32,
        1 => near,
        2 => near.next_up(),
        3 => near.next_down(),
        4 => (end * rng.gen_range(0.9..1.1)) as f32,
        _ => (end + (r[1] - r[0]) * rng.gen_range(-0.01..0.01)) as f32,
    }
}

macro_rules! f32_box_tests {
    ($robot:ident, $seed:expr $(, coriolis = $c:ident)? $(, friction = $f:ident)?) => {
        mod $robot {
            use super::*;
            use dynsimp::$robot as top;
            use top::f32 as m;
            const D: usize = top::DOF;

            #[test]
            fn box_is_inside_the_double_precision_box() {
                check_inward("BOX_POSITION", &m::BOX_POSITION, &top::BOX_POSITION);
                check_inward("BOX_VELOCITY", &m::BOX_VELOCITY, &top::BOX_VELOCITY);
                check_inward("BOX_ACCELERATION", &m::BOX_ACCELERATION, &top::BOX_ACCELERATION);
            }

            #[test]
            fn bounds_are_rounded_up() {
                let flat32 = |b: &[[f32; D]; D]| b.iter().flatten().copied().collect::<Vec<_>>();
                let flat = |b: &[[f64; D]; D]| b.iter().flatten().copied().collect::<Vec<_>>();
                check_upward(
                    "MASS_MATRIX_ERROR_BOUND",
                    &flat32(&m::MASS_MATRIX_ERROR_BOUND_F32),
                    &flat(&m::MASS_MATRIX_ERROR_BOUND),
                );
                check_upward("H_VECTOR_ERROR_BOUND", &m::H_VECTOR_ERROR_BOUND_F32, &m::H_VECTOR_ERROR_BOUND);
                check_upward("TORQUE_ERROR_BOUND", &m::TORQUE_ERROR_BOUND_F32, &m::TORQUE_ERROR_BOUND);
                check_upward("GRAVITY_ERROR_BOUND", &m::GRAVITY_ERROR_BOUND_F32, &m::GRAVITY_ERROR_BOUND);
                $(
                    let _ = stringify!($c);
                    check_upward(
                        "CORIOLIS_ERROR_BOUND",
                        &flat32(&m::CORIOLIS_ERROR_BOUND_F32),
                        &flat(&m::CORIOLIS_ERROR_BOUND),
                    );
                )?
                $(
                    let _ = stringify!($f);
                    check_upward("FRICTION_ERROR_BOUND", &m::FRICTION_ERROR_BOUND_F32, &m::FRICTION_ERROR_BOUND);
                )?
            }

            #[test]
            fn in_box_agrees_with_the_double_precision_test() {
                let mut rng = StdRng::seed_from_u64($seed);
                let (mut inside, mut outside) = (0, 0);
                for _ in 0..20_000 {
                    // most states differ from an inside one in one coordinate
                    let mut q: [f32; D] = std::array::from_fn(|j| {
                        rng.gen_range(top::BOX_POSITION[j][0]..=top::BOX_POSITION[j][1]) as f32
                    });
                    let mut qd: [f32; D] = std::array::from_fn(|j| {
                        rng.gen_range(top::BOX_VELOCITY[j][0]..=top::BOX_VELOCITY[j][1]) as f32
                    });
                    let mut qdd: [f32; D] = std::array::from_fn(|j| {
                        rng.gen_range(top::BOX_ACCELERATION[j][0]..=top::BOX_ACCELERATION[j][1]) as f32
                    });
                    let j = rng.gen_range(0..D);
                    match rng.gen_range(0..4) {
                        0 => q[j] = draw(&mut rng, top::BOX_POSITION[j]),
                        1 => qd[j] = draw(&mut rng, top::BOX_VELOCITY[j]),
                        2 => qdd[j] = draw(&mut rng, top::BOX_ACCELERATION[j]),
                        _ => q[j] = f32::NAN,
                    }
                    let wide = |v: &[f32; D]| v.map(f64::from);
                    let (q64, qd64, qdd64) = (wide(&q), wide(&qd), wide(&qdd));
                    let want = top::in_box(&q64, &qd64, &qdd64);
                    assert_eq!(m::in_box(&q, &qd, &qdd), want, "{q:?} {qd:?} {qdd:?}");
                    assert_eq!(m::in_box_q_qd(&q, &qd), top::in_box_q_qd(&q64, &qd64));
                    assert_eq!(m::in_box_q(&q), top::in_box_q(&q64));
                    if want {
                        inside += 1;
                    } else {
                        outside += 1;
                    }
                }
                assert!(inside > 1000 && outside > 1000, "{inside} inside, {outside} outside");
            }
        }
    };
}

f32_box_tests!(kuka_kr500_2mt, 90, coriolis = yes);
f32_box_tests!(kuka_kr500_2mt_track, 91, coriolis = yes);
f32_box_tests!(kuka_kr500_2mt_urdf, 92, coriolis = yes);
f32_box_tests!(puma560, 93, coriolis = yes, friction = yes);
f32_box_tests!(ur5, 94, coriolis = yes);
f32_box_tests!(franka_panda, 95);
