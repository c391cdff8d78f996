/// `(sin x, cos x)` in double precision, without branches on the quadrant.
///
/// For `|x| < 2^20`, computed inline to within about one ulp of the exact values (plus an
/// absolute term below `1e-26` from the reduction, which only shows next to the zeros of sin
/// and cos); for larger `|x|`, infinities and NaN, the result of `libm::sincos`.
/// 20 multiplications and 24 additions on the inline path.
#[inline]
pub(crate) fn sincos(x: f64) -> (f64, f64) {
    if x.to_bits() & !(1 << 63) >= INLINE_LIMIT {
        return libm::sincos(x);
    }
    sincos_inline(x)
}

/// `sincos` of every element: one range check for all of them, then the same branch-free
/// evaluation element by element, which the compiler can vectorise across elements.
#[inline]
pub(crate) fn sincos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    let largest = x.iter().fold(0, |m, v| m.max(v.to_bits() & !(1 << 63)));
    let pairs = s.iter_mut().zip(c.iter_mut()).zip(x.iter());
    if largest < INLINE_LIMIT {
        for ((si, ci), &xi) in pairs {
            (*si, *ci) = sincos_inline(xi);
        }
    } else {
        for ((si, ci), &xi) in pairs {
            (*si, *ci) = sincos(xi);
        }
    }
    (s, c)
}

/// |x| < 2^20 (these bits) keeps |k| ≤ 667 544 < 2^20, what the exact products k·P1 and k·P2
/// of the reduction need. Comparing the bits of |x| also sends infinities and NaN to libm, in
/// one test.
const INLINE_LIMIT: u64 = 0x4130_0000_0000_0000;

/// `sincos` for `|x| < 2^20`.
#[inline(always)]
fn sincos_inline(x: f64) -> (f64, f64) {
    const SIGN: u64 = 1 << 63;
    // At 1.5·2^52 the ulp is 1: adding it rounds x·2/π to the nearest integer k, without a
    // branch or a float-to-integer conversion, and leaves k mod 2^51 in the low mantissa bits.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    // Cody–Waite: π/2 = P1 + P2 + P3 − 1.5e-33, P1 and P2 truncated and P3 rounded from an
    // 80-digit π/2, all positive (so −0 reduces to −0). P1 is a multiple of 2^-32 (31 bits)
    // and P2 a multiple of 2^-53 below 2^-33 (16 bits): for |k| < 2^20, k·P1 and k·P2 are
    // exact, and so is x − k·P1 − k·P2, a multiple of 2^-53 below 1 (k ≠ 0 needs |x| > 1/2,
    // whose ulp is at least 2^-53). Only k·P3 (below 4.1e-11, so within 2^-87) and the last
    // subtraction round.
    // Bits: 0x3ff921fb54400000, 0x3dd0b46000000000, 0x3c91a62633145c07.
    const P1: f64 = 1.570_796_326_734_125_6;
    const P2: f64 = 6.077_094_383_272_197e-11;
    const P3: f64 = 6.123_233_995_736_766e-17;
    // sin r = r + r·z·S(z), cos r = 1 − z/2 + z²·C(z), z = r²: weighted minimax (Remez
    // exchange) fits of (sin r − r)/r³ and (cos r − 1)/r² in z over 0 ≤ z ≤ 0.7854², with the
    // relative error of sin r and cos r as the criterion, computed for this kernel in 120-digit
    // decimal arithmetic (π by Machin's formula, sin and cos by their series), then rounded to
    // f64 one coefficient at a time from the lowest degree up, the others re-fitted after each
    // rounding (the constant term of cos came out −1/2 exactly). The interval covers the
    // neighbouring k that the rounding of x·2/π can pick within 2e-10 of a half-integer.
    // Relative error of the rounded polynomials: 3.8e-18 (sin), 5.7e-20 (cos), against the
    // 1.1e-16 of the final rounding; one degree less gives 5.0e-15 and 6.1e-17.
    const S0: f64 = -0.166_666_666_666_666_3;
    const S1: f64 = 0.008_333_333_333_321_84;
    const S2: f64 = -0.000_198_412_698_293_585_28;
    const S3: f64 = 2.755_731_353_851_444_6e-6;
    const S4: f64 = -2.505_073_438_935_199_4e-8;
    const S5: f64 = 1.589_543_329_972_092_4e-10;
    const C1: f64 = 0.041_666_666_666_666_595;
    const C2: f64 = -0.001_388_888_888_887_334_2;
    const C3: f64 = 2.480_158_728_900_208e-5;
    const C4: f64 = -2.755_731_421_703_885_5e-7;
    const C5: f64 = 2.087_570_539_602_728e-9;
    const C6: f64 = -1.135_874_923_975_874_2e-11;

    let shifted = x * core::f64::consts::FRAC_2_PI + SHIFT;
    let k = shifted - SHIFT;
    let q = shifted.to_bits();
    let t = (x - k * P1) - k * P2;
    let p = k * P3;
    let r = t - p;
    // What the rounding of r dropped (exact, |t| ≥ |p| whenever it matters): r alone is off
    // by up to half its ulp, which for r just above 1/2 is a whole ulp of sin r < 1/2.
    let d = (t - r) - p;

    // Polynomials in z² of pairs a + b·z (split Horner): half the dependency chain of plain
    // Horner for one multiplication (z²), so that the six or so calls a model makes side by
    // side keep the adders and multipliers busy. Small terms are summed first and added to r,
    // or to 1 − z/2, last, which keeps the result within about half an ulp of its rounding.
    let z = r * r;
    let z2 = z * z;
    let ps = (S0 + S1 * z) + z2 * ((S2 + S3 * z) + z2 * (S4 + S5 * z));
    let pc = (C1 + C2 * z) + z2 * ((C3 + C4 * z) + z2 * (C5 + C6 * z));
    // sin(r + d) = sin r + d·(1 − z/2 + …); the d·z/2 left out is at most 0.16 ulp.
    let s = r + (d + (r * z) * ps);
    // 1 − z/2 rounds by up to half an ulp of a value near 1: recover that rounding error
    // exactly ((1 − w) − z/2, both steps exact) and fold it into the small terms. The d·r
    // the tail of r would add is below 0.4 ulp and left out.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z2 * pc);

    // r = −0 (x = −0) gives s = +0 since the correction is +0; restore the sign of r, which
    // s shares whenever r ≠ 0.
    let sb = s.to_bits() | (r.to_bits() & SIGN);
    let cb = c.to_bits();
    // sin x = s, c, −s, −c and cos x = c, −s, −c, s for k mod 4 = 0, 1, 2, 3, selected with
    // masks on the bit patterns: random joint angles have random quadrants, so branches on
    // k would be mispredicted about half the time.
    let swap = 0u64.wrapping_sub(q & 1);
    let exchange = (sb ^ cb) & swap;
    let flip = q << 62;
    let sin_x = (sb ^ exchange) ^ (flip & SIGN);
    let cos_x = (cb ^ exchange) ^ (flip.wrapping_add(1 << 62) & SIGN);
    (f64::from_bits(sin_x), f64::from_bits(cos_x))
}

/// `(sin x, cos x)` in single precision, computed in `f32` only (a Cortex-M4F has no
/// double-precision hardware), without branches on the quadrant.
///
/// For `|x| < 2^14`, computed inline to within about one ulp of the exact values (plus an
/// absolute term below `4e-10` from the reduction, which only shows next to the zeros of sin
/// and cos); for larger `|x|`, infinities and NaN, the result of `libm::sincosf`.
/// 14 multiplications and 18 additions on the inline path.
#[inline]
pub(crate) fn sincosf(x: f32) -> (f32, f32) {
    if x.to_bits() & !(1 << 31) >= INLINE_LIMIT_F32 {
        return libm::sincosf(x);
    }
    sincosf_inline(x)
}

/// `sincosf` of every element, as `sincos_all`.
#[inline]
pub(crate) fn sincosf_all<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    let largest = x.iter().fold(0, |m, v| m.max(v.to_bits() & !(1 << 31)));
    let pairs = s.iter_mut().zip(c.iter_mut()).zip(x.iter());
    if largest < INLINE_LIMIT_F32 {
        for ((si, ci), &xi) in pairs {
            (*si, *ci) = sincosf_inline(xi);
        }
    } else {
        for ((si, ci), &xi) in pairs {
            (*si, *ci) = sincosf(xi);
        }
    }
    (s, c)
}

/// |x| < 2^14 (these bits) keeps |k| ≤ 10 431 < 2^14, what the exact products k·P1 and k·P2
/// need.
const INLINE_LIMIT_F32: u32 = 0x4680_0000;

/// `sincosf` for `|x| < 2^14`.
#[inline(always)]
fn sincosf_inline(x: f32) -> (f32, f32) {
    const SIGN: u32 = 1 << 31;
    // 1.5·2^23, for the same rounding to an integer as in `sincos`.
    const SHIFT: f32 = 12_582_912.0;
    // π/2 = P1 + P2 + P3 + 5.4e-15, P1 and P2 truncated, P3 rounded: P1 a multiple of 2^-9
    // (8 bits), P2 a multiple of 2^-21 (9 bits), so for |k| < 2^14 the products fit in 24
    // bits and x − k·P1 − k·P2 is a multiple of 2^-24 below 1, exact. k·P3 (below 5.2e-3,
    // within 2.4e-10) and the remainder of π/2 times k (below 9e-11) are the reduction's
    // error.
    // Bits: 0x3fc90000, 0x39fd8000, 0x34a8885a.
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.835_128_8e-4;
    const P3: f32 = 3.139_164_7e-7;
    // Fitted as in `sincos`, over 0 ≤ z ≤ 0.788² (the product x·2/π in f32 can pick the
    // neighbouring k within 1.1e-3 of a half-integer: |r| ≤ 0.7872), rounded to f32.
    // Relative error: 4.3e-9 (sin), 1.3e-10 (cos), against the 6e-8 of the final rounding;
    // one degree less in cos gives 4.0e-8.
    const S0: f32 = -0.166_666_54;
    const S1: f32 = 8.332_106e-3;
    const S2: f32 = -1.950_778_7e-4;
    const C1: f32 = 4.166_664_6e-2;
    const C2: f32 = -1.388_730_7e-3;
    const C3: f32 = 2.443_184_2e-5;

    let shifted = x * core::f32::consts::FRAC_2_PI + SHIFT;
    let k = shifted - SHIFT;
    let q = shifted.to_bits();
    let t = (x - k * P1) - k * P2;
    let p = k * P3;
    let r = t - p;
    let d = (t - r) - p;

    // The same evaluation as in `sincos`, for the reasons given there.
    let z = r * r;
    let z2 = z * z;
    let ps = (S0 + S1 * z) + z2 * S2;
    let pc = (C1 + C2 * z) + z2 * C3;
    let s = r + (d + (r * z) * ps);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z2 * pc);

    let sb = s.to_bits() | (r.to_bits() & SIGN);
    let cb = c.to_bits();
    let swap = 0u32.wrapping_sub(q & 1);
    let exchange = (sb ^ cb) & swap;
    let flip = q << 30;
    let sin_x = (sb ^ exchange) ^ (flip & SIGN);
    let cos_x = (cb ^ exchange) ^ (flip.wrapping_add(1 << 30) & SIGN);
    (f32::from_bits(sin_x), f32::from_bits(cos_x))
}

/// `a·b + c`, rounded once where the build targets a CPU with fused multiply-add (x86-64
/// with the `fma` target feature, e.g. `-C target-cpu=native` on any x86-64 since 2013), and
/// as `a * b + c` everywhere else. Rust does not contract `a * b + c` on its own, and
/// `f64::mul_add` is not in `core`; the intrinsic's one requirement, the CPU feature, is
/// what the `cfg` checks at compile time, which makes the `unsafe` block sound.
#[inline(always)]
pub(crate) fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        use core::arch::x86_64::{_mm_cvtsd_f64, _mm_fmadd_sd, _mm_set_sd};
        unsafe { _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c))) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
    {
        a * b + c
    }
}

/// `a·b + c` in single precision, as `mul_add`.
#[inline(always)]
pub(crate) fn mul_addf(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};
        unsafe { _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c))) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
    {
        a * b + c
    }
}
