//! dynsimp-codegen: derive a serial robot's symbolic dynamic model, simplify it by interval
//! analysis over its workspace, and emit `no_std` Rust for the simplified model.

pub mod builder;
pub mod emit;
pub mod error;
pub mod harmonic;
pub mod interval;
pub mod model;
pub mod output;
pub mod params;
pub mod pipeline;
pub mod report;
pub mod robot;
pub mod simplify;
pub mod symbolic;
pub mod trajectory;
pub mod validate;
pub use builder::Builder;
pub use error::Error;
