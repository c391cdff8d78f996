//! `dynsimp sweep ROBOT --kt 0.01,0.03,0.05 --kp 0.01,0.03,0.05`: Table V (negligible
//! parameters of M and H for each pair) and the term totals.

use std::io::Write;
use std::path::PathBuf;

use crate::pipeline::load_base_model;
use crate::report::summary::summary;
use crate::simplify::{simplify, Thresholds};
use crate::Error;
use serde::Serialize;

use super::thresholds::{check_fraction_option, chosen_box, BoxArgs};
use super::{emit, emit_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML).
    pub robot: PathBuf,
    /// Values of k_t, comma-separated fractions.
    #[arg(long, value_delimiter = ',', default_values_t = [0.01, 0.05])]
    pub kt: Vec<f64>,
    /// Values of k_p, comma-separated fractions.
    #[arg(long, value_delimiter = ',', default_values_t = [0.03, 0.05])]
    pub kp: Vec<f64>,
    #[command(flatten)]
    pub boxes: BoxArgs,
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    kt: f64,
    kp: f64,
    negligible_m: Vec<String>,
    negligible_h: Vec<String>,
    terms_m: [usize; 2],
    terms_h: [usize; 2],
    max_tau_bound: f64,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    for &k in &args.kt {
        check_fraction_option("--kt", k)?;
    }
    for &k in &args.kp {
        check_fraction_option("--kp", k)?;
    }
    let (robot, base) = load_base_model(&args.robot)?;
    let (name, state_box) = chosen_box(&robot, args.boxes.box_name.as_deref())?;
    let mut rows = Vec::new();
    for &kt in &args.kt {
        for &kp in &args.kp {
            let s = simplify(
                &base,
                state_box,
                &name,
                Thresholds {
                    kt,
                    kp,
                    g: args.boxes.g,
                    split: args.boxes.split,
                },
            );
            crate::pipeline::check_magnitudes(&robot, &base, &s)?;
            let r = summary(&robot.name, &base, &s);
            rows.push(Row {
                kt,
                kp,
                negligible_m: r.negligible_parameters.m,
                negligible_h: r.negligible_parameters.h,
                terms_m: [r.terms.totals.m.before, r.terms.totals.m.after],
                terms_h: [r.terms.totals.h.before, r.terms.totals.h.after],
                max_tau_bound: r.error_bounds.tau.iter().copied().fold(0.0, f64::max),
            });
        }
    }
    if args.json {
        return emit_json(out, &rows);
    }
    let mut text = format!(
        "{}: negligible inertial parameters (Table V), box {name}, g = {}\n\n",
        robot.name, args.boxes.g
    );
    text.push_str(&format!(
        "{:>6} {:>6}  {:>12}  {:>12}  {:>12}  M | H\n",
        "k_t %", "k_p %", "terms M", "terms H", "max |dtau|"
    ));
    for r in &rows {
        text.push_str(&format!(
            "{:>6} {:>6}  {:>12}  {:>12}  {:>12.4e}  {} | {}\n",
            r.kt * 100.0,
            r.kp * 100.0,
            format!("{}->{}", r.terms_m[0], r.terms_m[1]),
            format!("{}->{}", r.terms_h[0], r.terms_h[1]),
            r.max_tau_bound,
            r.negligible_m.join(", "),
            r.negligible_h.join(", ")
        ));
    }
    emit(out, &text)
}
