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
/// evaluation of all elements side by side.
#[inline]
pub(crate) fn sincos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let largest = x.iter().fold(0, |m, v| m.max(v.to_bits() & !(1 << 63)));
    if largest >= INLINE_LIMIT {
        return sincos_each(x);
    }
    sincos_lanes(x)
}

/// `sincos_inline` of every element, four at a time in 256-bit registers: the compiler does
/// not vectorise the fused scalar form by itself.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
))]
#[inline(always)]
fn sincos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    in_groups(x, sincos_x4)
}

/// `sincos_inline` of every element, in a loop the compiler vectorises.
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
)))]
#[inline(always)]
fn sincos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    each(x, sincos_inline)
}

/// `sincos_all` with an element out of the inline range: kept out of line, so that the common
/// path carries none of its code or registers.
#[cold]
#[inline(never)]
fn sincos_each<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    each(x, sincos)
}

/// `f` of every element, its two results in two arrays.
#[inline(always)]
fn each<T: Copy + Default, const N: usize>(x: [T; N], f: impl Fn(T) -> (T, T)) -> ([T; N], [T; N]) {
    let mut a = [T::default(); N];
    let mut b = [T::default(); N];
    for ((ai, bi), &xi) in a.iter_mut().zip(b.iter_mut()).zip(x.iter()) {
        (*ai, *bi) = f(xi);
    }
    (a, b)
}

/// `f` of every element, `L` elements at a time (the last group padded with zeros).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
))]
#[inline(always)]
fn in_groups<T: Copy + Default, const N: usize, const L: usize>(
    x: [T; N],
    f: impl Fn([T; L]) -> ([T; L], [T; L]),
) -> ([T; N], [T; N]) {
    let mut a = [T::default(); N];
    let mut b = [T::default(); N];
    for ((xs, as_), bs) in x.chunks(L).zip(a.chunks_mut(L)).zip(b.chunks_mut(L)) {
        let mut group = [T::default(); L];
        for (g, &xi) in group.iter_mut().zip(xs) {
            *g = xi;
        }
        let (ga, gb) = f(group);
        for ((ai, bi), (&u, &v)) in as_.iter_mut().zip(bs.iter_mut()).zip(ga.iter().zip(&gb)) {
            (*ai, *bi) = (u, v);
        }
    }
    (a, b)
}

/// |x| < 2^20 (these bits) keeps |k| ≤ 667 544 < 2^20, what the exact products k·P1 and k·P2
/// of the reduction need. Comparing the bits of |x| also sends infinities and NaN to libm, in
/// one test.
const INLINE_LIMIT: u64 = 0x4130_0000_0000_0000;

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

const SIGN: u64 = 1 << 63;

/// `sincos` for `|x| < 2^20`.
///
/// Written with `mul_add`: where the CPU fuses, that is four roundings fewer on the way to r
/// and one instruction per polynomial step; elsewhere `mul_add(a, b, c)` is `a * b + c`, the
/// bits of the plain expressions. Fused, x·2/π is exact before the shift rounds it, and
/// x − k·P1 and t − k·P2 stay exact. `sincos_x4` is the same sequence, four lanes wide.
#[inline(always)]
fn sincos_inline(x: f64) -> (f64, f64) {
    let shifted = mul_add(x, core::f64::consts::FRAC_2_PI, SHIFT);
    let k = shifted - SHIFT;
    let q = shifted.to_bits();
    let t = mul_add(-k, P2, mul_add(-k, P1, x));
    let r = mul_add(-k, P3, t);
    // What the rounding of r dropped (t − r is exact, |t| ≥ |k·P3| whenever it matters): r
    // alone is off by up to half its ulp, which for r just above 1/2 is a whole ulp of
    // sin r < 1/2.
    let d = mul_add(-k, P3, t - r);

    // Polynomials in z² of pairs a + b·z (split Horner): half the dependency chain of plain
    // Horner for one multiplication (z²), so that the six or so calls a model makes side by
    // side keep the adders and multipliers busy. Small terms are summed first and added to r,
    // or to 1 − z/2, last, which keeps the result within about half an ulp of its rounding.
    let z = r * r;
    let z2 = z * z;
    let ps = mul_add(
        z2,
        mul_add(z2, mul_add(S5, z, S4), mul_add(S3, z, S2)),
        mul_add(S1, z, S0),
    );
    let pc = mul_add(
        z2,
        mul_add(z2, mul_add(C6, z, C5), mul_add(C4, z, C3)),
        mul_add(C2, z, C1),
    );
    // sin(r + d) = sin r + d·(1 − z/2 + …); the d·z/2 left out is at most 0.16 ulp.
    let s = r + mul_add(r * z, ps, d);
    // 1 − z/2 rounds by up to half an ulp of a value near 1: recover that rounding error
    // exactly ((1 − w) − z/2, both steps exact) and fold it into the small terms. The d·r
    // the tail of r would add is below 0.4 ulp and left out.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + mul_add(z2, pc, (1.0 - w) - hz);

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

/// `sincos_inline` of four values at once, operation for operation (so lane by lane the same
/// bits as the scalar form in the same build). The intrinsics need AVX2 and FMA, which the
/// `cfg` checks at compile time; that makes the `unsafe` block sound.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
))]
#[inline(always)]
fn sincos_x4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    use core::arch::x86_64::*;
    unsafe {
        let all = |a: f64| _mm256_set1_pd(a);
        let fma = |a, b, c| _mm256_fmadd_pd(a, b, c);
        // −k·b + c
        let fnma = |k, b, c| _mm256_fnmadd_pd(k, b, c);
        let x = _mm256_loadu_pd(x.as_ptr());
        let shifted = fma(x, all(core::f64::consts::FRAC_2_PI), all(SHIFT));
        let k = _mm256_sub_pd(shifted, all(SHIFT));
        let t = fnma(k, all(P2), fnma(k, all(P1), x));
        let r = fnma(k, all(P3), t);
        let d = fnma(k, all(P3), _mm256_sub_pd(t, r));

        let z = _mm256_mul_pd(r, r);
        let z2 = _mm256_mul_pd(z, z);
        let ps = fma(
            z2,
            fma(z2, fma(all(S5), z, all(S4)), fma(all(S3), z, all(S2))),
            fma(all(S1), z, all(S0)),
        );
        let pc = fma(
            z2,
            fma(z2, fma(all(C6), z, all(C5)), fma(all(C4), z, all(C3))),
            fma(all(C2), z, all(C1)),
        );
        let s = _mm256_add_pd(r, fma(_mm256_mul_pd(r, z), ps, d));
        let hz = _mm256_mul_pd(all(0.5), z);
        let w = _mm256_sub_pd(all(1.0), hz);
        let tail = _mm256_sub_pd(_mm256_sub_pd(all(1.0), w), hz);
        let c = _mm256_add_pd(w, fma(z2, pc, tail));

        let sign = _mm256_set1_epi64x(SIGN as i64);
        let bits = |v| _mm256_castpd_si256(v);
        let sb = _mm256_or_si256(bits(s), _mm256_and_si256(bits(r), sign));
        let cb = bits(c);
        let q = bits(shifted);
        let swap = _mm256_sub_epi64(
            _mm256_setzero_si256(),
            _mm256_and_si256(q, _mm256_set1_epi64x(1)),
        );
        let exchange = _mm256_and_si256(_mm256_xor_si256(sb, cb), swap);
        let flip = _mm256_slli_epi64::<62>(q);
        let flip_cos = _mm256_add_epi64(flip, _mm256_set1_epi64x(1 << 62));
        let sin_x = _mm256_xor_si256(_mm256_xor_si256(sb, exchange), _mm256_and_si256(flip, sign));
        let cos_x = _mm256_xor_si256(
            _mm256_xor_si256(cb, exchange),
            _mm256_and_si256(flip_cos, sign),
        );
        let (mut sin_out, mut cos_out) = ([0.0; 4], [0.0; 4]);
        _mm256_storeu_pd(sin_out.as_mut_ptr(), _mm256_castsi256_pd(sin_x));
        _mm256_storeu_pd(cos_out.as_mut_ptr(), _mm256_castsi256_pd(cos_x));
        (sin_out, cos_out)
    }
}

/// `(sin x, cos x)` in single precision, computed in `f32` and 32-bit integers only (a
/// Cortex-M4F has no double-precision hardware), without branches on the quadrant.
///
/// For `|x| < 2^14`, a Cody–Waite reduction to within about one ulp of the exact values (plus
/// an absolute term below `4e-10` from the reduction, which only shows next to the zeros of
/// sin and cos): 14 multiplications and 18 additions. For larger finite `|x|`, an exact
/// reduction by the bits of 2/π (`reduce_large_f32`), then the same polynomials: within the
/// same bounds, in a fixed number of instructions. Infinities and NaN give NaN on the first
/// path (`∞ · 2/π − ∞` is NaN).
#[inline]
pub(crate) fn sincosf(x: f32) -> (f32, f32) {
    let magnitude = x.to_bits() & !SIGN_F32;
    if (INLINE_LIMIT_F32..INFINITY_F32).contains(&magnitude) {
        let (r, d, q) = reduce_large_f32(x);
        return sincosf_finish(r, d, q);
    }
    sincosf_inline(x)
}

/// `sincosf` of every element, as `sincos_all`. Always inlined: on a core without
/// out-of-order execution the call, its frame and the round trip of the results through
/// memory cost more than the code it repeats (the slow path stays out of line).
#[inline(always)]
pub(crate) fn sincosf_all<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    let largest = x.iter().fold(0, |m, v| m.max(v.to_bits() & !(1 << 31)));
    if largest >= INLINE_LIMIT_F32 {
        return sincosf_each(x);
    }
    sincosf_lanes(x)
}

/// `sincosf_inline` of every element, eight at a time in 256-bit registers.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
))]
#[inline(always)]
fn sincosf_lanes<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    in_groups(x, sincosf_x8)
}

/// `sincosf_inline` of every element, in a loop.
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
)))]
#[inline(always)]
fn sincosf_lanes<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    each(x, sincosf_inline)
}

/// `sincosf_all` with an element out of the inline range (or a NaN or an infinity), out of
/// line as `sincos_each`.
#[cold]
#[inline(never)]
fn sincosf_each<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    each(x, sincosf)
}

/// |x| < 2^14 (these bits) keeps |k| ≤ 10 431 < 2^14, what the exact products k·P1 and k·P2
/// need.
const INLINE_LIMIT_F32: u32 = 0x4680_0000;
/// The bits of +∞: at and above them (with the sign cleared), infinities and NaN.
const INFINITY_F32: u32 = 0x7f80_0000;

const SIGN_F32: u32 = 1 << 31;
// 1.5·2^23, for the same rounding to an integer as in `sincos`.
const SHIFT_F32: f32 = 12_582_912.0;
// π/2 = P1 + P2 + P3 + 5.4e-15, P1 and P2 truncated, P3 rounded: P1 a multiple of 2^-9
// (8 bits), P2 a multiple of 2^-21 (9 bits), so for |k| < 2^14 the products fit in 24
// bits and x − k·P1 − k·P2 is a multiple of 2^-24 below 1, exact. k·P3 (below 5.2e-3,
// within 2.4e-10) and the remainder of π/2 times k (below 9e-11) are the reduction's
// error.
// Bits: 0x3fc90000, 0x39fd8000, 0x34a8885a.
const P1_F32: f32 = 1.570_312_5;
const P2_F32: f32 = 4.835_128_8e-4;
const P3_F32: f32 = 3.139_164_7e-7;
// Fitted as in `sincos`, over 0 ≤ z ≤ 0.788² (the product x·2/π in f32 can pick the
// neighbouring k within 1.1e-3 of a half-integer: |r| ≤ 0.7872), rounded to f32.
// Relative error: 4.3e-9 (sin), 1.3e-10 (cos), against the 6e-8 of the final rounding;
// one degree less in cos gives 4.0e-8.
const S0_F32: f32 = -0.166_666_54;
const S1_F32: f32 = 8.332_106e-3;
const S2_F32: f32 = -1.950_778_7e-4;
const C1_F32: f32 = 4.166_664_6e-2;
const C2_F32: f32 = -1.388_730_7e-3;
const C3_F32: f32 = 2.443_184_2e-5;

/// `sincosf` for `|x| < 2^14`: the evaluation of `sincos_inline`, for the reasons given
/// there, in `f32`.
#[inline(always)]
fn sincosf_inline(x: f32) -> (f32, f32) {
    let shifted = mul_addf(x, core::f32::consts::FRAC_2_PI, SHIFT_F32);
    let k = shifted - SHIFT_F32;
    let q = shifted.to_bits();
    let t = mul_addf(-k, P2_F32, mul_addf(-k, P1_F32, x));
    let r = mul_addf(-k, P3_F32, t);
    let d = mul_addf(-k, P3_F32, t - r);
    sincosf_finish(r, d, q)
}

/// `(sin x, cos x)` from the reduced argument `r + d` (`|r + d| ≤ 0.788`, `d` the tail of
/// `r`) and the quadrant `q` (its two low bits).
#[inline(always)]
fn sincosf_finish(r: f32, d: f32, q: u32) -> (f32, f32) {
    let z = r * r;
    let z2 = z * z;
    let ps = mul_addf(z2, S2_F32, mul_addf(S1_F32, z, S0_F32));
    let pc = mul_addf(z2, C3_F32, mul_addf(C2_F32, z, C1_F32));
    let s = r + mul_addf(r * z, ps, d);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + mul_addf(z2, pc, (1.0 - w) - hz);

    let sb = s.to_bits() | (r.to_bits() & SIGN_F32);
    let cb = c.to_bits();
    let swap = 0u32.wrapping_sub(q & 1);
    let exchange = (sb ^ cb) & swap;
    let flip = q << 30;
    let sin_x = (sb ^ exchange) ^ (flip & SIGN_F32);
    let cos_x = (cb ^ exchange) ^ (flip.wrapping_add(1 << 30) & SIGN_F32);
    (f32::from_bits(sin_x), f32::from_bits(cos_x))
}

// The bits of 2/π after the binary point, 32 to a word, behind one word of zeros (the
// window of a small exponent starts before the point), computed for this kernel by Machin's
// formula in integer arithmetic. Word i + 1 holds the bits of weight 2^-(32i+1) down to
// 2^-(32i+32).
pub(crate) const TWO_OVER_PI_BITS: [u32; 8] = [
    0x0000_0000,
    0xa2f9_836e,
    0x4e44_1529,
    0xfc27_57d1,
    0xf534_ddc0,
    0xdb62_9599,
    0x3c43_9041,
    0xfe51_63ab,
];
// π/2 = PIO2_HI + PIO2_LO + 2.6e-12, PIO2_HI truncated to 8 significant bits (so that its
// products with 12-bit integers are exact), PIO2_LO rounded.
// Bits: 0x3fc90000, 0x39fdaa22.
const PIO2_HI_F32: f32 = 1.570_312_5;
const PIO2_LO_F32: f32 = 4.838_268e-4;

/// The reduction of a finite `|x| ≥ 2^14` (Payne–Hanek): `x = (q + v)·π/2` with `q` an
/// integer (its two low bits returned) and `|v| ≤ 1/2`, returned as `r + d = v·π/2`.
///
/// `|x| = m·2^(e−150)` with `m` the 24-bit significand; only the bits of 2/π from weight
/// 2^(151−e) on matter (the ones before give multiples of 4 in `x·2/π`), so a 96-bit window
/// of them times `m`, three 32×32-bit products, gives `x·2/π mod 4` to 2^-62 (the bits
/// beyond the window are worth below 2^-70). Rounded to the nearest integer, the fraction
/// is normalised in integers and converted in three exact pieces, each multiplied by the
/// two-part π/2: `r + d` is within 2^-31 relative of `v·π/2`, and that holds however close
/// `x` falls to a multiple of π/2. No branch and no table lookup that depends on more than
/// the exponent.
#[inline(never)]
fn reduce_large_f32(x: f32) -> (f32, f32, u32) {
    let bits = x.to_bits();
    let m = u64::from((bits & 0x007f_ffff) | 0x0080_0000);
    // the window starts at bit `o` of the table: bit 32 is the first after the point, and
    // the first bit needed has weight 2^-(e−151)
    let o = ((bits >> 23) & 0xff).wrapping_sub(120);
    let (w, shift) = ((o >> 5) as usize, o & 31);
    let word = |j: usize| {
        let hi = TWO_OVER_PI_BITS[(w + j) & 7];
        let lo = TWO_OVER_PI_BITS[(w + j + 1) & 7];
        // `lo >> (32 − shift)`, which is 0 for shift = 0
        (hi << shift) | ((lo >> 1) >> (31 - shift))
    };
    let p0 = m * u64::from(word(2));
    let p1 = m * u64::from(word(1)) + (p0 >> 32);
    let p2 = m * u64::from(word(0)) + (p1 >> 32);
    // x·2/π mod 4 = (p2 mod 2^32, p1 mod 2^32) · 2^-62: two integer bits, 62 of fraction
    let top = p2 as u32;
    let fraction = ((u64::from(top) << 32) | (p1 & 0xffff_ffff)) << 2;
    // rounded to the nearest integer: a fraction of 1/2 or more counts from the next one
    let q = (top >> 30).wrapping_add((fraction >> 63) as u32);
    let v = fraction as i64;
    let a = v.unsigned_abs();
    let n = a.leading_zeros();
    let top_bits = (a.wrapping_shl(n) >> 32) as u32;
    // |v|·2^64 = top_bits·2^(32 − n), less than one unit of top_bits' last place; three
    // pieces of at most 12 significant bits each, exact in f32
    let u1 = (top_bits & 0xfff0_0000) as f32;
    let u2 = (top_bits & 0x000f_ff00) as f32;
    let u3 = (top_bits & 0x0000_00ff) as f32;
    let head = u1 * PIO2_HI_F32;
    let rest = mul_addf(
        u2,
        PIO2_HI_F32,
        mul_addf(
            u1,
            PIO2_LO_F32,
            mul_addf(u2, PIO2_LO_F32, u3 * core::f32::consts::FRAC_PI_2),
        ),
    );
    let r = head + rest;
    let d = (head - r) + rest;
    // 2^(−32 − n), n ≤ 64: a normal f32
    let scale = f32::from_bits((95 - n) << 23);
    // the sign of the remainder, and of x: x < 0 reduces as −|x| = (−q − v)·π/2
    let x_negative = bits >> 31;
    let negative = ((v >> 63) as u32 & 1) ^ x_negative;
    let sign = negative << 31;
    let r = f32::from_bits((r * scale).to_bits() ^ sign);
    let d = f32::from_bits((d * scale).to_bits() ^ sign);
    let flip = 0u32.wrapping_sub(x_negative);
    (r, d, (q ^ flip).wrapping_sub(flip))
}

/// `sincosf_inline` of eight values at once, operation for operation, as `sincos_x4`.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx2"
))]
#[inline(always)]
fn sincosf_x8(x: [f32; 8]) -> ([f32; 8], [f32; 8]) {
    use core::arch::x86_64::*;
    unsafe {
        let all = |a: f32| _mm256_set1_ps(a);
        let fma = |a, b, c| _mm256_fmadd_ps(a, b, c);
        // −k·b + c
        let fnma = |k, b, c| _mm256_fnmadd_ps(k, b, c);
        let x = _mm256_loadu_ps(x.as_ptr());
        let shifted = fma(x, all(core::f32::consts::FRAC_2_PI), all(SHIFT_F32));
        let k = _mm256_sub_ps(shifted, all(SHIFT_F32));
        let t = fnma(k, all(P2_F32), fnma(k, all(P1_F32), x));
        let r = fnma(k, all(P3_F32), t);
        let d = fnma(k, all(P3_F32), _mm256_sub_ps(t, r));

        let z = _mm256_mul_ps(r, r);
        let z2 = _mm256_mul_ps(z, z);
        let ps = fma(z2, all(S2_F32), fma(all(S1_F32), z, all(S0_F32)));
        let pc = fma(z2, all(C3_F32), fma(all(C2_F32), z, all(C1_F32)));
        let s = _mm256_add_ps(r, fma(_mm256_mul_ps(r, z), ps, d));
        let hz = _mm256_mul_ps(all(0.5), z);
        let w = _mm256_sub_ps(all(1.0), hz);
        let tail = _mm256_sub_ps(_mm256_sub_ps(all(1.0), w), hz);
        let c = _mm256_add_ps(w, fma(z2, pc, tail));

        let sign = _mm256_set1_epi32(SIGN_F32 as i32);
        let bits = |v| _mm256_castps_si256(v);
        let sb = _mm256_or_si256(bits(s), _mm256_and_si256(bits(r), sign));
        let cb = bits(c);
        let q = bits(shifted);
        let swap = _mm256_sub_epi32(
            _mm256_setzero_si256(),
            _mm256_and_si256(q, _mm256_set1_epi32(1)),
        );
        let exchange = _mm256_and_si256(_mm256_xor_si256(sb, cb), swap);
        let flip = _mm256_slli_epi32::<30>(q);
        let flip_cos = _mm256_add_epi32(flip, _mm256_set1_epi32(1 << 30));
        let sin_x = _mm256_xor_si256(_mm256_xor_si256(sb, exchange), _mm256_and_si256(flip, sign));
        let cos_x = _mm256_xor_si256(
            _mm256_xor_si256(cb, exchange),
            _mm256_and_si256(flip_cos, sign),
        );
        let (mut sin_out, mut cos_out) = ([0.0; 8], [0.0; 8]);
        _mm256_storeu_ps(sin_out.as_mut_ptr(), _mm256_castsi256_ps(sin_x));
        _mm256_storeu_ps(cos_out.as_mut_ptr(), _mm256_castsi256_ps(cos_x));
        (sin_out, cos_out)
    }
}

/// `a·b + c`, rounded once: the build targets a CPU with fused multiply-add (x86-64 with the
/// `fma` target feature, e.g. `-C target-cpu=native` on any x86-64 since 2013). Rust does
/// not contract `a * b + c` on its own, and `f64::mul_add` is not in `core`; the intrinsic's
/// one requirement, the CPU feature, is what the `cfg` checks at compile time, which makes
/// the `unsafe` block sound.
#[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
#[inline(always)]
pub(crate) fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    use core::arch::x86_64::{_mm_cvtsd_f64, _mm_fmadd_sd, _mm_set_sd};
    unsafe { _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c))) }
}

/// `a·b + c`, on a target without fused multiply-add.
#[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
#[inline(always)]
pub(crate) fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    a * b + c
}

/// `a·b + c` in single precision, rounded once, as `mul_add`.
#[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
#[inline(always)]
pub(crate) fn mul_addf(a: f32, b: f32, c: f32) -> f32 {
    use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};
    unsafe { _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c))) }
}

/// `a·b + c` in single precision, on a target without fused multiply-add.
#[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
#[inline(always)]
pub(crate) fn mul_addf(a: f32, b: f32, c: f32) -> f32 {
    a * b + c
}
