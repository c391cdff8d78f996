//! What `dynsimp eval` can print: one entry of [`FIELDS`] per quantity.
//!
//! A field is prepared once per run ([`Field::prepare`]) and then evaluated at every state,
//! on any thread. Adding a quantity is adding one entry: most are [`tape_field`] of the
//! outputs a [`Recursive`] builds into the run's [`Shared`] graph, with an optional step
//! after it (friction added). That graph holds every such field's outputs and is compiled
//! to one [`Tape`], evaluated once per state, so that what `M`, `H` and `τ` have in common
//! (the frames, their sines and cosines) is computed once.

use crate::emit::graph::{Graph, Id, Tape};
use crate::emit::recursive::Recursive;
use crate::emit::regressor::{Column, Columns, Regressor};
use crate::params::{sign, BaseModel, FrictionKind, FrictionParameter};
use crate::report::eq1::{cholesky, inverse_factored, solve_factored, solve_spd};
use crate::robot::Robot;

use super::input::State;

/// The robot as the fields are prepared from it.
pub struct Model<'a> {
    pub robot: &'a Robot,
    pub base: &'a BaseModel,
}

impl<'a> Model<'a> {
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The recursion on the robot file's values in base parameters.
    fn recursive(&self) -> Recursive<'a> {
        Recursive::new(self.robot, self.base.values.clone())
    }
}

/// How a field's values are laid out.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// One value per entry (`H_3` in CSV).
    Vector(usize),
    /// Rows × columns, row by row (`M_2_3`).
    Matrix(usize, usize),
    /// Rows × named columns, row by row (`W_2_XX1R`).
    Table(usize, Vec<String>),
    /// Names only, the same at every state: printed in JSON, no CSV column.
    Names(Vec<String>),
}

impl Shape {
    /// Number of values per state.
    pub fn len(&self) -> usize {
        match self {
            Shape::Vector(n) => *n,
            Shape::Matrix(r, c) => r * c,
            Shape::Table(r, names) => r * names.len(),
            Shape::Names(_) => 0,
        }
    }
}

/// A field's values at one state.
pub trait Eval: Send + Sync {
    /// Writes the values into `out` (`shape.len()` of them); false: the field has no value at
    /// this state (forward dynamics without torques). `shared` is the shared tape's outputs
    /// at this state; `work` is scratch kept between calls.
    fn at(&self, state: &State, shared: &[f64], work: &mut Vec<f64>, out: &mut [f64]) -> bool;
}

/// The graph all fields of a run add their outputs to, compiled once they are prepared.
pub struct Shared<'a> {
    recursive: Recursive<'a>,
    graph: Graph,
    outputs: Vec<Id>,
}

impl<'a> Shared<'a> {
    pub fn new(model: &Model<'a>) -> Shared<'a> {
        Shared {
            recursive: model.recursive(),
            graph: Graph::default(),
            outputs: Vec::new(),
        }
    }

    /// Adds the outputs `build` makes of the recursion; where they will be in the tape's
    /// outputs.
    pub fn add(
        &mut self,
        build: impl FnOnce(&Recursive, &mut Graph) -> Vec<Id>,
    ) -> std::ops::Range<usize> {
        let ids = build(&self.recursive, &mut self.graph);
        let start = self.outputs.len();
        self.outputs.extend(ids);
        start..self.outputs.len()
    }

    /// The tape of every output added, without the nodes no output depends on (as the
    /// generated code computes them).
    pub fn tape(&self) -> Tape {
        let (graph, outputs) = self.graph.without_identities(&self.outputs);
        graph.tape(&outputs)
    }
}

/// A field prepared for a robot.
pub struct Prepared {
    pub shape: Shape,
    pub eval: Box<dyn Eval>,
}

/// One quantity `eval` can print.
pub struct Field {
    /// Its name on the command line and in the output.
    pub name: &'static str,
    /// What it is (listed by `--help`).
    pub doc: &'static str,
    /// Printed without `--fields`.
    pub default: bool,
    /// Builds what evaluates it (adding to the shared graph where it uses it).
    pub prepare: fn(&Model, &mut Shared) -> Prepared,
}

/// Every field, in the order `--fields all` prints them.
pub const FIELDS: &[Field] = &[
    Field {
        name: "M",
        doc: "the inertia matrix M(q)",
        default: true,
        prepare: mass_matrix,
    },
    Field {
        name: "H",
        doc: "H(q, qd) = C qd + G, without friction",
        default: true,
        prepare: h_vector,
    },
    Field {
        name: "tau",
        doc: "the joint torques M qdd + H + F_fr",
        default: true,
        prepare: torque,
    },
    Field {
        name: "friction",
        doc: "the joint friction F_fr(qd) (zeros for a robot without friction)",
        default: false,
        prepare: friction,
    },
    Field {
        name: "G",
        doc: "gravity G(q) = H(q, 0)",
        default: false,
        prepare: gravity,
    },
    Field {
        name: "C",
        doc: "the Coriolis matrix of Christoffel symbols, C qd + G = H",
        default: false,
        prepare: coriolis,
    },
    Field {
        name: "J",
        doc: "the tool frame's geometric Jacobian, linear rows first, base frame",
        default: false,
        prepare: |m, s| jacobian(m, s, false),
    },
    Field {
        name: "J_tool",
        doc: "the same in the tool frame's axes",
        default: false,
        prepare: |m, s| jacobian(m, s, true),
    },
    Field {
        name: "forward_dynamics",
        doc: "M^-1 (tau - H - F_fr) for the state's tau (absent without one)",
        default: false,
        prepare: forward_dynamics,
    },
    Field {
        name: "dtau_dq",
        doc: "d tau / d q, row i column j = d tau_i / d q_j (torque_derivatives' first)",
        default: false,
        prepare: |m, s| torque_derivative(m, s, false),
    },
    Field {
        name: "dtau_dqd",
        doc: "d tau / d qd, friction's FV on the diagonal (sign's derivative taken as 0)",
        default: false,
        prepare: |m, s| torque_derivative(m, s, true),
    },
    Field {
        name: "dG_dq",
        doc: "d G / d q (gravity_derivative)",
        default: false,
        prepare: gravity_derivative,
    },
    Field {
        name: "dqdd_dq",
        doc: "d qdd / d q of the forward dynamics at the state's tau (absent without one)",
        default: false,
        prepare: |m, _| forward_derivative(m, ForwardPart::ByPosition),
    },
    Field {
        name: "dqdd_dqd",
        doc: "d qdd / d qd of the forward dynamics at the state's tau (absent without one)",
        default: false,
        prepare: |m, _| forward_derivative(m, ForwardPart::ByVelocity),
    },
    Field {
        name: "M_inv",
        doc: "the inverse inertia matrix, d qdd / d tau (with the forward dynamics: absent without tau)",
        default: false,
        prepare: |m, _| forward_derivative(m, ForwardPart::Inverse),
    },
    Field {
        name: "W_columns",
        doc: "the names of the regressor's columns: base parameters, then FVj, FSj, OFFj",
        default: false,
        prepare: regressor_names,
    },
    Field {
        name: "W_values",
        doc: "the robot file's values of those parameters: W W_values = tau",
        default: false,
        prepare: regressor_values,
    },
    Field {
        name: "W",
        doc: "the regressor W(q, qd, qdd), one row per joint (sign(0) = 0)",
        default: false,
        prepare: regressor,
    },
];

/// The names printed without `--fields`.
pub fn defaults() -> Vec<String> {
    FIELDS
        .iter()
        .filter(|f| f.default)
        .map(|f| f.name.to_string())
        .collect()
}

/// What `--help` says of `--fields`: every field and what it is.
pub fn help() -> String {
    let mut text = format!(
        "What to print, comma-separated, or `all` [default: {}]:",
        defaults().join(",")
    );
    for f in FIELDS {
        text.push_str(&format!("\n  {}: {}", f.name, f.doc));
    }
    text
}

/// The field named `name`.
pub fn field(name: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.name == name)
}

/// The step after a tape: the state and the tape's outputs, changed in place.
type Then = Box<dyn Fn(&State, &mut [f64]) + Send + Sync>;

/// A field made of outputs of the shared tape, then `then`.
struct TapeField {
    range: std::ops::Range<usize>,
    then: Option<Then>,
}

impl Eval for TapeField {
    fn at(&self, s: &State, shared: &[f64], _: &mut Vec<f64>, out: &mut [f64]) -> bool {
        out.copy_from_slice(&shared[self.range.clone()]);
        if let Some(then) = &self.then {
            then(s, out);
        }
        true
    }
}

/// The field of the graph outputs `build` makes of the model's recursion in the shared
/// graph, laid out as `shape`, followed by `then` (none: the outputs as they are).
pub fn tape_field(
    shared: &mut Shared,
    shape: Shape,
    build: impl FnOnce(&Recursive, &mut Graph) -> Vec<Id>,
    then: Option<Then>,
) -> Prepared {
    let range = shared.add(build);
    debug_assert_eq!(range.len(), shape.len());
    Prepared {
        shape,
        eval: Box::new(TapeField { range, then }),
    }
}

/// `M` row by row from the composite-rigid-body algorithm's lower triangle.
fn full_mass_matrix(r: &Recursive, g: &mut Graph, n: usize) -> Vec<Id> {
    let lower = r.crba(g);
    let at = |i: usize, j: usize| {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        lower[i * (i + 1) / 2 + j]
    };
    (0..n).flat_map(|i| (0..n).map(move |j| at(i, j))).collect()
}

fn mass_matrix(m: &Model, s: &mut Shared) -> Prepared {
    let n = m.dof();
    tape_field(
        s,
        Shape::Matrix(n, n),
        |r, g| full_mass_matrix(r, g, n),
        None,
    )
}

fn h_vector(m: &Model, s: &mut Shared) -> Prepared {
    let shape = Shape::Vector(m.dof());
    tape_field(s, shape, |r, g| r.newton_euler(g, false), None)
}

fn gravity(m: &Model, s: &mut Shared) -> Prepared {
    tape_field(s, Shape::Vector(m.dof()), |r, g| r.gravity(g), None)
}

/// Adds `F_fr(q̇)` to `out`.
fn add_friction(friction: &[FrictionParameter], qd: &[f64], out: &mut [f64]) {
    for p in friction {
        out[p.joint] += p.torque(qd);
    }
}

fn torque(m: &Model, s: &mut Shared) -> Prepared {
    let friction = m.base.friction.clone();
    let then: Then = Box::new(move |s, out| add_friction(&friction, &s.qd, out));
    let shape = Shape::Vector(m.dof());
    tape_field(s, shape, |r, g| r.newton_euler(g, true), Some(then))
}

/// A field computed from the state alone, without a tape.
struct Direct<F>(F);

impl<F: Fn(&State, &mut [f64]) + Send + Sync> Eval for Direct<F> {
    fn at(&self, s: &State, _: &[f64], _: &mut Vec<f64>, out: &mut [f64]) -> bool {
        out.fill(0.0);
        (self.0)(s, out);
        true
    }
}

fn friction(m: &Model, _: &mut Shared) -> Prepared {
    let friction = m.base.friction.clone();
    Prepared {
        shape: Shape::Vector(m.dof()),
        eval: Box::new(Direct(move |s: &State, out: &mut [f64]| {
            add_friction(&friction, &s.qd, out)
        })),
    }
}

fn jacobian(m: &Model, s: &mut Shared, in_tool_frame: bool) -> Prepared {
    let shape = Shape::Matrix(6, m.dof());
    tape_field(s, shape, |r, g| r.jacobian(g, in_tool_frame), None)
}

/// `C(q, q̇)` from the velocity part `V(q, q̇) = H(q, q̇) − G(q)`, a quadratic form in `q̇`
/// whose symmetric coefficients are the Christoffel symbols `c_ijk`: `V(e_j) = c_·jj` and
/// `V(e_j + e_k) = c_·jj + c_·kk + 2 c_·jk` give them all from `n (n + 1) / 2` evaluations of
/// the Newton–Euler tape, and `C_ij = Σ_k c_ijk q̇_k`.
struct Coriolis {
    velocity_part: Tape,
    n: usize,
}

impl Eval for Coriolis {
    fn at(&self, s: &State, _: &[f64], work: &mut Vec<f64>, out: &mut [f64]) -> bool {
        let n = self.n;
        let mut e = vec![0.0; n];
        let mut v = vec![0.0; n];
        // diag[j][i] = c_ijj
        let mut diag = vec![0.0; n * n];
        for j in 0..n {
            e[j] = 1.0;
            self.velocity_part
                .eval_into(&s.q, &e, &[], work, &mut diag[j * n..(j + 1) * n]);
            e[j] = 0.0;
        }
        out.fill(0.0);
        for j in 0..n {
            for i in 0..n {
                out[i * n + j] += diag[j * n + i] * s.qd[j];
            }
            for k in j + 1..n {
                e[j] = 1.0;
                e[k] = 1.0;
                self.velocity_part.eval_into(&s.q, &e, &[], work, &mut v);
                e[j] = 0.0;
                e[k] = 0.0;
                for i in 0..n {
                    let c = 0.5 * (v[i] - diag[j * n + i] - diag[k * n + i]);
                    out[i * n + j] += c * s.qd[k];
                    out[i * n + k] += c * s.qd[j];
                }
            }
        }
        true
    }
}

fn coriolis(m: &Model, _: &mut Shared) -> Prepared {
    let n = m.dof();
    let r = m.recursive();
    let mut g = Graph::default();
    let h = r.newton_euler(&mut g, false);
    let gr = r.gravity(&mut g);
    let v: Vec<Id> = h.iter().zip(&gr).map(|(&h, &gr)| g.sub(h, gr)).collect();
    Prepared {
        shape: Shape::Matrix(n, n),
        eval: Box::new(Coriolis {
            velocity_part: g.tape(&v),
            n,
        }),
    }
}

/// `M⁻¹ (τ − H − F_fr)` from `M` and `H` in the shared tape.
struct ForwardDynamics {
    m_and_h: std::ops::Range<usize>,
    friction: Vec<FrictionParameter>,
    n: usize,
}

impl Eval for ForwardDynamics {
    fn at(&self, s: &State, shared: &[f64], _: &mut Vec<f64>, out: &mut [f64]) -> bool {
        let Some(tau) = &s.tau else { return false };
        let n = self.n;
        let (m, h) = shared[self.m_and_h.clone()].split_at(n * n);
        let mut rhs: Vec<f64> = (0..n).map(|i| tau[i] - h[i]).collect();
        let mut friction = vec![0.0; n];
        add_friction(&self.friction, &s.qd, &mut friction);
        for (r, f) in rhs.iter_mut().zip(friction) {
            *r -= f;
        }
        let rows: Vec<Vec<f64>> = m.chunks(n.max(1)).map(<[f64]>::to_vec).collect();
        match solve_spd(&rows, &rhs) {
            Some(qdd) => {
                out.copy_from_slice(&qdd);
                true
            }
            None => false,
        }
    }
}

fn forward_dynamics(m: &Model, s: &mut Shared) -> Prepared {
    let n = m.dof();
    let m_and_h = s.add(|r, g| {
        let mut outputs = full_mass_matrix(r, g, n);
        outputs.extend(r.newton_euler(g, false));
        outputs
    });
    Prepared {
        shape: Shape::Vector(n),
        eval: Box::new(ForwardDynamics {
            m_and_h,
            friction: m.base.friction.clone(),
            n,
        }),
    }
}

fn regressor_names(m: &Model, _: &mut Shared) -> Prepared {
    Prepared {
        shape: Shape::Names(Columns::of(m.base).names),
        eval: Box::new(Direct(|_: &State, _: &mut [f64]| {})),
    }
}

fn regressor_values(m: &Model, _: &mut Shared) -> Prepared {
    let values = Columns::of(m.base).values;
    Prepared {
        shape: Shape::Vector(values.len()),
        eval: Box::new(Direct(move |_: &State, out: &mut [f64]| {
            out.copy_from_slice(&values)
        })),
    }
}

/// The regressor's tape, with `sign` taken of the Coulomb columns' outputs (`q̇_j`).
struct RegressorField {
    tape: Tape,
    kinds: Vec<Column>,
}

impl Eval for RegressorField {
    fn at(&self, s: &State, _: &[f64], work: &mut Vec<f64>, out: &mut [f64]) -> bool {
        self.tape.eval_into(&s.q, &s.qd, &s.qdd, work, out);
        let nb = self.kinds.len();
        for (k, o) in out.iter_mut().enumerate() {
            if let Column::Friction(_, FrictionKind::Coulomb) = self.kinds[k % nb] {
                *o = sign(*o);
            }
        }
        true
    }
}

fn regressor(m: &Model, _: &mut Shared) -> Prepared {
    let w = Regressor::new(m.robot, m.base);
    Prepared {
        shape: Shape::Table(m.dof(), w.columns.names.clone()),
        eval: Box::new(RegressorField {
            tape: w.tape().clone(),
            kinds: w.columns.kinds.clone(),
        }),
    }
}

/// The names `q1 … qn` (or `qd1 …`).
fn joint_inputs(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|j| format!("{prefix}{j}")).collect()
}

/// `∂Γ/∂q` or `∂Γ/∂q̇` row by row: the Newton–Euler graph differentiated in forward mode (as
/// the generated `torque_derivatives`), with `FV` added on the diagonal of `∂Γ/∂q̇`.
fn torque_derivative(m: &Model, s: &mut Shared, by_velocity: bool) -> Prepared {
    let n = m.dof();
    let prefix = if by_velocity { "qd" } else { "q" };
    let viscous: Vec<(usize, f64)> = m
        .base
        .friction
        .iter()
        .filter(|p| by_velocity && p.kind == FrictionKind::Viscous)
        .map(|p| (p.joint, p.value))
        .collect();
    let then: Then = Box::new(move |_, out| {
        for &(j, fv) in &viscous {
            out[j * n + j] += fv;
        }
    });
    tape_field(
        s,
        Shape::Matrix(n, n),
        |r, g| {
            let tau = r.newton_euler(g, true);
            g.jacobian(&tau, &joint_inputs(prefix, n))
        },
        Some(then),
    )
}

fn gravity_derivative(m: &Model, s: &mut Shared) -> Prepared {
    let n = m.dof();
    tape_field(
        s,
        Shape::Matrix(n, n),
        |r, g| {
            let gravity = r.gravity(g);
            g.jacobian(&gravity, &joint_inputs("q", n))
        },
        None,
    )
}

/// Which result of the forward dynamics' derivatives a field prints.
#[derive(Clone, Copy)]
enum ForwardPart {
    ByPosition,
    ByVelocity,
    Inverse,
}

/// `∂q̈/∂q`, `∂q̈/∂q̇` or `M⁻¹` at the forward dynamics' `q̈` for the state's `τ`: `M`, `H`
/// and the torque's derivatives from their own tapes (the last at that `q̈`, not the state's),
/// then `∂q̈/∂x = −M⁻¹ ∂Γ/∂x`.
struct ForwardDerivative {
    m_and_h: Tape,
    torque_jacobian: Tape,
    friction: Vec<FrictionParameter>,
    part: ForwardPart,
    n: usize,
}

impl Eval for ForwardDerivative {
    fn at(&self, s: &State, _: &[f64], work: &mut Vec<f64>, out: &mut [f64]) -> bool {
        let Some(tau) = &s.tau else { return false };
        let n = self.n;
        let mut mh = vec![0.0; n * n + n];
        self.m_and_h.eval_into(&s.q, &s.qd, &[], work, &mut mh);
        let (m, h) = mh.split_at(n * n);
        let mut rhs: Vec<f64> = (0..n).map(|i| tau[i] - h[i]).collect();
        let mut friction = vec![0.0; n];
        add_friction(&self.friction, &s.qd, &mut friction);
        for (r, f) in rhs.iter_mut().zip(&friction) {
            *r -= f;
        }
        let rows: Vec<Vec<f64>> = m.chunks(n.max(1)).map(<[f64]>::to_vec).collect();
        // one factorisation gives q̈ and M⁻¹
        let Some(l) = cholesky(&rows, 0.0) else {
            return false;
        };
        let qdd = solve_factored(&l, &rhs);
        let inverse: Vec<f64> = inverse_factored(&l).concat();
        let d = match self.part {
            ForwardPart::Inverse => {
                out.copy_from_slice(&inverse);
                return true;
            }
            part => {
                let mut d = vec![0.0; 2 * n * n];
                self.torque_jacobian
                    .eval_into(&s.q, &s.qd, &qdd, work, &mut d);
                if matches!(part, ForwardPart::ByVelocity) {
                    for p in &self.friction {
                        if p.kind == FrictionKind::Viscous {
                            d[n * n + p.joint * n + p.joint] += p.value;
                        }
                    }
                    d.split_off(n * n)
                } else {
                    d.truncate(n * n);
                    d
                }
            }
        };
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = -(0..n)
                    .map(|k| inverse[i * n + k] * d[k * n + j])
                    .sum::<f64>();
            }
        }
        true
    }
}

fn forward_derivative(m: &Model, part: ForwardPart) -> Prepared {
    let n = m.dof();
    let r = m.recursive();
    let mut g = Graph::default();
    let mut outputs = full_mass_matrix(&r, &mut g, n);
    outputs.extend(r.newton_euler(&mut g, false));
    let m_and_h = g.tape(&outputs);
    let mut g = Graph::default();
    let tau = r.newton_euler(&mut g, true);
    let mut jacobian = g.jacobian(&tau, &joint_inputs("q", n));
    jacobian.extend(g.jacobian(&tau, &joint_inputs("qd", n)));
    Prepared {
        shape: Shape::Matrix(n, n),
        eval: Box::new(ForwardDerivative {
            m_and_h,
            torque_jacobian: g.tape(&jacobian),
            friction: m.base.friction.clone(),
            part,
            n,
        }),
    }
}
