//! States per second on one core: the KR500's top-level `torque` and
//! `mass_matrix_and_h_vector` called state by state, against `mod lanes` (`LANES` states per
//! call) through its slice drivers (`torque_batch`, one array per state in and out) and on
//! states already in the lane layout (`[j][l]`, what a caller holding a horizon that way
//! saves: the moves in and out of the layout).
//!
//! Each iteration evaluates the same 1024 random states of the workspace box; criterion's
//! throughput is states per second. `cargo bench --bench lanes -- --warm-up-time 1
//! --measurement-time 3`, and with `RUSTFLAGS="-C target-cpu=native"` for the fused
//! multiply-adds and 256-bit registers.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dynsimp::kuka_kr500_2mt as g;
use g::lanes::{self, LANES};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const N: usize = g::DOF;
const STATES: usize = 1024;
type Vector = [f64; N];
type Lanes = [[f64; LANES]; N];

fn draw(rng: &mut StdRng, r: &[[f64; 2]; N]) -> Vec<Vector> {
    (0..STATES)
        .map(|_| std::array::from_fn(|j| rng.gen_range(r[j][0]..=r[j][1])))
        .collect()
}

/// The states in groups of `LANES`, joint `j` of state `l` at `[j][l]`.
fn grouped(x: &[Vector]) -> Vec<Lanes> {
    x.chunks(LANES)
        .map(|c| std::array::from_fn(|j| std::array::from_fn(|l| c[l][j])))
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(42);
    let q = draw(&mut rng, &g::BOX_POSITION);
    let qd = draw(&mut rng, &g::BOX_VELOCITY);
    let qdd = draw(&mut rng, &g::BOX_ACCELERATION);
    let (gq, gqd, gqdd) = (grouped(&q), grouped(&qd), grouped(&qdd));
    let mut group = c.benchmark_group("kr500 states");
    group.throughput(Throughput::Elements(STATES as u64));
    group.bench_function("torque/scalar loop", |b| {
        let mut out = vec![[0.0; N]; STATES];
        b.iter(|| {
            for (((o, q), qd), qdd) in out.iter_mut().zip(&q).zip(&qd).zip(&qdd) {
                *o = g::torque(black_box(q), qd, qdd);
            }
            black_box(&out);
        })
    });
    group.bench_function("torque/lanes batch", |b| {
        let mut out = vec![[0.0; N]; STATES];
        b.iter(|| {
            lanes::torque_batch(black_box(&q), &qd, &qdd, &mut out);
            black_box(&out);
        })
    });
    group.bench_function("torque/lanes in layout", |b| {
        let mut out = vec![[[0.0; LANES]; N]; STATES / LANES];
        b.iter(|| {
            for (((o, q), qd), qdd) in out.iter_mut().zip(&gq).zip(&gqd).zip(&gqdd) {
                *o = lanes::torque(black_box(q), qd, qdd);
            }
            black_box(&out);
        })
    });
    group.bench_function("mass_matrix_and_h_vector/scalar loop", |b| {
        let mut out = vec![([[0.0; N]; N], [0.0; N]); STATES];
        b.iter(|| {
            for ((o, q), qd) in out.iter_mut().zip(&q).zip(&qd) {
                *o = g::mass_matrix_and_h_vector(black_box(q), qd);
            }
            black_box(&out);
        })
    });
    group.bench_function("mass_matrix_and_h_vector/lanes batch", |b| {
        let (mut m, mut h) = (vec![[[0.0; N]; N]; STATES], vec![[0.0; N]; STATES]);
        b.iter(|| {
            lanes::mass_matrix_and_h_vector_batch(black_box(&q), &qd, &mut m, &mut h);
            black_box((&m, &h));
        })
    });
    group.bench_function("mass_matrix_and_h_vector/lanes in layout", |b| {
        let mut out = vec![([[[0.0; LANES]; N]; N], [[0.0; LANES]; N]); STATES / LANES];
        b.iter(|| {
            for ((o, q), qd) in out.iter_mut().zip(&gq).zip(&gqd) {
                *o = lanes::mass_matrix_and_h_vector(black_box(q), qd);
            }
            black_box(&out);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
