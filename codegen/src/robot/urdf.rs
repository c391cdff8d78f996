//! URDF import: the serial chain from the root link to a tip link, as the frames and
//! standard inertial parameters of a [`super::Robot`].
//!
//! The format is described in `docs/robot-format.md` ("URDF input"). In short:
//!
//! - Every moving joint on the path root → tip becomes one frame. Its `placement` is, left to
//!   right: the rotation that undoes the previous frame's axis alignment (below), then for
//!   each fixed joint on the path since the previous moving joint and for the joint itself
//!   the URDF origin, translation first (`TransX/Y/Z`, zeros left out) then the rotation
//!   `R = Rz(yaw)·Ry(pitch)·Rx(roll)` as `RotZ(yaw), RotY(pitch), RotX(roll)` (zeros left
//!   out); last, the axis alignment: a fixed rotation taking local z to the joint axis
//!   (quarter turns for ±x, ±y, ±z; `RotZ(φ), RotY(θ)` for a general axis), so that the
//!   joint turns about (slides along) local z as every later stage expects. Fixed joints
//!   after the last moving joint give one fixed (tool) frame named after the tip link.
//! - A moving joint's child link and every link fixed to it (by fixed joints, on the path
//!   or in side branches) form one body; their inertials are moved into the joint's frame
//!   (rotated tensors, parallel-axis theorem) and summed into Khalil's standard parameters
//!   about the frame origin. Links before the first moving joint are the fixed base and
//!   ignored.
//! - Angles within 1e-5 rad of a multiple of π/2 (URDF files often write `1.5708` or
//!   `1.570796325`), and axes within 1e-5 rad of a coordinate axis, are taken exactly.
//! - A length is named after where it comes from, the joint and the axis of its origin
//!   (`elbow_joint_z`; a frozen prismatic joint's position `slider_position`), so that editing
//!   a length renames nothing. Equal magnitudes are one constant for the symbolic stage (exact
//!   cancellations stay exact), named after their first place in chain order.
//!
//! Everything the file says that cannot be modelled is an error naming the element
//! (`joint[elbow].axis`, `link[forearm].inertial`) and the line.

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

use super::error::RobotError;
use super::limits::{self, Quantity};
use super::near_miss;
use super::types::{
    Constant, Elementary, Frame, JointFriction, JointKind, LinkInertia, NamedConstant, Note,
    NoteKind,
};
use super::validate::{self, InertiaCheck};

/// Angles (and axis directions) this close to a quarter turn are taken as the quarter turn.
pub(crate) const SNAP_RADIANS: f64 = 1e-5;

/// A joint's `<limit>`: lower and upper position, velocity (each absent if not given).
type PositionAndVelocityLimits = (Option<f64>, Option<f64>, Option<f64>);

/// Position and velocity limits of a moving joint as the URDF gives them (SI).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointLimits {
    pub name: String,
    pub kind: JointKind,
    /// A `continuous` joint: no position limits, its range is one turn.
    pub continuous: bool,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub velocity: Option<f64>,
    /// The link the joint moves from: the tip that ends the chain just before it.
    pub parent_link: String,
}

/// The chain read from a URDF.
#[derive(Debug, Clone)]
pub(crate) struct UrdfChain {
    /// `<robot name>`.
    pub robot_name: String,
    pub frames: Vec<Frame>,
    /// One per moving frame, in chain order.
    pub inertias: Vec<LinkInertia>,
    /// One per moving frame, in chain order.
    pub limits: Vec<JointLimits>,
    /// Values the reader changed or supplied (snapped quarter turns, URDF defaults, locks).
    pub notes: Vec<Note>,
    /// One per moving frame: `<dynamics damping>` as `FV`, `friction` as `FS` (0 if absent).
    pub friction: Vec<JointFriction>,
}

/// How to read a URDF: the robot TOML's `[urdf]` keys other than `file`.
pub(crate) struct ReadOptions<'a> {
    /// The tip link (`None`: the only leaf).
    pub tip: Option<&'a str>,
    /// Where the options come from, for their errors (`urdf.tip`, `urdf.freeze`).
    pub source: TipSource<'a>,
    /// How strictly each link's inertia is checked (by link name; physical when absent).
    pub checks: &'a BTreeMap<String, InertiaCheck>,
    /// Take angles and axes within [`SNAP_RADIANS`] of a quarter turn as the quarter turn.
    pub snap: bool,
    /// Joints made rigid, with the position each is locked at, in the robot file's units.
    pub freeze: &'a BTreeMap<String, f64>,
    /// Radians per angle unit and metres per length unit of the robot file.
    pub units: (f64, f64),
    /// Every unknown attribute or element is an error, not only near misses of known names.
    pub strict: bool,
}

/// Where the tip was named (the robot TOML's `urdf.tip`, or an argument), for its errors.
pub(crate) struct TipSource<'a> {
    pub file: &'a Path,
    pub field: &'a str,
}

type Mat3 = [[f64; 3]; 3];
type Vec3 = [f64; 3];

#[derive(Debug, Clone)]
struct Origin {
    xyz: Vec3,
    rpy: Vec3,
    /// Motions after the rotation: a frozen joint's motion at its lock position.
    after: Vec<Elementary>,
}

/// `<mimic joint multiplier offset>`: `q = multiplier · q_leader + offset`.
#[derive(Debug, Clone)]
struct Mimic {
    leader: String,
    multiplier: f64,
    offset: f64,
}

#[derive(Debug, Clone)]
struct Inertial {
    origin: Origin,
    mass: f64,
    /// About the centre of mass, in the inertial frame: ixx ixy ixz iyy iyz izz.
    inertia: [f64; 6],
}

#[derive(Debug, Clone)]
struct Link {
    name: String,
    line: u32,
    inertial: Option<Inertial>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

#[derive(Debug, Clone)]
struct Joint {
    name: String,
    line: u32,
    kind: Kind,
    parent: String,
    child: String,
    origin: Origin,
    axis: Vec3,
    lower: Option<f64>,
    upper: Option<f64>,
    velocity: Option<f64>,
    mimic: Option<Mimic>,
    /// `<dynamics damping friction>`.
    friction: JointFriction,
}

/// Reads the chain from the root link to the tip (or to the only leaf) of the URDF `text`
/// read from `file`, as `options` say.
pub(crate) fn read_chain(
    text: &str,
    file: &Path,
    options: &ReadOptions<'_>,
) -> Result<UrdfChain, RobotError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        RobotError::new(
            file,
            format!("line {}", pos.row),
            format!("malformed XML: {e}"),
        )
    })?;
    let p = Parser {
        doc: &doc,
        file,
        line_starts: line_starts(text),
        snap: options.snap,
        strict: options.strict,
        notes: RefCell::new(Vec::new()),
    };
    let (robot_name, links, mut joints) = p.robot()?;
    let link_names: BTreeSet<&str> = links.iter().map(|l| l.name.as_str()).collect();
    for name in options.checks.keys() {
        if !link_names.contains(name.as_str()) {
            return Err(RobotError::new(
                options.source.file,
                format!("urdf.inertia_check.{name}"),
                format!("the URDF has no link `{name}`"),
            ));
        }
    }
    let mut notes = p.notes.into_inner();
    freeze(file, &mut joints, options, &mut notes)?;
    let tree = Tree::new(file, &links, &joints)?;
    let tip = tree.tip(options.tip, &options.source)?;
    let path = tree.path_to(tip);
    tree.check_branches(&path, tip)?;
    check_mimics(file, &joints)?;
    let (frames, inertias, limits, friction) =
        build_chain(file, &tree, &path, tip, options.checks)?;
    Ok(UrdfChain {
        robot_name,
        frames,
        inertias,
        limits,
        notes,
        friction,
    })
}

/// Makes the joints `options.freeze` names rigid at their lock positions: each becomes a
/// fixed joint whose origin ends with the joint's motion there (about or along its axis,
/// exactly: the axis alignment, the motion along z, the alignment undone). A frozen mimic
/// joint follows its leader's lock position.
fn freeze(
    file: &Path,
    joints: &mut [Joint],
    options: &ReadOptions<'_>,
    notes: &mut Vec<Note>,
) -> Result<(), RobotError> {
    let index: BTreeMap<String, usize> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.clone(), k))
        .collect();
    // a lock position in SI, by the joint's kind
    let si = |k: usize, x: f64| match joints[k].kind {
        Kind::Prismatic => x * options.units.1,
        _ => x * options.units.0,
    };
    // a lock given a position other than 0 is `lock.NAME`; a frozen one (at 0) `freeze`
    let field_of = |name: &str, own: f64| {
        if own != 0.0 {
            format!("urdf.lock.{name}")
        } else {
            format!("urdf.freeze[{name}]")
        }
    };
    let mut locks = Vec::new();
    for (name, own) in options.freeze {
        let field = field_of(name, *own);
        let Some(&k) = index.get(name) else {
            let hint = near_miss::nearest(name, joints.iter().map(|j| j.name.as_str()))
                .map(|meant| format!(": did you mean `{meant}`?"))
                .unwrap_or_default();
            return Err(RobotError::new(
                options.source.file,
                field,
                format!("the URDF {} has no joint `{name}`{hint}", file.display()),
            ));
        };
        let own = si(k, *own);
        let j = &joints[k];
        if j.kind == Kind::Fixed {
            return Err(RobotError::new(
                options.source.file,
                field,
                format!(
                    "joint `{name}` is already fixed in the URDF (line {}): remove it here",
                    j.line
                ),
            ));
        }
        let q = match &j.mimic {
            Some(m) => {
                let q = mimic_position(joints, &index, k, options, &si)
                    .map_err(|reason| RobotError::new(options.source.file, &field, reason))?;
                if q != own && own != 0.0 {
                    return Err(RobotError::new(
                        options.source.file,
                        field,
                        format!(
                            "joint `{name}` mimics `{}`: its lock position is {} * (the \
                             leader's position) + {} = {q}, not {own}; lock the leader instead",
                            m.leader, m.multiplier, m.offset
                        ),
                    ));
                }
                q
            }
            None => own,
        };
        check_lock(&joints[k], q)
            .map_err(|reason| RobotError::new(options.source.file, &field, reason))?;
        locks.push((k, q));
    }
    for (k, q) in locks {
        let j = &mut joints[k];
        if q != 0.0 {
            let alignment = axis_alignment(&j.axis);
            let motion = match j.kind {
                Kind::Prismatic => Elementary::TransZ(length(q, &format!("{}_position", j.name))),
                _ => Elementary::RotZ(Constant::number(q)),
            };
            j.origin.after = alignment.clone();
            j.origin.after.push(motion);
            j.origin.after.extend(undo(&alignment));
        }
        if j.mimic.is_some() && q != 0.0 {
            notes.push(Note {
                kind: NoteKind::Adjusted,
                field: format!("joint[{}]", j.name),
                text: format!("frozen at its mimic position {q} (multiplier * leader + offset)"),
            });
        }
        j.kind = Kind::Fixed;
    }
    Ok(())
}

/// The lock position (SI) of the frozen mimic joint `k`: `multiplier * leader + offset`,
/// with the leader's own lock position, itself resolved when the leader is a mimic too (a
/// joint not in `freeze` at 0). A mimic of itself, or a cycle of mimics, has none.
fn mimic_position(
    joints: &[Joint],
    index: &BTreeMap<String, usize>,
    k: usize,
    options: &ReadOptions<'_>,
    si: &dyn Fn(usize, f64) -> f64,
) -> Result<f64, String> {
    let mut path = vec![k];
    let mut at = k;
    // the chain of leaders from `k` to a joint that mimics nobody
    while let Some(m) = &joints[at].mimic {
        let Some(&l) = index.get(&m.leader) else {
            return Ok(0.0); // an unknown leader is reported where mimics are read
        };
        if let Some(first) = path.iter().position(|&p| p == l) {
            let names: Vec<&str> = path[first..]
                .iter()
                .chain(std::iter::once(&l))
                .map(|&p| joints[p].name.as_str())
                .collect();
            return Err(if path.len() - first == 1 {
                format!(
                    "joint `{}` mimics itself (URDF line {})",
                    names[0], joints[at].line
                )
            } else {
                format!("the mimic joints form a cycle: {}", names.join(" mimics "))
            });
        }
        path.push(l);
        at = l;
    }
    let root = *path.last().unwrap_or(&k);
    let mut q = options
        .freeze
        .get(&joints[root].name)
        .map_or(0.0, |&x| si(root, x));
    for &p in path.iter().rev().skip(1) {
        if let Some(m) = &joints[p].mimic {
            q = m.multiplier * q + m.offset;
        }
    }
    Ok(q)
}

/// A lock position (SI) within the joint's limits (when the URDF gives them) and the
/// magnitude limits of every position.
fn check_lock(j: &Joint, q: f64) -> Result<(), String> {
    let quantity = match j.kind {
        Kind::Prismatic => super::limits::Quantity::Length,
        _ => super::limits::Quantity::Angle,
    };
    super::limits::within(q, quantity)?;
    let (lo, hi) = (
        j.lower.unwrap_or(f64::NEG_INFINITY),
        j.upper.unwrap_or(f64::INFINITY),
    );
    // continuous joints have no limits; a URDF's lower = upper = 0 means none are given
    let limited = j.kind != Kind::Continuous && !(lo == 0.0 && hi == 0.0);
    if limited && !(lo - 1e-12..=hi + 1e-12).contains(&q) {
        return Err(format!(
            "the lock position {q} of joint `{}` is outside its limits [{lo}, {hi}] (URDF line \
             {}); give a position within them",
            j.name, j.line
        ));
    }
    Ok(())
}

/// A moving mimic joint couples two joints, which a chain of independent joints cannot
/// model; a frozen one must follow a frozen leader.
fn check_mimics(file: &Path, joints: &[Joint]) -> Result<(), RobotError> {
    let kinds: BTreeMap<&str, Kind> = joints.iter().map(|j| (j.name.as_str(), j.kind)).collect();
    for j in joints {
        let Some(m) = &j.mimic else { continue };
        let reason = match kinds.get(m.leader.as_str()) {
            _ if j.kind != Kind::Fixed => format!(
                "a mimic joint couples two joints, which a serial chain of independent joints \
                 cannot model: make it and its leader rigid, in the robot TOML's [urdf]: \
                 `freeze = [{:?}, {:?}]` (line {})",
                j.name, m.leader, j.line
            ),
            None => format!("mimics `{}`, which is no joint (line {})", m.leader, j.line),
            Some(k) if *k != Kind::Fixed => format!(
                "frozen, but it mimics `{}`, which moves: freeze `{}` too (line {})",
                m.leader, m.leader, j.line
            ),
            Some(_) => continue,
        };
        return Err(RobotError::new(
            file,
            format!("joint[{}].mimic", j.name),
            reason,
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// XML → links and joints.

struct Parser<'d, 'input> {
    doc: &'d roxmltree::Document<'input>,
    file: &'d Path,
    /// The byte offset of every line's start, for line numbers in logarithmic time
    /// (`roxmltree`'s own `text_pos_at` scans the text, quadratic over a whole file).
    line_starts: Vec<usize>,
    /// Snap quarter turns ([`ReadOptions::snap`]).
    snap: bool,
    /// Every unknown attribute or element is an error ([`ReadOptions::strict`]).
    strict: bool,
    /// What the reader changed, supplied or ignored, in file order.
    notes: RefCell<Vec<Note>>,
}

/// An attribute or element [`SCHEMA`] does not list, for its error or note.
struct Unknown<'a> {
    /// `attribute \`lowr\` of <limit>`.
    what: String,
    name: &'a str,
    /// The names the element takes of that kind.
    known: &'a [&'a str],
    /// `<limit> takes lower, upper, velocity, effort`.
    takes: String,
}

/// The byte offsets at which the lines of `text` start.
fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

/// What each element that is read may contain. Anything else in it is either a near miss
/// of one of these names (an `<orgin>` would silently leave the origin at identity: an
/// error) or content the dynamics does not need (an `<origin>` directly in a `<link>`, a
/// vendor's attribute: a note, ignored as urdfdom ignores it); namespaced extensions are
/// skipped. `docs/robot-format.md` ("URDF input") lists the same names.
const SCHEMA: &[(&str, &[&str], &[&str])] = &[
    // (element, attributes, child elements)
    (
        "robot",
        &["name", "version"],
        &["link", "joint", "material", "transmission", "gazebo"],
    ),
    (
        "joint",
        &["name", "type"],
        &[
            "origin",
            "parent",
            "child",
            "axis",
            "limit",
            "mimic",
            "dynamics",
            "calibration",
            "safety_controller",
        ],
    ),
    ("link", &["name"], &["inertial", "visual", "collision"]),
    ("inertial", &[], &["origin", "mass", "inertia"]),
    ("origin", &["xyz", "rpy"], &[]),
    ("axis", &["xyz"], &[]),
    ("limit", &["lower", "upper", "velocity", "effort"], &[]),
    ("mass", &["value"], &[]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"], &[]),
    ("parent", &["link"], &[]),
    ("child", &["link"], &[]),
    ("mimic", &["joint", "multiplier", "offset"], &[]),
    ("dynamics", &["damping", "friction"], &[]),
];

impl<'d, 'input> Parser<'d, 'input> {
    fn line(&self, node: roxmltree::Node) -> u32 {
        let at = node.range().start;
        self.line_starts.partition_point(|&s| s <= at) as u32
    }

    /// Checks the attributes and child elements of `node` (an element of [`SCHEMA`]);
    /// `field` is its path (`joint[j1].axis`). A near miss of a known name is an error
    /// naming it; any other unknown name is a note (an error when strict).
    fn known_parts(&self, node: roxmltree::Node, field: &str) -> Result<(), RobotError> {
        let tag = node.tag_name().name();
        let Some((_, attrs, children)) = SCHEMA.iter().find(|(t, _, _)| *t == tag) else {
            return Ok(());
        };
        for a in node.attributes() {
            if a.namespace().is_none() && !attrs.contains(&a.name()) {
                let part = Unknown {
                    what: format!("attribute `{}` of <{tag}>", a.name()),
                    name: a.name(),
                    known: attrs,
                    takes: format!("<{tag}> takes {}", list_or_none(attrs)),
                };
                self.unknown(node, format!("{field}.{}", a.name()), &part)?;
            }
        }
        for c in node.children().filter(|c| c.is_element()) {
            let name = c.tag_name().name();
            if c.tag_name().namespace().is_none() && !children.contains(&name) {
                let part = Unknown {
                    what: format!("element <{name}> in <{tag}>"),
                    name,
                    known: children,
                    takes: format!("<{tag}> contains {}", list_or_none(children)),
                };
                self.unknown(c, format!("{field}.{name}"), &part)?;
            }
        }
        Ok(())
    }

    /// An unknown attribute or element at `node`: an error if it is a near miss of a known
    /// name or the reader is strict, else a note.
    fn unknown(
        &self,
        node: roxmltree::Node,
        field: String,
        part: &Unknown,
    ) -> Result<(), RobotError> {
        let Unknown {
            what,
            name,
            known,
            takes,
        } = part;
        if let Some(meant) = near_miss::nearest(name, known.iter().copied()) {
            return Err(self.err(
                node,
                field,
                &format!("unknown {what}: did you mean `{meant}`? ({takes})"),
            ));
        }
        if self.strict {
            return Err(self.err(
                node,
                field,
                &format!(
                    "unknown {what} ({takes}; urdf.strict = true makes every unknown name an \
                     error)"
                ),
            ));
        }
        self.notes.borrow_mut().push(Note {
            kind: NoteKind::Ignored,
            field,
            text: format!(
                "unknown {what}, ignored as urdfdom ignores it ({takes}; urdf.strict = true makes \
                 it an error) (line {})",
                self.line(node)
            ),
        });
        Ok(())
    }

    /// A [`SCHEMA`] child of `parent` (read or not), checked for unknown parts.
    fn checked_child<'a>(
        &self,
        parent: roxmltree::Node<'a, 'input>,
        tag: &str,
        field: &str,
    ) -> Result<Option<roxmltree::Node<'a, 'input>>, RobotError> {
        let Some(c) = self.child(parent, tag) else {
            return Ok(None);
        };
        self.known_parts(c, &format!("{field}.{tag}"))?;
        Ok(Some(c))
    }

    fn note(&self, field: String, text: String) {
        self.notes.borrow_mut().push(Note {
            kind: NoteKind::Adjusted,
            field,
            text,
        });
    }

    /// `x`, or (when snapping) the quarter turn within [`SNAP_RADIANS`] of it, noted.
    fn snapped(&self, x: f64, field: &str) -> f64 {
        match is_quarter_turn(x) {
            Some(q) if self.snap && q != x => {
                self.note(
                    field.to_string(),
                    format!(
                        "{x} taken as the quarter turn {q} ({} pi/2; urdf.snap_quarter_turns = \
                         false keeps the value as written)",
                        (q / FRAC_PI_2).round()
                    ),
                );
                q
            }
            _ => x,
        }
    }

    fn err(&self, node: roxmltree::Node, field: impl Into<String>, reason: &str) -> RobotError {
        RobotError::new(
            self.file,
            field,
            format!("{reason} (line {})", self.line(node)),
        )
    }

    fn robot(&self) -> Result<(String, Vec<Link>, Vec<Joint>), RobotError> {
        let root = self.doc.root_element();
        if let Some(x) = self.doc.descendants().find(|n| {
            n.is_element()
                && n.tag_name()
                    .namespace()
                    .is_some_and(|s| s.contains("xacro"))
        }) {
            return Err(self.err(
                x,
                "robot",
                "this is a xacro file (it has xacro elements): expand it into plain URDF first, \
                 e.g. `xacro robot.urdf.xacro > robot.urdf`",
            ));
        }
        if root.tag_name().name() != "robot" {
            return Err(self.err(
                root,
                "robot",
                &format!(
                    "the root element is <{}>, expected <robot>",
                    root.tag_name().name()
                ),
            ));
        }
        self.known_parts(root, "robot")?;
        let name = root.attribute("name").unwrap_or("").to_string();
        let mut links: Vec<Link> = Vec::new();
        let mut joints: Vec<Joint> = Vec::new();
        let mut link_names = BTreeSet::new();
        let mut joint_names = BTreeSet::new();
        for node in root.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "link" => {
                    let link = self.link(node)?;
                    if !link_names.insert(link.name.clone()) {
                        return Err(self.err(
                            node,
                            format!("link[{}]", link.name),
                            "duplicate link name",
                        ));
                    }
                    links.push(link);
                }
                "joint" => {
                    let joint = self.joint(node)?;
                    if !joint_names.insert(joint.name.clone()) {
                        return Err(self.err(
                            node,
                            format!("joint[{}]", joint.name),
                            "duplicate joint name",
                        ));
                    }
                    joints.push(joint);
                }
                // materials, transmissions, gazebo extensions: nothing the dynamics needs
                // (anything else is checked by known_parts above)
                _ => {}
            }
        }
        if links.is_empty() {
            return Err(self.err(root, "robot", "the robot has no <link>"));
        }
        Ok((name, links, joints))
    }

    fn name_of(&self, node: roxmltree::Node, what: &str) -> Result<String, RobotError> {
        match node.attribute("name") {
            Some(n) if !n.is_empty() => Ok(n.to_string()),
            _ => Err(self.err(node, what, &format!("a <{what}> needs a non-empty name"))),
        }
    }

    fn child<'a>(
        &self,
        node: roxmltree::Node<'a, 'input>,
        tag: &str,
    ) -> Option<roxmltree::Node<'a, 'input>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    fn number(&self, node: roxmltree::Node, field: &str, s: &str) -> Result<f64, RobotError> {
        let x: f64 = s
            .trim()
            .parse()
            .map_err(|_| self.err(node, field, &format!("{s:?} is not a number")))?;
        self.at(node, field, limits::finite(x))?;
        Ok(x)
    }

    fn at<T>(
        &self,
        node: roxmltree::Node,
        field: &str,
        r: Result<T, String>,
    ) -> Result<T, RobotError> {
        r.map_err(|reason| self.err(node, field, &reason))
    }

    /// A required numeric attribute.
    fn attr_number(
        &self,
        node: roxmltree::Node,
        field: &str,
        attr: &str,
    ) -> Result<f64, RobotError> {
        let field = format!("{field}.{attr}");
        match node.attribute(attr) {
            Some(s) => self.number(node, &field, s),
            None => Err(self.err(node, field, "missing attribute")),
        }
    }

    fn optional_number(
        &self,
        node: roxmltree::Node,
        field: &str,
        attr: &str,
    ) -> Result<Option<f64>, RobotError> {
        node.attribute(attr)
            .map(|s| self.number(node, &format!("{field}.{attr}"), s))
            .transpose()
    }

    /// Three numbers separated by white space (`xyz`, `rpy`), or `default` if absent.
    fn vec3(
        &self,
        node: roxmltree::Node,
        field: &str,
        attr: &str,
        default: Vec3,
    ) -> Result<Vec3, RobotError> {
        let Some(s) = node.attribute(attr) else {
            return Ok(default);
        };
        let field = format!("{field}.{attr}");
        let parts: Vec<&str> = s.split_whitespace().collect();
        let [x, y, z] = parts[..] else {
            return Err(self.err(
                node,
                field,
                &format!("expected three numbers separated by spaces, got {s:?}"),
            ));
        };
        Ok([
            self.number(node, &field, x)?,
            self.number(node, &field, y)?,
            self.number(node, &field, z)?,
        ])
    }

    fn origin(&self, parent: roxmltree::Node, field: &str) -> Result<Origin, RobotError> {
        match self.checked_child(parent, "origin", field)? {
            None => Ok(Origin {
                xyz: [0.0; 3],
                rpy: [0.0; 3],
                after: Vec::new(),
            }),
            Some(o) => {
                let field = format!("{field}.origin");
                let xyz = self.vec3(o, &field, "xyz", [0.0; 3])?;
                let rpy = self.vec3(o, &field, "rpy", [0.0; 3])?;
                for x in xyz {
                    self.at(
                        o,
                        &format!("{field}.xyz"),
                        limits::within(x, Quantity::Length),
                    )?;
                }
                for x in rpy {
                    self.at(
                        o,
                        &format!("{field}.rpy"),
                        limits::within(x, Quantity::Angle),
                    )?;
                }
                let mut rpy = rpy;
                for (k, x) in rpy.iter_mut().enumerate() {
                    *x = self.snapped(*x, &format!("{field}.rpy[{k}]"));
                }
                Ok(Origin {
                    xyz,
                    rpy,
                    after: Vec::new(),
                })
            }
        }
    }

    fn link(&self, node: roxmltree::Node) -> Result<Link, RobotError> {
        let name = self.name_of(node, "link")?;
        self.known_parts(node, &format!("link[{name}]"))?;
        let field = format!("link[{name}].inertial");
        let inertial = match self.checked_child(node, "inertial", &format!("link[{name}]"))? {
            None => None,
            Some(i) => {
                let origin = self.origin(i, &field)?;
                let Some(m) = self.checked_child(i, "mass", &field)? else {
                    return Err(self.err(
                        i,
                        format!("{field}.mass"),
                        "the <inertial> has no <mass>",
                    ));
                };
                let mass = self.attr_number(m, &format!("{field}.mass"), "value")?;
                self.at(m, &format!("{field}.mass"), validate::mass(mass))?;
                self.at(
                    m,
                    &format!("{field}.mass"),
                    limits::within(mass, Quantity::Mass),
                )?;
                let Some(t) = self.checked_child(i, "inertia", &field)? else {
                    return Err(self.err(
                        i,
                        format!("{field}.inertia"),
                        "the <inertial> has no <inertia>",
                    ));
                };
                let f = format!("{field}.inertia");
                let mut inertia = [0.0; 6];
                for (v, key) in inertia
                    .iter_mut()
                    .zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"])
                {
                    *v = self.attr_number(t, &f, key)?;
                    self.at(
                        t,
                        &format!("{f}.{key}"),
                        limits::within(*v, Quantity::Inertia),
                    )?;
                }
                Some(Inertial {
                    origin,
                    mass,
                    inertia,
                })
            }
        };
        Ok(Link {
            name,
            line: self.line(node),
            inertial,
        })
    }

    fn joint(&self, node: roxmltree::Node) -> Result<Joint, RobotError> {
        let name = self.name_of(node, "joint")?;
        let field = format!("joint[{name}]");
        self.known_parts(node, &field)?;
        for tag in ["parent", "child", "mimic"] {
            self.checked_child(node, tag, &field)?;
        }
        let kind = self.joint_kind(node, &field)?;
        let link_of = |tag: &str| -> Result<String, RobotError> {
            match self.child(node, tag).and_then(|c| c.attribute("link")) {
                Some(l) if !l.is_empty() => Ok(l.to_string()),
                _ => Err(self.err(
                    node,
                    format!("{field}.{tag}"),
                    &format!("missing <{tag} link=\"...\"/>"),
                )),
            }
        };
        let parent = link_of("parent")?;
        let child = link_of("child")?;
        let origin = self.origin(node, &field)?;
        let axis = self.joint_axis(node, &field, kind)?;
        let (lower, upper, velocity) = self.joint_limits(node, &field, kind)?;
        let mimic = self.joint_mimic(node, &field)?;
        let friction = self.joint_friction(node, &field)?;
        Ok(Joint {
            name,
            line: self.line(node),
            kind,
            parent,
            child,
            origin,
            axis,
            lower,
            upper,
            velocity,
            mimic,
            friction,
        })
    }

    /// The joint's `type`: the four kinds of a fixed-base serial chain, or an error.
    fn joint_kind(&self, node: roxmltree::Node, field: &str) -> Result<Kind, RobotError> {
        Ok(match node.attribute("type") {
            Some("revolute") => Kind::Revolute,
            Some("continuous") => Kind::Continuous,
            Some("prismatic") => Kind::Prismatic,
            Some("fixed") => Kind::Fixed,
            Some(t @ ("floating" | "planar")) => {
                return Err(self.err(
                    node,
                    format!("{field}.type"),
                    &format!(
                        "a {t} joint is not supported: dynsimp models fixed-base serial chains of \
                         revolute, continuous and prismatic joints"
                    ),
                ))
            }
            Some(t) => {
                return Err(self.err(
                    node,
                    format!("{field}.type"),
                    &format!(
                    "unknown joint type {t:?}: expected revolute, continuous, prismatic or fixed"
                ),
                ))
            }
            None => return Err(self.err(node, format!("{field}.type"), "missing attribute")),
        })
    }

    /// The unit axis (`<axis xyz>`, the URDF default x when missing), snapped to a
    /// coordinate axis when within 1e-5 rad and `snap_quarter_turns` is on.
    fn joint_axis(
        &self,
        node: roxmltree::Node,
        field: &str,
        kind: Kind,
    ) -> Result<[f64; 3], RobotError> {
        let axis = match self.checked_child(node, "axis", field)? {
            None => {
                if kind != Kind::Fixed {
                    self.note(
                        format!("{field}.axis"),
                        "no <axis>: the URDF default 1 0 0 (x)".to_string(),
                    );
                }
                [1.0, 0.0, 0.0]
            }
            Some(a) => self.vec3(a, &format!("{field}.axis"), "xyz", [1.0, 0.0, 0.0])?,
        };
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if kind != Kind::Fixed && norm <= 1e-9 {
            let at = self.child(node, "axis").unwrap_or(node);
            return Err(self.err(at, format!("{field}.axis"), "the axis is the zero vector"));
        }
        let axis = if norm > 0.0 {
            axis.map(|x| x / norm)
        } else {
            axis
        };
        let axis = match coordinate_axis(&axis) {
            Some(exact) if self.snap && kind != Kind::Fixed => {
                if exact != axis {
                    self.note(
                        format!("{field}.axis.xyz"),
                        format!(
                            "{} {} {} taken as the coordinate axis {} {} {} (within 1e-5 rad; \
                             urdf.snap_quarter_turns = false keeps it as written)",
                            axis[0], axis[1], axis[2], exact[0], exact[1], exact[2]
                        ),
                    );
                }
                exact
            }
            _ => axis,
        };
        Ok(axis)
    }

    /// `<limit>`: the position bounds (both or neither, a missing one the URDF default 0)
    /// and the velocity limit, each finite and within its limit.
    fn joint_limits(
        &self,
        node: roxmltree::Node,
        field: &str,
        kind: Kind,
    ) -> Result<PositionAndVelocityLimits, RobotError> {
        let (mut lower, mut upper, mut velocity) = (None, None, None);
        if let Some(l) = self.checked_child(node, "limit", field)? {
            let f = format!("{field}.limit");
            lower = self.optional_number(l, &f, "lower")?;
            upper = self.optional_number(l, &f, "upper")?;
            velocity = self.optional_number(l, &f, "velocity")?;
            if let Some(v) = velocity {
                self.at(l, &format!("{f}.velocity"), validate::symmetric_bound(v))?;
                self.at(
                    l,
                    &format!("{f}.velocity"),
                    limits::within(v, Quantity::Velocity),
                )?;
            }
            let position = match kind {
                Kind::Prismatic => Quantity::Length,
                _ => Quantity::Angle,
            };
            for (key, x) in [("lower", lower), ("upper", upper)] {
                if let Some(x) = x {
                    self.at(l, &format!("{f}.{key}"), limits::within(x, position))?;
                }
            }
            // URDF: a missing bound of a revolute or prismatic joint is 0
            if lower.is_some() != upper.is_some() {
                let missing = if lower.is_none() { "lower" } else { "upper" };
                self.note(
                    format!("{f}.{missing}"),
                    "missing: the URDF default 0".to_string(),
                );
            }
            if lower.is_some() || upper.is_some() {
                let (lo, hi) = (lower.unwrap_or(0.0), upper.unwrap_or(0.0));
                self.at(l, &f, validate::ordered_range(lo, hi))?;
                lower = Some(lo);
                upper = Some(hi);
            }
        }
        Ok((lower, upper, velocity))
    }

    /// `<mimic>`: the leading joint, multiplier (default 1) and offset (default 0).
    fn joint_mimic(&self, node: roxmltree::Node, field: &str) -> Result<Option<Mimic>, RobotError> {
        Ok(match self.child(node, "mimic") {
            None => None,
            Some(m) => {
                let f = format!("{field}.mimic");
                let leader = match m.attribute("joint") {
                    Some(l) if !l.is_empty() => l.to_string(),
                    _ => return Err(self.err(m, format!("{f}.joint"), "missing attribute")),
                };
                Some(Mimic {
                    leader,
                    multiplier: self.optional_number(m, &f, "multiplier")?.unwrap_or(1.0),
                    offset: self.optional_number(m, &f, "offset")?.unwrap_or(0.0),
                })
            }
        })
    }

    /// `<dynamics>`: damping (viscous) and friction (Coulomb), non-negative and within the
    /// friction limit. Non-zero values are noted: they become friction parameters of the
    /// model, which a user who did not write them may not expect.
    fn joint_friction(
        &self,
        node: roxmltree::Node,
        field: &str,
    ) -> Result<JointFriction, RobotError> {
        let mut friction = JointFriction::default();
        if let Some(d) = self.checked_child(node, "dynamics", field)? {
            let f = format!("{field}.dynamics");
            for (attr, slot) in [
                ("damping", &mut friction.viscous),
                ("friction", &mut friction.coulomb),
            ] {
                if let Some(v) = self.optional_number(d, &f, attr)? {
                    if let Err(reason) = limits::within(v, Quantity::Friction) {
                        return Err(self.err(d, format!("{f}.{attr}"), &reason));
                    }
                    if v < 0.0 {
                        return Err(self.err(
                            d,
                            format!("{f}.{attr}"),
                            &format!("a dissipative coefficient must be >= 0, got {v}"),
                        ));
                    }
                    *slot = v + 0.0;
                }
            }
            let read: Vec<String> = [
                ("damping", friction.viscous, "viscous FV"),
                ("friction", friction.coulomb, "Coulomb FS"),
            ]
            .iter()
            .filter(|(_, v, _)| *v != 0.0)
            .map(|(attr, v, what)| format!("{attr} = {v} as the {what}"))
            .collect();
            if !read.is_empty() {
                self.note(
                    f,
                    format!(
                        "{} of this joint: friction parameters of the model (in the robot TOML, \
                         [friction] FV = [...] and FS = [...], one value per joint, replace \
                         them; with every value 0 the model has no friction parameters)",
                        read.join(", ")
                    ),
                );
            }
        }
        Ok(friction)
    }
}

// ---------------------------------------------------------------------------------------
// The kinematic tree and the path root → tip.

struct Tree<'a> {
    file: &'a Path,
    links: &'a [Link],
    joints: &'a [Joint],
    /// Link index → the joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// Link index → the joints whose parent it is.
    child_joints: Vec<Vec<usize>>,
    /// Joint index → (parent link, child link) indices.
    ends: Vec<(usize, usize)>,
    root: usize,
    /// Link name → index.
    index: BTreeMap<&'a str, usize>,
}

impl<'a> Tree<'a> {
    fn new(file: &'a Path, links: &'a [Link], joints: &'a [Joint]) -> Result<Tree<'a>, RobotError> {
        let index: BTreeMap<&str, usize> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let err = |j: &Joint, key: &str, reason: String| {
            RobotError::new(
                file,
                format!("joint[{}].{key}", j.name),
                format!("{reason} (line {})", j.line),
            )
        };
        let mut parent_joint = vec![None; links.len()];
        let mut child_joints = vec![Vec::new(); links.len()];
        let mut ends = Vec::with_capacity(joints.len());
        for (k, j) in joints.iter().enumerate() {
            let Some(&p) = index.get(j.parent.as_str()) else {
                return Err(err(j, "parent", format!("no link named `{}`", j.parent)));
            };
            let Some(&c) = index.get(j.child.as_str()) else {
                return Err(err(j, "child", format!("no link named `{}`", j.child)));
            };
            if let Some(other) = parent_joint[c] {
                let other: &Joint = &joints[other];
                return Err(err(
                    j,
                    "child",
                    format!(
                        "link `{}` is already the child of joint `{}`: a link has one parent \
                         (closed loops are not URDF)",
                        j.child, other.name
                    ),
                ));
            }
            parent_joint[c] = Some(k);
            child_joints[p].push(k);
            ends.push((p, c));
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        let root = match roots[..] {
            [r] => r,
            [] => {
                return Err(RobotError::new(
                    file,
                    "robot",
                    "no root link: every link is some joint's child (the joints form a loop)",
                ))
            }
            _ => {
                let names: Vec<&str> = roots.iter().map(|&i| links[i].name.as_str()).collect();
                return Err(RobotError::new(
                    file,
                    "robot",
                    format!(
                        "the links do not form one tree: {} links have no parent joint ({})",
                        names.len(),
                        names.join(", ")
                    ),
                ));
            }
        };
        let tree = Tree {
            file,
            links,
            joints,
            parent_joint,
            child_joints,
            ends,
            root,
            index,
        };
        // every link reachable from the root (a loop elsewhere leaves some unreachable)
        let mut seen = vec![false; links.len()];
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            seen[l] = true;
            stack.extend(tree.child_joints[l].iter().map(|&j| tree.ends[j].1));
        }
        if let Some(l) = seen.iter().position(|s| !s) {
            return Err(RobotError::new(
                file,
                format!("link[{}]", links[l].name),
                format!(
                    "not connected to the root link `{}` (the joints form a loop) (line {})",
                    links[root].name, links[l].line
                ),
            ));
        }
        Ok(tree)
    }

    fn link_index(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    fn tip(&self, tip: Option<&str>, source: &TipSource<'_>) -> Result<usize, RobotError> {
        match tip {
            Some(name) => self.link_index(name).ok_or_else(|| {
                let names: Vec<&str> = self.links.iter().map(|l| l.name.as_str()).collect();
                let hint = near_miss::nearest(name, names.iter().copied())
                    .map(|meant| format!("did you mean `{meant}`? "))
                    .unwrap_or_default();
                RobotError::new(
                    source.file,
                    source.field,
                    format!(
                        "unknown tip `{name}`: {hint}the URDF's links are {}",
                        names.join(", ")
                    ),
                )
            }),
            None => {
                let leaves: Vec<usize> = (0..self.links.len())
                    .filter(|&l| self.child_joints[l].is_empty())
                    .collect();
                match leaves[..] {
                    [l] => Ok(l),
                    _ => {
                        let names: Vec<&str> = leaves
                            .iter()
                            .map(|&l| self.links[l].name.as_str())
                            .collect();
                        Err(RobotError::new(
                            source.file,
                            source.field,
                            format!(
                                "the URDF tree has {} leaves ({}): name the tip link of the chain",
                                names.len(),
                                names.join(", ")
                            ),
                        ))
                    }
                }
            }
        }
    }

    /// The joints from the root to `tip`, root first.
    fn path_to(&self, tip: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = tip;
        while let Some(j) = self.parent_joint[l] {
            path.push(j);
            l = self.ends[j].0;
        }
        path.reverse();
        path
    }

    /// No moving joint off the path: side branches (and links beyond the tip) must be
    /// rigidly attached, since a serial chain cannot carry another moving joint. One error
    /// lists them all, with the `freeze` line that makes them rigid.
    fn check_branches(&self, path: &[usize], tip: usize) -> Result<(), RobotError> {
        let on_path: BTreeSet<usize> = path.iter().copied().collect();
        let off: Vec<&Joint> = (0..self.joints.len())
            .filter(|k| self.joints[*k].kind != Kind::Fixed && !on_path.contains(k))
            .map(|k| &self.joints[k])
            .collect();
        if !off.is_empty() {
            let listed: Vec<String> = off
                .iter()
                .map(|j| format!("`{}` (line {})", j.name, j.line))
                .collect();
            let quoted: Vec<String> = off.iter().map(|j| format!("{:?}", j.name)).collect();
            return Err(RobotError::new(
                self.file,
                format!("joint[{}]", off[0].name),
                format!(
                    "{} moving joint(s) not on the chain from the root `{}` to the tip `{}`: \
                     {}; a serial chain cannot carry them. Make them rigid: add to the robot \
                     TOML's [urdf] `freeze = [{}]` (merged with its freeze list, if any; or \
                     `lock = {{ NAME = POSITION }}` for a position other than 0), or choose \
                     another tip",
                    off.len(),
                    self.links[self.root].name,
                    self.links[tip].name,
                    listed.join(", "),
                    quoted.join(", ")
                ),
            ));
        }
        if !path.iter().any(|&k| self.joints[k].kind != Kind::Fixed) {
            return Err(RobotError::new(
                self.file,
                "robot",
                format!(
                    "no moving joint between the root `{}` and the tip `{}`",
                    self.links[self.root].name, self.links[tip].name
                ),
            ));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Geometry: frames, placements, inertials.

fn list_or_none(items: &[&str]) -> String {
    if items.is_empty() {
        "none".to_string()
    } else {
        items.join(", ")
    }
}

fn is_quarter_turn(x: f64) -> Option<f64> {
    let k = (x / FRAC_PI_2).round();
    ((x - k * FRAC_PI_2).abs() < SNAP_RADIANS).then(|| {
        // k·π/2 as to_radians writes it: exact for 0, ±π/2, ±π, …
        let v = k * FRAC_PI_2;
        if v == 0.0 {
            0.0
        } else {
            v
        }
    })
}

/// The coordinate axis (±x, ±y, ±z) within [`SNAP_RADIANS`] of the unit `axis`, if any.
fn coordinate_axis(axis: &Vec3) -> Option<Vec3> {
    let snap = SNAP_RADIANS.sin();
    (0..3).find_map(|k| {
        let mut exact = [0.0; 3];
        exact[k] = axis[k].signum();
        (0..3)
            .all(|i| (axis[i] - exact[i]).abs() < snap)
            .then_some(exact)
    })
}

/// `(cos, sin)`, exact for quarter turns.
fn cos_sin(x: f64) -> (f64, f64) {
    let k = (x / FRAC_PI_2).round();
    if x == k * FRAC_PI_2 {
        match (k as i64).rem_euclid(4) {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 0.0),
            _ => (0.0, -1.0),
        }
    } else {
        (x.cos(), x.sin())
    }
}

fn rot(axis: usize, angle: f64) -> Mat3 {
    let (c, s) = cos_sin(angle);
    let mut m = [[0.0; 3]; 3];
    m[axis][axis] = 1.0;
    let (i, k) = ((axis + 1) % 3, (axis + 2) % 3);
    m[i][i] = c;
    m[i][k] = -s;
    m[k][i] = s;
    m[k][k] = c;
    m
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn transpose(a: &Mat3) -> Mat3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[j][i];
        }
    }
    r
}

fn apply(a: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A rigid transform `x ↦ R x + p`.
#[derive(Debug, Clone, Copy)]
struct Pose {
    r: Mat3,
    p: Vec3,
}

impl Pose {
    const IDENTITY: Pose = Pose {
        r: IDENTITY,
        p: [0.0; 3],
    };

    fn then(&self, o: &Pose) -> Pose {
        let q = apply(&self.r, &o.p);
        Pose {
            r: mul(&self.r, &o.r),
            p: [0, 1, 2].map(|i| self.p[i] + q[i]),
        }
    }

    fn of_elementaries(es: &[Elementary]) -> Pose {
        es.iter().fold(Pose::IDENTITY, |acc, e| {
            let step = match e {
                Elementary::RotX(c) => Pose {
                    r: rot(0, c.value),
                    p: [0.0; 3],
                },
                Elementary::RotY(c) => Pose {
                    r: rot(1, c.value),
                    p: [0.0; 3],
                },
                Elementary::RotZ(c) => Pose {
                    r: rot(2, c.value),
                    p: [0.0; 3],
                },
                Elementary::TransX(c) => Pose {
                    r: IDENTITY,
                    p: [c.value, 0.0, 0.0],
                },
                Elementary::TransY(c) => Pose {
                    r: IDENTITY,
                    p: [0.0, c.value, 0.0],
                },
                Elementary::TransZ(c) => Pose {
                    r: IDENTITY,
                    p: [0.0, 0.0, c.value],
                },
            };
            acc.then(&step)
        })
    }
}

/// A length named `name` (where it comes from; see the module documentation).
fn length(x: f64, name: &str) -> Constant {
    let x = if x == 0.0 { 0.0 } else { x };
    Constant {
        value: x,
        symbol: (x != 0.0).then(|| NamedConstant {
            name: name.to_string(),
            sign: x.signum(),
        }),
    }
}

/// Gives equal magnitudes one name, the first in chain order, so that they are one constant
/// for the symbolic stage; and keeps names of different magnitudes apart where the code's
/// identifiers (upper case, `_` for other characters) would be the same.
fn share_equal_lengths(frames: &mut [Frame]) {
    let identifier = |name: &str| -> String {
        name.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_uppercase()
                } else {
                    '_'
                }
            })
            .collect()
    };
    let mut by_magnitude: BTreeMap<u64, String> = BTreeMap::new();
    let mut taken: BTreeSet<String> = BTreeSet::new();
    for frame in frames.iter_mut() {
        for e in frame.placement.iter_mut() {
            let (Elementary::TransX(c) | Elementary::TransY(c) | Elementary::TransZ(c)) = e else {
                continue;
            };
            let Some(symbol) = c.symbol.as_mut() else {
                continue;
            };
            let key = c.value.abs().to_bits();
            let name = by_magnitude.entry(key).or_insert_with(|| {
                let mut name = symbol.name.clone();
                let mut n = 1;
                while !taken.insert(identifier(&name)) {
                    n += 1;
                    name = format!("{}_{n}", symbol.name);
                }
                name
            });
            symbol.name = name.clone();
        }
    }
}

fn angle(x: f64) -> Constant {
    Constant::number(if x == 0.0 { 0.0 } else { x })
}

/// An origin as elementary motions: translation, then `RotZ(yaw), RotY(pitch), RotX(roll)`.
fn origin_motions(o: &Origin, joint: &str) -> Vec<Elementary> {
    let [x, y, z] = o.xyz;
    let [roll, pitch, yaw] = o.rpy;
    vec![
        Elementary::TransX(length(x, &format!("{joint}_x"))),
        Elementary::TransY(length(y, &format!("{joint}_y"))),
        Elementary::TransZ(length(z, &format!("{joint}_z"))),
        Elementary::RotZ(angle(yaw)),
        Elementary::RotY(angle(pitch)),
        Elementary::RotX(angle(roll)),
    ]
    .into_iter()
    .filter(|e| !constant_of(e).is_zero())
    .chain(o.after.iter().cloned())
    .collect()
}

fn constant_of(e: &Elementary) -> &Constant {
    match e {
        Elementary::RotX(c)
        | Elementary::RotY(c)
        | Elementary::RotZ(c)
        | Elementary::TransX(c)
        | Elementary::TransY(c)
        | Elementary::TransZ(c) => c,
    }
}

/// The fixed rotation taking local z to the unit `axis`: quarter turns for a coordinate
/// axis (exactly: the reader has snapped those within [`SNAP_RADIANS`] unless told not
/// to), else `RotZ(φ), RotY(θ)` with θ the angle from z and φ the azimuth.
fn axis_alignment(axis: &Vec3) -> Vec<Elementary> {
    let near = |k: usize, sign: f64| {
        (0..3).all(|i| {
            let want = if i == k { sign } else { 0.0 };
            axis[i] == want
        })
    };
    let q = |x: f64| Constant::number(x);
    if near(2, 1.0) {
        vec![]
    } else if near(2, -1.0) {
        vec![Elementary::RotX(q(PI))]
    } else if near(0, 1.0) {
        vec![Elementary::RotY(q(FRAC_PI_2))]
    } else if near(0, -1.0) {
        vec![Elementary::RotY(q(-FRAC_PI_2))]
    } else if near(1, 1.0) {
        vec![Elementary::RotX(q(-FRAC_PI_2))]
    } else if near(1, -1.0) {
        vec![Elementary::RotX(q(FRAC_PI_2))]
    } else {
        let theta = axis[2].clamp(-1.0, 1.0).acos();
        let phi = axis[1].atan2(axis[0]);
        vec![Elementary::RotZ(angle(phi)), Elementary::RotY(angle(theta))]
            .into_iter()
            .filter(|e| !constant_of(e).is_zero())
            .collect()
    }
}

/// The inverse of a sequence of rotations.
fn undo(rotations: &[Elementary]) -> Vec<Elementary> {
    rotations
        .iter()
        .rev()
        .map(|e| match e {
            Elementary::RotX(c) => Elementary::RotX(Constant::number(-c.value)),
            Elementary::RotY(c) => Elementary::RotY(Constant::number(-c.value)),
            Elementary::RotZ(c) => Elementary::RotZ(Constant::number(-c.value)),
            other => other.clone(),
        })
        .collect()
}

fn origin_pose(o: &Origin) -> Pose {
    // the names do not matter for a pose
    Pose::of_elementaries(&origin_motions(o, ""))
}

type Built = (
    Vec<Frame>,
    Vec<LinkInertia>,
    Vec<JointLimits>,
    Vec<JointFriction>,
);

fn build_chain(
    file: &Path,
    tree: &Tree<'_>,
    path: &[usize],
    tip: usize,
    checks: &BTreeMap<String, InertiaCheck>,
) -> Result<Built, RobotError> {
    let joints = tree.joints;
    let mut frames = Vec::new();
    let mut limits = Vec::new();
    let mut friction = Vec::new();
    // placement accumulated since the last moving joint, and that joint's alignment
    let mut pending: Vec<Elementary> = Vec::new();
    let mut alignment: Vec<Elementary> = Vec::new();
    // moving joint index of each body's child link
    let mut body_joints: Vec<usize> = Vec::new();
    for &k in path {
        let j = &joints[k];
        pending.extend(origin_motions(&j.origin, &j.name));
        if j.kind == Kind::Fixed {
            continue;
        }
        let mut placement = undo(&alignment);
        placement.append(&mut pending);
        alignment = axis_alignment(&j.axis);
        placement.extend(alignment.iter().cloned());
        let kind = match j.kind {
            Kind::Prismatic => JointKind::Prismatic,
            _ => JointKind::Revolute,
        };
        frames.push(Frame {
            name: j.name.clone(),
            kind,
            actuated: true,
            placement,
            offset: Constant::number(0.0),
            dh: None,
            link: Some(tree.links[tree.ends[k].1].name.clone()),
        });
        limits.push(JointLimits {
            name: j.name.clone(),
            kind,
            continuous: j.kind == Kind::Continuous,
            lower: j.lower,
            upper: j.upper,
            velocity: j.velocity,
            parent_link: tree.links[tree.ends[k].0].name.clone(),
        });
        friction.push(j.friction);
        body_joints.push(k);
    }
    let ends_fixed = path.last().is_some_and(|&k| joints[k].kind == Kind::Fixed);
    if ends_fixed {
        // the tip, rigidly attached to the last moving link: a tool frame (no inertia)
        let mut placement = undo(&alignment);
        placement.append(&mut pending);
        frames.push(Frame {
            name: tree.links[tip].name.clone(),
            kind: JointKind::Fixed,
            actuated: false,
            placement,
            offset: Constant::number(0.0),
            dh: None,
            link: Some(tree.links[tip].name.clone()),
        });
    }
    share_equal_lengths(&mut frames);

    let mut inertias = Vec::with_capacity(body_joints.len());
    for &k in &body_joints {
        let child = tree.ends[k].1;
        let to_frame = Pose {
            r: transpose(&Pose::of_elementaries(&axis_alignment(&joints[k].axis)).r),
            p: [0.0; 3],
        };
        // the body: the child link and everything fixed to it, with poses in its URDF frame
        let mut members: Vec<(usize, Pose)> = Vec::new();
        let mut stack = vec![(child, Pose::IDENTITY)];
        while let Some((l, pose)) = stack.pop() {
            members.push((l, pose));
            for &c in &tree.child_joints[l] {
                if joints[c].kind == Kind::Fixed {
                    stack.push((tree.ends[c].1, pose.then(&origin_pose(&joints[c].origin))));
                }
            }
        }
        members.sort_by_key(|(l, _)| *l);
        if members
            .iter()
            .all(|(l, _)| tree.links[*l].inertial.is_none())
        {
            let link = &tree.links[child];
            return Err(RobotError::new(
                file,
                format!("link[{}].inertial", link.name),
                format!(
                    "missing: the link is moved by joint `{}` and neither it nor a link fixed to \
                     it has an <inertial> (give one, with mass 0 if the body is truly massless) \
                     (line {})",
                    joints[k].name, link.line
                ),
            ));
        }
        let mut total = LinkInertia::default();
        for (l, pose) in members {
            let link = &tree.links[l];
            let Some(inertial) = &link.inertial else {
                continue;
            };
            let field = format!("link[{}].inertial", link.name);
            let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia;
            let own = LinkInertia {
                xx: ixx,
                xy: ixy,
                xz: ixz,
                yy: iyy,
                yz: iyz,
                zz: izz,
                m: inertial.mass,
                ..LinkInertia::default()
            };
            let check = checks
                .get(&link.name)
                .copied()
                .unwrap_or(InertiaCheck::Physical);
            validate::inertia_tensor(&own, check).map_err(|reason| {
                RobotError::new(
                    file,
                    format!("{field}.inertia"),
                    format!("{reason} (line {})", link.line),
                )
            })?;
            let com = to_frame.then(&pose).then(&origin_pose(&inertial.origin));
            add_body(&mut total, &com, inertial.mass, &inertial.inertia);
        }
        validate::inertia_magnitudes(&total).map_err(|reason| {
            RobotError::new(
                file,
                format!("link[{}].inertial", tree.links[child].name),
                reason,
            )
        })?;
        inertias.push(total);
    }
    Ok((frames, inertias, limits, friction))
}

/// Adds a body of mass `m` and inertia `i` (about its centre of mass, in its own axes) whose
/// centre-of-mass frame has pose `com` in the link frame, to Khalil's parameters `acc`.
fn add_body(acc: &mut LinkInertia, com: &Pose, m: f64, i: &[f64; 6]) {
    let [ixx, ixy, ixz, iyy, iyz, izz] = *i;
    let local = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    let rotated = mul(&mul(&com.r, &local), &transpose(&com.r));
    let c = com.p;
    let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let at = |a: usize, b: usize| {
        let diag = if a == b { c2 } else { 0.0 };
        rotated[a][b] + m * (diag - c[a] * c[b])
    };
    acc.xx += at(0, 0);
    acc.xy += at(0, 1);
    acc.xz += at(0, 2);
    acc.yy += at(1, 1);
    acc.yz += at(1, 2);
    acc.zz += at(2, 2);
    acc.mx += m * c[0];
    acc.my += m * c[1];
    acc.mz += m * c[2];
    acc.m += m;
}
