//! The states every function is evaluated at, computed by the compiler (const evaluation)
//! from the box of the generated module: nothing of it runs on the target, the image holds
//! the table. Most states lie inside the box; the rest each leave it in one coordinate
//! (just beyond a limit, far beyond it, infinite or NaN), where `in_box` must say false.

/// A state `(q, q̇, q̈)` and whether it was built inside the box.
#[derive(Debug, Clone, Copy)]
pub struct State<F, const N: usize> {
    pub q: [F; N],
    pub qd: [F; N],
    pub qdd: [F; N],
    pub inside: bool,
}

/// States inside the box, per robot.
pub const INSIDE: usize = 256;
/// States outside the box, per robot.
pub const OUTSIDE: usize = 32;
/// All the states of a robot: the inside ones first.
pub const COUNT: usize = INSIDE + OUTSIDE;

/// splitmix64: a fixed sequence from `seed`, the same on every machine.
const fn next_u64(seed: &mut u64) -> u64 {
    *seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Uniform in `[0, 1)`.
const fn next_unit(seed: &mut u64) -> f64 {
    (next_u64(seed) >> 11) as f64 / (1u64 << 53) as f64
}

/// A point of `[lo, hi]` kept 0.5 % of the width away from each limit, so that its rounding
/// to `f32` stays inside too.
const fn inside_range(seed: &mut u64, range: [f64; 2]) -> f64 {
    let width = range[1] - range[0];
    range[0] + width * (0.005 + 0.99 * next_unit(seed))
}

const fn inside_vector<const N: usize>(seed: &mut u64, ranges: &[[f64; 2]; N]) -> [f64; N] {
    let mut x = [0.0; N];
    let mut i = 0;
    while i < N {
        x[i] = inside_range(seed, ranges[i]);
        i += 1;
    }
    x
}

/// `INSIDE` states inside the box `(position, velocity, acceleration)`, then `OUTSIDE` states
/// each with one coordinate out of it.
pub const fn states<const N: usize>(
    position: &[[f64; 2]; N],
    velocity: &[[f64; 2]; N],
    acceleration: &[[f64; 2]; N],
    seed: u64,
) -> [State<f64, N>; COUNT] {
    let mut seed = seed;
    let empty = State {
        q: [0.0; N],
        qd: [0.0; N],
        qdd: [0.0; N],
        inside: true,
    };
    let mut all = [empty; COUNT];
    let mut k = 0;
    while k < COUNT {
        let mut s = State {
            q: inside_vector(&mut seed, position),
            qd: inside_vector(&mut seed, velocity),
            qdd: inside_vector(&mut seed, acceleration),
            inside: true,
        };
        if k >= INSIDE {
            let outside = k - INSIDE;
            let joint = outside % N;
            let [lo, hi] = position[joint];
            let width = hi - lo;
            s.inside = false;
            match outside % 8 {
                0 => s.q[joint] = hi + 0.01 * width,
                1 => s.q[joint] = lo - 0.01 * width,
                2 => s.qd[joint] = velocity[joint][1] * 1.5 + 0.1,
                3 => s.qdd[joint] = acceleration[joint][0] * 1.5 - 0.1,
                4 => s.q[joint] = f64::NAN,
                5 => s.q[joint] = f64::INFINITY,
                // beyond 2^14 rad: the sine kernel's cold path in f32
                6 => s.q[joint] = 20000.5,
                _ => s.q[joint] = -1.0e30,
            }
        }
        all[k] = s;
        k += 1;
    }
    all
}

const fn narrow_vector<const N: usize>(x: &[f64; N]) -> [f32; N] {
    let mut y = [0.0f32; N];
    let mut i = 0;
    while i < N {
        y[i] = x[i] as f32;
        i += 1;
    }
    y
}

/// The states rounded to `f32` (inside ones stay inside: see `inside_range`).
pub const fn narrow<const N: usize>(all: &[State<f64, N>; COUNT]) -> [State<f32, N>; COUNT] {
    let empty = State {
        q: [0.0f32; N],
        qd: [0.0f32; N],
        qdd: [0.0f32; N],
        inside: true,
    };
    let mut out = [empty; COUNT];
    let mut k = 0;
    while k < COUNT {
        out[k] = State {
            q: narrow_vector(&all[k].q),
            qd: narrow_vector(&all[k].qd),
            qdd: narrow_vector(&all[k].qdd),
            inside: all[k].inside,
        };
        k += 1;
    }
    out
}

use crate::models::{kr500, panda};

pub const KR500: [State<f64, { kr500::DOF }>; COUNT] = states(
    &kr500::BOX_POSITION,
    &kr500::BOX_VELOCITY,
    &kr500::BOX_ACCELERATION,
    0x6b72_3530_30,
);
pub const PANDA: [State<f64, { panda::DOF }>; COUNT] = states(
    &panda::BOX_POSITION,
    &panda::BOX_VELOCITY,
    &panda::BOX_ACCELERATION,
    0x7061_6e64_61,
);
pub const KR500_F32: [State<f32, { kr500::DOF }>; COUNT] = narrow(&KR500);
pub const PANDA_F32: [State<f32, { panda::DOF }>; COUNT] = narrow(&PANDA);
