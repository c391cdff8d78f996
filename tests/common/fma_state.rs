/// Uniform numbers in [−1, 1) from a xorshift generator seeded by `seed`.
#[allow(dead_code)]
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The states of `fma_build.rs`, included by the test and by its probe.
#[allow(dead_code)]
pub fn state(k: usize) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let mut next = uniform((k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut v = || -> [f64; 6] { core::array::from_fn(|_| 2.0 * next()) };
    (v(), v(), v())
}

/// Seven angles for the kernel check of `fma_build.rs`: most within a few turns, where
/// joints are, some up to the kernel's inline limit 2^20 and, one set in a hundred, one far
/// beyond it (the out-of-line path).
#[allow(dead_code)]
pub fn angles(k: usize) -> [f64; 7] {
    let mut next = uniform((k as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    let scale = match k % 10 {
        0 => 1_048_575.0,
        1 => 1e3,
        _ => 20.0,
    };
    let mut out: [f64; 7] = core::array::from_fn(|_| next() * scale);
    if k % 100 == 7 {
        out[3] = 1e22 * next();
    }
    out
}
