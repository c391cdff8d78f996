//! The regressor `W(q, q̇, q̈)` of `Γ = W χ`: the torque is linear in the base parameters and
//! the friction parameters `χ`, and identification fits `χ` to measured torques through it.
//!
//! Columns: the inertial base parameters in the model's order, then `FVj`, `FSj`, `OFFj` of
//! every joint, whether or not the robot file gives friction (identification needs those
//! columns to estimate it; their value is zero where the file has none). The rigid-body
//! columns are the exact Newton–Euler regressor ([`Recursive::regressor`]); a base parameter
//! keeps the column of the standard parameter it is named after (see `params`). The reduced
//! regressor leaves out the columns of the parameters that the simplification found
//! negligible for the torque: those that no kept term of `M` or of `H` holds, and the
//! friction terms it dropped.

use std::cell::RefCell;

use proc_macro2::TokenStream;
use quote::quote;

use super::graph::{Graph, Id, Tape};
use super::ir::{ident, Float, Ops};
use super::literals::usize_lit;
use super::lower;
use super::recursive::Recursive;
use crate::params::{sign, BaseModel, FrictionKind};
use crate::robot::{Robot, StateBox};
use crate::simplify::Simplified;
use crate::symbolic::ParamId;

/// What a column of the regressor multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// An inertial base parameter: the standard parameter whose column it keeps.
    Inertial(ParamId),
    /// A friction coefficient of a joint (0-based).
    Friction(usize, FrictionKind),
}

/// The regressor's parameter vector `χ`: names, values from the robot file, and what each
/// column multiplies.
#[derive(Debug, Clone)]
pub struct Columns {
    /// `XX1R`, …, `FV1`, `FS1`, `OFF1`, `FV2`, ….
    pub names: Vec<String>,
    /// The robot file's values (zero for friction the file does not give).
    pub values: Vec<f64>,
    /// What each column multiplies.
    pub kinds: Vec<Column>,
}

fn friction_name(kind: FrictionKind, joint: usize) -> String {
    let prefix = match kind {
        FrictionKind::Viscous => "FV",
        FrictionKind::Coulomb => "FS",
        FrictionKind::Offset => "OFF",
    };
    format!("{prefix}{}", joint + 1)
}

impl Columns {
    /// All columns of `base`'s regressor.
    pub fn of(base: &BaseModel) -> Columns {
        let mut c = Columns {
            names: Vec::new(),
            values: Vec::new(),
            kinds: Vec::new(),
        };
        for p in &base.params {
            c.names.push(p.name.clone());
            c.values.push(p.value);
            c.kinds.push(Column::Inertial(p.id));
        }
        for joint in 0..base.model.dof() {
            for kind in FrictionKind::ALL {
                let value = base
                    .friction
                    .iter()
                    .find(|p| p.joint == joint && p.kind == kind)
                    .map_or(0.0, |p| p.value);
                c.names.push(friction_name(kind, joint));
                c.values.push(value);
                c.kinds.push(Column::Friction(joint, kind));
            }
        }
        c
    }

    /// The indices of the columns the reduced regressor keeps: all but those of the
    /// parameters negligible for the torque in `s` (see the module's doc).
    pub fn reduced(&self, s: &Simplified) -> Vec<usize> {
        let dropped = s.negligible_in_m_and_h();
        (0..self.kinds.len())
            .filter(|&c| match self.kinds[c] {
                Column::Inertial(id) => !dropped.contains(&id),
                Column::Friction(..) => !s.negligible_friction.contains(&self.names[c]),
            })
            .collect()
    }

    fn subset(&self, keep: &[usize]) -> Columns {
        Columns {
            names: keep.iter().map(|&c| self.names[c].clone()).collect(),
            values: keep.iter().map(|&c| self.values[c]).collect(),
            kinds: keep.iter().map(|&c| self.kinds[c]).collect(),
        }
    }
}

/// The graph of the regressor with columns `cols`: `dof × cols.len()` outputs, row by row.
/// A Coulomb column's output is `q̇_j` itself, which the code and [`Regressor::eval_into`]
/// pass through `sign`.
fn graph(recursive: &Recursive, dof: usize, cols: &Columns) -> (Graph, Vec<Id>) {
    let mut g = Graph::default();
    let inertial: Vec<ParamId> = cols
        .kinds
        .iter()
        .filter_map(|k| match k {
            Column::Inertial(id) => Some(*id),
            Column::Friction(..) => None,
        })
        .collect();
    let rigid = recursive.regressor(&mut g, &inertial);
    let (zero, one) = (g.zero(), g.constant(1.0));
    let mut out = Vec::with_capacity(dof * cols.kinds.len());
    for i in 0..dof {
        let mut r = 0;
        for kind in &cols.kinds {
            out.push(match *kind {
                Column::Inertial(_) => {
                    r += 1;
                    rigid[i * inertial.len() + r - 1]
                }
                Column::Friction(j, _) if j != i => zero,
                Column::Friction(_, FrictionKind::Offset) => one,
                Column::Friction(j, _) => g.input(&format!("qd{}", j + 1)),
            });
        }
    }
    (g, out)
}

/// The regressor of one robot, for numeric evaluation (identification, the exciting
/// trajectory's optimiser): the same graph the emitted `regressor` is lowered from, compiled
/// to a [`Tape`].
pub struct Regressor {
    /// Its columns.
    pub columns: Columns,
    dof: usize,
    tape: Tape,
    scratch: RefCell<Vec<f64>>,
}

impl Regressor {
    /// The regressor of `robot` in the parameters of `base`.
    pub fn new(robot: &Robot, base: &BaseModel) -> Regressor {
        Regressor::with_columns(robot, Columns::of(base))
    }

    fn with_columns(robot: &Robot, columns: Columns) -> Regressor {
        let recursive = Recursive::new(robot, Vec::new());
        let (graph, outputs) = graph(&recursive, robot.dof(), &columns);
        Regressor {
            columns,
            dof: robot.dof(),
            tape: graph.tape(&outputs),
            scratch: RefCell::new(Vec::new()),
        }
    }

    /// The regressor of the columns `keep` (indices into [`Regressor::columns`], in that
    /// order): what identification of a subset of the parameters fits, computing only what
    /// those columns need.
    pub fn keeping(&self, robot: &Robot, keep: &[usize]) -> Regressor {
        Regressor::with_columns(robot, self.columns.subset(keep))
    }

    /// The compiled graph (a Coulomb column's output is `q̇_j`, not yet its sign).
    // read by `eval` (the `cli` feature)
    #[cfg_attr(not(feature = "cli"), allow(dead_code))]
    pub(crate) fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Number of joints (rows).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// `W(q, q̇, q̈)` into `out`, `dof × columns` row by row (`out` shorter: truncated).
    pub fn eval_into(&self, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        self.tape
            .eval_into(q, qd, qdd, &mut self.scratch.borrow_mut(), out);
        let nb = self.columns.kinds.len();
        for (k, o) in out.iter_mut().take(self.tape.outputs()).enumerate() {
            if let Column::Friction(_, FrictionKind::Coulomb) = self.columns.kinds[k % nb] {
                *o = sign(*o);
            }
        }
    }
}

/// Operations of the emitted regressors.
#[derive(Debug, Clone, Copy, Default)]
pub struct RegressorOps {
    /// `regressor`.
    pub full: Ops,
    /// `regressor_reduced`.
    pub reduced: Ops,
}

/// One regressor function `name(q, qd, qdd) -> [[f64; nb]; DOF]` and its stacked form.
fn function(
    name: &str,
    robot: &Robot,
    cols: &Columns,
    fma: bool,
    state_box: &StateBox,
    doc: &str,
) -> (TokenStream, Ops) {
    let dof = robot.dof();
    let recursive = Recursive::named(robot, Vec::new(), Vec::new());
    let (g, outputs) = graph(&recursive, dof, cols);
    let l = lower::lower(
        &g,
        &outputs,
        &["q", "qd", "qdd"],
        Float::F64,
        fma,
        state_box,
    );
    let nb = cols.kinds.len();
    let uses_sign = cols
        .kinds
        .iter()
        .any(|k| matches!(k, Column::Friction(_, FrictionKind::Coulomb)));
    let rows = (0..dof).map(|i| {
        let items = (0..nb).map(|c| {
            let e = &l.outs[i * nb + c];
            match cols.kinds[c] {
                Column::Friction(j, FrictionKind::Coulomb) if j == i => quote!(sign(#e)),
                _ => quote!(#e),
            }
        });
        quote!([#(#items),*])
    });
    let sign_fn = if uses_sign {
        quote! {
            // sign(0) = 0, as the model's friction reads it (and NaN gives 0)
            #[inline(always)]
            fn sign(x: f64) -> f64 {
                if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else { 0.0 }
            }
        }
    } else {
        quote!()
    };
    let (sig, destructure, stmts) = (&l.sig, &l.destructure, &l.stmts);
    let (n, nb_l) = (usize_lit(dof), usize_lit(nb));
    let fn_name = ident(name);
    let stacked = ident(&format!("{name}_stacked"));
    let doc = format!(" {doc}");
    let stacked_doc = format!(
        " The stacked `{name}` of many samples, without allocating: sample `k`'s `DOF` rows \
         go to `blocks[k]` (the blocks lie one after the other in memory: the stacked matrix, \
         row-major). Fills as many samples as `q`, `qd`, `qdd` and `blocks` all hold, and \
         returns that number."
    );
    let code = quote! {
        #[doc = #doc]
        #[inline]
        #[allow(unused_variables)]
        pub fn #fn_name(#sig) -> [[f64; #nb_l]; #n] {
            #sign_fn
            #destructure
            #stmts
            [#(#rows),*]
        }
        #[doc = #stacked_doc]
        pub fn #stacked(
            q: &[[f64; #n]],
            qd: &[[f64; #n]],
            qdd: &[[f64; #n]],
            blocks: &mut [[[f64; #nb_l]; #n]],
        ) -> usize {
            let mut filled = 0;
            let states = q.iter().zip(qd).zip(qdd);
            for (block, ((q, qd), qdd)) in blocks.iter_mut().zip(states) {
                *block = #fn_name(q, qd, qdd);
                filled += 1;
            }
            filled
        }
    };
    (code, l.ops)
}

fn names_array(names: &[String]) -> TokenStream {
    quote!([#(#names),*])
}

/// The top level's regressor items: the columns' names and values, `regressor`,
/// `regressor_reduced` and their stacked forms.
pub(super) fn regressor_items(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    fma: bool,
    state_box: &StateBox,
) -> (TokenStream, RegressorOps) {
    let cols = Columns::of(base);
    let keep = cols.reduced(s);
    let reduced = cols.subset(&keep);
    let (full_fn, full_ops) = function(
        "regressor",
        robot,
        &cols,
        fma,
        state_box,
        "The regressor `W(q, q̇, q̈)` of the exact model: `torque` of `exact` is \
         `Σ_c W[i][c] χ[c]` with `χ = REGRESSOR_PARAMETER_VALUES` (the base parameters, then \
         `FV`, `FS`, `OFF` of every joint; `sign(0) = 0`). Exact (kinematics only: no \
         parameter value enters it).",
    );
    let (reduced_fn, reduced_ops) = function(
        "regressor_reduced",
        robot,
        &reduced,
        fma,
        state_box,
        "The reduced regressor: `regressor` without the columns of the parameters the \
         simplification found negligible for the torque (`REDUCED_REGRESSOR_COLUMNS` lists \
         the columns kept, as indices into `REGRESSOR_PARAMETER_NAMES`). What identification \
         of the reduced parameter set fits.",
    );
    // by name where the constants table has the value (every base parameter, the friction
    // the file gives), else the literal zero
    let values = cols.names.iter().zip(&cols.kinds).map(|(name, kind)| {
        let named = match kind {
            Column::Inertial(_) => Some(name.clone()),
            Column::Friction(..) => base
                .friction
                .iter()
                .find(|p| p.name == *name)
                .and_then(|p| super::constants::leaf(&p.name, p.value)),
        };
        match named {
            Some(n) => {
                let n = ident(&n);
                quote!(#n)
            }
            None => Float::F64.lit(0.0),
        }
    });
    let (nb, nr) = (usize_lit(cols.names.len()), usize_lit(keep.len()));
    let (names, reduced_names) = (names_array(&cols.names), names_array(&reduced.names));
    let keep_lits = keep.iter().map(|&c| usize_lit(c));
    let items = quote! {
        /// The parameters `χ` of `Γ = W χ`, the columns of `regressor`: the base parameters,
        /// then `FV`, `FS`, `OFF` of every joint.
        pub const REGRESSOR_PARAMETER_NAMES: [&str; #nb] = #names;
        /// Their values in this model (zero for friction the robot file does not give).
        pub const REGRESSOR_PARAMETER_VALUES: [f64; #nb] = [#(#values),*];
        /// The columns `regressor_reduced` keeps, as indices into `REGRESSOR_PARAMETER_NAMES`.
        pub const REDUCED_REGRESSOR_COLUMNS: [usize; #nr] = [#(#keep_lits),*];
        /// The names of the columns `regressor_reduced` keeps.
        pub const REDUCED_REGRESSOR_PARAMETER_NAMES: [&str; #nr] = #reduced_names;
        #full_fn
        #reduced_fn
    };
    (
        items,
        RegressorOps {
            full: full_ops,
            reduced: reduced_ops,
        },
    )
}

/// The exact model's torque `M q̈ + H + F_fr` for numeric evaluation, from the Newton–Euler
/// graph the emitted `exact::torque` is lowered from (a computation independent of the
/// regressor's): what simulated measurements are made of.
pub struct ExactTorque {
    tape: Tape,
    scratch: RefCell<Vec<f64>>,
    base: BaseModel,
}

impl ExactTorque {
    /// The exact torque of `robot` at the values of `base`.
    pub fn new(robot: &Robot, base: &BaseModel) -> ExactTorque {
        let recursive = Recursive::new(robot, base.values.clone());
        let mut graph = Graph::default();
        let outputs = recursive.newton_euler(&mut graph, true);
        ExactTorque {
            tape: graph.tape(&outputs),
            scratch: RefCell::new(Vec::new()),
            base: base.clone(),
        }
    }

    /// `Γ(q, q̇, q̈)` into `out` (one value per joint; `out` shorter: truncated).
    pub fn eval_into(&self, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        self.tape
            .eval_into(q, qd, qdd, &mut self.scratch.borrow_mut(), out);
        let friction = self.base.friction_torque(qd);
        for (o, f) in out.iter_mut().zip(friction) {
            *o += f;
        }
    }
}
