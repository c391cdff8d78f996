//! `dynsimp generate ROBOT... --out-dir DIR`: the `no_std` module of each robot, the same
//! bytes as the `build.rs` API (`Builder`) produces with the same options.
//!
//! `cargo run --release -p dynsimp-codegen --bin dynsimp -- generate robots/*.toml --out-dir generated`
//! refreshes the checked-in copy `generated/`; add `--check` to only compare.

use std::io::Write;
use std::path::PathBuf;

use dynsimp_codegen::output::write_files;
use dynsimp_codegen::{Builder, Error};

use super::emit;
use super::thresholds::{check_fraction, BoxArgs, BudgetArgs};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot descriptions (TOML); each gives `<out-dir>/<robot name>.rs`.
    #[arg(required = true)]
    pub robots: Vec<PathBuf>,
    /// Where to write the modules.
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Step 2 threshold k_t (Eq. 16), a fraction: 0.03 is 3 %.
    #[arg(long, default_value_t = 0.03)]
    pub kt: f64,
    /// Step 3 threshold k_p (Eq. 17), a fraction.
    #[arg(long, default_value_t = 0.01)]
    pub kp: f64,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Do not emit the full harmonic model (`mod full`; by default it is emitted unless it
    /// has more than dynsimp_codegen::builder::FULL_MODEL_TERM_LIMIT terms).
    #[arg(long)]
    pub no_full: bool,
    /// Do not emit the single-precision functions (`mod f32`).
    #[arg(long)]
    pub no_f32: bool,
    /// Write `a * b + c` instead of fused multiply-adds, and a kernel without intrinsics or
    /// `unsafe` (fused multiply-adds are used only where the build targets FMA and AVX2).
    #[arg(long)]
    pub no_fma: bool,
    /// Write nothing: fail unless every file in DIR already holds the bytes it would get.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    // generate everything before writing anything: an error leaves DIR as it was
    let mut modules: Vec<(PathBuf, String, String)> = Vec::new();
    for robot in &args.robots {
        let kt = check_fraction(robot, "--kt", args.kt)?;
        let kp = check_fraction(robot, "--kp", args.kp)?;
        let mut builder = Builder::new(robot)
            .kt(kt)
            .kp(kp)
            .g(args.boxes.g)
            .split(args.boxes.split)
            .single_precision(!args.no_f32)
            .fma(!args.no_fma)
            .cargo_metadata(false);
        // without --no-full the builder's own rule decides (as in build.rs)
        if args.no_full {
            builder = builder.full_model(false);
        }
        if let Some(name) = &args.boxes.box_name {
            builder = builder.state_box(name);
        }
        if let Some(b) = args.budget.error_budget() {
            builder = builder.error_budget(b);
        }
        let generated = builder.generate_code()?;
        super::print_warnings(robot, &generated.notes);
        if let Some((other, _, _)) = modules.iter().find(|(_, n, _)| *n == generated.name) {
            return Err(Error::input(
                robot,
                "name",
                format!(
                    "the robot `{}` is also the robot of {}: both would be written to {}.rs",
                    generated.name,
                    other.display(),
                    generated.name
                ),
            ));
        }
        modules.push((robot.clone(), generated.name, generated.emitted.code));
    }
    let mut stale = Vec::new();
    let mut report = String::new();
    for (_, name, code) in &modules {
        let path = args.out_dir.join(format!("{name}.rs"));
        if args.check {
            if std::fs::read(&path).ok().as_deref() == Some(code.as_bytes()) {
                report.push_str(&format!("{}: up to date\n", path.display()));
            } else {
                stale.push(path.display().to_string());
            }
        } else {
            report.push_str(&format!(
                "wrote {} ({} bytes)\n",
                path.display(),
                code.len()
            ));
        }
    }
    if !args.check {
        // every module of the run or none
        let files: Vec<(String, Vec<u8>)> = modules
            .iter()
            .map(|(_, name, code)| (format!("{name}.rs"), code.clone().into_bytes()))
            .collect();
        write_files(&args.out_dir, &files)?;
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
