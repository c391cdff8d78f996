/// The states of `fma_build.rs`, included by the test and by its probe.
#[allow(dead_code)]
pub fn state(k: usize) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let mut x = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    let mut v = || -> [f64; 6] { core::array::from_fn(|_| next()) };
    (v(), v(), v())
}
