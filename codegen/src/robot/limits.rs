//! What the generator accepts, as documented limits checked before any work starts: the
//! number of joints, the size of an input file, the kind of file, and the magnitude of every
//! physical value.
//!
//! The magnitudes are far beyond any real robot yet small enough that every product the
//! model forms (a mass times lengths squared times a velocity squared, summed over a chain)
//! stays a finite `f32`, the narrowest type the generated code computes in. A value beyond
//! them is a unit mistake or garbage, and is rejected with its field rather than left to
//! overflow into `inf` bounds or a constant the emitter cannot write.

use std::io::Read;
use std::path::Path;

use super::error::RobotError;

/// The most joints a robot may have. The harmonic form grows steeply with the number of
/// joints (README, "Pipeline time per robot"): 7 joints take seconds, a general 8-joint
/// chain 96 s and 0.3 GB, 10 joints minutes and gigabytes; so the limit is checked before
/// the symbolic stage starts.
pub const MAX_JOINTS: usize = 7;

/// The largest robot TOML or URDF read, in bytes (real URDFs are well below 1 MB).
pub const MAX_DESCRIPTION_BYTES: u64 = 16 << 20;

/// The largest data file read (states JSON, trajectory CSV), in bytes.
#[cfg(feature = "identify")]
pub const MAX_DATA_BYTES: u64 = 256 << 20;

/// A physical quantity with the largest magnitude accepted for it (SI).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Metres: lengths, centres of mass, prismatic positions.
    Length,
    /// Radians: twists and joint angles.
    Angle,
    /// kg.
    Mass,
    /// kg m²: inertia tensor entries (about the frame origin: a mass at a lever), rotor
    /// inertias.
    Inertia,
    /// kg m: first moments.
    FirstMoment,
    /// rad/s or m/s.
    Velocity,
    /// rad/s² or m/s².
    Acceleration,
    /// m/s², a component of gravity.
    Gravity,
    /// An identified base-parameter value (kg m², kg m or kg).
    BaseParameter,
    /// A joint friction coefficient: viscous (N m s/rad, N s/m), Coulomb or offset (N m, N).
    Friction,
}

impl Quantity {
    /// The largest magnitude accepted and its unit.
    pub const fn limit(self) -> (f64, &'static str) {
        match self {
            Quantity::Length => (1e3, "m"),
            Quantity::Angle => (1e3, "rad"),
            Quantity::Mass => (1e6, "kg"),
            Quantity::Inertia => (1e12, "kg m^2"),
            Quantity::FirstMoment => (1e9, "kg m"),
            Quantity::Velocity => (1e4, "per s"),
            Quantity::Acceleration => (1e6, "per s^2"),
            Quantity::Gravity => (1e3, "m/s^2"),
            Quantity::BaseParameter => (1e12, "SI"),
            Quantity::Friction => (1e7, "N m (s/rad)"),
        }
    }
}

/// Neither NaN nor infinite.
pub(super) fn finite(x: f64) -> Result<(), String> {
    if x.is_nan() {
        Err("value is NaN".to_string())
    } else if x.is_infinite() {
        Err(format!("value is infinite ({x})"))
    } else {
        Ok(())
    }
}

/// `x` (SI) is finite and within the limit of `q`.
pub(super) fn within(x: f64, q: Quantity) -> Result<(), String> {
    finite(x)?;
    let (max, unit) = q.limit();
    if x.abs() <= max {
        Ok(())
    } else {
        Err(format!(
            "{x:e} is beyond the largest accepted magnitude {max:e} {unit} (after conversion \
             to SI): a unit mistake? (the limits are in docs/robot-format.md, \"Limits\")"
        ))
    }
}

/// Where a chain's joints come from, for the advice of [`joint_count`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ChainSource {
    /// `[[frames]]` of a robot TOML.
    Frames,
    /// A URDF's path root → tip.
    Urdf,
}

/// The number of joints is at most [`MAX_JOINTS`].
pub(super) fn joint_count(n: usize, source: ChainSource) -> Result<(), String> {
    if n <= MAX_JOINTS {
        return Ok(());
    }
    let advice = match source {
        ChainSource::Frames => {
            "give a joint that does not move as a frame of type = \"fixed\" (its DH row stays)"
        }
        ChainSource::Urdf => {
            "make joints that do not move rigid with [urdf] freeze = [...], or end the chain \
             earlier with [urdf] tip = \"...\""
        }
    };
    Err(format!(
        "{n} joints: at most {MAX_JOINTS} are supported (the symbolic model grows steeply with \
         the number of joints); {advice}"
    ))
}

/// Reads the text of an input file: a regular file (not a FIFO, a device or a directory,
/// which could block or never end), at most `max_bytes` long, UTF-8.
pub fn read_text(path: &Path, field: &str, max_bytes: u64) -> Result<String, RobotError> {
    let err = |reason: String| RobotError::new(path, field, reason);
    let meta = regular_file(path, field)?;
    if meta.len() > max_bytes {
        return Err(err(too_large(meta.len(), max_bytes)));
    }
    let file = std::fs::File::open(path).map_err(|e| err(format!("cannot read the file: {e}")))?;
    // the length can change between the check and the read: never read more than the limit
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(err(too_large(bytes.len() as u64, max_bytes)));
    }
    String::from_utf8(bytes).map_err(|e| {
        err(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// The metadata of `path`, an existing regular file (symbolic links followed); an error
/// naming `field` otherwise.
pub fn regular_file(path: &Path, field: &str) -> Result<std::fs::Metadata, RobotError> {
    let err = |reason: String| RobotError::new(path, field, reason);
    let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        return Err(err(format!(
            "not a regular file (a {}): give the path of a file",
            kind_of(&meta)
        )));
    }
    Ok(meta)
}

fn too_large(len: u64, max: u64) -> String {
    format!("the file has {len} bytes or more, beyond the limit of {max} bytes")
}

fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if meta.is_dir() {
        "directory"
    } else {
        "special file"
    }
}
