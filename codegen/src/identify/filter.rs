//! The zero-phase low-pass filter applied to the positions (and velocities) before they are
//! differentiated, and to the regressor and torques before decimation: a 4th-order
//! Butterworth filter run forward then backward, with odd-reflection padding at both ends.

use biquad::{Coefficients, Type};

use crate::error::Error;

/// The position filter's default cut-off (Hz), used unless it exceeds
/// [`MAX_DEFAULT_CUTOFF_RATIO`] of the sample rate.
///
/// Gautier's rule puts the cut-off at 5 to 10 times the bandwidth of the motion (of the
/// position loop); identification motions of arm robots have a bandwidth of a few hertz,
/// so 20 Hz keeps them undistorted (the gain at 2 Hz is 1 − 10⁻⁸) while it removes the
/// encoder quantisation and the noise that differentiating would amplify.
pub const DEFAULT_CUTOFF_HZ: f64 = 20.0;

/// The default cut-off never exceeds this fraction of the sample rate (a slow recording
/// gets `0.4 fs`, where the filter still rejects what lies near the Nyquist frequency).
pub const MAX_DEFAULT_CUTOFF_RATIO: f64 = 0.4;

/// The padding added at each end, and the samples dropped at each end after filtering, as
/// a number of periods of the cut-off frequency: `ceil(5 fs / fc)` samples.
///
/// The slowest pole pair of the 4th-order Butterworth filter decays as
/// `exp(−cos(3π/8) 2π fc t)`, so an end effect is attenuated by `exp(−2.4 × 5) ≈ 6·10⁻⁶`
/// after five periods. The reflection keeps the value and the slope continuous at the end
/// but flips the curvature, which the filter smears over that range: dropping it keeps the
/// accelerations free of the end effect.
pub const PADDING_PERIODS: f64 = 5.0;

/// The two quality factors of a 4th-order Butterworth filter as two biquads: the poles sit
/// at `π/8` and `3π/8` from the negative real axis, and a pole pair at angle `θ` has
/// `Q = 1 / (2 cos θ)`.
fn butterworth_q() -> [f64; 2] {
    use std::f64::consts::PI;
    [
        1.0 / (2.0 * (PI / 8.0).cos()),
        1.0 / (2.0 * (3.0 * PI / 8.0).cos()),
    ]
}

/// What the caller may choose of the filtering: each `None` takes the documented default,
/// and [`Identification`](super::Identification) reports the value used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterOptions {
    /// The position filter's cut-off (Hz), in `(0, fs/2)`; default
    /// [`default_cutoff_hz`]`(fs)`.
    pub cutoff_hz: Option<f64>,
    /// The decimation factor `D ≥ 1` (keep every `D`-th sample after filtering the
    /// regressor and torques); default: see [`default_decimation`](super::default_decimation).
    pub decimation: Option<usize>,
}

impl FilterOptions {
    /// The position filter's cut-off at `sample_rate`: the option, checked, or the default.
    pub fn cutoff_at(&self, sample_rate: f64) -> Result<f64, Error> {
        match self.cutoff_hz {
            None => Ok(default_cutoff_hz(sample_rate)),
            Some(fc) if fc.is_finite() && fc > 0.0 && fc < 0.5 * sample_rate => Ok(fc),
            Some(fc) => Err(Error::option(
                "cutoff_hz",
                format!(
                    "{fc} Hz is not in (0, {}) Hz: the cut-off must be positive and below half \
                     the sample rate of {} Hz",
                    0.5 * sample_rate,
                    sample_rate
                ),
            )),
        }
    }
}

/// The default cut-off at `sample_rate`: [`DEFAULT_CUTOFF_HZ`], at most
/// [`MAX_DEFAULT_CUTOFF_RATIO`]` × sample_rate`.
pub fn default_cutoff_hz(sample_rate: f64) -> f64 {
    DEFAULT_CUTOFF_HZ.min(MAX_DEFAULT_CUTOFF_RATIO * sample_rate)
}

/// A 4th-order Butterworth low-pass filter applied forward and backward.
///
/// The two passes square the magnitude and cancel the phase: the gain at a frequency `f` is
/// `1 / (1 + (tan(π f/fs) / tan(π fc/fs))⁸)`, one half (−6 dB) at the cut-off `fc`, and
/// there is no delay. Each pass starts in the steady state of its first input, after
/// [`padding`](Self::padding) samples of odd reflection (`2 x₀ − x_k`) at each end.
#[derive(Debug, Clone, Copy)]
pub struct ZeroPhaseLowPass {
    sections: [Coefficients<f64>; 2],
    // read by the unit tests' checks of the response
    #[cfg_attr(not(test), allow(dead_code))]
    cutoff_hz: f64,
    #[cfg_attr(not(test), allow(dead_code))]
    sample_rate: f64,
    padding: usize,
}

impl ZeroPhaseLowPass {
    /// The filter with cut-off `cutoff_hz` for samples at `sample_rate` (Hz); the cut-off
    /// must be in `(0, sample_rate / 2)`.
    pub fn new(cutoff_hz: f64, sample_rate: f64) -> Result<ZeroPhaseLowPass, Error> {
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            return Err(Error::option(
                "sample rate",
                format!("{sample_rate} Hz is not a positive number"),
            ));
        }
        let invalid = || {
            Error::option(
                "cutoff_hz",
                format!(
                    "{cutoff_hz} Hz is not in (0, {}) Hz, below half the sample rate",
                    0.5 * sample_rate
                ),
            )
        };
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate) {
            return Err(invalid());
        }
        let normalized = cutoff_hz / (0.5 * sample_rate);
        let [q0, q1] = butterworth_q();
        let section = |q| Coefficients::from_normalized_params(Type::LowPass, normalized, q);
        let (Ok(s0), Ok(s1)) = (section(q0), section(q1)) else {
            return Err(invalid());
        };
        // a ratio that is a whole number up to rounding (5 fs / (0.1 fs)) stays that number
        let periods = (PADDING_PERIODS * sample_rate / cutoff_hz * (1.0 - 1e-12)).ceil();
        // a cut-off far below the sample rate asks for more padding than any data have:
        // saturate rather than overflow (the sample-count check rejects such data)
        let padding = if periods < 1e15 {
            periods as usize
        } else {
            usize::MAX / 4
        };
        Ok(ZeroPhaseLowPass {
            sections: [s0, s1],
            cutoff_hz,
            sample_rate,
            padding,
        })
    }

    /// The cut-off frequency (Hz): where one pass is at −3 dB and the zero-phase filter at
    /// −6 dB (gain ½).
    #[cfg(test)]
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Samples of padding at each end, `ceil(PADDING_PERIODS fs / fc)`: also the number of
    /// samples the identification drops at each end after this filter. A signal shorter
    /// than that is padded by as much as it has (`len − 1`).
    pub fn padding(&self) -> usize {
        self.padding
    }

    /// The zero-phase gain at `f` Hz, from the sections' coefficients.
    #[cfg(test)]
    pub fn gain(&self, f: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f / self.sample_rate;
        self.sections
            .iter()
            .map(|c| {
                let (b_re, b_im) = (
                    c.b0 + c.b1 * w.cos() + c.b2 * (2.0 * w).cos(),
                    c.b1 * w.sin() + c.b2 * (2.0 * w).sin(),
                );
                let (a_re, a_im) = (
                    1.0 + c.a1 * w.cos() + c.a2 * (2.0 * w).cos(),
                    c.a1 * w.sin() + c.a2 * (2.0 * w).sin(),
                );
                (b_re * b_re + b_im * b_im) / (a_re * a_re + a_im * a_im)
            })
            .product()
    }

    /// How much the filter scales the standard deviation of white noise: `√(Σ h_k²)` over
    /// the zero-phase impulse response (away from the ends). The residual σ that the
    /// identification estimates after the decimation filter is the torque noise's σ times
    /// this.
    #[cfg(test)]
    pub fn noise_gain(&self) -> f64 {
        // (1/π) ∫₀^π gain(ω)² dω, integrated in u = tan(ω/2) / tan(ωc/2), where the
        // pass band is [0, 1] whatever the cut-off and the stop band decays as u⁻¹⁶
        let wc = (std::f64::consts::PI * self.cutoff_hz / self.sample_rate).tan();
        let (upper, steps) = (12.0_f64, 24_000);
        let du = upper / steps as f64;
        let integrand = |u: f64| {
            let w = 2.0 * (wc * u).atan();
            let g = self.gain(w * self.sample_rate / (2.0 * std::f64::consts::PI));
            2.0 * wc / (1.0 + wc * wc * u * u) * g * g
        };
        // Simpson's rule
        let mut sum = integrand(0.0) + integrand(upper);
        for k in 1..steps {
            sum += integrand(k as f64 * du) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        (sum * du / 3.0 / std::f64::consts::PI).sqrt()
    }

    /// The filtered copy of one signal.
    #[cfg(test)]
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        self.filter_columns(&mut y, 1);
        y
    }

    /// Filters in place the `columns` signals stored sample by sample in `data` (sample
    /// `i` of column `c` at `data[i * columns + c]`), all in one sweep. A trailing partial
    /// sample (when `data.len()` is not a multiple of `columns`) is left as it is.
    pub fn filter_columns(&self, data: &mut [f64], columns: usize) {
        if columns == 0 {
            return;
        }
        let n = data.len() / columns;
        if n == 0 {
            return;
        }
        let pad = self.padding.min(n - 1);
        let len = n + 2 * pad;
        let mut work = vec![0.0; len * columns];
        let (front, rest) = work.split_at_mut(pad * columns);
        let (middle, back) = rest.split_at_mut(n * columns);
        middle.copy_from_slice(&data[..n * columns]);
        let first = &data[..columns];
        let last = &data[(n - 1) * columns..n * columns];
        for k in 0..pad {
            // padded sample k stands for index k − pad: reflect about the first sample
            let mirror = &data[(pad - k) * columns..(pad - k + 1) * columns];
            let row = &mut front[k * columns..(k + 1) * columns];
            for ((y, &x0), &xm) in row.iter_mut().zip(first).zip(mirror) {
                *y = 2.0 * x0 - xm;
            }
            let mirror = &data[(n - 2 - k) * columns..(n - 1 - k) * columns];
            let row = &mut back[k * columns..(k + 1) * columns];
            for ((y, &x0), &xm) in row.iter_mut().zip(last).zip(mirror) {
                *y = 2.0 * x0 - xm;
            }
        }
        let mut state = Cascade::new(self.sections, columns);
        state.run(work.chunks_exact_mut(columns));
        state.run(work.chunks_exact_mut(columns).rev());
        data[..n * columns].copy_from_slice(&work[pad * columns..(pad + n) * columns]);
    }
}

/// The two sections' transposed direct-form II states, one per column, kept as separate
/// arrays so that the sweep over the columns of a sample vectorises.
struct Cascade {
    sections: [Coefficients<f64>; 2],
    s1: [Vec<f64>; 2],
    s2: [Vec<f64>; 2],
}

impl Cascade {
    fn new(sections: [Coefficients<f64>; 2], columns: usize) -> Cascade {
        Cascade {
            sections,
            s1: [vec![0.0; columns], vec![0.0; columns]],
            s2: [vec![0.0; columns], vec![0.0; columns]],
        }
    }

    /// Filters the rows in the order given, in place, starting from the steady state of
    /// the first row (each section has unit DC gain, so for a constant input `u` its output
    /// is `u`, `s1 = (1 − b0) u` and `s2 = (b2 − a2) u`).
    fn run<'a>(&mut self, mut rows: impl Iterator<Item = &'a mut [f64]>) {
        let Some(first) = rows.next() else {
            return;
        };
        for (k, c) in self.sections.iter().enumerate() {
            for ((s1, s2), &u) in self.s1[k].iter_mut().zip(&mut self.s2[k]).zip(&*first) {
                *s1 = (1.0 - c.b0) * u;
                *s2 = (c.b2 - c.a2) * u;
            }
        }
        self.step(first);
        for row in rows {
            self.step(row);
        }
    }

    fn step(&mut self, row: &mut [f64]) {
        for (k, c) in self.sections.iter().enumerate() {
            let (b0, b1, b2, a1, a2) = (c.b0, c.b1, c.b2, c.a1, c.a2);
            for ((s1, s2), x) in self.s1[k].iter_mut().zip(&mut self.s2[k]).zip(&mut *row) {
                let u = *x;
                let y = *s1 + b0 * u;
                *s1 = *s2 + b1 * u - a1 * y;
                *s2 = b2 * u - a2 * y;
                *x = y;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biquad::{Biquad, DirectForm2Transposed};
    use std::f64::consts::PI;

    const FS: f64 = 1.0 / 1.2e-3;

    /// Amplitude and phase of `y ≈ A sin(ω t + φ)` by least squares over `t`.
    fn sine_fit(t: &[f64], y: &[f64], w: f64) -> (f64, f64) {
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (&t, &y) in t.iter().zip(y) {
            let (s, c) = (w * t).sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += y * s;
            yc += y * c;
        }
        let det = ss * cc - sc * sc;
        let a = (ys * cc - yc * sc) / det; // coefficient of sin
        let b = (yc * ss - ys * sc) / det; // coefficient of cos
        (a.hypot(b), b.atan2(a))
    }

    #[test]
    fn quality_factors_are_butterworth() {
        // the product of the two sections' analog responses is 1/(1 + s⁸) on the unit
        // circle: |1 + s/Q + s²|² at s = jΩ, multiplied, is 1 + Ω⁸
        let [q0, q1] = butterworth_q();
        for w in [0.3_f64, 1.0, 1.7, 4.0] {
            let d = |q: f64| (1.0 - w * w).powi(2) + (w / q).powi(2);
            let product: f64 = d(q0) * d(q1);
            assert!((product - (1.0 + w.powi(8))).abs() < 1e-12 * product, "{w}");
        }
    }

    #[test]
    fn gain_is_the_warped_butterworth_squared() {
        let f = ZeroPhaseLowPass::new(20.0, FS).unwrap();
        let wc = (PI * 20.0 / FS).tan();
        for freq in [0.5, 5.0, 15.0, 20.0, 30.0, 100.0, 300.0] {
            let u = (PI * freq / FS).tan() / wc;
            let expected = 1.0 / (1.0 + u.powi(8));
            let got = f.gain(freq);
            assert!(
                (got - expected).abs() < 1e-12,
                "{freq}: {got} vs {expected}"
            );
        }
        assert!((f.gain(20.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn lockstep_sections_match_the_biquad_crate() {
        let f = ZeroPhaseLowPass::new(35.0, FS).unwrap();
        let x: Vec<f64> = (0..500).map(|i| ((i * i) % 17) as f64 - 8.0).collect();
        // one forward pass, from rest, by the crate's own implementation
        let mut a = DirectForm2Transposed::<f64>::new(f.sections[0]);
        let mut b = DirectForm2Transposed::<f64>::new(f.sections[1]);
        let expected: Vec<f64> = x.iter().map(|&u| b.run(a.run(u))).collect();
        let mut got = x.clone();
        let mut c = Cascade::new(f.sections, 1);
        // start from rest: a leading zero row keeps the steady-state start at zero
        got.insert(0, 0.0);
        c.run(got.chunks_exact_mut(1));
        for (g, e) in got[1..].iter().zip(&expected) {
            assert!((g - e).abs() < 1e-12 * (1.0 + e.abs()), "{g} vs {e}");
        }
    }

    #[test]
    fn zero_phase_and_unit_gain_below_the_cutoff() {
        let f = ZeroPhaseLowPass::new(20.0, FS).unwrap();
        let w = 2.0 * PI * 1.5;
        let t: Vec<f64> = (0..10_000).map(|i| i as f64 / FS).collect();
        let x: Vec<f64> = t.iter().map(|&t| (w * t + 0.4).sin()).collect();
        let y = f.filter(&x);
        let p = f.padding();
        let (amp, phase) = sine_fit(&t[p..t.len() - p], &y[p..y.len() - p], w);
        assert!((phase - 0.4).abs() < 1e-6, "phase error {}", phase - 0.4);
        assert!((amp - f.gain(1.5)).abs() < 1e-6, "amplitude {amp}");
        assert!((amp - 1.0).abs() < 1e-6, "amplitude {amp}");
    }

    #[test]
    fn half_gain_at_the_cutoff_and_rejection_above() {
        let f = ZeroPhaseLowPass::new(20.0, FS).unwrap();
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 / FS).collect();
        let p = f.padding();
        for (freq, expected) in [(20.0, 0.5), (60.0, f.gain(60.0))] {
            let w = 2.0 * PI * freq;
            let x: Vec<f64> = t.iter().map(|&t| (w * t).sin()).collect();
            let y = f.filter(&x);
            let (amp, phase) = sine_fit(&t[p..t.len() - p], &y[p..y.len() - p], w);
            assert!(
                (amp - expected).abs() < 1e-6,
                "{freq} Hz: {amp} vs {expected}"
            );
            assert!(phase.abs() < 1e-6, "{freq} Hz: phase {phase}");
        }
        assert!(f.gain(60.0) < 2e-4);
    }

    #[test]
    fn a_line_stays_a_line_and_a_constant_constant() {
        // odd reflection continues a straight line exactly; what is left at the ends is the
        // start of each pass (a steady state for a constant, not for a slope), which has
        // died out `padding` samples further
        let f = ZeroPhaseLowPass::new(10.0, FS).unwrap();
        let p = f.padding();
        let x: Vec<f64> = (0..3 * p).map(|i| 3.0 - 0.01 * i as f64).collect();
        let y = f.filter(&x);
        for (i, (a, b)) in x.iter().zip(&y).enumerate() {
            let tolerance = if i < p || i >= 2 * p { 1e-4 } else { 1e-10 };
            assert!((a - b).abs() < tolerance, "{i}: {a} vs {b}");
        }
        assert_eq!(f.filter(&[2.5]), vec![2.5]);
        assert!(f.filter(&[]).is_empty());
    }

    #[test]
    fn columns_are_filtered_independently() {
        let f = ZeroPhaseLowPass::new(40.0, FS).unwrap();
        let a: Vec<f64> = (0..400).map(|i| (i as f64 * 0.05).sin()).collect();
        let b: Vec<f64> = (0..400).map(|i| ((i % 7) as f64).sqrt()).collect();
        let mut both: Vec<f64> = a.iter().zip(&b).flat_map(|(x, y)| [*x, *y]).collect();
        f.filter_columns(&mut both, 2);
        let (fa, fb) = (f.filter(&a), f.filter(&b));
        for i in 0..400 {
            assert_eq!(both[2 * i], fa[i]);
            assert_eq!(both[2 * i + 1], fb[i]);
        }
    }

    #[test]
    fn noise_gain_is_the_impulse_response_norm() {
        let f = ZeroPhaseLowPass::new(0.4 * FS / 4.0, FS).unwrap();
        let mut x = vec![0.0; 4001];
        x[2000] = 1.0;
        let h = f.filter(&x);
        let norm = h.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(
            (f.noise_gain() - norm).abs() < 1e-6 * norm,
            "{} vs {norm}",
            f.noise_gain()
        );
    }

    #[test]
    fn options_are_checked() {
        let bad = |fc: f64| FilterOptions {
            cutoff_hz: Some(fc),
            decimation: None,
        };
        for fc in [0.0, -1.0, f64::NAN, f64::INFINITY, 0.5 * FS, FS] {
            let e = bad(fc).cutoff_at(FS).unwrap_err();
            assert!(
                matches!(e, Error::Option { ref option, .. } if option == "cutoff_hz"),
                "{e}"
            );
            assert!(ZeroPhaseLowPass::new(fc, FS).is_err());
        }
        assert_eq!(bad(30.0).cutoff_at(FS).unwrap(), 30.0);
        assert_eq!(FilterOptions::default().cutoff_at(FS).unwrap(), 20.0);
        assert_eq!(FilterOptions::default().cutoff_at(25.0).unwrap(), 10.0);
    }
}
