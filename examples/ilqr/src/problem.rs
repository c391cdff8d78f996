//! The reaching task the example and its test solve: from rest at `START` to rest at
//! `TARGET` (joint space, inside the KR500's workspace box) in `HORIZON` seconds.

use nalgebra::SVector;

use crate::dynamics::{Control, State, N, NX};
use crate::model;
use crate::solver::{Cost, Settings};

/// Discretisation step (s) and steps of the horizon.
pub const DT: f64 = 0.01;
pub const STEPS: usize = 200;
pub const HORIZON: f64 = DT * STEPS as f64;

/// Joint positions (rad) of the start and of the target.
pub const START: [f64; N] = [0.0, -1.2, 1.2, 0.0, 0.5, 0.0];
pub const TARGET: [f64; N] = [0.6, -0.9, 0.9, 0.5, 0.8, 0.5];

/// At rest at `q`.
pub fn at_rest(q: &[f64; N]) -> State {
    State::from_fn(|i, _| if i < N { q[i] } else { 0.0 })
}

/// The torque that holds `q` at rest: gravity (the KR500's file has no friction).
pub fn holding(q: &[f64; N]) -> Control {
    Control::from(model::gravity(q))
}

/// Weights: the terminal state counts most; the torque is weighed against its size (the
/// KR500's gravity torques are 10⁴ N·m).
pub fn cost() -> Cost {
    Cost {
        target: at_rest(&TARGET),
        hold: holding(&TARGET),
        q: weights(1.0, 0.1),
        r: Control::repeat(1e-6),
        terminal: weights(1e7, 1e6),
    }
}

/// Position and velocity weights of a state.
fn weights(position: f64, velocity: f64) -> SVector<f64, NX> {
    SVector::from_fn(|i, _| if i < N { position } else { velocity })
}

/// The initial guess: hold the start for the whole horizon.
pub fn initial_controls() -> Vec<Control> {
    vec![holding(&START); STEPS]
}

pub fn settings() -> Settings {
    Settings {
        max_iterations: 50,
        relative_tolerance: 1e-6,
    }
}
