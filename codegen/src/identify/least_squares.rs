//! The weighted least-squares solution of the stacked equations `y = W χ + ρ` (IDIM-WLS):
//! an ordinary pass, per-joint error variances from its residuals, then the pass with each
//! joint's equations weighted by `1 / σ_j`.
//!
//! The equations are never held whole: each joint's rows `[W_j | y_j]` are folded, a chunk at
//! a time, into the triangular factor `R_j` of their QR decomposition (Householder), which
//! keeps everything the solution needs — `‖y_j − W_j χ‖ = ‖R_j [χ; −1]‖` for every `χ`,
//! because `Q` is orthogonal. The stacked `R_j`, each scaled by its joint's weight, have the
//! singular values and the least-squares solution of the weighted stacked regressor; the
//! solution comes from their singular value decomposition after scaling the columns to unit
//! norm, never from the normal equations.

use std::path::Path;

use nalgebra::{DMatrix, DVector, SVD};

use crate::error::Error;

/// A regressor whose columns (scaled to unit norm) have a singular value below this fraction
/// of the largest is rank-deficient: the parameters of the near-null directions are not
/// identifiable from the motion. Above it, a poorly excited parameter shows up as a large
/// relative standard deviation instead.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// A parameter is named in the excitation error when its component in a near-null right
/// singular vector (unit norm) exceeds this.
pub const EXCITATION_COMPONENT: f64 = 0.1;

/// A joint's `σ_j` below this fraction of the largest joint torque RMS (data that fit
/// exactly) is raised to it, so that no weight is infinite.
pub const SIGMA_FLOOR_RATIO: f64 = 1e-9;

/// The iteration budget of the singular value decomposition (never reached on finite input).
const SVD_ITERATIONS: usize = 1_000_000;

/// The equations so far, as one triangular factor per joint.
#[derive(Debug, Clone)]
pub(crate) struct JointFactors {
    dof: usize,
    parameters: usize,
    /// `R_j` of `[W_j | y_j]`, `(nb + 1) × (nb + 1)`.
    factors: Vec<DMatrix<f64>>,
    samples: usize,
    /// Whether column `k` of `W_j` has a non-zero entry (`used[j][k]`).
    used: Vec<Vec<bool>>,
}

/// The least-squares results, before the pipeline adds its settings.
#[derive(Debug, Clone)]
pub(crate) struct Estimate {
    pub values: Vec<f64>,
    pub std_dev: Vec<f64>,
    pub condition_number: f64,
    pub condition_number_scaled: f64,
    pub residual_rms: Vec<f64>,
    pub joint_sigma: Vec<f64>,
}

impl JointFactors {
    pub fn new(dof: usize, parameters: usize) -> JointFactors {
        let p = parameters + 1;
        JointFactors {
            dof,
            parameters,
            factors: vec![DMatrix::zeros(p, p); dof],
            samples: 0,
            used: vec![vec![false; parameters]; dof],
        }
    }

    /// Values per sample in [`add`](Self::add): the regressor (`dof × nb`, row-major), then
    /// the torques (`dof`).
    pub fn row_len(&self) -> usize {
        self.dof * self.parameters + self.dof
    }

    /// Samples added so far (each gives one equation per joint).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds samples, [`row_len`](Self::row_len) values each, one after the other.
    pub fn add(&mut self, rows: &[f64]) {
        let (dof, nb, len) = (self.dof, self.parameters, self.row_len());
        let count = rows.len() / len.max(1);
        if count == 0 {
            return;
        }
        let p = nb + 1;
        for j in 0..dof {
            let factor = &self.factors[j];
            let value = |s: usize, c: usize| {
                let row = &rows[s * len..(s + 1) * len];
                if c < nb {
                    row[j * nb + c]
                } else {
                    row[dof * nb + j]
                }
            };
            let stacked = DMatrix::from_fn(p + count, p, |r, c| {
                if r < p {
                    factor[(r, c)]
                } else {
                    value(r - p, c)
                }
            });
            for (k, used) in self.used[j].iter_mut().enumerate() {
                *used = *used || (0..count).any(|s| value(s, k) != 0.0);
            }
            let r = stacked.qr().unpack_r();
            self.factors[j] = r.rows(0, p).into_owned();
        }
        self.samples += count;
    }

    /// The stacked weighted system `A χ ≈ b`: joint `j`'s factor times `weights[j]`.
    fn stacked(&self, weights: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let (nb, p) = (self.parameters, self.parameters + 1);
        let mut a = DMatrix::zeros(self.dof * p, nb);
        let mut b = DVector::zeros(self.dof * p);
        for (j, (r, &w)) in self.factors.iter().zip(weights).enumerate() {
            a.view_mut((j * p, 0), (p, nb))
                .copy_from(&(r.columns(0, nb) * w));
            b.rows_mut(j * p, p).copy_from(&(r.column(nb) * w));
        }
        (a, b)
    }

    /// `‖y_j − W_j χ‖²` for each joint.
    fn residual_squares(&self, x: &DVector<f64>) -> Vec<f64> {
        let nb = self.parameters;
        self.factors
            .iter()
            .map(|r| (r.columns(0, nb) * x - r.column(nb)).norm_squared())
            .collect()
    }

    /// The OLS pass, the joint variances, and the WLS solution with its statistics;
    /// `names` are the parameters' (one per column) and `file` the data's, for the
    /// excitation error.
    pub fn solve(&self, names: &[String], file: &Path) -> Result<Estimate, Error> {
        let (dof, nb, r) = (self.dof, self.parameters, self.samples);
        let (a, b) = self.stacked(&vec![1.0; dof]);
        let ols = ScaledSolution::new(a, &b, names, file)?;
        let squares = self.residual_squares(&ols.x);
        // σ_j² = ‖ρ_j‖² / (r_j − b_j), b_j the parameters in joint j's equation
        let mut sigma: Vec<f64> = squares
            .iter()
            .zip(&self.used)
            .map(|(&sq, used)| {
                let b_j = used.iter().filter(|&&u| u).count();
                let freedom = if r > b_j { r - b_j } else { r };
                (sq / freedom.max(1) as f64).sqrt()
            })
            .collect();
        let torque_rms = self
            .factors
            .iter()
            .map(|f| f.column(nb).norm() / (r.max(1) as f64).sqrt())
            .fold(0.0, f64::max);
        let floor = match SIGMA_FLOOR_RATIO * torque_rms {
            f if f > 0.0 => f,
            _ => 1.0,
        };
        for s in &mut sigma {
            *s = s.max(floor);
        }
        let weights: Vec<f64> = sigma.iter().map(|s| 1.0 / s).collect();
        let (a, b) = self.stacked(&weights);
        let plain = SVD::try_new(a.clone(), false, false, f64::EPSILON, SVD_ITERATIONS)
            .map(|svd| svd.singular_values)
            .ok_or_else(|| no_convergence(file))?;
        let wls = ScaledSolution::new(a, &b, names, file)?;
        let residual_rms = self
            .residual_squares(&wls.x)
            .into_iter()
            .map(|sq| (sq / r.max(1) as f64).sqrt())
            .collect();
        Ok(Estimate {
            values: wls.x.iter().copied().collect(),
            std_dev: wls.std_dev,
            condition_number: condition(plain.as_slice()),
            condition_number_scaled: condition(wls.singular_values.as_slice()),
            residual_rms,
            joint_sigma: sigma,
        })
    }
}

/// `s_max / s_min` of singular values sorted in decreasing order (infinite when the
/// smallest is zero).
fn condition(singular: &[f64]) -> f64 {
    match (singular.first(), singular.last()) {
        (Some(&max), Some(&min)) if min > 0.0 => max / min,
        _ => f64::INFINITY,
    }
}

fn no_convergence(file: &Path) -> Error {
    Error::input(
        file,
        "excitation",
        "the singular value decomposition of the regressor did not converge",
    )
}

/// The least-squares solution of `A χ ≈ b` through the SVD of `A` with unit-norm columns,
/// and the standard deviations `√diag((AᵀA)⁻¹)` (unit error variance).
struct ScaledSolution {
    x: DVector<f64>,
    std_dev: Vec<f64>,
    singular_values: DVector<f64>,
}

impl ScaledSolution {
    fn new(
        mut a: DMatrix<f64>,
        b: &DVector<f64>,
        names: &[String],
        file: &Path,
    ) -> Result<ScaledSolution, Error> {
        let scale: Vec<f64> = a
            .column_iter()
            .map(|c| match c.norm() {
                n if n > 0.0 => n,
                _ => 1.0,
            })
            .collect();
        for (mut column, &s) in a.column_iter_mut().zip(&scale) {
            column /= s;
        }
        let svd = SVD::try_new(a, true, true, f64::EPSILON, SVD_ITERATIONS)
            .ok_or_else(|| no_convergence(file))?;
        let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
            return Err(no_convergence(file));
        };
        let s = &svd.singular_values;
        let largest = s.iter().copied().fold(0.0, f64::max);
        let threshold = RANK_TOLERANCE * largest;
        let null: Vec<usize> = (0..s.len())
            .filter(|&i| s[i] < threshold || s[i].is_nan() || largest == 0.0)
            .collect();
        if !null.is_empty() {
            return Err(excitation_error(&null, s, v_t, names, file));
        }
        // χ_scaled = V S⁻¹ Uᵀ b, and χ = χ_scaled / scale
        let projected = u.transpose() * b;
        let mut x = DVector::zeros(scale.len());
        let mut std_dev = vec![0.0; scale.len()];
        for (i, &si) in s.iter().enumerate() {
            let c = projected[i] / si;
            for k in 0..scale.len() {
                let vk = v_t[(i, k)];
                x[k] += vk * c;
                std_dev[k] += (vk / si).powi(2);
            }
        }
        for (k, &sc) in scale.iter().enumerate() {
            x[k] /= sc;
            std_dev[k] = std_dev[k].sqrt() / sc;
        }
        Ok(ScaledSolution {
            x,
            std_dev,
            singular_values: svd.singular_values.clone(),
        })
    }
}

/// The error naming the parameters of the near-null directions `null` (indices into the
/// singular values `s`, rows of `v_t`).
fn excitation_error(
    null: &[usize],
    s: &DVector<f64>,
    v_t: &DMatrix<f64>,
    names: &[String],
    file: &Path,
) -> Error {
    let name = |k: usize| {
        names
            .get(k)
            .map_or_else(|| format!("#{}", k + 1), Clone::clone)
    };
    let largest = s.iter().copied().fold(0.0, f64::max);
    let mut involved: Vec<usize> = Vec::new();
    let mut combinations = Vec::new();
    for &i in null {
        let mut parts: Vec<(usize, f64)> = (0..v_t.ncols())
            .map(|k| (k, v_t[(i, k)]))
            .filter(|(_, v)| v.abs() > EXCITATION_COMPONENT)
            .collect();
        // largest first; components equal to the printed digits in column order
        let key = |v: f64| -(v.abs() * 1000.0).round();
        parts.sort_by(|a, b| key(a.1).total_cmp(&key(b.1)).then(a.0.cmp(&b.0)));
        let sign = parts.first().map_or(1.0, |p| p.1.signum());
        let mut text = String::new();
        for (n, &(k, v)) in parts.iter().enumerate() {
            let v = v * sign;
            let op = match (n, v < 0.0) {
                (0, false) => "",
                (0, true) => "−",
                (_, false) => " + ",
                (_, true) => " − ",
            };
            text.push_str(&format!("{op}{:.3} {}", v.abs(), name(k)));
            if !involved.contains(&k) {
                involved.push(k);
            }
        }
        combinations.push(format!("{text} ≈ 0 (singular value {:.1e})", s[i]));
    }
    involved.sort_unstable();
    let list: Vec<String> = involved.iter().map(|&k| format!("`{}`", name(k))).collect();
    Error::input(
        file,
        "excitation",
        format!(
            "the motion does not excite the parameters {} independently: with the regressor \
             columns scaled to unit norm, {}, below {RANK_TOLERANCE:e} times the largest \
             singular value {largest:.1e}. Record a trajectory that excites them separately, \
             or drop or regroup them in the model",
            list.join(", "),
            combinations.join("; "),
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|k| format!("p{k}")).collect()
    }

    /// One joint, `rows` equations, columns [1, t, t²] and y = 2 − t + 0.5 t² + noise.
    fn quadratic(rows: usize, noise: impl Fn(usize) -> f64) -> Vec<f64> {
        (0..rows)
            .flat_map(|i| {
                let t = i as f64 / rows as f64;
                [1.0, t, t * t, 2.0 - t + 0.5 * t * t + noise(i)]
            })
            .collect()
    }

    #[test]
    fn chunked_factors_solve_like_one_dense_svd() {
        let noise = |i: usize| 0.01 * ((i * 7919) % 13) as f64 - 0.06;
        let data = quadratic(300, noise);
        let mut f = JointFactors::new(1, 3);
        for chunk in data.chunks(4 * 37) {
            f.add(chunk);
        }
        assert_eq!(f.samples(), 300);
        let e = f.solve(&names(3), Path::new("d.csv")).unwrap();
        // independent: the dense least squares of the same rows
        let w = DMatrix::from_fn(300, 3, |r, c| data[4 * r + c]);
        let y = DVector::from_fn(300, |r, _| data[4 * r + 3]);
        let dense = SVD::new(w.clone(), true, true).solve(&y, 1e-14).unwrap();
        for k in 0..3 {
            assert!((e.values[k] - dense[k]).abs() < 1e-10, "{k}");
        }
        // σ from the residuals (r − b = 297), and std_dev = σ √diag((WᵀW)⁻¹) of the
        // weighted problem: with a single joint, σ √diag((WᵀW)⁻¹) of the unweighted one
        let rho = &y - &w * &dense;
        let sigma = (rho.norm_squared() / 297.0).sqrt();
        assert!((e.joint_sigma[0] - sigma).abs() < 1e-12 * sigma.max(1.0));
        let inv = (w.transpose() * &w).try_inverse().unwrap();
        for k in 0..3 {
            let expected = sigma * inv[(k, k)].sqrt();
            assert!((e.std_dev[k] - expected).abs() < 1e-6 * expected, "{k}");
        }
        let rms = (rho.norm_squared() / 300.0).sqrt();
        assert!((e.residual_rms[0] - rms).abs() < 1e-12);
        let s = SVD::new(w, false, false).singular_values;
        let expected = s.max() / s.min();
        assert!((e.condition_number - expected).abs() < 1e-8 * expected);
        assert!(e.condition_number_scaled <= e.condition_number);
    }

    #[test]
    fn dependent_columns_are_named() {
        // columns 0 and 3 equal (both 1): not separable; column 2 is fine
        let data: Vec<f64> = (0..50)
            .flat_map(|i| {
                let t = i as f64;
                [1.0, t, t.sin(), 1.0, 3.0 + t]
            })
            .collect();
        let mut f = JointFactors::new(1, 4);
        f.add(&data);
        let e = f.solve(&names(4), Path::new("d.csv")).unwrap_err();
        let Error::Input { field, reason, .. } = e else {
            panic!("{e}")
        };
        assert_eq!(field, "excitation");
        assert!(reason.contains("`p0`, `p3`"), "{reason}");
        assert!(!reason.contains("p1") && !reason.contains("p2"), "{reason}");
    }

    #[test]
    fn an_unused_column_is_named() {
        let data: Vec<f64> = (0..20).flat_map(|i| [1.0, 0.0, i as f64]).collect();
        let mut f = JointFactors::new(1, 2);
        f.add(&data);
        let e = f.solve(&names(2), Path::new("d.csv")).unwrap_err();
        assert!(
            e.to_string().contains("parameters `p1` independently"),
            "{e}"
        );
    }
}
