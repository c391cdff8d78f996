//! The pipeline, assembled once for the `Builder`, the command line and `build.rs`: load →
//! derive → base parameters → box → simplify → emit, with every choice in one [`Options`]
//! value and one set of defaults.

use std::path::Path;

use crate::emit::{emit_with_budget, Context, EmitOptions, Emitted, ErrorBudget, Form};
use crate::error::Error;
use crate::harmonic::Split;
use crate::model::Model;
use crate::params::{base_model, BaseModel};
use crate::robot::{self, Robot};
use crate::simplify::{simplify, Reference, Simplified, Thresholds};

/// Above this many harmonic terms the full model is not emitted even when asked for: its code
/// would be too large to compile comfortably, and `mod exact` is the exact model anyway.
pub const FULL_MODEL_TERM_LIMIT: usize = 20_000;

/// Every choice of a generation, with the defaults `generate` uses: `k_t = 3 %`,
/// `k_p = 1 %` (the paper's Section IV choice; its Section III figures use 5 % and 5 %),
/// `g = max`, the paper's split of `H`, the workspace box, `auto` forms, fused
/// multiply-adds, the `f32` module, no full model, no error budget.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Options {
    /// Step 2 threshold `k_t` (Eq. 16), a fraction in [0, 1).
    pub kt: f64,
    /// Step 3 threshold `k_p` (Eq. 17), a fraction in [0, 1).
    pub kp: f64,
    /// The map `g` of Eq. (16).
    pub g: Reference,
    /// What one term of `H` holds.
    pub split: Split,
    /// A named box of the robot file; `None`: the workspace.
    pub box_name: Option<String>,
    /// The form of the top-level functions.
    pub form: Form,
    /// Fused multiply-adds and the kernel's FMA code.
    pub fma: bool,
    /// Emit `mod f32`.
    pub f32: bool,
    /// Emit `mod full` (the exact model in harmonic form, for tests and reports; no
    /// controller needs it) and `coriolis_matrix`, where the model has at most
    /// [`FULL_MODEL_TERM_LIMIT`] terms; off by default.
    pub full: bool,
    /// Prune the recursive form to this error budget.
    pub budget: Option<ErrorBudget>,
    /// Emit `mod lanes` with this many states at once (2 to `emit::MAX_LANES`); off by default.
    pub lanes: Option<usize>,
}

impl Options {
    /// The default `k_t`: 3 %.
    pub const DEFAULT_KT: f64 = 0.03;
    /// The default `k_p`: 1 %.
    pub const DEFAULT_KP: f64 = 0.01;

    /// The thresholds, checked: an error names the option as `names` spells it (`--kt`,
    /// `Builder::kt`).
    pub fn thresholds(&self, names: ThresholdNames) -> Result<Thresholds, Error> {
        Ok(Thresholds {
            kt: check_fraction_option(names.kt, self.kt)?,
            kp: check_fraction_option(names.kp, self.kp)?,
            g: self.g,
            split: self.split,
        })
    }
}

/// How the caller spells the options `k_t` and `k_p`, so that an error about a threshold
/// names the option the user wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ThresholdNames {
    /// The option that set [`Options::kt`].
    pub kt: &'static str,
    /// The option that set [`Options::kp`].
    pub kp: &'static str,
}

impl ThresholdNames {
    /// The command line's `--kt` and `--kp`.
    pub const COMMAND_LINE: ThresholdNames = ThresholdNames {
        kt: "--kt",
        kp: "--kp",
    };
    /// [`Builder::kt`](crate::Builder::kt) and [`Builder::kp`](crate::Builder::kp).
    pub const BUILDER: ThresholdNames = ThresholdNames {
        kt: "Builder::kt",
        kp: "Builder::kp",
    };
    /// The fields of [`Options`], for a program that fills them itself.
    pub const OPTIONS: ThresholdNames = ThresholdNames {
        kt: "Options::kt",
        kp: "Options::kp",
    };
}

impl Default for Options {
    fn default() -> Self {
        Options {
            kt: Options::DEFAULT_KT,
            kp: Options::DEFAULT_KP,
            g: Reference::Max,
            split: Split::Paper,
            box_name: None,
            form: Form::Auto,
            fma: true,
            f32: true,
            full: false,
            budget: None,
            lanes: None,
        }
    }
}

/// A threshold as an option: a fraction in [0, 1).
pub fn check_fraction_option(option: &str, k: f64) -> Result<f64, Error> {
    if k.is_finite() && (0.0..1.0).contains(&k) {
        Ok(k)
    } else {
        Err(Error::option(
            option,
            format!("{k} is not a fraction in [0, 1) (5 % is 0.05)"),
        ))
    }
}

/// A robot simplified over its box: what every later use reads.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Simplification {
    /// The robot as loaded.
    pub robot: Robot,
    /// Its model in base parameters.
    pub base: BaseModel,
    /// The simplification, its box inside (`state_box`, `box_name`).
    pub simplified: Simplified,
}

/// Load → derive → base parameters → box → simplify, with the budget (when the options
/// give one) and the magnitudes checked.
/// `names` are the threshold options as the caller spells them, for errors.
pub fn simplify_file(
    path: &Path,
    options: &Options,
    names: ThresholdNames,
) -> Result<Simplification, Error> {
    let thresholds = options.thresholds(names)?;
    let robot = robot::load(path)?;
    if let Some(b) = &options.budget {
        b.check(robot.dof())?;
    }
    let base = derive_base_model(&robot)?;
    let (label, state_box) = named_box(&robot, options.box_name.as_deref(), "box")?;
    let simplified = simplify(&base, state_box, &label, thresholds);
    check_magnitudes(&robot, &base, &simplified)?;
    Ok(Simplification {
        robot,
        base,
        simplified,
    })
}

impl Simplification {
    /// The three, borrowed as one value: what the emitter reads.
    pub fn context(&self) -> Context<'_> {
        Context::new(&self.robot, &self.base, &self.simplified)
    }
}

/// What [`generate`] produced.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Generated {
    /// The robot's name: its module's name.
    pub name: String,
    /// The emitted module and its operation counts.
    pub emitted: Emitted,
    /// What the loader changed on the user's behalf, and plausibility warnings (also in the
    /// module's header).
    pub notes: Vec<robot::Note>,
    /// The files read, with their digests (also in the module's header).
    pub inputs: Vec<robot::InputFile>,
}

/// The whole pipeline: the robot file at `path` to its generated module.
/// `names` are the threshold options as the caller spells them, for errors.
pub fn generate(path: &Path, options: &Options, names: ThresholdNames) -> Result<Generated, Error> {
    if let Some(lanes) = options.lanes {
        if !(2..=crate::emit::MAX_LANES).contains(&lanes) {
            return Err(Error::option(
                "lanes",
                format!(
                    "{lanes} is not a number of lanes from 2 to {} (4 fills an AVX2 register \
                     with f64)",
                    crate::emit::MAX_LANES
                ),
            ));
        }
    }
    let simplification = simplify_file(path, options, names)?;
    let (robot, s) = (&simplification.robot, &simplification.simplified);
    // the full model's size decides whether `mod full` can be emitted
    let full_terms: usize = s.components().map(|c| c.compressed.len()).sum();
    let emit_options = EmitOptions {
        full: options.full && full_terms <= FULL_MODEL_TERM_LIMIT,
        coriolis: full_terms <= FULL_MODEL_TERM_LIMIT,
        f32: options.f32,
        form: options.form,
        fma: options.fma,
        lanes: options.lanes,
    };
    let emitted = emit_with_budget(
        &simplification.context(),
        emit_options,
        options.budget.as_ref(),
    );
    Ok(Generated {
        name: robot.name.clone(),
        emitted,
        notes: robot.notes.clone(),
        inputs: robot.inputs.clone(),
    })
}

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

/// The box named `name` (`None`: the workspace), or an error naming `field` and listing the
/// robot's boxes.
pub fn named_box<'a>(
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
