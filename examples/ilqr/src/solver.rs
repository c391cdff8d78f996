//! iLQR on a quadratic cost, after Li and Todorov (2004) with the regularisation and line
//! search of Tassa, Erez and Todorov (2012):
//!
//! `J = Σ_k ½ (x_k − x*)ᵀ Q (x_k − x*) + ½ (u_k − u*)ᵀ R (u_k − u*) + ½ (x_K − x*)ᵀ Q_f (x_K − x*)`,
//!
//! `u*` the torque that holds the target (gravity there), so that the cost is zero at rest on
//! the target. Each iteration linearises the dynamics along the current trajectory, solves
//! the backward Riccati recursion for a feedforward `k` and a feedback `K`, and rolls the new
//! policy out with a step `α` halved until the cost decreases: the cost is monotone.

use std::time::{Duration, Instant};

use nalgebra::{Cholesky, SMatrix, SVector};

use crate::dynamics::{Control, ControlMatrix, Dynamics, State, StateMatrix, N, NX};

/// Diagonal weights of the cost.
#[derive(Clone, Debug)]
pub struct Cost {
    pub target: State,
    /// the control that holds the target
    pub hold: Control,
    pub q: SVector<f64, NX>,
    pub r: Control,
    pub terminal: SVector<f64, NX>,
}

impl Cost {
    fn running(&self, x: &State, u: &Control) -> f64 {
        let (dx, du) = (x - self.target, u - self.hold);
        0.5 * (dx.component_mul(&dx).dot(&self.q) + du.component_mul(&du).dot(&self.r))
    }

    fn final_cost(&self, x: &State) -> f64 {
        let dx = x - self.target;
        0.5 * dx.component_mul(&dx).dot(&self.terminal)
    }

    /// The cost of a whole trajectory (`xs` has one more state than `us`).
    pub fn total(&self, xs: &[State], us: &[Control]) -> f64 {
        let running: f64 = xs.iter().zip(us).map(|(x, u)| self.running(x, u)).sum();
        running + self.final_cost(&xs[us.len()])
    }
}

/// One iteration's record.
#[derive(Clone, Debug)]
pub struct Iteration {
    pub cost: f64,
    /// the accepted line-search step (0 when no step decreased the cost)
    pub alpha: f64,
    pub regularisation: f64,
    pub time: Duration,
}

/// The result of [`solve`].
pub struct Solution {
    pub states: Vec<State>,
    pub controls: Vec<Control>,
    pub initial_cost: f64,
    pub iterations: Vec<Iteration>,
}

/// Settings of the solver.
#[derive(Clone, Debug)]
pub struct Settings {
    pub max_iterations: usize,
    /// stop when an iteration lowers the cost by less than this fraction
    pub relative_tolerance: f64,
}

/// The states reached from `x0` under `us`; `None` where the dynamics fail.
pub fn rollout(dynamics: &mut impl Dynamics, x0: &State, us: &[Control]) -> Option<Vec<State>> {
    let mut xs = Vec::with_capacity(us.len() + 1);
    xs.push(*x0);
    for u in us {
        let next = dynamics.step(xs.last()?, u)?;
        xs.push(next);
    }
    Some(xs)
}

type Gains = (Vec<Control>, Vec<SMatrix<f64, N, NX>>);

/// The backward pass with `Quu + μ 1`: the gains, or `None` if `Quu + μ 1` is not positive
/// definite somewhere (then μ grows).
fn backward(
    cost: &Cost,
    xs: &[State],
    us: &[Control],
    jacobians: &[(StateMatrix, ControlMatrix)],
    mu: f64,
) -> Option<Gains> {
    let horizon = us.len();
    let mut vx = (xs[horizon] - cost.target).component_mul(&cost.terminal);
    let mut vxx = StateMatrix::from_diagonal(&cost.terminal);
    let (mut ks, mut gains) = (
        vec![Control::zeros(); horizon],
        vec![SMatrix::zeros(); horizon],
    );
    let (lxx, luu) = (
        StateMatrix::from_diagonal(&cost.q),
        SMatrix::<f64, N, N>::from_diagonal(&cost.r),
    );
    for k in (0..horizon).rev() {
        let (a, b) = &jacobians[k];
        let lx = (xs[k] - cost.target).component_mul(&cost.q);
        let lu = (us[k] - cost.hold).component_mul(&cost.r);
        let qx = lx + a.transpose() * vx;
        let qu = lu + b.transpose() * vx;
        let qxx = lxx + a.transpose() * vxx * a;
        let quu = luu + b.transpose() * vxx * b;
        let qux = b.transpose() * vxx * a;
        let regularised = quu + SMatrix::<f64, N, N>::identity() * mu;
        let chol = Cholesky::new(regularised)?;
        let kff = -chol.solve(&qu);
        let kfb = -chol.solve(&qux);
        vx = qx + kfb.transpose() * quu * kff + kfb.transpose() * qu + qux.transpose() * kff;
        vxx = qxx + kfb.transpose() * quu * kfb + kfb.transpose() * qux + qux.transpose() * kfb;
        vxx = (vxx + vxx.transpose()) * 0.5;
        ks[k] = kff;
        gains[k] = kfb;
    }
    Some((ks, gains))
}

/// The new controls `u + α k + K (x_new − x)` rolled out from `x0`.
fn forward(
    dynamics: &mut impl Dynamics,
    xs: &[State],
    us: &[Control],
    (ks, gains): &Gains,
    alpha: f64,
) -> Option<(Vec<State>, Vec<Control>)> {
    let mut new_xs = Vec::with_capacity(xs.len());
    let mut new_us = Vec::with_capacity(us.len());
    new_xs.push(xs[0]);
    for k in 0..us.len() {
        let u = us[k] + ks[k] * alpha + gains[k] * (new_xs[k] - xs[k]);
        let next = dynamics.step(&new_xs[k], &u)?;
        new_us.push(u);
        new_xs.push(next);
    }
    Some((new_xs, new_us))
}

/// iLQR from `x0` and the initial controls `us`.
pub fn solve(
    dynamics: &mut impl Dynamics,
    cost: &Cost,
    x0: &State,
    mut us: Vec<Control>,
    settings: &Settings,
) -> Option<Solution> {
    let mut xs = rollout(dynamics, x0, &us)?;
    let initial_cost = cost.total(&xs, &us);
    let mut current = initial_cost;
    let mut mu = 1e-6;
    let mut iterations = Vec::new();
    for _ in 0..settings.max_iterations {
        let start = Instant::now();
        let jacobians: Vec<_> = xs
            .iter()
            .zip(&us)
            .map(|(x, u)| dynamics.derivatives(x, u))
            .collect::<Option<_>>()?;
        let gains = loop {
            match backward(cost, &xs, &us, &jacobians, mu) {
                Some(g) => break g,
                None if mu < 1e12 => mu *= 10.0,
                None => return None,
            }
        };
        let mut accepted = 0.0;
        let mut alpha = 1.0;
        while alpha > 1e-4 {
            if let Some((new_xs, new_us)) = forward(dynamics, &xs, &us, &gains, alpha) {
                let c = cost.total(&new_xs, &new_us);
                if c < current {
                    (xs, us, accepted) = (new_xs, new_us, alpha);
                    break;
                }
            }
            alpha *= 0.5;
        }
        let previous = current;
        current = cost.total(&xs, &us);
        // a full step lowers the regularisation, a failed or short one raises it
        mu = if accepted == 1.0 {
            (mu / 10.0).max(1e-9)
        } else {
            mu * 10.0
        };
        iterations.push(Iteration {
            cost: current,
            alpha: accepted,
            regularisation: mu,
            time: start.elapsed(),
        });
        if accepted > 0.0 && previous - current < settings.relative_tolerance * previous {
            break;
        }
    }
    Some(Solution {
        states: xs,
        controls: us,
        initial_cost,
        iterations,
    })
}
