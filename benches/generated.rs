//! ns per call of the generated functions, side by side in one run: the simplified model
//! (top level: the form the emitter chose; `harmonic`: the paper's form; `f32`; run-time
//! parameters), the exact models (`exact`, customised recursive; `full`, harmonic form), and
//! the numeric nalgebra CRBA and RNEA of `tests/common/reference.rs` (written for clarity,
//! not speed: it allocates).
//!
//! Each call takes the next of 1024 random states of the robot's workspace box. Every case is
//! called through the same boxed closure, so that small overhead is common to all. The
//! `mass_matrix+h_vector` group times each module's `mass_matrix_and_h_vector` (one body in
//! the recursive forms, the two calls in the harmonic ones). For the KR500, `gravity` and
//! `forward_dynamics` are timed too, the latter at each state's torque `τ = M q̈ + H` of the
//! exact model (`exact::torque`), as `bench/pinocchio` times Pinocchio's `aba` at the torque
//! of the exact model. The `regressor` group times the top level's regressor `W(q, q̇, q̈)`
//! (`exact`: `regressor`, every column; `reduced`: `regressor_reduced`), which
//! `bench/pinocchio` sets beside Pinocchio's `computeJointTorqueRegressor`.
//!
//! `cargo bench --bench generated -- --warm-up-time 1 --measurement-time 3`; add
//! `RUSTFLAGS="-C target-cpu=native"` for the generated code's fused multiply-adds (as
//! `bench/pinocchio/run.sh` does).

#[path = "../codegen/tests/common/reference.rs"]
mod reference;

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use dynsimp_codegen::robot::Robot;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const N: usize = 6;
const STATES: usize = 1024;

struct State {
    q: [f64; N],
    qd: [f64; N],
    qdd: [f64; N],
    /// the torque that gives `qdd` at `(q, qd)`: the input of `forward_dynamics`
    tau: [f64; N],
    q32: [f32; N],
    qd32: [f32; N],
    qdd32: [f32; N],
    tau32: [f32; N],
}

type Range = [[f64; 2]; N];

/// A module's `torque(q, qd, qdd)`.
type Torque = fn(&[f64; N], &[f64; N], &[f64; N]) -> [f64; N];

/// `STATES` states drawn from the box, each with the torque `torque` gives it.
fn states(position: &Range, velocity: &Range, acceleration: &Range, torque: Torque) -> Vec<State> {
    let mut rng = StdRng::seed_from_u64(42);
    let mut draw =
        |r: &Range| -> [f64; N] { std::array::from_fn(|i| rng.gen_range(r[i][0]..=r[i][1])) };
    (0..STATES)
        .map(|_| {
            let (q, qd, qdd) = (draw(position), draw(velocity), draw(acceleration));
            let tau = torque(&q, &qd, &qdd);
            State {
                q,
                qd,
                qdd,
                tau,
                q32: q.map(|x| x as f32),
                qd32: qd.map(|x| x as f32),
                qdd32: qdd.map(|x| x as f32),
                tau32: tau.map(|x| x as f32),
            }
        })
        .collect()
}

fn robot(file: &str) -> Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(file);
    dynsimp_codegen::robot::load(&path).expect("the robot loads")
}

/// One benchmarked call: a label and what it computes from a state.
type Case<'a> = (&'static str, Box<dyn Fn(&State) + 'a>);

/// The cases of one function, side by side in one criterion group.
#[derive(Default)]
struct Cases<'a> {
    mass_matrix: Vec<Case<'a>>,
    h_vector: Vec<Case<'a>>,
    torque: Vec<Case<'a>>,
    mass_matrix_and_h_vector: Vec<Case<'a>>,
    gravity: Vec<Case<'a>>,
    forward_dynamics: Vec<Case<'a>>,
    regressor: Vec<Case<'a>>,
    torque_derivatives: Vec<Case<'a>>,
    forward_dynamics_derivatives: Vec<Case<'a>>,
    gravity_derivative: Vec<Case<'a>>,
}

fn case<'a>(label: &'static str, f: impl Fn(&State) + 'a) -> Case<'a> {
    (label, Box::new(f))
}

/// The four functions of the module at `path` (the same signatures at every path).
macro_rules! form {
    ($c:ident, $label:literal, $($path:ident)::+) => {
        $c.mass_matrix.push(case($label, |x| {
            black_box($($path)::+::mass_matrix(&x.q));
        }));
        $c.h_vector.push(case($label, |x| {
            black_box($($path)::+::h_vector(&x.q, &x.qd));
        }));
        $c.torque.push(case($label, |x| {
            black_box($($path)::+::torque(&x.q, &x.qd, &x.qdd));
        }));
        $c.mass_matrix_and_h_vector.push(case($label, |x| {
            black_box($($path)::+::mass_matrix_and_h_vector(&x.q, &x.qd));
        }));
    };
}

/// The forms every module has: simplified (top level and harmonic), exact, full; the
/// numeric reference; and the top level's regressors.
macro_rules! common_cases {
    ($m:ident, $robot:expr) => {{
        use dynsimp::$m as g;
        let robot: &Robot = $robot;
        let mut c = Cases::default();
        form!(c, "simplified", g);
        form!(c, "harmonic", g::harmonic);
        form!(c, "exact", g::exact);
        form!(c, "full", g::full);
        c.mass_matrix.push(case("numeric_crba", move |x| {
            black_box(reference::crba(robot, &x.q));
        }));
        c.h_vector.push(case("numeric_rnea", move |x| {
            black_box(reference::h_vector(robot, &x.q, &x.qd));
        }));
        c.torque.push(case("numeric_rnea", move |x| {
            black_box(reference::rnea(robot, &x.q, &x.qd, &x.qdd));
        }));
        c.mass_matrix_and_h_vector
            .push(case("numeric_crba+rnea", move |x| {
                black_box(reference::crba(robot, &x.q));
                black_box(reference::h_vector(robot, &x.q, &x.qd));
            }));
        // W(q, q̇, q̈): the exact regressor (every column) and the reduced one
        c.regressor.push(case("exact", |x| {
            black_box(g::regressor(&x.q, &x.qd, &x.qdd));
        }));
        c.regressor.push(case("reduced", |x| {
            black_box(g::regressor_reduced(&x.q, &x.qd, &x.qdd));
        }));
        c
    }};
}

/// The derivatives: `torque_derivatives`, `forward_dynamics_derivatives` (at the state's
/// torque) and `gravity_derivative` of the top level, `exact` and `f32`, and the numeric
/// reference's (dual numbers through the RNEA, for scale).
macro_rules! derivative_cases {
    ($c:ident, $m:ident, $robot:expr) => {{
        use dynsimp::$m as g;
        let robot: &Robot = $robot;
        $c.torque_derivatives.push(case("simplified", |x| {
            black_box(g::torque_derivatives(&x.q, &x.qd, &x.qdd));
        }));
        $c.torque_derivatives.push(case("exact", |x| {
            black_box(g::exact::torque_derivatives(&x.q, &x.qd, &x.qdd));
        }));
        $c.torque_derivatives.push(case("f32", |x| {
            black_box(g::f32::torque_derivatives(&x.q32, &x.qd32, &x.qdd32));
        }));
        $c.torque_derivatives.push(case("numeric_duals", move |x| {
            black_box(reference::torque_derivatives(robot, &x.q, &x.qd, &x.qdd));
        }));
        $c.forward_dynamics_derivatives
            .push(case("simplified", |x| {
                black_box(g::forward_dynamics_derivatives(&x.q, &x.qd, &x.tau));
            }));
        $c.forward_dynamics_derivatives.push(case("exact", |x| {
            black_box(g::exact::forward_dynamics_derivatives(&x.q, &x.qd, &x.tau));
        }));
        $c.forward_dynamics_derivatives.push(case("f32", |x| {
            black_box(g::f32::forward_dynamics_derivatives(
                &x.q32, &x.qd32, &x.tau32,
            ));
        }));
        $c.gravity_derivative.push(case("simplified", |x| {
            black_box(g::gravity_derivative(&x.q));
        }));
        $c.gravity_derivative.push(case("exact", |x| {
            black_box(g::exact::gravity_derivative(&x.q));
        }));
        $c.gravity_derivative.push(case("f32", |x| {
            black_box(g::f32::gravity_derivative(&x.q32));
        }));
    }};
}

fn run(c: &mut Criterion, name: &str, states: &[State], cases: Cases) {
    for (function, cases) in [
        ("mass_matrix", cases.mass_matrix),
        ("h_vector", cases.h_vector),
        ("torque", cases.torque),
        ("mass_matrix+h_vector", cases.mass_matrix_and_h_vector),
        ("gravity", cases.gravity),
        ("forward_dynamics", cases.forward_dynamics),
        ("regressor", cases.regressor),
        ("torque_derivatives", cases.torque_derivatives),
        (
            "forward_dynamics_derivatives",
            cases.forward_dynamics_derivatives,
        ),
        ("gravity_derivative", cases.gravity_derivative),
    ] {
        if cases.is_empty() {
            continue; // a function not benchmarked for this robot: no empty group
        }
        let mut group = c.benchmark_group(format!("{name}/{function}"));
        for (label, f) in &cases {
            group.bench_function(*label, |b| {
                let mut k = 0;
                b.iter(|| {
                    k = (k + 1) % STATES;
                    f(black_box(&states[k]))
                })
            });
        }
        group.finish();
    }
}

fn kr500(c: &mut Criterion) {
    use dynsimp::kuka_kr500_2mt as g;
    let robot = robot("kuka_kr500_2mt.toml");
    let s = states(
        &g::BOX_POSITION,
        &g::BOX_VELOCITY,
        &g::BOX_ACCELERATION,
        g::exact::torque,
    );
    let mut cases = common_cases!(kuka_kr500_2mt, &robot);
    let p = g::with_params::Params::FILE;
    cases.mass_matrix.push(case("f32", |x| {
        black_box(g::f32::mass_matrix(&x.q32));
    }));
    cases.h_vector.push(case("f32", |x| {
        black_box(g::f32::h_vector(&x.q32, &x.qd32));
    }));
    cases.torque.push(case("f32", |x| {
        black_box(g::f32::torque(&x.q32, &x.qd32, &x.qdd32));
    }));
    cases.mass_matrix_and_h_vector.push(case("f32", |x| {
        black_box(g::f32::mass_matrix_and_h_vector(&x.q32, &x.qd32));
    }));
    cases.mass_matrix.push(case("with_params", move |x| {
        black_box(g::with_params::mass_matrix(&x.q, black_box(&p)));
    }));
    cases.h_vector.push(case("with_params", move |x| {
        black_box(g::with_params::h_vector(&x.q, &x.qd, black_box(&p)));
    }));
    cases
        .mass_matrix_and_h_vector
        .push(case("with_params", move |x| {
            black_box(g::with_params::mass_matrix_and_h_vector(
                &x.q,
                &x.qd,
                black_box(&p),
            ));
        }));
    cases.torque.push(case("with_params", move |x| {
        black_box(g::with_params::torque(&x.q, &x.qd, &x.qdd, black_box(&p)));
    }));
    // G(q): the simplified model; the exact one recursive (`exact`) and harmonic (`full`)
    cases.gravity.push(case("simplified", |x| {
        black_box(g::gravity(&x.q));
    }));
    cases.gravity.push(case("exact", |x| {
        black_box(g::exact::gravity(&x.q));
    }));
    cases.gravity.push(case("f32", |x| {
        black_box(g::f32::gravity(&x.q32));
    }));
    cases.gravity.push(case("with_params", move |x| {
        black_box(g::with_params::gravity(&x.q, black_box(&p)));
    }));
    cases.gravity.push(case("full", |x| {
        black_box(g::full::gravity(&x.q));
    }));
    // q̈ = M⁻¹ (τ − H) at the state's torque (the KR500 has no friction)
    cases.forward_dynamics.push(case("simplified", |x| {
        black_box(g::forward_dynamics(&x.q, &x.qd, &x.tau));
    }));
    cases.forward_dynamics.push(case("exact", |x| {
        black_box(g::exact::forward_dynamics(&x.q, &x.qd, &x.tau));
    }));
    cases.forward_dynamics.push(case("f32", |x| {
        black_box(g::f32::forward_dynamics(&x.q32, &x.qd32, &x.tau32));
    }));
    cases.forward_dynamics.push(case("with_params", move |x| {
        black_box(g::with_params::forward_dynamics(
            &x.q,
            &x.qd,
            &x.tau,
            black_box(&p),
        ));
    }));
    // the recursive form pruned to error budgets (fractions of each joint's largest |Γ_i|)
    use dynsimp_budget_variants as b;
    cases.torque.push(case("budget_0.1%", |x| {
        black_box(b::kr500_0_1pct::torque(&x.q, &x.qd, &x.qdd));
    }));
    cases.torque.push(case("budget_1%", |x| {
        black_box(b::kr500_1pct::torque(&x.q, &x.qd, &x.qdd));
    }));
    cases.torque.push(case("budget_5%", |x| {
        black_box(b::kr500_5pct::torque(&x.q, &x.qd, &x.qdd));
    }));
    derivative_cases!(cases, kuka_kr500_2mt, &robot);
    run(c, "kuka_kr500_2mt", &s, cases);
}

fn puma560(c: &mut Criterion) {
    use dynsimp::puma560 as g;
    let robot = robot("puma560.toml");
    let s = states(
        &g::BOX_POSITION,
        &g::BOX_VELOCITY,
        &g::BOX_ACCELERATION,
        g::exact::torque,
    );
    let mut cases = common_cases!(puma560, &robot);
    derivative_cases!(cases, puma560, &robot);
    run(c, "puma560", &s, cases);
}

criterion_group!(benches, kr500, puma560);
criterion_main!(benches);
