//! dynsimp-codegen: derive a serial robot's symbolic dynamic model, simplify it by interval
//! analysis over its workspace, and emit `no_std` Rust for the simplified model.
//!
//! A controller crate's `build.rs` needs [`Builder`] (or [`pipeline::generate`] with
//! [`pipeline::Options`]) and [`Error`]; a build script that writes several files may use
//! [`output::write_file`] (all or nothing, never a half-written file) and
//! [`parallel::map_in_order`]. A tool reads the stages' results: [`robot`] (the validated
//! description and its loaders), [`model`], [`params`] (base parameters), [`harmonic`],
//! [`simplify`] and [`emit`] (the generated module), made of [`symbolic`] polynomials and
//! [`interval`] enclosures.
//!
//! The `dynsimp` command (feature `cli`, on by default) — its report, the validation along a
//! motion, trajectories and identification — is a private part of this crate (the reasons
//! are in docs/design.md, "Why one crate"). Without the default features
//! (`default-features = false`, what a build script wants) the crate builds only what
//! generation needs: no command line, no plots.

#![warn(missing_docs)]

pub mod builder;
#[cfg(feature = "cli")]
mod cli;
pub mod emit;
pub mod error;
pub mod harmonic;
#[cfg(feature = "identify")]
mod identify;
pub mod interval;
pub mod model;
pub mod output;
pub mod parallel;
pub mod params;
pub mod pipeline;
#[cfg(feature = "cli")]
mod report;
pub mod robot;
pub mod simplify;
pub mod symbolic;
#[cfg(feature = "identify")]
mod trajectory;
mod triangle;
#[cfg(feature = "cli")]
mod validate;
pub use builder::Builder;
pub use emit::{Amount, ErrorBudget, Form};
pub use error::Error;
pub use harmonic::Split;
pub use pipeline::Options;
pub use simplify::Reference;

/// The `dynsimp` command: parses the process's arguments, runs the subcommand, prints
/// `error: …` and returns failure on an error. What `src/main.rs` calls; not API.
#[cfg(feature = "cli")]
#[doc(hidden)]
pub fn run_command_line() -> std::process::ExitCode {
    cli::main()
}

/// Internals that the crate's own integration tests and examples reach (the recursive form's
/// expression graph, the modular arithmetic of the exact coefficients, the parts of the
/// command line they check): not part of the API, and free to change in any release.
#[doc(hidden)]
pub mod test_support {
    use std::sync::Arc;

    pub use crate::emit::budget::Rng;
    pub use crate::emit::forms::GraphFn;
    pub use crate::emit::graph::{Graph, Id};
    pub use crate::emit::recursive::Recursive;
    use crate::emit::Emitted;
    pub use crate::symbolic::modp::from_f64;
    pub use crate::triangle::packed_index;

    /// What the top-level `mass_matrix`, `h_vector`, `torque` compute, where they took the
    /// recursive form.
    pub fn top_graphs(e: &Emitted) -> &[Option<Arc<GraphFn>>; 3] {
        &e.top_graphs
    }

    /// What `mod exact`'s `mass_matrix`, `h_vector`, `torque` compute.
    pub fn exact_graphs(e: &Emitted) -> &[Option<Arc<GraphFn>>; 3] {
        &e.exact_graphs
    }

    /// What `torque_derivatives` and `gravity_derivative` compute: `[top level, mod exact]`,
    /// each `[torque_derivatives, gravity_derivative]`.
    pub fn derivative_graphs(e: &Emitted) -> &[[Option<Arc<GraphFn>>; 2]; 2] {
        &e.derivative_graphs
    }

    /// Identification from measured data (`dynsimp identify`, `dynsimp simulate`).
    #[cfg(feature = "identify")]
    pub mod identify {
        pub use crate::identify::excitation::{exciting_motion, ExcitationOptions};
        pub use crate::identify::{identify, simulate, FilterOptions, Identification, Noise};
    }
    /// Motions: CSV in and out, synthesis inside a box.
    #[cfg(feature = "identify")]
    pub mod trajectory {
        pub use crate::trajectory::{
            format_f64, header, synthesize, validation_box, FourierMotion, Synthesis, Trajectory,
        };
    }
    /// The model evaluated and compared along a motion (`dynsimp report`).
    #[cfg(feature = "cli")]
    pub mod validate {
        pub use crate::validate::{
            eval_forms, global_errors, pareto_front, rms_error_percent, validate, ErrorSums,
            Evaluation, Series,
        };
    }
    /// `dynsimp eval`'s evaluation of many states.
    #[cfg(feature = "cli")]
    pub mod eval {
        pub use crate::cli::eval::{Evaluation, Format, WINDOW};
    }
    /// The report's figures of the paper and its number format.
    #[cfg(feature = "cli")]
    pub mod report {
        pub use crate::report::markdown::{paper_figures, percent};
    }
}
