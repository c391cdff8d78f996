//! The `dynsimp` command line: one variant of [`Command`] per subcommand, each with its
//! arguments struct and its `run` in a file of its own.
//!
//! Every subcommand writes its result to the given output and returns an [`Error`]; `main`
//! prints `error: <message>` to standard error and exits with 1 (clap exits with 2 on a usage
//! error).

pub(crate) mod eval;
mod explain;
mod generate;
mod identify;
mod model;
mod report;
mod simplify;
mod simulate;
mod sweep;
mod target;
mod thresholds;
mod trajectory;

use std::io::Write;
use std::process::ExitCode;

use crate::Error;
use clap::{Parser, Subcommand};

/// Symbolic dynamic models of serial robots, simplified by interval analysis.
#[derive(Debug, Parser)]
#[command(name = "dynsimp", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print a robot's model in base parameters: the base parameters with values and
    /// relations, and the number of terms of every component.
    Model(model::Args),
    /// Evaluate M, H and tau = M qdd + H of the full symbolic model at given states.
    Eval(eval::Args),
    /// Simplify the model by interval analysis over a box (steps 1-3 of the paper): term
    /// counts before => after, negligible parameters, guaranteed error bounds.
    Simplify(simplify::Args),
    /// Table V: the negligible parameters and term totals for a grid of k_t, k_p.
    Sweep(sweep::Args),
    /// Every term of one component: norm, ratio to g, kept or not, parameter tests.
    Explain(explain::Args),
    /// Write the no_std module of each robot into a directory (the bytes build.rs
    /// produces): how generated/ is refreshed.
    Generate(generate::Args),
    /// Validate the simplified model along a trajectory (Section IV of the paper) and write
    /// report.md, report.json and SVG plots: RMS errors, largest errors next to the bounds,
    /// and the k_t, k_p trade-off with its Pareto front.
    Report(report::Args),
    /// Write a smooth periodic motion inside a box as CSV (t, q, qd, qdd), e.g. to feed
    /// `report --trajectory`; with --exciting, one optimised for identification.
    Trajectory(trajectory::Args),
    /// Identify the base and friction parameters from measured positions and torques
    /// (IDIM-WLS): values, %σ, condition number, residuals; optionally the robot file with
    /// the identified values.
    Identify(identify::Args),
    /// Simulate measurements (positions, torques with noise) of a robot with this file's
    /// parameters along a motion, as `identify --data` reads them.
    Simulate(simulate::Args),
}

impl Command {
    pub fn run(&self, out: &mut dyn Write) -> Result<(), Error> {
        match self {
            Command::Model(args) => model::run(args, out),
            Command::Eval(args) => eval::run(args, out),
            Command::Simplify(args) => simplify::run(args, out),
            Command::Sweep(args) => sweep::run(args, out),
            Command::Explain(args) => explain::run(args, out),
            Command::Generate(args) => generate::run(args, out),
            Command::Report(args) => report::run(args, out),
            Command::Trajectory(args) => trajectory::run(args, out),
            Command::Identify(args) => identify::run(args, out),
            Command::Simulate(args) => simulate::run(args, out),
        }
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = stdout_open() {
        let _ = writeln!(std::io::stderr(), "error: {e}");
        return ExitCode::FAILURE;
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let result = cli
        .command
        .run(&mut out)
        .and_then(|()| out.flush().map_err(Error::Output));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // the reader went away (`dynsimp model … | head`): nothing left to tell anyone
        Err(Error::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::FAILURE,
        Err(e) => {
            // a closed standard error is no reason to panic either
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// A closed standard output (`dynsimp model R >&-`) would lose the output with exit 0: the
/// Rust runtime reopens a closed descriptor 1 on `/dev/null` before `main`. It does so
/// read-write, while a shell's `> /dev/null` opens it write-only, which tells the two apart
/// (Linux, through `/proc`; elsewhere nothing is checked).
fn stdout_open() -> Result<(), Error> {
    let reopened = std::fs::read_link("/proc/self/fd/1")
        .is_ok_and(|target| target == std::path::Path::new("/dev/null"))
        && std::fs::read_to_string("/proc/self/fdinfo/1").is_ok_and(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("flags:"))
                .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
                .is_some_and(|flags| flags & 0o3 == 0o2) // O_ACCMODE == O_RDWR
        });
    if reopened {
        return Err(Error::Output(std::io::Error::other(
            "standard output is closed",
        )));
    }
    Ok(())
}

/// Prints a robot's plausibility warnings on standard error (a closed standard error is no
/// reason to fail).
pub fn print_warnings(file: &std::path::Path, notes: &[crate::robot::Note]) {
    for n in notes {
        if n.kind == crate::robot::NoteKind::Warning {
            let _ = writeln!(
                std::io::stderr(),
                "warning: {}: {}: {}",
                file.display(),
                n.field,
                n.text
            );
        }
    }
}

/// Writes `text` to `out`, as an [`Error::Output`] on failure.
pub fn emit(out: &mut dyn Write, text: &str) -> Result<(), Error> {
    out.write_all(text.as_bytes()).map_err(Error::Output)
}

/// Pretty JSON of `value` followed by a newline.
pub fn emit_json<T: serde::Serialize>(out: &mut dyn Write, value: &T) -> Result<(), Error> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|e| Error::Output(std::io::Error::other(e)))?;
    text.push('\n');
    emit(out, &text)
}
