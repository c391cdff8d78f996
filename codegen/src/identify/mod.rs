//! Identification of the base and friction parameters from measured joint positions and
//! torques (inverse-dynamic-model identification by weighted least squares).
//!
//! The model is linear in its parameters: at every sample, `Γ = W(q, q̇, q̈) χ`, with `Γ` the
//! joint torques (N m, or N for a prismatic joint), `W` the regressor (one row per joint,
//! one column per parameter) and `χ` the base inertial parameters and the friction
//! coefficients. [`identify`] estimates `χ` from a recording of the joint positions and
//! torques along an exciting motion, following Gautier's IDIM-WLS: the positions are
//! filtered and differentiated, the regressor is evaluated at every sample, the regressor
//! and the torques are filtered and decimated alike, and the stacked equations are solved
//! by least squares weighted joint by joint.
//!
//! # Measurements file
//! CSV, one header line, then one row per sample:
//!
//! ```text
//! t,q1,…,qn,tau1,…,taun              positions and torques
//! t,q1,…,qn,qd1,…,qdn,tau1,…,taun    with measured velocities
//! ```
//!
//! `t` in seconds, positions in rad (m), velocities in rad/s (m/s), torques in N m (N). The
//! header decides whether velocities are given; its names and their order must be exactly
//! these, for the robot's number of joints. Lines that are empty or start with `#` are
//! ignored (the row numbers of the errors are line numbers of the file, counting them).
//! Every value must be a finite number; `t` must increase strictly and uniformly: every time
//! step equal to the first within a relative [`data::SAMPLING_TOLERANCE`] (10⁻⁶), since the
//! filters assume one constant period. At most [`data::MAX_SAMPLES`] (10⁷) rows of at most
//! [`data::MAX_LINE_BYTES`] each are read. An error names the file, the row (line number)
//! and the column, and says what is wrong. [`Measurements::to_csv`] writes the same format,
//! floats in their shortest round-trip form.
//!
//! # Filtering and differentiation
//! The positions pass through a zero-phase low-pass filter ([`ZeroPhaseLowPass`]): a
//! 4th-order Butterworth filter (two biquad sections with `Q = 1/(2 cos(π/8))` and
//! `1/(2 cos(3π/8))`, by the bilinear transform), run forward and then backward. The two
//! passes cancel each other's phase (no delay) and square the magnitude: the gain is
//! `1/(1 + (tan(π f/fs)/tan(π fc/fs))⁸)`, ½ at the cut-off `fc`. Each end is padded with
//! `ceil(5 fs/fc)` samples of odd reflection (`2 x₀ − x_k`, which continues the value and
//! the slope) and each pass starts in the steady state of its first sample; after
//! filtering, as many samples are dropped at each end, where the padding still shows
//! (see [`filter::PADDING_PERIODS`]).
//!
//! The default cut-off is [`filter::DEFAULT_CUTOFF_HZ`] = 20 Hz, at most 0.4 fs. Gautier
//! puts the cut-off at 5 to 10 times the bandwidth of the motion, and identification motions
//! of arm robots stay below a few hertz; a faster motion needs a higher cut-off
//! ([`FilterOptions::cutoff_hz`]). The value used is reported in
//! [`Identification::cutoff_hz`].
//!
//! Velocities and accelerations are five-point central differences of the filtered
//! positions, `q̇ ≈ (q₋₂ − 8 q₋₁ + 8 q₁ − q₂)/(12 h)` and
//! `q̈ ≈ (−q₋₂ + 16 q₋₁ − 30 q₀ + 16 q₁ − q₂)/(12 h²)`, both with an error of order `h⁴`
//! ([`derivative`]). The two samples at each end that lack neighbours fall inside the
//! dropped filter edge. When the file has velocities, they are filtered like the positions
//! and used as `q̇`, and `q̈` is their five-point derivative.
//!
//! # Parallel decimation
//! The regressor rows are computed at every remaining sample. Each of their columns, and
//! each joint's torques, pass through the same zero-phase filter with the cut-off
//! `0.8 fs/(2 D)`; then only every `D`-th sample is kept ([`decimate`]). The filter being
//! linear and the same on both sides, `Γ = W χ` still holds for the filtered signals, while
//! the torque noise above the decimated band is gone and the kept samples are nearly
//! uncorrelated. `ceil(12.5 D)` more samples are dropped at each end (the decimation
//! filter's padding). `D = 1` keeps every sample, unfiltered.
//!
//! The default `D` is the largest whose decimated rate `fs/D` is still at least 10 times the
//! position cut-off (`D = floor(fs/(10 fc))`: 4 for 833 Hz and 20 Hz), lowered when that
//! would leave fewer than 10 equations per parameter, down to 1 for short recordings
//! ([`default_decimation`]). The value used is reported in [`Identification::decimation`].
//!
//! # Weighted least squares
//! The kept samples give `r` equations per joint, stacked joint by joint: `y = W χ + ρ`. A
//! first ordinary least-squares solution gives each joint's residual `ρ_j` and its error
//! variance `σ_j² = ‖ρ_j‖²/(r − b_j)`, with `b_j` the number of parameters present in joint
//! `j`'s equation (`r` itself if `r ≤ b_j`). Then every equation of joint `j` is divided by
//! `σ_j` and the weighted system is solved again: its errors have unit variance, and
//! `σ_χ = √diag((W̃ᵀW̃)⁻¹)` for the weighted regressor `W̃`. Both solutions come from the
//! singular value decomposition of the (column-scaled) regressor, reduced joint by joint by
//! Householder QR ([`least_squares`]), not from the normal equations.
//!
//! `σ_j` ([`Identification::joint_sigma`]) is the error of the filtered and decimated
//! torques: white torque noise of standard deviation `σ` shows as `σ` times the decimation
//! filter's [`noise_gain`](ZeroPhaseLowPass::noise_gain) (about `√(0.8/D)`).
//!
//! The relative standard deviation `%σ_χ = 100 σ_χ/|χ|` tells how well a parameter is
//! identified: below a few percent it is well excited; a large value marks a parameter the
//! motion hardly excites or one that is negligible (whose value is near zero: `%σ` is then
//! large, and infinite for `χ = 0`).
//!
//! # Excitation check
//! Before solving, the regressor's columns are scaled to unit norm. If its smallest singular
//! value is below [`least_squares::RANK_TOLERANCE`] (10⁻¹⁰) times the largest, the motion
//! does not excite some parameters independently (a Coulomb friction whose velocity never
//! changes sign acts like an offset): [`identify`] fails with the excitation error, naming
//! the parameters with a component above 0.1 in the singular vectors of the near-zero
//! singular values and the combination of their columns that vanishes. The condition
//! numbers of the weighted regressor, as it is and with unit-norm columns, are reported
//! ([`Identification::condition_number`], [`Identification::condition_number_scaled`]).

pub mod data;
pub mod decimate;
pub mod derivative;
pub mod excitation;
pub mod filter;
pub mod least_squares;
pub mod robot_file;
pub mod simulate;
mod states;
#[cfg(test)]
mod tests;

use std::path::Path;

pub use data::Measurements;
pub use decimate::{default_decimation, Decimation};
pub use filter::{FilterOptions, ZeroPhaseLowPass};
pub use simulate::{simulate, Noise};

use crate::error::Error;
use crate::trajectory::format_f64;
use derivative::STENCIL_HALF_WIDTH;
use least_squares::JointFactors;

/// A function of the joint state `(q, q̇, q̈)` (one value per joint each) that writes its
/// result into the last slice: the regressor for [`identify`] (`dof × nb`, row-major), the
/// torques for [`simulate()`] (`dof`).
pub type StateFunction<'a> = dyn Fn(&[f64], &[f64], &[f64], &mut [f64]) + 'a;

/// The identified parameters and how well the data determine them.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The parameters' names, in the regressor's column order.
    pub names: Vec<String>,
    /// The weighted least-squares estimates `χ`.
    pub values: Vec<f64>,
    /// Their standard deviations `σ_χ`.
    pub std_dev: Vec<f64>,
    /// `100 σ_χ / |χ|` (percent); `f64::INFINITY` where `χ = 0`, and as large as the ratio
    /// is where `χ` is merely near zero.
    pub relative_std_percent: Vec<f64>,
    /// The 2-norm condition number of the weighted stacked regressor (largest over smallest
    /// singular value).
    pub condition_number: f64,
    /// The same after scaling each column to unit norm (independent of the parameters'
    /// units).
    pub condition_number_scaled: f64,
    /// Per joint, the RMS of the unweighted residual `Γ − W χ` over the filtered and
    /// decimated samples (N m or N).
    pub residual_rms: Vec<f64>,
    /// Per joint, the error standard deviation `σ_j` used as the weight `1/σ_j` (N m or N;
    /// of the filtered and decimated torques, see the module documentation).
    pub joint_sigma: Vec<f64>,
    /// The samples kept after filtering and decimation (each gives one equation per joint).
    pub samples_used: usize,
    /// The position filter's cut-off used (Hz).
    pub cutoff_hz: f64,
    /// The decimation factor used.
    pub decimation: usize,
    /// The sampling period of the measurements (s).
    pub sample_period: f64,
}

/// Identifies the parameters `names` of the model whose regressor is `regressor` from the
/// measurements `m` (of the file `file`, named in the errors), by IDIM-WLS (see the module
/// documentation).
///
/// `regressor(q, qd, qdd, w)` writes the regressor at one state into `w`, row-major, one row
/// of `names.len()` values per joint (`dof = m.q[0].len()`); the entries it leaves are zero.
///
/// Errors: [`Error::Option`] for an option out of its range; [`Error::Input`] for
/// measurements of the wrong shape or non-finite values, too few samples for the filters or
/// the parameters, a non-finite regressor, or a motion that does not excite every parameter
/// (field `excitation`).
pub fn identify(
    m: &Measurements,
    file: &Path,
    regressor: &StateFunction<'_>,
    names: &[String],
    options: &FilterOptions,
) -> Result<Identification, Error> {
    check_measurements(m, file)?;
    let (n, dof, nb) = (m.len(), m.dof(), names.len());
    if nb == 0 {
        return Err(Error::input(
            file,
            "parameters",
            "no parameters to identify",
        ));
    }
    if n < 2 {
        return Err(Error::input(
            file,
            "samples",
            format!("{n} sample: the filters need a sampled signal"),
        ));
    }
    let period = (m.t[n - 1] - m.t[0]) / (n - 1) as f64;
    let rate = 1.0 / period;
    let cutoff = options.cutoff_at(rate)?;
    let position = ZeroPhaseLowPass::new(cutoff, rate)?;
    let edge = position.padding().max(STENCIL_HALF_WIDTH);
    let usable = n.saturating_sub(2 * edge);
    let factor = match options.decimation {
        Some(d) => d,
        None => default_decimation(rate, cutoff, usable, dof, nb),
    };
    let decimation = Decimation::new(factor, rate)?;
    let needed = (2 * edge)
        .saturating_add(2 * decimation.edge())
        .saturating_add(1);
    if n < needed {
        return Err(Error::input(
            file,
            "samples",
            format!(
                "{n} samples, where the filters need at least {needed}: {edge} dropped at each \
                 end by the position filter at {} Hz, {} at each end by the decimation filter \
                 (D = {factor}), and one to keep; record a longer motion{}",
                format_f64(cutoff),
                decimation.edge(),
                if factor > 1 {
                    " or lower the decimation"
                } else {
                    ""
                }
            ),
        ));
    }
    let kept = decimation.kept(usable);
    if kept.saturating_mul(dof) < nb {
        return Err(Error::input(
            file,
            "samples",
            format!(
                "{kept} samples × {dof} joints = {} equations after filtering and decimation \
                 (D = {factor}), fewer than the {nb} parameters; record a longer motion{}",
                kept * dof,
                if factor > 1 {
                    " or lower the decimation"
                } else {
                    ""
                }
            ),
        ));
    }
    let states = states::joint_states(m, &position, edge, period);
    let mut factors = JointFactors::new(dof, nb);
    let width = dof * nb;
    decimation.run(
        states.len,
        factors.row_len(),
        |i, row| {
            let (q, qd, qdd) = states.at(i);
            let (w, tau) = row.split_at_mut(width);
            regressor(q, qd, qdd, w);
            if let Some(k) = w.iter().position(|x| !x.is_finite()) {
                let sample = states.first + i;
                return Err(Error::input(
                    file,
                    format!("sample {} (t = {} s)", sample + 1, format_f64(m.t[sample])),
                    format!(
                        "the regressor is not finite here (joint {}, parameter `{}`)",
                        k / nb + 1,
                        names[k % nb]
                    ),
                ));
            }
            tau.copy_from_slice(&m.tau[states.first + i]);
            Ok(())
        },
        |rows| factors.add(rows),
    )?;
    let estimate = factors.solve(names, file)?;
    let relative_std_percent = estimate
        .values
        .iter()
        .zip(&estimate.std_dev)
        .map(|(&x, &s)| {
            if x == 0.0 {
                f64::INFINITY
            } else {
                100.0 * s / x.abs()
            }
        })
        .collect();
    Ok(Identification {
        names: names.to_vec(),
        values: estimate.values,
        std_dev: estimate.std_dev,
        relative_std_percent,
        condition_number: estimate.condition_number,
        condition_number_scaled: estimate.condition_number_scaled,
        residual_rms: estimate.residual_rms,
        joint_sigma: estimate.joint_sigma,
        samples_used: factors.samples(),
        cutoff_hz: cutoff,
        decimation: factor,
        sample_period: period,
    })
}

/// Whether `m` is usable: every sample of the same number of joints (at least one), finite
/// values, and uniformly increasing times (what [`Measurements::parse_csv`] ensures, checked
/// again for measurements built otherwise).
fn check_measurements(m: &Measurements, file: &Path) -> Result<(), Error> {
    let n = m.len();
    if n == 0 {
        return Err(Error::input(file, "samples", "no samples"));
    }
    let dof = m.dof();
    if dof == 0 {
        return Err(Error::input(
            file,
            "sample 1, column q1",
            "no joint positions",
        ));
    }
    let mut series: Vec<(&str, &[Vec<f64>])> = vec![("q", &m.q), ("tau", &m.tau)];
    if let Some(qd) = &m.qd {
        series.push(("qd", qd));
    }
    for (prefix, values) in series {
        if values.len() != n {
            return Err(Error::input(
                file,
                format!("column {prefix}1"),
                format!("{} samples, where t has {n}", values.len()),
            ));
        }
        for (i, v) in values.iter().enumerate() {
            if v.len() != dof {
                return Err(Error::input(
                    file,
                    format!("sample {}", i + 1),
                    format!(
                        "{} values of {prefix}, where there are {dof} joints",
                        v.len()
                    ),
                ));
            }
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::input(
                    file,
                    format!("sample {}, column {prefix}{}", i + 1, j + 1),
                    format!("{} is not finite", v[j]),
                ));
            }
        }
    }
    for (i, &t) in m.t.iter().enumerate() {
        let reason = if t.is_finite() {
            data::check_time(&m.t[..i], t).err()
        } else {
            Some(format!("{t} is not finite"))
        };
        if let Some(reason) = reason {
            return Err(Error::input(
                file,
                format!("sample {}, column t", i + 1),
                reason,
            ));
        }
    }
    Ok(())
}
