//! The gravity vector and the Coriolis/centrifugal matrix of `H = C(q, q̇) q̇ + G(q)`.
//!
//! `C_ij = Σ_k c_ijk q̇_k` with the Christoffel symbols of the first kind
//! `c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`: the factorisation for which
//! `Ṁ − 2C` is skew-symmetric (what passivity-based controllers need).

use super::chain::Chain;
use super::lagrange::diff_q;
use crate::symbolic::Poly;

/// `G(q)`: the terms of `H` without a velocity (`H` is quadratic in `q̇`, so these are exactly
/// `H(q, 0)`).
pub fn gravity(chain: &Chain, h: &[Poly]) -> Vec<Poly> {
    let velocity_slots: Vec<usize> = chain.joints.iter().map(|j| j.velocity_slot).collect();
    h.iter()
        .map(|p| p.filter(|m| velocity_slots.iter().all(|&s| m.exps[s] == 0)))
        .collect()
}

/// `C(q, q̇)`, row-major.
pub fn coriolis(chain: &Chain, m: &[Vec<Poly>]) -> Vec<Vec<Poly>> {
    let n = m.len();
    let ring = &chain.ring;
    // ∂M_ab/∂q_k, computed once per (lower-triangle entry, k)
    let dm: Vec<Vec<Vec<Poly>>> = (0..n)
        .map(|a| {
            (0..=a)
                .map(|b| (0..n).map(|k| diff_q(chain, &m[a][b], k)).collect())
                .collect()
        })
        .collect();
    let d = |a: usize, b: usize, k: usize| &dm[a.max(b)][a.min(b)][k];
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let mut c = Poly::zero();
                    for k in 0..n {
                        let symbol = d(i, j, k).add(d(i, k, j)).sub(d(j, k, i)).scale(0.5);
                        if !symbol.is_zero() {
                            let qd = Poly::var(chain.joints[k].velocity_slot);
                            c = c.add(&ring.mul(&symbol, &qd));
                        }
                    }
                    c
                })
                .collect()
        })
        .collect()
}
