//! `dynsimp report ROBOT [--kt K --kp K --box NAME --trajectory FILE.csv] --out DIR`: the
//! validation report (Section IV of the paper) as `DIR/report.md` with its SVG plots and the
//! same numbers in `DIR/report.json`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::emit::{emit_with_budget as emit_module, Context, EmitOptions};
use crate::report::budget_sweep::{budget_sweep, BudgetSweep, DEFAULT_BUDGETS};
use crate::report::eq1::validate_eq1;
use crate::report::forms::{top_level_evaluation, validate_forms};
use crate::report::markdown::{paper_figures, PlotLink, Report, TrajectoryInfo};
use crate::report::plots::{budget_tradeoff_svg, components_svg, pct, tradeoff_svg, Layout};
use crate::report::summary::summary;
use crate::robot::{JointKind, Robot, StateBox};
use crate::trajectory::{describe, synthesize, validation_box, Synthesis, Trajectory};
use crate::validate::{
    evaluate_with, sweep, Evaluation, FullValues, Sweep, SweepInput, SweepOptions, Validation,
};
use crate::Error;

use super::emit;
use crate::output::replace_dir;

use super::simplify::check_budget;
use super::thresholds::{
    check_fraction_option, run_simplification, BoxArgs, BudgetArgs, ThresholdArgs,
};
use super::trajectory::SynthesisArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML).
    pub robot: PathBuf,
    #[command(flatten)]
    pub thresholds: ThresholdArgs,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Validate along this trajectory (CSV: t,q1..qn,qd1..qdn,qdd1..qddn, radians) instead
    /// of the synthesized motion (inside the robot's `fsw_test` box and the simplification
    /// box, if it has that box; inside the simplification box otherwise).
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    #[command(flatten)]
    pub synthesis: SynthesisArgs,
    /// The directory to write report.md, report.json and the SVG plots into.
    #[arg(long, value_name = "DIR", default_value = "report")]
    pub out: PathBuf,
    /// Values of k_t of the trade-off sweep, comma-separated fractions.
    #[arg(long, value_delimiter = ',', default_values_t = [0.01, 0.02, 0.03, 0.05, 0.08])]
    pub sweep_kt: Vec<f64>,
    /// Values of k_p of the trade-off sweep, comma-separated fractions.
    #[arg(long, value_delimiter = ',', default_values_t = [0.01, 0.03, 0.05])]
    pub sweep_kp: Vec<f64>,
    /// Error budgets of the top level's trade-off, comma-separated (`torque` emitted and
    /// validated at each).
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_BUDGETS.map(String::from))]
    pub budget_sweep: Vec<String>,
    /// Leave out both trade-off sweeps (k_t, k_p and the budgets).
    #[arg(long)]
    pub no_sweep: bool,
    /// Measure the sweep's cost in terms instead of emitted operations (faster).
    #[arg(long)]
    pub terms_only: bool,
}

/// Progress on standard error; a closed standard error is no reason to fail.
fn progress(start: Instant, text: &str) {
    let _ = writeln!(
        std::io::stderr(),
        "[{:>5.1} s] {text}",
        start.elapsed().as_secs_f64()
    );
}

fn command_line(args: &Args) -> String {
    let mut c = format!(
        "dynsimp report {} --kt {} --kp {}",
        args.robot.display(),
        args.thresholds.kt,
        args.thresholds.kp
    );
    if let Some(b) = &args.boxes.box_name {
        c.push_str(&format!(" --box {b}"));
    }
    if args.boxes.g != Default::default() {
        c.push_str(&format!(" --g {}", args.boxes.g));
    }
    if args.boxes.split != Default::default() {
        c.push_str(&format!(" --split {}", args.boxes.split));
    }
    if let Some(t) = &args.trajectory {
        c.push_str(&format!(" --trajectory {}", t.display()));
    }
    for (flag, b) in [
        ("budget", &args.budget.budget),
        ("budget-m", &args.budget.budget_m),
        ("budget-h", &args.budget.budget_h),
    ] {
        if let Some(b) = b {
            c.push_str(&format!(" --{flag} {}", b.arg()));
        }
    }
    c.push_str(&format!(" --out {}", args.out.display()));
    c
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let start = Instant::now();
    let mut inputs = super::target::robot_inputs(&args.robot);
    inputs.extend(args.trajectory.clone());
    let out_dir =
        super::target::checked(&args.out, "--out", super::target::Shape::Folder, &inputs)?;
    check_report_dir(&out_dir)?;
    for &k in args.sweep_kt.iter().chain(&args.sweep_kp) {
        check_fraction_option("--sweep-kt/--sweep-kp", k)?;
    }
    let spec = args.synthesis.spec(&args.robot)?;
    progress(
        start,
        &format!("deriving and simplifying {}", args.robot.display()),
    );
    let (robot, base, s) = run_simplification(&args.robot, &args.thresholds, &args.boxes)?;
    // the box travels with the simplification
    let (box_name, state_box) = (s.box_name.clone(), &s.state_box);

    let (traj, info) = motion(args, &robot, state_box, &box_name, &spec, start)?;

    progress(
        start,
        &format!(
            "evaluating the full model ({} components) at {} samples",
            s.m.len() + s.h.len(),
            traj.len()
        ),
    );
    let full = FullValues::new(&base, &s, &traj);
    let evaluation = evaluate_with(&full, &base, &s, &traj);
    let validation = Validation::new(&evaluation, &s, state_box, &traj);
    progress(start, "emitting the module and validating every form");
    // `mod full`, `coriolis_matrix` and `mod f32` change nothing of the forms validated here
    let options = EmitOptions {
        full: false,
        coriolis: false,
        f32: false,
        ..EmitOptions::default()
    };
    let budget = args.budget.error_budget();
    if let Some(b) = &budget {
        check_budget(&robot, b)?;
    }
    let emitted = emit_module(&Context::new(&robot, &base, &s), options, budget.as_ref());
    let top = top_level_evaluation(&emitted, &evaluation, &traj);
    let forms = validate_forms(&emitted, &top, &evaluation, &validation, state_box, &traj);
    let eq1 = validate_eq1(&robot, &base, &s, &emitted, &top, &traj);

    let budgets = if args.no_sweep || args.budget_sweep.is_empty() {
        None
    } else {
        progress(
            start,
            &format!(
                "emitting torque at {} error budgets",
                args.budget_sweep.len()
            ),
        );
        Some(budget_sweep(
            &robot,
            &base,
            &s,
            &evaluation,
            &traj,
            &args.budget_sweep,
            "--budget-sweep",
        )?)
    };

    let sweep_result = if args.no_sweep {
        None
    } else {
        let options = SweepOptions {
            kt: args.sweep_kt.clone(),
            kp: args.sweep_kp.clone(),
            g: args.boxes.g,
            split: args.boxes.split,
            ops: !args.terms_only,
        };
        let total = options.kt.len() * options.kp.len();
        progress(start, &format!("sweeping {total} pairs of k_t, k_p"));
        let tick = |done: usize, total: usize| {
            progress(start, &format!("  sweep {done}/{total}"));
        };
        let input = SweepInput {
            robot: &robot,
            base: &base,
            state_box,
            box_name: &box_name,
            traj: &traj,
            full: &full,
        };
        Some(sweep(&input, &options, &tick))
    };

    progress(start, "plotting");
    let (mut files, plots) = plot_files(
        &robot,
        &traj,
        [&top, &evaluation],
        budgets.as_ref(),
        sweep_result.as_ref(),
        (args.thresholds.kt, args.thresholds.kp),
    )?;

    let report = Report {
        robot: robot.name.clone(),
        split: args.boxes.split.to_string(),
        command: Some(command_line(args)),
        summary: summary(&robot.name, &base, &s),
        trajectory: info,
        validation,
        sweep: sweep_result,
        plots,
        paper: paper_figures(&robot.name, robot.dof()),
        forms,
        eq1: Some(eq1),
        budget_sweep: budgets,
    };
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::Output(std::io::Error::other(e)))?;
    files.push(("report.json".to_string(), json + "\n"));
    files.push(("report.md".to_string(), report.markdown()));

    progress(start, &format!("writing {}", args.out.display()));
    // the whole directory or nothing: a reader never finds a report without its plots, or
    // the plots of another run
    let files: Vec<(String, Vec<u8>)> = files
        .into_iter()
        .map(|(n, t)| (n, t.into_bytes()))
        .collect();
    check_report_dir(&out_dir)?;
    replace_dir(&out_dir, &files)?;
    progress(start, "done");

    let text = summary_text(args, &report, &box_name, &files);
    emit(out, &text)
}

/// The motion the report validates along: the `--trajectory` file, or one synthesized inside
/// the validation box; with its description for the report.
fn motion(
    args: &Args,
    robot: &Robot,
    state_box: &StateBox,
    box_name: &str,
    spec: &Synthesis,
    start: Instant,
) -> Result<(Trajectory, TrajectoryInfo), Error> {
    Ok(match &args.trajectory {
        Some(path) => {
            progress(start, &format!("reading {}", path.display()));
            let traj = Trajectory::read_csv(path, Some(robot.dof()))?;
            let info = TrajectoryInfo {
                description: format!("read from `{}`", path.display()),
                file: Some(path.display().to_string()),
                box_label: None,
                samples: traj.len(),
                duration: traj.duration(),
                sample_period: mean_period(&traj),
            };
            (traj, info)
        }
        None => {
            let (label, b) = validation_box(robot, state_box, box_name);
            progress(start, &format!("synthesizing a motion inside {label}"));
            let traj = synthesize(&b, spec, &robot.source, &label)?;
            let info = TrajectoryInfo {
                description: describe(spec, &label, traj.len()),
                file: None,
                box_label: Some(label),
                samples: traj.len(),
                duration: traj.duration(),
                sample_period: mean_period(&traj),
            };
            (traj, info)
        }
    })
}

/// A file of the report: its name and its text.
type NamedText = (String, String);

/// The SVG plots: `M`, `H` and `Γ` along the motion for the top-level functions (`top`) and
/// the harmonic form, and the trade-offs that were computed (`chosen`: the `(k_t, k_p)` of
/// the report, marked on the sweep's); as `(file name, text)` and the report's links.
fn plot_files(
    robot: &Robot,
    traj: &Trajectory,
    [top, harmonic]: [&Evaluation; 2],
    budgets: Option<&BudgetSweep>,
    sweep: Option<&Sweep>,
    chosen: (f64, f64),
) -> Result<(Vec<NamedText>, Vec<PlotLink>), Error> {
    let revolute = robot.joints().all(|f| f.kind == JointKind::Revolute);
    let (mu, hu) = if revolute {
        ("kg·m²", "N·m")
    } else {
        ("SI units", "SI units")
    };
    let mut files: Vec<NamedText> = Vec::new();
    let mut plots = Vec::new();
    let n = robot.dof();
    // the top-level functions first (what a controller runs), then the paper's harmonic form
    let figures = [
        ("top_", "top-level functions", top),
        ("", "harmonic form", harmonic),
    ]
    .into_iter()
    .flat_map(|(prefix, form, e)| {
        [
            ("m", "Inertia matrix M(q)", &e.m, Layout::Triangle(n), mu),
            (
                "h",
                "Centrifugal, Coriolis and gravity torques H(q, q̇)",
                &e.h,
                Layout::Grid(3),
                hu,
            ),
            ("tau", "Joint torques Γ", &e.tau, Layout::Grid(3), hu),
        ]
        .map(|(file, title, series, layout, unit)| {
            (
                format!("{prefix}{file}.svg"),
                format!("{title}, {form}"),
                series,
                layout,
                unit,
            )
        })
    });
    for (file, title, series, layout, unit) in figures {
        let full_title = format!("{title} along the trajectory, {}", robot.name);
        files.push((
            file.clone(),
            components_svg(&full_title, &traj.t, series, layout, unit)?,
        ));
        plots.push(PlotLink { title, file });
    }
    if let Some(b) = budgets {
        files.push(("budget_tradeoff.svg".to_string(), budget_tradeoff_svg(b)?));
        plots.push(PlotLink {
            title: "Top level: operations of torque against global e_RMS(Γ), per error budget"
                .to_string(),
            file: "budget_tradeoff.svg".to_string(),
        });
    }
    if let Some(sw) = sweep {
        files.push(("tradeoff.svg".to_string(), tradeoff_svg(sw, Some(chosen))?));
        plots.push(PlotLink {
            title: "Trade-off: cost against global e_RMS(Γ)".to_string(),
            file: "tradeoff.svg".to_string(),
        });
    }
    Ok((files, plots))
}

/// What `report` prints: the thresholds and box, the motion, the global errors of the top
/// level and of the harmonic form, and the files written.
fn summary_text(
    args: &Args,
    report: &Report,
    box_name: &str,
    files: &[(String, Vec<u8>)],
) -> String {
    let v = &report.validation;
    let mut text = format!(
        "{}: k_t = {} %, k_p = {} %, box {}; trajectory: {}\n",
        report.robot,
        pct(args.thresholds.kt),
        pct(args.thresholds.kp),
        box_name,
        report.trajectory.description
    );
    if let Some(top) = report.forms.first() {
        let g = &top.validation.global;
        text.push_str(&format!(
            "top level ({} / {} / {} form): global e_RMS M {:.2} %, H {:.2} %, tau {:.2} %\n",
            top.forms[0], top.forms[1], top.forms[2], g.m, g.h, g.tau
        ));
    }
    text.push_str(&format!(
        "harmonic form: global e_RMS: M {:.2} %, H {:.2} %, tau {:.2} %\n",
        v.global.m, v.global.h, v.global.tau
    ));
    text.push_str(&format!(
        "wrote {}\n",
        files
            .iter()
            .map(|(name, _)| display(&args.out.join(name)))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    text
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

fn mean_period(traj: &Trajectory) -> f64 {
    if traj.len() > 1 {
        traj.duration() / (traj.len() - 1) as f64
    } else {
        0.0
    }
}

/// `report --out DIR` replaces DIR as a whole: refuse a directory that holds anything but a
/// report (report.md, report.json, SVG plots), so that `--out .` cannot remove other work.
fn check_report_dir(dir: &Path) -> Result<(), Error> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(()); // absent (or unreadable: the swap reports that)
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let report_file = name == "report.md" || name == "report.json" || name.ends_with(".svg");
        if !report_file {
            return Err(Error::input(
                dir,
                "--out",
                format!(
                    "the directory holds `{name}`, which is not part of a report; the report \
                     replaces the whole directory, so give an empty or a report directory"
                ),
            ));
        }
    }
    Ok(())
}
