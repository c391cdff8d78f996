//! Steps 2 and 3 of the paper (drop small terms, then negligible parameters inside the kept
//! terms) and the guaranteed bound on what they cost.

pub(crate) mod drop;
pub mod enclose;
pub mod friction;

use std::collections::BTreeSet;

use crate::harmonic::{compress_split, HarmonicForm, Piece, Split, Term};
use crate::interval::Interval;
use crate::params::BaseModel;
use crate::robot::StateBox;
use crate::symbolic::ParamId;
use enclose::{pieces_range, term_range, term_varies, BoxIntervals};

/// The map `g` of Eq. (16) that a term's norm is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reference {
    /// The largest norm of the varying terms (the paper's choice).
    #[default]
    Max,
    /// The sum of the norms of the varying terms.
    Sum,
    /// The RMS of the norms of the varying terms.
    Rms,
}

impl std::str::FromStr for Reference {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "max" => Ok(Reference::Max),
            "sum" => Ok(Reference::Sum),
            "rms" => Ok(Reference::Rms),
            _ => Err(format!("unknown g `{s}`: expected max, sum or rms")),
        }
    }
}

impl std::fmt::Display for Reference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Reference::Max => "max",
            Reference::Sum => "sum",
            Reference::Rms => "rms",
        })
    }
}

/// The thresholds of Eqs. (16) and (17), and how terms are formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// `k_t` of Eq. (16) (a fraction: 0.01 is 1 %): a term is kept when its norm over `g`
    /// exceeds it.
    pub kt: f64,
    /// `k_p` of Eq. (17) (a fraction): a kept term loses a parameter whose `e_p` is at most it.
    pub kp: f64,
    /// The reference `g` of Eq. (16).
    pub g: Reference,
    /// What one term of `H` holds (the paper's rule by default).
    pub split: Split,
}

impl Thresholds {
    /// The paper's rule with `g = max`.
    pub fn paper(kt: f64, kp: f64) -> Thresholds {
        Thresholds {
            kt,
            kp,
            g: Reference::Max,
            split: Split::Paper,
        }
    }
}

/// Eq. (17) for one parameter of a kept term.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterTest {
    /// The parameter tested.
    pub param: ParamId,
    /// Norm of the term without `param` over the box.
    pub norm_without: f64,
    /// `|norm_without − norm| / norm` (0 for a term of norm 0).
    pub e_p: f64,
    /// `e_p ≤ k_p`: the parameter is removed from the term.
    pub removed: bool,
}

/// One term of the compressed component and what the simplification did with it.
#[derive(Debug, Clone, PartialEq)]
pub struct TermOutcome {
    /// The compressed term.
    pub term: Term,
    /// Enclosure of the term over the box.
    pub interval: Interval,
    /// `max |x|` over `interval`.
    pub norm: f64,
    /// `norm / g` (Eq. (16)).
    pub ratio: f64,
    /// `ratio > k_t`.
    pub kept: bool,
    /// Eq. (17) for each parameter of the term; empty for a dropped term.
    pub parameter_tests: Vec<ParameterTest>,
}

/// One component (`M_ij`, `H_i`, `G_i` or `C_ij`) through steps 1–3.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Component name (`M21`, `H3`, `G1`, `C12`).
    pub name: String,
    /// Terms of the expanded polynomial.
    pub expanded_terms: usize,
    /// The paper's "before" interval: the expanded polynomial with every factor occurrence an
    /// independent interval.
    pub expanded_interval: Interval,
    /// The exact harmonic form (step 1).
    pub compressed: HarmonicForm,
    /// Sum of the enclosures of the compressed terms.
    pub compressed_interval: Interval,
    /// The reference `g` of Eq. (16): over the varying terms, or over all terms if none varies.
    pub g: f64,
    /// One per compressed term, in order.
    pub outcomes: Vec<TermOutcome>,
    /// The kept terms without their removed parameters.
    pub simplified: HarmonicForm,
    /// Sum of the enclosures of the simplified terms.
    pub simplified_interval: Interval,
    /// Enclosure of `full − simplified` over the box.
    pub error: Interval,
}

impl Component {
    /// Guaranteed bound on `|full − simplified|` over the box.
    pub fn error_bound(&self) -> f64 {
        self.error.norm()
    }
}

/// The simplified model of a robot over one box.
#[derive(Debug, Clone)]
pub struct Simplified {
    /// The thresholds it was simplified with.
    pub thresholds: Thresholds,
    /// Name of the box.
    pub box_name: String,
    /// The box itself: the bounds hold over it.
    pub state_box: StateBox,
    /// Number of joints.
    pub dof: usize,
    /// `M` lower triangle row by row (`M11, M21, M22, …`).
    pub m: Vec<Component>,
    /// `H_1 … H_n`.
    pub h: Vec<Component>,
    /// Parameters of the full `M` that no term of the simplified `M` holds.
    pub negligible_m: Vec<ParamId>,
    /// Parameters of the full `H` that no term of the simplified `H` holds.
    pub negligible_h: Vec<ParamId>,
    /// The gravity vector `G(q) = H(q, 0)`, per joint.
    pub gravity: Vec<Component>,
    /// The Coriolis/centrifugal matrix `C(q, q̇)` (Christoffel symbols), row-major.
    pub coriolis: Vec<Component>,
    /// Friction per joint (empty when the robot has none).
    pub friction: Vec<friction::FrictionComponent>,
    /// Friction parameters whose term was dropped (names).
    pub negligible_friction: Vec<String>,
    /// Bound on `|Γ_i − Γ_s,i|` with the box's accelerations, friction included.
    pub tau_bounds: Vec<f64>,
}

impl Simplified {
    /// The parameters negligible for the torque as a whole: those that no kept term of `M`
    /// and no kept term of `H` holds (what the reduced regressor leaves out).
    pub fn negligible_in_m_and_h(&self) -> std::collections::BTreeSet<ParamId> {
        let h: std::collections::BTreeSet<ParamId> = self.negligible_h.iter().copied().collect();
        self.negligible_m
            .iter()
            .copied()
            .filter(|p| h.contains(p))
            .collect()
    }

    /// `M_ij` for any i, j (0-based; symmetric).
    pub fn m_entry(&self, i: usize, j: usize) -> &Component {
        &self.m[crate::triangle::packed_index(i, j)]
    }

    /// The components of `M` (lower triangle) then of `H`.
    pub fn components(&self) -> impl Iterator<Item = &Component> {
        self.m.iter().chain(self.h.iter())
    }

    /// The `M` or `H` component named `name` (`M21`, `H3`).
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components().find(|c| c.name == name)
    }
}

pub(crate) fn reference_value(g: Reference, norms: &[f64]) -> f64 {
    match g {
        Reference::Max => norms.iter().copied().fold(0.0, f64::max),
        Reference::Sum => norms.iter().sum(),
        Reference::Rms => {
            if norms.is_empty() {
                0.0
            } else {
                (norms.iter().map(|x| x * x).sum::<f64>() / norms.len() as f64).sqrt()
            }
        }
    }
}

pub(crate) fn ratio(norm: f64, g: f64) -> f64 {
    if g > 0.0 {
        norm / g
    } else if norm == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

fn without(term: &Term, params: &BTreeSet<ParamId>) -> Term {
    Term {
        kind: term.kind,
        k: term.k.clone(),
        pieces: term
            .pieces
            .iter()
            .filter(|p| !params.contains(&p.param))
            .cloned()
            .collect(),
    }
}

/// Steps 2–3 on one compressed component.
fn simplify_component(
    name: String,
    expanded: (usize, Interval),
    compressed: HarmonicForm,
    bx: &BoxIntervals,
    values: &[f64],
    th: Thresholds,
) -> Component {
    let intervals: Vec<Interval> = compressed
        .terms
        .iter()
        .map(|t| term_range(bx, t, values))
        .collect();
    let norms: Vec<f64> = intervals.iter().map(|i| i.norm()).collect();
    let varying: Vec<f64> = compressed
        .terms
        .iter()
        .zip(&norms)
        .filter(|(t, _)| term_varies(bx, t))
        .map(|(_, &n)| n)
        .collect();
    let g = if varying.is_empty() {
        reference_value(th.g, &norms)
    } else {
        reference_value(th.g, &varying)
    };
    let mut outcomes = Vec::new();
    let mut kept_terms = Vec::new();
    let mut dropped_k: Vec<(Vec<i32>, Piece)> = Vec::new();
    for ((term, interval), norm) in compressed.terms.iter().zip(&intervals).zip(&norms) {
        let r = ratio(*norm, g);
        let kept = r > th.kt;
        let mut tests = Vec::new();
        if kept {
            for p in term.params() {
                let reduced = without(term, &BTreeSet::from([p]));
                let norm_without = term_range(bx, &reduced, values).norm();
                let e_p = if *norm > 0.0 {
                    (norm_without - norm).abs() / norm
                } else {
                    0.0
                };
                tests.push(ParameterTest {
                    param: p,
                    norm_without,
                    e_p,
                    removed: e_p <= th.kp,
                });
            }
            let removed: BTreeSet<ParamId> = tests
                .iter()
                .filter(|t| t.removed)
                .map(|t| t.param)
                .collect();
            let simplified = without(term, &removed);
            for piece in term.pieces.iter().filter(|p| removed.contains(&p.param)) {
                dropped_k.push((term.k.clone(), piece.clone()));
            }
            kept_terms.push(simplified);
        } else {
            for piece in &term.pieces {
                dropped_k.push((term.k.clone(), piece.clone()));
            }
        }
        outcomes.push(TermOutcome {
            term: term.clone(),
            interval: *interval,
            norm: *norm,
            ratio: r,
            kept,
            parameter_tests: tests,
        });
    }
    let simplified = HarmonicForm { terms: kept_terms };
    let simplified_interval = simplified
        .terms
        .iter()
        .map(|t| term_range(bx, t, values))
        .sum();
    let error = difference_range(bx, dropped_k, values);
    Component {
        name,
        expanded_terms: expanded.0,
        expanded_interval: expanded.1,
        compressed_interval: intervals.iter().copied().sum(),
        compressed,
        g,
        outcomes,
        simplified,
        simplified_interval,
        error,
    }
}

/// Enclosure of the sum of the dropped pieces, grouped by frequency so that each
/// frequency's range is exact.
pub(crate) fn difference_range(
    bx: &BoxIntervals,
    mut dropped: Vec<(Vec<i32>, Piece)>,
    values: &[f64],
) -> Interval {
    dropped.sort_by(|a, b| a.0.cmp(&b.0));
    let mut total = Interval::ZERO;
    let mut i = 0;
    while i < dropped.len() {
        let mut j = i;
        while j < dropped.len() && dropped[j].0 == dropped[i].0 {
            j += 1;
        }
        total += pieces_range(
            bx,
            &dropped[i].0,
            dropped[i..j].iter().map(|(_, p)| p),
            values,
        );
        i = j;
    }
    total
}

fn params_of(components: &[Component], simplified: bool) -> BTreeSet<ParamId> {
    components
        .iter()
        .flat_map(|c| {
            let form = if simplified {
                &c.simplified
            } else {
                &c.compressed
            };
            form.terms
                .iter()
                .flat_map(|t| t.params())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Simplifies every component of `base` over `state_box`.
pub fn simplify(
    base: &BaseModel,
    state_box: &StateBox,
    box_name: &str,
    th: Thresholds,
) -> Simplified {
    let chain = &base.model.chain;
    let bx = BoxIntervals::new(chain, state_box);
    let values = &base.values;
    let mut m = Vec::new();
    let mut h = Vec::new();
    for (name, poly) in base.model.components() {
        let expanded = (poly.len(), bx.expanded(poly, values));
        let c = simplify_component(
            name.clone(),
            expanded,
            compress_split(poly, chain, th.split),
            &bx,
            values,
            th,
        );
        if name.starts_with('M') {
            m.push(c);
        } else {
            h.push(c);
        }
    }
    let negligible = |cs: &[Component]| -> Vec<ParamId> {
        let full = params_of(cs, false);
        let kept = params_of(cs, true);
        full.difference(&kept).copied().collect()
    };
    let dof = h.len();
    // G and C are simplified as components of their own, over the same box
    let each = |name: String, poly: &crate::symbolic::Poly| {
        simplify_component(
            name,
            (poly.len(), bx.expanded(poly, values)),
            compress_split(poly, chain, th.split),
            &bx,
            values,
            th,
        )
    };
    let g_polys = crate::model::christoffel::gravity(chain, &base.model.h);
    let gravity = g_polys
        .iter()
        .enumerate()
        .map(|(i, p)| each(format!("G{}", i + 1), p))
        .collect();
    let c_polys = crate::model::christoffel::coriolis(chain, &base.model.m);
    let coriolis = c_polys
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            row.iter()
                .enumerate()
                .map(move |(j, p)| (format!("C{}{}", i + 1, j + 1), p))
        })
        .map(|(name, p)| each(name, p))
        .collect();
    let qd: Vec<Interval> = state_box
        .velocity
        .iter()
        .map(|r| Interval::new(r.lo, r.hi).unwrap_or(Interval::ENTIRE))
        .collect();
    let friction = friction::simplify_friction(&base.friction, &h, &bx, &qd, th);
    let negligible_friction = friction
        .iter()
        .flat_map(|c| c.terms.iter().filter(|t| !t.kept).map(|t| t.name.clone()))
        .collect();
    let mut s = Simplified {
        thresholds: th,
        box_name: box_name.to_string(),
        state_box: state_box.clone(),
        dof,
        negligible_m: negligible(&m),
        negligible_h: negligible(&h),
        m,
        h,
        gravity,
        coriolis,
        friction,
        negligible_friction,
        tau_bounds: Vec::new(),
    };
    s.tau_bounds = (0..dof)
        .map(|i| {
            let mut e = s.h[i].error;
            if let Some(f) = s.friction.get(i) {
                e += f.error;
            }
            for j in 0..dof {
                e += s.m_entry(i, j).error * bx.qdd[j];
            }
            e.norm()
        })
        .collect();
    s
}
