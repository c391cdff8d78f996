//! The customised recursive form, in the manner of SYMORO+'s customised Newton–Euler:
//! composite-rigid-body for `M`, Newton–Euler for `H` and `Γ`, unrolled for one robot with its
//! parameters baked in. Geometric zeros and ±1 fold away, constants fold, and common
//! subexpressions are shared through the [`Graph`].
//!
//! The model in base parameters is the standard model with the eliminated parameters set to
//! zero and the kept ones to their base values (see `params`), so the standard recursion runs
//! unchanged on that parameter vector; dropping a negligible parameter is setting it to zero.

// Index loops over 3-vectors and matrices read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::graph::{Graph, Id};
use crate::model::chain::quarter_turn;
use crate::model::standard::{self, Kind};
use crate::robot::{Elementary, JointKind, Robot};
use crate::symbolic::ParamId;

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

fn v_add(g: &mut Graph, a: V3, b: V3) -> V3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

fn cross(g: &mut Graph, a: V3, b: V3) -> V3 {
    let mut c = [0; 3];
    for (i, ci) in c.iter_mut().enumerate() {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = g.mul(a[j], b[k]);
        let q = g.mul(a[k], b[j]);
        *ci = g.sub(p, q);
    }
    c
}

fn dot(g: &mut Graph, a: V3, b: V3) -> Id {
    let p0 = g.mul(a[0], b[0]);
    let p1 = g.mul(a[1], b[1]);
    let p2 = g.mul(a[2], b[2]);
    let s = g.add(p0, p1);
    g.add(s, p2)
}

fn mat_vec(g: &mut Graph, r: &M3, v: V3) -> V3 {
    [dot(g, r[0], v), dot(g, r[1], v), dot(g, r[2], v)]
}

fn mat_t_vec(g: &mut Graph, r: &M3, v: V3) -> V3 {
    let col = |g: &mut Graph, j: usize| dot(g, [r[0][j], r[1][j], r[2][j]], v);
    [col(g, 0), col(g, 1), col(g, 2)]
}

fn mat_mul(g: &mut Graph, a: &M3, b: &M3) -> M3 {
    let mut out = [[0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = dot(g, a[i], [b[0][j], b[1][j], b[2][j]]);
        }
    }
    out
}

/// `U = S(ω̇) + S(ω)S(ω)`, so that `U v = ω̇ × v + ω × (ω × v)`. Built whole, it costs only
/// the entries some product reads (the graph emits what the outputs need), and the products
/// `ω_a ω_b` are shared between `U P` (the next origin) and `U MS` (this link's force).
fn u_matrix(g: &mut Graph, w: V3, wd: V3) -> M3 {
    let mut u = [[0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            u[a][b] = if a == b {
                let (j, k) = ((a + 1) % 3, (a + 2) % 3);
                let wj = g.mul(w[j], w[j]);
                let wk = g.mul(w[k], w[k]);
                let s = g.add(wj, wk);
                g.neg(s)
            } else {
                let (lo, hi) = (a.min(b), a.max(b));
                let ww = g.mul(w[lo], w[hi]);
                // S(ω̇)_ab = ∓ω̇_k: minus for (0,1), (1,2), (2,0)
                let k = 3 - a - b;
                let minus = (a + 1) % 3 == b;
                let s = if minus { g.neg(wd[k]) } else { wd[k] };
                g.add(ww, s)
            };
        }
    }
    u
}

/// Labels the distinct entries of a 3 × 3 matrix `{name}_xy`.
fn label_matrix(g: &mut Graph, m: &M3, name: &str) {
    let axis = ["x", "y", "z"];
    for a in 0..3 {
        for b in 0..3 {
            g.label(m[a][b], &format!("{name}_{}{}", axis[a], axis[b]));
        }
    }
}

/// `Rz(θ) J Rz(θ)ᵀ` of a symmetric `J`: six entries, the trace kept (`xx + yy` is invariant).
fn rotate_z_symmetric(g: &mut Graph, c: Id, s: Id, j: &M3) -> M3 {
    let (xx, xy, xz, yy, yz, zz) = (j[0][0], j[0][1], j[0][2], j[1][1], j[1][2], j[2][2]);
    let lin = |g: &mut Graph, a: Id, x: Id, b: Id, y: Id, minus: bool| {
        let p = g.mul(a, x);
        let q = g.mul(b, y);
        if minus {
            g.sub(p, q)
        } else {
            g.add(p, q)
        }
    };
    let a = lin(g, c, xx, s, xy, true);
    let b = lin(g, c, xy, s, yy, true);
    let rxx = lin(g, c, a, s, b, true);
    let rxy = lin(g, s, a, c, b, false);
    let trace = g.add(xx, yy);
    let ryy = g.sub(trace, rxx);
    let rxz = lin(g, c, xz, s, yz, true);
    let ryz = lin(g, s, xz, c, yz, false);
    [[rxx, rxy, rxz], [rxy, ryy, ryz], [rxz, ryz, zz]]
}

/// `F J Fᵀ` of a symmetric `J`, upper triangle computed and mirrored.
fn congruence_symmetric(g: &mut Graph, f: &M3, j: &M3) -> M3 {
    let fj = mat_mul(g, f, j);
    let mut out = [[0; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            out[a][b] = dot(g, fj[a], f[b]);
            out[b][a] = out[a][b];
        }
    }
    out
}

fn rotation(g: &mut Graph, axis: usize, c: Id, s: Id) -> M3 {
    let (o, z) = (g.constant(1.0), g.zero());
    let ns = g.neg(s);
    match axis {
        0 => [[o, z, z], [z, c, ns], [z, s, c]],
        1 => [[c, z, s], [z, o, z], [ns, z, c]],
        _ => [[c, ns, z], [s, c, z], [z, z, o]],
    }
}

fn fixed_cos_sin(g: &mut Graph, angle: f64) -> (Id, Id) {
    let (c, s) = quarter_turn(angle).unwrap_or((angle.cos(), angle.sin()));
    (g.constant(c), g.constant(s))
}

/// The wrench `(F, N)` about a link's origin, in its frame, of a unit value of its
/// parameter of kind `kind_index` (Khalil's order; not `Ia`): `F = M v̇ + U MS`,
/// `N = J ω̇ + ω × (J ω) + MS × v̇` with all other parameters zero.
fn unit_wrench(g: &mut Graph, kind_index: usize, w: V3, wd: V3, vd: V3, u: &M3) -> (V3, V3) {
    let zero = g.zero();
    let one = g.constant(1.0);
    match kind_index {
        // XX XY XZ YY YZ ZZ: the inertia tensor with a one at (a, b) and (b, a)
        0..=5 => {
            let (a, b) = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)][kind_index];
            let mut j = [[zero; 3]; 3];
            j[a][b] = one;
            j[b][a] = one;
            let jwd = mat_vec(g, &j, wd);
            let jw = mat_vec(g, &j, w);
            let wjw = cross(g, w, jw);
            ([zero; 3], v_add(g, jwd, wjw))
        }
        // MX MY MZ
        6..=8 => {
            let mut ms = [zero; 3];
            ms[kind_index - 6] = one;
            (mat_vec(g, u, ms), cross(g, ms, vd))
        }
        // M
        _ => (vd, [zero; 3]),
    }
}

/// One frame: rotation and origin relative to its antecedent, in graph nodes.
struct FrameNodes {
    joint: Option<(usize, JointKind)>,
    /// `fixed · Rz(θ)` for a revolute joint, `fixed` otherwise.
    rot: M3,
    /// The constant part of the rotation (the placement before the joint).
    fixed: M3,
    /// `(cos θ, sin θ)` of a revolute joint.
    joint_cos_sin: Option<(Id, Id)>,
    origin: V3,
}

/// A link's parameters as nodes (all constants here, baked).
#[derive(Clone, Copy)]
struct Inertia {
    j: [[Id; 3]; 3],
    ms: V3,
    m: Id,
    ia: Id,
}

/// The customised recursive computations of one robot.
pub struct Recursive<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// Parameter values by standard id (base values at kept ids, zero elsewhere).
    pub values: Vec<f64>,
    /// Their names by standard id (`XX6R`), for the constants table (lengths and gravity
    /// are named too); `None`: all values are literals.
    pub names: Option<Vec<String>>,
    /// `Some(inputs)`: the parameters are read at run time, standard parameter `id` from the
    /// input `inputs[id]` (`None`: structurally zero, an eliminated parameter); `values` is
    /// then unused.
    pub runtime: Option<Vec<Option<String>>>,
}

/// An upper-case Rust identifier made of `text` (`L1x` → `L1X`, `panda_joint1` →
/// `PANDA_JOINT1`).
/// How the labels call frame `k`: its file name when short (`3`, `t`), else its rank.
pub(super) fn frame_tag(robot: &Robot, k: usize) -> String {
    let name = &robot.frames[k].name;
    if name.len() <= 3 && name.chars().all(|c| c.is_ascii_alphanumeric()) {
        name.to_ascii_lowercase()
    } else {
        (k + 1).to_string()
    }
}

fn constant_name(text: &str) -> String {
    let mut s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, 'L');
    }
    s
}

impl<'a> Recursive<'a> {
    /// The recursion on `values` (by standard id), written as literals.
    pub fn new(robot: &'a Robot, values: Vec<f64>) -> Recursive<'a> {
        Recursive {
            robot,
            values,
            names: None,
            runtime: None,
        }
    }

    /// The recursion with parameters, lengths and gravity by name: `names[id]` is standard
    /// parameter `id`'s.
    pub fn named(robot: &'a Robot, values: Vec<f64>, names: Vec<String>) -> Recursive<'a> {
        Recursive {
            robot,
            values,
            names: Some(names),
            runtime: None,
        }
    }

    /// The recursion with the parameters read at run time: standard parameter `id` from the
    /// input `inputs[id]`, structurally zero where that is `None`; lengths and gravity by
    /// name (`names` as in [`Recursive::named`], so that the lengths are named alike).
    pub fn with_runtime_parameters(
        robot: &'a Robot,
        names: Vec<String>,
        inputs: Vec<Option<String>>,
    ) -> Recursive<'a> {
        Recursive {
            robot,
            values: Vec::new(),
            names: Some(names),
            runtime: Some(inputs),
        }
    }

    /// The name of the length `c` of frame `frame`'s placement along `axis`: the file's own
    /// name where it gave one (`L34`), else made of the field and the frame (`D3`, `R4` for
    /// a DH row, `P3_Y` for a URDF origin). Lengths get an `L_` prefix when they would clash
    /// with a parameter's name.
    fn length_name(
        &self,
        frame: &crate::robot::Frame,
        axis: usize,
        c: &crate::robot::Constant,
    ) -> String {
        let name = match (&c.symbol, &frame.dh) {
            (Some(sym), _) => constant_name(&sym.name),
            (None, Some(_)) if axis == 0 => format!("D{}", constant_name(&frame.name)),
            (None, Some(_)) if axis == 2 => format!("R{}", constant_name(&frame.name)),
            _ => format!("P{}_{}", constant_name(&frame.name), ["X", "Y", "Z"][axis]),
        };
        if self.names.iter().flatten().any(|n| *n == name) {
            format!("L_{name}")
        } else {
            name
        }
    }

    fn tag(&self, k: usize) -> String {
        frame_tag(self.robot, k)
    }

    /// A length of the geometry as a graph node: named when names are on.
    fn length(
        &self,
        g: &mut Graph,
        frame: &crate::robot::Frame,
        axis: usize,
        c: &crate::robot::Constant,
    ) -> Id {
        if self.names.is_none() {
            return g.constant(c.value);
        }
        let name = self.length_name(frame, axis, c);
        // the table holds the magnitude the file wrote; the sign is the file's too
        match &c.symbol {
            Some(sym) if sym.sign < 0.0 => {
                let x = g.named(&name, -c.value);
                g.neg(x)
            }
            _ => g.named(&name, c.value),
        }
    }

    fn frames(&self, g: &mut Graph) -> Vec<FrameNodes> {
        let mut out = Vec::new();
        let mut j = 0;
        for frame in &self.robot.frames {
            let mut rot = {
                let (o, z) = (g.constant(1.0), g.zero());
                [[o, z, z], [z, o, z], [z, z, o]]
            };
            let mut origin = [g.zero(); 3];
            for e in &frame.placement {
                match e {
                    Elementary::RotX(c) | Elementary::RotY(c) | Elementary::RotZ(c) => {
                        let axis = match e {
                            Elementary::RotX(_) => 0,
                            Elementary::RotY(_) => 1,
                            _ => 2,
                        };
                        let (cs, sn) = fixed_cos_sin(g, c.value);
                        let r = rotation(g, axis, cs, sn);
                        rot = mat_mul(g, &rot, &r);
                    }
                    Elementary::TransX(c) | Elementary::TransY(c) | Elementary::TransZ(c) => {
                        let axis = match e {
                            Elementary::TransX(_) => 0,
                            Elementary::TransY(_) => 1,
                            _ => 2,
                        };
                        let mut step = [g.zero(); 3];
                        step[axis] = self.length(g, frame, axis, c);
                        let d = mat_vec(g, &rot, step);
                        origin = v_add(g, origin, d);
                    }
                }
            }
            let joint = match frame.kind {
                JointKind::Fixed => None,
                k => Some((j, k)),
            };
            let fixed = rot;
            let mut joint_cos_sin = None;
            match frame.kind {
                JointKind::Revolute => {
                    let q = g.input(&format!("q{}", j + 1));
                    let (c, s) = match quarter_turn(frame.offset.value) {
                        // θ = q + k·π/2: sign and swap, no addition
                        Some((co, so)) => {
                            let (sq, cq) = g.sin_cos(q);
                            let (co, so) = (g.constant(co), g.constant(so));
                            let a = g.mul(cq, co);
                            let b = g.mul(sq, so);
                            let c = g.sub(a, b);
                            let a = g.mul(sq, co);
                            let b = g.mul(cq, so);
                            (c, g.add(a, b))
                        }
                        None => {
                            let o = g.constant(frame.offset.value);
                            let theta = g.add(q, o);
                            let (s, c) = g.sin_cos(theta);
                            (c, s)
                        }
                    };
                    let r = rotation(g, 2, c, s);
                    rot = mat_mul(g, &rot, &r);
                    joint_cos_sin = Some((c, s));
                }
                JointKind::Prismatic => {
                    let q = g.input(&format!("q{}", j + 1));
                    let o = g.constant(frame.offset.value);
                    let r = g.add(q, o);
                    let z = [g.zero(), g.zero(), r];
                    let d = mat_vec(g, &rot, z);
                    origin = v_add(g, origin, d);
                }
                JointKind::Fixed => {}
            }
            if joint.is_some() {
                j += 1;
            }
            out.push(FrameNodes {
                joint,
                rot,
                fixed,
                joint_cos_sin,
                origin,
            });
        }
        out
    }

    fn inertia(&self, g: &mut Graph, link: usize) -> Inertia {
        let mut p = |k: Kind| {
            let id = usize::from(standard::id(link, k));
            if let Some(inputs) = &self.runtime {
                return match inputs.get(id).and_then(Option::as_ref) {
                    Some(name) => g.input(name),
                    None => g.zero(),
                };
            }
            match self.names.as_ref().and_then(|n| n.get(id)) {
                Some(name) => g.named(name, self.values[id]),
                None => g.constant(self.values[id]),
            }
        };
        let (xx, xy, xz, yy, yz, zz) = (
            p(Kind::XX),
            p(Kind::XY),
            p(Kind::XZ),
            p(Kind::YY),
            p(Kind::YZ),
            p(Kind::ZZ),
        );
        Inertia {
            j: [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]],
            ms: [p(Kind::MX), p(Kind::MY), p(Kind::MZ)],
            m: p(Kind::M),
            ia: p(Kind::Ia),
        }
    }

    /// `Γ(q, q̇, q̈)` by Newton–Euler; `with_acceleration` false drops `q̈` (for
    /// `H = Γ(q, q̇, 0)`).
    pub fn newton_euler(&self, g: &mut Graph, with_acceleration: bool) -> Vec<Id> {
        self.newton_euler_at(g, true, with_acceleration)
    }

    /// The gravity torques `G(q)`, the rigid-body `Γ(q, 0, 0)` (no friction, so no offsets):
    /// Newton–Euler at rest, where the velocity terms fold away.
    pub fn gravity(&self, g: &mut Graph) -> Vec<Id> {
        self.newton_euler_at(g, false, false)
    }

    fn newton_euler_at(
        &self,
        g: &mut Graph,
        with_velocity: bool,
        with_acceleration: bool,
    ) -> Vec<Id> {
        let frames = self.frames(g);
        let n = self.robot.dof();
        let zero = g.zero();
        let qd: Vec<Id> = (0..n)
            .map(|j| {
                if with_velocity {
                    g.input(&format!("qd{}", j + 1))
                } else {
                    zero
                }
            })
            .collect();
        let qdd: Vec<Id> = (0..n)
            .map(|j| {
                if with_acceleration {
                    g.input(&format!("qdd{}", j + 1))
                } else {
                    zero
                }
            })
            .collect();
        let mut forces: Vec<(V3, V3)> = Vec::new();
        self.forward_pass(g, &frames, &qd, &qdd, &mut |g, k, f, w, wd, vd| {
            let tag = self.tag(k);
            if let Some((j, _)) = f.joint {
                let i = self.inertia(g, j);
                // F = M v̇ + U MS; N = J ω̇ + ω × (J ω) + MS × v̇
                let mvd = [g.mul(i.m, vd[0]), g.mul(i.m, vd[1]), g.mul(i.m, vd[2])];
                let u = u_matrix(g, w, wd);
                label_matrix(g, &u, &format!("u{tag}"));
                let ums = mat_vec(g, &u, i.ms);
                let force = v_add(g, mvd, ums);
                let jwd = mat_vec(g, &i.j, wd);
                let jw = mat_vec(g, &i.j, w);
                let wjw = cross(g, w, jw);
                let msv = cross(g, i.ms, vd);
                let n1 = v_add(g, jwd, wjw);
                let moment = v_add(g, n1, msv);
                g.label3(&force, &format!("fi{tag}"));
                g.label3(&moment, &format!("ni{tag}"));
                forces.push((force, moment));
            } else {
                forces.push(([zero; 3], [zero; 3]));
            }
        });
        // backward: f_j = F_j + R f_{j+1}, n_j = N_j + R n_{j+1} + P × (R f_{j+1})
        let mut tau = vec![zero; n];
        let mut f_next = [zero; 3];
        let mut n_next = [zero; 3];
        for (k, f) in frames.iter().enumerate().rev() {
            let (force, moment) = forces[k];
            let fj = v_add(g, force, f_next);
            let nj = v_add(g, moment, n_next);
            let tag = self.tag(k);
            g.label3(&fj, &format!("f{tag}"));
            g.label3(&nj, &format!("n{tag}"));
            if let Some((j, kind)) = f.joint {
                let i = self.inertia(g, j);
                let rotor = g.mul(i.ia, qdd[j]);
                let along = match kind {
                    JointKind::Prismatic => fj[2],
                    _ => nj[2],
                };
                tau[j] = g.add(along, rotor);
            }
            let rf = mat_vec(g, &f.rot, fj);
            let rn = mat_vec(g, &f.rot, nj);
            let pxf = cross(g, f.origin, rf);
            n_next = v_add(g, rn, pxf);
            f_next = rf;
        }
        let out = match (with_velocity, with_acceleration) {
            (true, true) => "tau",
            (true, false) => "h",
            _ => "g",
        };
        let names: Vec<String> = (1..=n).map(|j| format!("{out}{j}")).collect();
        g.label_outputs(&tau, &names);
        tau
    }

    /// The forward pass of Newton–Euler: each frame's `ω`, `ω̇` and `v̇` (gravity included, in
    /// the frame's own axes), handed to `per_frame` frame by frame, in the order the
    /// recursion builds them (so that the nodes it creates come in the same order too).
    #[allow(clippy::type_complexity)]
    fn forward_pass(
        &self,
        g: &mut Graph,
        frames: &[FrameNodes],
        qd: &[Id],
        qdd: &[Id],
        per_frame: &mut dyn FnMut(&mut Graph, usize, &FrameNodes, V3, V3, V3),
    ) {
        let zero = g.zero();
        let gravity = self.robot.gravity;
        let mut w = [zero; 3];
        let mut wd = [zero; 3];
        let mut vd = [zero; 3];
        for (a, axis) in ["X", "Y", "Z"].into_iter().enumerate() {
            let gk = if self.names.is_none() {
                g.constant(gravity[a])
            } else {
                g.named(&format!("GRAVITY_{axis}"), gravity[a])
            };
            vd[a] = g.neg(gk);
        }
        for (k, f) in frames.iter().enumerate() {
            let tag = self.tag(k);
            // v̇_j = Rᵀ(v̇ + U P), ω_j = Rᵀω (+ q̇ z), ω̇_j = Rᵀω̇ (+ q̈ z + ω_j' × q̇ z)
            let u = u_matrix(g, w, wd);
            let up = mat_vec(g, &u, f.origin);
            let acc = v_add(g, vd, up);
            vd = mat_t_vec(g, &f.rot, acc);
            w = mat_t_vec(g, &f.rot, w);
            wd = mat_t_vec(g, &f.rot, wd);
            if let Some((j, kind)) = f.joint {
                match kind {
                    JointKind::Revolute => {
                        // ω̇ += q̈ z + ω × q̇ z, with ω before adding q̇ z
                        let wxz = [g.mul(w[1], qd[j]), g.neg(w[0]), zero];
                        let wxz = [wxz[0], g.mul(wxz[1], qd[j]), zero];
                        wd = [
                            g.add(wd[0], wxz[0]),
                            g.add(wd[1], wxz[1]),
                            g.add(wd[2], qdd[j]),
                        ];
                        w[2] = g.add(w[2], qd[j]);
                    }
                    JointKind::Prismatic => {
                        // v̇ += q̈ z + 2 ω × q̇ z
                        let two = g.constant(2.0);
                        let a = g.mul(w[1], qd[j]);
                        let b = g.mul(w[0], qd[j]);
                        let c0 = g.mul(two, a);
                        let c1 = g.mul(two, b);
                        let c1 = g.neg(c1);
                        vd = [g.add(vd[0], c0), g.add(vd[1], c1), g.add(vd[2], qdd[j])];
                    }
                    JointKind::Fixed => {}
                }
            }
            g.label3(&w, &format!("w{tag}"));
            g.label3(&wd, &format!("wd{tag}"));
            g.label3(&vd, &format!("vd{tag}"));
            per_frame(g, k, f, w, wd, vd);
        }
    }

    /// The rigid-body regressor: `Γ = W χ` column by column, for the standard parameters
    /// `columns` (ids), as `dof × columns.len()` outputs, row by row. Joint `i`'s torque from
    /// link `j`'s wrench `(F_j, N_j)` about `O_j` is `a · N_j + b · F_j`, where `(a, b)` is
    /// joint `i`'s unit twist (angular part, velocity of `O_j`) in frame `j`'s axes, and each
    /// wrench is linear in link `j`'s ten parameters; so only the joint twists are carried
    /// from frame to frame, never a column (Khalil's regressor by Newton–Euler, carried
    /// forward instead of backward).
    pub fn regressor(&self, g: &mut Graph, columns: &[ParamId]) -> Vec<Id> {
        let frames = self.frames(g);
        let n = self.robot.dof();
        let (zero, one) = (g.zero(), g.constant(1.0));
        let qd: Vec<Id> = (0..n).map(|j| g.input(&format!("qd{}", j + 1))).collect();
        let qdd: Vec<Id> = (0..n).map(|j| g.input(&format!("qdd{}", j + 1))).collect();
        let mut kinematics = vec![None; frames.len()];
        self.forward_pass(g, &frames, &qd, &qdd, &mut |_, k, _, w, wd, vd| {
            kinematics[k] = Some((w, wd, vd));
        });
        let mut out = vec![vec![zero; columns.len()]; n];
        // (joint, angular part, linear part) of every joint met so far, in the current frame
        let mut twists: Vec<(usize, V3, V3)> = Vec::new();
        for (k, f) in frames.iter().enumerate() {
            for (_, a, b) in twists.iter_mut() {
                let arm = cross(g, *a, f.origin);
                let moved = v_add(g, *b, arm);
                *a = mat_t_vec(g, &f.rot, *a);
                *b = mat_t_vec(g, &f.rot, moved);
            }
            let (Some((j, kind)), Some((w, wd, vd))) = (f.joint, kinematics[k]) else {
                continue;
            };
            let axis = [zero, zero, one];
            twists.push(match kind {
                JointKind::Prismatic => (j, [zero; 3], axis),
                _ => (j, axis, [zero; 3]),
            });
            let u = u_matrix(g, w, wd);
            for (c, &id) in columns.iter().enumerate() {
                if standard::link_of(id) != j {
                    continue;
                }
                let kind_index = standard::kind_index(id);
                if kind_index == Kind::Ia as usize {
                    out[j][c] = qdd[j];
                    continue;
                }
                let (force, moment) = unit_wrench(g, kind_index, w, wd, vd, &u);
                for &(i, a, b) in &twists {
                    let along_n = dot(g, a, moment);
                    let along_f = dot(g, b, force);
                    out[i][c] = g.add(along_n, along_f);
                }
            }
        }
        let flat: Vec<Id> = out.into_iter().flatten().collect();
        let names: Vec<String> = (0..n)
            .flat_map(|i| (0..columns.len()).map(move |c| format!("w{}_{}", i + 1, c + 1)))
            .collect();
        g.label_outputs(&flat, &names);
        flat
    }

    /// `M(q)` (lower triangle, row by row) by the composite-rigid-body algorithm.
    pub fn crba(&self, g: &mut Graph) -> Vec<Id> {
        let frames = self.frames(g);
        let n = self.robot.dof();
        let zero = g.zero();
        // composite (J about O, MS, M) of every frame, in its own frame, from the tip down
        let mut comp: Vec<Inertia> = frames
            .iter()
            .map(|f| match f.joint {
                Some((j, _)) => self.inertia(g, j),
                None => Inertia {
                    j: [[zero; 3]; 3],
                    ms: [zero; 3],
                    m: zero,
                    ia: zero,
                },
            })
            .collect();
        for k in (1..frames.len()).rev() {
            let child = comp[k];
            let (r, p) = (frames[k].rot, frames[k].origin);
            let h = mat_vec(g, &r, child.ms);
            // R J Rᵀ = F (Rz J Rzᵀ) Fᵀ: the joint's rotation in closed form, then the
            // constant placement (a signed permutation for quarter turns: free)
            let jz = match frames[k].joint_cos_sin {
                Some((c, s)) => rotate_z_symmetric(g, c, s, &child.j),
                None => child.j,
            };
            let jr = congruence_symmetric(g, &frames[k].fixed, &jz);
            // J_O = J_A − m S(p)S(p) − S(p)S(h) − S(h)S(p), symmetric like J_A
            let mut jo = jr;
            for a in 0..3 {
                for b in a..3 {
                    let term = self.shift_term(g, a, b, p, h, child.m);
                    jo[a][b] = g.add(jo[a][b], term);
                    jo[b][a] = jo[a][b];
                }
            }
            let mp = [
                g.mul(child.m, p[0]),
                g.mul(child.m, p[1]),
                g.mul(child.m, p[2]),
            ];
            let ms = v_add(g, h, mp);
            let parent = &mut comp[k - 1];
            let mut pj = parent.j;
            for a in 0..3 {
                for b in 0..3 {
                    pj[a][b] = g.add(pj[a][b], jo[a][b]);
                }
            }
            let pms = v_add(g, parent.ms, ms);
            let pm = g.add(parent.m, child.m);
            let tag = self.tag(k - 1);
            label_matrix(g, &pj, &format!("jc{tag}"));
            g.label3(&pms, &format!("msc{tag}"));
            g.label(pm, &format!("mc{tag}"));
            comp[k - 1] = Inertia {
                j: pj,
                ms: pms,
                m: pm,
                ia: comp[k - 1].ia,
            };
        }
        let mut m = vec![vec![zero; n]; n];
        for (k, f) in frames.iter().enumerate() {
            let Some((i, kind)) = f.joint else { continue };
            let c = comp[k];
            // force and moment about O_i of the composite under a unit joint acceleration
            let (mut force, mut moment) = match kind {
                JointKind::Prismatic => ([zero, zero, c.m], {
                    let z = [zero, zero, g.constant(1.0)];
                    cross(g, c.ms, z)
                }),
                _ => {
                    let one = g.constant(1.0);
                    let z = [zero, zero, one];
                    (cross(g, z, c.ms), [c.j[0][2], c.j[1][2], c.j[2][2]])
                }
            };
            let ia = self.inertia(g, i).ia;
            let own = match kind {
                JointKind::Prismatic => force[2],
                _ => moment[2],
            };
            m[i][i] = g.add(own, ia);
            // carry the wrench down the chain, reading each joint's axis component
            for kk in (1..=k).rev() {
                let (r, p) = (frames[kk].rot, frames[kk].origin);
                let rf = mat_vec(g, &r, force);
                let rn = mat_vec(g, &r, moment);
                let pxf = cross(g, p, rf);
                force = rf;
                moment = v_add(g, rn, pxf);
                // the wrench of column i's unit acceleration, in frame kk − 1
                let tag = format!("{}_{}", i + 1, self.tag(kk - 1));
                g.label3(&force, &format!("fm{tag}"));
                g.label3(&moment, &format!("nm{tag}"));
                if let Some((j, jk)) = frames[kk - 1].joint {
                    m[i][j] = match jk {
                        JointKind::Prismatic => force[2],
                        _ => moment[2],
                    };
                }
            }
        }
        let pairs: Vec<(usize, usize)> =
            (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).collect();
        let out: Vec<Id> = pairs.iter().map(|&(i, j)| m[i][j]).collect();
        let names: Vec<String> = pairs
            .iter()
            .map(|&(i, j)| format!("m{}_{}", i + 1, j + 1))
            .collect();
        g.label_outputs(&out, &names);
        out
    }

    /// The geometric Jacobian `J(q)` (6 × n, row by row: the linear rows first, then the
    /// angular ones) of the last frame of the chain (the tool frame), so that
    /// `[v; ω] = J q̇` for the tool's origin. `in_tool_frame` false: both parts in the base
    /// frame (Pinocchio's `LOCAL_WORLD_ALIGNED`); true: both in the tool frame (`LOCAL`).
    /// Column j of a revolute joint is `[z_j × (p_tool − p_j); z_j]`, of a prismatic one
    /// `[z_j; 0]`, with `z_j`, `p_j` the axis and origin of frame j in the base frame.
    pub fn jacobian(&self, g: &mut Graph, in_tool_frame: bool) -> Vec<Id> {
        let frames = self.frames(g);
        let n = self.robot.dof();
        let (one, zero) = (g.constant(1.0), g.zero());
        let mut rot = [[one, zero, zero], [zero, one, zero], [zero, zero, one]];
        let mut origin = [zero; 3];
        let mut axes: Vec<(JointKind, V3, V3)> = Vec::new();
        for f in &frames {
            let step = mat_vec(g, &rot, f.origin);
            origin = v_add(g, origin, step);
            rot = mat_mul(g, &rot, &f.rot);
            if let Some((j, kind)) = f.joint {
                // a joint turns or slides along its own frame's z: the axis after the joint
                let z = [rot[0][2], rot[1][2], rot[2][2]];
                g.label3(&z, &format!("z{}", j + 1));
                g.label3(&origin, &format!("p{}", j + 1));
                axes.push((kind, z, origin));
            }
        }
        let mut linear = vec![[zero; 3]; n];
        let mut angular = vec![[zero; 3]; n];
        for (j, (kind, z, p)) in axes.into_iter().enumerate() {
            match kind {
                JointKind::Prismatic => linear[j] = z,
                _ => {
                    let arm = [
                        g.sub(origin[0], p[0]),
                        g.sub(origin[1], p[1]),
                        g.sub(origin[2], p[2]),
                    ];
                    linear[j] = cross(g, z, arm);
                    angular[j] = z;
                }
            }
        }
        if in_tool_frame {
            for j in 0..n {
                linear[j] = mat_t_vec(g, &rot, linear[j]);
                angular[j] = mat_t_vec(g, &rot, angular[j]);
            }
        }
        let mut out = Vec::with_capacity(6 * n);
        for part in [&linear, &angular] {
            for a in 0..3 {
                out.extend(part.iter().map(|col| col[a]));
            }
        }
        let names: Vec<String> = (0..6)
            .flat_map(|r| (0..n).map(move |c| format!("j{}_{}", r + 1, c + 1)))
            .collect();
        g.label_outputs(&out, &names);
        out
    }

    /// Entry (a, b) of `−m S(p)S(p) − S(p)S(h) − S(h)S(p)`.
    fn shift_term(&self, g: &mut Graph, a: usize, b: usize, p: V3, h: V3, m: Id) -> Id {
        // S(x)S(y) = y xᵀ − (x·y) 1
        let sxsy = |g: &mut Graph, x: V3, y: V3| -> Id {
            let outer = g.mul(y[a], x[b]);
            if a == b {
                let d = dot(g, x, y);
                g.sub(outer, d)
            } else {
                outer
            }
        };
        let pp = sxsy(g, p, p);
        let mpp = g.mul(m, pp);
        let ph = sxsy(g, p, h);
        let hp = sxsy(g, h, p);
        let s = g.add(mpp, ph);
        let s = g.add(s, hp);
        g.neg(s)
    }
}
