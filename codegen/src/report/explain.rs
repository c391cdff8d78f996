//! `dynsimp explain`: every term of one component with its norm, ratio, verdict and
//! parameter tests, in the JSON shape other tools read.

use serde::Serialize;

use super::layout::short;
use crate::harmonic::{Piece, TermKind};
use crate::interval::Interval;
use crate::model::Chain;
use crate::params::BaseModel;
use crate::simplify::{Component, Simplified};
use crate::symbolic::VarKind;

/// A form's term count and interval over the box.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Span {
    /// Number of terms.
    pub terms: usize,
    /// Enclosure `[lo, hi]` over the box.
    pub interval: [f64; 2],
}

/// Eq. (17) for one parameter of a kept term.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ParameterTestJson {
    /// Parameter name.
    pub parameter: String,
    /// Norm of the term without the parameter over the box.
    pub norm_without: f64,
    /// `|norm_without − norm| / norm`.
    pub e_p: f64,
    /// `e_p ≤ k_p`: the parameter is removed from the term.
    pub removed: bool,
}

/// One compressed term and what the simplification did with it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TermJson {
    /// `constant` (k = 0) or `harmonic`.
    pub kind: &'static str,
    /// `R cos(k·q − φ)` for a frequency with both parts, `cos` / `sin` for one part only.
    pub form: &'static str,
    /// The frequency `k`, one integer per joint.
    pub harmonic: Vec<i32>,
    /// 1-based velocity products `[l, m]` in the term (H only; none for gravity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<[usize; 2]>>,
    /// Whether the term holds a gravity (velocity-free) part (H only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gravity: Option<bool>,
    /// Names of the term's parameters.
    pub parameters: Vec<String>,
    /// Enclosure `[lo, hi]` over the box.
    pub interval: [f64; 2],
    /// `max |x|` over `interval`.
    pub norm: f64,
    /// `norm / g` (Eq. 16).
    pub ratio: f64,
    /// `ratio > k_t`.
    pub kept: bool,
    /// Eq. (17) for each parameter; empty for a dropped term.
    pub parameter_tests: Vec<ParameterTestJson>,
}

/// The simplified component.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SimplifiedJson {
    /// Number of terms.
    pub terms: usize,
    /// Enclosure `[lo, hi]` over the box.
    pub interval: [f64; 2],
    /// Guaranteed bound on `|full − simplified|` over the box.
    pub error_bound: f64,
}

/// Every term of one component and what the simplification did with it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Explanation {
    /// Component name (`M21`, `H3`).
    pub component: String,
    /// Name of the box.
    #[serde(rename = "box")]
    pub box_name: String,
    /// `k_t` (a fraction: 0.01 is 1 %).
    pub kt: f64,
    /// `k_p` (a fraction).
    pub kp: f64,
    /// The map `g` (`max`, `sum` or `rms`).
    pub g: String,
    /// The value the terms' norms are compared with (Eq. 16).
    pub g_value: f64,
    /// The expanded polynomial.
    pub expanded: Span,
    /// The exact harmonic form (step 1).
    pub compressed: Span,
    /// One per compressed term, in order.
    pub terms: Vec<TermJson>,
    /// The simplified component.
    pub simplified: SimplifiedJson,
    /// Parameters negligible in `M` or in `H`, whichever holds the component (names).
    pub negligible_parameters: Vec<String>,
}

fn pair(i: Interval) -> [f64; 2] {
    [i.lo(), i.hi()]
}

/// The 1-based velocity product of a piece, `None` for a velocity-free (gravity) piece.
fn velocity_pair(chain: &Chain, p: &Piece) -> Option<[usize; 2]> {
    let mut joints = Vec::new();
    for (slot, var) in chain.vars.iter() {
        if let VarKind::JointVel(j) = var.kind {
            for _ in 0..p.factor.exps[slot] {
                joints.push(j + 1);
            }
        }
    }
    match joints.as_slice() {
        [a, b] => Some([*a.min(b), *a.max(b)]),
        [a] => Some([*a, 0]),
        _ => None,
    }
}

/// The explanation of component `c` of `s`.
pub fn explain(base: &BaseModel, s: &Simplified, c: &Component) -> Explanation {
    let chain = &base.model.chain;
    let is_h = c.name.starts_with('H');
    let name = |id: u16| base.param_name(id);
    let terms = c
        .outcomes
        .iter()
        .map(|o| {
            let mut velocity: Vec<[usize; 2]> = o
                .term
                .pieces
                .iter()
                .filter_map(|p| velocity_pair(chain, p))
                .collect();
            velocity.sort_unstable();
            velocity.dedup();
            let gravity = o
                .term
                .pieces
                .iter()
                .any(|p| velocity_pair(chain, p).is_none());
            TermJson {
                kind: if o.term.kind == TermKind::Constant {
                    "constant"
                } else {
                    "harmonic"
                },
                form: match o.term.kind {
                    TermKind::Constant => "constant",
                    TermKind::Harmonic => "R cos(k.q - phi)",
                    TermKind::Cosine => "cos",
                    TermKind::Sine => "sin",
                },
                harmonic: o.term.k.clone(),
                velocity: is_h.then_some(velocity),
                gravity: is_h.then_some(gravity),
                parameters: o.term.params().into_iter().map(name).collect(),
                interval: pair(o.interval),
                norm: o.norm,
                ratio: o.ratio,
                kept: o.kept,
                parameter_tests: o
                    .parameter_tests
                    .iter()
                    .map(|t| ParameterTestJson {
                        parameter: name(t.param),
                        norm_without: t.norm_without,
                        e_p: t.e_p,
                        removed: t.removed,
                    })
                    .collect(),
            }
        })
        .collect();
    let negligible = if is_h {
        &s.negligible_h
    } else {
        &s.negligible_m
    };
    Explanation {
        component: c.name.clone(),
        box_name: s.box_name.clone(),
        kt: s.thresholds.kt,
        kp: s.thresholds.kp,
        g: s.thresholds.g.to_string(),
        g_value: c.g,
        expanded: Span {
            terms: c.expanded_terms,
            interval: pair(c.expanded_interval),
        },
        compressed: Span {
            terms: c.compressed.len(),
            interval: pair(c.compressed_interval),
        },
        terms,
        simplified: SimplifiedJson {
            terms: c.simplified.len(),
            interval: pair(c.simplified_interval),
            error_bound: c.error_bound(),
        },
        negligible_parameters: negligible.iter().map(|&id| name(id)).collect(),
    }
}

fn frequency(k: &[i32]) -> String {
    let parts: Vec<String> = k
        .iter()
        .enumerate()
        .filter(|(_, &x)| x != 0)
        .map(|(j, &x)| match x {
            1 => format!("q{}", j + 1),
            -1 => format!("-q{}", j + 1),
            _ => format!("{x}q{}", j + 1),
        })
        .collect();
    if parts.is_empty() {
        "0".to_string()
    } else {
        parts.join(" + ").replace("+ -", "- ")
    }
}

impl Explanation {
    /// The explanation as text for the terminal.
    pub fn text(&self) -> String {
        let iv = |i: [f64; 2]| format!("[{}, {}]", short(i[0]), short(i[1]));
        let mut out = vec![
            format!(
                "{} over box {} (k_t = {} %, k_p = {} %, g = {} = {})",
                self.component,
                self.box_name,
                self.kt * 100.0,
                self.kp * 100.0,
                self.g,
                short(self.g_value)
            ),
            format!(
                "expanded:   {} terms, interval {}",
                self.expanded.terms,
                iv(self.expanded.interval)
            ),
            format!(
                "compressed: {} terms, interval {}",
                self.compressed.terms,
                iv(self.compressed.interval)
            ),
            String::new(),
            format!(
                "{:>3}  {:<9} {:<22} {:>10} {:>8}  {:<5} parameters (e_p %, removed*)",
                "#", "kind", "frequency", "norm", "ratio %", "kept"
            ),
        ];
        for (i, t) in self.terms.iter().enumerate() {
            let params: Vec<String> = if t.parameter_tests.is_empty() {
                t.parameters.clone()
            } else {
                t.parameter_tests
                    .iter()
                    .map(|p| {
                        format!(
                            "{} {:.2}{}",
                            p.parameter,
                            p.e_p * 100.0,
                            if p.removed { "*" } else { "" }
                        )
                    })
                    .collect()
            };
            out.push(format!(
                "{:>3}  {:<9} {:<22} {:>10} {:>8.2}  {:<5} {}",
                i + 1,
                t.form.split(' ').next().unwrap_or(""),
                frequency(&t.harmonic),
                short(t.norm),
                t.ratio * 100.0,
                if t.kept { "yes" } else { "no" },
                params.join(", ")
            ));
        }
        out.push(String::new());
        out.push(format!(
            "simplified: {} terms, interval {}, guaranteed |full - simplified| <= {}",
            self.simplified.terms,
            iv(self.simplified.interval),
            short(self.simplified.error_bound)
        ));
        out.push(format!(
            "negligible parameters: {}",
            if self.negligible_parameters.is_empty() {
                "none".to_string()
            } else {
                self.negligible_parameters.join(", ")
            }
        ));
        out.push(String::new());
        out.join("\n")
    }
}
