//! The stages chained for callers that start from a file: load → derive → base parameters.

use std::path::Path;

use crate::error::Error;
use crate::model::Model;
use crate::params::{base_model, BaseModel};
use crate::robot::{self, Robot};
use crate::simplify::Simplified;

/// Derives the symbolic model of `robot` and rewrites it in base parameters.
pub fn derive_base_model(robot: &Robot) -> Result<BaseModel, Error> {
    let model = Model::derive(robot).map_err(|source| Error::TooManyVariables {
        file: robot.source.clone(),
        source,
    })?;
    Ok(base_model(robot, model)?)
}

/// Loads the robot description at `path` and derives its model in base parameters.
pub fn load_base_model(path: &Path) -> Result<(Robot, BaseModel), Error> {
    let robot = robot::load(path)?;
    let base = derive_base_model(&robot)?;
    Ok((robot, base))
}

/// A threshold (`k_t`, `k_p`) as given by a user: a fraction in [0, 1).
pub fn check_fraction(file: &Path, flag: &str, k: f64) -> Result<f64, Error> {
    if k.is_finite() && (0.0..1.0).contains(&k) {
        Ok(k)
    } else {
        Err(Error::input(
            file,
            flag,
            format!("{k} is not a fraction in [0, 1) (5 % is 0.05)"),
        ))
    }
}

/// The box named `name` (`None`: the workspace), or an error naming `field` and listing the
/// robot's boxes.
pub fn state_box<'a>(
    robot: &'a Robot,
    name: Option<&str>,
    field: &str,
) -> Result<(String, &'a crate::robot::StateBox), Error> {
    let label = name.unwrap_or("workspace").to_string();
    match robot.state_box(name) {
        Some(b) => Ok((label, b)),
        None => {
            let mut known = vec!["workspace".to_string()];
            known.extend(robot.boxes.keys().cloned());
            Err(Error::input(
                &robot.source,
                field,
                format!("no box named `{label}`; the file has {}", known.join(", ")),
            ))
        }
    }
}

/// The largest magnitude a bound or a constant of the simplified model may reach: well
/// inside `f32` (3.4e38), the narrowest type the generated code computes in, so that the
/// single-precision constants and their rounding analysis stay finite.
pub const MAX_MODEL_MAGNITUDE: f64 = 1e30;

/// Every base-parameter value, enclosure and error bound of `s` is finite and at most
/// [`MAX_MODEL_MAGNITUDE`]; otherwise an error naming the first component that is not, so
/// that no `inf` or `NaN` reaches a report or a generated module. The robot file's limits
/// (docs/robot-format.md, "Limits") keep real inputs far from this; it is the last guard.
pub fn check_magnitudes(robot: &Robot, base: &BaseModel, s: &Simplified) -> Result<(), Error> {
    let bad = |x: f64| x.is_nan() || x.abs() > MAX_MODEL_MAGNITUDE;
    let fail = |what: String, x: f64| {
        Err(Error::input(
            &robot.source,
            "(magnitudes)",
            format!(
                "{what} is {x:e}, beyond {MAX_MODEL_MAGNITUDE:e}: the robot's values are too \
                 large for a model in f32/f64 (check the units of masses, lengths and ranges)"
            ),
        ))
    };
    for p in &base.params {
        if bad(p.value) {
            return fail(format!("the base parameter {}", p.name), p.value);
        }
    }
    for c in s.components() {
        let parts = [
            ("enclosure", c.compressed_interval.norm()),
            ("simplified enclosure", c.simplified_interval.norm()),
            ("error bound", c.error_bound()),
        ];
        for (what, x) in parts {
            if bad(x) {
                return fail(format!("the {what} of {}", c.name), x);
            }
        }
    }
    for (i, x) in s.tau_bounds.iter().enumerate() {
        if bad(*x) {
            return fail(format!("the error bound of tau{}", i + 1), *x);
        }
    }
    Ok(())
}
