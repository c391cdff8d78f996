//! The robot's geometry as polynomials: each frame's rotation and origin relative to its
//! antecedent, in the variables of [`Vars`].
//!
//! Any sequence of elementary fixed motions works (DH is one such sequence), so a chain
//! imported from elsewhere needs no DH form. Quarter-turn angles become exact 0/±1; every
//! other constant is a number with an exact fingerprint ([`Coef`]), so that no identity
//! such as `cos²α + sin²α = 1` can leave round-off behind.

use std::f64::consts::FRAC_PI_2;

use crate::robot::{Constant, Elementary, JointKind, Robot};
use crate::symbolic::linalg::{
    add3, axis_rotation, identity3, mat_mul, mat_vec, zero3, Mat3, Vec3,
};
use crate::symbolic::{modp, Coef, Poly, Ring, TooManyVariables, Vars};

/// A joint of the chain as the model sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointVars {
    /// How the joint moves.
    pub kind: JointKind,
    /// Sine slot (revolute; its cosine is the next slot) or position slot (prismatic).
    pub position_slot: usize,
    /// Slot of the velocity `q̇_j`.
    pub velocity_slot: usize,
}

/// Geometry of one frame relative to its antecedent.
#[derive(Debug, Clone)]
pub struct FrameGeometry {
    /// Index into the joints, or `None` for a fixed frame.
    pub joint: Option<usize>,
    /// `^{j−1}R_j`, joint motion included.
    pub rotation: Mat3,
    /// `^{j−1}P_j`: origin of frame j in frame j−1.
    pub origin: Vec3,
    /// The DH row as polynomials, `(cos α, sin α, d, r)`, when the frame came from DH and its
    /// `r` (revolute) is not the joint variable; used by Khalil's grouping rules.
    pub dh: Option<DhPolys>,
}

/// A frame's DH row as polynomials.
#[derive(Debug, Clone)]
pub struct DhPolys {
    /// `cos α`.
    pub cos_alpha: Poly,
    /// `sin α`.
    pub sin_alpha: Poly,
    /// `d` (m).
    pub d: Poly,
    /// `r` (m).
    pub r: Poly,
}

/// The robot's geometry as polynomials, and the variables they are written in.
#[derive(Debug, Clone)]
pub struct Chain {
    /// The variables.
    pub vars: Vars,
    /// The sine/cosine pairs of `vars`, for products in canonical form.
    pub ring: Ring,
    /// One per joint (moving frame), in chain order.
    pub joints: Vec<JointVars>,
    /// One per frame, base outwards.
    pub frames: Vec<FrameGeometry>,
    /// Gravity in the base frame, as polynomials in the gravity constant(s).
    pub gravity: Vec3,
}

/// `cos`, `sin` of a quarter turn `k·π/2`, or `None` if `angle` is not one.
pub fn quarter_turn(angle: f64) -> Option<(f64, f64)> {
    let k = (angle / FRAC_PI_2).round();
    if (angle - k * FRAC_PI_2).abs() > 1e-12 * angle.abs().max(1.0) {
        return None;
    }
    Some(match (k as i64).rem_euclid(4) {
        0 => (1.0, 0.0),
        1 => (0.0, 1.0),
        2 => (-1.0, 0.0),
        _ => (0.0, -1.0),
    })
}

/// Turns the description's constants into coefficients, giving each distinct constant one
/// random fingerprint (the same name always gets the same one).
struct Builder {
    vars: Vars,
    rng: modp::Rng,
    /// `(name, value, image)` of every constant met so far.
    constants: Vec<(String, f64, u64)>,
    /// `(name, angle, (sine image, cosine image))` of every fixed angle that is not a quarter turn.
    angles: Vec<(String, f64, (u64, u64))>,
}

impl Builder {
    /// A length (or other constant) as a polynomial.
    fn length(&mut self, c: &Constant, default_name: &str) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        let (name, magnitude, sign) = match &c.symbol {
            Some(s) => (s.name.clone(), c.value * s.sign, s.sign),
            None => (default_name.to_string(), c.value.abs(), c.value.signum()),
        };
        let image = self.image_of(&name, magnitude, |rng| rng.element());
        Poly::coef(Coef::new(magnitude, image)).scale(sign)
    }

    /// The fingerprint of constant `name` of that value; a different value under a taken
    /// name is a different constant, so two constants never share a fingerprint by accident.
    fn image_of(&mut self, name: &str, value: f64, fresh: impl Fn(&mut modp::Rng) -> u64) -> u64 {
        let found = self
            .constants
            .iter()
            .find(|(n, v, _)| n == name && *v == value)
            .map(|c| c.2);
        found.unwrap_or_else(|| {
            let image = fresh(&mut self.rng);
            self.constants.push((name.to_string(), value, image));
            image
        })
    }

    /// `(cos, sin)` of a fixed angle: exact numbers for quarter turns, else the numeric
    /// values with a random point of the circle as fingerprint.
    fn angle(&mut self, angle: f64, name: &str) -> (Poly, Poly) {
        if let Some((c, s)) = quarter_turn(angle) {
            return (Poly::constant(c), Poly::constant(s));
        }
        let found = self
            .angles
            .iter()
            .find(|(n, v, _)| n == name && *v == angle)
            .map(|a| a.2);
        let (s_image, c_image) = found.unwrap_or_else(|| {
            let point = modp::circle_point(&mut self.rng);
            self.angles.push((name.to_string(), angle, point));
            point
        });
        (
            Poly::coef(Coef::new(angle.cos(), c_image)),
            Poly::coef(Coef::new(angle.sin(), s_image)),
        )
    }
}

impl Chain {
    /// The chain of `robot`.
    pub fn new(robot: &Robot) -> Result<Chain, TooManyVariables> {
        let mut b = Builder {
            vars: Vars::new(),
            rng: modp::Rng::new(0xD15_5EED),
            constants: Vec::new(),
            angles: Vec::new(),
        };
        let mut joints = Vec::new();
        for (j, frame) in robot.joints().enumerate() {
            let position_slot = match frame.kind {
                JointKind::Revolute => b.vars.add_joint_angle(j)?,
                _ => b.vars.add_joint_position(j)?,
            };
            joints.push(JointVars {
                kind: frame.kind,
                position_slot,
                velocity_slot: usize::MAX,
            });
        }
        for (j, joint) in joints.iter_mut().enumerate() {
            joint.velocity_slot = b.vars.add_joint_velocity(j)?;
        }
        let ring = Ring::new(&b.vars.pair_sines());
        let gravity = gravity_polys(&mut b, robot.gravity);

        let mut frames = Vec::new();
        let mut joint_index = 0;
        for frame in &robot.frames {
            let label = &frame.name;
            let mut rotation = identity3();
            let mut origin = zero3();
            for e in &frame.placement {
                let (axis, is_rot, c) = match e {
                    Elementary::RotX(c) => (0, true, c),
                    Elementary::RotY(c) => (1, true, c),
                    Elementary::RotZ(c) => (2, true, c),
                    Elementary::TransX(c) => (0, false, c),
                    Elementary::TransY(c) => (1, false, c),
                    Elementary::TransZ(c) => (2, false, c),
                };
                if is_rot {
                    let prefix = ["a", "b", "th"][axis];
                    let (cs, sn) = b.angle(c.value, &format!("{prefix}{label}"));
                    rotation = mat_mul(&ring, &rotation, &axis_rotation(axis, cs, sn));
                } else {
                    let prefix = ["d", "y", "r"][axis];
                    let mut step = zero3();
                    step[axis] = b.length(c, &format!("{prefix}{label}"));
                    origin = add3(&origin, &mat_vec(&ring, &rotation, &step));
                }
            }
            let joint = match frame.kind {
                JointKind::Fixed => None,
                _ => Some(joint_index),
            };
            match frame.kind {
                JointKind::Revolute => {
                    let s = joints[joint_index].position_slot;
                    let (cq, sq) = joint_angle(&mut b, &ring, s, &frame.offset, label);
                    rotation = mat_mul(&ring, &rotation, &axis_rotation(2, cq, sq));
                }
                JointKind::Prismatic => {
                    let q = Poly::var(joints[joint_index].position_slot);
                    let mut step = zero3();
                    step[2] = q.add(&b.length(&frame.offset, &format!("r{label}")));
                    origin = add3(&origin, &mat_vec(&ring, &rotation, &step));
                }
                JointKind::Fixed => {}
            }
            if joint.is_some() {
                joint_index += 1;
            }
            let dh = match (&frame.dh, frame.kind) {
                (Some(row), JointKind::Revolute) => {
                    let (cos_alpha, sin_alpha) = b.angle(row.alpha.value, &format!("a{label}"));
                    Some(DhPolys {
                        cos_alpha,
                        sin_alpha,
                        d: b.length(&row.d, &format!("d{label}")),
                        r: b.length(&row.r, &format!("r{label}")),
                    })
                }
                _ => None,
            };
            frames.push(FrameGeometry {
                joint,
                rotation,
                origin,
                dh,
            });
        }
        Ok(Chain {
            vars: b.vars,
            ring,
            joints,
            frames,
            gravity,
        })
    }

    /// Numeric values of every slot at joint positions `q` and velocities `qd`.
    pub fn slot_values(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.vars.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            match joint.kind {
                JointKind::Revolute => {
                    v[joint.position_slot] = q[j].sin();
                    v[joint.position_slot + 1] = q[j].cos();
                }
                _ => v[joint.position_slot] = q[j],
            }
            v[joint.velocity_slot] = qd[j];
        }
        v
    }
}

/// `(cos θ, sin θ)` for `θ = q + offset`: exact sign/swap for quarter-turn offsets, the
/// angle-sum formula otherwise.
fn joint_angle(
    b: &mut Builder,
    ring: &Ring,
    s: usize,
    offset: &Constant,
    label: &str,
) -> (Poly, Poly) {
    let (sq, cq) = (Poly::var(s), Poly::var(s + 1));
    let (co, so) = b.angle(offset.value, &format!("o{label}"));
    // cos(q + o) = c·cos o − s·sin o ; sin(q + o) = s·cos o + c·sin o
    let cos_t = ring.mul(&cq, &co).sub(&ring.mul(&sq, &so));
    let sin_t = ring.mul(&sq, &co).add(&ring.mul(&cq, &so));
    (cos_t, sin_t)
}

/// Gravity in the base frame, each non-zero component a constant of its own.
fn gravity_polys(b: &mut Builder, g: [f64; 3]) -> Vec3 {
    let mut out = zero3();
    for (i, name) in ["gx", "gy", "gz"].iter().enumerate() {
        out[i] = b.length(&Constant::number(g[i]), name);
    }
    out
}
