//! States per second on one core: the KR500's top-level `torque` and
//! `mass_matrix_and_h_vector` called state by state, against `mod lanes` (`LANES` states per
//! call) through its slice drivers (one array per state in and out) and on states already in
//! the lane layout (`[j][l]`: what a caller holding its horizon that way saves is the moves
//! in and out of the layout).
//!
//! A second table times the derivatives state by state against the functions they
//! differentiate: `torque_derivatives` (top level and `exact`) against `torque`, and
//! `forward_dynamics_derivatives` against `forward_dynamics`, at the torques of the states.
//!
//! Each pass evaluates the same 1024 states of the workspace box; a case's figure is the
//! median of 15 timed runs of enough passes to take about 20 ms. Run
//! `cargo run --release -p dynsimp-lanes-bench`, and with `RUSTFLAGS="-C target-cpu=native"`
//! for the fused multiply-adds and 256-bit registers.

use std::hint::black_box;
use std::time::Instant;

#[allow(clippy::all, dead_code)]
mod kr500 {
    include!(concat!(env!("OUT_DIR"), "/kr500.rs"));
}

use kr500 as g;
use kr500::lanes::{self, LANES};

const N: usize = g::DOF;
const STATES: usize = 1024;
const RUNS: usize = 15;
type Vector = [f64; N];
type Lanes = [[f64; LANES]; N];

/// Deterministic uniform numbers in [0, 1) (splitmix64).
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn states(&mut self, r: &[[f64; 2]; N]) -> Vec<Vector> {
        (0..STATES)
            .map(|_| std::array::from_fn(|j| r[j][0] + (r[j][1] - r[j][0]) * self.next()))
            .collect()
    }
}

/// The states in groups of `LANES`, joint `j` of state `l` at `[j][l]`.
fn grouped(x: &[Vector]) -> Vec<Lanes> {
    x.chunks(LANES)
        .map(|c| std::array::from_fn(|j| std::array::from_fn(|l| c[l][j])))
        .collect()
}

/// Million states per second of `pass` (which evaluates `STATES` states).
fn rate(mut pass: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut passes = 0u32;
    while start.elapsed().as_secs_f64() < 0.02 {
        pass();
        passes += 1;
    }
    let mut runs: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..passes {
                pass();
            }
            (passes as usize * STATES) as f64 / t.elapsed().as_secs_f64() / 1e6
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[RUNS / 2]
}

fn main() {
    let mut u = Uniform(42);
    let (q, qd, qdd) = (
        u.states(&g::BOX_POSITION),
        u.states(&g::BOX_VELOCITY),
        u.states(&g::BOX_ACCELERATION),
    );
    let (gq, gqd, gqdd) = (grouped(&q), grouped(&qd), grouped(&qdd));
    let mut t = vec![[0.0; N]; STATES];
    let mut lt = vec![[[0.0; LANES]; N]; STATES / LANES];
    let mut mh = vec![([[0.0; N]; N], [0.0; N]); STATES];
    let (mut m, mut h) = (vec![[[0.0; N]; N]; STATES], vec![[0.0; N]; STATES]);
    let mut lmh = vec![([[[0.0; LANES]; N]; N], [[0.0; LANES]; N]); STATES / LANES];
    let torque = [
        rate(|| {
            for (((o, q), qd), qdd) in t.iter_mut().zip(black_box(&q)).zip(&qd).zip(&qdd) {
                *o = g::torque(q, qd, qdd);
            }
            black_box(&t);
        }),
        rate(|| {
            lanes::torque_batch(black_box(&q), &qd, &qdd, &mut t);
            black_box(&t);
        }),
        rate(|| {
            for (((o, q), qd), qdd) in lt.iter_mut().zip(black_box(&gq)).zip(&gqd).zip(&gqdd) {
                *o = lanes::torque(q, qd, qdd);
            }
            black_box(&lt);
        }),
    ];
    let fused = [
        rate(|| {
            for ((o, q), qd) in mh.iter_mut().zip(black_box(&q)).zip(&qd) {
                *o = g::mass_matrix_and_h_vector(q, qd);
            }
            black_box(&mh);
        }),
        rate(|| {
            lanes::mass_matrix_and_h_vector_batch(black_box(&q), &qd, &mut m, &mut h);
            black_box((&m, &h));
        }),
        rate(|| {
            for ((o, q), qd) in lmh.iter_mut().zip(black_box(&gq)).zip(&gqd) {
                *o = lanes::mass_matrix_and_h_vector(q, qd);
            }
            black_box(&lmh);
        }),
    ];
    let tau: Vec<Vector> = q
        .iter()
        .zip(&qd)
        .zip(&qdd)
        .map(|((q, qd), qdd)| g::exact::torque(q, qd, qdd))
        .collect();
    let mut d = vec![([[0.0; N]; N], [[0.0; N]; N]); STATES];
    let mut fd = vec![None; STATES];
    let mut fdd = vec![None; STATES];
    let derivatives = [
        (
            "`torque`",
            rate(|| {
                for (((o, q), qd), qdd) in t.iter_mut().zip(black_box(&q)).zip(&qd).zip(&qdd) {
                    *o = g::torque(q, qd, qdd);
                }
                black_box(&t);
            }),
        ),
        (
            "`torque_derivatives`",
            rate(|| {
                for (((o, q), qd), qdd) in d.iter_mut().zip(black_box(&q)).zip(&qd).zip(&qdd) {
                    *o = g::torque_derivatives(q, qd, qdd);
                }
                black_box(&d);
            }),
        ),
        (
            "`exact::torque_derivatives`",
            rate(|| {
                for (((o, q), qd), qdd) in d.iter_mut().zip(black_box(&q)).zip(&qd).zip(&qdd) {
                    *o = g::exact::torque_derivatives(q, qd, qdd);
                }
                black_box(&d);
            }),
        ),
        (
            "`exact::forward_dynamics`",
            rate(|| {
                for (((o, q), qd), tau) in fd.iter_mut().zip(black_box(&q)).zip(&qd).zip(&tau) {
                    *o = g::exact::forward_dynamics(q, qd, tau);
                }
                black_box(&fd);
            }),
        ),
        (
            "`forward_dynamics_derivatives`",
            rate(|| {
                for (((o, q), qd), tau) in fdd.iter_mut().zip(black_box(&q)).zip(&qd).zip(&tau) {
                    *o = g::forward_dynamics_derivatives(q, qd, tau);
                }
                black_box(&fdd);
            }),
        ),
    ];
    println!("KR500, state by state, million states per second on one core (median of {RUNS})");
    println!("| function | rate | time per state | time / `torque`'s |");
    println!("| --- | ---: | ---: | ---: |");
    for (name, r) in derivatives {
        println!(
            "| {name} | {r:.3} | {:.0} ns | {:.2}× |",
            1e3 / r,
            derivatives[0].1 / r
        );
    }
    println!();
    println!("KR500, {LANES} lanes, million states per second on one core (median of {RUNS})");
    println!("| function | scalar loop | lanes, slice driver | lanes, in layout | driver / scalar | layout / scalar |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: |");
    for (name, r) in [("torque", torque), ("mass_matrix_and_h_vector", fused)] {
        println!(
            "| `{name}` | {:.2} | {:.2} | {:.2} | {:.2}× | {:.2}× |",
            r[0],
            r[1],
            r[2],
            r[1] / r[0],
            r[2] / r[0]
        );
    }
}
