//! Forward-mode automatic differentiation for the numeric reference: a dual number
//! `re + eps·ε` with `ε² = 0` carries one directional derivative through every operation, so
//! a function evaluated at `x + ε·e_j` returns its value and its exact partial derivative in
//! `x_j` (to rounding, with no step size to choose, unlike finite differences).
//!
//! [`Real`] is what the reference's algorithms need of a scalar; `f64` and [`Dual`] are its
//! two implementations.
#![allow(dead_code)]

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

/// A scalar the reference can compute with: nalgebra's arithmetic, constants and `sin`/`cos`.
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Debug
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// A constant (its derivative is zero).
    fn constant(x: f64) -> Self;
    fn sin_cos(self) -> (Self, Self);
    /// The value without its derivative (what comparisons and pivoting look at).
    fn value(self) -> f64;
}

impl Real for f64 {
    fn constant(x: f64) -> Self {
        x
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn value(self) -> f64 {
        self
    }
}

/// `re + eps·ε`, `ε² = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    pub re: f64,
    pub eps: f64,
}

impl Dual {
    pub fn new(re: f64, eps: f64) -> Self {
        Dual { re, eps }
    }
}

/// `x` with the tangent direction `e_j`: entry `j` gets derivative 1, the others 0.
pub fn seeded(x: &[f64], j: usize) -> Vec<Dual> {
    x.iter()
        .enumerate()
        .map(|(i, &v)| Dual::new(v, if i == j { 1.0 } else { 0.0 }))
        .collect()
}

/// `x` as constants.
pub fn constants(x: &[f64]) -> Vec<Dual> {
    x.iter().map(|&v| Dual::new(v, 0.0)).collect()
}

impl Real for Dual {
    fn constant(x: f64) -> Self {
        Dual::new(x, 0.0)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (Dual::new(s, c * self.eps), Dual::new(c, -s * self.eps))
    }
    fn value(self) -> f64 {
        self.re
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, b: Dual) -> Dual {
        Dual::new(self.re + b.re, self.eps + b.eps)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, b: Dual) -> Dual {
        Dual::new(self.re - b.re, self.eps - b.eps)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, b: Dual) -> Dual {
        Dual::new(self.re * b.re, self.re * b.eps + self.eps * b.re)
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, b: Dual) -> Dual {
        let re = self.re / b.re;
        Dual::new(re, (self.eps - re * b.eps) / b.re)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.re, -self.eps)
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, b: Dual) {
        *self = *self + b;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, b: Dual) {
        *self = *self - b;
    }
}

impl MulAssign for Dual {
    fn mul_assign(&mut self, b: Dual) {
        *self = *self * b;
    }
}

impl DivAssign for Dual {
    fn div_assign(&mut self, b: Dual) {
        *self = *self / b;
    }
}

impl Zero for Dual {
    fn zero() -> Self {
        Dual::new(0.0, 0.0)
    }
    fn is_zero(&self) -> bool {
        self.re == 0.0 && self.eps == 0.0
    }
}

impl One for Dual {
    fn one() -> Self {
        Dual::new(1.0, 0.0)
    }
}
