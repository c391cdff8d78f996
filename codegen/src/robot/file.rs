//! The robot description file (TOML): its schema, the conversion to SI units and the
//! construction of the validated [`Robot`]. The format is described field by field in
//! `docs/robot-format.md`.
//!
//! Parsing happens in two steps. serde reads the text into the raw structs below (unknown
//! keys, wrong types and missing fields are reported there, with toml's message), then
//! [`Builder`] converts units, resolves named lengths, builds the frames and runs the checks
//! of [`super::validate`]. Nothing here can panic on user data.

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::path::Path;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;

use super::error::RobotError;
use super::friction::{self, RawFriction};
use super::limits::{self, read_text, ChainSource, Quantity, MAX_DESCRIPTION_BYTES};
use super::types::{
    Constant, DhRow, Elementary, Frame, Inertials, InputFile, JointFriction, JointKind,
    LinkInertia, NamedConstant, Range, Robot, StateBox,
};
use super::urdf::{self, JointLimits, ReadOptions, TipSource};
use super::validate::{self, InertiaCheck};

/// Reads and validates the robot description at `path`: a robot TOML, whose chain is a DH
/// table (`[[frames]]`) or a URDF it references (`[urdf]`). A bare `.urdf` has no
/// acceleration limits: use [`load_urdf`] for it.
pub fn load(path: &Path) -> Result<Robot, RobotError> {
    if path
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("urdf"))
    {
        return Err(RobotError::new(path, "file", bare_urdf_advice(path)));
    }
    let text = read_text(path, "file", MAX_DESCRIPTION_BYTES)?;
    parse_str(&text, path)
}

/// What to write instead of giving a bare URDF: a robot TOML beside it that names it, with
/// the accelerations the URDF cannot give.
fn bare_urdf_advice(urdf: &Path) -> String {
    let file = urdf.file_name().unwrap_or_default().to_string_lossy();
    let stem = urdf.file_stem().unwrap_or_default().to_string_lossy();
    let name: String = stem
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    format!(
        "a URDF alone has no acceleration limits; write a robot TOML beside it, e.g. \
         {name}.toml:\n\
         \n    name = \"{name}\"\
         \n    angle_unit = \"rad\"\
         \n    length_unit = \"m\"\
         \n    gravity = [0.0, 0.0, -9.81]\
         \n    [urdf]\
         \n    file = \"{file}\"\
         \n    [workspace]\
         \n    acceleration = [...]  # one limit per moving joint: rad/s², m/s² if prismatic\
         \n\nand give that file instead (docs/robot-format.md, \"URDF input\"); a program can \
         call dynsimp_codegen::robot::load_urdf with the accelerations"
    )
}

/// Parses and validates a robot description given as text; `file` only names it in errors
/// (and becomes [`Robot::source`]), and locates a referenced URDF (relative to its folder).
pub fn parse_str(text: &str, file: &Path) -> Result<Robot, RobotError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    if table.contains_key("urdf") {
        for key in ["frames", "lengths", "links"] {
            if table.contains_key(key) {
                return Err(RobotError::new(
                    file,
                    key,
                    format!(
                        "a robot with [urdf] takes its chain and inertials from the URDF: remove \
                         `{key}` (give either [[frames]] and [[links]], or [urdf]; identified \
                         values go in [base_parameters])"
                    ),
                ));
            }
        }
        let raw: RawUrdfRobot = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        let mut robot = Builder::new(file).urdf_robot(raw)?;
        robot.inputs.insert(0, InputFile::of(file, text));
        return Ok(robot);
    }
    let raw: RawRobot = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    let mut robot = Builder::new(file).robot(raw)?;
    robot.inputs.insert(0, InputFile::of(file, text));
    Ok(robot)
}

/// The files a robot description reads: the TOML itself and, for `[urdf]`, the URDF (for
/// `cargo:rerun-if-changed` and for fingerprints of the input).
pub fn inputs(path: &Path) -> Result<Vec<std::path::PathBuf>, RobotError> {
    let mut files = vec![path.to_path_buf()];
    if path
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("urdf"))
    {
        return Ok(files);
    }
    let text = read_text(path, "file", MAX_DESCRIPTION_BYTES)?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| toml_error(&text, path, &e))?;
    if let Some(f) = table
        .get("urdf")
        .and_then(|u| u.get("file"))
        .and_then(|f| f.as_str())
    {
        files.push(urdf_path(path, f));
    }
    Ok(files)
}

/// A URDF named by a robot TOML: relative to the TOML's folder.
fn urdf_path(toml: &Path, file: &str) -> std::path::PathBuf {
    toml.parent().unwrap_or(Path::new("")).join(file)
}

/// Reads the chain from the root link to `tip` (`None`: the only leaf) of the URDF at
/// `path`, with the URDF's position and velocity limits as the workspace and the given
/// accelerations (SI: rad/s² or m/s², one range per moving joint). The robot's name is the
/// URDF's `<robot name>` made into a Rust identifier; gravity is `[0, 0, -9.81]` (z up).
pub fn load_urdf(
    path: &Path,
    tip: Option<&str>,
    acceleration: &[Range],
) -> Result<Robot, RobotError> {
    load_urdf_with(
        path,
        &UrdfOptions {
            tip,
            acceleration,
            ..UrdfOptions::default()
        },
    )
}

/// How [`load_urdf_with`] reads a URDF given without a robot file: the same choices as the
/// robot file's `[urdf]` table.
#[derive(Debug, Clone)]
pub struct UrdfOptions<'a> {
    /// The tip link (`None`: the only leaf).
    pub tip: Option<&'a str>,
    /// One acceleration range per moving joint (SI), which a URDF does not give.
    pub acceleration: &'a [Range],
    /// Joints made rigid, by name, each with the position it is locked at (SI; `freeze` of
    /// the robot file is a lock at 0).
    pub lock: BTreeMap<String, f64>,
    /// Take values within 1e-5 of a quarter turn as the quarter turn (reported as a note);
    /// `false` keeps the URDF as written.
    pub snap_quarter_turns: bool,
    /// Every element or attribute the reader does not know is an error; `false` reports
    /// only near misses of known names as errors and notes the rest.
    pub strict: bool,
}

impl Default for UrdfOptions<'_> {
    fn default() -> Self {
        UrdfOptions {
            tip: None,
            acceleration: &[],
            lock: BTreeMap::new(),
            snap_quarter_turns: true,
            strict: false,
        }
    }
}

/// [`load_urdf`] with every option of the robot file's `[urdf]` table. Like a robot file's
/// robot, the result carries the reader's notes (snapping, defaults) and the plausibility
/// warnings in `notes`.
pub fn load_urdf_with(path: &Path, urdf: &UrdfOptions) -> Result<Robot, RobotError> {
    let (tip, acceleration) = (urdf.tip, urdf.acceleration);
    let text = read_text(path, "file", MAX_DESCRIPTION_BYTES)?;
    let options = ReadOptions {
        tip,
        source: TipSource {
            file: path,
            field: "tip",
        },
        checks: &BTreeMap::new(),
        snap: urdf.snap_quarter_turns,
        freeze: &urdf.lock,
        units: (1.0, 1.0),
        strict: urdf.strict,
    };
    let chain = urdf::read_chain(&text, path, &options)?;
    limits::joint_count(chain.limits.len(), ChainSource::Urdf)
        .map_err(|r| RobotError::new(path, "robot", r))?;
    let name = module_name_from(&chain.robot_name);
    validate::module_name(&name).map_err(|r| RobotError::new(path, "robot.name", r))?;
    validate::count(
        acceleration.len(),
        chain.limits.len(),
        "acceleration ranges",
        "joint",
    )
    .map_err(|r| RobotError::new(path, "acceleration", r))?;
    for (i, r) in acceleration.iter().enumerate() {
        let field = format!("acceleration[{i}]");
        let check = limits::within(r.lo, Quantity::Acceleration)
            .and(limits::within(r.hi, Quantity::Acceleration))
            .and(validate::ordered_range(r.lo, r.hi));
        check.map_err(|reason| RobotError::new(path, field, reason))?;
    }
    let position = limit_positions(path, "position", &chain.limits)?;
    let velocity = limit_velocities(path, "velocity", &chain.limits)?;
    let mut robot = Robot {
        name,
        source: path.to_path_buf(),
        gravity: [0.0, 0.0, -9.81],
        lengths: BTreeMap::new(),
        frames: chain.frames,
        workspace: StateBox {
            position,
            velocity,
            acceleration: acceleration.to_vec(),
        },
        boxes: BTreeMap::new(),
        inertials: Inertials::Standard(chain.inertias),
        notes: chain.notes,
        friction: chain.friction,
        inputs: vec![InputFile::of(path, &text)],
    };
    let warnings = super::plausibility::warnings(&robot);
    robot.notes.extend(warnings);
    Ok(robot)
}

/// Why `given` ranges do not fit the URDF chain `limits`: the chain's joints by name, and
/// how to make the chain the one the ranges were written for.
fn chain_count_advice(given: usize, limits: &[JointLimits]) -> String {
    let expected = limits.len();
    let names: Vec<&str> = limits.iter().map(|l| l.name.as_str()).collect();
    let mut reason = format!(
        "{given} ranges given, expected {expected}, one per moving joint of the URDF chain \
         root -> tip: {}",
        names.join(", ")
    );
    if given < expected {
        // the joints past the ranges given: most often a gripper at the end of the path
        let extra = &limits[given..];
        let frozen: Vec<String> = extra.iter().map(|l| format!("{:?}", l.name)).collect();
        reason.push_str(&format!(
            "; if {} should not move (a gripper on the path), make {it} rigid in [urdf]: \
             freeze = [{}] (the chain may then also end before {it}: tip = {:?})",
            names[given..].join(", "),
            frozen.join(", "),
            extra[0].parent_link,
            it = if extra.len() == 1 { "it" } else { "them" },
        ));
    } else {
        reason.push_str(
            "; give one range per joint, or name the tip link the ranges were written for \
             ([urdf] tip)",
        );
    }
    reason
}

/// `<robot name="ur5-arm">` → `ur5_arm`.
fn module_name_from(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "robot_");
    }
    if validate::module_name(&out).is_err() {
        out.push_str("_robot");
    }
    out
}

/// Position ranges from the URDF limits; a continuous joint turns over `[-π, π]`, which
/// covers every configuration (the model is 2π-periodic in it).
fn limit_positions(
    file: &Path,
    field: &str,
    limits: &[JointLimits],
) -> Result<Vec<Range>, RobotError> {
    limits
        .iter()
        .map(|l| match (l.continuous, l.lower, l.upper) {
            (true, _, _) => Ok(Range {
                lo: -std::f64::consts::PI,
                hi: std::f64::consts::PI,
            }),
            (false, Some(lo), Some(hi)) if lo < hi => Ok(Range { lo, hi }),
            (false, Some(lo), Some(_)) => Err(RobotError::new(
                file,
                field,
                format!(
                    "the URDF gives joint `{}` the position limits lower = upper = {lo} \
                     (placeholder limits?): the box would be one point and the simplification \
                     would hold only there; give the position ranges here",
                    l.name
                ),
            )),
            _ => Err(RobotError::new(
                file,
                field,
                format!(
                    "the URDF gives joint `{}` no position limits (<limit lower=... upper=...>): \
                     give the position ranges here",
                    l.name
                ),
            )),
        })
        .collect()
}

fn limit_velocities(
    file: &Path,
    field: &str,
    limits: &[JointLimits],
) -> Result<Vec<Range>, RobotError> {
    limits
        .iter()
        .map(|l| match l.velocity {
            Some(v) if v > 0.0 => Ok(Range { lo: -v, hi: v }),
            Some(_) => Err(RobotError::new(
                file,
                field,
                format!(
                    "the URDF gives joint `{}` the velocity limit 0 (a placeholder?): the box \
                     would have no velocity and the simplification would drop every velocity \
                     term; give the velocity ranges here",
                    l.name
                ),
            )),
            None => Err(RobotError::new(
                file,
                field,
                format!(
                    "the URDF gives joint `{}` no velocity limit (<limit velocity=...>): give the \
                     velocity ranges here",
                    l.name
                ),
            )),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// The raw schema, as serde reads it.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    name: String,
    #[serde(default)]
    #[allow(dead_code)] // free text, read for its type only
    description: Option<String>,
    angle_unit: String,
    length_unit: String,
    gravity: Vec<f64>,
    #[serde(default)]
    lengths: BTreeMap<String, f64>,
    #[serde(default)]
    frames: Vec<RawFrame>,
    workspace: RawBox,
    #[serde(default)]
    boxes: BTreeMap<String, RawBox>,
    links: Option<Vec<RawLink>>,
    base_parameters: Option<BTreeMap<String, f64>>,
    friction: Option<RawFriction>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFrame {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    actuated: Option<bool>,
    alpha: Option<f64>,
    d: Option<RawLength>,
    theta: Option<f64>,
    r: Option<RawLength>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBox {
    angle_unit: Option<String>,
    position: Vec<RawBound>,
    velocity: Vec<RawBound>,
    acceleration: Vec<RawBound>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    #[serde(rename = "XX")]
    xx: Option<f64>,
    #[serde(rename = "XY")]
    xy: Option<f64>,
    #[serde(rename = "XZ")]
    xz: Option<f64>,
    #[serde(rename = "YY")]
    yy: Option<f64>,
    #[serde(rename = "YZ")]
    yz: Option<f64>,
    #[serde(rename = "ZZ")]
    zz: Option<f64>,
    #[serde(rename = "MX")]
    mx: Option<f64>,
    #[serde(rename = "MY")]
    my: Option<f64>,
    #[serde(rename = "MZ")]
    mz: Option<f64>,
    #[serde(rename = "M")]
    m: Option<f64>,
    #[serde(rename = "Ia")]
    ia: Option<f64>,
    mass: Option<f64>,
    com: Option<Vec<f64>>,
    inertia_com: Option<RawInertiaCom>,
    inertia_check: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInertiaCom {
    xx: f64,
    yy: f64,
    zz: f64,
    #[serde(default)]
    xy: f64,
    #[serde(default)]
    xz: f64,
    #[serde(default)]
    yz: f64,
}

/// A robot TOML whose chain and inertials come from a URDF.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUrdfRobot {
    name: String,
    #[serde(default)]
    #[allow(dead_code)] // free text, read for its type only
    description: Option<String>,
    angle_unit: String,
    length_unit: String,
    gravity: Vec<f64>,
    urdf: RawUrdf,
    workspace: RawUrdfBox,
    #[serde(default)]
    boxes: BTreeMap<String, RawUrdfBox>,
    friction: Option<RawFriction>,
    /// Identified values that replace the URDF's inertials (and friction).
    base_parameters: Option<BTreeMap<String, f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUrdf {
    file: String,
    tip: Option<String>,
    #[serde(default)]
    inertia_check: BTreeMap<String, String>,
    /// Joints made rigid at position 0.
    #[serde(default)]
    freeze: Vec<String>,
    /// Joints made rigid at a position (file units).
    #[serde(default)]
    lock: BTreeMap<String, f64>,
    #[serde(default = "yes")]
    snap_quarter_turns: bool,
    /// Every unknown URDF element or attribute is an error (else only near misses).
    #[serde(default)]
    strict: bool,
}

fn yes() -> bool {
    true
}

/// A box of a URDF robot: positions and velocities default to the URDF's limits.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUrdfBox {
    angle_unit: Option<String>,
    position: Option<Vec<RawBound>>,
    velocity: Option<Vec<RawBound>>,
    acceleration: Vec<RawBound>,
}

/// A length: a number, or the name of a `[lengths]` entry, optionally negated (`"-L1z"`).
#[derive(Debug)]
enum RawLength {
    Number(f64),
    Name(String),
}

impl<'de> Deserialize<'de> for RawLength {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawLength;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a length: a number, or a [lengths] name such as \"L1x\" or \"-L1z\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawLength, E> {
                Ok(RawLength::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawLength, E> {
                Ok(RawLength::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawLength, E> {
                Ok(RawLength::Number(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawLength, E> {
                Ok(RawLength::Name(v.to_string()))
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// An entry of a box: a number `v` (meaning `[-v, v]`) or a list (which must be `[lo, hi]`).
#[derive(Debug)]
enum RawBound {
    Number(f64),
    List(Vec<f64>),
}

impl<'de> Deserialize<'de> for RawBound {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawBound;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a range [lo, hi] or a single number v >= 0 meaning [-v, v]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawBound, E> {
                Ok(RawBound::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawBound, E> {
                Ok(RawBound::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawBound, E> {
                Ok(RawBound::Number(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawBound, A::Error> {
                let mut values = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    values.push(x);
                }
                Ok(RawBound::List(values))
            }
        }
        deserializer.deserialize_any(V)
    }
}

// ---------------------------------------------------------------------------------------
// From the raw schema to the validated robot.

/// Scale of a length unit to metres.
fn length_scale(unit: &str) -> Result<f64, String> {
    match unit {
        "m" => Ok(1.0),
        "mm" => Ok(1e-3),
        _ => Err(format!(
            "unknown length unit {unit:?}: expected \"m\" or \"mm\""
        )),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum AngleUnit {
    Deg,
    Rad,
}

fn angle_unit(unit: &str) -> Result<AngleUnit, String> {
    match unit {
        "deg" => Ok(AngleUnit::Deg),
        "rad" => Ok(AngleUnit::Rad),
        _ => Err(format!(
            "unknown angle unit {unit:?}: expected \"deg\" or \"rad\""
        )),
    }
}

/// `x` in radians. Whole multiples of 90° become exactly `k * FRAC_PI_2` (90 → `FRAC_PI_2`,
/// 180 → `PI`, −90 → `-FRAC_PI_2`), so that later stages recognise quarter turns exactly.
fn to_radians(x: f64, unit: AngleUnit) -> f64 {
    match unit {
        AngleUnit::Rad => positive_zero(x),
        AngleUnit::Deg => {
            let k = x / 90.0;
            if k == k.trunc() && k.abs() <= 1e12 && k * 90.0 == x {
                positive_zero(k * FRAC_PI_2)
            } else {
                x.to_radians()
            }
        }
    }
}

/// `-0.0` as `0.0`, so that the output never depends on the sign of a zero.
fn positive_zero(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

fn joint_kind(s: &str) -> Result<JointKind, String> {
    match s {
        "revolute" => Ok(JointKind::Revolute),
        "prismatic" => Ok(JointKind::Prismatic),
        "fixed" => Ok(JointKind::Fixed),
        _ => Err(format!(
            "unknown frame type {s:?}: expected \"revolute\", \"prismatic\" or \"fixed\""
        )),
    }
}

/// `"L1x"` → `(+1, "L1x")`, `"-L1z"` → `(−1, "L1z")`.
fn parse_length_name(s: &str) -> Result<(f64, &str), String> {
    let (sign, name) = match s.strip_prefix('-') {
        Some(rest) => (-1.0, rest),
        None => (1.0, s),
    };
    if validate::identifier(name).is_err() {
        let hint = if s.trim().parse::<f64>().is_ok() {
            " (write numbers without quotes)"
        } else {
            ""
        };
        return Err(format!(
            "malformed length {s:?}: expected a number, or a [lengths] name optionally with \
             a leading '-', such as \"L1x\" or \"-L1z\"{hint}"
        ));
    }
    Ok((sign, name))
}

struct Builder<'a> {
    file: &'a Path,
    length_scale: f64,
    angle_unit: AngleUnit,
    /// Named lengths, SI.
    lengths: BTreeMap<String, f64>,
}

impl<'a> Builder<'a> {
    fn new(file: &'a Path) -> Self {
        Builder {
            file,
            length_scale: 1.0,
            angle_unit: AngleUnit::Rad,
            lengths: BTreeMap::new(),
        }
    }

    fn err(&self, field: impl Into<String>, reason: impl Into<String>) -> RobotError {
        RobotError::new(self.file, field, reason)
    }

    /// Attaches the field to a check's reason.
    fn at<T>(&self, field: &str, r: Result<T, String>) -> Result<T, RobotError> {
        r.map_err(|reason| self.err(field, reason))
    }

    fn finite(&self, field: &str, x: f64) -> Result<f64, RobotError> {
        self.at(field, limits::finite(x))?;
        Ok(x)
    }

    /// `x` (SI) finite and within the limit of `q`.
    fn within(&self, field: &str, x: f64, q: Quantity) -> Result<f64, RobotError> {
        self.at(field, limits::within(x, q))?;
        Ok(x)
    }

    fn robot(mut self, raw: RawRobot) -> Result<Robot, RobotError> {
        self.at("name", validate::module_name(&raw.name))?;
        self.angle_unit = self.at("angle_unit", angle_unit(&raw.angle_unit))?;
        self.length_scale = self.at("length_unit", length_scale(&raw.length_unit))?;
        let gravity = self.gravity(&raw.gravity)?;
        self.lengths = self.lengths(&raw.lengths)?;
        let frames = self.frames(&raw.frames)?;
        let kinds: Vec<JointKind> = frames
            .iter()
            .map(|f| f.kind)
            .filter(|k| *k != JointKind::Fixed)
            .collect();
        self.at(
            "frames",
            limits::joint_count(kinds.len(), ChainSource::Frames),
        )?;
        let workspace = self.read_box("workspace", &raw.workspace, &kinds)?;
        let mut boxes = BTreeMap::new();
        for (name, b) in &raw.boxes {
            let field = format!("boxes.{name}");
            if name == "workspace" {
                return Err(self.err(
                    field,
                    "the name \"workspace\" is reserved for the [workspace] box",
                ));
            }
            self.at(&field, validate::identifier(name))?;
            boxes.insert(name.clone(), self.read_box(&field, b, &kinds)?);
        }
        let dof = kinds.len();
        // identified friction values in [base_parameters] are friction, not inertials
        let (base, base_friction) = match &raw.base_parameters {
            Some(b) => {
                let (inertial, f) =
                    friction::split_base(self.file, b, dof, raw.friction.is_some())?;
                (Some(inertial), f)
            }
            None => (None, vec![JointFriction::default(); dof]),
        };
        let inertials = self.inertials(&raw.links, &base, dof)?;
        let friction = friction::from_table(self.file, raw.friction.as_ref(), base_friction)?;
        let mut robot = Robot {
            name: raw.name,
            source: self.file.to_path_buf(),
            gravity,
            lengths: self.lengths,
            frames,
            workspace,
            boxes,
            inertials,
            friction,
            notes: Vec::new(),
            inputs: Vec::new(),
        };
        let warnings = super::plausibility::warnings(&robot);
        robot.notes.extend(warnings);
        if self.angle_unit == AngleUnit::Deg {
            let written: Vec<(String, f64)> = raw
                .frames
                .iter()
                .enumerate()
                .flat_map(|(k, f)| {
                    let alpha = f.alpha.map(|x| (format!("frames[{k}].alpha"), x));
                    let theta = f.theta.map(|x| (format!("frames[{k}].theta"), x));
                    alpha.into_iter().chain(theta)
                })
                .collect();
            robot
                .notes
                .extend(super::plausibility::radians_in_degrees(&written));
        }
        Ok(robot)
    }

    fn urdf_robot(mut self, raw: RawUrdfRobot) -> Result<Robot, RobotError> {
        self.at("name", validate::module_name(&raw.name))?;
        self.angle_unit = self.at("angle_unit", angle_unit(&raw.angle_unit))?;
        self.length_scale = self.at("length_unit", length_scale(&raw.length_unit))?;
        let gravity = self.gravity(&raw.gravity)?;
        let mut checks = BTreeMap::new();
        for (link, check) in &raw.urdf.inertia_check {
            let check = match check.as_str() {
                "physical" => InertiaCheck::Physical,
                "psd" => InertiaCheck::Psd,
                other => {
                    return Err(self.err(
                        format!("urdf.inertia_check.{link}"),
                        format!("unknown check {other:?}: expected \"physical\" or \"psd\""),
                    ))
                }
            };
            checks.insert(link.clone(), check);
        }
        if raw.urdf.file.trim().is_empty() {
            return Err(self.err("urdf.file", "the file name is empty"));
        }
        let path = urdf_path(self.file, &raw.urdf.file);
        let text = read_text(&path, "file", MAX_DESCRIPTION_BYTES).map_err(|e| {
            self.err(
                "urdf.file",
                format!("cannot read {}: {}", path.display(), e.reason),
            )
        })?;
        let freeze = self.frozen_joints(&raw.urdf)?;
        let options = ReadOptions {
            tip: raw.urdf.tip.as_deref(),
            source: TipSource {
                file: self.file,
                field: "urdf.tip",
            },
            checks: &checks,
            snap: raw.urdf.snap_quarter_turns,
            freeze: &freeze,
            units: (to_radians(1.0, self.angle_unit), self.length_scale),
            strict: raw.urdf.strict,
        };
        let chain = urdf::read_chain(&text, &path, &options)?;
        self.at(
            "urdf",
            limits::joint_count(chain.limits.len(), ChainSource::Urdf),
        )?;
        let workspace = self.urdf_box("workspace", &raw.workspace, &chain.limits)?;
        let mut boxes = BTreeMap::new();
        for (name, b) in &raw.boxes {
            let field = format!("boxes.{name}");
            if name == "workspace" {
                return Err(self.err(
                    field,
                    "the name \"workspace\" is reserved for the [workspace] box",
                ));
            }
            self.at(&field, validate::identifier(name))?;
            boxes.insert(name.clone(), self.urdf_box(&field, b, &chain.limits)?);
        }
        // identified values replace the URDF's inertials and <dynamics>; else the file's
        // friction arrays override the URDF's <dynamics>
        let (inertials, friction) = match &raw.base_parameters {
            Some(_) if raw.friction.is_some() => {
                return Err(self.err(
                    "friction",
                    "[friction] is not allowed next to [base_parameters] on a URDF robot: the                      identified values replace the URDF's inertials and <dynamics>; give the                      friction as FVj, FSj, OFFj in [base_parameters]",
                ))
            }
            Some(b) => {
                let dof = chain.friction.len();
                let (inertial, f) =
                    friction::split_base(self.file, b, dof, raw.friction.is_some())?;
                let inertials = self.inertials(&None, &Some(inertial), dof)?;
                (inertials, friction::from_table(self.file, None, f)?)
            }
            None => (
                Inertials::Standard(chain.inertias),
                friction::from_table(self.file, raw.friction.as_ref(), chain.friction)?,
            ),
        };
        let mut robot = Robot {
            name: raw.name,
            source: self.file.to_path_buf(),
            gravity,
            lengths: BTreeMap::new(),
            frames: chain.frames,
            workspace,
            boxes,
            inertials,
            friction,
            notes: chain.notes,
            inputs: vec![InputFile::of(&path, &text)],
        };
        let warnings = super::plausibility::warnings(&robot);
        robot.notes.extend(warnings);
        Ok(robot)
    }

    /// The joints `[urdf]` makes rigid (`freeze`, `lock`), with their lock positions in the
    /// file's units.
    fn frozen_joints(&self, raw: &RawUrdf) -> Result<BTreeMap<String, f64>, RobotError> {
        let mut out = BTreeMap::new();
        for (k, name) in raw.freeze.iter().enumerate() {
            if out.insert(name.clone(), 0.0).is_some() {
                return Err(self.err(format!("urdf.freeze[{k}]"), format!("`{name}` twice")));
            }
        }
        for (name, x) in &raw.lock {
            let field = format!("urdf.lock.{name}");
            let x = self.finite(&field, *x)?;
            if out.insert(name.clone(), x).is_some() {
                return Err(self.err(field, format!("`{name}` is also in urdf.freeze")));
            }
        }
        Ok(out)
    }

    /// A box of a URDF robot: the file's ranges (in its units), or the URDF's limits (SI).
    fn urdf_box(
        &self,
        prefix: &str,
        raw: &RawUrdfBox,
        limits: &[JointLimits],
    ) -> Result<StateBox, RobotError> {
        let unit = match &raw.angle_unit {
            Some(u) => self.at(&format!("{prefix}.angle_unit"), angle_unit(u))?,
            None => self.angle_unit,
        };
        let kinds: Vec<JointKind> = limits.iter().map(|l| l.kind).collect();
        for (key, given) in [
            ("position", raw.position.as_ref().map(Vec::len)),
            ("velocity", raw.velocity.as_ref().map(Vec::len)),
            ("acceleration", Some(raw.acceleration.len())),
        ] {
            if let Some(n) = given.filter(|&n| n != limits.len()) {
                return Err(self.err(format!("{prefix}.{key}"), chain_count_advice(n, limits)));
            }
        }
        let position = match &raw.position {
            Some(p) => self.ranges(prefix, "position", p, &kinds, unit, false)?,
            None => limit_positions(self.file, &format!("{prefix}.position"), limits)?,
        };
        let velocity = match &raw.velocity {
            Some(v) => self.ranges(prefix, "velocity", v, &kinds, unit, true)?,
            None => limit_velocities(self.file, &format!("{prefix}.velocity"), limits)?,
        };
        let acceleration = self.ranges(
            prefix,
            "acceleration",
            &raw.acceleration,
            &kinds,
            unit,
            true,
        )?;
        Ok(StateBox {
            position,
            velocity,
            acceleration,
        })
    }

    fn gravity(&self, g: &[f64]) -> Result<[f64; 3], RobotError> {
        let [x, y, z] = g else {
            return Err(self.err(
                "gravity",
                format!(
                    "expected 3 components [gx, gy, gz] (m/s^2), got {}",
                    g.len()
                ),
            ));
        };
        let mut out = [0.0; 3];
        for (i, (o, v)) in out.iter_mut().zip([x, y, z]).enumerate() {
            *o = positive_zero(self.within(&format!("gravity[{i}]"), *v, Quantity::Gravity)?);
        }
        Ok(out)
    }

    fn lengths(&self, raw: &BTreeMap<String, f64>) -> Result<BTreeMap<String, f64>, RobotError> {
        let mut out = BTreeMap::new();
        for (name, v) in raw {
            let field = format!("lengths.{name}");
            self.at(&field, validate::identifier(name))?;
            let v = self.finite(&field, *v)?;
            let v = self.within(&field, v * self.length_scale, Quantity::Length)?;
            out.insert(name.clone(), positive_zero(v));
        }
        Ok(out)
    }

    /// A DH angle (alpha, theta), SI.
    fn angle(&self, field: &str, x: Option<f64>) -> Result<Constant, RobotError> {
        let x = self.finite(field, x.unwrap_or(0.0))?;
        let x = self.within(field, to_radians(x, self.angle_unit), Quantity::Angle)?;
        Ok(Constant::number(x))
    }

    /// A DH length (d, r), SI, keeping the name of a named length.
    fn length(&self, field: &str, x: &Option<RawLength>) -> Result<Constant, RobotError> {
        match x {
            None => Ok(Constant::number(0.0)),
            Some(RawLength::Number(v)) => {
                let v = self.finite(field, *v)?;
                let v = self.within(field, v * self.length_scale, Quantity::Length)?;
                Ok(Constant::number(positive_zero(v)))
            }
            Some(RawLength::Name(s)) => {
                let (sign, name) = self.at(field, parse_length_name(s))?;
                let Some(v) = self.lengths.get(name) else {
                    let known: Vec<&str> = self.lengths.keys().map(String::as_str).collect();
                    return Err(self.err(
                        field,
                        format!(
                            "{name:?} is not in [lengths] (known: {})",
                            if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            }
                        ),
                    ));
                };
                Ok(Constant {
                    value: positive_zero(sign * v),
                    symbol: Some(NamedConstant {
                        name: name.to_string(),
                        sign,
                    }),
                })
            }
        }
    }

    fn frames(&self, raw: &[RawFrame]) -> Result<Vec<Frame>, RobotError> {
        if raw.is_empty() {
            return Err(self.err(
                "frames",
                "the chain is empty: give at least one [[frames]] entry with a joint",
            ));
        }
        let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
        let mut frames = Vec::with_capacity(raw.len());
        for (j, f) in raw.iter().enumerate() {
            let at = |key: &str| format!("frames[{j}].{key}");
            if f.name.is_empty() {
                return Err(self.err(at("name"), "the frame name is empty"));
            }
            if let Some(first) = seen.insert(&f.name, j) {
                return Err(self.err(
                    at("name"),
                    format!("duplicate frame name {:?} (also frames[{first}])", f.name),
                ));
            }
            frames.push(self.frame(j, f)?);
        }
        if frames.iter().all(|f| f.kind == JointKind::Fixed) {
            return Err(self.err(
                "frames",
                "no joint: every frame is fixed; a chain needs a revolute or prismatic frame",
            ));
        }
        Ok(frames)
    }

    fn frame(&self, j: usize, f: &RawFrame) -> Result<Frame, RobotError> {
        let at = |key: &str| format!("frames[{j}].{key}");
        let kind = self.at(&at("type"), joint_kind(&f.kind))?;
        let actuated = match (kind, f.actuated) {
            (JointKind::Fixed, Some(true)) => {
                return Err(self.err(at("actuated"), "a fixed frame has no joint to actuate"))
            }
            (JointKind::Fixed, _) => false,
            (_, a) => a.unwrap_or(true),
        };
        let dh = DhRow {
            alpha: self.angle(&at("alpha"), f.alpha)?,
            d: self.length(&at("d"), &f.d)?,
            theta: self.angle(&at("theta"), f.theta)?,
            r: self.length(&at("r"), &f.r)?,
        };
        let (motions, offset) = match kind {
            JointKind::Revolute => (
                vec![
                    Elementary::RotX(dh.alpha.clone()),
                    Elementary::TransX(dh.d.clone()),
                    Elementary::TransZ(dh.r.clone()),
                ],
                dh.theta.clone(),
            ),
            JointKind::Prismatic => (
                vec![
                    Elementary::RotX(dh.alpha.clone()),
                    Elementary::TransX(dh.d.clone()),
                    Elementary::RotZ(dh.theta.clone()),
                ],
                dh.r.clone(),
            ),
            JointKind::Fixed => (
                vec![
                    Elementary::RotX(dh.alpha.clone()),
                    Elementary::TransX(dh.d.clone()),
                    Elementary::RotZ(dh.theta.clone()),
                    Elementary::TransZ(dh.r.clone()),
                ],
                Constant::number(0.0),
            ),
        };
        let placement = motions
            .into_iter()
            .filter(|m| !elementary_constant(m).is_zero())
            .collect();
        Ok(Frame {
            name: f.name.clone(),
            kind,
            actuated,
            placement,
            offset,
            dh: Some(dh),
            link: None,
        })
    }

    /// A range bound of joint `i`, SI: radians for a revolute joint, metres for a prismatic
    /// one (velocities and accelerations alike).
    fn bound(&self, x: f64, kind: JointKind, unit: AngleUnit) -> f64 {
        match kind {
            JointKind::Prismatic => positive_zero(x * self.length_scale),
            _ => to_radians(x, unit),
        }
    }

    fn read_box(
        &self,
        prefix: &str,
        raw: &RawBox,
        kinds: &[JointKind],
    ) -> Result<StateBox, RobotError> {
        let unit = match &raw.angle_unit {
            Some(u) => self.at(&format!("{prefix}.angle_unit"), angle_unit(u))?,
            None => self.angle_unit,
        };
        Ok(StateBox {
            position: self.ranges(prefix, "position", &raw.position, kinds, unit, false)?,
            velocity: self.ranges(prefix, "velocity", &raw.velocity, kinds, unit, true)?,
            acceleration: self.ranges(
                prefix,
                "acceleration",
                &raw.acceleration,
                kinds,
                unit,
                true,
            )?,
        })
    }

    fn ranges(
        &self,
        prefix: &str,
        key: &str,
        raw: &[RawBound],
        kinds: &[JointKind],
        unit: AngleUnit,
        symmetric_allowed: bool,
    ) -> Result<Vec<Range>, RobotError> {
        let field = format!("{prefix}.{key}");
        self.at(
            &field,
            validate::count(raw.len(), kinds.len(), "ranges", "joint"),
        )?;
        let mut out = Vec::with_capacity(raw.len());
        for (i, (b, kind)) in raw.iter().zip(kinds).enumerate() {
            let field = format!("{field}[{i}]");
            let (lo, hi) = match b {
                RawBound::Number(v) if symmetric_allowed => {
                    let v = self.finite(&field, *v)?;
                    self.at(&field, validate::symmetric_bound(v))?;
                    (-v, v)
                }
                RawBound::Number(v) => {
                    return Err(self.err(
                        &field,
                        format!("a position range is two numbers [lo, hi], got the number {v}"),
                    ))
                }
                RawBound::List(values) => {
                    let (lo, hi) = self.at(&field, validate::pair(values))?;
                    (self.finite(&field, lo)?, self.finite(&field, hi)?)
                }
            };
            self.at(&field, validate::ordered_range(lo, hi))?;
            let lo = self.bound(lo, *kind, unit);
            // Conversion is monotone up to rounding; keep lo <= hi exactly.
            let hi = self.bound(hi, *kind, unit).max(lo);
            let q = range_quantity(key, *kind);
            self.within(&field, lo, q)?;
            self.within(&field, hi, q)?;
            out.push(Range { lo, hi });
        }
        Ok(out)
    }

    fn inertials(
        &self,
        links: &Option<Vec<RawLink>>,
        base: &Option<BTreeMap<String, f64>>,
        moving: usize,
    ) -> Result<Inertials, RobotError> {
        match (links, base) {
            (Some(_), Some(_)) => Err(self.err(
                "base_parameters",
                "give either [[links]] or [base_parameters], not both",
            )),
            (None, None) => Err(self.err(
                "links",
                "no inertial parameters: give [[links]] (one per moving frame) or \
                 [base_parameters]",
            )),
            (Some(links), None) => {
                self.at(
                    "links",
                    validate::count(links.len(), moving, "[[links]] entries", "moving frame"),
                )?;
                let mut out = Vec::with_capacity(links.len());
                for (i, l) in links.iter().enumerate() {
                    out.push(self.link(i, l)?);
                }
                Ok(Inertials::Standard(out))
            }
            (None, Some(base)) => {
                if base.is_empty() {
                    return Err(self.err("base_parameters", "the table is empty"));
                }
                for (name, v) in base {
                    let field = format!("base_parameters.{name}");
                    self.within(&field, *v, Quantity::BaseParameter)?;
                }
                Ok(Inertials::Base(
                    base.iter()
                        .map(|(k, v)| (k.clone(), positive_zero(*v)))
                        .collect(),
                ))
            }
        }
    }

    fn link(&self, i: usize, l: &RawLink) -> Result<LinkInertia, RobotError> {
        let field = format!("links[{i}]");
        let at = |key: &str| format!("{field}.{key}");
        let khalil = [
            ("XX", l.xx),
            ("XY", l.xy),
            ("XZ", l.xz),
            ("YY", l.yy),
            ("YZ", l.yz),
            ("ZZ", l.zz),
            ("MX", l.mx),
            ("MY", l.my),
            ("MZ", l.mz),
            ("M", l.m),
        ];
        let khalil_given: Vec<&str> = khalil
            .iter()
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| *k)
            .collect();
        let urdf_given: Vec<&str> = [
            ("mass", l.mass.is_some()),
            ("com", l.com.is_some()),
            ("inertia_com", l.inertia_com.is_some()),
        ]
        .iter()
        .filter(|(_, given)| *given)
        .map(|(k, _)| *k)
        .collect();
        let ia = self.finite(&at("Ia"), l.ia.unwrap_or(0.0))?;
        self.at(&at("Ia"), validate::rotor_inertia(ia))?;
        let mut li = match (khalil_given.is_empty(), urdf_given.is_empty()) {
            (false, false) => {
                return Err(self.err(
                    &field,
                    format!(
                        "mixes Khalil standard parameters ({}) with URDF-style ones ({}); \
                         use one style per link",
                        khalil_given.join(", "),
                        urdf_given.join(", ")
                    ),
                ))
            }
            (true, true) => {
                return Err(self.err(
                    &field,
                    "no inertial parameters: give XX XY XZ YY YZ ZZ MX MY MZ M, or mass, com \
                     and inertia_com",
                ))
            }
            (false, true) => self.khalil_link(&field, &khalil)?,
            (true, false) => self.urdf_link(&field, l)?,
        };
        li.ia = ia;
        self.at(&field, validate::inertia_magnitudes(&li))?;
        self.at(&field, validate::first_moments_need_mass(&li))?;
        let check = match l.inertia_check.as_deref() {
            None | Some("physical") => InertiaCheck::Physical,
            Some("psd") => InertiaCheck::Psd,
            Some(other) => {
                return Err(self.err(
                    at("inertia_check"),
                    format!("unknown check {other:?}: expected \"physical\" or \"psd\""),
                ))
            }
        };
        self.at(&field, validate::inertia_tensor(&li, check))?;
        Ok(li)
    }

    fn khalil_link(
        &self,
        field: &str,
        values: &[(&str, Option<f64>); 10],
    ) -> Result<LinkInertia, RobotError> {
        let mut v = [0.0; 10];
        for (out, (key, value)) in v.iter_mut().zip(values) {
            let at = format!("{field}.{key}");
            let Some(x) = value else {
                return Err(self.err(
                    at,
                    "parameter has no value (a Khalil-style link needs all ten of XX XY XZ YY \
                     YZ ZZ MX MY MZ M)",
                ));
            };
            let q = match *key {
                "M" => Quantity::Mass,
                "MX" | "MY" | "MZ" => Quantity::FirstMoment,
                _ => Quantity::Inertia,
            };
            // first moments are checked in SI below, after the length unit
            *out = match q {
                Quantity::FirstMoment => self.finite(&at, *x)?,
                _ => self.within(&at, *x, q)?,
            };
        }
        let [xx, xy, xz, yy, yz, zz, mx, my, mz, m] = v;
        self.at(&format!("{field}.M"), validate::mass(m))?;
        let s = self.length_scale;
        Ok(LinkInertia {
            xx,
            xy,
            xz,
            yy,
            yz,
            zz,
            mx: mx * s,
            my: my * s,
            mz: mz * s,
            m,
            ia: 0.0,
        })
    }

    /// URDF style (mass, centre of mass, inertia about it) by the parallel-axis theorem.
    fn urdf_link(&self, field: &str, l: &RawLink) -> Result<LinkInertia, RobotError> {
        let at = |key: &str| format!("{field}.{key}");
        let missing = |key: &str| {
            self.err(
                at(key),
                "missing: a URDF-style link needs mass, com and inertia_com",
            )
        };
        let m = self.within(
            &at("mass"),
            l.mass.ok_or_else(|| missing("mass"))?,
            Quantity::Mass,
        )?;
        self.at(&at("mass"), validate::mass(m))?;
        let com = l.com.as_ref().ok_or_else(|| missing("com"))?;
        let [cx, cy, cz] = com[..] else {
            return Err(self.err(
                at("com"),
                format!("expected 3 coordinates [x, y, z], got {}", com.len()),
            ));
        };
        let mut c = [0.0; 3];
        for (k, (o, v)) in c.iter_mut().zip([cx, cy, cz]).enumerate() {
            let v = self.finite(&format!("{field}.com[{k}]"), v)? * self.length_scale;
            *o = self.within(&format!("{field}.com[{k}]"), v, Quantity::Length)?;
        }
        let [cx, cy, cz] = c;
        let i = l
            .inertia_com
            .as_ref()
            .ok_or_else(|| missing("inertia_com"))?;
        let ic = |key: &str, v: f64| {
            self.within(&format!("{field}.inertia_com.{key}"), v, Quantity::Inertia)
        };
        let (ixx, iyy, izz) = (ic("xx", i.xx)?, ic("yy", i.yy)?, ic("zz", i.zz)?);
        let (ixy, ixz, iyz) = (ic("xy", i.xy)?, ic("xz", i.xz)?, ic("yz", i.yz)?);
        Ok(LinkInertia {
            xx: ixx + m * (cy * cy + cz * cz),
            yy: iyy + m * (cx * cx + cz * cz),
            zz: izz + m * (cx * cx + cy * cy),
            xy: ixy - m * cx * cy,
            xz: ixz - m * cx * cz,
            yz: iyz - m * cy * cz,
            mx: m * cx,
            my: m * cy,
            mz: m * cz,
            m,
            ia: 0.0,
        })
    }
}

/// What a range of a box holds: `key` is `position`, `velocity` or `acceleration`.
fn range_quantity(key: &str, kind: JointKind) -> Quantity {
    match (key, kind) {
        ("velocity", _) => Quantity::Velocity,
        ("acceleration", _) => Quantity::Acceleration,
        (_, JointKind::Prismatic) => Quantity::Length,
        _ => Quantity::Angle,
    }
}

fn elementary_constant(m: &Elementary) -> &Constant {
    match m {
        Elementary::RotX(c)
        | Elementary::RotY(c)
        | Elementary::RotZ(c)
        | Elementary::TransX(c)
        | Elementary::TransY(c)
        | Elementary::TransZ(c) => c,
    }
}

// ---------------------------------------------------------------------------------------
// toml's errors as RobotErrors.

fn toml_error(text: &str, file: &Path, e: &toml::de::Error) -> RobotError {
    let message = e.message().trim().to_string();
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|rest| rest.split('`').next())
        .map(str::to_string);
    let Some(span) = e.span() else {
        let field = missing.unwrap_or_else(|| "(document)".to_string());
        return RobotError::new(file, field, message);
    };
    let start = span.start.min(text.len());
    let (line, column) = line_column(text, start);
    // toml gives a missing field of the top-level table the empty span 0..0.
    let top_level = missing.is_some() && span.is_empty();
    let path = if top_level {
        None
    } else {
        key_path_at(text, start).filter(|p| !p.is_empty())
    };
    let field = match (path, missing) {
        (Some(p), Some(m)) if !p.ends_with(&format!(".{m}")) && p != m => format!("{p}.{m}"),
        (Some(p), _) => p,
        (None, Some(m)) => m,
        (None, None) => format!("line {line}"),
    };
    RobotError::new(
        file,
        field,
        format!("{message} (line {line}, column {column})"),
    )
}

/// 1-based line and column (in characters) of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut line = 1;
    let mut column = 1;
    for (i, c) in text.char_indices() {
        if i >= offset {
            break;
        }
        if c == '\n' {
            line += 1;
            column = 1;
        } else {
            column += 1;
        }
    }
    (line, column)
}

/// Best-effort dotted key path (`frames[2].alpha`, `workspace.position[3]`) of what is at
/// byte `offset` of a TOML document, for error messages: a light scan that knows table
/// headers, arrays of tables, keys, strings, comments and nested arrays. `None` when the
/// offset is in no key's reach (at the top, before any key).
fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let mut scan = Scan {
        text,
        pos: 0,
        table: String::new(),
        counts: BTreeMap::new(),
    };
    scan.run(offset)
}

struct Scan<'t> {
    text: &'t str,
    pos: usize,
    /// The current table's path, array-of-tables indices included (`frames[2]`).
    table: String,
    /// How many `[[x]]` headers were seen, per path.
    counts: BTreeMap<String, usize>,
}

/// One level of nesting inside a value: an array (with the index of the current element)
/// or an inline table.
enum Nest {
    Array(usize),
    Table,
}

impl Scan<'_> {
    fn peek(&self) -> Option<char> {
        self.text.get(self.pos..).and_then(|s| s.chars().next())
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }

    fn starts_with(&self, s: &str) -> bool {
        self.text.get(self.pos..).is_some_and(|t| t.starts_with(s))
    }

    fn join(&self, key: &str) -> String {
        if self.table.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.table)
        }
    }

    fn skip_to_eol(&mut self) {
        while let Some(c) = self.peek() {
            if c == '\n' {
                break;
            }
            self.bump();
        }
    }

    /// Skips a string starting at the current quote.
    fn skip_string(&mut self) {
        let (delim, multi) = if self.starts_with("\"\"\"") {
            ("\"\"\"", true)
        } else if self.starts_with("'''") {
            ("'''", true)
        } else if self.starts_with("\"") {
            ("\"", false)
        } else {
            ("'", false)
        };
        let literal = delim.starts_with('\'');
        self.pos += delim.len();
        while let Some(c) = self.peek() {
            if self.starts_with(delim) {
                self.pos += delim.len();
                // A multi-line string may end with up to two extra quotes.
                while multi && self.starts_with(&delim[..1]) {
                    self.pos += 1;
                }
                return;
            }
            if c == '\n' && !multi {
                return;
            }
            self.bump();
            if c == '\\' && !literal {
                self.bump();
            }
        }
    }

    /// Reads a dotted key or header up to (not including) `stop`, unquoting its parts.
    fn read_key(&mut self, stop: &[char]) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut current = String::new();
        while let Some(c) = self.peek() {
            if stop.contains(&c) || c == '\n' {
                break;
            }
            match c {
                '"' | '\'' => {
                    let start = self.pos + 1;
                    self.skip_string();
                    let end = self.pos.saturating_sub(1).max(start);
                    current.push_str(self.text.get(start..end).unwrap_or(""));
                }
                '.' => {
                    parts.push(std::mem::take(&mut current).trim().to_string());
                    self.bump();
                }
                _ => {
                    current.push(c);
                    self.bump();
                }
            }
        }
        parts.push(current.trim().to_string());
        parts.join(".")
    }

    fn run(&mut self, offset: usize) -> Option<String> {
        loop {
            // Start of a line.
            while matches!(self.peek(), Some(' ' | '\t' | '\r' | '\n')) {
                self.bump();
            }
            let line_start = self.pos;
            match self.peek() {
                None => return None,
                Some('#') => {
                    self.skip_to_eol();
                    if self.pos >= offset {
                        return (!self.table.is_empty()).then(|| self.table.clone());
                    }
                }
                Some('[') => {
                    let array = self.starts_with("[[");
                    self.pos += if array { 2 } else { 1 };
                    let name = self.read_key(&[']']);
                    self.table = if array {
                        let n = self.counts.entry(name.clone()).or_insert(0);
                        *n += 1;
                        format!("{name}[{}]", *n - 1)
                    } else {
                        name
                    };
                    self.skip_to_eol();
                    if self.pos >= offset {
                        return Some(self.table.clone());
                    }
                }
                Some(_) => {
                    let key = self.read_key(&['=']);
                    let path = self.join(&key);
                    if self.pos >= offset || self.peek() != Some('=') {
                        return Some(path);
                    }
                    self.bump();
                    if let Some(p) = self.value(offset, path) {
                        return Some(p);
                    }
                }
            }
            if self.pos == line_start {
                // Nothing consumed: avoid looping on odd input.
                self.bump();
            }
        }
    }

    /// Scans a value to its end; returns the path if `offset` lies inside it.
    fn value(&mut self, offset: usize, path: String) -> Option<String> {
        let mut nest: Vec<Nest> = Vec::new();
        let here = |nest: &[Nest]| {
            let mut p = path.clone();
            for n in nest {
                if let Nest::Array(i) = n {
                    p.push_str(&format!("[{i}]"));
                }
            }
            p
        };
        loop {
            if self.pos >= offset {
                return Some(here(&nest));
            }
            let c = self.peek()?;
            match c {
                '\n' if nest.is_empty() => return None,
                '#' => self.skip_to_eol(),
                '"' | '\'' => self.skip_string(),
                '[' => {
                    nest.push(Nest::Array(0));
                    self.bump();
                }
                '{' => {
                    nest.push(Nest::Table);
                    self.bump();
                }
                ']' | '}' => {
                    nest.pop();
                    self.bump();
                }
                ',' => {
                    if let Some(Nest::Array(i)) = nest.last_mut() {
                        *i += 1;
                    }
                    self.bump();
                }
                _ => {
                    self.bump();
                }
            }
        }
    }
}
