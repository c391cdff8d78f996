//! Whole parameters dropped from the recursive form: which of step 3's negligible parameters
//! each function leaves out, and the guaranteed bound on what leaving them out costs.
//!
//! The recursive form computes with parameter values, not terms, so it can only drop a
//! parameter everywhere in a function or nowhere. What dropping a set costs in one output is
//! the range of that output's pieces of those parameters, frequency by frequency, taken from
//! the harmonic form over the box.

use std::collections::BTreeSet;

use super::enclose::BoxIntervals;
use super::{difference_range, Simplified};
use crate::harmonic::HarmonicForm;
use crate::interval::Interval;
use crate::params::BaseModel;
use crate::symbolic::ParamId;

/// Bounds of dropping parameters, per output of each function, over the box `s` was
/// simplified on.
pub(crate) struct Removal<'a> {
    bx: BoxIntervals,
    base: &'a BaseModel,
    s: &'a Simplified,
}

impl<'a> Removal<'a> {
    /// The bounds over the box of `s`.
    pub(crate) fn new(base: &'a BaseModel, s: &'a Simplified) -> Removal<'a> {
        Removal {
            bx: BoxIntervals::new(&base.model.chain, &s.state_box),
            base,
            s,
        }
    }

    /// Bound on what zeroing `removed` costs in one component: the range of its pieces of
    /// those parameters, frequency by frequency.
    fn component(&self, form: &HarmonicForm, removed: &BTreeSet<ParamId>) -> Interval {
        let pieces = form
            .terms
            .iter()
            .flat_map(|t| {
                t.pieces
                    .iter()
                    .filter(|p| removed.contains(&p.param))
                    .map(|p| (t.k.clone(), p.clone()))
            })
            .collect();
        difference_range(&self.bx, pieces, &self.base.values)
    }

    fn m_entry(&self, i: usize, j: usize, removed: &BTreeSet<ParamId>) -> f64 {
        self.component(&self.s.m_entry(i, j).compressed, removed)
            .norm()
    }

    /// Per entry of `M`, the full matrix row-major (each symmetric pair bounded once).
    pub(crate) fn mass_matrix(&self, removed: &BTreeSet<ParamId>) -> Vec<f64> {
        crate::triangle::unpacked(&self.mass_matrix_lower(removed), self.s.dof)
    }

    /// Per entry of `M`'s lower triangle, row by row.
    pub(crate) fn mass_matrix_lower(&self, removed: &BTreeSet<ParamId>) -> Vec<f64> {
        let dof = self.s.dof;
        (0..dof)
            .flat_map(|i| (0..=i).map(move |j| (i, j)))
            .map(|(i, j)| self.m_entry(i, j, removed))
            .collect()
    }

    /// Per joint of `H`.
    pub(crate) fn h_vector(&self, removed: &BTreeSet<ParamId>) -> Vec<f64> {
        self.s
            .h
            .iter()
            .map(|c| self.component(&c.compressed, removed).norm())
            .collect()
    }

    /// Per joint of `Γ = M q̈ + H` over the box's accelerations, with the friction terms the
    /// simplification dropped (`torque` adds `friction`).
    pub(crate) fn torque(&self, removed: &BTreeSet<ParamId>) -> Vec<f64> {
        let s = self.s;
        (0..s.dof)
            .map(|i| {
                let mut e = self.component(&s.h[i].compressed, removed);
                for (j, a) in self.bx.qdd.iter().enumerate() {
                    e += self.component(&s.m_entry(i, j).compressed, removed) * *a;
                }
                if let Some(f) = s.friction.get(i) {
                    e += f.error;
                }
                e.norm()
            })
            .collect()
    }

    /// Per joint of `G`.
    pub(crate) fn gravity(&self, removed: &BTreeSet<ParamId>) -> Vec<f64> {
        self.s
            .gravity
            .iter()
            .map(|c| self.component(&c.compressed, removed).norm())
            .collect()
    }
}

/// The parameters each recursive function drops, and the bound per output of dropping them
/// (`mass_matrix`: the full matrix row-major; the others per joint).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Dropped {
    /// `M`'s: those step 3 found negligible in `M`.
    pub(crate) mass_matrix: BTreeSet<ParamId>,
    /// `H`'s: those step 3 found negligible in `H`.
    pub(crate) h_vector: BTreeSet<ParamId>,
    /// `Γ`'s: those negligible in both, then each negligible in one of them while `Γ`'s bound
    /// stays within the harmonic form's.
    pub(crate) torque: BTreeSet<ParamId>,
    /// `G`'s: each negligible in `H` while `G`'s bound stays within the harmonic form's.
    pub(crate) gravity: BTreeSet<ParamId>,
    /// What dropping `mass_matrix` costs, per entry.
    pub(crate) mass_matrix_bound: Vec<f64>,
    /// What dropping `h_vector` costs, per joint.
    pub(crate) h_vector_bound: Vec<f64>,
    /// What dropping `torque` costs, per joint.
    pub(crate) torque_bound: Vec<f64>,
    /// What dropping `gravity` costs, per joint.
    pub(crate) gravity_bound: Vec<f64>,
}

impl Dropped {
    /// Nothing dropped: the exact model (whose `torque` still carries the friction terms the
    /// simplification dropped).
    pub(crate) fn nothing(removal: &Removal) -> Dropped {
        let none = BTreeSet::new();
        Dropped {
            mass_matrix: none.clone(),
            h_vector: none.clone(),
            torque: none.clone(),
            gravity: none.clone(),
            mass_matrix_bound: removal.mass_matrix(&none),
            h_vector_bound: removal.h_vector(&none),
            torque_bound: removal.torque(&none),
            gravity_bound: vec![0.0; removal.s.dof],
        }
    }

    /// Step 3's negligible parameters, per function as far as its bound allows.
    pub(crate) fn negligible(removal: &Removal) -> Dropped {
        let s = removal.s;
        let rm_m: BTreeSet<ParamId> = s.negligible_m.iter().copied().collect();
        let rm_h: BTreeSet<ParamId> = s.negligible_h.iter().copied().collect();
        // Γ in one pass drops what both M and H may drop (step 3 found them negligible in
        // both), and then, one by one, each parameter negligible in one of them, as long as
        // Γ's bound stays within the harmonic form's (what `k_t`, `k_p` asked for)
        let mut torque: BTreeSet<ParamId> = rm_m.intersection(&rm_h).copied().collect();
        let mut torque_bound = removal.torque(&torque);
        for &p in rm_m.symmetric_difference(&rm_h) {
            let mut with_p = torque.clone();
            with_p.insert(p);
            let bounds = removal.torque(&with_p);
            if bounds.iter().zip(&s.tau_bounds).all(|(b, r)| b <= r) {
                torque = with_p;
                torque_bound = bounds;
            }
        }
        // G(q) = Γ(q, 0, 0): each parameter negligible in H dropped as long as G's bound
        // stays within the harmonic form's (what `k_t`, `k_p` asked for)
        let g_requested: Vec<f64> = s.gravity.iter().map(|c| c.error_bound()).collect();
        let mut gravity = BTreeSet::new();
        let mut gravity_bound = vec![0.0; s.dof];
        for &p in &rm_h {
            // a parameter G does not hold (an inertia tensor entry) is not a move
            if removal
                .gravity(&BTreeSet::from([p]))
                .iter()
                .all(|&b| b == 0.0)
            {
                continue;
            }
            let mut with_p = gravity.clone();
            with_p.insert(p);
            let bounds = removal.gravity(&with_p);
            if bounds.iter().zip(&g_requested).all(|(b, r)| b <= r) {
                gravity = with_p;
                gravity_bound = bounds;
            }
        }
        Dropped {
            mass_matrix_bound: removal.mass_matrix(&rm_m),
            h_vector_bound: removal.h_vector(&rm_h),
            mass_matrix: rm_m,
            h_vector: rm_h,
            torque,
            gravity,
            torque_bound,
            gravity_bound,
        }
    }
}

/// The base parameters' values at `kept` only, every other zeroed.
pub(crate) fn values_of(base: &BaseModel, kept: &BTreeSet<ParamId>) -> Vec<f64> {
    let mut v = vec![0.0; base.values.len()];
    for &id in kept {
        v[usize::from(id)] = base.values[usize::from(id)];
    }
    v
}

/// The base parameters' values with `removed` zeroed: what the recursive form computes with.
pub(crate) fn values_without(base: &BaseModel, removed: &BTreeSet<ParamId>) -> Vec<f64> {
    let mut v = base.values.clone();
    for &id in removed {
        v[usize::from(id)] = 0.0;
    }
    v
}
