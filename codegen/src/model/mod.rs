//! The symbolic dynamic model `M(q) q̈ + H(q, q̇) = Γ`, linear in the inertial parameters.

pub(crate) mod chain;
pub(crate) mod christoffel;
pub(crate) mod lagrange;
pub mod standard;

use crate::robot::Robot;
use crate::symbolic::{Compiled, Poly, TooManyVariables};
pub use chain::Chain;

/// `M` and `H` of a robot, in Khalil's standard parameters (ids from [`standard::id`]).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Model {
    /// The geometry and the variables `m` and `h` are written in.
    pub chain: Chain,
    /// Full symmetric inertia matrix.
    pub m: Vec<Vec<Poly>>,
    /// Centrifugal, Coriolis and gravity torques.
    pub h: Vec<Poly>,
}

impl Model {
    /// The model of `robot`.
    pub fn derive(robot: &Robot) -> Result<Model, TooManyVariables> {
        let chain = Chain::new(robot)?;
        let e = lagrange::energies(&chain);
        let m = lagrange::mass_matrix(&chain, &e.twice_kinetic);
        let h = lagrange::h_vector(&chain, &m, &e.twice_kinetic, &e.potential);
        Ok(Model { chain, m, h })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.h.len()
    }

    /// Every component, `M` lower triangle row by row then `H`, with its name (`M21`, `H3`).
    pub fn components(&self) -> Vec<(String, &Poly)> {
        let n = self.dof();
        let mut out = Vec::new();
        for i in 0..n {
            for j in 0..=i {
                out.push((format!("M{}{}", i + 1, j + 1), &self.m[i][j]));
            }
        }
        for i in 0..n {
            out.push((format!("H{}", i + 1), &self.h[i]));
        }
        out
    }

    /// Numeric `M`, `H` at a state for the given parameter values (indexed by parameter id).
    pub fn eval(&self, q: &[f64], qd: &[f64], params: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
        self.evaluator().eval(q, qd, params)
    }

    /// The model prepared for many evaluations.
    pub fn evaluator(&self) -> Evaluator<'_> {
        Evaluator {
            chain: &self.chain,
            m: self
                .m
                .iter()
                .map(|row| row.iter().map(Compiled::new).collect())
                .collect(),
            h: self.h.iter().map(Compiled::new).collect(),
        }
    }
}

/// [`Model::eval`] for many states.
pub struct Evaluator<'a> {
    chain: &'a Chain,
    m: Vec<Vec<Compiled>>,
    h: Vec<Compiled>,
}

impl Evaluator<'_> {
    /// Numeric `M`, `H` at a state, as [`Model::eval`].
    pub fn eval(&self, q: &[f64], qd: &[f64], params: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
        let slots = self.chain.slot_values(q, qd);
        let m = self
            .m
            .iter()
            .map(|row| row.iter().map(|p| p.eval(&slots, params)).collect())
            .collect();
        let h = self.h.iter().map(|p| p.eval(&slots, params)).collect();
        (m, h)
    }
}
