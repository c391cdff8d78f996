//! `dynsimp explain ROBOT COMPONENT`: every term of one component, its norm, ratio to g,
//! verdict and parameter tests.

use std::io::Write;
use std::path::PathBuf;

use crate::report::explain::explain;
use crate::Error;

use super::thresholds::{run_simplification, BoxArgs, ThresholdArgs};
use super::{emit, emit_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML).
    pub robot: PathBuf,
    /// The component: M44 (M45 is M54) or H3.
    pub component: String,
    #[command(flatten)]
    pub thresholds: ThresholdArgs,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[arg(long)]
    pub json: bool,
}

/// `M45` names the stored `M54`; `m44` is `M44`.
fn canonical_name(name: &str, dof: usize) -> Option<String> {
    let upper = name.trim().to_uppercase().replace(',', "");
    let digits = upper.get(1..)?;
    match upper.chars().next()? {
        'H' => {
            let i: usize = digits.parse().ok()?;
            (1..=dof).contains(&i).then(|| format!("H{i}"))
        }
        'M' if dof < 10 && digits.len() == 2 => {
            let (i, j) = (
                digits[..1].parse::<usize>().ok()?,
                digits[1..].parse::<usize>().ok()?,
            );
            let ok = (1..=dof).contains(&i) && (1..=dof).contains(&j);
            ok.then(|| format!("M{}{}", i.max(j), i.min(j)))
        }
        _ => None,
    }
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let (_, base, s) = run_simplification(&args.robot, &args.thresholds, &args.boxes)?;
    let component = canonical_name(&args.component, s.dof)
        .and_then(|n| s.component(&n))
        .ok_or_else(|| {
            Error::input(
                &args.robot,
                "COMPONENT",
                format!(
                    "`{}` is not a component of this {}-joint robot (M11 … M{n}{n}, H1 … H{n})",
                    args.component,
                    s.dof,
                    n = s.dof
                ),
            )
        })?;
    let e = explain(&base, &s, component);
    if args.json {
        emit_json(out, &e)
    } else {
        emit(out, &e.text())
    }
}
