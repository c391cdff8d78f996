//! Warnings, not errors, for values that are valid but likely a unit mistake: degrees in a
//! `rad` file (twists or joint ranges beyond a turn), millimetres in an `m` file (lengths of
//! tens of metres), gravity far from 9.81 m/s² (`-981`). They become [`Note`]s: printed on
//! standard error, listed by `model`, and written into the generated module's header.

use std::f64::consts::TAU;

use super::types::{Elementary, JointKind, Note, NoteKind, Robot};

/// Angles beyond a turn by more than this (rad) are likely degrees; a file's `±6.28318530718`
/// (a turn, rounded up) is not.
const TURN_SLACK: f64 = 1e-3;
/// Lengths beyond this (m) are likely millimetres.
const LONGEST_PLAUSIBLE_LENGTH: f64 = 20.0;
/// Gravity magnitudes (m/s²) outside this range (other than 0) are likely a unit mistake.
const PLAUSIBLE_GRAVITY: (f64, f64) = (9.0, 10.5);

/// The plausibility warnings of a loaded robot.
pub(super) fn warnings(robot: &Robot) -> Vec<Note> {
    let mut out = Vec::new();
    let mut warn = |field: String, text: String| {
        out.push(Note {
            kind: NoteKind::Warning,
            field,
            text,
        })
    };
    let g = robot.gravity;
    let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    if norm != 0.0 && !(PLAUSIBLE_GRAVITY.0..=PLAUSIBLE_GRAVITY.1).contains(&norm) {
        warn(
            "gravity".into(),
            format!("|g| = {norm} m/s^2, far from 9.81 (a unit mistake?)"),
        );
    }
    for (j, f) in robot.frames.iter().enumerate() {
        // the file's name of the frame: its DH row, or the URDF joint it came from
        let field = match f.dh {
            Some(_) => format!("frames[{j}]"),
            None => format!("joint[{}]", f.name),
        };
        for e in &f.placement {
            match e {
                Elementary::RotX(c) | Elementary::RotY(c) | Elementary::RotZ(c)
                    if c.value.abs() > TAU + TURN_SLACK =>
                {
                    warn(
                        field.clone(),
                        format!(
                            "a fixed rotation of {} rad, more than a turn (degrees in a rad file?)",
                            c.value
                        ),
                    )
                }
                Elementary::TransX(c) | Elementary::TransY(c) | Elementary::TransZ(c)
                    if c.value.abs() > LONGEST_PLAUSIBLE_LENGTH =>
                {
                    warn(
                        field.clone(),
                        format!(
                            "a length of {} m, more than {LONGEST_PLAUSIBLE_LENGTH} m \
                             (millimetres in an m file?)",
                            c.value
                        ),
                    )
                }
                _ => {}
            }
        }
    }
    let boxes = std::iter::once(("workspace".to_string(), &robot.workspace))
        .chain(robot.boxes.iter().map(|(n, b)| (format!("boxes.{n}"), b)));
    for (name, b) in boxes {
        for (i, (f, r)) in robot.joints().zip(&b.position).enumerate() {
            if f.kind == JointKind::Revolute
                && (r.lo < -TAU - TURN_SLACK || r.hi > TAU + TURN_SLACK)
            {
                warn(
                    format!("{name}.position[{i}]"),
                    format!(
                        "[{}, {}] rad reaches beyond a turn (degrees in a rad file?)",
                        r.lo, r.hi
                    ),
                );
            }
        }
    }
    out
}
