//! Simulated measurements of a known motion: the exact torques of a model plus Gaussian
//! noise, and positions quantised like an encoder's, for testing the identification
//! against parameters that are known.
//!
//! The noise comes from `rand`'s `StdRng` seeded with [`Noise::seed`]: the same seed gives
//! the same measurements with the `rand` version that `Cargo.lock` pins, but `StdRng`'s
//! algorithm may change in another `rand` release, and with it the exact values.

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::data::Measurements;
use super::StateFunction;

/// What the simulated sensors add to the exact signals.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Noise {
    /// Standard deviation of the torque noise, as a fraction of each joint's torque range
    /// (max − min) over the motion: `0.015` for 1.5 %. 0 (or a negative or non-finite
    /// value) adds none.
    pub torque_fraction: f64,
    /// Encoder resolution: positions are rounded to multiples of `2π / counts`. `None` (or
    /// a non-positive or non-finite count) keeps them exact.
    pub encoder_counts_per_rev: Option<f64>,
    /// The seed of the noise generator.
    pub seed: u64,
}

/// Measurements of the motion `t, q, qd, qdd` (per-sample joint vectors, the shortest of
/// the four lengths is used): torques from `torque(q, qd, qdd, out)`, which writes one value
/// per joint into `out` (zeroed), plus the noise; quantised positions; and, when
/// `with_velocities`, the exact velocities (noise-free, not quantised).
pub fn simulate(
    t: &[f64],
    q: &[Vec<f64>],
    qd: &[Vec<f64>],
    qdd: &[Vec<f64>],
    torque: &StateFunction<'_>,
    noise: &Noise,
    with_velocities: bool,
) -> Measurements {
    let n = t.len().min(q.len()).min(qd.len()).min(qdd.len());
    let dof = q.first().map_or(0, Vec::len);
    let mut out = vec![0.0; dof];
    let mut tau: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            out.fill(0.0);
            torque(&q[i], &qd[i], &qdd[i], &mut out);
            out.clone()
        })
        .collect();
    let fraction = noise.torque_fraction;
    if fraction.is_finite() && fraction > 0.0 {
        let sigma: Vec<f64> = (0..dof)
            .map(|j| {
                let (lo, hi) = tau
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v[j]), hi.max(v[j]))
                    });
                if hi >= lo {
                    fraction * (hi - lo)
                } else {
                    0.0
                }
            })
            .collect();
        let mut rng = StdRng::seed_from_u64(noise.seed);
        if let Ok(unit) = Normal::new(0.0, 1.0) {
            for v in &mut tau {
                for (x, s) in v.iter_mut().zip(&sigma) {
                    *x += s * unit.sample(&mut rng);
                }
            }
        }
    }
    let quantum = noise
        .encoder_counts_per_rev
        .filter(|c| c.is_finite() && *c > 0.0)
        .map(|c| 2.0 * std::f64::consts::PI / c);
    let positions = q[..n]
        .iter()
        .map(|v| match quantum {
            Some(step) => v.iter().map(|x| (x / step).round() * step).collect(),
            None => v.clone(),
        })
        .collect();
    Measurements {
        t: t[..n].to_vec(),
        q: positions,
        qd: with_velocities.then(|| qd[..n].to_vec()),
        tau,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Motion = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

    fn motion(n: usize) -> Motion {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let q = t.iter().map(|&t| vec![t.sin(), 0.5 * t]).collect();
        let qd = t.iter().map(|&t| vec![t.cos(), 0.5]).collect();
        let qdd = t.iter().map(|&t| vec![-t.sin(), 0.0]).collect();
        (t, q, qd, qdd)
    }

    fn torque(q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        out[0] = 2.0 * qdd[0] + q[0];
        out[1] = 3.0 * qd[1] + q[1];
    }

    #[test]
    fn exact_without_noise() {
        let (t, q, qd, qdd) = motion(100);
        let m = simulate(&t, &q, &qd, &qdd, &torque, &Noise::default(), true);
        assert_eq!(m.q, q);
        assert_eq!(m.qd.as_ref(), Some(&qd));
        for i in 0..100 {
            let mut out = [0.0; 2];
            torque(&q[i], &qd[i], &qdd[i], &mut out);
            assert_eq!(m.tau[i], out.to_vec());
        }
        assert!(
            simulate(&t, &q, &qd, &qdd, &torque, &Noise::default(), false)
                .qd
                .is_none()
        );
    }

    #[test]
    fn noise_scales_with_the_torque_range_and_the_seed_repeats() {
        let (t, q, qd, qdd) = motion(20_000);
        let noise = Noise {
            torque_fraction: 0.02,
            encoder_counts_per_rev: Some(1000.0),
            seed: 7,
        };
        let m = simulate(&t, &q, &qd, &qdd, &torque, &noise, false);
        let exact = simulate(&t, &q, &qd, &qdd, &torque, &Noise::default(), false);
        for j in 0..2 {
            let range = exact
                .tau
                .iter()
                .map(|v| v[j])
                .fold(f64::NEG_INFINITY, f64::max)
                - exact.tau.iter().map(|v| v[j]).fold(f64::INFINITY, f64::min);
            let e: Vec<f64> = (0..m.len())
                .map(|i| m.tau[i][j] - exact.tau[i][j])
                .collect();
            let mean = e.iter().sum::<f64>() / e.len() as f64;
            let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
            assert!((sd / (0.02 * range) - 1.0).abs() < 0.03, "joint {j}: {sd}");
            assert!(mean.abs() < 0.03 * sd);
        }
        let step = 2.0 * std::f64::consts::PI / 1000.0;
        for (a, b) in m.q.iter().zip(&q) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= 0.5 * step + 1e-15);
                assert!(((x / step) - (x / step).round()).abs() < 1e-9);
            }
        }
        assert_eq!(m, simulate(&t, &q, &qd, &qdd, &torque, &noise, false));
        let other = Noise { seed: 8, ..noise };
        assert_ne!(
            m.tau,
            simulate(&t, &q, &qd, &qdd, &torque, &other, false).tau
        );
    }
}
