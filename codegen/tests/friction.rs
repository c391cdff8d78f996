//! Joint friction (Eq. (1)'s `F_fr = FV q̇ + FS sign(q̇) + OFF`): read from the robot file
//! (`[friction]`, `[base_parameters]`, a URDF's `<dynamics>`), carried as base parameters,
//! simplified with guaranteed bounds, and its errors named.

mod common;
use common::scratch;

use std::path::{Path, PathBuf};

use dynsimp_codegen::interval::Interval;
use dynsimp_codegen::params::sign;
use dynsimp_codegen::pipeline::derive_base_model;
use dynsimp_codegen::robot::{load, parse_str, JointFriction, Robot};
use dynsimp_codegen::simplify::friction::{sign_range, simplified_torque};
use dynsimp_codegen::simplify::{simplify, Thresholds};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn robot_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name)
}

fn puma_text() -> String {
    std::fs::read_to_string(robot_file("puma560.toml")).expect("puma560.toml reads")
}

/// The PUMA's file with its `[friction]` table replaced by `table`.
fn puma_with_friction(table: &str) -> String {
    let text = puma_text();
    let start = text
        .find("[friction]")
        .expect("the PUMA file has [friction]");
    let end = start + text[start..].find("\n\n").expect("the table ends");
    format!("{}{table}{}", &text[..start], &text[end..])
}

fn parse(text: &str) -> Result<Robot, dynsimp_codegen::robot::RobotError> {
    parse_str(text, &robot_file("puma560.toml"))
}

#[test]
fn puma_file_friction_is_read_and_becomes_base_parameters() {
    let robot = load(&robot_file("puma560.toml")).expect("loads");
    assert_eq!(
        robot.friction[0],
        JointFriction {
            viscous: 5.8,
            coulomb: 26.0,
            offset: -1.25
        }
    );
    let base = derive_base_model(&robot).expect("derives");
    let names = base.all_parameter_names();
    assert_eq!(names.len(), 36 + 18);
    assert_eq!(&names[36..39], ["FV1", "FS1", "OFF1"]);
    assert_eq!(names.last().map(String::as_str), Some("OFF6"));
    let values = base.all_parameter_values();
    assert_eq!(values[36 + 3 * 5 + 1], 0.55);
    // friction evaluated from the base model equals the file's, sign(0) = 0
    let qd = [0.5, -0.2, 0.0, 1.0, -1.0, 0.0];
    let f = base.friction_torque(&qd);
    for (j, fr) in robot.friction.iter().enumerate() {
        let s = if qd[j] == 0.0 { 0.0 } else { qd[j].signum() };
        assert_eq!(f[j], fr.viscous * qd[j] + fr.coulomb * s + fr.offset);
    }
}

#[test]
fn a_robot_without_friction_has_no_friction_parameters() {
    let robot = load(&robot_file("kuka_kr500_2mt.toml")).expect("loads");
    assert!(!robot.models_friction());
    let base = derive_base_model(&robot).expect("derives");
    assert!(base.friction.is_empty());
    assert_eq!(base.all_parameter_names().len(), 36);
    // an all-zero table models none either
    let robot = parse(&puma_with_friction("[friction]\nFV = [0, 0, 0, 0, 0, 0]")).unwrap();
    assert!(!robot.models_friction());
}

#[test]
fn sign_of_zero_is_zero_and_its_range_over_a_velocity_range() {
    assert_eq!(sign(0.0), 0.0);
    assert_eq!(sign(-0.0), 0.0);
    assert_eq!(sign(f64::NAN), 0.0);
    assert_eq!(sign(1e-300), 1.0);
    assert_eq!(sign(-3.0), -1.0);
    let r = |lo: f64, hi: f64| sign_range(Interval::new(lo, hi).unwrap());
    let i = |lo: f64, hi: f64| Interval::new(lo, hi).unwrap();
    assert_eq!(r(-2.0, 3.0), i(-1.0, 1.0));
    assert_eq!(r(0.0, 3.0), i(0.0, 1.0));
    assert_eq!(r(-3.0, 0.0), i(-1.0, 0.0));
    assert_eq!(r(0.5, 3.0), i(1.0, 1.0));
    assert_eq!(r(-3.0, -0.5), i(-1.0, -1.0));
    assert_eq!(r(0.0, 0.0), i(0.0, 0.0));
}

#[test]
fn base_parameters_take_identified_friction() {
    let robot = load(&robot_file("puma560.toml")).expect("loads");
    let base = derive_base_model(&robot).expect("derives");
    // the same robot written as identified base parameters, friction among them
    let text = puma_text();
    let cut = text.find("[friction]").unwrap();
    let mut t = text[..cut].to_string();
    t.push_str("[base_parameters]\n");
    for (n, v) in base
        .all_parameter_names()
        .iter()
        .zip(base.all_parameter_values())
    {
        t.push_str(&format!("{n} = {v:e}\n"));
    }
    let identified = parse(&t).expect("parses");
    assert_eq!(identified.friction, robot.friction);
    let b2 = derive_base_model(&identified).expect("derives");
    assert_eq!(b2.all_parameter_values(), base.all_parameter_values());
    // friction for a joint the robot does not have, or given twice
    let bad = format!("{t}FV7 = 1.0\n");
    let e = parse(&bad).unwrap_err();
    assert_eq!(e.field, "base_parameters.FV7");
    assert!(e.reason.contains("6 joints"), "{e}");
    let twice = format!("{t}\n[friction]\nFV = [1, 1, 1, 1, 1, 1]\n");
    let e = parse(&twice).unwrap_err();
    assert_eq!(e.field, "base_parameters.FS1");
    assert!(e.reason.contains("one place"), "{e}");
}

#[test]
fn friction_table_errors_name_field_and_reason() {
    let cases = [
        ("[friction]\nFV = [1, 2]", "friction.FV", "expected 6"),
        (
            "[friction]\nFS = [1, 1, -1, 1, 1, 1]",
            "friction.FS[2]",
            "must be >= 0",
        ),
        (
            "[friction]\nFV = [1, 1, 1, 1, 1, nan]",
            "friction.FV[5]",
            "NaN",
        ),
        (
            "[friction]\nFC = [1, 1, 1, 1, 1, 1]",
            "friction",
            "unknown field",
        ),
    ];
    for (table, field, reason) in cases {
        let e = parse(&puma_with_friction(table)).unwrap_err();
        assert!(e.field.starts_with(field), "{table}: field {}", e.field);
        assert!(e.reason.contains(reason), "{table}: {e}");
    }
    // negative offsets are fine: OFF is not dissipative
    let ok = parse(&puma_with_friction(
        "[friction]\nOFF = [-1, 1, -1, 1, -1, 1]",
    ))
    .unwrap();
    assert_eq!(ok.friction[0].offset, -1.0);
    assert_eq!(ok.friction[0].viscous, 0.0);
}

#[test]
fn urdf_dynamics_is_read_and_the_robot_file_overrides_it() {
    let urdf = std::fs::read_to_string(robot_file("ur5.urdf")).unwrap();
    let marker = "<axis xyz=\"0 0 1\"/>";
    let at = urdf.find(marker).unwrap() + marker.len();
    let with = format!(
        "{}\n    <dynamics damping=\"1.5\" friction=\"2.5\"/>{}",
        &urdf[..at],
        &urdf[at..]
    );
    let dir = scratch("urdf");
    std::fs::write(dir.join("ur5.urdf"), &with).unwrap();
    let toml = std::fs::read_to_string(robot_file("ur5.toml")).unwrap();
    let path = dir.join("ur5.toml");
    std::fs::write(&path, &toml).unwrap();
    let robot = load(&path).expect("loads");
    assert_eq!(
        robot.friction[0],
        JointFriction {
            viscous: 1.5,
            coulomb: 2.5,
            offset: 0.0
        }
    );
    assert!(robot.friction[1..].iter().all(JointFriction::is_zero));
    // the robot file's FS replaces the URDF's for every joint; FV stays the URDF's
    std::fs::write(
        &path,
        format!("{toml}\n[friction]\nFS = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]\n"),
    )
    .unwrap();
    let robot = load(&path).expect("loads");
    assert_eq!(robot.friction[0].viscous, 1.5);
    assert_eq!(robot.friction[0].coulomb, 0.5);
    assert_eq!(robot.friction[3].coulomb, 0.5);
    // a negative damping is an error naming the URDF element
    std::fs::write(dir.join("ur5.urdf"), with.replace("1.5", "-1.5")).unwrap();
    std::fs::write(&path, &toml).unwrap();
    let e = load(&path).unwrap_err();
    assert!(
        e.field.contains("shoulder_pan_joint") && e.field.contains("dynamics.damping"),
        "{e}"
    );
}

#[test]
fn small_friction_terms_are_dropped_with_a_bound_that_holds() {
    // joint 6: a viscous coefficient far below the wrist's other torques, and zero Coulomb
    let robot = parse(&puma_with_friction(
        "[friction]\nFV = [5.8, 9.5, 4.0, 0.41, 0.43, 1e-6]\nFS = [26, 10.6, 6.4, 1.07, 0.85, 0]",
    ))
    .unwrap();
    let base = derive_base_model(&robot).unwrap();
    let s = simplify(
        &base,
        &robot.workspace,
        "workspace",
        Thresholds::paper(0.03, 0.01),
    );
    assert!(
        s.negligible_friction.contains(&"FV6".to_string()),
        "{:?}",
        s.negligible_friction
    );
    assert!(!s.negligible_friction.contains(&"FV1".to_string()));
    let v6 = robot.workspace.velocity[5].hi;
    let bound6 = s.friction[5].error_bound();
    assert!((bound6 - 1e-6 * v6).abs() <= 1e-15, "bound {bound6}");
    // the torque bound carries it
    assert!(s.tau_bounds[5] >= bound6);
    // the bound holds at 10^5 random velocities of the box
    let mut rng = StdRng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for _ in 0..100_000 {
        let qd: Vec<f64> = robot
            .workspace
            .velocity
            .iter()
            .map(|r| rng.gen_range(r.lo..=r.hi))
            .collect();
        let full = base.friction_torque(&qd);
        let simp = simplified_torque(&base, &s, &qd);
        for j in 0..6 {
            let e = (full[j] - simp[j]).abs();
            let b = s.friction[j].error_bound();
            assert!(e <= b * (1.0 + 1e-12), "joint {j}: {e} > {b}");
            if b > 0.0 {
                worst = worst.max(e / b);
            }
        }
    }
    eprintln!("friction: worst error / bound over 1e5 states {worst}");
    assert!(worst > 0.9, "the bound is tight for a dropped viscous term");
}
