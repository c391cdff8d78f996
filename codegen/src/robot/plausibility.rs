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

/// How close (in the file's numbers) an angle of a `deg` file must be to a multiple of
/// π/2 to read as radians: 1.5708 and 3.1416 are, 1.5 and 90 are not.
const RADIAN_SLACK: f64 = 5e-4;

/// A warning when every non-zero DH angle of a `deg` file, as written, sits on a multiple
/// of π/2 in radians (`alpha = 1.5708`): radians in a deg file, the reverse of the twists
/// beyond a turn that a `rad` file is warned about. `written` holds each angle's field and
/// value as the file writes it.
pub(super) fn radians_in_degrees(written: &[(String, f64)]) -> Option<Note> {
    let turned: Vec<&(String, f64)> = written.iter().filter(|(_, x)| *x != 0.0).collect();
    let quarter = std::f64::consts::FRAC_PI_2;
    let on_quarter_turn = |x: f64| {
        let k = (x / quarter).round();
        k != 0.0 && (x - k * quarter).abs() <= RADIAN_SLACK
    };
    let (first, _) = turned.first()?;
    turned.iter().all(|(_, x)| on_quarter_turn(*x)).then(|| Note {
        kind: NoteKind::Warning,
        field: first.clone(),
        text: format!(
            "every angle ({} of them) is a multiple of pi/2 in radians ({}), in a file with              angle_unit = \"deg\" (radians in a deg file?)",
            turned.len(),
            turned
                .iter()
                .map(|(_, x)| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn angles(values: &[f64]) -> Vec<(String, f64)> {
        values
            .iter()
            .enumerate()
            .map(|(k, &x)| (format!("frames[{k}].alpha"), x))
            .collect()
    }

    // the angles are written as robot files round them, which is what is detected
    #[allow(clippy::approx_constant)]
    #[test]
    fn radians_in_a_deg_file_are_noticed() {
        let note = radians_in_degrees(&angles(&[0.0, 1.5708, -1.5708, 3.1416])).unwrap();
        assert_eq!(note.field, "frames[1].alpha");
        assert!(note.text.contains("3 of them") && note.text.contains("1.5708"));
        // degrees, a single non-quarter angle, or nothing turned: no warning
        for ok in [
            &[90.0, -90.0][..],
            &[1.5708, 1.5][..],
            &[0.0, 0.0][..],
            &[][..],
        ] {
            assert!(radians_in_degrees(&angles(ok)).is_none(), "{ok:?}");
        }
    }
}
