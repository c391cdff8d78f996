//! Error budgets of the recursive form (`Builder::error_budget`): budget 0 is the exact
//! computation, a larger budget never costs more operations, every bound stays within its
//! budget, and the pruned graphs (what the emitted code is lowered from) stay within their
//! bounds at sampled states of the box against the exact graph (tests/budget_bounds.rs does
//! the same at a million states on the compiled code).

// Index loops over joints and functions read like the checks they make.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use dynsimp_codegen::emit::{Amount, BudgetResult, Emitted, ErrorBudget};
use dynsimp_codegen::robot::{load, Range, StateBox};
use dynsimp_codegen::test_support;
use dynsimp_codegen::Builder;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const KR500: &str = "../robots/kuka_kr500_2mt.toml";

fn generate(robot: &str, budget: ErrorBudget) -> Emitted {
    Builder::new(robot)
        .cargo_metadata(false)
        .full_model(false)
        .single_precision(false)
        .error_budget(budget)
        .generate_code()
        .unwrap()
        .emitted
}

fn result<'a>(e: &'a Emitted, function: &str) -> &'a BudgetResult {
    e.budget().iter().find(|b| b.function == function).unwrap()
}

fn draw(rng: &mut StdRng, r: &[Range], vertex: bool) -> Vec<f64> {
    r.iter()
        .map(|r| {
            if vertex {
                if rng.gen_bool(0.5) {
                    r.lo
                } else {
                    r.hi
                }
            } else {
                rng.gen_range(r.lo..=r.hi)
            }
        })
        .collect()
}

/// The top-level graphs (pruned where budgeted) against the exact ones at `states` states
/// (one in four a vertex): within the stated bounds, M as its lower triangle.
fn within_bounds(e: &Emitted, b: &StateBox, states: usize, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let dof = b.position.len();
    let lower = |full: &[f64]| -> Vec<f64> {
        (0..dof)
            .flat_map(|i| (0..=i).map(move |j| full[i * dof + j]))
            .collect()
    };
    let bounds = [
        lower(&e.bounds()[0]),
        e.bounds()[1].clone(),
        e.bounds()[2].clone(),
    ];
    for k in 0..states {
        let v = k % 4 == 0;
        let (q, qd, qdd) = (
            draw(&mut rng, &b.position, v),
            draw(&mut rng, &b.velocity, v),
            draw(&mut rng, &b.acceleration, v),
        );
        for f in 0..3 {
            let (Some(top), Some(exact)) = (
                &test_support::top_graphs(e)[f],
                &test_support::exact_graphs(e)[f],
            ) else {
                continue;
            };
            let (x, y) = (top.eval(&q, &qd, &qdd), exact.eval(&q, &qd, &qdd));
            for (o, (a, c)) in x.iter().zip(&y).enumerate() {
                let err = (a - c).abs();
                assert!(
                    err <= bounds[f][o] + 1e-10 * (c.abs() + 1.0),
                    "function {f} output {o}: {err} > {} at q {q:?} qd {qd:?} qdd {qdd:?}",
                    bounds[f][o]
                );
            }
        }
    }
}

#[test]
fn budget_zero_is_the_exact_computation() {
    let e = generate(KR500, "0".parse().unwrap());
    let t = result(&e, "torque");
    assert_eq!(t.operations, t.exact_operations);
    assert_eq!(t.operations, e.exact_ops().torque.total());
    assert_eq!(
        e.simplified_ops().torque.total(),
        e.exact_ops().torque.total()
    );
    assert!(t.bound.iter().all(|&b| b == 0.0), "{:?}", t.bound);
}

#[test]
fn larger_budgets_never_cost_more_and_bounds_stay_within_them() {
    let robot = load(Path::new(KR500)).unwrap();
    let mut last = usize::MAX;
    let mut ops = Vec::new();
    for budget in ["0", "0.1%", "1%", "5%"] {
        let e = generate(KR500, budget.parse().unwrap());
        let t = result(&e, "torque");
        assert_eq!(e.simplified_ops().torque.total(), t.operations);
        assert!(t.operations <= last, "{budget}: {} > {last}", t.operations);
        last = t.operations;
        for (b, w) in t.bound.iter().zip(&t.budget) {
            assert!(b <= w, "{budget}: bound {b} > budget {w}");
        }
        // the emitted bound is the bound reached
        assert_eq!(e.bounds()[2], t.bound);
        within_bounds(&e, &robot.workspace, 4000, 7);
        ops.push(t.operations);
    }
    eprintln!("KR500 torque operations at budgets 0, 0.1 %, 1 %, 5 %: {ops:?}");
    // 0.1 % already saves operations
    assert!(ops[1] < ops[0], "{ops:?}");
}

#[test]
fn fraction_budgets_are_of_the_largest_torque_seen_over_the_box() {
    let e = generate(KR500, "1%".parse().unwrap());
    let t = result(&e, "torque");
    let exact = test_support::exact_graphs(&e)[2].as_ref().unwrap();
    let robot = load(Path::new(KR500)).unwrap();
    let b = &robot.workspace;
    // no sampled state exceeds 100 × the budget by more than what sampling misses: the
    // largest seen is a lower bound, so the budget is never more than 1 % of the true one
    let mut rng = StdRng::seed_from_u64(3);
    let mut seen = [0.0f64; 6];
    for k in 0..4000 {
        let v = k % 4 == 0;
        let x = exact.eval(
            &draw(&mut rng, &b.position, v),
            &draw(&mut rng, &b.velocity, v),
            &draw(&mut rng, &b.acceleration, v),
        );
        for i in 0..6 {
            seen[i] = seen[i].max(x[i].abs());
        }
    }
    for i in 0..6 {
        assert!(t.budget[i] > 0.0);
        // within sampling noise of 1 % of the largest seen here
        let ratio = t.budget[i] / (0.01 * seen[i]);
        assert!((0.8..1.25).contains(&ratio), "joint {}: {ratio}", i + 1);
    }
}

#[test]
fn absolute_and_separate_m_h_budgets() {
    let budget = ErrorBudget::new(
        "50,150,40,10,10,3".parse().unwrap(),
        Some(Amount::Fraction(0.01)),
        Some("2%".parse().unwrap()),
    );
    let e = generate("../robots/puma560.toml", budget);
    let t = result(&e, "torque");
    assert_eq!(t.budget, [50.0, 150.0, 40.0, 10.0, 10.0, 3.0]);
    for f in ["mass_matrix", "h_vector", "torque"] {
        let r = result(&e, f);
        assert!(r.operations <= r.exact_operations, "{f}");
        assert!(r.bound.iter().zip(&r.budget).all(|(b, w)| b <= w), "{f}");
    }
    let robot = load(Path::new("../robots/puma560.toml")).unwrap();
    within_bounds(&e, &robot.workspace, 4000, 11);
}

#[test]
fn malformed_budgets_are_refused() {
    for bad in ["", "x", "-1", "1%%", "nan"] {
        assert!(bad.parse::<Amount>().is_err(), "{bad}");
    }
    assert_eq!("1%".parse::<Amount>(), Ok(Amount::Fraction(0.01)));
    let err = Builder::new(KR500)
        .cargo_metadata(false)
        .error_budget(ErrorBudget::from(Amount::Absolute(vec![1.0, 2.0])))
        .generate_code()
        .unwrap_err()
        .to_string();
    assert!(err.contains("budget") && err.contains("6 joints"), "{err}");
}

/// Affine arithmetic against plain intervals on the KR500's Newton–Euler graph: the affine
/// enclosure (intersected with the interval one) is never wider, and contains the node values
/// at sampled states; prints how much tighter it is.
#[test]
fn affine_enclosures_are_sound_and_never_looser() {
    use dynsimp_codegen::interval::Interval;
    use dynsimp_codegen::test_support::Graph;
    use dynsimp_codegen::test_support::Recursive;
    let robot = load(Path::new(KR500)).unwrap();
    let base = dynsimp_codegen::params::base_model(
        &robot,
        dynsimp_codegen::model::Model::derive(&robot).unwrap(),
    )
    .unwrap();
    let rec = Recursive::new(&robot, base.values.clone());
    let mut g = Graph::default();
    let out = rec.newton_euler(&mut g, true);
    let b = &robot.workspace;
    let range = |name: &str| -> Interval {
        let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
        let j: usize = digits.parse::<usize>().unwrap() - 1;
        let r = match &name[..name.len() - digits.len()] {
            "q" => b.position[j],
            "qd" => b.velocity[j],
            _ => b.acceleration[j],
        };
        Interval::new(r.lo, r.hi).unwrap()
    };
    let intervals = g.ranges(&range);
    let affine = g.affine_ranges(&intervals);
    let (mut tighter, mut sum_i, mut sum_a) = (0, 0.0, 0.0);
    for (i, a) in intervals.iter().zip(&affine) {
        assert!(i.contains_interval(*a), "{a:?} not inside {i:?}");
        if a.width() < i.width() {
            tighter += 1;
        }
        sum_i += i.mag();
        sum_a += a.mag();
    }
    eprintln!(
        "KR500 Newton–Euler graph: {} nodes, affine tighter at {tighter}, Σ mag affine / interval = {:.3}",
        intervals.len(),
        sum_a / sum_i
    );
    // every node's value at sampled states lies in its affine enclosure (up to the
    // rounding of evaluating it)
    let mut rng = StdRng::seed_from_u64(5);
    assert_eq!(out.len(), 6);
    for k in 0..2000 {
        let v = k % 4 == 0;
        let (q, qd, qdd) = (
            draw(&mut rng, &b.position, v),
            draw(&mut rng, &b.velocity, v),
            draw(&mut rng, &b.acceleration, v),
        );
        let values = g.node_values(&|name: &str| {
            let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
            let j: usize = digits.parse::<usize>().unwrap() - 1;
            match &name[..name.len() - digits.len()] {
                "q" => q[j],
                "qd" => qd[j],
                _ => qdd[j],
            }
        });
        for (n, (x, a)) in values.iter().zip(&affine).enumerate() {
            assert!(
                a.contains(*x) || (x - a.lo().clamp(*x, a.hi())).abs() <= 1e-9 * x.abs(),
                "node {n}: {x} outside {a:?}"
            );
        }
    }
}
