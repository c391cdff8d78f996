//! Step 1 of the paper: rewrite a component exactly as constants and harmonics.
//!
//! `Σ_k [A_k cos(k·q) + B_k sin(k·q)]`, `k` an integer vector with its first non-zero entry
//! positive (k and −k identified). Term counting follows docs/design.md: a frequency with both a
//! cosine and a sine part is one term `R_k cos(k·q − φ_k)` holding all its parameters and
//! velocity monomials; a frequency with one part only, and the constant, give one term per
//! parameter × velocity monomial.

mod fourier;

use std::collections::BTreeMap;

use crate::model::Chain;
use crate::robot::JointKind;
use crate::symbolic::{Coef, Mono, ParamId, Poly};

/// One parameter × velocity (and prismatic-position) monomial of a term.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// The inertial parameter.
    pub param: ParamId,
    /// The polynomial factor in `q̇` (and prismatic `q`), without parameter.
    pub factor: Mono,
    /// Coefficient of `cos(k·q)` (before the parameter's value).
    pub cos: Coef,
    /// Coefficient of `sin(k·q)`.
    pub sin: Coef,
}

/// How a term is formed (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TermKind {
    /// `k = 0`.
    Constant,
    /// A frequency with both parts: `R cos(k·q − φ)`.
    Harmonic,
    /// A frequency with only a cosine part.
    Cosine,
    /// A frequency with only a sine part.
    Sine,
}

/// One term: the pieces at one frequency `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// How the term is formed.
    pub kind: TermKind,
    /// The frequency: one integer per joint (0 for a prismatic joint), first non-zero entry
    /// positive.
    pub k: Vec<i32>,
    /// Its pieces; the term is their sum.
    pub pieces: Vec<Piece>,
}

/// A component in harmonic form.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct HarmonicForm {
    /// The terms; the component is their sum.
    pub terms: Vec<Term>,
}

type Key = (Vec<i32>, Mono, ParamId);

/// What one term of `H` holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Split {
    /// The rule of docs/design.md, which reproduces the paper's counts: a frequency with both parts is
    /// one term with all its parameters and velocity monomials.
    #[default]
    Paper,
    /// One term per frequency and velocity monomial (`q̇_l q̇_m`, or gravity), so that small
    /// velocity couplings can be dropped on their own; `M` is unchanged.
    Velocity,
}

impl std::str::FromStr for Split {
    type Err = String;
    fn from_str(s: &str) -> Result<Split, String> {
        match s {
            "paper" => Ok(Split::Paper),
            "velocity" => Ok(Split::Velocity),
            _ => Err(format!("unknown split `{s}`: expected paper or velocity")),
        }
    }
}

impl std::fmt::Display for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Split::Paper => "paper",
            Split::Velocity => "velocity",
        })
    }
}

/// The exact harmonic form of `poly`, terms counted by the paper's rule.
pub fn compress(poly: &Poly, chain: &Chain) -> HarmonicForm {
    compress_split(poly, chain, Split::Paper)
}

/// The exact harmonic form of `poly`, terms formed by `split`.
pub fn compress_split(poly: &Poly, chain: &Chain, split: Split) -> HarmonicForm {
    let revolute: Vec<(usize, usize)> = chain
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind == JointKind::Revolute)
        .map(|(i, j)| (i, j.position_slot))
        .collect();
    let n = chain.joints.len();
    let mut acc: BTreeMap<Key, (Coef, Coef)> = BTreeMap::new();
    let zero = Coef::exact(0.0);
    for (mono, coef) in poly.terms() {
        let mut factor = mono.without_param();
        let series: Vec<(usize, Vec<(i32, fourier::Complex)>)> = revolute
            .iter()
            .map(|&(j, s)| {
                let (a, b) = (mono.exps[s], mono.exps[s + 1]);
                factor.exps[s] = 0;
                factor.exps[s + 1] = 0;
                (j, fourier::sin_cos_power(a, b).nonzero().collect())
            })
            .collect();
        // every combination of one frequency per joint
        let mut combos: Vec<(Vec<i32>, fourier::Complex)> =
            vec![(vec![0; n], fourier::Complex::ONE)];
        for (j, s) in &series {
            let mut next = Vec::with_capacity(combos.len() * s.len());
            for (k, g) in &combos {
                for (m, c) in s {
                    let mut k2 = k.clone();
                    k2[*j] = *m;
                    next.push((k2, g.mul(*c)));
                }
            }
            combos = next;
        }
        for (mut k, g) in combos {
            // Re(γ e^{ik·q}) = Re γ cos(k·q) − Im γ sin(k·q); the conjugate combination
            // supplies the imaginary parts' cancellation.
            let mut sin_sign = -1.0;
            if k.iter().find(|&&x| x != 0).is_some_and(|&x| x < 0) {
                k.iter_mut().for_each(|x| *x = -*x);
                sin_sign = 1.0;
            }
            let e = acc.entry((k, factor, mono.param)).or_insert((zero, zero));
            e.0 = e.0 + *coef * Coef::exact(g.re);
            e.1 = e.1 + *coef * Coef::exact(sin_sign * g.im);
        }
    }
    group(acc, split)
}

fn group(acc: BTreeMap<Key, (Coef, Coef)>, split: Split) -> HarmonicForm {
    let mut by_k: BTreeMap<(Vec<i32>, Option<Mono>), Vec<Piece>> = BTreeMap::new();
    for ((k, factor, param), (cos, sin)) in acc {
        if cos.is_zero() && sin.is_zero() {
            continue;
        }
        let unit = match split {
            Split::Paper => None,
            Split::Velocity => Some(factor),
        };
        by_k.entry((k, unit)).or_default().push(Piece {
            param,
            factor,
            cos,
            sin,
        });
    }
    let mut terms = Vec::new();
    for ((k, _), pieces) in by_k {
        let has_cos = pieces.iter().any(|p| !p.cos.is_zero());
        let has_sin = pieces.iter().any(|p| !p.sin.is_zero());
        let constant = k.iter().all(|&x| x == 0);
        if has_cos && has_sin && !constant {
            terms.push(Term {
                kind: TermKind::Harmonic,
                k,
                pieces,
            });
            continue;
        }
        let kind = match (constant, has_cos) {
            (true, _) => TermKind::Constant,
            (false, true) => TermKind::Cosine,
            (false, false) => TermKind::Sine,
        };
        for p in pieces {
            terms.push(Term {
                kind,
                k: k.clone(),
                pieces: vec![p],
            });
        }
    }
    HarmonicForm { terms }
}

impl Piece {
    /// The piece's factor at a state (velocities and prismatic positions in `slots`).
    pub fn factor_value(&self, slots: &[f64]) -> f64 {
        self.factor
            .exps
            .iter()
            .enumerate()
            .take(slots.len())
            .filter(|(_, &e)| e > 0)
            .map(|(s, &e)| slots[s].powi(i32::from(e)))
            .product()
    }
}

impl Term {
    /// `k·q`.
    pub fn angle(&self, q: &[f64]) -> f64 {
        self.k.iter().zip(q).map(|(&k, &x)| f64::from(k) * x).sum()
    }

    /// Value at positions `q`, slot values `slots` ([`Chain::slot_values`]) and parameter
    /// values `params` (by id).
    pub fn eval(&self, q: &[f64], slots: &[f64], params: &[f64]) -> f64 {
        let a = self.angle(q);
        let (s, c) = a.sin_cos();
        self.pieces
            .iter()
            .map(|p| {
                params[usize::from(p.param)]
                    * p.factor_value(slots)
                    * (p.cos.value * c + p.sin.value * s)
            })
            .sum()
    }

    /// The distinct parameters of the pieces, sorted.
    pub fn params(&self) -> Vec<ParamId> {
        let mut v: Vec<ParamId> = self.pieces.iter().map(|p| p.param).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

impl HarmonicForm {
    /// Value at a state; `slots` from [`Chain::slot_values`].
    pub fn eval(&self, q: &[f64], slots: &[f64], params: &[f64]) -> f64 {
        self.terms.iter().map(|t| t.eval(q, slots, params)).sum()
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }
}
