//! iLQR (iterative linear-quadratic regulator) on the KUKA KR500's generated forward dynamics:
//! a reaching motion in joint space, from rest to rest.
//!
//! - [`model`]: the module that `build.rs` generated with dynsimp-codegen;
//! - [`dynamics`]: the [`dynamics::Dynamics`] trait (one discrete step and its Jacobians),
//!   the semi-implicit Euler discretisation, and its implementations over the generated
//!   functions;
//! - [`solver`]: iLQR itself (backward pass with regularisation, line search on the cost).

pub mod dynamics;
pub mod model;
pub mod problem;
pub mod solver;
