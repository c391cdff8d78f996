//! iLQR reaches the target: the cost decreases at every iteration to below a threshold and the
//! final state is near the target at rest. The Jacobians of the discretisation are checked
//! against differences of the step.

use ilqr::dynamics::{
    Control, ControlMatrix, Dynamics, FiniteDifferences, State, StateMatrix, N, NX,
};
use ilqr::{problem, solver};

fn solve() -> solver::Solution {
    let mut dynamics = FiniteDifferences { dt: problem::DT };
    let x0 = problem::at_rest(&problem::START);
    solver::solve(
        &mut dynamics,
        &problem::cost(),
        &x0,
        problem::initial_controls(),
        &problem::settings(),
    )
    .expect("the forward dynamics solves along the way")
}

#[test]
fn cost_decreases_monotonically_to_the_target() {
    let solution = solve();
    let costs: Vec<f64> = std::iter::once(solution.initial_cost)
        .chain(solution.iterations.iter().map(|it| it.cost))
        .collect();
    assert!(costs.len() > 2, "{costs:?}");
    for pair in costs.windows(2) {
        assert!(pair[1] <= pair[0], "the cost rose: {costs:?}");
    }
    let last = *costs.last().expect("costs");
    // holding the start costs ~5.7e6; reaching costs the effort and the running error
    assert!(
        last < 1e3 && last < 1e-3 * costs[0],
        "final cost {last} of {costs:?}"
    );
    let x = solution.states.last().expect("states");
    for i in 0..N {
        assert!(
            (x[i] - problem::TARGET[i]).abs() < 1e-3,
            "q{} = {} vs {}",
            i + 1,
            x[i],
            problem::TARGET[i]
        );
        assert!(x[N + i].abs() < 1e-2, "q̇{} = {}", i + 1, x[N + i]);
    }
}

/// `(A, B)` of `discretise` against central differences of the step itself, at a moving state.
#[test]
fn jacobians_match_differences_of_the_step() {
    let mut dynamics = FiniteDifferences { dt: problem::DT };
    let x = State::from_fn(|i, _| {
        if i < N {
            problem::START[i] + 0.1 * i as f64
        } else {
            0.3 - 0.1 * i as f64
        }
    });
    let u = problem::holding(&problem::START) + Control::from_fn(|i, _| 200.0 * (i as f64 - 2.5));
    let (a, b) = dynamics.derivatives(&x, &u).expect("derivatives");
    let mut step = |x: &State, u: &Control| dynamics.step(x, u).expect("step");
    let mut a_fd = StateMatrix::zeros();
    for j in 0..NX {
        let h = 1e-5;
        let mut e = State::zeros();
        e[j] = h;
        a_fd.set_column(j, &((step(&(x + e), &u) - step(&(x - e), &u)) / (2.0 * h)));
    }
    let mut b_fd = ControlMatrix::zeros();
    for j in 0..N {
        let h = 1e-2;
        let mut e = Control::zeros();
        e[j] = h;
        b_fd.set_column(j, &((step(&x, &(u + e)) - step(&x, &(u - e))) / (2.0 * h)));
    }
    let rel = |m: &dyn Fn(usize, usize) -> (f64, f64), rows, cols| {
        let (mut diff, mut scale) = (0.0f64, 0.0f64);
        for i in 0..rows {
            for j in 0..cols {
                let (p, q) = m(i, j);
                diff = diff.max((p - q).abs());
                scale = scale.max(p.abs()).max(q.abs());
            }
        }
        diff / scale
    };
    let ea = rel(&|i, j| (a[(i, j)], a_fd[(i, j)]), NX, NX);
    let eb = rel(&|i, j| (b[(i, j)], b_fd[(i, j)]), NX, N);
    assert!(
        ea < 1e-6 && eb < 1e-6,
        "A differs by {ea:e}, B by {eb:e} (relative)"
    );
}

/// The generated `forward_dynamics_derivatives` against central differences of the generated
/// `exact::forward_dynamics`, through the discretisation.
#[test]
fn generated_derivatives_match_finite_differences() {
    let x = State::from_fn(|i, _| {
        if i < N {
            problem::START[i] + 0.1 * i as f64
        } else {
            0.3 - 0.1 * i as f64
        }
    });
    let u = problem::holding(&problem::START) + Control::from_fn(|i, _| 200.0 * (i as f64 - 2.5));
    let mut generated = ilqr::dynamics::Generated { dt: problem::DT };
    let mut differences = FiniteDifferences { dt: problem::DT };
    let (a, b) = generated.derivatives(&x, &u).expect("derivatives");
    let (a_fd, b_fd) = differences.derivatives(&x, &u).expect("derivatives");
    let ea = (a - a_fd).amax() / a_fd.amax();
    let eb = (b - b_fd).amax() / b_fd.amax();
    assert!(
        ea < 1e-6 && eb < 1e-6,
        "A differs by {ea:e}, B by {eb:e} (relative)"
    );
}
