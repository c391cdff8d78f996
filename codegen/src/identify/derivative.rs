//! Derivatives of uniformly sampled signals by five-point central differences, exact for
//! polynomials of degree 4 (first derivative) and 5 (second derivative): the error is
//! `h⁴ x⁽⁵⁾ / 30` and `h⁴ x⁽⁶⁾ / 90`.
//!
//! A sample needs two neighbours on each side, so the first and last two samples of a
//! signal have no derivative: the outputs are 4 samples shorter than the input, output `k`
//! standing for input `k + 2`.

/// Samples without a derivative at each end.
pub const STENCIL_HALF_WIDTH: usize = 2;

/// `x'` at samples `2 .. n − 2` of `x` (period `h`):
/// `(x₋₂ − 8 x₋₁ + 8 x₁ − x₂) / (12 h)`. Empty when `x` has fewer than 5 samples.
pub fn derivative(x: &[f64], h: f64) -> Vec<f64> {
    let scale = 1.0 / (12.0 * h);
    x.windows(5)
        .map(|w| ((w[0] - w[4]) + 8.0 * (w[3] - w[1])) * scale)
        .collect()
}

/// `x''` at samples `2 .. n − 2` of `x` (period `h`):
/// `(−x₋₂ + 16 x₋₁ − 30 x₀ + 16 x₁ − x₂) / (12 h²)`. Empty when `x` has fewer than 5
/// samples.
pub fn second_derivative(x: &[f64], h: f64) -> Vec<f64> {
    let scale = 1.0 / (12.0 * h * h);
    x.windows(5)
        .map(|w| (16.0 * (w[1] + w[3]) - (w[0] + w[4]) - 30.0 * w[2]) * scale)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_derivatives_match_the_analytic_ones() {
        let (h, w, phase) = (1.2e-3, 2.0 * std::f64::consts::PI * 1.3, 0.7);
        let x: Vec<f64> = (0..2000)
            .map(|i| (w * i as f64 * h + phase).sin())
            .collect();
        let d = derivative(&x, h);
        let dd = second_derivative(&x, h);
        assert_eq!((d.len(), dd.len()), (x.len() - 4, x.len() - 4));
        for k in 0..d.len() {
            let t = (k + 2) as f64 * h;
            let exact = w * (w * t + phase).cos();
            assert!((d[k] - exact).abs() < 1e-8, "{k}: {} vs {exact}", d[k]);
            let exact = -w * w * (w * t + phase).sin();
            assert!(
                (dd[k] - exact).abs() < 1e-8 * w * w,
                "{k}: {} vs {exact}",
                dd[k]
            );
        }
    }

    #[test]
    fn exact_on_polynomials_of_the_stencil_degree() {
        let h = 0.01;
        let p = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t - 3.0 * t.powi(3) + 4.0 * t.powi(4);
        let dp = |t: f64| -2.0 + t - 9.0 * t * t + 16.0 * t.powi(3);
        let ddp = |t: f64| 1.0 - 18.0 * t + 48.0 * t * t;
        let x: Vec<f64> = (0..9).map(|i| p(i as f64 * h)).collect();
        for (k, (d, dd)) in derivative(&x, h)
            .into_iter()
            .zip(second_derivative(&x, h))
            .enumerate()
        {
            let t = (k + 2) as f64 * h;
            assert!((d - dp(t)).abs() < 1e-10, "{d} vs {}", dp(t));
            assert!((dd - ddp(t)).abs() < 1e-9, "{dd} vs {}", ddp(t));
        }
        assert!(derivative(&x[..4], h).is_empty());
    }
}
