//! The validated robot description every later stage reads.
//!
//! All values are SI (radians, metres, kilograms) once parsed; the file's units are gone.

use std::collections::BTreeMap;
use std::path::PathBuf;

/// A geometric constant of the description (a length, or an angle of a fixed rotation).
///
/// `symbol` keeps the name the file gave it (`L1x`, with `sign` −1 for `"-L1z"`), so the
/// symbolic model can print `2*L5*MY6` as the paper does. Unnamed non-zero values get a
/// name made up from the frame and field (`d3`, `r4`) by the symbolic stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// The value in SI units, sign included.
    pub value: f64,
    /// The file's name for the magnitude, and the sign it was written with.
    pub symbol: Option<NamedConstant>,
}

/// A reference to a named length (`[lengths]` table) with the sign it was used with.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedConstant {
    /// The length's name in the `[lengths]` table.
    pub name: String,
    /// +1.0 or −1.0.
    pub sign: f64,
}

impl Constant {
    /// An unnamed value (SI).
    pub fn number(value: f64) -> Self {
        Constant {
            value,
            symbol: None,
        }
    }
    /// Whether the value is exactly 0.
    pub fn is_zero(&self) -> bool {
        self.value == 0.0
    }
}

/// One elementary fixed motion of a joint's placement, applied left to right.
#[derive(Debug, Clone, PartialEq)]
pub enum Elementary {
    /// Rotation about x by the angle (rad).
    RotX(Constant),
    /// Rotation about y by the angle (rad).
    RotY(Constant),
    /// Rotation about z by the angle (rad).
    RotZ(Constant),
    /// Translation along x by the length (m).
    TransX(Constant),
    /// Translation along y by the length (m).
    TransY(Constant),
    /// Translation along z by the length (m).
    TransZ(Constant),
}

/// How frame j moves relative to its fixed placement: always about or along its local z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// σ = 0: θ = q + offset.
    Revolute,
    /// σ = 1: r = q + offset.
    Prismatic,
    /// σ = 2: a frame fixed to its antecedent (tool frame).
    Fixed,
}

impl JointKind {
    /// Khalil's σ.
    pub fn sigma(self) -> u8 {
        match self {
            JointKind::Revolute => 0,
            JointKind::Prismatic => 1,
            JointKind::Fixed => 2,
        }
    }
}

/// The modified Denavit–Hartenberg row of a frame, as given in the file (SI units).
///
/// Transform from frame j−1 to j: `Rot(x, α) · Trans(x, d) · Rot(z, θ) · Trans(z, r)`.
/// For a revolute joint `theta` is the offset added to q; for a prismatic one `r` is.
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    /// `α` (rad).
    pub alpha: Constant,
    /// `d` (m).
    pub d: Constant,
    /// `θ` (rad).
    pub theta: Constant,
    /// `r` (m).
    pub r: Constant,
}

/// A frame of the serial chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The file's label for the frame (`"1"`, `"t"`).
    pub name: String,
    /// How the joint moves.
    pub kind: JointKind,
    /// Khalil's μ: 1 if the joint is motorised.
    pub actuated: bool,
    /// The fixed part of the placement relative to the antecedent frame, applied before the
    /// joint's own motion about/along z. For DH: `[RotX(α), TransX(d), TransZ(r)]` plus
    /// `RotZ(θ)` for a prismatic joint (r of a prismatic joint and θ of a revolute joint are
    /// the offsets below instead).
    pub placement: Vec<Elementary>,
    /// θ offset (revolute) or r offset (prismatic); zero for a fixed frame.
    pub offset: Constant,
    /// The DH row as parsed, when the frame came from a DH table (reported by `model --json`).
    pub dh: Option<DhRow>,
    /// The link that moves with the frame where the description names links (a URDF
    /// joint's child link, the tip link of a tool frame); the generated header lists it.
    pub link: Option<String>,
}

/// A closed range `[lo, hi]` in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Ranges of joint positions, velocities and accelerations, one per joint (Table II).
#[derive(Debug, Clone, PartialEq)]
pub struct StateBox {
    /// Joint positions (rad or m).
    pub position: Vec<Range>,
    /// Joint velocities (rad/s or m/s).
    pub velocity: Vec<Range>,
    /// Joint accelerations (rad/s² or m/s²).
    pub acceleration: Vec<Range>,
}

/// Khalil's standard inertial parameters of one link, about the link frame's origin, in that
/// frame. The inertia tensor is `[[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkInertia {
    /// `XX` (kg·m²).
    pub xx: f64,
    /// `XY` (kg·m²).
    pub xy: f64,
    /// `XZ` (kg·m²).
    pub xz: f64,
    /// `YY` (kg·m²).
    pub yy: f64,
    /// `YZ` (kg·m²).
    pub yz: f64,
    /// `ZZ` (kg·m²).
    pub zz: f64,
    /// `MX`: mass times the x of the centre of mass (kg·m).
    pub mx: f64,
    /// `MY`: mass times the y of the centre of mass (kg·m).
    pub my: f64,
    /// `MZ`: mass times the z of the centre of mass (kg·m).
    pub mz: f64,
    /// `M`: mass (kg).
    pub m: f64,
    /// Rotor inertia of the joint's actuator, seen at the joint.
    pub ia: f64,
}

impl LinkInertia {
    /// The parameters in Khalil's order `XX XY XZ YY YZ ZZ MX MY MZ M Ia`.
    pub fn as_array(&self) -> [f64; 11] {
        [
            self.xx, self.xy, self.xz, self.yy, self.yz, self.zz, self.mx, self.my, self.mz,
            self.m, self.ia,
        ]
    }
}

/// Where the inertial values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Inertials {
    /// One entry per moving frame, in chain order (fixed frames carry none).
    Standard(Vec<LinkInertia>),
    /// Identified base-parameter values by name (`ZZ4R = 142.5`); names are checked against
    /// the base parameters of the model by the `params` stage.
    Base(BTreeMap<String, f64>),
}

/// Something the loader did to a value on the user's behalf, or a value it finds
/// implausible: never silent, it is printed by `model` (text and `--json`), written into the
/// generated module's header, and warnings go to standard error.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Note {
    /// Whether a value was changed or looks wrong.
    pub kind: NoteKind,
    /// Where: `joint[j2].origin.rpy`, `workspace.position[1]`.
    pub field: String,
    /// What was done or found.
    pub text: String,
}

/// What a [`Note`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NoteKind {
    /// A value the loader changed or supplied (a quarter turn snapped, a URDF default).
    Adjusted,
    /// A value that is valid but likely a unit mistake (degrees in a `rad` file).
    Warning,
    /// Content of an input the reader does not use and skipped (a URDF element or
    /// attribute the dynamics does not need).
    Ignored,
}

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.kind {
            NoteKind::Adjusted => "adjusted",
            NoteKind::Warning => "warning",
            NoteKind::Ignored => "ignored",
        };
        write!(f, "{kind}: {}: {}", self.field, self.text)
    }
}

/// Joint friction of one joint, SI (N·m or N for a prismatic joint):
/// `F_fr = FV q̇ + FS sign(q̇) + OFF`, SYMORO's viscous `FV`, Coulomb (dry, *frottement sec*)
/// `FS` and offset `OFF`, with `sign(0) = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointFriction {
    /// Viscous coefficient `FV` (N·m·s/rad, or N·s/m).
    pub viscous: f64,
    /// Coulomb coefficient `FS` (N·m, or N).
    pub coulomb: f64,
    /// Constant offset `OFF` (N·m, or N).
    pub offset: f64,
}

impl JointFriction {
    /// `[FV, FS, OFF]`.
    pub fn as_array(&self) -> [f64; 3] {
        [self.viscous, self.coulomb, self.offset]
    }

    /// Whether all three coefficients are 0.
    pub fn is_zero(&self) -> bool {
        self.as_array().iter().all(|&x| x == 0.0)
    }
}

/// A parsed and validated robot description.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// The file it was read from (for error messages of later stages).
    pub source: PathBuf,
    /// Gravity acceleration vector in the base frame (m/s²), e.g. `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// Named lengths of the description (Table VI), SI.
    pub lengths: BTreeMap<String, f64>,
    /// The chain, base outwards. Frame j's antecedent is frame j−1 (frame 0 = base).
    pub frames: Vec<Frame>,
    /// The workspace box (Table II), one range per joint (non-fixed frame).
    pub workspace: StateBox,
    /// Further named boxes (`fsw_test`, Table VII).
    pub boxes: BTreeMap<String, StateBox>,
    /// The inertial values.
    pub inertials: Inertials,
    /// What the loader changed on the user's behalf, and plausibility warnings.
    pub notes: Vec<Note>,
    /// Joint friction, one per joint (all zero when the file gives none).
    pub friction: Vec<JointFriction>,
    /// Every file the description was read from (the robot file first, then a URDF it
    /// references), with the digest of the bytes read: what the generated header records
    /// and what a build script reruns on.
    pub inputs: Vec<InputFile>,
}

/// A file read to build a [`Robot`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// The file's path.
    pub path: PathBuf,
    /// SHA-256 of the bytes read, in lower-case hex.
    pub sha256: String,
}

impl InputFile {
    /// `path` and the digest of `text`, its contents as read.
    pub fn of(path: &std::path::Path, text: &str) -> InputFile {
        use sha2::Digest;
        let digest = sha2::Sha256::digest(text.as_bytes());
        InputFile {
            path: path.to_path_buf(),
            sha256: digest.iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

impl Robot {
    /// Whether the model includes friction: only if the file gives a non-zero value.
    pub fn models_friction(&self) -> bool {
        self.friction.iter().any(|f| !f.is_zero())
    }

    /// Number of joints (frames that are not fixed).
    pub fn dof(&self) -> usize {
        self.frames
            .iter()
            .filter(|f| f.kind != JointKind::Fixed)
            .count()
    }

    /// The moving frames, in order: joint i (0-based) is `joints()[i]`.
    pub fn joints(&self) -> impl Iterator<Item = &Frame> {
        self.frames.iter().filter(|f| f.kind != JointKind::Fixed)
    }

    /// A box by name: `None` or `"workspace"` is the workspace box.
    pub fn state_box(&self, name: Option<&str>) -> Option<&StateBox> {
        match name {
            None | Some("workspace") => Some(&self.workspace),
            Some(n) => self.boxes.get(n),
        }
    }
}
