//! A coefficient: its value, and a fingerprint that decides exactly whether it is zero.
//!
//! Geometric constants (lengths, gravity, sines and cosines of fixed angles) enter the model
//! as numbers. Round-off could leave a mathematically zero coefficient as 1e-17 noise, so
//! each coefficient also carries its image in the prime field `F_p` under a random
//! assignment of every geometric constant (a random point on the circle for each fixed
//! angle). The image of a coefficient that is identically zero in the constants is exactly
//! 0; a non-zero one maps to 0 with probability ≤ degree/p ≈ 1e-17. The value decides
//! nothing structural: the fingerprint does.

use super::modp;

/// A coefficient: its value and its exact image in `F_p` (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coef {
    /// The numeric value (f64, round-off possible).
    pub value: f64,
    /// The exact image in `F_p`.
    pub image: u64,
}

impl Coef {
    /// A number that is exact in both worlds (small integers and dyadic fractions).
    pub fn exact(x: f64) -> Coef {
        Coef {
            value: x,
            image: modp::from_f64(x),
        }
    }

    /// From a value and its image in `F_p`.
    pub fn new(value: f64, image: u64) -> Coef {
        Coef { value, image }
    }

    /// Whether the coefficient is exactly zero (its image is 0).
    pub fn is_zero(&self) -> bool {
        self.image == 0
    }
}

impl std::ops::Add for Coef {
    type Output = Coef;
    fn add(self, o: Coef) -> Coef {
        Coef::new(self.value + o.value, modp::add(self.image, o.image))
    }
}

impl std::ops::Mul for Coef {
    type Output = Coef;
    fn mul(self, o: Coef) -> Coef {
        Coef::new(self.value * o.value, modp::mul(self.image, o.image))
    }
}

impl std::ops::Neg for Coef {
    type Output = Coef;
    fn neg(self) -> Coef {
        Coef::new(-self.value, modp::sub(0, self.image))
    }
}
