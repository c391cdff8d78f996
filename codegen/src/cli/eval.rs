//! `dynsimp eval ROBOT --states FILE.json`: M, H and τ of the full symbolic model (in base
//! parameters) at given states, the interface other tools cross-check the model through.

use std::io::Write;
use std::path::{Path, PathBuf};

use dynsimp_codegen::model::Evaluator;
use dynsimp_codegen::pipeline::load_base_model;
use dynsimp_codegen::Error;

use dynsimp_codegen::robot::{read_text, MAX_DATA_BYTES};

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
}

/// The model at one state.
#[derive(Debug, serde::Serialize)]
struct Evaluated {
    #[serde(rename = "M")]
    m: Vec<Vec<f64>>,
    #[serde(rename = "H")]
    h: Vec<f64>,
    /// Joint friction `F_fr(q̇)`, for a robot with friction.
    #[serde(skip_serializing_if = "Option::is_none")]
    friction: Option<Vec<f64>>,
    /// `M q̈ + H + F_fr`.
    tau: Vec<f64>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    // read the states first: a typo in their file should not wait for the derivation
    let states = read_states(&args.states)?;
    let (robot, base) = load_base_model(&args.robot)?;
    super::print_warnings(&args.robot, &robot.notes);
    let dof = base.model.dof();
    let evaluator = base.model.evaluator();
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
        let mut e = evaluate(&evaluator, &base.values, &q, &qd, &qdd);
        if !base.friction.is_empty() {
            let f = base.friction_torque(&qd);
            e.tau.iter_mut().zip(&f).for_each(|(t, x)| *t += x);
            e.friction = Some(f);
        }
        let finite = e.m.iter().flatten().chain(&e.h).chain(&e.tau);
        if !finite.into_iter().all(|x| x.is_finite()) {
            return Err(Error::input(
                &args.states,
                format!("states[{k}]"),
                "the model overflows at this state (a value is not finite)",
            ));
        }
        inputs.push([q, qd, qdd]);
    }
    let results = inputs
        .iter()
        .map(|[q, qd, qdd]| evaluate(&evaluator, &base.values, q, qd, qdd));
    let mut writer = std::io::BufWriter::new(out);
    let mut json = serde_json::Serializer::pretty(&mut writer);
    serde::Serializer::collect_seq(&mut json, results)
        .map_err(|e| Error::Output(std::io::Error::other(e)))?;
    writer.write_all(b"\n").map_err(Error::Output)?;
    writer.flush().map_err(Error::Output)
}

fn read_states(path: &Path) -> Result<Vec<State>, Error> {
    let text = read_text(path, "file", MAX_DATA_BYTES)?;
    serde_json::from_str(&text).map_err(|e| Error::json(path, e))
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

fn evaluate(
    evaluator: &Evaluator,
    values: &[f64],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Evaluated {
    let (m, h) = evaluator.eval(q, qd, values);
    let tau = m
        .iter()
        .zip(&h)
        .map(|(row, hi)| hi + row.iter().zip(qdd).map(|(a, b)| a * b).sum::<f64>())
        .collect();
    Evaluated {
        m,
        h,
        friction: None,
        tau,
    }
}
