//! `M(q)` and `H(q, q̇)` by Lagrange's equations from the kinetic and potential energy.
//!
//! With `T = ½ q̇ᵀ M q̇`, `p_i = ∂T/∂q̇_i = Σ_j M_ij q̇_j` and the potential `U`:
//! `H_i = Σ_k q̇_k ∂p_i/∂q_k − ∂T/∂q_i + ∂U/∂q_i`, exactly the Christoffel form `C(q, q̇) q̇ + G`.
//! The energies are linear in Khalil's standard parameters, so M and H are too.

use super::chain::Chain;
use super::standard::{id, Kind};
use crate::robot::JointKind;
use crate::symbolic::linalg::{add3, cross3, dot3, mat_t_vec, vec_mat, zero3, Vec3};
use crate::symbolic::{Poly, Ring};

/// Twice the kinetic energy and the potential energy of the chain, in standard parameters.
pub(crate) struct Energies {
    /// `2T = q̇ᵀ M q̇`.
    pub twice_kinetic: Poly,
    /// `U`.
    pub potential: Poly,
}

fn weighted(ring: &Ring, a: &Poly, b: &Poly, param: Poly, k: f64) -> Poly {
    ring.mul(&ring.mul(a, b), &param).scale(k)
}

/// The energies of `chain`.
pub(crate) fn energies(chain: &Chain) -> Energies {
    let ring = &chain.ring;
    let mut omega = zero3();
    let mut vel = zero3();
    // gᵀ·⁰R_j (a row) and gᵀ·⁰P_j, carried instead of the full base-frame pose
    let mut g_rot: Vec3 = chain.gravity.clone();
    let mut g_pos = Poly::zero();
    let mut twice_t = Vec::new();
    let mut u = Vec::new();
    for frame in &chain.frames {
        let r = &frame.rotation;
        let v_prev = add3(&vel, &cross3(ring, &omega, &frame.origin));
        g_pos = g_pos.add(&dot3(ring, &g_rot, &frame.origin));
        omega = mat_t_vec(ring, r, &omega);
        vel = mat_t_vec(ring, r, &v_prev);
        g_rot = vec_mat(ring, &g_rot, r);
        let Some(j) = frame.joint else { continue };
        let joint = &chain.joints[j];
        let qd = Poly::var(joint.velocity_slot);
        match joint.kind {
            JointKind::Revolute => omega[2] = omega[2].add(&qd),
            JointKind::Prismatic => vel[2] = vel[2].add(&qd),
            JointKind::Fixed => {}
        }
        let p = |k: Kind| Poly::param(id(j, k));
        let w = &omega;
        let v_x_w = cross3(ring, &vel, w);
        let parts = [
            weighted(ring, &w[0], &w[0], p(Kind::XX), 1.0),
            weighted(ring, &w[1], &w[1], p(Kind::YY), 1.0),
            weighted(ring, &w[2], &w[2], p(Kind::ZZ), 1.0),
            weighted(ring, &w[0], &w[1], p(Kind::XY), 2.0),
            weighted(ring, &w[0], &w[2], p(Kind::XZ), 2.0),
            weighted(ring, &w[1], &w[2], p(Kind::YZ), 2.0),
            ring.mul(&v_x_w[0], &p(Kind::MX)).scale(2.0),
            ring.mul(&v_x_w[1], &p(Kind::MY)).scale(2.0),
            ring.mul(&v_x_w[2], &p(Kind::MZ)).scale(2.0),
            ring.mul(&dot3(ring, &vel, &vel), &p(Kind::M)),
            ring.mul(&ring.mul(&qd, &qd), &p(Kind::Ia)),
        ];
        twice_t.extend(parts);
        // U_j = −gᵀ(M_j ⁰P_j + ⁰R_j MS_j)
        let ms = [p(Kind::MX), p(Kind::MY), p(Kind::MZ)];
        u.push(ring.mul(&g_pos, &p(Kind::M)).neg());
        u.push(dot3(ring, &g_rot, &ms).neg());
    }
    Energies {
        twice_kinetic: sum(twice_t),
        potential: sum(u),
    }
}

fn sum(parts: Vec<Poly>) -> Poly {
    let mut terms = Vec::new();
    for p in parts {
        terms.extend_from_slice(p.terms());
    }
    Poly::from_terms(terms)
}

/// `∂/∂q_j` of a polynomial.
pub fn diff_q(chain: &Chain, p: &Poly, j: usize) -> Poly {
    let joint = &chain.joints[j];
    match joint.kind {
        JointKind::Revolute => chain.ring.diff_angle(p, joint.position_slot),
        _ => p.diff_var(joint.position_slot),
    }
}

/// The inertia matrix (full, symmetric) from twice the kinetic energy.
pub fn mass_matrix(chain: &Chain, twice_t: &Poly) -> Vec<Vec<Poly>> {
    let n = chain.joints.len();
    let slot = |i: usize| chain.joints[i].velocity_slot;
    let entry = |i: usize, k: usize| {
        if i == k {
            twice_t.coefficient(&[slot(i)], &[2])
        } else {
            twice_t.coefficient(&[slot(i), slot(k)], &[1, 1]).scale(0.5)
        }
    };
    let lower: Vec<Vec<Poly>> = (0..n)
        .map(|i| (0..=i).map(|k| entry(i, k)).collect())
        .collect();
    (0..n)
        .map(|i| (0..n).map(|k| lower[i.max(k)][i.min(k)].clone()).collect())
        .collect()
}

/// `H = C(q, q̇) q̇ + G(q)`.
pub fn h_vector(chain: &Chain, m: &[Vec<Poly>], twice_t: &Poly, potential: &Poly) -> Vec<Poly> {
    let ring = &chain.ring;
    let n = chain.joints.len();
    let qd = |i: usize| Poly::var(chain.joints[i].velocity_slot);
    let kinetic = twice_t.scale(0.5);
    (0..n)
        .map(|i| {
            let momentum = sum((0..n).map(|j| ring.mul(&m[i][j], &qd(j))).collect());
            let mut parts: Vec<Poly> = (0..n)
                .map(|k| ring.mul(&diff_q(chain, &momentum, k), &qd(k)))
                .collect();
            parts.push(diff_q(chain, &kinetic, i).neg());
            parts.push(diff_q(chain, potential, i));
            sum(parts)
        })
        .collect()
}
