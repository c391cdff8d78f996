//! iLQR reaching on the KUKA KR500 (see the library's documentation): prints the cost of each
//! iteration, its time, and the share of it spent in the dynamics (the generated functions,
//! through [`ilqr::dynamics::Dynamics`]).

use std::process::ExitCode;

use ilqr::dynamics::{Dynamics, FiniteDifferences, Timed};
use ilqr::{model, problem, solver};

fn main() -> ExitCode {
    println!(
        "iLQR on {} ({} joints): from rest at {:?} to rest at {:?} rad in {} s \
         ({} steps of semi-implicit Euler, dt = {} s)",
        model::ROBOT,
        model::DOF,
        problem::START,
        problem::TARGET,
        problem::HORIZON,
        problem::STEPS,
        problem::DT
    );
    let mut ok = run(
        "generated exact::forward_dynamics, derivatives by central differences",
        FiniteDifferences { dt: problem::DT },
    );
    ok &= run(
        "generated exact::forward_dynamics and forward_dynamics_derivatives",
        ilqr::dynamics::Generated { dt: problem::DT },
    );
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Solves the reaching task with `dynamics` and prints the iterations; false if it failed.
fn run(label: &str, dynamics: impl Dynamics) -> bool {
    println!("\ndynamics: {label}");
    let mut dynamics = Timed::new(dynamics);
    let cost = problem::cost();
    let x0 = problem::at_rest(&problem::START);
    let Some(solution) = solver::solve(
        &mut dynamics,
        &cost,
        &x0,
        problem::initial_controls(),
        &problem::settings(),
    ) else {
        eprintln!("the forward dynamics failed along the trajectory");
        return false;
    };
    println!("initial cost {:.6e}", solution.initial_cost);
    println!(
        "{:>4} {:>14} {:>7} {:>9} {:>11}",
        "iter", "cost", "alpha", "mu", "time (ms)"
    );
    let mut total = std::time::Duration::ZERO;
    for (k, it) in solution.iterations.iter().enumerate() {
        total += it.time;
        println!(
            "{:>4} {:>14.6e} {:>7.4} {:>9.1e} {:>11.3}",
            k + 1,
            it.cost,
            it.alpha,
            it.regularisation,
            it.time.as_secs_f64() * 1e3
        );
    }
    let iterations = solution.iterations.len().max(1) as f64;
    // the dynamics' time includes the initial rollout, one step per control: a small part
    println!(
        "time per iteration {:.3} ms, of which {:.1} % in the dynamics \
         ({:.1} % step, {:.1} % derivatives)",
        total.as_secs_f64() * 1e3 / iterations,
        100.0 * dynamics.total().as_secs_f64() / total.as_secs_f64(),
        100.0 * dynamics.in_step.as_secs_f64() / total.as_secs_f64(),
        100.0 * dynamics.in_derivatives.as_secs_f64() / total.as_secs_f64()
    );
    let last = solution.states.last().expect("a trajectory");
    let position_error = (0..model::DOF)
        .map(|i| (last[i] - problem::TARGET[i]).abs())
        .fold(0.0, f64::max);
    let velocity = (0..model::DOF)
        .map(|i| last[model::DOF + i].abs())
        .fold(0.0, f64::max);
    println!(
        "final state: max |q − q*| = {position_error:.3e} rad, max |q̇| = {velocity:.3e} rad/s"
    );
    true
}
