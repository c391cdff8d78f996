//! `dynsimp generate ROBOT... --out-dir DIR`: the `no_std` module of each robot, the same
//! bytes as the `build.rs` API (`Builder`) produces with the same options.
//!
//! `cargo run --release -p dynsimp-codegen --bin dynsimp -- generate robots/*.toml --out-dir generated`
//! refreshes the checked-in copy `generated/`; add `--check` to only compare.

use std::io::Write;
use std::path::PathBuf;

use crate::emit::Form;
use crate::output::write_files;
use crate::parallel::map_in_order;
use crate::pipeline::{generate, Options, ThresholdNames};
use crate::Error;

use super::emit;
use super::thresholds::{BoxArgs, BudgetArgs, ThresholdArgs};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot TOML files, each with a DH table or an `[urdf]` table that names a URDF (a
    /// bare URDF has no acceleration limits and is refused); each gives
    /// `<out-dir>/<robot name>/`, one file per module (`mod.rs` the top level), and the
    /// kernel they share `<out-dir>/kernel.rs`.
    #[arg(required = true)]
    pub robots: Vec<PathBuf>,
    /// Where to write the modules.
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    #[command(flatten)]
    pub thresholds: ThresholdArgs,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// The form of the top-level functions: harmonic, recursive, or auto (per function, the
    /// fewest operations within the harmonic form's bounds).
    #[arg(long, default_value_t = Options::default().form)]
    pub form: Form,
    /// Also emit the full harmonic model (`mod full`) and `coriolis_matrix` (left out of a
    /// model with more than crate::pipeline::FULL_MODEL_TERM_LIMIT terms).
    #[arg(long)]
    pub full: bool,
    /// Do not emit the single-precision functions (`mod f32`).
    #[arg(long)]
    pub no_f32: bool,
    /// Write `a * b + c` instead of fused multiply-adds, and a kernel without intrinsics or
    /// `unsafe` (fused multiply-adds are used only where the build targets FMA and AVX2).
    #[arg(long)]
    pub no_fma: bool,
    /// Also emit `mod lanes`: the top level's recursive functions over this many states at
    /// once (4 fills an AVX2 register with f64), with slice drivers.
    #[arg(long, value_name = "L")]
    pub lanes: Option<usize>,
    /// Write nothing: fail unless every file in DIR already holds the bytes it would get.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    use super::target::{checked, robot_inputs, Shape};
    checked(&args.out_dir, "--out-dir", Shape::FilesIn, &[])?;
    // generate everything before writing anything: an error leaves DIR as it was
    let mut options = args.thresholds.options(&args.boxes);
    options.f32 = !args.no_f32;
    options.fma = !args.no_fma;
    options.form = args.form;
    options.full = args.full;
    options.lanes = args.lanes;
    options.budget = args.budget.error_budget();
    // side by side on the cores; the first error in the order given is the one reported
    let results = map_in_order(&args.robots, |robot| {
        generate(robot, &options, ThresholdNames::COMMAND_LINE)
    });
    let mut modules: Vec<(PathBuf, String, crate::emit::Files)> = Vec::new();
    for (robot, generated) in args.robots.iter().zip(results) {
        let generated = generated?;
        super::print_warnings(robot, &generated.notes);
        if let Some((other, _, _)) = modules.iter().find(|(_, n, _)| *n == generated.name) {
            return Err(Error::input(
                robot,
                "name",
                format!(
                    "the robot `{}` is also the robot of {}: both would be written to {}/",
                    generated.name,
                    other.display(),
                    generated.name
                ),
            ));
        }
        modules.push((robot.clone(), generated.name, generated.emitted.files));
    }
    // `<robot>/<module>.rs` for every robot, and the kernel(s) they share beside them
    let mut files: Vec<(String, String)> = Vec::new();
    for (_, name, f) in &modules {
        for (file, text) in &f.files {
            files.push((format!("{name}/{file}"), text.clone()));
        }
        if !files.iter().any(|(n, _)| *n == f.kernel.0) {
            files.push(f.kernel.clone());
        }
    }
    // every file of the run follows the rule of every output, links included: `generate`
    // writes its files in place, so a link among them is refused rather than followed
    let inputs: Vec<PathBuf> = args.robots.iter().flat_map(|r| robot_inputs(r)).collect();
    for (file, _) in &files {
        let path = args.out_dir.join(file);
        if checked(&path, "--out-dir", Shape::File, &inputs)? != path {
            return Err(Error::input(
                &path,
                "--out-dir",
                "a symbolic link: generate writes its files in place; remove the link",
            ));
        }
    }
    let mut stale = Vec::new();
    let mut report = String::new();
    for (file, text) in &files {
        let path = args.out_dir.join(file);
        if args.check {
            if std::fs::read(&path).ok().as_deref() == Some(text.as_bytes()) {
                report.push_str(&format!("{}: up to date\n", path.display()));
            } else {
                stale.push(path.display().to_string());
            }
        }
    }
    // files of a robot directory that this run would not write (a module no longer emitted)
    let leftovers: Vec<PathBuf> = modules
        .iter()
        .flat_map(|(_, name, f)| {
            let dir = args.out_dir.join(name);
            let keep: Vec<String> = f.files.iter().map(|(n, _)| n.clone()).collect();
            std::fs::read_dir(&dir)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(move |p| {
                    let n = p
                        .file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .to_string();
                    p.extension().is_some_and(|x| x == "rs") && !keep.contains(&n)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    if args.check {
        stale.extend(
            leftovers
                .iter()
                .map(|p| format!("{} (not generated)", p.display())),
        );
    } else {
        // every file of the run or none
        let bytes: Vec<(String, Vec<u8>)> = files
            .iter()
            .map(|(n, t)| (n.clone(), t.clone().into_bytes()))
            .collect();
        write_files(&args.out_dir, &bytes)?;
        for p in &leftovers {
            std::fs::remove_file(p).map_err(|e| crate::Error::write(p, e))?;
            report.push_str(&format!("removed {}\n", p.display()));
        }
        for (_, name, f) in &modules {
            let total: usize = f.files.iter().map(|(_, t)| t.len()).sum();
            report.push_str(&format!(
                "wrote {} ({} files, {} bytes)\n",
                args.out_dir.join(name).display(),
                f.files.len(),
                total
            ));
        }
    }
    if !stale.is_empty() {
        return Err(Error::input(
            &args.out_dir,
            "(contents)",
            format!(
                "{} not up to date; run the same command without --check",
                stale.join(", ")
            ),
        ));
    }
    emit(out, &report)
}
