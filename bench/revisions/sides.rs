//! The top-level functions of two generated modules `a` and `b` of the same robot, side by
//! side: each group times `a` then `b` on the same states (see run.sh).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use revisions::{a, b};

const N: usize = a::DOF;
const STATES: usize = 1024;

type States = Vec<([f64; N], [f64; N], [f64; N])>;

fn states() -> States {
    let mut rng = StdRng::seed_from_u64(7);
    let mut draw = |r: &[[f64; 2]; N]| -> [f64; N] {
        std::array::from_fn(|i| rng.gen_range(r[i][0]..=r[i][1]))
    };
    (0..STATES)
        .map(|_| {
            (
                draw(&a::BOX_POSITION),
                draw(&a::BOX_VELOCITY),
                draw(&a::BOX_ACCELERATION),
            )
        })
        .collect()
}

fn close(x: &[f64], y: &[f64]) -> bool {
    x.iter()
        .zip(y)
        .all(|(u, v)| (u - v).abs() <= 1e-9 * (1.0 + u.abs().max(v.abs())))
}

/// Both sides compute the same values: what is timed is the same computation.
fn check(s: &States) {
    for (q, qd, qdd) in s {
        let m = |x: [[f64; N]; N]| x.concat();
        assert!(close(&m(a::mass_matrix(q)), &m(b::mass_matrix(q))), "mass_matrix differs");
        assert!(close(&a::h_vector(q, qd), &b::h_vector(q, qd)), "h_vector differs");
        assert!(close(&a::torque(q, qd, qdd), &b::torque(q, qd, qdd)), "torque differs");
        assert!(close(&a::gravity(q), &b::gravity(q)), "gravity differs");
        assert!(
            close(&a::exact::torque(q, qd, qdd), &b::exact::torque(q, qd, qdd)),
            "exact::torque differs"
        );
    }
    println!("checked: a and b agree at {} states", s.len());
}

macro_rules! side_by_side {
    ($c:expr, $s:expr, $name:literal, |$q:ident, $qd:ident, $qdd:ident| $a:expr, $b:expr) => {{
        let mut g = $c.benchmark_group($name);
        let mut k = 0;
        g.bench_function("a", |bench| {
            bench.iter(|| {
                let ($q, $qd, $qdd) = &$s[k % STATES];
                k += 1;
                black_box($a)
            })
        });
        let mut k = 0;
        g.bench_function("b", |bench| {
            bench.iter(|| {
                let ($q, $qd, $qdd) = &$s[k % STATES];
                k += 1;
                black_box($b)
            })
        });
        g.finish();
    }};
}

fn bench(c: &mut Criterion) {
    let s = states();
    check(&s);
    side_by_side!(c, s, "mass_matrix", |q, _qd, _qdd| a::mass_matrix(black_box(q)), b::mass_matrix(black_box(q)));
    side_by_side!(c, s, "h_vector", |q, qd, _qdd| a::h_vector(black_box(q), black_box(qd)), b::h_vector(black_box(q), black_box(qd)));
    side_by_side!(c, s, "torque", |q, qd, qdd| a::torque(black_box(q), black_box(qd), black_box(qdd)), b::torque(black_box(q), black_box(qd), black_box(qdd)));
    side_by_side!(c, s, "gravity", |q, _qd, _qdd| a::gravity(black_box(q)), b::gravity(black_box(q)));
    side_by_side!(c, s, "exact_torque", |q, qd, qdd| a::exact::torque(black_box(q), black_box(qd), black_box(qdd)), b::exact::torque(black_box(q), black_box(qd), black_box(qdd)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
