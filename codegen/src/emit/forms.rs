//! The forms a function of the generated module can take, one function of some form (its
//! code, operations and bounds), and the rule `auto` chooses by.

use std::sync::Arc;

use proc_macro2::TokenStream;

use super::graph::{Graph, Id};
use super::ir::Ops;
use crate::params::BaseModel;
use crate::symbolic::ParamId;

/// Which form the top-level functions take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Form {
    /// The simplified harmonic form of the paper.
    Harmonic,
    /// Customised recursive code without the negligible parameters.
    Recursive,
    /// Per function, the form with the fewest operations whose bound does not exceed the
    /// harmonic form's (what `k_t`, `k_p` asked for).
    #[default]
    Auto,
}

impl std::fmt::Display for Form {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Form::Harmonic => "harmonic",
            Form::Recursive => "recursive",
            Form::Auto => "auto",
        })
    }
}

impl std::str::FromStr for Form {
    type Err = String;
    fn from_str(s: &str) -> Result<Form, String> {
        match s {
            "harmonic" => Ok(Form::Harmonic),
            "recursive" => Ok(Form::Recursive),
            "auto" => Ok(Form::Auto),
            _ => Err(format!(
                "unknown form `{s}`: expected harmonic, recursive or auto"
            )),
        }
    }
}

/// The form an emitted function takes (what [`Form::Auto`] chose).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FunctionForm {
    /// The paper's harmonic form (a sum of trigonometric terms).
    Harmonic,
    /// Customised recursive code (composite rigid bodies, Newton–Euler).
    Recursive,
}

impl std::fmt::Display for FunctionForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FunctionForm::Harmonic => "harmonic",
            FunctionForm::Recursive => "recursive",
        })
    }
}

/// One emitted function of some form: its code, operation count and bounds.
#[derive(Debug, Clone)]
pub(crate) struct Function {
    pub(crate) form: FunctionForm,
    pub(crate) code: TokenStream,
    pub(crate) ops: Ops,
    /// Bound per output entry in exact arithmetic (M: full matrix row-major; H, Γ: per
    /// joint): what the form's simplification costs, and what `auto` compares.
    pub(crate) bounds: Vec<f64>,
    /// What rounding adds per entry (zero for f64, whose rounding is of order 1e-16
    /// relative; the f32 forms' own analysis otherwise).
    pub(crate) rounding: Vec<f64>,
    /// The expression graph the recursive form's code is lowered from (`None` for the
    /// harmonic form): what the emitted function computes, for validation without compiling.
    pub(crate) graph: Option<Arc<GraphFn>>,
}

/// A recursive function's (re-associated) expression graph and its outputs, in the order of
/// the function's results (`M`: lower triangle, row by row).
#[derive(Debug, Clone)]
pub struct GraphFn {
    pub(crate) graph: Graph,
    pub(crate) outputs: Vec<Id>,
}

impl GraphFn {
    /// The outputs at one state (`qd`, `qdd` may be shorter than the joints: missing ones are 0).
    pub fn eval(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let at = |v: &[f64], j: &str| -> f64 {
            j.parse::<usize>()
                .ok()
                .and_then(|j| j.checked_sub(1))
                .and_then(|j| v.get(j))
                .copied()
                .unwrap_or(0.0)
        };
        let input = |name: &str| -> f64 {
            if let Some(j) = name.strip_prefix("qdd") {
                at(qdd, j)
            } else if let Some(j) = name.strip_prefix("qd") {
                at(qd, j)
            } else if let Some(j) = name.strip_prefix('q') {
                at(q, j)
            } else {
                0.0
            }
        };
        self.graph.eval(&input, &self.outputs)
    }
}

impl Function {
    /// The bound the emitted code states: simplification plus rounding.
    pub(crate) fn stated_bounds(&self) -> Vec<f64> {
        self.bounds
            .iter()
            .zip(&self.rounding)
            .map(|(b, r)| b + r)
            .collect()
    }
}

/// The name of every standard parameter, its base parameter's where it is one (`XX6R`).
pub(super) fn parameter_names(base: &BaseModel) -> Vec<String> {
    (0..base.values.len())
        .map(|id| base.param_name(id as ParamId))
        .collect()
}

/// `auto`: the candidate with the fewest operations among those whose bounds do not exceed
/// `requested` entry by entry (the first candidate is the reference and always qualifies).
pub(crate) fn choose<'a>(candidates: &[&'a Function], requested: &[f64]) -> &'a Function {
    let mut best = candidates[0];
    for c in &candidates[1..] {
        let within = c.bounds.iter().zip(requested).all(|(b, r)| b <= r);
        if within && c.ops.total() + 10 * c.ops.trig < best.ops.total() + 10 * best.ops.trig {
            best = c;
        }
    }
    best
}
