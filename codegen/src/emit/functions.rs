//! Straight-line bodies of `mass_matrix`, `h_vector` and `torque` from harmonic forms.

use std::collections::{BTreeMap, BTreeSet};

use super::ir::{collect_vars, scaled, var, Block, Expr, Stmt};
use super::trig;
use crate::harmonic::HarmonicForm;
use crate::model::Chain;
use crate::symbolic::{Mono, ParamId, VarKind};

/// How parameters enter the emitted code.
#[derive(Debug, Clone, Copy)]
pub enum Params<'a> {
    /// Values baked in as numbers, indexed by parameter id.
    Baked(&'a [f64]),
    /// Read at run time from variables named `names[id]`.
    Runtime(&'a [Option<String>]),
    /// Baked in, but by name: each coefficient is a constant of the module's table
    /// (`emit::constants`) combining the parameters `names[id]` with values `values[id]`;
    /// without a table being collected, as `Baked`.
    Named {
        values: &'a [f64],
        names: &'a [String],
    },
}

/// A coefficient: a linear form in run-time parameters (`Some(id)`) plus a number (`None`).
#[derive(Debug, Clone, Default, PartialEq)]
struct Lin(BTreeMap<Option<ParamId>, f64>);

impl Lin {
    fn add(&mut self, key: Option<ParamId>, v: f64) {
        *self.0.entry(key).or_insert(0.0) += v;
    }

    fn is_zero(&self) -> bool {
        self.0.values().all(|&v| v == 0.0)
    }

    fn abs_sum(&self) -> f64 {
        self.0.values().map(|v| v.abs()).sum()
    }

    /// The coefficient as one named constant: the parameter itself (`XX6R`, `-XX6R`) or a
    /// combination (`0.5 * XX6R - 1.3 * MX5R`) registered in the table, evaluated in the
    /// order it is written so that the compiled constant is the value the generator used.
    fn named(&self, values: &[f64], names: &[String]) -> Option<(bool, Expr)> {
        use super::constants;
        let terms: Vec<(Option<ParamId>, f64)> = self
            .0
            .iter()
            .filter(|(_, &c)| c != 0.0)
            .map(|(&k, &c)| (k, c))
            .collect();
        let leaf = |id: ParamId| {
            let i = usize::from(id);
            constants::leaf(&names[i], values[i])
        };
        if let [(Some(id), c)] = terms[..] {
            if c.abs() == 1.0 {
                return Some((c < 0.0, var(&leaf(id)?)));
            }
        }
        // the sign of the first term goes to the product: `c` and `−c` are one constant
        let flip = terms.first().is_some_and(|&(_, c)| c < 0.0);
        let terms: Vec<(Option<ParamId>, f64)> = terms
            .into_iter()
            .map(|(k, c)| (k, if flip { -c } else { c }))
            .collect();
        let mut def = String::new();
        let mut value = 0.0;
        for (k, &(key, c)) in terms.iter().enumerate() {
            let (text, v) = match key {
                Some(id) if c.abs() == 1.0 => (leaf(id)?, values[usize::from(id)]),
                Some(id) => (
                    format!("{} * {}", constants::literal(c.abs()), leaf(id)?),
                    c.abs() * values[usize::from(id)],
                ),
                None => (constants::literal(c.abs()), c.abs()),
            };
            let signed = if c < 0.0 { -v } else { v };
            match (k, c < 0.0) {
                (0, false) => def.push_str(&text),
                (0, true) => def.push_str(&format!("-{text}")),
                (_, false) => def.push_str(&format!(" + {text}")),
                (_, true) => def.push_str(&format!(" - {text}")),
            }
            value = if k == 0 { signed } else { value + signed };
        }
        Some((flip, var(&constants::combined(def, value)?)))
    }

    /// `self · x` as sum items (`x` absent: the coefficient alone).
    fn times(&self, x: Option<Expr>, names: &Params) -> Vec<(bool, Expr)> {
        if let Params::Named { values, names: n } = names {
            if self.is_zero() {
                return Vec::new();
            }
            if let Some((neg, k)) = self.named(values, n) {
                return match x {
                    None => vec![(neg, k)],
                    Some(x) => vec![(neg, Expr::Prod(vec![k, x]))],
                };
            }
        }
        let mut items: Vec<(bool, Expr)> = Vec::new();
        for (key, &v) in &self.0 {
            let base = match (key, names) {
                (Some(id), Params::Runtime(n)) => n[usize::from(*id)].as_deref().map(var),
                _ => None,
            };
            match base {
                Some(b) => items.extend(scaled(v, b)),
                None if v != 0.0 => items.push((v < 0.0, Expr::Lit(v.abs()))),
                None => {}
            }
        }
        let Some(x) = x else { return items };
        match items.len() {
            0 => Vec::new(),
            1 => match items.pop() {
                Some((neg, Expr::Lit(c))) => {
                    scaled(if neg { -c } else { c }, x).into_iter().collect()
                }
                Some((neg, e)) => vec![(neg, Expr::Prod(vec![e, x]))],
                None => Vec::new(),
            },
            _ => vec![(false, Expr::Prod(vec![Expr::Sum(items), x]))],
        }
    }
}

/// A component folded: per velocity factor, a constant and `(A_k, B_k)` per frequency.
#[derive(Debug, Clone, Default)]
struct Folded {
    by_factor: BTreeMap<Mono, FactorSum>,
}

/// A constant and `(A_k, B_k)` by frequency.
type FactorSum = (Lin, BTreeMap<Vec<i32>, (Lin, Lin)>);

fn fold(form: &HarmonicForm, params: &Params) -> Folded {
    let mut f = Folded::default();
    for t in &form.terms {
        let constant = t.k.iter().all(|&x| x == 0);
        for p in &t.pieces {
            let (key, v) = match params {
                Params::Baked(values) => (None, values[usize::from(p.param)]),
                Params::Runtime(_) => (Some(p.param), 1.0),
                // a parameter that is zero is absent from the structure, not a name
                Params::Named { values, .. } if values[usize::from(p.param)] == 0.0 => continue,
                Params::Named { .. } if super::constants::active() => (Some(p.param), 1.0),
                Params::Named { values, .. } => (None, values[usize::from(p.param)]),
            };
            let entry = f.by_factor.entry(p.factor).or_default();
            if constant {
                entry.0.add(key, p.cos.value * v);
            } else {
                let ab = entry.1.entry(t.k.clone()).or_default();
                ab.0.add(key, p.cos.value * v);
                ab.1.add(key, p.sin.value * v);
            }
        }
    }
    f
}

impl Folded {
    fn frequencies(&self, into: &mut BTreeSet<Vec<i32>>) {
        for (_, ks) in self.by_factor.values() {
            for (k, (a, b)) in ks {
                if !a.is_zero() || !b.is_zero() {
                    into.insert(k.clone());
                }
            }
        }
    }

    /// `Σ_factor factor · (C + Σ_k A_k cos + B_k sin)`.
    fn expr(&self, factor_name: &dyn Fn(&Mono) -> Option<String>, params: &Params) -> Expr {
        let mut outer = Vec::new();
        for (factor, (c, ks)) in &self.by_factor {
            let mut inner: Vec<(bool, Expr)> = c.times(None, params);
            for (k, (a, b)) in ks {
                let (s, co) = trig::names(k);
                inner.extend(a.times(Some(var(&co)), params));
                inner.extend(b.times(Some(var(&s)), params));
            }
            if inner.is_empty() {
                continue;
            }
            match factor_name(factor) {
                None => outer.extend(inner),
                Some(f) => {
                    let body = if inner.len() == 1 && !inner[0].0 {
                        inner.pop().map(|x| x.1).unwrap_or(Expr::Lit(0.0))
                    } else {
                        Expr::Sum(inner)
                    };
                    outer.push((false, Expr::Prod(vec![var(&f), body])));
                }
            }
        }
        if outer.is_empty() {
            Expr::Lit(0.0)
        } else {
            Expr::Sum(outer)
        }
    }
}

/// Names and definitions of velocity (and prismatic-position) monomials: `qd1_qd2`.
fn factor_name(chain: &Chain, m: &Mono) -> Option<(String, Expr)> {
    let mut names = Vec::new();
    for (slot, v) in chain.vars.iter() {
        if matches!(v.kind, VarKind::JointVel(_) | VarKind::JointPos(_)) {
            for _ in 0..m.exps[slot] {
                names.push(v.name.clone());
            }
        }
    }
    match names.len() {
        0 => None,
        1 => Some((names[0].clone(), var(&names[0]))),
        _ => Some((
            names.join("_"),
            Expr::Prod(names.iter().map(|n| var(n)).collect()),
        )),
    }
}

/// What to compute in one function body.
pub struct Wanted<'a> {
    pub m: Option<&'a [HarmonicForm]>,
    pub h: Option<&'a [HarmonicForm]>,
}

/// The body's statements, with the names of the `M` (lower triangle) and `H` entries
/// (`None` for an entry that is exactly zero and needs no variable).
pub struct Body {
    pub block: Block,
    pub m_names: Vec<Option<String>>,
    pub h_names: Vec<Option<String>>,
}

pub fn body(chain: &Chain, params: &Params, wanted: &Wanted) -> Body {
    let m_folded: Vec<Folded> = wanted
        .m
        .map(|f| f.iter().map(|x| fold(x, params)).collect())
        .unwrap_or_default();
    let h_folded: Vec<Folded> = wanted
        .h
        .map(|f| f.iter().map(|x| fold(x, params)).collect())
        .unwrap_or_default();
    let mut ks = BTreeSet::new();
    for f in m_folded.iter().chain(&h_folded) {
        f.frequencies(&mut ks);
    }
    let mut block = Block::default();
    trig::table(&mut block, &ks.into_iter().collect::<Vec<_>>());
    let mut factors: BTreeMap<String, Expr> = BTreeMap::new();
    for f in &h_folded {
        for m in f.by_factor.keys() {
            if let Some((n, e)) = factor_name(chain, m) {
                if matches!(e, Expr::Prod(_)) {
                    factors.insert(n, e);
                }
            }
        }
    }
    for (n, e) in factors {
        block.let_(&n, e);
    }
    let name_of = |m: &Mono| factor_name(chain, m).map(|x| x.0);
    let mut m_names = Vec::new();
    for (idx, f) in m_folded.iter().enumerate() {
        let (i, j) = crate::triangle::packed_entry(idx);
        m_names.push(bind(
            &mut block,
            format!("m{}_{}", i + 1, j + 1),
            f.expr(&name_of, params),
        ));
    }
    let mut h_names = Vec::new();
    for (i, f) in h_folded.iter().enumerate() {
        h_names.push(bind(
            &mut block,
            format!("h{}", i + 1),
            f.expr(&name_of, params),
        ));
    }
    Body {
        block,
        m_names,
        h_names,
    }
}

fn bind(block: &mut Block, name: String, e: Expr) -> Option<String> {
    if e == Expr::Lit(0.0) {
        return None;
    }
    block.let_(&name, e);
    Some(name)
}

/// `Σ |term|` of a component over a box where velocity factor `f` is at most `factor_max(f)`,
/// and the number of terms; with the trigonometric depth, this bounds rounding.
pub fn magnitude(
    form: &HarmonicForm,
    values: &[f64],
    factor_max: &dyn Fn(&Mono) -> f64,
) -> (f64, usize) {
    let f = fold(form, &Params::Baked(values));
    let mut sum = 0.0;
    let mut terms = 0;
    for (factor, (c, ks)) in &f.by_factor {
        let fm = factor_max(factor);
        sum += fm * c.abs_sum();
        terms += 1;
        for (a, b) in ks.values() {
            sum += fm * (a.abs_sum() + b.abs_sum());
            terms += 2;
        }
    }
    (sum, terms)
}

/// Removes statements whose result nobody reads (`keep` are the function's outputs) and
/// returns the input names still read.
pub fn eliminate_dead(block: &mut Block, keep: &[String]) -> BTreeSet<String> {
    let mut live: BTreeSet<String> = keep.iter().cloned().collect();
    let mut kept = Vec::new();
    for s in block.stmts.drain(..).rev() {
        match &s {
            Stmt::Let { name, expr } => {
                if live.contains(name) {
                    collect_vars(expr, &mut live);
                    kept.push(s);
                }
            }
            Stmt::SinCos { sin, cos, angle } => {
                let (ls, lc) = (live.contains(sin), live.contains(cos));
                if ls || lc {
                    live.insert(angle.clone());
                    kept.push(Stmt::SinCos {
                        sin: if ls { sin.clone() } else { format!("_{sin}") },
                        cos: if lc { cos.clone() } else { format!("_{cos}") },
                        angle: angle.clone(),
                    });
                }
            }
        }
    }
    kept.reverse();
    block.stmts = kept;
    live
}
