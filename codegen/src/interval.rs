//! Sound interval arithmetic for the interval simplification (paper §III.A, Eqs. 2–10).
//!
//! An [`Interval`] is a non-empty closed set of reals `[lo, hi]`. Every operation returns an
//! interval that contains the exact real result for every choice of points in its operands:
//! endpoints are computed in round-to-nearest and then moved outward by one ulp
//! (`next_down` / `next_up`) unless an error-free transformation (two-sum, fused multiply-add)
//! proves that the rounded value is exact. Exact results therefore stay exact: point
//! constants stay points and `[-2, 3].sqr()` is exactly `[0, 9]`.
//!
//! Endpoints may be infinite (`lo` may be `-inf`, `hi` may be `+inf`), never NaN, and the set is
//! never empty, so `lo < +inf` and `hi > -inf`. Overflow rounds to an infinite endpoint, which
//! is still sound. No operation produces NaN; operations that need a finite `f64` operand
//! (`point`, `+ f64`, `* f64`, `scale`, the phase of `cos_affine`) panic on NaN, which is a
//! programming error, not bad input.

use std::f64::consts::PI;
use std::fmt;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A closed interval `[lo, hi]` of reals; invariant `lo <= hi`, never NaN, never empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    lo: f64,
    hi: f64,
}

/// Below this magnitude the error of a product may not be representable (underflow), so a zero
/// FMA residual no longer proves exactness. 2^-960 leaves a wide margin over the exact bound
/// (exponent sum >= emin + p - 1 = -970, Boldo–Muller).
const TINY: f64 = 1.0e-289; // just below 2^-960

/// `f64::next_up`, which std only has from Rust 1.86 (the workspace MSRV is 1.80): the least
/// float greater than `x` (`x` itself for +inf and NaN).
fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        x
    } else if x == 0.0 {
        f64::from_bits(1) // from +0 and -0 alike
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

/// `f64::next_down`: the greatest float less than `x`.
fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// `r` rounded toward -inf, given `e`, an approximation of `exact - r` whose sign is right when
/// nonzero (`0` means exact, NaN means unknown).
fn down(r: f64, e: f64) -> f64 {
    if e < 0.0 || e.is_nan() {
        next_down(r)
    } else {
        r
    }
}

/// `r` rounded toward +inf; same convention as [`down`].
fn up(r: f64, e: f64) -> f64 {
    if e > 0.0 || e.is_nan() {
        next_up(r)
    } else {
        r
    }
}

/// Knuth's two-sum: `a + b = s + e` exactly when `s` is finite. On overflow or infinite
/// operands `e` is NaN or infinite; a non-finite `e` is reported as NaN ("unknown"), except
/// that an infinite operand makes the infinite sum exact.
fn add_err(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    if a.is_infinite() || b.is_infinite() {
        return (s, 0.0); // lo + lo / hi + hi never mixes +inf with -inf (see the invariant)
    }
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, if e.is_finite() { e } else { f64::NAN })
}

/// `a * b = p + e`: the FMA residual has the right sign when nonzero; on overflow it is ±inf
/// with the right sign (`a*b - inf`), which `down`/`up` use directly.
fn mul_err(a: f64, b: f64) -> (f64, f64) {
    if a == 0.0 || b == 0.0 {
        return (0.0, 0.0); // also defines 0 * inf = 0, as for sets of reals
    }
    let p = a * b;
    if a.is_infinite() || b.is_infinite() {
        return (p, 0.0);
    }
    let e = a.mul_add(b, -p);
    if e == 0.0 && p.abs() < TINY {
        (p, f64::NAN) // the residual may have underflowed to zero
    } else {
        (p, e)
    }
}

fn add_down(a: f64, b: f64) -> f64 {
    let (s, e) = add_err(a, b);
    down(s, e)
}
/// `a + b` rounded toward +inf (an upper bound of the exact sum).
pub fn add_up(a: f64, b: f64) -> f64 {
    let (s, e) = add_err(a, b);
    up(s, e)
}
fn mul_down(a: f64, b: f64) -> f64 {
    let (p, e) = mul_err(a, b);
    down(p, e)
}
/// `a · b` rounded toward +inf.
pub fn mul_up(a: f64, b: f64) -> f64 {
    let (p, e) = mul_err(a, b);
    up(p, e)
}

/// `x^n` for `x >= 0`, rounded toward -inf (`upward == false`) or +inf, by binary
/// exponentiation. Every factor is non-negative and directed products are monotone in
/// non-negative arguments, so the rounding errors all push the same way.
fn pow_dir(x: f64, mut n: u32, upward: bool) -> f64 {
    let mul = if upward { mul_up } else { mul_down };
    // `acc` starts empty rather than at 1.0: a tiny product by 1 would be flagged inexact.
    let (mut acc, mut base) = (None, x);
    while n > 0 {
        if n & 1 == 1 {
            acc = Some(acc.map_or(base, |a| mul(a, base)));
        }
        n >>= 1;
        if n > 0 {
            base = mul(base, base);
        }
    }
    // An underflowed downward product may be -min_subnormal; x^n >= 0 here.
    acc.unwrap_or(1.0).max(0.0)
}

/// Margin for an `f64::sin`/`f64::cos` value: the platform libm (glibc, musl, msvc) is within
/// about 1 ulp; we allow 2–4 ulp relative plus 1e-16 absolute.
fn libm_margin(v: f64) -> f64 {
    v.abs() * (2.0 * f64::EPSILON) + 1e-16
}

/// Beyond this magnitude we do not try to locate extrema of sin/cos and return [-1, 1].
const TRIG_LIMIT: f64 = 1.0e12;

impl Interval {
    /// `[0, 0]`.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    /// `[1, 1]`.
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };
    /// `[-inf, +inf]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `[lo, hi]`; `None` if `lo > hi`, either is NaN, or the set would be empty
    /// (`lo == +inf` or `hi == -inf`).
    pub fn new(lo: f64, hi: f64) -> Option<Interval> {
        (lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY).then_some(Interval { lo, hi })
    }

    /// The point interval `[x, x]`. Panics if `x` is not finite.
    pub fn point(x: f64) -> Interval {
        assert!(x.is_finite(), "Interval::point of non-finite value {x}");
        Interval { lo: x, hi: x }
    }

    /// Lower endpoint.
    pub fn lo(self) -> f64 {
        self.lo
    }

    /// Upper endpoint.
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// Whether the interval is a single point.
    pub fn is_point(self) -> bool {
        self.lo == self.hi
    }

    /// Whether `x` lies in the interval (false for NaN).
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `other` is a subset of `self`.
    pub fn contains_interval(self, other: Interval) -> bool {
        self.lo <= other.lo && other.hi <= self.hi
    }

    /// Smallest interval containing both.
    pub fn hull(self, other: Interval) -> Interval {
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// Width `hi - lo`, Eq. (3), rounded up so that it bounds the true width.
    pub fn width(self) -> f64 {
        add_up(self.hi, -self.lo)
    }

    /// Midpoint, Eq. (4): a representative point inside the interval, not a bound. Unbounded
    /// intervals give 0 (entire) or ±f64::MAX.
    pub fn mid(self) -> f64 {
        match (self.lo.is_infinite(), self.hi.is_infinite()) {
            (true, true) => 0.0,
            (true, false) => f64::MIN,
            (false, true) => f64::MAX,
            (false, false) => {
                let s = self.lo + self.hi;
                let m = if s.is_finite() {
                    s / 2.0
                } else {
                    self.lo / 2.0 + self.hi / 2.0
                };
                m.clamp(self.lo, self.hi) // halving can underflow out of subnormal intervals
            }
        }
    }

    /// Absolute value of the interval, Eq. (5): `max(|lo|, |hi|)`; exact.
    pub fn norm(self) -> f64 {
        self.mag()
    }

    /// Magnitude `max |x|` over the interval (same as [`Interval::norm`]).
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Mignitude `min |x|` over the interval (0 when it contains 0).
    pub fn mig(self) -> f64 {
        if self.contains(0.0) {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }

    /// `{|x|}`: `[mig, mag]`; exact.
    pub fn abs(self) -> Interval {
        Interval {
            lo: self.mig(),
            hi: self.mag(),
        }
    }

    /// `{c * x}` for a finite `c`. Panics if `c` is NaN.
    pub fn scale(self, c: f64) -> Interval {
        assert!(!c.is_nan(), "Interval::scale by NaN");
        if c >= 0.0 {
            Interval {
                lo: mul_down(self.lo, c),
                hi: mul_up(self.hi, c),
            }
        } else {
            Interval {
                lo: mul_down(self.hi, c),
                hi: mul_up(self.lo, c),
            }
        }
    }

    /// `{x²}`: `[mig², mag²]`, so `[0, max²]` when 0 is inside, tighter than `self * self`.
    pub fn sqr(self) -> Interval {
        self.powi(2)
    }

    /// `{xⁿ}`. Even powers are taken of `[mig, mag]` (never negative); odd powers are
    /// monotone. `x⁰ = 1`.
    pub fn powi(self, n: u32) -> Interval {
        if n == 0 {
            return Interval::ONE;
        }
        if n % 2 == 0 {
            return Interval {
                lo: pow_dir(self.mig(), n, false),
                hi: pow_dir(self.mag(), n, true),
            };
        }
        // Odd n: x^n = sign(x) |x|^n, so a negative endpoint rounds its magnitude the other way.
        let odd = |x: f64, upward: bool| {
            if x >= 0.0 {
                pow_dir(x, n, upward)
            } else {
                -pow_dir(-x, n, !upward)
            }
        };
        Interval {
            lo: odd(self.lo, false),
            hi: odd(self.hi, true),
        }
    }

    /// `{√x : x in self, x >= 0}`: the square root of the non-negative part of the interval;
    /// `None` if the interval is entirely negative. Callers that expect a non-negative
    /// argument but got a slightly negative `lo` from rounding get `lo = 0`, which is right.
    pub fn sqrt(self) -> Option<Interval> {
        if self.hi < 0.0 {
            return None;
        }
        // IEEE sqrt is correctly rounded; sign(√x - s) = sign(x - s²) = -sign(fma(s, s, -x)).
        let root = |x: f64, upward: bool| {
            let s = x.sqrt();
            if x == 0.0 || x.is_infinite() {
                return s;
            }
            let r = s.mul_add(s, -x);
            let e = if r == 0.0 && x < TINY { f64::NAN } else { -r };
            if upward {
                up(s, e)
            } else {
                down(s, e).max(0.0)
            }
        };
        Some(Interval {
            lo: root(self.lo.max(0.0), false),
            hi: root(self.hi, true),
        })
    }

    /// Range of `cos` over the interval, exact up to the libm margin: a bound is exactly ±1
    /// when an extremum `kπ` may lie inside, otherwise the value at an endpoint.
    pub fn cos(self) -> Interval {
        trig_range(self, f64::cos, 0.0)
    }

    /// Range of `sin`; extrema at `(k + 1/2)π`, otherwise as [`Interval::cos`].
    pub fn sin(self) -> Interval {
        trig_range(self, f64::sin, 0.5)
    }

    /// Range of `cos(Σ k_l q_l − phase)` over the box `q`. The argument is affine in
    /// independent intervals, each used once, so its interval is exact up to rounding and so is
    /// the cosine range. Panics if `k` and `q` differ in length or `phase` is not finite.
    pub fn cos_affine(k: &[i32], q: &[Interval], phase: f64) -> Interval {
        affine_arg(k, q, phase).cos()
    }

    /// Range of `sin(Σ k_l q_l − phase)` over the box `q`; see [`Interval::cos_affine`].
    pub fn sin_affine(k: &[i32], q: &[Interval], phase: f64) -> Interval {
        affine_arg(k, q, phase).sin()
    }
}

/// `Σ k_l q_l − phase` in interval arithmetic.
fn affine_arg(k: &[i32], q: &[Interval], phase: f64) -> Interval {
    assert_eq!(
        k.len(),
        q.len(),
        "cos_affine/sin_affine: k and q differ in length"
    );
    let sum: Interval = k
        .iter()
        .zip(q)
        .map(|(&kl, &ql)| ql.scale(f64::from(kl)))
        .sum();
    sum - Interval::point(phase)
}

/// Range of `f` (sin or cos) over `x`, where `f` is +1 at `x = (k + offset)π` for even `k` and
/// −1 for odd `k`, and monotone between. The range is the hull of the endpoint values and of
/// the extrema inside. The integers `k` with `(k + offset)π` in `x` are over-approximated
/// (an extremum we cannot exclude is included: that only widens the result).
fn trig_range(x: Interval, f: fn(f64) -> f64, offset: f64) -> Interval {
    let full = Interval { lo: -1.0, hi: 1.0 };
    if !(x.lo.abs() <= TRIG_LIMIT && x.hi.abs() <= TRIG_LIMIT) {
        return full;
    }
    // t = x/π − offset is computed with a relative error of a few ulp (π rounded, one division,
    // one subtraction); a margin of 2^-48 (|t| + 1) is far larger. |t| < 2^53, so ceil/floor
    // are exact.
    let index = |x: f64| x / PI - offset;
    let margin = |t: f64| (t.abs() + 1.0) * (2.0f64).powi(-48);
    let (ta, tb) = (index(x.lo), index(x.hi));
    let k_lo = (ta - margin(ta)).ceil();
    let k_hi = (tb + margin(tb)).floor();
    let has = |even: bool| {
        if k_hi > k_lo {
            true // two consecutive integers: both parities
        } else if k_hi == k_lo {
            (k_lo.rem_euclid(2.0) == 0.0) == even
        } else {
            false
        }
    };
    let (fa, fb) = (f(x.lo), f(x.hi));
    let (vmin, vmax) = (fa.min(fb), fa.max(fb));
    Interval {
        lo: if has(false) {
            -1.0
        } else {
            next_down(vmin - libm_margin(vmin)).max(-1.0)
        },
        hi: if has(true) {
            1.0
        } else {
            next_up(vmax + libm_margin(vmax)).min(1.0)
        },
    }
}

impl Neg for Interval {
    type Output = Interval;
    /// `[-hi, -lo]`; exact.
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    /// Eq. (7).
    fn add(self, rhs: Interval) -> Interval {
        Interval {
            lo: add_down(self.lo, rhs.lo),
            hi: add_up(self.hi, rhs.hi),
        }
    }
}

impl Sub for Interval {
    type Output = Interval;
    /// Eq. (8), as `self + (-rhs)` (negation is exact).
    fn sub(self, rhs: Interval) -> Interval {
        self + (-rhs)
    }
}

impl Mul for Interval {
    type Output = Interval;
    /// Eq. (9): min and max of the four endpoint products, each rounded in its direction.
    fn mul(self, rhs: Interval) -> Interval {
        let (a, b, c, d) = (self.lo, self.hi, rhs.lo, rhs.hi);
        Interval {
            lo: mul_down(a, c)
                .min(mul_down(a, d))
                .min(mul_down(b, c))
                .min(mul_down(b, d)),
            hi: mul_up(a, c)
                .max(mul_up(a, d))
                .max(mul_up(b, c))
                .max(mul_up(b, d)),
        }
    }
}

impl Add<f64> for Interval {
    type Output = Interval;
    fn add(self, rhs: f64) -> Interval {
        self + Interval::point(rhs)
    }
}

impl Sub<f64> for Interval {
    type Output = Interval;
    fn sub(self, rhs: f64) -> Interval {
        self - Interval::point(rhs)
    }
}

impl Mul<f64> for Interval {
    type Output = Interval;
    fn mul(self, rhs: f64) -> Interval {
        self.scale(rhs)
    }
}

impl Add<Interval> for f64 {
    type Output = Interval;
    fn add(self, rhs: Interval) -> Interval {
        rhs + self
    }
}

impl Mul<Interval> for f64 {
    type Output = Interval;
    fn mul(self, rhs: Interval) -> Interval {
        rhs.scale(self)
    }
}

impl AddAssign for Interval {
    fn add_assign(&mut self, rhs: Interval) {
        *self = *self + rhs;
    }
}

impl SubAssign for Interval {
    fn sub_assign(&mut self, rhs: Interval) {
        *self = *self - rhs;
    }
}

impl MulAssign for Interval {
    fn mul_assign(&mut self, rhs: Interval) {
        *self = *self * rhs;
    }
}

impl Sum for Interval {
    fn sum<I: Iterator<Item = Interval>>(iter: I) -> Interval {
        iter.fold(Interval::ZERO, Add::add)
    }
}

impl fmt::Display for Interval {
    /// `[lo, hi]`. Format options apply to each endpoint; without a precision the endpoints
    /// print exactly (shortest round-trip), with one they are rounded to nearest, not outward.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        fmt::Display::fmt(&self.lo, f)?;
        f.write_str(", ")?;
        fmt::Display::fmt(&self.hi, f)?;
        f.write_str("]")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_results_stay_exact() {
        let x = Interval::new(-2.0, 3.0).unwrap();
        assert_eq!(x.sqr(), Interval::new(0.0, 9.0).unwrap());
        assert_eq!(x + x, Interval::new(-4.0, 6.0).unwrap());
        assert_eq!(x * x, Interval::new(-6.0, 9.0).unwrap());
        assert_eq!(Interval::point(4.0).sqrt(), Some(Interval::point(2.0)));
    }

    #[test]
    fn next_float_helpers() {
        assert_eq!(next_up(1.0), 1.0 + f64::EPSILON);
        assert_eq!(next_down(1.0), 1.0 - f64::EPSILON / 2.0);
        assert_eq!(next_up(-0.0), f64::from_bits(1));
        assert_eq!(next_down(0.0), -f64::from_bits(1));
        assert_eq!(next_up(f64::MAX), f64::INFINITY);
        assert_eq!(next_up(f64::NEG_INFINITY), f64::MIN);
        assert_eq!(next_down(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert_eq!(
            next_up(-f64::MIN_POSITIVE),
            -f64::MIN_POSITIVE + f64::from_bits(1)
        );
    }

    #[test]
    fn inexact_results_are_widened() {
        let t = Interval::point(0.1) + Interval::point(0.2);
        assert!(t.lo() < t.hi() && t.contains(0.1 + 0.2));
        let s = Interval::point(2.0).sqrt().unwrap();
        assert_eq!(next_up(s.lo()), s.hi()); // one ulp wide around sqrt(2)
    }
}
