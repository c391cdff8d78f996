//! Joint trajectories for validating a simplified model (Section IV of the paper): read from
//! and written to CSV, or synthesized as a smooth periodic motion that provably stays inside a
//! box of positions, velocities and accelerations.
//!
//! # CSV format
//! One header line `t,q1,…,qn,qd1,…,qdn,qdd1,…,qddn`, then one row per sample: time in
//! seconds (strictly increasing), joint positions (rad, or m for a prismatic joint),
//! velocities and accelerations. Empty lines and lines starting with `#` are ignored. Floats
//! are written in their shortest round-trip form, so a trajectory written and read back is
//! bit-identical.
//!
//! # Synthesized motion
//! Each joint follows a finite Fourier series with a common base pulsation `ω = 2π / T`:
//!
//! ```text
//! q_j(t)   = c_j + Σ_{k=1..K} a_jk sin(k ω t + φ_jk)
//! q̇_j(t)  =       Σ_k a_jk k ω   cos(k ω t + φ_jk)
//! q̈_j(t)  =     − Σ_k a_jk k² ω² sin(k ω t + φ_jk)
//! ```
//!
//! so that `|q_j − c_j| ≤ Σ_k |a_jk|`, `|q̇_j| ≤ Σ_k k ω |a_jk|` and
//! `|q̈_j| ≤ Σ_k k² ω² |a_jk|` at every instant. The centre `c_j` is the middle of the
//! position range; the shape (`a_jk ∝ r_jk / k²`, `r_jk` uniform in `[0.5, 1]`, `φ_jk` uniform
//! in `[0, 2π)`) comes from a seeded generator; then the amplitudes of each joint are scaled
//! by the largest factor for which the three bounds fit the position half-width and the part
//! of the velocity and acceleration ranges that is symmetric about zero (a periodic motion's
//! velocity and acceleration average zero, so both signs occur). The motion is periodic with
//! period `T` and the same seed gives the same motion.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Error;
use crate::robot::{Range, StateBox};

/// A sampled joint trajectory; `q[i]`, `qd[i]`, `qdd[i]` are the joint vectors at `t[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Joint positions (rad or m), per sample.
    pub q: Vec<Vec<f64>>,
    /// Joint velocities (rad/s or m/s), per sample.
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations (rad/s² or m/s²), per sample.
    pub qdd: Vec<Vec<f64>>,
}

/// The first sample of a trajectory outside a box.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Violation {
    /// 0-based sample index.
    pub sample: usize,
    /// Time of the sample (s).
    pub t: f64,
    /// 1-based joint number.
    pub joint: usize,
    /// The value outside the range.
    pub value: f64,
    /// The range `[lo, hi]` it leaves.
    pub range: [f64; 2],
}

/// Whether a trajectory stays inside a box, quantity by quantity (the first sample outside,
/// if any).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Inclusion {
    /// The first sample whose position leaves the box.
    pub position: Option<Violation>,
    /// The first sample whose velocity leaves the box.
    pub velocity: Option<Violation>,
    /// The first sample whose acceleration leaves the box.
    pub acceleration: Option<Violation>,
}

impl Inclusion {
    /// Positions inside (what a bound on `M` needs).
    pub fn positions_inside(&self) -> bool {
        self.position.is_none()
    }

    /// Positions and velocities inside (what a bound on `H` needs).
    pub fn velocities_inside(&self) -> bool {
        self.position.is_none() && self.velocity.is_none()
    }

    /// Everything inside (what a bound on `Γ` needs).
    pub fn all_inside(&self) -> bool {
        self.velocities_inside() && self.acceleration.is_none()
    }
}

/// The CSV header for `dof` joints.
pub fn header(dof: usize) -> String {
    column_names(dof).join(",")
}

fn column_names(dof: usize) -> Vec<String> {
    let mut names = vec!["t".to_string()];
    for prefix in ["q", "qd", "qdd"] {
        names.extend((1..=dof).map(|i| format!("{prefix}{i}")));
    }
    names
}

/// The shortest text that reads back to the same `f64` (plain notation where it is short,
/// scientific notation for very small or very large magnitudes).
pub fn format_f64(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

impl Trajectory {
    /// Number of joints (0 for an empty trajectory).
    pub fn dof(&self) -> usize {
        self.q.first().map_or(0, Vec::len)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Time from the first to the last sample.
    pub fn duration(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The CSV text (header and one line per sample, `\n` line ends).
    pub fn to_csv(&self) -> String {
        let n = self.dof();
        let mut out = header(n);
        out.push('\n');
        for i in 0..self.len() {
            out.push_str(&format_f64(self.t[i]));
            for v in [&self.q[i], &self.qd[i], &self.qdd[i]] {
                for &x in v.iter() {
                    out.push(',');
                    out.push_str(&format_f64(x));
                }
            }
            out.push('\n');
        }
        out
    }

    /// Writes the CSV to `path` through a temporary file renamed over it.
    pub fn write_csv(&self, path: &Path) -> Result<(), Error> {
        write_atomically(path, self.to_csv().as_bytes())
    }

    /// Reads a CSV file; with `dof = Some(n)` the file must have `n` joints.
    pub fn read_csv(path: &Path, dof: Option<usize>) -> Result<Trajectory, Error> {
        let text = crate::robot::read_text(path, "file", crate::robot::MAX_DATA_BYTES)?;
        Trajectory::parse_csv(&text, path, dof)
    }

    /// Parses CSV text; `file` names the input in errors (`file: line L, column C (qd2):
    /// reason`).
    pub fn parse_csv(text: &str, file: &Path, dof: Option<usize>) -> Result<Trajectory, Error> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let expected_text = |n: Option<usize>| match n {
            Some(n) => format!("`{}`", header(n)),
            None => "`t,q1,...,qn,qd1,...,qdn,qdd1,...,qddn`".to_string(),
        };
        let Some((hline, htext)) = lines.next() else {
            return Err(Error::input(
                file,
                "(file)",
                format!("no header: expected {}", expected_text(dof)),
            ));
        };
        let names: Vec<&str> = htext.split(',').map(str::trim).collect();
        let n = parse_header(&names, dof).map_err(|reason| {
            Error::input(
                file,
                format!("line {hline}"),
                format!("{reason}; expected the header {}", expected_text(dof)),
            )
        })?;
        let columns = column_names(n);
        let mut traj = Trajectory {
            t: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            qdd: Vec::new(),
        };
        let mut row = vec![0.0; columns.len()];
        for (line, l) in lines {
            let fields: Vec<&str> = l.split(',').collect();
            if fields.len() != columns.len() {
                return Err(Error::input(
                    file,
                    format!("line {line}"),
                    format!("{} columns, the header has {}", fields.len(), columns.len()),
                ));
            }
            for (c, (field, slot)) in fields.iter().zip(row.iter_mut()).enumerate() {
                let where_ = || format!("line {line}, column {} ({})", c + 1, columns[c]);
                let f = field.trim();
                let x: f64 = f
                    .parse()
                    .map_err(|_| Error::input(file, where_(), format!("`{f}` is not a number")))?;
                if !x.is_finite() {
                    return Err(Error::input(file, where_(), format!("`{f}` is not finite")));
                }
                *slot = x;
            }
            if let Some(&prev) = traj.t.last() {
                if row[0] <= prev {
                    return Err(Error::input(
                        file,
                        format!("line {line}, column 1 (t)"),
                        format!(
                            "time {} is not after the previous sample's {}",
                            fields[0].trim(),
                            format_f64(prev)
                        ),
                    ));
                }
            }
            traj.t.push(row[0]);
            traj.q.push(row[1..=n].to_vec());
            traj.qd.push(row[n + 1..=2 * n].to_vec());
            traj.qdd.push(row[2 * n + 1..].to_vec());
        }
        if traj.is_empty() {
            return Err(Error::input(
                file,
                format!("line {hline}"),
                "no samples after the header",
            ));
        }
        Ok(traj)
    }

    /// Which quantities stay inside `b` at every sample.
    pub fn inclusion(&self, b: &StateBox) -> Inclusion {
        let first_out = |values: &[Vec<f64>], ranges: &[Range]| -> Option<Violation> {
            for (i, v) in values.iter().enumerate() {
                for (j, (&x, r)) in v.iter().zip(ranges).enumerate() {
                    if !(r.lo <= x && x <= r.hi) {
                        return Some(Violation {
                            sample: i,
                            t: self.t[i],
                            joint: j + 1,
                            value: x,
                            range: [r.lo, r.hi],
                        });
                    }
                }
            }
            None
        };
        Inclusion {
            position: first_out(&self.q, &b.position),
            velocity: first_out(&self.qd, &b.velocity),
            acceleration: first_out(&self.qdd, &b.acceleration),
        }
    }
}

/// The number of joints a header names, or why it is wrong.
fn parse_header(names: &[&str], dof: Option<usize>) -> Result<usize, String> {
    let got = names.join(",");
    let n = match dof {
        Some(n) => n,
        None if names.len() >= 4 && (names.len() - 1) % 3 == 0 => (names.len() - 1) / 3,
        None => {
            return Err(format!(
                "wrong header `{got}`: {} columns is not 1 + 3 n",
                names.len()
            ))
        }
    };
    let want = column_names(n);
    if names.len() != want.len() {
        // a well-formed header for another number of joints
        if names.len() >= 4 && (names.len() - 1) % 3 == 0 {
            let m = (names.len() - 1) / 3;
            if names.iter().zip(column_names(m)).all(|(a, b)| *a == b) {
                return Err(format!("the trajectory has {m} joints, the robot has {n}"));
            }
        }
        return Err(format!(
            "wrong header `{got}`: {} columns, expected {}",
            names.len(),
            want.len()
        ));
    }
    if let Some((c, (a, b))) = names
        .iter()
        .zip(&want)
        .enumerate()
        .find(|(_, (a, b))| **a != b.as_str())
    {
        return Err(format!(
            "wrong header: column {} is `{a}`, expected `{b}`",
            c + 1
        ));
    }
    Ok(n)
}

use crate::output::write_file as write_atomically;

/// How to synthesize a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthesis {
    /// Harmonics per joint, `K`.
    pub harmonics: usize,
    /// Base period `T` of the motion (s).
    pub base_period: f64,
    /// Sampling period (s); the paper's observer runs at 1.2 ms.
    pub sample_period: f64,
    /// Length of the sampled trajectory (s); samples at `0, Δt, 2Δt, …` up to it.
    pub duration: f64,
    /// Seed of the coefficients.
    pub seed: u64,
}

impl Default for Synthesis {
    /// 5 harmonics, a 10 s period sampled at 1.2 ms over one period, seed 2014.
    fn default() -> Self {
        Synthesis {
            harmonics: 5,
            base_period: 10.0,
            sample_period: 0.0012,
            duration: 10.0,
            seed: 2014,
        }
    }
}

/// The largest number of samples a synthesized trajectory may have.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Amplitudes and phases of one joint's Fourier series.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    /// The centre `c_j` (rad or m).
    pub centre: f64,
    /// `a_k` for `k = 1..=K`.
    pub amplitude: Vec<f64>,
    /// `φ_k` for `k = 1..=K`.
    pub phase: Vec<f64>,
}

/// A periodic multi-joint motion as a finite Fourier series (see the module's doc).
#[derive(Debug, Clone, PartialEq)]
pub struct FourierMotion {
    /// Base pulsation `ω = 2π / T` (rad/s).
    pub omega: f64,
    /// One series per joint.
    pub joints: Vec<JointSeries>,
}

/// Relative margin kept inside the box, so that rounding cannot step out of it.
const MARGIN: f64 = 1.0 - 1e-6;

/// SplitMix64: a small, fixed, seeded generator (the motion must not change with a crate
/// version).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The largest `s ≥ 0` with `s·|x| ≤ half`, for a symmetric half-range `half ≥ 0`.
fn fit(half: f64, bound: f64) -> f64 {
    if bound > 0.0 {
        half / bound
    } else {
        f64::INFINITY
    }
}

impl FourierMotion {
    /// A motion inside `state_box` (see the module's doc). `source` and `label` name the box
    /// in errors (`robots/x.toml: box fsw_test: velocity of joint 2: …`).
    pub fn inside(
        state_box: &StateBox,
        spec: &Synthesis,
        source: &Path,
        label: &str,
    ) -> Result<FourierMotion, Error> {
        let err = |field: String, reason: String| Error::input(source, field, reason);
        if spec.harmonics == 0 || spec.harmonics > 1000 {
            return Err(err(
                "harmonics".into(),
                format!("{} is not between 1 and 1000", spec.harmonics),
            ));
        }
        if !(spec.base_period.is_finite() && spec.base_period > 0.0) {
            return Err(err(
                "base period".into(),
                format!("{} s is not a positive duration", spec.base_period),
            ));
        }
        let omega = 2.0 * std::f64::consts::PI / spec.base_period;
        let mut rng = SplitMix(spec.seed);
        let mut joints = Vec::new();
        let ranges = state_box
            .position
            .iter()
            .zip(&state_box.velocity)
            .zip(&state_box.acceleration);
        for (j, ((p, v), a)) in ranges.enumerate() {
            let symmetric = |r: &Range, what: &str| -> Result<f64, Error> {
                if r.lo <= 0.0 && 0.0 <= r.hi {
                    Ok((-r.lo).min(r.hi))
                } else {
                    Err(err(
                        format!("box {label}: {what} of joint {}", j + 1),
                        format!(
                            "the range [{}, {}] does not contain 0: a periodic motion's \
                             {what} takes both signs",
                            r.lo, r.hi
                        ),
                    ))
                }
            };
            let vmax = symmetric(v, "velocity")?;
            let amax = symmetric(a, "acceleration")?;
            if p.lo.is_nan() || p.hi.is_nan() || p.lo > p.hi {
                return Err(err(
                    format!("box {label}: position of joint {}", j + 1),
                    format!("empty range [{}, {}]", p.lo, p.hi),
                ));
            }
            let centre = 0.5 * (p.lo + p.hi);
            let half = 0.5 * (p.hi - p.lo);
            let mut amplitude = Vec::with_capacity(spec.harmonics);
            let mut phase = Vec::with_capacity(spec.harmonics);
            for k in 1..=spec.harmonics {
                let r = 0.5 + 0.5 * rng.unit();
                amplitude.push(r / (k * k) as f64);
                phase.push(2.0 * std::f64::consts::PI * rng.unit());
            }
            let mut series = JointSeries {
                centre,
                amplitude,
                phase,
            };
            fit_series(&mut series, omega, half, vmax, amax);
            joints.push(series);
        }
        Ok(FourierMotion { omega, joints })
    }

    /// Scales each joint's amplitudes by the largest factor for which the motion stays inside
    /// `state_box` (as [`FourierMotion::inside`] does, about the middle of each position
    /// range): what an optimiser of the motion's shape calls after each change. The box must
    /// be one `inside` accepts (velocity and acceleration ranges that contain 0).
    pub fn fit_into(&mut self, state_box: &StateBox) {
        let omega = self.omega;
        for (j, series) in self.joints.iter_mut().enumerate() {
            let (p, v, a) = (
                &state_box.position[j],
                &state_box.velocity[j],
                &state_box.acceleration[j],
            );
            series.centre = 0.5 * (p.lo + p.hi);
            let symmetric = |r: &Range| (-r.lo).min(r.hi).max(0.0);
            fit_series(
                series,
                omega,
                0.5 * (p.hi - p.lo),
                symmetric(v),
                symmetric(a),
            );
        }
    }

    /// `[Σ|a_k|, Σ k ω |a_k|, Σ k² ω² |a_k|]` of joint `j` (0-based): guaranteed bounds on
    /// `|q_j − c_j|`, `|q̇_j|`, `|q̈_j|`.
    pub fn bounds(&self, j: usize) -> [f64; 3] {
        bounds_of(&self.joints[j], self.omega)
    }

    /// Positions, velocities and accelerations at time `t`.
    pub fn state(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.joints.len();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (j, s) in self.joints.iter().enumerate() {
            let mut x = 0.0;
            let mut v = 0.0;
            let mut a = 0.0;
            for (k, (&amp, &ph)) in s.amplitude.iter().zip(&s.phase).enumerate() {
                let kw = (k + 1) as f64 * self.omega;
                let (sn, cs) = (kw * t + ph).sin_cos();
                x += amp * sn;
                v += amp * kw * cs;
                a -= amp * kw * kw * sn;
            }
            q[j] = s.centre + x;
            qd[j] = v;
            qdd[j] = a;
        }
        (q, qd, qdd)
    }

    /// The motion sampled at `0, Δt, 2Δt, …` up to `duration` (included when it is a
    /// multiple of `Δt`).
    pub fn sample(&self, sample_period: f64, duration: f64) -> Result<Trajectory, Error> {
        let n = sample_count(sample_period, duration)?;
        let mut traj = Trajectory {
            t: Vec::with_capacity(n),
            q: Vec::with_capacity(n),
            qd: Vec::with_capacity(n),
            qdd: Vec::with_capacity(n),
        };
        for i in 0..n {
            let t = i as f64 * sample_period;
            let (q, qd, qdd) = self.state(t);
            traj.t.push(t);
            traj.q.push(q);
            traj.qd.push(qd);
            traj.qdd.push(qdd);
        }
        Ok(traj)
    }
}

/// Scales `series`' amplitudes so that its three bounds fit the half-widths given.
fn fit_series(series: &mut JointSeries, omega: f64, half: f64, vmax: f64, amax: f64) {
    let [bp, bv, ba] = bounds_of(series, omega);
    let s = fit(half, bp).min(fit(vmax, bv)).min(fit(amax, ba)) * MARGIN;
    let s = if s.is_finite() { s } else { 0.0 };
    series.amplitude.iter_mut().for_each(|x| *x *= s);
}

fn bounds_of(s: &JointSeries, omega: f64) -> [f64; 3] {
    let mut b = [0.0; 3];
    for (k, a) in s.amplitude.iter().enumerate() {
        let kw = (k + 1) as f64 * omega;
        b[0] += a.abs();
        b[1] += kw * a.abs();
        b[2] += kw * kw * a.abs();
    }
    b
}

fn sample_count(sample_period: f64, duration: f64) -> Result<usize, Error> {
    let here = Path::new("(trajectory)");
    if !(sample_period.is_finite() && sample_period > 0.0) {
        return Err(Error::input(
            here,
            "sample period",
            format!("{sample_period} s is not a positive duration"),
        ));
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(Error::input(
            here,
            "duration",
            format!("{duration} s is not a duration"),
        ));
    }
    let steps = (duration / sample_period * (1.0 + 1e-12)).floor();
    if steps + 1.0 > MAX_SAMPLES as f64 {
        return Err(Error::input(
            here,
            "duration",
            format!("{duration} s at {sample_period} s is more than {MAX_SAMPLES} samples"),
        ));
    }
    Ok(steps as usize + 1)
}

/// Synthesizes and samples a motion inside `state_box` (see [`FourierMotion::inside`]).
pub fn synthesize(
    state_box: &StateBox,
    spec: &Synthesis,
    source: &Path,
    label: &str,
) -> Result<Trajectory, Error> {
    FourierMotion::inside(state_box, spec, source, label)?.sample(spec.sample_period, spec.duration)
}

/// The intersection of two boxes, `None` if it is empty for some range.
pub fn intersect(a: &StateBox, b: &StateBox) -> Option<StateBox> {
    let both = |x: &[Range], y: &[Range]| -> Option<Vec<Range>> {
        if x.len() != y.len() {
            return None;
        }
        x.iter()
            .zip(y)
            .map(|(r, s)| {
                let c = Range {
                    lo: r.lo.max(s.lo),
                    hi: r.hi.min(s.hi),
                };
                (c.lo <= c.hi).then_some(c)
            })
            .collect()
    };
    Some(StateBox {
        position: both(&a.position, &b.position)?,
        velocity: both(&a.velocity, &b.velocity)?,
        acceleration: both(&a.acceleration, &b.acceleration)?,
    })
}

/// The box the default validation motion stays in: the robot's `fsw_test` box (the paper's
/// Table VII) intersected with the simplification box, so that the guaranteed bounds apply
/// along it; the simplification box itself when there is no `fsw_test` box or the
/// intersection is empty. Returns the box and its label.
pub fn validation_box(
    robot: &crate::robot::Robot,
    simplification: &StateBox,
    simplification_label: &str,
) -> (String, StateBox) {
    if let Some(fsw) = robot.boxes.get("fsw_test") {
        if simplification_label == "fsw_test" {
            return ("fsw_test".to_string(), fsw.clone());
        }
        if let Some(b) = intersect(fsw, simplification) {
            if &b == fsw {
                return ("fsw_test".to_string(), b);
            }
            return (format!("fsw_test ∩ {simplification_label}"), b);
        }
    }
    (simplification_label.to_string(), simplification.clone())
}

/// A one-line description of a synthesized motion, for reports.
pub fn describe(spec: &Synthesis, label: &str, samples: usize) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "synthesized: {} harmonics per joint, base period {} s, seed {}, inside box {label}; \
         {samples} samples every {} ms over {} s",
        spec.harmonics,
        spec.base_period,
        spec.seed,
        spec.sample_period * 1000.0,
        spec.duration
    );
    s
}
