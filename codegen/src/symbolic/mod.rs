//! The trig-polynomial algebra the model is derived in (written here: no Rust CAS fits).
//!
//! Polynomials in `s_j, c_j` of revolute joints, `q_j` of prismatic ones and `q̇_j`, with
//! coefficients linear in the inertial parameters; see [`Poly`] for the canonical form and
//! [`Coef`] for why a zero coefficient is exactly absent.

mod coef;
mod compiled;
pub(crate) mod linalg;
pub(crate) mod modp;
mod mono;
mod poly;
mod print;
mod vars;

pub use coef::Coef;
pub use compiled::Compiled;
pub use mono::{Mono, ParamId, MAX_SLOTS, NONE};
pub use poly::{Poly, Ring};
pub use print::format_poly;
pub use vars::{TooManyVariables, Var, VarKind, Vars};
