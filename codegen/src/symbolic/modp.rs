//! Exact linear algebra over the prime field `F_p`, `p = 2⁶¹ − 1`, for the rank analysis.
//!
//! The model's columns (one per parameter) are polynomial functions; evaluating them at
//! random points of `F_p` (sines and cosines on the circle `s² + c² = 1`) and eliminating
//! exactly decides their linear dependencies with no floating-point tolerance. A polynomial
//! of degree d that is not zero vanishes at a random point with probability ≤ d/p.

use super::{Poly, VarKind, Vars};

/// The prime `p = 2⁶¹ − 1`.
pub const P: u64 = (1 << 61) - 1;

/// `a + b` mod `p`, for `a, b < p`.
pub fn add(a: u64, b: u64) -> u64 {
    let s = a + b;
    if s >= P {
        s - P
    } else {
        s
    }
}

/// `a − b` mod `p`, for `a, b < p`.
pub fn sub(a: u64, b: u64) -> u64 {
    add(a, P - b)
}

/// `a · b` mod `p`, for `a, b < p`.
pub fn mul(a: u64, b: u64) -> u64 {
    let w = u128::from(a) * u128::from(b);
    let lo = (w as u64) & P;
    let hi = (w >> 61) as u64;
    add(lo, hi)
}

/// `a^e` mod `p`.
pub fn pow(mut a: u64, mut e: u64) -> u64 {
    let mut r = 1;
    while e > 0 {
        if e & 1 == 1 {
            r = mul(r, a);
        }
        a = mul(a, a);
        e >>= 1;
    }
    r
}

/// The inverse of a non-zero `a` mod `p`.
pub fn inv(a: u64) -> u64 {
    pow(a, P - 2)
}

/// An exactly representable `f64` (the model's dyadic coefficients) as a field element.
pub fn from_f64(x: f64) -> u64 {
    let neg = x < 0.0;
    let mut m = x.abs();
    let mut shift = 0u64;
    while m.fract() != 0.0 && shift < 1074 {
        m *= 2.0;
        shift += 1;
    }
    // m < 2^64 for the model's coefficients; reduce through u128 to stay exact
    let v = ((m as u128) % u128::from(P)) as u64;
    let v = mul(v, inv(pow(2, shift)));
    if neg {
        sub(0, v)
    } else {
        v
    }
}

/// A small deterministic generator (SplitMix64): the analysis must give the same answer on
/// every run.
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// The next pseudo-random element of `F_p`.
    pub fn element(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) % P
    }
}

/// A random point on the circle `s² + c² = 1`.
pub fn circle_point(rng: &mut Rng) -> (u64, u64) {
    // (2t, 1 − t²) / (1 + t²); 1 + t² = 0 has no root when p ≡ 3 mod 4, which holds here
    let t = rng.element();
    let d = inv(add(1, mul(t, t)));
    (mul(mul(2, t), d), mul(sub(1, mul(t, t)), d))
}

/// A random point: every slot a field element, each sine/cosine pair on the circle.
pub fn random_point(vars: &Vars, rng: &mut Rng) -> Vec<u64> {
    let mut v = vec![0u64; vars.len()];
    for (slot, var) in vars.iter() {
        match var.kind {
            VarKind::JointSin(_) => {
                (v[slot], v[slot + 1]) = circle_point(rng);
            }
            VarKind::JointCos(_) => {}
            _ => v[slot] = rng.element(),
        }
    }
    v
}

/// Adds `poly` evaluated at `point` into `row`, one entry per parameter id.
pub fn accumulate_columns(poly: &Poly, point: &[u64], row: &mut [u64]) {
    for (m, c) in poly.terms() {
        if !m.has_param() {
            continue;
        }
        let mut v = c.image;
        for (slot, &e) in m.exps.iter().enumerate().take(point.len()) {
            if e > 0 {
                v = mul(v, pow(point[slot], u64::from(e)));
            }
        }
        let col = usize::from(m.param);
        row[col] = add(row[col], v);
    }
}

/// Incremental row echelon form over columns given in a chosen order: tells which columns
/// are independent of the ones before them.
pub struct ColumnEchelon {
    rows: Vec<Vec<u64>>,
}

impl ColumnEchelon {
    /// For each column of `order`, whether it is independent of the earlier ones, given the
    /// evaluation matrix `rows` (rows × all parameter ids).
    pub fn independent_columns(rows: &[Vec<u64>], order: &[usize]) -> Vec<bool> {
        // Transpose so each column becomes a vector, then reduce vectors one by one.
        let mut basis = ColumnEchelon { rows: Vec::new() };
        let mut pivots: Vec<usize> = Vec::new();
        order
            .iter()
            .map(|&col| {
                let mut v: Vec<u64> = rows.iter().map(|r| r[col]).collect();
                for (b, &p) in basis.rows.iter().zip(&pivots) {
                    if v[p] != 0 {
                        let f = mul(v[p], inv(b[p]));
                        for (x, y) in v.iter_mut().zip(b) {
                            *x = sub(*x, mul(f, *y));
                        }
                    }
                }
                match v.iter().position(|&x| x != 0) {
                    Some(p) => {
                        basis.rows.push(v);
                        pivots.push(p);
                        true
                    }
                    None => false,
                }
            })
            .collect()
    }
}
