//! Error budgets: how much model error each output may take, in the units a controller
//! engineer thinks in (N·m per joint, or a fraction of the joint's largest torque over the
//! box), and the pruning of one recursive function to its budget.

use serde::Serialize;

use super::graph::{Graph, Id};
use crate::error::Error;
use crate::interval::Interval;
use crate::robot::StateBox;

/// One budget: a fraction of each output's largest magnitude over the box, or absolute values
/// (one for every output, or one per joint).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Amount {
    /// A fraction of each output's largest magnitude over the box (`1%` is 0.01).
    Fraction(f64),
    /// N·m (N, kg·m² for `M`) per output, or one value for all.
    Absolute(Vec<f64>),
}

impl std::str::FromStr for Amount {
    type Err = String;
    /// `1%` (a fraction), `20` (N·m or N, every joint) or `20,10,5,2,1,1` (per joint).
    fn from_str(s: &str) -> Result<Amount, String> {
        let s = s.trim();
        let number = |t: &str| -> Result<f64, String> {
            match t.trim().parse::<f64>() {
                Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
                _ => Err(format!(
                    "`{t}` is not a budget: expected a non-negative number (N·m, N), a list of \
                     them per joint, or a percentage such as 1%"
                )),
            }
        };
        match s.strip_suffix('%') {
            Some(p) => Ok(Amount::Fraction(number(p)? / 100.0)),
            None => Ok(Amount::Absolute(
                s.split(',').map(number).collect::<Result<_, _>>()?,
            )),
        }
    }
}

impl Amount {
    /// As written on the command line (`1%`, `20,10`).
    pub fn arg(&self) -> String {
        match self {
            Amount::Fraction(x) => format!("{}%", x * 100.0),
            Amount::Absolute(v) => v
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(","),
        }
    }
}

impl std::fmt::Display for Amount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Amount::Fraction(x) => {
                write!(f, "{} % of the largest magnitude over the box", x * 100.0)
            }
            Amount::Absolute(v) => {
                let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                write!(f, "{}", items.join(", "))
            }
        }
    }
}

/// The budget of `torque` and, optionally, of `mass_matrix` and `h_vector` (which are emitted
/// as without a budget when theirs is not given).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ErrorBudget {
    /// The budget of `torque`.
    pub torque: Amount,
    /// The budget of `mass_matrix`; `None`: emitted as without a budget.
    pub mass_matrix: Option<Amount>,
    /// The budget of `h_vector`; `None`: emitted as without a budget.
    pub h_vector: Option<Amount>,
}

impl ErrorBudget {
    /// The budget of `torque` and, where given, of `mass_matrix` and `h_vector`.
    pub fn new(torque: Amount, mass_matrix: Option<Amount>, h_vector: Option<Amount>) -> Self {
        ErrorBudget {
            torque,
            mass_matrix,
            h_vector,
        }
    }
}

impl From<Amount> for ErrorBudget {
    fn from(torque: Amount) -> ErrorBudget {
        ErrorBudget {
            torque,
            mass_matrix: None,
            h_vector: None,
        }
    }
}

impl std::str::FromStr for ErrorBudget {
    type Err = String;
    fn from_str(s: &str) -> Result<ErrorBudget, String> {
        Ok(s.parse::<Amount>()?.into())
    }
}

/// What pruning one function to its budget reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct BudgetResult {
    /// `mass_matrix`, `h_vector` or `torque`.
    pub function: String,
    /// The budget as given.
    pub asked: String,
    /// The budget per output (M: lower triangle), in the outputs' units.
    pub budget: Vec<f64>,
    /// The proven bound per output over the box (exact arithmetic).
    pub bound: Vec<f64>,
    /// Operations (mul + add) of the emitted function, and of the exact one.
    pub operations: usize,
    /// Operations (mul + add) of the exact recursive function.
    pub exact_operations: usize,
    /// Nodes of the recursion replaced by zero.
    pub removed: usize,
    /// Whole parameters dropped (bounded through the harmonic form) before the pruning.
    pub parameters_dropped: usize,
}

/// Small deterministic generator for the sampled magnitudes (xorshift64*; the seed must not
/// be 0), also what the budget tests draw their million states with.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// States drawn for the magnitudes: every fourth a vertex of the box.
const SAMPLES: usize = 4096;

/// The largest `|output|` seen at `SAMPLES` states of the box (vertices among them): a lower
/// bound of the largest over the box, so a fraction of it is never looser than asked.
pub fn largest_magnitudes(g: &Graph, outputs: &[Id], state_box: &StateBox) -> Vec<f64> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut largest = vec![0.0f64; outputs.len()];
    let n = state_box.position.len();
    for k in 0..SAMPLES {
        let vertex = k % 4 == 0;
        let mut draw = |r: &crate::robot::Range| {
            let u = rng.unit();
            if vertex {
                if u < 0.5 {
                    r.lo
                } else {
                    r.hi
                }
            } else {
                r.lo + (r.hi - r.lo) * u
            }
        };
        let q: Vec<f64> = state_box.position.iter().map(&mut draw).collect();
        let qd: Vec<f64> = state_box.velocity.iter().map(&mut draw).collect();
        let qdd: Vec<f64> = state_box.acceleration.iter().map(&mut draw).collect();
        let input = |name: &str| -> f64 { state_value(name, &q, &qd, &qdd, n) };
        for (l, v) in largest.iter_mut().zip(g.eval(&input, outputs)) {
            *l = l.max(v.abs());
        }
    }
    largest
}

/// The value of the input `q3`, `qd3` or `qdd3` at a state.
fn state_value(name: &str, q: &[f64], qd: &[f64], qdd: &[f64], n: usize) -> f64 {
    let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let prefix = &name[..name.len() - digits.len()];
    let j = match digits.parse::<usize>() {
        Ok(j) if (1..=n).contains(&j) => j - 1,
        _ => return 0.0,
    };
    match prefix {
        "q" => q[j],
        "qd" => qd[j],
        "qdd" => qdd[j],
        _ => 0.0,
    }
}

impl ErrorBudget {
    /// Whether every amount fits a robot of `joints` joints (absolute values: one, or one
    /// per joint); the error names the option `budget`.
    pub fn check(&self, joints: usize) -> Result<(), Error> {
        [
            Some(&self.torque),
            self.mass_matrix.as_ref(),
            self.h_vector.as_ref(),
        ]
        .into_iter()
        .flatten()
        .try_for_each(|a| fits(a, joints))
        .map_err(|reason| Error::option("budget", reason))
    }
}

/// Whether an amount fits `joints` joints (absolute values: one, or one per joint).
fn fits(amount: &Amount, joints: usize) -> Result<(), String> {
    match amount {
        Amount::Absolute(v) if v.len() != 1 && v.len() != joints => Err(format!(
            "{} budget values for {joints} joints: give one, or one per joint",
            v.len()
        )),
        _ => Ok(()),
    }
}

/// The per-output budget: a fraction of the sampled largest magnitudes, or absolute values
/// (one for all outputs, or one per joint: `joint_of(output)` says which; see
/// [`ErrorBudget::check`]).
pub fn resolve(
    amount: &Amount,
    largest: &dyn Fn() -> Vec<f64>,
    outputs: usize,
    joint_of: &dyn Fn(usize) -> usize,
) -> Vec<f64> {
    match amount {
        Amount::Fraction(f) => largest().iter().map(|m| m * f).collect(),
        Amount::Absolute(v) => (0..outputs)
            .map(|o| match v.len() {
                1 => v[0],
                _ => v.get(joint_of(o)).copied().unwrap_or(0.0),
            })
            .collect(),
    }
}

/// How the nodes' values are enclosed over the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enclosure {
    /// Interval arithmetic: what `recursive_set::ENCLOSURE` was measured against.
    #[allow(dead_code)]
    Interval,
    /// Affine arithmetic intersected with the intervals.
    Affine,
}

/// `g`'s outputs pruned to `budget` over `inputs`: a new graph, its outputs, the proven bound
/// per output and the number of nodes removed.
pub fn prune_to(
    g: &Graph,
    outputs: &[Id],
    inputs: &dyn Fn(&str) -> Interval,
    budget: &[f64],
    enclosure: Enclosure,
) -> (Graph, Vec<Id>, Vec<f64>, usize) {
    let ranges = g.ranges(inputs);
    let ranges = match enclosure {
        Enclosure::Interval => ranges,
        Enclosure::Affine => g.affine_ranges(&ranges),
    };
    let p = g.prune(outputs, &ranges, budget);
    let mut target = Graph::default();
    let outs = g.pruned_into(&mut target, outputs, &p.removed);
    let removed = p.removed.iter().filter(|&&r| r).count();
    (target, outs, p.bounds, removed)
}
