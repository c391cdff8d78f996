//! Every robot of `robots/`: it loads; its symbolic model equals the independent numeric
//! reference (1e-9 relative, 1000 random states of its workspace), in standard and in base
//! parameters; its model simplified with the default thresholds (k_t = 3 %, k_p = 1 %,
//! g = max) stays within its guaranteed bounds at 10^4 sampled states; and it emits.
//!
//! One test per robot, so that they run in parallel; `every_robot_file_is_tested` makes sure
//! that a new file in `robots/` gets one. The time of each stage is measured by
//! `examples/pipeline_times.rs`, not here.

mod common;

use std::path::PathBuf;

use common::robots::{robot_files, robots_dir, with_large_stack};
use common::{reference, relative_difference};
use dynsimp_codegen::harmonic::HarmonicForm;
use dynsimp_codegen::model::{standard, Chain, Model};
use dynsimp_codegen::params::{base_model, base_model_with, BaseModel, Grouping};
use dynsimp_codegen::robot::{load, Inertials, Range, Robot, StateBox};
use dynsimp_codegen::simplify::{simplify, Simplified, Thresholds};
use dynsimp_codegen::symbolic::{Poly, VarKind};
use dynsimp_codegen::Builder;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The robots this file tests, by file stem.
const ROBOTS: [&str; 6] = [
    "franka_panda",
    "kuka_kr500_2mt",
    "kuka_kr500_2mt_track",
    "kuka_kr500_2mt_urdf",
    "puma560",
    "ur5",
];

const STATES: usize = 1000;
const BOUND_SAMPLES: usize = 10_000;

/// `robots/<stem>.toml`, or `robots/large/<stem>.toml` (robots whose generated module is
/// too large for the root package's build for now; see robots/large/franka_panda.toml).
fn robot_file(stem: &str) -> PathBuf {
    let top = robots_dir().join(format!("{stem}.toml"));
    if top.exists() {
        top
    } else {
        robots_dir().join("large").join(format!("{stem}.toml"))
    }
}

fn standard_values(robot: &Robot) -> Vec<f64> {
    let Inertials::Standard(links) = &robot.inertials else {
        panic!("{}: standard parameters needed", robot.name)
    };
    links.iter().flat_map(|l| l.as_array()).collect()
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn flat_reference(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    (0..n * n).map(|k| m[(k / n, k % n)]).collect()
}

/// A state of the box, a tenth of the coordinates on a face (where enclosures are tight).
fn sample(b: &StateBox, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut draw = |rs: &[Range]| -> Vec<f64> {
        rs.iter()
            .map(|r| match rng.gen_range(0..20) {
                0 => r.lo,
                1 => r.hi,
                _ if r.lo < r.hi => rng.gen_range(r.lo..=r.hi),
                _ => r.lo,
            })
            .collect()
    };
    (draw(&b.position), draw(&b.velocity), draw(&b.acceleration))
}

/// Max relative error of `M`, `H` and `τ = M q̈ + H` of `model` (at parameter values
/// `values`) against the reference, over `states` random states of the workspace.
fn worst_against_reference(
    robot: &Robot,
    model: &Model,
    values: &[f64],
    states: usize,
    seed: u64,
) -> f64 {
    let evaluator = model.evaluator();
    let mut rng = StdRng::seed_from_u64(seed);
    let n = robot.dof();
    let mut worst: f64 = 0.0;
    for _ in 0..states {
        let (q, qd, qdd) = sample(&robot.workspace, &mut rng);
        let (m, h) = evaluator.eval(&q, &qd, values);
        let tau: Vec<f64> = (0..n)
            .map(|i| h[i] + (0..n).map(|j| m[i][j] * qdd[j]).sum::<f64>())
            .collect();
        let m_ref = reference::crba(robot, &q);
        let h_ref = reference::h_vector(robot, &q, &qd);
        let tau_ref = reference::rnea(robot, &q, &qd, &qdd);
        worst = worst
            .max(relative_difference(&flat(&m), &flat_reference(&m_ref)))
            .max(relative_difference(&h, h_ref.as_slice()))
            .max(relative_difference(&tau, tau_ref.as_slice()));
    }
    worst
}

/// A-priori scale of the round-off of evaluating `poly` on the box: the sum of its terms'
/// largest magnitudes (sines and cosines at most 1, velocities and prismatic positions at
/// their largest magnitude in the box).
fn term_scale(poly: &Poly, chain: &Chain, b: &StateBox, values: &[f64]) -> f64 {
    let max_abs = |r: &Range| r.lo.abs().max(r.hi.abs());
    let slot_bound: Vec<f64> = chain
        .vars
        .iter()
        .map(|(_, v)| match v.kind {
            VarKind::JointSin(_) | VarKind::JointCos(_) => 1.0,
            VarKind::JointPos(j) => max_abs(&b.position[j]),
            VarKind::JointVel(j) => max_abs(&b.velocity[j]),
        })
        .collect();
    poly.terms()
        .iter()
        .map(|(m, c)| {
            let p = if m.has_param() {
                values[usize::from(m.param)]
            } else {
                1.0
            };
            let mono: f64 = slot_bound
                .iter()
                .enumerate()
                .map(|(slot, x)| x.powi(i32::from(m.exps[slot])))
                .product();
            (c.value * p).abs() * mono
        })
        .sum()
}

/// A harmonic form prepared for many evaluations at fixed parameter values: per term its
/// frequency (non-zero entries), and per piece its factor's non-zero exponents and its
/// `cos`/`sin` coefficients times the parameter's value.
struct FastForm {
    terms: Vec<(Frequency, Vec<FastPiece>)>,
}

/// `(joint, k_j)` for the non-zero entries of a frequency.
type Frequency = Vec<(usize, f64)>;
/// `(slot, exponent)` of the factor, and the `cos`, `sin` coefficients times the value.
type FastPiece = (Vec<(usize, i32)>, f64, f64);

impl FastForm {
    fn new(form: &HarmonicForm, values: &[f64]) -> FastForm {
        let terms = form
            .terms
            .iter()
            .map(|t| {
                let k =
                    t.k.iter()
                        .enumerate()
                        .filter(|(_, &k)| k != 0)
                        .map(|(j, &k)| (j, f64::from(k)))
                        .collect();
                let pieces = t
                    .pieces
                    .iter()
                    .map(|p| {
                        let v = values[usize::from(p.param)];
                        let factor = p
                            .factor
                            .exps
                            .iter()
                            .enumerate()
                            .filter(|(_, &e)| e > 0)
                            .map(|(slot, &e)| (slot, i32::from(e)))
                            .collect();
                        (factor, p.cos.value * v, p.sin.value * v)
                    })
                    .collect();
                (k, pieces)
            })
            .collect();
        FastForm { terms }
    }

    fn eval(&self, q: &[f64], slots: &[f64]) -> f64 {
        let mut sum = 0.0;
        for (k, pieces) in &self.terms {
            let angle: f64 = k.iter().map(|&(j, k)| k * q[j]).sum();
            let (s, c) = if k.is_empty() {
                (0.0, 1.0)
            } else {
                angle.sin_cos()
            };
            for (factor, a, b) in pieces {
                let f: f64 = factor
                    .iter()
                    .map(|&(slot, e)| slots[slot].powi(e))
                    .product();
                sum += f * (a * c + b * s);
            }
        }
        sum
    }
}

/// Samples the box: `|full − simplified|` never exceeds a component's bound (nor `τ`'s), up
/// to the round-off of evaluating in f64. The full model is evaluated in its expanded form
/// (compiled, fast), the simplified one in its harmonic form. Returns the largest fraction of
/// a bound reached.
fn check_bounds(base: &BaseModel, s: &Simplified, b: &StateBox, samples: usize, seed: u64) -> f64 {
    let chain = &base.model.chain;
    let n = s.dof;
    let evaluator = base.model.evaluator();
    let components: Vec<_> = s.components().collect();
    let fast: Vec<FastForm> = components
        .iter()
        .map(|c| FastForm::new(&c.simplified, &base.values))
        .collect();
    // rows of M (lower triangle, row by row) then H, as `components`
    let polys: Vec<&Poly> = base
        .model
        .components()
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    assert_eq!(polys.len(), components.len());
    let slack: Vec<f64> = polys
        .iter()
        .map(|p| 1e-12 * (term_scale(p, chain, b, &base.values) + 1e-9))
        .collect();
    let mut rng = StdRng::seed_from_u64(seed);
    let mut worst_use: f64 = 0.0;
    let mut full = vec![0.0; components.len()];
    let mut simp = vec![0.0; components.len()];
    for _ in 0..samples {
        let (q, qd, qdd) = sample(b, &mut rng);
        let slots = chain.slot_values(&q, &qd);
        let (m_full, h_full) = evaluator.eval(&q, &qd, &base.values);
        for i in 0..n {
            for j in 0..=i {
                full[i * (i + 1) / 2 + j] = m_full[i][j];
            }
            full[n * (n + 1) / 2 + i] = h_full[i];
        }
        for (k, c) in components.iter().enumerate() {
            let f = full[k];
            let g = fast[k].eval(&q, &slots);
            let excess = (f - g).abs() - slack[k];
            assert!(
                excess <= c.error_bound(),
                "{}: error {} > bound {} at q = {q:?}, qd = {qd:?}",
                c.name,
                (f - g).abs(),
                c.error_bound()
            );
            if c.error_bound() > 0.0 {
                worst_use = worst_use.max(excess / c.error_bound());
            }
            simp[k] = g;
        }
        let m = |v: &[f64], i: usize, j: usize| v[i.max(j) * (i.max(j) + 1) / 2 + i.min(j)];
        for i in 0..n {
            let tau = |v: &[f64]| {
                v[n * (n + 1) / 2 + i] + (0..n).map(|j| m(v, i, j) * qdd[j]).sum::<f64>()
            };
            let tau_slack = slack[n * (n + 1) / 2 + i]
                + (0..n)
                    .map(|j| slack[i.max(j) * (i.max(j) + 1) / 2 + i.min(j)] * qdd[j].abs())
                    .sum::<f64>();
            let (tf, ts) = (tau(&full), tau(&simp));
            assert!(
                (tf - ts).abs() - tau_slack <= s.tau_bounds[i],
                "tau{}: {} > {}",
                i + 1,
                (tf - ts).abs(),
                s.tau_bounds[i]
            );
        }
    }
    worst_use
}

/// Everything this file checks, for one robot.
fn check_robot(stem: &'static str, seed: u64) {
    with_large_stack(move || {
        let file = robot_file(stem);
        let robot = load(&file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(robot.name, stem, "the robot's name is its file's stem");

        let model = Model::derive(&robot).unwrap();
        let values = standard_values(&robot);
        let err = worst_against_reference(&robot, &model, &values, STATES, seed);
        assert!(err < 1e-9, "{stem}: standard model vs reference: {err:e}");

        let base = base_model(&robot, model).unwrap_or_else(|e| panic!("{e}"));
        assert!(base.params.len() < robot.dof() * (standard::PER_LINK - 1));
        let err = worst_against_reference(&robot, &base.model, &base.values, STATES / 5, seed + 1);
        assert!(err < 1e-9, "{stem}: base model vs reference: {err:e}");

        let s = simplify(
            &base,
            &robot.workspace,
            "workspace",
            Thresholds::paper(0.03, 0.01),
        );
        let kept: usize = s.components().map(|c| c.simplified.len()).sum();
        let all: usize = s.components().map(|c| c.compressed.len()).sum();
        assert!(kept < all, "{stem}: the simplification removed nothing");
        let used = check_bounds(&base, &s, &robot.workspace, BOUND_SAMPLES, seed + 2);
        assert!(
            used <= 1.0,
            "{stem}: sampled error reached {used} of the bounds"
        );
    });
}

macro_rules! robot_tests {
    ($($name:ident = $seed:expr),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                check_robot(stringify!($name), $seed);
            }
        )*
    };
}

robot_tests! {
    franka_panda = 1,
    kuka_kr500_2mt = 2,
    kuka_kr500_2mt_track = 3,
    kuka_kr500_2mt_urdf = 4,
    puma560 = 5,
    ur5 = 6,
}

#[test]
fn every_robot_file_is_tested() {
    let stems: Vec<String> = robot_files()
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(stems, ROBOTS, "robots/ and the tests of this file differ");
}

/// The prismatic robot goes through emission: `Builder::generate_code` succeeds and emits
/// every function (the root package's build compiles the same code for every robot of
/// `robots/`).
#[test]
fn prismatic_robot_emits() {
    let code = with_large_stack(|| {
        Builder::new(robot_file("kuka_kr500_2mt_track"))
            .cargo_metadata(false)
            .generate_code()
            .unwrap_or_else(|e| panic!("{e}"))
            .emitted
            .code
    });
    for f in ["pub fn mass_matrix", "pub fn h_vector", "pub fn torque"] {
        assert!(code.contains(f), "no `{f}`");
    }
    // the dynamics does not depend on where the carriage is on its horizontal track
    assert!(code.contains("let [_, q2, q3, q4, q5, q6, q7] = *q;"));
}

/// Khalil's rules then the rank analysis, and the rank analysis alone, on the DH robots of
/// the library: the same number of base parameters, and base models that evaluate to the
/// same `M` and `H` (each with its own base values). The names coincide too (both keep, per
/// link, the first independent columns in Khalil's order, and both add `R` to a parameter
/// that absorbed others).
#[test]
fn rank_only_agrees_with_khalils_rules_on_dh_robots() {
    with_large_stack(|| {
        for stem in [
            "kuka_kr500_2mt",
            "kuka_kr500_2mt_track",
            "puma560",
            "franka_panda",
        ] {
            let robot = load(&robot_file(stem)).unwrap();
            assert!(robot.frames.iter().all(|f| f.dh.is_some()));
            let model = Model::derive(&robot).unwrap();
            let khalil = base_model_with(&robot, model.clone(), Grouping::KhalilThenRank).unwrap();
            let rank = base_model_with(&robot, model, Grouping::RankOnly).unwrap();
            assert_eq!(
                khalil.params.len(),
                rank.params.len(),
                "{stem}: number of base parameters"
            );
            let names = |b: &BaseModel| b.params.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
            assert_eq!(names(&khalil), names(&rank), "{stem}: names");
            for (a, b) in khalil.params.iter().zip(&rank.params) {
                assert!(
                    (a.value - b.value).abs() <= 1e-9 * a.value.abs().max(1.0),
                    "{stem}: {} = {} (rules) vs {} (rank only)",
                    a.name,
                    a.value,
                    b.value
                );
            }
            let (ek, er) = (khalil.model.evaluator(), rank.model.evaluator());
            let mut rng = StdRng::seed_from_u64(7);
            for _ in 0..200 {
                let (q, qd, _) = sample(&robot.workspace, &mut rng);
                let (mk, hk) = ek.eval(&q, &qd, &khalil.values);
                let (mr, hr) = er.eval(&q, &qd, &rank.values);
                let err =
                    relative_difference(&flat(&mk), &flat(&mr)).max(relative_difference(&hk, &hr));
                assert!(err < 1e-9, "{stem}: {err:e}");
            }
        }
    });
}
