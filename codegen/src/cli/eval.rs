//! `dynsimp eval ROBOT --states FILE.json`: M, H and τ of the full symbolic model (in base
//! parameters) at given states, with gravity, the Coriolis matrix, the tool Jacobian, the
//! regressor `W` of `Γ = W χ` and, where a state gives joint torques, forward dynamics: the
//! interface other tools cross-check the model through.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::emit::regressor::Regressor;
use crate::emit::ToolJacobian;
use crate::model::{christoffel, Evaluator};
use crate::params::BaseModel;
use crate::pipeline::load_base_model;
use crate::report::eq1::solve_spd;
use crate::symbolic::Compiled;
use crate::Error;

use crate::robot::{read_text, MAX_DATA_BYTES};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML; see docs/robot-format.md).
    pub robot: PathBuf,
    /// The states: a JSON list `[{"q": […], "qd": […], "qdd": […]}]`, radians (metres for
    /// prismatic joints), one value per joint; `qd` and `qdd` default to zeros.
    #[arg(long, value_name = "FILE.json")]
    pub states: PathBuf,
}

/// One state as read from the file.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct State {
    q: Vec<f64>,
    #[serde(default)]
    qd: Option<Vec<f64>>,
    #[serde(default)]
    qdd: Option<Vec<f64>>,
    /// Joint torques: when given, forward dynamics `M⁻¹ (tau − H − F_fr)` is printed too.
    #[serde(default)]
    tau: Option<Vec<f64>>,
}

/// The model at one state.
#[derive(Debug, serde::Serialize)]
struct Evaluated<'a> {
    #[serde(rename = "M")]
    m: Vec<Vec<f64>>,
    #[serde(rename = "H")]
    h: Vec<f64>,
    /// Joint friction `F_fr(q̇)`, for a robot with friction.
    #[serde(skip_serializing_if = "Option::is_none")]
    friction: Option<Vec<f64>>,
    /// `M q̈ + H + F_fr`.
    tau: Vec<f64>,
    /// Gravity `G(q) = H(q, 0)`.
    #[serde(rename = "G")]
    g: Vec<f64>,
    /// The Coriolis/centrifugal matrix of Christoffel symbols, `C q̇ + G = H`.
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    /// The tool frame's geometric Jacobian, linear rows first, base frame.
    #[serde(rename = "J")]
    j: Vec<Vec<f64>>,
    /// The same with both parts in the tool frame's axes.
    #[serde(rename = "J_tool")]
    j_tool: Vec<Vec<f64>>,
    /// `M⁻¹ (tau − H − F_fr)` for the state's `tau` (absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    forward_dynamics: Option<Vec<f64>>,
    /// The names of the regressor's columns, `χ`: the base parameters, then `FVj`, `FSj`,
    /// `OFFj` of every joint (the same at every state).
    #[serde(rename = "W_columns")]
    w_columns: &'a [String],
    /// The values of those parameters in the robot file (zero for friction it does not
    /// give): `W χ = tau`.
    #[serde(rename = "W_values")]
    w_values: &'a [f64],
    /// The regressor `W(q, q̇, q̈)`, one row per joint, one column per entry of `W_columns`
    /// (`sign(0) = 0` in the Coulomb columns).
    #[serde(rename = "W")]
    w: Vec<Vec<f64>>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    // read the states first: a typo in their file should not wait for the derivation
    let states = read_states(&args.states)?;
    let (robot, base) = load_base_model(&args.robot)?;
    super::print_warnings(&args.robot, &robot.notes);
    let dof = base.model.dof();
    let context = Context {
        jacobian: ToolJacobian::new(&robot),
        regressor: Regressor::new(&robot, &base),
        base: &base,
        evaluator: base.model.evaluator(),
        coriolis: christoffel::coriolis(&base.model.chain, &base.model.m)
            .iter()
            .map(|row| row.iter().map(Compiled::new).collect())
            .collect(),
    };
    // first every state is checked (and evaluated once, for overflow), so that an error
    // leaves standard output empty; then the results are evaluated again and streamed, so
    // that memory does not grow with the number of states
    let mut inputs = Vec::with_capacity(states.len());
    for (k, state) in states.iter().enumerate() {
        let vector = |field: &str, v: &Option<Vec<f64>>| -> Result<Vec<f64>, Error> {
            match v {
                None => Ok(vec![0.0; dof]),
                Some(v) => check_length(&args.states, k, field, v, dof),
            }
        };
        let q = check_length(&args.states, k, "q", &state.q, dof)?;
        let qd = vector("qd", &state.qd)?;
        let qdd = vector("qdd", &state.qdd)?;
        let tau = match &state.tau {
            None => None,
            Some(t) => Some(check_length(&args.states, k, "tau", t, dof)?),
        };
        let input = Input { q, qd, qdd, tau };
        let e = context.evaluate(&input);
        let finite = e.m.iter().chain(&e.c).chain(&e.j).chain(&e.w).flatten();
        let finite = finite.chain(&e.h).chain(&e.tau).chain(&e.g);
        if !finite.into_iter().all(|x| x.is_finite()) {
            return Err(Error::input(
                &args.states,
                format!("states[{k}]"),
                "the model overflows at this state (a value is not finite)",
            ));
        }
        inputs.push(input);
    }
    let results = inputs.iter().map(|input| context.evaluate(input));
    let mut writer = std::io::BufWriter::new(out);
    let mut json = serde_json::Serializer::pretty(&mut writer);
    serde::Serializer::collect_seq(&mut json, results)
        .map_err(|e| Error::Output(std::io::Error::other(e)))?;
    writer.write_all(b"\n").map_err(Error::Output)?;
    writer.flush().map_err(Error::Output)
}

/// One checked state.
struct Input {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Option<Vec<f64>>,
}

/// The model prepared for evaluation at many states.
struct Context<'a> {
    jacobian: ToolJacobian,
    regressor: Regressor,
    base: &'a BaseModel,
    evaluator: Evaluator<'a>,
    coriolis: Vec<Vec<Compiled>>,
}

impl Context<'_> {
    fn evaluate(&self, s: &Input) -> Evaluated<'_> {
        let values = &self.base.values;
        let dof = s.q.len();
        let (m, h) = self.evaluator.eval(&s.q, &s.qd, values);
        let (_, g) = self.evaluator.eval(&s.q, &vec![0.0; dof], values);
        let slots = self.base.model.chain.slot_values(&s.q, &s.qd);
        let c = self
            .coriolis
            .iter()
            .map(|row| row.iter().map(|p| p.eval(&slots, values)).collect())
            .collect();
        let friction = if self.base.friction.is_empty() {
            None
        } else {
            Some(self.base.friction_torque(&s.qd))
        };
        let fr = |i: usize| friction.as_ref().map_or(0.0, |f| f[i]);
        let tau = (0..dof)
            .map(|i| h[i] + fr(i) + (0..dof).map(|k| m[i][k] * s.qdd[k]).sum::<f64>())
            .collect();
        let forward_dynamics = s.tau.as_ref().and_then(|t| {
            let rhs: Vec<f64> = (0..dof).map(|i| t[i] - h[i] - fr(i)).collect();
            solve_spd(&m, &rhs)
        });
        let columns = &self.regressor.columns;
        let nb = columns.names.len();
        let mut w = vec![0.0; dof * nb];
        self.regressor.eval_into(&s.q, &s.qd, &s.qdd, &mut w);
        Evaluated {
            w_columns: &columns.names,
            w_values: &columns.values,
            w: w.chunks(nb.max(1)).map(<[f64]>::to_vec).collect(),
            j: self.jacobian.at(&s.q, false),
            j_tool: self.jacobian.at(&s.q, true),
            m,
            h,
            friction,
            tau,
            g,
            c,
            forward_dynamics,
        }
    }
}

fn read_states(path: &Path) -> Result<Vec<State>, Error> {
    let text = read_text(path, "file", MAX_DATA_BYTES)?;
    serde_json::from_str(&text).map_err(|e| {
        let content = e.classify() == serde_json::error::Category::Data;
        Error::json(path, content, e)
    })
}

fn check_length(
    file: &Path,
    index: usize,
    field: &str,
    v: &[f64],
    dof: usize,
) -> Result<Vec<f64>, Error> {
    if v.len() != dof {
        return Err(Error::input(
            file,
            format!("states[{index}].{field}"),
            format!(
                "has {} values; the robot has {dof} joints, one value each",
                v.len()
            ),
        ));
    }
    Ok(v.to_vec())
}
