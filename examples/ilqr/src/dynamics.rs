//! The robot as a discrete-time system `x_{k+1} = f(x_k, u_k)`, `x = (q, q̇)`, `u = Γ`, and
//! its Jacobians `A = ∂f/∂x`, `B = ∂f/∂u`, which iLQR linearises about its trajectory.
//!
//! The discretisation is semi-implicit (symplectic) Euler with step `dt`:
//! `q̇' = q̇ + dt q̈(q, q̇, Γ)`, `q' = q + dt q̇'`. Its Jacobians follow from those of the
//! forward dynamics, `∂q̈/∂q`, `∂q̈/∂q̇` and `∂q̈/∂Γ = M⁻¹` ([`discretise`]), so an
//! implementation of [`Dynamics`] only has to supply those three matrices.

use std::time::{Duration, Instant};

use nalgebra::{SMatrix, SVector};

use crate::model;

/// Joints.
pub const N: usize = model::DOF;
/// State dimension, `(q, q̇)`.
pub const NX: usize = 2 * N;

pub type State = SVector<f64, NX>;
pub type Control = SVector<f64, N>;
pub type StateMatrix = SMatrix<f64, NX, NX>;
pub type ControlMatrix = SMatrix<f64, NX, N>;
pub type Joints = SMatrix<f64, N, N>;

/// One step of the discrete system and its Jacobians.
pub trait Dynamics {
    /// `x_{k+1}`; `None` where the forward dynamics fails (`M` not positive definite).
    fn step(&mut self, x: &State, u: &Control) -> Option<State>;
    /// `(A, B) = (∂x_{k+1}/∂x_k, ∂x_{k+1}/∂u_k)` at `(x, u)`.
    fn derivatives(&mut self, x: &State, u: &Control) -> Option<(StateMatrix, ControlMatrix)>;
}

/// `q` and `q̇` of a state, as the generated functions take them.
pub fn split(x: &State) -> ([f64; N], [f64; N]) {
    (
        std::array::from_fn(|i| x[i]),
        std::array::from_fn(|i| x[N + i]),
    )
}

/// Semi-implicit Euler: the next state from the acceleration `qdd` at `x`.
pub fn euler_step(x: &State, qdd: &[f64; N], dt: f64) -> State {
    let mut next = *x;
    for i in 0..N {
        next[N + i] = x[N + i] + dt * qdd[i];
        next[i] = x[i] + dt * next[N + i];
    }
    next
}

/// The Jacobians of [`euler_step`] from those of `q̈`: with `F_q = ∂q̈/∂q`, `F_v = ∂q̈/∂q̇`,
/// `q̇' = q̇ + dt q̈` and `q' = q + dt q̇'` differentiate to
/// `∂q̇'/∂(q, q̇, Γ) = dt (F_q, F_v, M⁻¹) + (0, 1, 0)` and `∂q'/∂· = (1, 0, 0) + dt ∂q̇'/∂·`.
pub fn discretise(
    dqdd_dq: &Joints,
    dqdd_dqd: &Joints,
    m_inv: &Joints,
    dt: f64,
) -> (StateMatrix, ControlMatrix) {
    let identity = Joints::identity();
    let dv_dq = dqdd_dq * dt;
    let dv_dv = identity + dqdd_dqd * dt;
    let dv_du = m_inv * dt;
    let mut a = StateMatrix::zeros();
    let mut b = ControlMatrix::zeros();
    a.fixed_view_mut::<N, N>(N, 0).copy_from(&dv_dq);
    a.fixed_view_mut::<N, N>(N, N).copy_from(&dv_dv);
    a.fixed_view_mut::<N, N>(0, 0)
        .copy_from(&(identity + dv_dq * dt));
    a.fixed_view_mut::<N, N>(0, N).copy_from(&(dv_dv * dt));
    b.fixed_view_mut::<N, N>(N, 0).copy_from(&dv_du);
    b.fixed_view_mut::<N, N>(0, 0).copy_from(&(dv_du * dt));
    (a, b)
}

/// The generated `exact::forward_dynamics`, differentiated by central differences (two evaluations
/// per input: 6 n calls for the three Jacobians).
pub struct FiniteDifferences {
    pub dt: f64,
}

/// Central-difference step relative to the size of the input.
fn step_size(x: f64) -> f64 {
    1e-6 * x.abs().max(1.0)
}

impl FiniteDifferences {
    // the exact model, whose derivatives the top level's `forward_dynamics_derivatives` is:
    // both implementations then linearise the same dynamics
    fn qdd(q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> Option<[f64; N]> {
        model::exact::forward_dynamics(q, qd, tau)
    }

    /// Column `j` of `∂q̈/∂(input)`, where `which` selects the input (0 q, 1 q̇, 2 Γ).
    fn column(inputs: &[[f64; N]; 3], which: usize, j: usize) -> Option<SVector<f64, N>> {
        let h = step_size(inputs[which][j]);
        let at = |t: f64| {
            let mut x = *inputs;
            x[which][j] += t;
            Self::qdd(&x[0], &x[1], &x[2])
        };
        let (plus, minus) = (at(h)?, at(-h)?);
        Some(SVector::from_fn(|i, _| (plus[i] - minus[i]) / (2.0 * h)))
    }
}

impl Dynamics for FiniteDifferences {
    fn step(&mut self, x: &State, u: &Control) -> Option<State> {
        let (q, qd) = split(x);
        let qdd = Self::qdd(&q, &qd, &(*u).into())?;
        Some(euler_step(x, &qdd, self.dt))
    }

    fn derivatives(&mut self, x: &State, u: &Control) -> Option<(StateMatrix, ControlMatrix)> {
        let (q, qd) = split(x);
        let inputs = [q, qd, (*u).into()];
        let mut jac = [Joints::zeros(); 3];
        for (which, m) in jac.iter_mut().enumerate() {
            for j in 0..N {
                m.set_column(j, &Self::column(&inputs, which, j)?);
            }
        }
        Some(discretise(&jac[0], &jac[1], &jac[2], self.dt))
    }
}

/// The generated `forward_dynamics_derivatives`: `(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹)` in one call.
pub struct Generated {
    pub dt: f64,
}

impl Dynamics for Generated {
    fn step(&mut self, x: &State, u: &Control) -> Option<State> {
        let (q, qd) = split(x);
        let qdd = model::exact::forward_dynamics(&q, &qd, &(*u).into())?;
        Some(euler_step(x, &qdd, self.dt))
    }

    fn derivatives(&mut self, x: &State, u: &Control) -> Option<(StateMatrix, ControlMatrix)> {
        let (q, qd) = split(x);
        let (dq, dqd, m_inv) = model::forward_dynamics_derivatives(&q, &qd, &(*u).into())?;
        // the generated matrices are [row][column]
        let m = |a: [[f64; N]; N]| Joints::from_fn(|i, j| a[i][j]);
        Some(discretise(&m(dq), &m(dqd), &m(m_inv), self.dt))
    }
}

/// Any [`Dynamics`], with the time spent in its two functions accumulated.
pub struct Timed<D> {
    pub inner: D,
    pub in_step: Duration,
    pub in_derivatives: Duration,
}

impl<D> Timed<D> {
    pub fn new(inner: D) -> Self {
        Timed {
            inner,
            in_step: Duration::ZERO,
            in_derivatives: Duration::ZERO,
        }
    }

    /// Both accumulated times.
    pub fn total(&self) -> Duration {
        self.in_step + self.in_derivatives
    }
}

impl<D: Dynamics> Dynamics for Timed<D> {
    fn step(&mut self, x: &State, u: &Control) -> Option<State> {
        let start = Instant::now();
        let next = self.inner.step(x, u);
        self.in_step += start.elapsed();
        next
    }

    fn derivatives(&mut self, x: &State, u: &Control) -> Option<(StateMatrix, ControlMatrix)> {
        let start = Instant::now();
        let d = self.inner.derivatives(x, u);
        self.in_derivatives += start.elapsed();
        d
    }
}
