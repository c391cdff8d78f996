//! A polynomial flattened for repeated numeric evaluation (validation, sampling): each term
//! lists only its non-zero exponents.

use super::poly::Poly;

/// A [`Poly`] flattened for repeated numeric evaluation.
#[derive(Debug, Clone, Default)]
pub struct Compiled {
    coefs: Vec<f64>,
    params: Vec<u16>,
    /// `(slot, exponent)` of every factor, term after term.
    factors: Vec<(u16, u8)>,
    /// `factors[ends[i-1]..ends[i]]` belong to term i.
    ends: Vec<u32>,
}

impl Compiled {
    /// Flattens `p`.
    pub fn new(p: &Poly) -> Compiled {
        let mut c = Compiled::default();
        for (m, coef) in p.terms() {
            c.coefs.push(coef.value);
            c.params.push(m.param);
            for (slot, &e) in m.exps.iter().enumerate() {
                if e > 0 {
                    c.factors.push((slot as u16, e));
                }
            }
            c.ends.push(c.factors.len() as u32);
        }
        c
    }

    /// Value at slot values `vars` and parameter values `params` (a term without parameter
    /// is taken as is).
    pub fn eval(&self, vars: &[f64], params: &[f64]) -> f64 {
        let mut sum = 0.0;
        let mut start = 0usize;
        for (i, &end) in self.ends.iter().enumerate() {
            let mut v = self.coefs[i];
            let p = self.params[i];
            if p != super::mono::NONE {
                v *= params[usize::from(p)];
            }
            for &(slot, e) in &self.factors[start..end as usize] {
                let x = vars[usize::from(slot)];
                v *= match e {
                    1 => x,
                    2 => x * x,
                    _ => x.powi(i32::from(e)),
                };
            }
            start = end as usize;
            sum += v;
        }
        sum
    }
}
