//! Guaranteed enclosures of terms over a box of joint states.
//!
//! A harmonic's argument `k·q − φ` is affine in independent intervals, so its cosine's range
//! is exact; a velocity monomial `q̇_l²` is `[0, max²]`; products of distinct independent
//! variables are exact. Sums are where enclosures widen (the triangle inequality).

use crate::harmonic::{Piece, Term};
use crate::interval::Interval;
use crate::model::Chain;
use crate::robot::{JointKind, StateBox};
use crate::symbolic::{Mono, Poly};

/// The box as intervals: joint positions, and every polynomial slot (velocities, prismatic
/// positions, and revolute sines/cosines for the expanded form).
#[derive(Debug, Clone)]
pub(crate) struct BoxIntervals {
    /// Joint position ranges (rad or m).
    pub q: Vec<Interval>,
    /// Joint acceleration ranges (rad/s² or m/s²).
    pub qdd: Vec<Interval>,
    /// Range of every polynomial slot, by slot.
    pub slots: Vec<Interval>,
}

fn range(r: &crate::robot::Range) -> Interval {
    Interval::new(r.lo, r.hi).unwrap_or(Interval::ENTIRE)
}

impl BoxIntervals {
    /// The box `b` over the variables of `chain` (an unbounded range is the entire line).
    pub fn new(chain: &Chain, b: &StateBox) -> BoxIntervals {
        let q: Vec<Interval> = b.position.iter().map(range).collect();
        let qd: Vec<Interval> = b.velocity.iter().map(range).collect();
        let qdd = b.acceleration.iter().map(range).collect();
        let mut slots = vec![Interval::ZERO; chain.vars.len()];
        for (j, joint) in chain.joints.iter().enumerate() {
            match joint.kind {
                JointKind::Revolute => {
                    slots[joint.position_slot] = q[j].sin();
                    slots[joint.position_slot + 1] = q[j].cos();
                }
                _ => slots[joint.position_slot] = q[j],
            }
            slots[joint.velocity_slot] = qd[j];
        }
        BoxIntervals { q, qdd, slots }
    }

    /// Range of a velocity/prismatic monomial: exact (powers of one variable, products of
    /// independent ones).
    pub fn factor(&self, m: &Mono) -> Interval {
        let mut acc = Interval::ONE;
        for (slot, &e) in m.exps.iter().enumerate().take(self.slots.len()) {
            if e > 0 {
                acc *= self.slots[slot].powi(u32::from(e));
            }
        }
        acc
    }

    /// Whether a monomial varies over the box.
    pub fn factor_varies(&self, m: &Mono) -> bool {
        m.exps
            .iter()
            .enumerate()
            .take(self.slots.len())
            .any(|(s, &e)| e > 0 && self.slots[s].width() > 0.0)
    }

    /// The paper's "before" interval: every factor occurrence of the expanded polynomial
    /// evaluated as an independent interval (`s5^2` as `s5 · s5`).
    pub fn expanded(&self, p: &Poly, params: &[f64]) -> Interval {
        let mut sum = Interval::ZERO;
        for (m, c) in p.terms() {
            let mut t = Interval::point(c.value) * params[usize::from(m.param)];
            for (slot, &e) in m.exps.iter().enumerate().take(self.slots.len()) {
                for _ in 0..e {
                    t *= self.slots[slot];
                }
            }
            sum += t;
        }
        sum
    }
}

/// `A cos θ + B sin θ` over `θ ∈ k·q`, for enclosures `A`, `B` of the coefficients.
fn harmonic_range(k: &[i32], q: &[Interval], a: Interval, b: Interval) -> Interval {
    if k.iter().all(|&x| x == 0) {
        return a;
    }
    let r = (a.sqr() + b.sqr()).sqrt().unwrap_or(Interval::ZERO);
    let r_hi = r.hi();
    if r_hi == 0.0 {
        return Interval::ZERO;
    }
    // R cos(θ − φ̃) with φ̃ from the midpoints; the phase error |φ − φ̃| is at most the
    // coefficients' widths over R plus atan2's few ulps, and moves the value by R·|φ − φ̃|.
    let phi = b.mid().atan2(a.mid());
    let r_mid = r.mid().max(f64::MIN_POSITIVE);
    let dphi = 1e-15 + (a.width() + b.width()) / r_mid;
    let core = r * Interval::cos_affine(k, q, phi);
    let margin = r_hi * dphi;
    let widened = Interval::new(core.lo() - margin, core.hi() + margin).unwrap_or(core);
    let cap = Interval::new(-r_hi, r_hi).unwrap_or(widened);
    intersect(widened, cap)
}

fn intersect(a: Interval, b: Interval) -> Interval {
    Interval::new(a.lo().max(b.lo()), a.hi().min(b.hi())).unwrap_or(a)
}

/// Enclosure of the sum of `pieces` at frequency `k` (pieces sharing a velocity monomial
/// are combined first, so that each monomial's harmonic is exact).
pub(crate) fn pieces_range<'a>(
    bx: &BoxIntervals,
    k: &[i32],
    pieces: impl IntoIterator<Item = &'a Piece>,
    params: &[f64],
) -> Interval {
    let mut by_factor: Vec<(Mono, Interval, Interval)> = Vec::new();
    for p in pieces {
        let v = params[usize::from(p.param)];
        let a = Interval::point(p.cos.value) * v;
        let b = Interval::point(p.sin.value) * v;
        match by_factor.iter_mut().find(|(f, _, _)| *f == p.factor) {
            Some(entry) => {
                entry.1 += a;
                entry.2 += b;
            }
            None => by_factor.push((p.factor, a, b)),
        }
    }
    by_factor
        .into_iter()
        .map(|(f, a, b)| bx.factor(&f) * harmonic_range(k, &bx.q, a, b))
        .sum()
}

/// Enclosure of a term over the box.
pub(crate) fn term_range(bx: &BoxIntervals, t: &Term, params: &[f64]) -> Interval {
    pieces_range(bx, &t.k, &t.pieces, params)
}

/// Whether a term varies over the box (a harmonic of a joint that moves, or a monomial in a
/// velocity that is not fixed).
pub(crate) fn term_varies(bx: &BoxIntervals, t: &Term) -> bool {
    let angle_varies =
        t.k.iter()
            .zip(&bx.q)
            .any(|(&k, q)| k != 0 && q.width() > 0.0);
    angle_varies || t.pieces.iter().any(|p| bx.factor_varies(&p.factor))
}
