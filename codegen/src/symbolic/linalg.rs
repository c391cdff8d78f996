//! 3-vectors and 3×3 matrices of polynomials, for the symbolic kinematics.

use super::poly::{Poly, Ring};

/// A 3-vector of polynomials.
pub type Vec3 = [Poly; 3];
/// A 3×3 matrix of polynomials, `m[row][column]`.
pub type Mat3 = [[Poly; 3]; 3];

/// The zero vector.
pub fn zero3() -> Vec3 {
    [Poly::zero(), Poly::zero(), Poly::zero()]
}

/// The identity matrix.
pub fn identity3() -> Mat3 {
    let one = || Poly::constant(1.0);
    [
        [one(), Poly::zero(), Poly::zero()],
        [Poly::zero(), one(), Poly::zero()],
        [Poly::zero(), Poly::zero(), one()],
    ]
}

/// `a + b`
pub fn add3(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0].add(&b[0]), a[1].add(&b[1]), a[2].add(&b[2])]
}

/// `a · b`
pub fn dot3(ring: &Ring, a: &Vec3, b: &Vec3) -> Poly {
    ring.mul(&a[0], &b[0])
        .add(&ring.mul(&a[1], &b[1]))
        .add(&ring.mul(&a[2], &b[2]))
}

/// `a × b`
pub fn cross3(ring: &Ring, a: &Vec3, b: &Vec3) -> Vec3 {
    [
        ring.mul(&a[1], &b[2]).sub(&ring.mul(&a[2], &b[1])),
        ring.mul(&a[2], &b[0]).sub(&ring.mul(&a[0], &b[2])),
        ring.mul(&a[0], &b[1]).sub(&ring.mul(&a[1], &b[0])),
    ]
}

/// `R · v`
pub fn mat_vec(ring: &Ring, r: &Mat3, v: &Vec3) -> Vec3 {
    [
        dot3(ring, &r[0], v),
        dot3(ring, &r[1], v),
        dot3(ring, &r[2], v),
    ]
}

/// `Rᵀ · v`
pub fn mat_t_vec(ring: &Ring, r: &Mat3, v: &Vec3) -> Vec3 {
    let col = |j: usize| -> Poly {
        ring.mul(&r[0][j], &v[0])
            .add(&ring.mul(&r[1][j], &v[1]))
            .add(&ring.mul(&r[2][j], &v[2]))
    };
    [col(0), col(1), col(2)]
}

/// `A · B`
pub fn mat_mul(ring: &Ring, a: &Mat3, b: &Mat3) -> Mat3 {
    let entry = |i: usize, j: usize| -> Poly {
        ring.mul(&a[i][0], &b[0][j])
            .add(&ring.mul(&a[i][1], &b[1][j]))
            .add(&ring.mul(&a[i][2], &b[2][j]))
    };
    [
        [entry(0, 0), entry(0, 1), entry(0, 2)],
        [entry(1, 0), entry(1, 1), entry(1, 2)],
        [entry(2, 0), entry(2, 1), entry(2, 2)],
    ]
}

/// `vᵀ · R` (a row vector times a matrix).
pub fn vec_mat(ring: &Ring, v: &Vec3, r: &Mat3) -> Vec3 {
    mat_t_vec(ring, r, v)
}

/// Rotation about a principal axis (0 = x, 1 = y, 2 = z) given its cosine and sine.
pub fn axis_rotation(axis: usize, c: Poly, s: Poly) -> Mat3 {
    let one = Poly::constant(1.0);
    let z = Poly::zero;
    let ns = s.neg();
    match axis {
        0 => [[one, z(), z()], [z(), c.clone(), ns], [z(), s, c]],
        1 => [[c.clone(), z(), s], [z(), one, z()], [ns, z(), c]],
        _ => [[c.clone(), ns, z()], [s, c, z()], [z(), z(), one]],
    }
}
