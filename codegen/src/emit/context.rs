//! What a module is emitted from: the simplification's result, borrowed as one value.

use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::Simplified;

/// A robot, its model in base parameters and their simplification over a box (which the
/// simplification holds: every bound of the emitted module is over it).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct Context<'a> {
    /// The robot as loaded.
    pub robot: &'a Robot,
    /// Its model in base parameters.
    pub base: &'a BaseModel,
    /// The simplification of `base` over its box.
    pub simplified: &'a Simplified,
}

impl<'a> Context<'a> {
    /// The three together.
    pub fn new(robot: &'a Robot, base: &'a BaseModel, simplified: &'a Simplified) -> Context<'a> {
        Context {
            robot,
            base,
            simplified,
        }
    }

    /// The box the model was simplified over.
    pub fn state_box(&self) -> &'a StateBox {
        &self.simplified.state_box
    }
}
