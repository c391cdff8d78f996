//! The host side of the firmware check: `host-check <f32|f64> <image output>`.
//!
//! 1. Evaluates the same report on the host (the same generated module, compiled for the
//!    host without FMA: `mul_add` is then `a·b + c` as on the Cortex-M) and compares it with
//!    the image's, value by value: every value must have the same bits (NaN: any NaN).
//! 2. Compares the image's values with the exact model (`exact`, in `f64`) at every state
//!    inside the box, within the module's bounds (`TORQUE_ERROR_BOUND` and so on, of the
//!    `f32` module for an `f32` report, which include its rounding).
//! 3. Checks `in_box`: true at every state built inside the box, false at every other.
//!
//! Prints a summary and exits with 1 on any mismatch, 2 on bad input.

use std::collections::HashMap;
use std::process::ExitCode;

use dynsimp_firmware::models::{kr500, panda};
use dynsimp_firmware::report::{report_f32, report_f64};
use dynsimp_firmware::states::{self, State};

#[path = "host_check/compare.rs"]
mod compare;
#[path = "host_check/exact.rs"]
mod exact;

use compare::{compare_reports, parse_values, Precision};
use exact::{check_robot, Bounds, Exact, Summary};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (precision, path) = match args.as_slice() {
        [_, p, path] if p == "f32" => (Precision::F32, path),
        [_, p, path] if p == "f64" => (Precision::F64, path),
        _ => {
            eprintln!("usage: host-check <f32|f64> <file with the image's output>");
            return ExitCode::from(2);
        }
    };
    let image = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: {path}: cannot read the image's output: {e}");
            return ExitCode::from(2);
        }
    };
    let mut host = String::new();
    let written = match precision {
        Precision::F32 => report_f32(&mut host),
        Precision::F64 => report_f64(&mut host),
    };
    if written.is_err() {
        eprintln!("error: the host's report could not be written");
        return ExitCode::from(2);
    }

    let bits = compare_reports(&image, &host, precision);
    println!(
        "{precision}: {} lines, {} values compared with the host build: {} bit-identical, \
         {} NaN on both sides, {} different",
        bits.lines, bits.values, bits.identical, bits.both_nan, bits.different.len()
    );
    for d in bits.different.iter().take(20) {
        println!("  differs: {d}");
    }
    let mut failed = !bits.structure.is_empty() || !bits.different.is_empty();
    for s in &bits.structure {
        println!("  report: {s}");
    }

    let values = parse_values(&image, precision);
    let mut summary = Summary::default();
    let widen = |s: &[State<f32, 6>]| s.iter().map(widen_state).collect::<Vec<_>>();
    let widen7 = |s: &[State<f32, 7>]| s.iter().map(widen_state).collect::<Vec<_>>();
    match precision {
        Precision::F32 => {
            check_robot(&values, &widen(&states::KR500_F32), &KR500, &KR500_F32_BOUNDS, &mut summary);
            check_robot(&values, &widen7(&states::PANDA_F32), &PANDA, &PANDA_F32_BOUNDS, &mut summary);
        }
        Precision::F64 => {
            check_robot(&values, &states::KR500, &KR500, &KR500_BOUNDS, &mut summary);
            check_robot(&values, &states::PANDA, &PANDA, &PANDA_BOUNDS, &mut summary);
        }
    }
    summary.print();
    failed |= !summary.failures.is_empty();
    if failed {
        println!("firmware check ({precision}): FAILED");
        ExitCode::from(1)
    } else {
        println!("firmware check ({precision}): passed");
        ExitCode::SUCCESS
    }
}

fn widen_state<const N: usize>(s: &State<f32, N>) -> State<f64, N> {
    State {
        q: s.q.map(f64::from),
        qd: s.qd.map(f64::from),
        qdd: s.qdd.map(f64::from),
        inside: s.inside,
    }
}

/// The reference of each robot: its exact model (`exact`, `f64`) and the top level's box.
macro_rules! exact_of {
    ($m:ident) => {
        Exact {
            robot: $m::ROBOT,
            torque: $m::exact::torque,
            mass_matrix: $m::exact::mass_matrix,
            h_vector: $m::exact::h_vector,
            gravity: $m::exact::gravity,
            forward_dynamics: $m::exact::forward_dynamics,
            jacobian: $m::jacobian,
            in_box: $m::in_box,
            forward_dynamics_bound: |q, qd, tau| $m::forward_dynamics_with_bound(q, qd, tau).map(|(_, b)| b),
        }
    };
}

/// The bounds of the module an image evaluates.
macro_rules! bounds_of {
    ($m:path, $single:expr) => {{
        use $m as m;
        Bounds {
            torque: m::TORQUE_ERROR_BOUND,
            mass_matrix: m::MASS_MATRIX_ERROR_BOUND,
            h_vector: m::H_VECTOR_ERROR_BOUND,
            gravity: m::GRAVITY_ERROR_BOUND,
            single: $single,
        }
    }};
}

const KR500: Exact<6> = exact_of!(kr500);
const PANDA: Exact<7> = exact_of!(panda);
const KR500_BOUNDS: Bounds<6> = bounds_of!(kr500, false);
const PANDA_BOUNDS: Bounds<7> = bounds_of!(panda, false);
const KR500_F32_BOUNDS: Bounds<6> = bounds_of!(kr500::f32, true);
const PANDA_F32_BOUNDS: Bounds<7> = bounds_of!(panda::f32, true);

/// The values of one report, by (robot, state, function); `None` for "none".
pub type Values = HashMap<(String, usize, String), Option<Vec<f64>>>;
