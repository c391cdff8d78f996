//! Time of the sines and cosines a generated model starts with: six joint angles per call
//! (a six-axis arm), `libm::sincos` against the kernel of `src/emit/sincos_kernel.rs`, in
//! `f64` and `f32`. The six calls are independent, as in a model, so the kernel's
//! throughput is measured, not one call's latency. Angles cycle through 1024 random states
//! in [−π, π]. A branch predictor can learn a cycle of 6 × 1024 branch outcomes, which
//! flatters `libm` (its reduction branches on the range and sign of the angle): the
//! `…_65536_states` groups repeat the comparison with a cycle it cannot learn.
//!
//! `cargo bench -p dynsimp-codegen --bench sincos` (add `-- --quick` for a short run).
//! `kernel_all` is what generated code calls: `sincos_all` over the six angles, one range
//! check for all of them, which lets LLVM vectorise the evaluation (try also with
//! `RUSTFLAGS="-C target-cpu=native"`).

#[allow(dead_code)]
#[path = "../src/emit/sincos_kernel.rs"]
mod kernel;

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const DOF: usize = 6;

fn states(n: usize) -> Vec<[f64; DOF]> {
    let mut rng = StdRng::seed_from_u64(0x5eed_be9c);
    (0..n)
        .map(|_| core::array::from_fn(|_| rng.gen_range(-PI..PI)))
        .collect()
}

/// Six independent calls, written out.
#[inline(always)]
fn six<T: Copy, F: Fn(T) -> (T, T)>(q: &[T; DOF], f: F) -> [(T, T); DOF] {
    [f(q[0]), f(q[1]), f(q[2]), f(q[3]), f(q[4]), f(q[5])]
}

/// All six at once.
#[inline(always)]
fn all<T: Copy, F: Fn([T; DOF]) -> ([T; DOF], [T; DOF])>(
    q: &[T; DOF],
    f: F,
) -> ([T; DOF], [T; DOF]) {
    f(*q)
}

macro_rules! bench_variant {
    ($group:expr, $name:expr, $states:expr, $form:ident, $f:expr) => {
        $group.bench_function($name, |b| {
            let states = $states;
            let mut i = 0usize;
            b.iter(|| {
                let q = black_box(&states[i]);
                i = (i + 1) % states.len();
                black_box($form(q, $f))
            })
        });
    };
}

fn sincos_f64(c: &mut Criterion) {
    for n in [1024, 65536] {
        let states = states(n);
        let mut group = c.benchmark_group(format!("sincos_f64_x6_{n}_states"));
        bench_variant!(group, "libm", &states, six, libm::sincos);
        bench_variant!(group, "kernel", &states, six, kernel::sincos);
        bench_variant!(group, "kernel_all", &states, all, kernel::sincos_all);
        group.finish();
    }
}

fn sincos_f32(c: &mut Criterion) {
    for n in [1024, 65536] {
        let states: Vec<[f32; DOF]> = states(n).iter().map(|q| q.map(|a| a as f32)).collect();
        let mut group = c.benchmark_group(format!("sincos_f32_x6_{n}_states"));
        bench_variant!(group, "libm", &states, six, libm::sincosf);
        bench_variant!(group, "kernel", &states, six, kernel::sincosf);
        bench_variant!(group, "kernel_all", &states, all, kernel::sincosf_all);
        group.finish();
    }
}

criterion_group!(benches, sincos_f64, sincos_f32);
criterion_main!(benches);
