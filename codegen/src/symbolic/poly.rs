//! Polynomials in the model's variables with coefficients linear in the inertial parameters.
//!
//! Canonical form: terms sorted by monomial, no two equal monomials, no zero coefficient,
//! and every cosine of a sine/cosine pair with exponent ≤ 1 (`c² = 1 − s²`). The
//! representation is unique, so a coefficient that is mathematically zero is absent.
//!
//! Zero is decided by each coefficient's exact fingerprint (see [`Coef`]), never by the
//! value, so round-off cannot leave a term behind.

use super::coef::Coef;
use super::mono::{Mono, ParamId, MAX_SLOTS};

/// Which slots are sine/cosine pairs (`cos_slots[i]` is a cosine whose sine is one slot before).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ring {
    is_cos: Vec<bool>,
}

impl Ring {
    /// The ring whose sine/cosine pairs are at `sine_slots` (each cosine one slot after its sine).
    pub(crate) fn new(sine_slots: &[usize]) -> Ring {
        let mut is_cos = vec![false; MAX_SLOTS];
        for &s in sine_slots {
            is_cos[s + 1] = true;
        }
        Ring { is_cos }
    }

    /// Rewrites `coeff × mono` with every paired cosine exponent ≤ 1 and pushes the result.
    fn push_reduced(&self, mono: Mono, coeff: Coef, out: &mut Vec<(Mono, Coef)>) {
        let slot = (0..MAX_SLOTS).find(|&i| self.is_cos[i] && mono.exps[i] >= 2);
        match slot {
            None => out.push((mono, coeff)),
            Some(c) => {
                // c^e = c^(e−2) (1 − s²)
                let mut kept = mono;
                kept.exps[c] -= 2;
                self.push_reduced(kept, coeff, out);
                let mut with_sine = kept;
                with_sine.exps[c - 1] = with_sine.exps[c - 1].saturating_add(2);
                self.push_reduced(with_sine, -coeff, out);
            }
        }
    }

    /// `a · b`.
    pub fn mul(&self, a: &Poly, b: &Poly) -> Poly {
        let mut out = Vec::with_capacity(a.terms.len() * b.terms.len());
        for (ma, ca) in &a.terms {
            for (mb, cb) in &b.terms {
                let m = ma
                    .mul(mb)
                    .expect("model products are linear in parameters and of low degree");
                self.push_reduced(m, *ca * *cb, &mut out);
            }
        }
        Poly::from_terms(out)
    }

    /// `∂/∂q` of a revolute joint whose sine is at slot `s` (cosine at `s + 1`).
    pub fn diff_angle(&self, p: &Poly, s: usize) -> Poly {
        let c = s + 1;
        let mut out = Vec::new();
        for (m, k) in &p.terms {
            let (a, b) = (m.exps[s], m.exps[c]);
            if a > 0 {
                // ∂ s^a = a s^(a−1) c
                let mut t = *m;
                t.exps[s] -= 1;
                t.exps[c] += 1;
                self.push_reduced(t, *k * Coef::exact(f64::from(a)), &mut out);
            }
            if b > 0 {
                // ∂ c^b = −b c^(b−1) s
                let mut t = *m;
                t.exps[c] -= 1;
                t.exps[s] += 1;
                self.push_reduced(t, *k * Coef::exact(-f64::from(b)), &mut out);
            }
        }
        Poly::from_terms(out)
    }
}

/// A polynomial in canonical form (see the module's doc).
#[derive(Clone, PartialEq, Default)]
pub struct Poly {
    terms: Vec<(Mono, Coef)>,
}

impl std::fmt::Debug for Poly {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.terms.iter()).finish()
    }
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly { terms: Vec::new() }
    }

    /// An exactly representable number (0, ±1, ±2, ½).
    pub fn constant(c: f64) -> Poly {
        Poly::coef(Coef::exact(c))
    }

    /// A geometric constant with its fingerprint.
    pub fn coef(c: Coef) -> Poly {
        Poly::from_terms(vec![(Mono::ONE, c)])
    }

    /// The variable at `slot`.
    pub fn var(slot: usize) -> Poly {
        Poly::from_terms(vec![(Mono::var(slot), Coef::exact(1.0))])
    }

    /// The parameter `id`.
    pub fn param(id: ParamId) -> Poly {
        Poly::from_terms(vec![(Mono::param(id), Coef::exact(1.0))])
    }

    /// Builds the canonical form of a sum of terms whose monomials are already reduced.
    pub fn from_terms(mut terms: Vec<(Mono, Coef)>) -> Poly {
        terms.sort_unstable_by_key(|t| t.0);
        let mut merged: Vec<(Mono, Coef)> = Vec::with_capacity(terms.len());
        for (m, c) in terms {
            match merged.last_mut() {
                Some((lm, lc)) if *lm == m => *lc = *lc + c,
                _ => merged.push((m, c)),
            }
        }
        merged.retain(|(_, c)| !c.is_zero());
        Poly { terms: merged }
    }

    /// The terms `(monomial, coefficient)`, in canonical order.
    pub fn terms(&self) -> &[(Mono, Coef)] {
        &self.terms
    }

    /// Whether it is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms (same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// `self + other`.
    pub fn add(&self, other: &Poly) -> Poly {
        let mut t = self.terms.clone();
        t.extend_from_slice(&other.terms);
        Poly::from_terms(t)
    }

    /// `self − other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.neg())
    }

    /// `−self`.
    pub fn neg(&self) -> Poly {
        self.scale(-1.0)
    }

    /// Times an exactly representable number.
    pub fn scale(&self, k: f64) -> Poly {
        self.scale_by(Coef::exact(k))
    }

    /// Times a coefficient.
    pub fn scale_by(&self, k: Coef) -> Poly {
        if k.is_zero() {
            return Poly::zero();
        }
        Poly {
            terms: self.terms.iter().map(|(m, c)| (*m, *c * k)).collect(),
        }
    }

    /// `∂/∂x` of a plain variable (prismatic position, velocity, constant) at `slot`.
    pub fn diff_var(&self, slot: usize) -> Poly {
        let terms = self
            .terms
            .iter()
            .filter(|(m, _)| m.exps[slot] > 0)
            .map(|(m, c)| {
                let mut t = *m;
                t.exps[slot] -= 1;
                (t, *c * Coef::exact(f64::from(m.exps[slot])))
            })
            .collect();
        Poly::from_terms(terms)
    }

    /// The coefficient of `Π x_slot^exp` for the given slots, i.e. the terms whose exponents
    /// in `slots` equal `exps` exactly, with those exponents removed.
    pub fn coefficient(&self, slots: &[usize], exps: &[u8]) -> Poly {
        let terms = self
            .terms
            .iter()
            .filter(|(m, _)| slots.iter().zip(exps).all(|(&s, &e)| m.exps[s] == e))
            .map(|(m, c)| {
                let mut t = *m;
                for &s in slots {
                    t.exps[s] = 0;
                }
                (t, *c)
            })
            .collect();
        Poly::from_terms(terms)
    }

    /// Replaces every parameter by a polynomial (`subst[id]`, `None` keeps it).
    pub fn substitute_params(&self, ring: &Ring, subst: &dyn Fn(ParamId) -> Option<Poly>) -> Poly {
        let mut acc = Vec::new();
        for (m, c) in &self.terms {
            match if m.has_param() { subst(m.param) } else { None } {
                None => acc.push((*m, *c)),
                Some(p) => {
                    let rest = Poly::from_terms(vec![(m.without_param(), *c)]);
                    acc.extend_from_slice(&ring.mul(&rest, &p).terms);
                }
            }
        }
        Poly::from_terms(acc)
    }

    /// Keeps only the terms satisfying `keep`.
    pub fn filter(&self, keep: impl Fn(&Mono) -> bool) -> Poly {
        Poly {
            terms: self
                .terms
                .iter()
                .filter(|(m, _)| keep(m))
                .cloned()
                .collect(),
        }
    }

    /// Value for the given variable values (by slot) and parameter values (by id).
    pub fn eval(&self, vars: &[f64], params: &[f64]) -> f64 {
        // powers of every slot, so that a term costs one multiplication per factor
        const MAX_POW: usize = 16;
        let mut powers = vec![1.0; vars.len() * MAX_POW];
        for (slot, &x) in vars.iter().enumerate() {
            for e in 1..MAX_POW {
                powers[slot * MAX_POW + e] = powers[slot * MAX_POW + e - 1] * x;
            }
        }
        self.terms
            .iter()
            .map(|(m, c)| {
                let mut v = c.value;
                if m.has_param() {
                    v *= params[usize::from(m.param)];
                }
                for (slot, &e) in m.exps.iter().enumerate().take(vars.len()) {
                    if e > 0 {
                        let e = usize::from(e);
                        v *= if e < MAX_POW {
                            powers[slot * MAX_POW + e]
                        } else {
                            vars[slot].powi(e as i32)
                        };
                    }
                }
                v
            })
            .sum()
    }
}
