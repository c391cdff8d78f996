//! Ratios of two generated functions measured in alternating rounds, for a machine whose speed
//! drifts between criterion's groups (a shared VM): each round times every case once over the
//! same 1024 random states of the KR500's workspace, in turn, and the ratios are taken between
//! the per-round medians. Cases: `with_params` (the base parameters read at run time) against
//! `exact` (the same recursive model with them baked in); `regressor`, the top-level `torque`
//! (negligible parameters removed) and the `torque` pruned to error budgets of 0.1 %, 1 % and
//! 5 % (`dynsimp_budget_variants`) against `exact::torque`; the top-level forward dynamics
//! against the top-level `mass_matrix_and_h_vector` it calls (what the factorisation and the
//! solves add), and the exact one against the exact `mass_matrix_and_h_vector`. The third
//! argument is `q̈` for the torques and `τ` for forward dynamics (a state of the box either way:
//! only the time is kept).
//!
//! `RUSTFLAGS="-C target-cpu=native" cargo bench --bench interleaved [-- ROUNDS]`

use std::hint::black_box;
use std::time::Instant;

use dynsimp::kuka_kr500_2mt as g;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const N: usize = 6;
const STATES: usize = 1024;

type Case = (&'static str, Box<dyn Fn(&[f64; N], &[f64; N], &[f64; N])>);

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(200);
    let mut rng = StdRng::seed_from_u64(42);
    let mut draw = |r: &[[f64; 2]; N]| -> [f64; N] {
        std::array::from_fn(|i| rng.gen_range(r[i][0]..=r[i][1]))
    };
    let states: Vec<[[f64; N]; 3]> = (0..STATES)
        .map(|_| {
            [
                draw(&g::BOX_POSITION),
                draw(&g::BOX_VELOCITY),
                draw(&g::BOX_ACCELERATION),
            ]
        })
        .collect();
    let p = g::with_params::Params::FILE;
    let cases: Vec<Case> = vec![
        (
            "exact::mass_matrix",
            Box::new(|q, _, _| {
                black_box(g::exact::mass_matrix(q));
            }),
        ),
        (
            "with_params::mass_matrix",
            Box::new(move |q, _, _| {
                black_box(g::with_params::mass_matrix(q, black_box(&p)));
            }),
        ),
        (
            "exact::mass_matrix_and_h_vector",
            Box::new(|q, qd, _| {
                black_box(g::exact::mass_matrix_and_h_vector(q, qd));
            }),
        ),
        (
            "with_params::mass_matrix_and_h_vector",
            Box::new(move |q, qd, _| {
                black_box(g::with_params::mass_matrix_and_h_vector(
                    q,
                    qd,
                    black_box(&p),
                ));
            }),
        ),
        (
            "exact::torque",
            Box::new(|q, qd, qdd| {
                black_box(g::exact::torque(q, qd, qdd));
            }),
        ),
        (
            "with_params::torque",
            Box::new(move |q, qd, qdd| {
                black_box(g::with_params::torque(q, qd, qdd, black_box(&p)));
            }),
        ),
        (
            "regressor",
            Box::new(|q, qd, qdd| {
                black_box(g::regressor(q, qd, qdd));
            }),
        ),
        (
            "torque (top level)",
            Box::new(|q, qd, qdd| {
                black_box(g::torque(q, qd, qdd));
            }),
        ),
        (
            "torque, budget 0.1 %",
            Box::new(|q, qd, qdd| {
                black_box(dynsimp_budget_variants::kr500_0_1pct::torque(q, qd, qdd));
            }),
        ),
        (
            "torque, budget 1 %",
            Box::new(|q, qd, qdd| {
                black_box(dynsimp_budget_variants::kr500_1pct::torque(q, qd, qdd));
            }),
        ),
        (
            "torque, budget 5 %",
            Box::new(|q, qd, qdd| {
                black_box(dynsimp_budget_variants::kr500_5pct::torque(q, qd, qdd));
            }),
        ),
        (
            "mass_matrix_and_h_vector (top level)",
            Box::new(|q, qd, _| {
                black_box(g::mass_matrix_and_h_vector(q, qd));
            }),
        ),
        (
            "forward_dynamics (top level)",
            Box::new(|q, qd, tau| {
                black_box(g::forward_dynamics(q, qd, tau));
            }),
        ),
        (
            "exact::forward_dynamics",
            Box::new(|q, qd, tau| {
                black_box(g::exact::forward_dynamics(q, qd, tau));
            }),
        ),
    ];
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); cases.len()];
    for _ in 0..rounds {
        for (k, (_, f)) in cases.iter().enumerate() {
            let start = Instant::now();
            for s in &states {
                f(black_box(&s[0]), black_box(&s[1]), black_box(&s[2]));
            }
            times[k].push(start.elapsed().as_secs_f64() * 1e9 / STATES as f64);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let medians: Vec<f64> = times.iter_mut().map(median).collect();
    println!("{rounds} alternating rounds of {STATES} states, median ns per call:");
    for ((name, _), m) in cases.iter().zip(&medians) {
        println!("  {name:<40} {m:8.1}");
    }
    for (a, b) in [
        (1, 0),
        (3, 2),
        (5, 4),
        (6, 4),
        (7, 4),
        (8, 4),
        (9, 4),
        (10, 4),
        (12, 11),
        (13, 2),
    ] {
        println!(
            "  {} / {}: {:.3}",
            cases[a].0,
            cases[b].0,
            medians[a] / medians[b]
        );
    }
}
