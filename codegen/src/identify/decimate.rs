//! Parallel decimation (Gautier): the regressor rows and the torques, computed at every
//! sample, pass through the same zero-phase low-pass filter, column by column, and only
//! every `D`-th sample is kept. Filtering both sides of `Γ = W χ` alike leaves the equation
//! intact (the filter is linear) while it removes the torque noise above the band the
//! decimated samples can hold.
//!
//! The samples are processed in chunks, so that the memory held is a few thousand regressor
//! rows however long the recording: each chunk is filtered together with
//! [`Decimation::edge`] samples of its neighbours on each side, whose outputs are thrown
//! away, so a chunk's kept samples are as far from any padding as the recording's first
//! kept sample is from its start.

use super::filter::ZeroPhaseLowPass;
use crate::error::Error;

/// The decimation filter's cut-off as a fraction of the decimated Nyquist frequency
/// `fs / (2 D)`: 0.8, the margin Gautier (after Matlab's `decimate`) leaves below it.
pub const DECIMATION_CUTOFF_RATIO: f64 = 0.8;

/// The default decimation keeps a sample rate of at least this many times the position
/// filter's cut-off.
pub const DECIMATED_RATE_PER_CUTOFF: f64 = 10.0;

/// The default decimation leaves at least this many equations per parameter (else it is
/// lowered, down to 1).
pub const MIN_EQUATIONS_PER_PARAMETER: usize = 10;

/// Kept samples per chunk, at least (see the module documentation).
const CHUNK_SAMPLES: usize = 4096;

/// The decimation filter's cut-off (Hz) for the factor `factor`:
/// [`DECIMATION_CUTOFF_RATIO`]` × fs / (2 D)`.
pub fn decimation_cutoff_hz(sample_rate: f64, factor: usize) -> f64 {
    DECIMATION_CUTOFF_RATIO * sample_rate / (2.0 * factor as f64)
}

/// A decimation factor and its filter (none for `D = 1`, which keeps every sample as it
/// is).
#[derive(Debug, Clone, Copy)]
pub struct Decimation {
    factor: usize,
    filter: Option<ZeroPhaseLowPass>,
}

impl Decimation {
    /// The decimation by `factor` (≥ 1) of samples at `sample_rate` (Hz).
    pub fn new(factor: usize, sample_rate: f64) -> Result<Decimation, Error> {
        if factor == 0 {
            return Err(Error::option(
                "decimation",
                "0 is not a decimation factor: give 1 (keep every sample) or more",
            ));
        }
        let filter = if factor > 1 {
            Some(ZeroPhaseLowPass::new(
                decimation_cutoff_hz(sample_rate, factor),
                sample_rate,
            )?)
        } else {
            None
        };
        Ok(Decimation { factor, filter })
    }

    /// The decimation filter (none for `D = 1`).
    #[cfg(test)]
    pub fn filter(&self) -> Option<&ZeroPhaseLowPass> {
        self.filter.as_ref()
    }

    /// Samples dropped at each end: the filter's padding, `ceil(PADDING_PERIODS fs / fc)`
    /// = `ceil(12.5 D)` (0 for `D = 1`).
    pub fn edge(&self) -> usize {
        self.filter.map_or(0, |f| f.padding())
    }

    /// The samples kept out of `len`: every `D`-th one from the first after the edge.
    pub fn kept(&self, len: usize) -> usize {
        len.saturating_sub(2 * self.edge()).div_ceil(self.factor)
    }

    /// Decimates `len` samples of `columns` values: `fill(i, row)` writes sample `i`'s row
    /// (`row` has `columns` values, zeroed), and `sink` receives the kept samples, filtered,
    /// a chunk at a time (rows one after the other), in order.
    pub fn run(
        &self,
        len: usize,
        columns: usize,
        mut fill: impl FnMut(usize, &mut [f64]) -> Result<(), Error>,
        mut sink: impl FnMut(&[f64]),
    ) -> Result<(), Error> {
        let edge = self.edge();
        if columns == 0 || len <= 2 * edge {
            return Ok(());
        }
        let (start, end) = (edge, len - edge);
        let chunk = CHUNK_SAMPLES
            .max(edge.saturating_mul(8))
            .div_ceil(self.factor)
            .saturating_mul(self.factor);
        let mut segment = Vec::new();
        let mut kept = Vec::new();
        let mut a = start;
        while a < end {
            let b = (a + chunk).min(end);
            let (from, to) = (a - edge, b + edge);
            segment.clear();
            segment.resize((to - from) * columns, 0.0);
            for (i, row) in (from..to).zip(segment.chunks_exact_mut(columns)) {
                fill(i, row)?;
            }
            if let Some(f) = &self.filter {
                f.filter_columns(&mut segment, columns);
            }
            kept.clear();
            // `a − start` is a multiple of D: the kept samples are a, a + D, …
            for i in (a..b).step_by(self.factor) {
                let r = (i - from) * columns;
                kept.extend_from_slice(&segment[r..r + columns]);
            }
            sink(&kept);
            a = b;
        }
        Ok(())
    }
}

/// The default decimation factor for `samples` samples at `sample_rate` (Hz) whose
/// positions are filtered at `cutoff_hz`, for `dof` joints and `parameters` unknowns: the
/// largest `D ≤ fs / (DECIMATED_RATE_PER_CUTOFF fc)` whose kept samples still give at least
/// [`MIN_EQUATIONS_PER_PARAMETER`] equations per parameter, and 1 when none does (short
/// data keep every sample). `samples` counts those left after the position filter's edges.
pub fn default_decimation(
    sample_rate: f64,
    cutoff_hz: f64,
    samples: usize,
    dof: usize,
    parameters: usize,
) -> usize {
    let ratio = sample_rate / (DECIMATED_RATE_PER_CUTOFF * cutoff_hz);
    let mut factor = if ratio.is_finite() && ratio >= 1.0 {
        (ratio.floor() as usize).min(samples.max(1))
    } else {
        1
    };
    let needed = MIN_EQUATIONS_PER_PARAMETER.saturating_mul(parameters);
    while factor > 1 {
        let enough = Decimation::new(factor, sample_rate)
            .map(|d| d.kept(samples).saturating_mul(dof) >= needed)
            .unwrap_or(false);
        if enough {
            break;
        }
        factor -= 1;
    }
    factor
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::filter::PADDING_PERIODS;

    #[test]
    fn edge_and_cutoff_follow_the_factor() {
        let fs = 1000.0;
        let d = Decimation::new(4, fs).unwrap();
        assert_eq!(d.filter().unwrap().cutoff_hz(), 100.0);
        assert_eq!(d.edge(), (PADDING_PERIODS * 10.0).ceil() as usize);
        assert_eq!(d.kept(1000), (1000 - 2 * d.edge()).div_ceil(4));
        let one = Decimation::new(1, fs).unwrap();
        assert!(one.filter().is_none());
        assert_eq!((one.edge(), one.kept(7)), (0, 7));
        assert!(matches!(
            Decimation::new(0, fs),
            Err(Error::Option { ref option, .. }) if option == "decimation"
        ));
    }

    #[test]
    fn default_factor_keeps_the_rate_and_enough_equations() {
        // 833 Hz, 20 Hz cut-off: at most 833 / 200 → 4
        let fs = 1.0 / 1.2e-3;
        assert_eq!(default_decimation(fs, 20.0, 100_000, 6, 54), 4);
        // a cut-off near the Nyquist frequency keeps every sample
        assert_eq!(default_decimation(fs, 0.4 * fs, 100_000, 6, 54), 1);
        // 400 samples, 1 joint, 5 parameters: D = 4 keeps (400 − 100) / 4 = 75 ≥ 50
        assert_eq!(default_decimation(fs, 20.0, 400, 1, 5), 4);
        // 200 samples: D = 4 keeps 25 < 50, D = 3 keeps (200 − 76) / 3 = 42, D = 2 keeps
        // (200 − 50) / 2 = 75
        assert_eq!(default_decimation(fs, 20.0, 200, 1, 5), 2);
        assert_eq!(default_decimation(fs, 20.0, 60, 1, 5), 1);
    }

    #[test]
    fn chunks_match_one_whole_pass() {
        // the chunked filter equals filtering the whole signal, away from its ends
        let fs = 1000.0;
        let d = Decimation::new(3, fs).unwrap();
        let len = 3 * CHUNK_SAMPLES + 101;
        let signal = |i: usize| (i as f64 * 0.013).sin() + 0.3 * (i as f64 * 0.0031).cos();
        let mut got = Vec::new();
        let mut chunks = 0;
        d.run(
            len,
            2,
            |i, row| {
                row[0] = signal(i);
                row[1] = -2.0 * signal(i);
                Ok(())
            },
            |rows| {
                chunks += 1;
                got.extend_from_slice(rows)
            },
        )
        .unwrap();
        assert!(chunks >= 3);
        let whole = d
            .filter()
            .unwrap()
            .filter(&(0..len).map(signal).collect::<Vec<_>>());
        let kept: Vec<f64> = (d.edge()..len - d.edge())
            .step_by(3)
            .map(|i| whole[i])
            .collect();
        assert_eq!(got.len(), 2 * kept.len());
        assert_eq!(kept.len(), d.kept(len));
        for (k, &w) in kept.iter().enumerate() {
            assert!((got[2 * k] - w).abs() < 1e-6, "{k}: {} vs {w}", got[2 * k]);
            assert_eq!(got[2 * k + 1], -2.0 * got[2 * k]);
        }
    }
}
