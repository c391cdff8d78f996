//! `dynsimp identify ROBOT --data FILE.csv [--reduced] [--json] [--out ROBOT_ID.toml]`:
//! the base and friction parameters from measured positions and torques, by IDIM-WLS
//! (`crate::identify`), and optionally the robot file with the identified values.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::emit::regressor::Regressor;
use crate::identify::robot_file::identified_robot_file;
use crate::identify::{identify, FilterOptions, Identification, Measurements};
use crate::robot::InputFile;
use crate::trajectory::format_f64;
use crate::{output, pipeline, Error};

use super::thresholds::{BoxArgs, ThresholdArgs};
use super::{emit, emit_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML): its geometry, and its values to compare with.
    pub robot: PathBuf,
    /// The measurements: CSV `t,q1..qn[,qd1..qdn],tau1..taun`, uniformly sampled.
    #[arg(long, value_name = "FILE.csv")]
    pub data: PathBuf,
    /// Identify the reduced set only: without the parameters the simplification finds
    /// negligible for the torque over the box (at --kt, --kp); they are written as 0.
    #[arg(long)]
    pub reduced: bool,
    #[command(flatten)]
    pub thresholds: ThresholdArgs,
    #[command(flatten)]
    pub boxes: BoxArgs,
    /// Cut-off of the zero-phase position filter (Hz); default 20 Hz, at most 0.4 × the
    /// sample rate.
    #[arg(long, value_name = "HZ")]
    pub cutoff: Option<f64>,
    /// Decimation factor (keep every D-th sample after filtering); default: the largest
    /// that keeps the decimated rate at 10 × the cut-off.
    #[arg(long, value_name = "D")]
    pub decimation: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the robot file with the identified values as its [base_parameters].
    #[arg(long, value_name = "ROBOT_ID.toml")]
    pub out: Option<PathBuf>,
}

/// One identified parameter, for the JSON output.
#[derive(serde::Serialize)]
struct Parameter<'a> {
    name: &'a str,
    value: f64,
    std_dev: f64,
    /// `null` where the value is zero.
    relative_std_percent: Option<f64>,
    /// The robot file's value.
    file_value: f64,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    robot: &'a str,
    data: String,
    reduced: bool,
    /// Parameters left out of the reduced set (written as 0).
    left_out: Vec<&'a str>,
    samples_used: usize,
    sample_period: f64,
    cutoff_hz: f64,
    decimation: usize,
    condition_number: f64,
    condition_number_scaled: f64,
    residual_rms: &'a [f64],
    joint_sigma: &'a [f64],
    parameters: Vec<Parameter<'a>>,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let target = match &args.out {
        Some(path) => {
            let mut inputs = super::target::robot_inputs(&args.robot);
            inputs.push(args.data.clone());
            Some(super::target::checked(
                path,
                "--out",
                super::target::Shape::File,
                &inputs,
            )?)
        }
        None => None,
    };
    // the simplification only says which parameters the reduced set leaves out
    let (robot, base, simplified) = if args.reduced {
        let options = args.thresholds.options(&args.boxes);
        let s = pipeline::simplify_file(
            &args.robot,
            &options,
            pipeline::ThresholdNames::COMMAND_LINE,
        )?;
        (s.robot, s.base, Some(s.simplified))
    } else {
        let (robot, base) = pipeline::load_base_model(&args.robot)?;
        (robot, base, None)
    };
    let (robot, base) = (&robot, &base);
    let regressor = Regressor::new(robot, base);
    let cols = &regressor.columns;
    let nb = cols.names.len();
    let keep: Vec<usize> = match &simplified {
        Some(s) => cols.reduced(s),
        None => (0..nb).collect(),
    };
    let names: Vec<String> = keep.iter().map(|&c| cols.names[c].clone()).collect();
    let dof = robot.dof();
    let m = Measurements::read_csv(&args.data, dof)?;
    let filter = FilterOptions {
        cutoff_hz: args.cutoff,
        decimation: args.decimation,
    };
    let kept = regressor.keeping(robot, &keep);
    let columns = |q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]| kept.eval_into(q, qd, qdd, w);
    let id = identify(&m, &args.data, &columns, &names, &filter)?;
    let left_out: Vec<&str> = (0..nb)
        .filter(|c| !keep.contains(c))
        .map(|c| cols.names[c].as_str())
        .collect();
    if let Some(path) = &target {
        write_robot_file(args, path, &cols.names, &keep, &id)?;
    }
    let file_value = |name: &str| -> f64 {
        cols.names
            .iter()
            .position(|n| n == name)
            .map_or(0.0, |c| cols.values[c])
    };
    if args.json {
        let parameters = (0..id.names.len())
            .map(|k| Parameter {
                name: &id.names[k],
                value: id.values[k],
                std_dev: id.std_dev[k],
                relative_std_percent: Some(id.relative_std_percent[k]).filter(|x| x.is_finite()),
                file_value: file_value(&id.names[k]),
            })
            .collect();
        return emit_json(
            out,
            &Report {
                robot: &robot.name,
                data: args.data.display().to_string(),
                reduced: args.reduced,
                left_out,
                samples_used: id.samples_used,
                sample_period: id.sample_period,
                cutoff_hz: id.cutoff_hz,
                decimation: id.decimation,
                condition_number: id.condition_number,
                condition_number_scaled: id.condition_number_scaled,
                residual_rms: &id.residual_rms,
                joint_sigma: &id.joint_sigma,
                parameters,
            },
        );
    }
    emit(
        out,
        &text_report(args, &robot.name, &id, &left_out, &file_value),
    )
}

fn text_report(
    args: &Args,
    robot: &str,
    id: &Identification,
    left_out: &[&str],
    file_value: &dyn Fn(&str) -> f64,
) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let set = if args.reduced { "reduced" } else { "all base" };
    let _ = writeln!(
        t,
        "robot: {robot}; data: {} ({set} parameters, IDIM-WLS)",
        args.data.display()
    );
    let _ = writeln!(
        t,
        "samples: {} used after filtering and decimation (period {} s, position cut-off {} Hz, decimation {})",
        id.samples_used,
        format_f64(id.sample_period),
        format_f64(id.cutoff_hz),
        id.decimation
    );
    let _ = writeln!(
        t,
        "condition number of the weighted regressor: {:.4e} (columns scaled to unit norm: {:.4e})",
        id.condition_number, id.condition_number_scaled
    );
    if !left_out.is_empty() {
        let _ = writeln!(
            t,
            "left out (negligible for the torque over the box; written as 0): {}",
            left_out.join(", ")
        );
    }
    let _ = writeln!(
        t,
        "\n{:<8} {:>16} {:>14} {:>9} {:>16}",
        "name", "value", "std dev", "%σ", "file value"
    );
    for k in 0..id.names.len() {
        let pct = id.relative_std_percent[k];
        let pct = if !pct.is_finite() {
            "inf".to_string()
        } else if pct >= 0.01 {
            format!("{pct:.3}")
        } else {
            format!("{pct:.1e}")
        };
        let _ = writeln!(
            t,
            "{:<8} {:>16.9e} {:>14.4e} {:>9} {:>16.9e}",
            id.names[k],
            id.values[k],
            id.std_dev[k],
            pct,
            file_value(&id.names[k])
        );
    }
    let _ = writeln!(t, "\n{:<6} {:>14} {:>14}", "joint", "residual RMS", "σ_j");
    for (j, (r, s)) in id.residual_rms.iter().zip(&id.joint_sigma).enumerate() {
        let _ = writeln!(t, "{:<6} {:>14.4e} {:>14.4e}", j + 1, r, s);
    }
    t
}

/// The identified robot file at `path`: every regressor column by name, the identified
/// values where identified, 0 for the columns left out.
fn write_robot_file(
    args: &Args,
    path: &Path,
    all_names: &[String],
    keep: &[usize],
    id: &Identification,
) -> Result<(), Error> {
    let text = std::fs::read_to_string(&args.robot).map_err(|source| Error::Io {
        path: args.robot.clone(),
        action: "read",
        source,
    })?;
    let data = std::fs::read(&args.data).map_err(|source| Error::Io {
        path: args.data.clone(),
        action: "read",
        source,
    })?;
    let mut values = vec![0.0; all_names.len()];
    for (k, &c) in keep.iter().enumerate() {
        values[c] = id.values[k];
    }
    let input = InputFile::of(&args.data, &String::from_utf8_lossy(&data));
    let header = format!(
        "Identified by dynsimp identify from {} (sha256 {}), {} parameters{}:\n\
         {} samples used, cut-off {} Hz, decimation {}, condition number {:.4e}.\n\
         Geometry, boxes and units: {}.",
        args.data.display(),
        input.sha256,
        if args.reduced { "reduced" } else { "all base" },
        if args.reduced {
            " (those left out written as 0)"
        } else {
            ""
        },
        id.samples_used,
        format_f64(id.cutoff_hz),
        id.decimation,
        id.condition_number,
        args.robot.display()
    );
    let written = identified_robot_file(&text, &args.robot, path, all_names, &values, &header)?;
    output::write_file(path, written.as_bytes())?;
    let _ = writeln!(std::io::stderr(), "wrote {}", path.display());
    Ok(())
}
