//! Steps 2–3 for the friction of Eq. (1): each term `FV_j q̇_j`, `FS_j sign(q̇_j)`, `OFF_j` is
//! a term of joint j's torque with a single parameter, compared with the reference `g` of
//! `H_j` like `H_j`'s own terms. A single-parameter term cannot lose its parameter without
//! vanishing, so step 3 drops it exactly when step 2 does: a friction parameter is
//! negligible when its term is.

use super::enclose::BoxIntervals;
use super::{ratio, reference_value, Component, Thresholds};
use crate::interval::Interval;
use crate::params::{FrictionKind, FrictionParameter};

/// One friction term and what the simplification did with it.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionTerm {
    /// Index into `BaseModel::friction`.
    pub index: usize,
    /// Parameter name.
    pub name: String,
    /// Enclosure of the term over the box's velocities.
    pub interval: Interval,
    /// `max |x|` over `interval`.
    pub norm: f64,
    /// `norm / g` (Eq. (16)).
    pub ratio: f64,
    /// `ratio > k_t`.
    pub kept: bool,
}

/// The friction of one joint over the box.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionComponent {
    /// Joint index (0-based).
    pub joint: usize,
    /// The reference: `g` over `H_j`'s varying terms and the varying friction terms.
    pub g: f64,
    /// One per friction parameter of the joint.
    pub terms: Vec<FrictionTerm>,
    /// Enclosure of `F_fr,j − F_fr,s,j` (the dropped terms) over the box.
    pub error: Interval,
}

impl FrictionComponent {
    /// Guaranteed bound on `|F_fr,j − F_fr,s,j|` over the box.
    pub fn error_bound(&self) -> f64 {
        self.error.norm()
    }
}

/// The range of `sign` over a velocity range: `[-1, 1]` when it contains 0 inside, `[0, 1]`
/// for `[0, v]`, a point otherwise (`sign(0) = 0`).
pub fn sign_range(v: Interval) -> Interval {
    let s = crate::params::sign;
    // sign is monotone, so its range is the hull of its values at the ends
    Interval::new(s(v.lo()), s(v.hi())).unwrap_or(Interval::ENTIRE)
}

/// The range of one friction term over a velocity range.
fn term_range(qd: Interval, p: &FrictionParameter) -> Interval {
    match p.kind {
        FrictionKind::Viscous => qd * p.value,
        FrictionKind::Coulomb => sign_range(qd) * p.value,
        FrictionKind::Offset => Interval::point(p.value),
    }
}

/// Simplifies the friction of every joint; `h` are the simplified `H` components, whose
/// varying terms set the reference.
pub(crate) fn simplify_friction(
    friction: &[FrictionParameter],
    h: &[Component],
    bx: &BoxIntervals,
    qd: &[Interval],
    th: Thresholds,
) -> Vec<FrictionComponent> {
    if friction.is_empty() {
        return Vec::new();
    }
    (0..h.len())
        .map(|j| {
            let mine: Vec<(usize, &FrictionParameter)> = friction
                .iter()
                .enumerate()
                .filter(|(_, p)| p.joint == j)
                .collect();
            let ranges: Vec<Interval> = mine.iter().map(|(_, p)| term_range(qd[j], p)).collect();
            let mut varying: Vec<f64> = h[j]
                .outcomes
                .iter()
                .filter(|o| super::enclose::term_varies(bx, &o.term))
                .map(|o| o.norm)
                .collect();
            varying.extend(
                mine.iter()
                    .zip(&ranges)
                    .filter(|(_, r)| !r.is_point())
                    .map(|(_, r)| r.norm()),
            );
            let g = reference_value(th.g, &varying);
            let mut error = Interval::ZERO;
            let terms = mine
                .iter()
                .zip(&ranges)
                .map(|((index, p), r)| {
                    let rt = ratio(r.norm(), g);
                    let kept = rt > th.kt;
                    if !kept {
                        error += *r;
                    }
                    FrictionTerm {
                        index: *index,
                        name: p.name.clone(),
                        interval: *r,
                        norm: r.norm(),
                        ratio: rt,
                        kept,
                    }
                })
                .collect();
            FrictionComponent {
                joint: j,
                g,
                terms,
                error,
            }
        })
        .collect()
}

/// `F_fr,s(q̇)`: the friction terms the simplification kept, per joint.
pub fn simplified_torque(
    base: &crate::params::BaseModel,
    s: &super::Simplified,
    qd: &[f64],
) -> Vec<f64> {
    let mut f = vec![0.0; s.dof];
    for t in s.friction.iter().flat_map(|c| &c.terms).filter(|t| t.kept) {
        let p = &base.friction[t.index];
        f[p.joint] += p.torque(qd);
    }
    f
}
