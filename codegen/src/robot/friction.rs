//! Joint friction of a robot file: the `[friction]` table (one array per coefficient), the
//! URDF's `<dynamics damping friction>` it overrides, and identified values `FVj`, `FSj`,
//! `OFFj` in `[base_parameters]`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::error::RobotError;
use super::types::JointFriction;
use super::validate;

/// The three coefficients, in SYMORO's names: viscous `FV`, Coulomb (*frottement sec*) `FS`,
/// offset `OFF`.
pub const SYMBOLS: [&str; 3] = ["FV", "FS", "OFF"];

/// `[friction]`: per coefficient one number per joint, SI.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFriction {
    #[serde(rename = "FV")]
    fv: Option<Vec<f64>>,
    #[serde(rename = "FS")]
    fs: Option<Vec<f64>>,
    #[serde(rename = "OFF")]
    off: Option<Vec<f64>>,
}

fn set(f: &mut JointFriction, k: usize, v: f64) {
    match k {
        0 => f.viscous = v,
        1 => f.coulomb = v,
        _ => f.offset = v,
    }
}

/// The friction of `dof` joints: `defaults` (the URDF's, or zeros) with each array of the
/// table replacing its coefficient for every joint. `FV` and `FS` dissipate, so they are
/// not negative.
pub(super) fn from_table(
    file: &Path,
    raw: Option<&RawFriction>,
    mut defaults: Vec<JointFriction>,
) -> Result<Vec<JointFriction>, RobotError> {
    let Some(raw) = raw else {
        return Ok(defaults);
    };
    let dof = defaults.len();
    for (k, values) in [&raw.fv, &raw.fs, &raw.off].into_iter().enumerate() {
        let Some(values) = values else { continue };
        let field = format!("friction.{}", SYMBOLS[k]);
        validate::count(values.len(), dof, "values", "joint")
            .map_err(|r| RobotError::new(file, &field, r))?;
        for (j, &v) in values.iter().enumerate() {
            let at = format!("{field}[{j}]");
            super::limits::within(v, super::limits::Quantity::Friction)
                .map_err(|r| RobotError::new(file, &at, r))?;
            if k < 2 && v < 0.0 {
                return Err(RobotError::new(
                    file,
                    at,
                    format!(
                        "{} is a dissipative coefficient and must be >= 0, got {v}",
                        SYMBOLS[k]
                    ),
                ));
            }
            set(&mut defaults[j], k, v + 0.0);
        }
    }
    Ok(defaults)
}

/// `FV3` → (0, 2): the coefficient index and the 0-based joint.
fn parse_name(name: &str) -> Option<(usize, usize)> {
    let (k, digits) = SYMBOLS.iter().enumerate().find_map(|(k, s)| {
        name.strip_prefix(s)
            .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
            .map(|d| (k, d))
    })?;
    let j: usize = digits.parse().ok()?;
    j.checked_sub(1).map(|j| (k, j))
}

/// Moves the friction values `FVj`, `FSj`, `OFFj` out of a `[base_parameters]` table; the
/// rest are the inertial base parameters. With a `[friction]` table too, that is an error.
pub(super) fn split_base(
    file: &Path,
    base: &BTreeMap<String, f64>,
    dof: usize,
    table_given: bool,
) -> Result<(BTreeMap<String, f64>, Vec<JointFriction>), RobotError> {
    let mut inertial = BTreeMap::new();
    let mut friction = vec![JointFriction::default(); dof];
    for (name, &v) in base {
        let Some((k, j)) = parse_name(name) else {
            inertial.insert(name.clone(), v);
            continue;
        };
        let field = format!("base_parameters.{name}");
        if j >= dof {
            return Err(RobotError::new(
                file,
                field,
                format!("joint {} does not exist: the robot has {dof} joints", j + 1),
            ));
        }
        if table_given {
            return Err(RobotError::new(
                file,
                field,
                "friction is given in [friction] too: give it in one place",
            ));
        }
        set(&mut friction[j], k, v);
    }
    Ok((inertial, friction))
}
