//! dynsimp-codegen: derive a serial robot's symbolic dynamic model, simplify it by interval
//! analysis over its workspace, and emit `no_std` Rust for the simplified model.
//!
//! A controller crate's `build.rs` needs [`Builder`] (or [`pipeline::generate`] with
//! [`pipeline::Options`]) and [`Error`]; the stages' results are in [`robot`] (the validated
//! description and its loader), [`model`], [`params`] (base parameters), [`simplify`] and
//! [`emit`] (the generated module, [`emit::Emitted`]); [`report`], [`validate`] and
//! [`trajectory`] are what `dynsimp report` is made of. Without its default features
//! (`default-features = false`) the crate builds only what generation needs: no command
//! line, no plots.

#![warn(missing_docs)]

pub mod builder;
pub mod emit;
pub mod error;
pub mod harmonic;
#[cfg(feature = "identify")]
pub mod identify;
pub mod interval;
pub mod model;
pub mod output;
pub mod parallel;
pub mod params;
pub mod pipeline;
pub mod report;
pub mod robot;
pub mod simplify;
pub mod symbolic;
pub mod trajectory;
pub mod triangle;
pub mod validate;
pub use builder::Builder;
pub use emit::{Amount, ErrorBudget, Form};
pub use error::Error;
pub use harmonic::Split;
pub use pipeline::Options;
pub use simplify::Reference;

/// Internals that the crate's own integration tests reach (the recursive form's expression
/// graph, the modular arithmetic of the exact coefficients): not part of the API, and free to
/// change in any release.
#[doc(hidden)]
pub mod test_support {
    use std::sync::Arc;

    pub use crate::emit::budget::Rng;
    pub use crate::emit::forms::GraphFn;
    pub use crate::emit::graph::{Graph, Id};
    pub use crate::emit::recursive::Recursive;
    use crate::emit::Emitted;
    pub use crate::symbolic::modp::from_f64;

    /// What the top-level `mass_matrix`, `h_vector`, `torque` compute, where they took the
    /// recursive form.
    pub fn top_graphs(e: &Emitted) -> &[Option<Arc<GraphFn>>; 3] {
        &e.top_graphs
    }

    /// What `mod exact`'s `mass_matrix`, `h_vector`, `torque` compute.
    pub fn exact_graphs(e: &Emitted) -> &[Option<Arc<GraphFn>>; 3] {
        &e.exact_graphs
    }
}
