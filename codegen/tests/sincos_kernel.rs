//! Accuracy of the sine/cosine kernel that generated modules carry
//! (`codegen/src/emit/sincos_kernel.rs`), against `f64::sin`/`f64::cos` of std and, for the
//! `f32` kernel, against the same rounded to `f32`.
//!
//! Every region checks an absolute bound (`2.5e-16` in `f64`, `1.5e-7` in `f32`) and a bound
//! in units in the last place of the reference plus a tiny absolute term (what the reduction
//! leaves near the zeros of sin and cos, where the result itself is tiny); in `f32` also the
//! error in ulps against the unrounded `f64` value, the kernel's own error. The worst errors
//! found are printed with
//! `cargo test --release -p dynsimp-codegen --test sincos_kernel -- --nocapture`.

#[allow(dead_code)]
#[path = "../src/emit/sincos_kernel.rs"]
mod kernel;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Absolute error allowed everywhere below the fallback threshold.
const ABS_F64: f64 = 2.5e-16;
const ABS_F32: f64 = 1.5e-7;
/// Distance allowed from the (itself rounded) reference, in its ulps, beyond the absolute
/// term of the argument reduction: the kernel and the reference never differ by more than
/// one ulp. A kernel error above 1.5 ulp would show as 2.
const ULPS_F64: f64 = 1.0;
const TINY_F64: f64 = 1e-25;
const ULPS_F32: f64 = 1.0;
const TINY_F32: f64 = 1e-9;
/// Error of the `f32` kernel against the exact value (the `f64` one), in ulps.
const EXACT_ULPS_F32: f64 = 1.15;
/// `|sin² + cos² − 1|`, computed in `f64`.
const PYTHAGORAS_F64: f64 = 5e-16;
const PYTHAGORAS_F32: f64 = 3e-7;

const LIMIT_F64: f64 = 1_048_576.0; // 2^20
const LIMIT_F32: f32 = 16_384.0; // 2^14

fn ulp64(v: f64) -> f64 {
    let a = v.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

fn ulp32(v: f32) -> f64 {
    let a = v.abs();
    (f32::from_bits(a.to_bits() + 1) - a) as f64
}

/// Worst absolute error and worst error in ulps (beyond the tiny absolute term) of a region.
#[derive(Default)]
struct Worst {
    abs: f64,
    abs_at: f64,
    ulps: f64,
    ulps_at: f64,
    /// Only measured in `f32`: the error in ulps against the unrounded reference.
    exact_ulps: f64,
    exact_at: f64,
    pythagoras: f64,
    points: usize,
}

impl Worst {
    fn add(&mut self, x: f64, got: f64, want: f64, ulp: f64, tiny: f64) {
        assert!(got.is_finite(), "non-finite result {got} at x = {x:e}");
        let e = (got - want).abs();
        if e > self.abs {
            self.abs = e;
            self.abs_at = x;
        }
        let u = (e - tiny).max(0.0) / ulp;
        if u > self.ulps {
            self.ulps = u;
            self.ulps_at = x;
        }
    }

    fn add_exact(&mut self, x: f64, got: f32, exact: f64) {
        let u = ((got as f64 - exact).abs() - TINY_F32).max(0.0) / ulp32(exact as f32);
        if u > self.exact_ulps {
            self.exact_ulps = u;
            self.exact_at = x;
        }
    }

    fn check(&self, name: &str, abs: f64, ulps: f64) {
        eprintln!(
            "{name:<44} {:>8} points: max |err| {:.3e} (x = {:.17e}), max {:.3} ulp (x = {:.17e})",
            self.points, self.abs, self.abs_at, self.ulps, self.ulps_at
        );
        assert!(
            self.points > 0,
            "{name}: no point checked, the region is empty"
        );
        assert!(
            self.abs <= abs,
            "{name}: |err| {:e} at x = {:e} exceeds {abs:e}",
            self.abs,
            self.abs_at
        );
        assert!(
            self.ulps <= ulps,
            "{name}: {} ulp at x = {:e} exceeds {ulps} ulp",
            self.ulps,
            self.ulps_at
        );
    }
}

/// Errors of the `f64` kernel at the points `xs`, sine and cosine separately.
fn measure64(xs: impl IntoIterator<Item = f64>) -> (Worst, Worst) {
    let (mut ws, mut wc) = (Worst::default(), Worst::default());
    for x in xs {
        assert!(x.abs() < LIMIT_F64, "{x:e} is outside the inline path");
        let (s, c) = kernel::sincos(x);
        let (rs, rc) = (x.sin(), x.cos());
        ws.add(x, s, rs, ulp64(rs), TINY_F64);
        wc.add(x, c, rc, ulp64(rc), TINY_F64);
        let p = (s * s + c * c - 1.0).abs();
        ws.pythagoras = ws.pythagoras.max(p);
        ws.points += 1;
        wc.points += 1;
    }
    (ws, wc)
}

fn measure32(xs: impl IntoIterator<Item = f32>) -> (Worst, Worst) {
    let (mut ws, mut wc) = (Worst::default(), Worst::default());
    for x in xs {
        assert!(x.abs() < LIMIT_F32, "{x:e} is outside the inline path");
        let (s, c) = kernel::sincosf(x);
        let xd = x as f64;
        let (rs, rc) = (xd.sin() as f32, xd.cos() as f32);
        ws.add(xd, s as f64, rs as f64, ulp32(rs), TINY_F32);
        wc.add(xd, c as f64, rc as f64, ulp32(rc), TINY_F32);
        ws.add_exact(xd, s, xd.sin());
        wc.add_exact(xd, c, xd.cos());
        let (s, c) = (s as f64, c as f64);
        let p = (s * s + c * c - 1.0).abs();
        ws.pythagoras = ws.pythagoras.max(p);
        ws.points += 1;
        wc.points += 1;
    }
    (ws, wc)
}

fn check64(name: &str, (ws, wc): (Worst, Worst)) {
    ws.check(&format!("f64 sin, {name}"), ABS_F64, ULPS_F64);
    wc.check(&format!("f64 cos, {name}"), ABS_F64, ULPS_F64);
    eprintln!("f64 {name}: max |sin² + cos² − 1| {:.3e}", ws.pythagoras);
    assert!(
        ws.pythagoras <= PYTHAGORAS_F64,
        "f64 {name}: |sin² + cos² − 1| = {:e}",
        ws.pythagoras
    );
}

/// The f32 forms' rounding analysis charges each `sincosf` `F32_SINCOS_ERROR` against the
/// exact value: what these tests hold the kernel to (against the rounded f64 value, plus the
/// half ulp of that rounding) must not exceed it.
#[test]
fn f32_error_charged_by_the_rounding_analysis_covers_the_kernel() {
    let half_ulp_below_one = f64::from(f32::EPSILON) / 2.0;
    assert!(ABS_F32 + half_ulp_below_one <= dynsimp_codegen::emit::F32_SINCOS_ERROR);
}

fn check32(name: &str, (ws, wc): (Worst, Worst)) {
    ws.check(&format!("f32 sin, {name}"), ABS_F32, ULPS_F32);
    wc.check(&format!("f32 cos, {name}"), ABS_F32, ULPS_F32);
    for (w, f) in [(&ws, "sin"), (&wc, "cos")] {
        eprintln!(
            "f32 {f}, {name}: max error against the exact value {:.3} ulp (x = {:.9e})",
            w.exact_ulps, w.exact_at
        );
        assert!(
            w.exact_ulps <= EXACT_ULPS_F32,
            "f32 {f}, {name}: {} ulp from the exact value at x = {:e}",
            w.exact_ulps,
            w.exact_at
        );
    }
    eprintln!("f32 {name}: max |sin² + cos² − 1| {:.3e}", ws.pythagoras);
    assert!(
        ws.pythagoras <= PYTHAGORAS_F32,
        "f32 {name}: |sin² + cos² − 1| = {:e}",
        ws.pythagoras
    );
}

#[test]
fn f64_dense_sweep() {
    const N: usize = 2_000_000;
    let step = 8.0 * PI / N as f64;
    check64(
        "sweep [-4π, 4π]",
        measure64((0..=N).map(|i| -4.0 * PI + i as f64 * step)),
    );
}

#[test]
fn f64_random() {
    let mut rng = StdRng::seed_from_u64(0x5eed_0064);
    let xs: Vec<f64> = (0..1_000_000).map(|_| rng.gen_range(-1e5..1e5)).collect();
    check64("random [-1e5, 1e5]", measure64(xs));
    // the rest of the inline range, up to the fallback threshold
    let xs: Vec<f64> = (0..200_000)
        .map(|_| rng.gen_range(-LIMIT_F64..LIMIT_F64))
        .collect();
    check64("random [-2^20, 2^20]", measure64(xs));
    // small angles over many binades
    let xs: Vec<f64> = (0..200_000)
        .map(|_| {
            let m: f64 = rng.gen_range(-1.0..1.0);
            m * 2f64.powi(rng.gen_range(-60..=0))
        })
        .collect();
    check64("random small, |x| ≤ 1, 2^-60..1", measure64(xs));
}

/// `x` and its neighbours: `n` floats on each side and a few small offsets.
fn around64(x: f64, n: u64, out: &mut Vec<f64>) {
    out.push(x);
    let (mut up, mut down) = (x, x);
    for _ in 0..n {
        up = up.next_up();
        down = down.next_down();
        out.push(up);
        out.push(down);
    }
    for d in [1e-12, 1e-9, 1e-6] {
        out.push(x + d);
        out.push(x - d);
    }
}

#[test]
fn f64_quadrant_boundaries() {
    // multiples of π/4 (where k = round(x·2/π) changes) and of π/2 (zeros of sin or cos)
    let mut xs = Vec::new();
    for k in -10_000i32..=10_000 {
        around64(k as f64 * FRAC_PI_4, 6, &mut xs);
    }
    check64("near k·π/4, |k| ≤ 1e4", measure64(xs.iter().copied()));
    // k·π/2 for larger k, with the double nearest to k·π/2 computed by the kernel's own
    // rounding: the zeros of sin and cos, where only the reduction's tiny term is left
    let mut xs = Vec::new();
    let mut rng = StdRng::seed_from_u64(0x5eed_0b0d);
    for _ in 0..20_000 {
        let k: i32 = rng.gen_range(-660_000..=660_000);
        around64(k as f64 * FRAC_PI_2, 3, &mut xs);
    }
    check64("near k·π/2, |k| ≤ 6.6e5", measure64(xs.iter().copied()));
}

#[test]
fn f64_special_values() {
    let (s, c) = kernel::sincos(0.0);
    assert_eq!((s.to_bits(), c), (0.0f64.to_bits(), 1.0));
    let (s, c) = kernel::sincos(-0.0);
    assert_eq!((s.to_bits(), c), ((-0.0f64).to_bits(), 1.0), "sin(-0) = -0");
    // below 1e-8, sin x = x and cos x = 1 after rounding; subnormals included
    for x in [
        1e-300,
        -1e-300,
        5e-324,
        -5e-324,
        f64::MIN_POSITIVE,
        1e-20,
        -3e-9,
    ] {
        let (s, c) = kernel::sincos(x);
        assert_eq!((s, c), (x, 1.0), "x = {x:e}");
        assert_eq!((s, c), (x.sin(), x.cos()), "x = {x:e}");
    }
    for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
        let (s, c) = kernel::sincos(x);
        assert!(s.is_nan() && c.is_nan(), "x = {x}: ({s}, {c})");
    }
    // at and above the threshold: libm itself, bit for bit
    let mut rng = StdRng::seed_from_u64(0x5eed_1a56);
    let mut xs = vec![
        LIMIT_F64,
        LIMIT_F64.next_up(),
        1e6 * PI,
        1e10,
        1e300,
        f64::MAX,
    ];
    xs.extend((0..10_000).map(|_| LIMIT_F64 * 2f64.powf(rng.gen_range(0.0..900.0))));
    for x in xs.iter().flat_map(|&x| [x, -x]) {
        let (s, c) = kernel::sincos(x);
        let (ls, lc) = libm::sincos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (ls.to_bits(), lc.to_bits()),
            "x = {x:e}"
        );
    }
    // just below it: the inline path, still accurate
    let below = LIMIT_F64.next_down();
    check64(
        "just below 2^20",
        measure64([below, -below, below.next_down(), -below.next_down()]),
    );
}

#[test]
fn f32_dense_sweep() {
    const N: usize = 2_000_000;
    let step = 8.0 * PI / N as f64;
    check32(
        "sweep [-4π, 4π]",
        measure32((0..=N).map(|i| (-4.0 * PI + i as f64 * step) as f32)),
    );
}

#[test]
fn f32_random() {
    let mut rng = StdRng::seed_from_u64(0x5eed_0032);
    let xs: Vec<f32> = (0..1_000_000)
        .map(|_| rng.gen_range(-1e4f32..1e4))
        .collect();
    check32("random [-1e4, 1e4]", measure32(xs));
    let xs: Vec<f32> = (0..200_000)
        .map(|_| rng.gen_range(-LIMIT_F32..LIMIT_F32))
        .collect();
    check32("random [-2^14, 2^14]", measure32(xs));
    let xs: Vec<f32> = (0..200_000)
        .map(|_| {
            let m: f32 = rng.gen_range(-1.0..1.0);
            m * 2f32.powi(rng.gen_range(-30..=0))
        })
        .collect();
    check32("random small, |x| ≤ 1, 2^-30..1", measure32(xs));
}

#[test]
fn f32_quadrant_boundaries() {
    let mut xs = Vec::new();
    for k in -10_000i32..=10_000 {
        let x = (k as f64 * FRAC_PI_4) as f32;
        xs.push(x);
        let (mut up, mut down) = (x, x);
        for _ in 0..6 {
            up = up.next_up();
            down = down.next_down();
            xs.push(up);
            xs.push(down);
        }
        for d in [1e-6f32, 1e-4, 1e-2] {
            xs.push(x + d);
            xs.push(x - d);
        }
    }
    check32("near k·π/4, |k| ≤ 1e4", measure32(xs));
}

#[test]
fn f32_special_values() {
    let (s, c) = kernel::sincosf(0.0);
    assert_eq!((s.to_bits(), c), (0.0f32.to_bits(), 1.0));
    let (s, c) = kernel::sincosf(-0.0);
    assert_eq!((s.to_bits(), c), ((-0.0f32).to_bits(), 1.0), "sin(-0) = -0");
    for x in [1e-30f32, -1e-30, 1e-45, -1e-45, f32::MIN_POSITIVE, -1e-4] {
        let (s, c) = kernel::sincosf(x);
        assert_eq!((s, c), (x, 1.0), "x = {x:e}");
    }
    for x in [
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
        f32::from_bits(0x7f80_0001),
        f32::from_bits(0xffc0_1234),
    ] {
        let (s, c) = kernel::sincosf(x);
        assert!(s.is_nan() && c.is_nan(), "x = {x}: ({s}, {c})");
        let (s, c) = kernel::sincosf_all([0.5, x, 1e30]);
        assert!(s[1].is_nan() && c[1].is_nan(), "x = {x} among others");
        assert_eq!(
            (s[0], s[2]),
            (kernel::sincosf(0.5).0, kernel::sincosf(1e30).0)
        );
    }
    let below = LIMIT_F32.next_down();
    check32(
        "just below 2^14",
        measure32([below, -below, below.next_down(), -below.next_down()]),
    );
}

/// The bits of 2/π after the binary point, computed here independently of the kernel's
/// table: π by Machin's formula (π = 16·atan(1/5) − 4·atan(1/239)) in fixed point with
/// `FRACTION_WORDS` 32-bit words after the point, then 2/π by binary long division.
fn two_over_pi_words(count: usize) -> Vec<u32> {
    const FRACTION_WORDS: usize = 12;
    // little-endian words, the last one the integer part
    type Fixed = Vec<u32>;
    fn div_small(a: &mut Fixed, d: u32) {
        let mut rem = 0u64;
        for w in a.iter_mut().rev() {
            let cur = (rem << 32) | u64::from(*w);
            *w = (cur / u64::from(d)) as u32;
            rem = cur % u64::from(d);
        }
    }
    fn add(a: &mut Fixed, b: &Fixed, sign: i64) {
        let mut carry = 0i64;
        for (x, y) in a.iter_mut().zip(b) {
            let v = i64::from(*x) + sign * i64::from(*y) + carry;
            *x = v.rem_euclid(1 << 32) as u32;
            carry = v.div_euclid(1 << 32);
        }
    }
    fn is_zero(a: &Fixed) -> bool {
        a.iter().all(|&w| w == 0)
    }
    let one = |v: u32| {
        let mut f = vec![0u32; FRACTION_WORDS + 1];
        f[FRACTION_WORDS] = v;
        f
    };
    // atan(1/n)·factor = Σ (−1)^k·factor/((2k+1)·n^(2k+1))
    let atan_inv = |n: u32, factor: u32| {
        let mut power = one(factor);
        div_small(&mut power, n);
        let mut sum = one(0);
        let mut k = 0u32;
        while !is_zero(&power) {
            let mut term = power.clone();
            div_small(&mut term, 2 * k + 1);
            add(&mut sum, &term, if k % 2 == 0 { 1 } else { -1 });
            div_small(&mut power, n * n);
            k += 1;
        }
        sum
    };
    let mut pi = atan_inv(5, 16);
    add(&mut pi, &atan_inv(239, 4), -1);
    // 2/π bit by bit: the remainder doubles and loses π where it can
    let greater_eq = |a: &Fixed, b: &Fixed| {
        for (x, y) in a.iter().rev().zip(b.iter().rev()) {
            if x != y {
                return x > y;
            }
        }
        true
    };
    let mut rem = one(2);
    let mut words = vec![0u32; count];
    for i in 0..32 * count {
        let doubled = rem.clone();
        add(&mut rem, &doubled, 1);
        if greater_eq(&rem, &pi) {
            add(&mut rem, &pi, -1);
            words[i / 32] |= 1 << (31 - i % 32);
        }
    }
    words
}

/// `x·2/π mod 4` as a 64-bit fraction of a quarter turn, from `two_over_pi_words`: for the
/// adversarial search, an exact computation of how close `x` falls to a multiple of π/2.
fn distance_to_multiple_of_pi_2(x: f32, bits: &[u32]) -> u64 {
    let b = x.to_bits();
    let m = u128::from((b & 0x007f_ffff) | 0x0080_0000);
    let e = ((b >> 23) & 0xff) as i32;
    // x·2/π = m·2^(e−150)·Σ bit_i·2^-i: the bits i ≥ e − 151 (the ones before give
    // multiples of 4), 96 of them, as an integer times 2^-(start + 95)
    let start = (e - 151).max(1);
    let mut window = 0u128;
    for i in start..start + 96 {
        let i = (i - 1) as usize;
        let bit = (bits[i / 32] >> (31 - i % 32)) & 1;
        window = (window << 1) | u128::from(bit);
    }
    // scaled by 2^(e − 150 − start − 95); the fraction is the low `150 + start + 95 − e` bits
    let point = (150 + start + 95 - e) as u32;
    let product = m * window;
    let fraction = (product & ((1u128 << point) - 1)) << (128 - point);
    let f = (fraction >> 64) as u64;
    f.min(f.wrapping_neg())
}

#[test]
fn two_over_pi_machin_bits_are_sane() {
    // 2/π = 0.63661977236758134…: the first word against f64
    let words = two_over_pi_words(2);
    let approx = f64::from(words[0]) / 2f64.powi(32) + f64::from(words[1]) / 2f64.powi(64);
    assert!((approx - 2.0 / PI).abs() < 1e-16, "{approx}");
}

/// Errors of the `f32` kernel beyond the Cody–Waite range, against `f64` `sin`/`cos` of the
/// same (exact) argument, whose reduction is exact for every double: in ulps of the result,
/// with no absolute allowance (the exact reduction keeps its relative accuracy next to the
/// zeros of sin and cos).
fn measure32_large(xs: impl IntoIterator<Item = f32>) -> (Worst, Worst) {
    let (mut ws, mut wc) = (Worst::default(), Worst::default());
    for x in xs {
        assert!(
            x.is_finite() && x.abs() >= LIMIT_F32,
            "{x:e} is not on the large path"
        );
        let (s, c) = kernel::sincosf(x);
        let xd = x as f64;
        let (rs, rc) = (xd.sin(), xd.cos());
        ws.add(xd, s as f64, rs as f32 as f64, ulp32(rs as f32), 0.0);
        wc.add(xd, c as f64, rc as f32 as f64, ulp32(rc as f32), 0.0);
        for (w, got, exact) in [(&mut ws, s, rs), (&mut wc, c, rc)] {
            let u = (got as f64 - exact).abs() / ulp32(exact as f32);
            if u > w.exact_ulps {
                w.exact_ulps = u;
                w.exact_at = xd;
            }
        }
        let (s, c) = (s as f64, c as f64);
        ws.pythagoras = ws.pythagoras.max((s * s + c * c - 1.0).abs());
        ws.points += 1;
        wc.points += 1;
    }
    (ws, wc)
}

#[test]
fn f32_kernel_table_is_two_over_pi() {
    let words = two_over_pi_words(7);
    assert_eq!(kernel::TWO_OVER_PI_BITS[0], 0);
    assert_eq!(&kernel::TWO_OVER_PI_BITS[1..], &words[..]);
}

#[test]
fn f32_large_arguments_random_over_every_exponent() {
    let mut rng = StdRng::seed_from_u64(0x5eed_b16a);
    let mut xs = vec![LIMIT_F32, LIMIT_F32.next_up(), 1e5, 1e30, f32::MAX, 3e38];
    for e in 141u32..=254 {
        for _ in 0..3000 {
            let bits = (e << 23) | rng.gen_range(0..1u32 << 23);
            xs.push(f32::from_bits(bits));
        }
    }
    let xs: Vec<f32> = xs.iter().flat_map(|&x| [x, -x]).collect();
    check32("random |x| in [2^14, MAX]", measure32_large(xs));
}

#[test]
fn f32_large_arguments_next_to_multiples_of_pi_2() {
    // per exponent, the significands whose x falls closest to a multiple of π/2, found by an
    // exhaustive search in exact integer arithmetic over a sample of 2^18 significands in
    // each binade (every 32nd), and their neighbours
    let bits = two_over_pi_words(8);
    let mut xs = Vec::new();
    let mut closest = u64::MAX;
    for e in 141u32..=254 {
        let mut best = (u64::MAX, 0u32);
        for m in (0..1u32 << 23).step_by(32) {
            let x = f32::from_bits((e << 23) | m);
            let d = distance_to_multiple_of_pi_2(x, &bits);
            if d < best.0 {
                best = (d, m);
            }
        }
        closest = closest.min(best.0);
        let x = f32::from_bits((e << 23) | best.1);
        for y in [x, x.next_up(), x.next_down()] {
            xs.push(y);
            xs.push(-y);
        }
    }
    eprintln!(
        "closest to a multiple of π/2: {:.3e} of a quarter turn",
        closest as f64 / 2f64.powi(64)
    );
    check32("next to k·π/2, |x| ≥ 2^14", measure32_large(xs));
}

/// `sincos_all` and `sincosf_all` give each element the bits of the scalar kernel, whatever
/// the length (the AVX2 form works in lanes of four or eight, with a short last one) and
/// with an element beyond the inline range among them (the out-of-line path). In a build
/// with FMA and AVX2 (tests/fma_build.rs runs the same comparison there) the arrays take the
/// vector form.
#[test]
fn arrays_equal_the_scalar_kernel_element_by_element() {
    fn check<const N: usize>(rng: &mut StdRng) {
        for round in 0..2000 {
            let mut x: [f64; N] = core::array::from_fn(|_| rng.gen_range(-50.0..50.0));
            if round % 10 == 0 {
                x[round % N] = 1e9 * rng.gen_range(-1.0..1.0);
            }
            let (s, c) = kernel::sincos_all(x);
            for i in 0..N {
                let (si, ci) = kernel::sincos(x[i]);
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    (si.to_bits(), ci.to_bits()),
                    "{x:?}"
                );
            }
            let mut xf: [f32; N] = x.map(|v| v as f32);
            if round % 10 == 5 {
                xf[round % N] = 1e6;
            }
            let (s, c) = kernel::sincosf_all(xf);
            for i in 0..N {
                let (si, ci) = kernel::sincosf(xf[i]);
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    (si.to_bits(), ci.to_bits()),
                    "{xf:?}"
                );
            }
        }
    }
    let mut rng = StdRng::seed_from_u64(41);
    check::<1>(&mut rng);
    check::<4>(&mut rng);
    check::<5>(&mut rng);
    check::<7>(&mut rng);
    check::<9>(&mut rng);
}
