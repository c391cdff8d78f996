//! The robot description format: the bundled robot files load with the right values, every
//! validation error is reported with its field, and no input makes the loader panic.

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

use dynsimp_codegen::robot::{
    load, parse_str, Constant, Elementary, Inertials, JointKind, LinkInertia, Robot, RobotError,
};
use proptest::prelude::*;

fn robot_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name)
}

fn kr500() -> Robot {
    load(&robot_file("kuka_kr500_2mt.toml")).expect("kuka_kr500_2mt.toml loads")
}

fn puma() -> Robot {
    load(&robot_file("puma560.toml")).expect("puma560.toml loads")
}

fn standard(robot: &Robot) -> &[LinkInertia] {
    match &robot.inertials {
        Inertials::Standard(links) => links,
        Inertials::Base(_) => panic!("expected standard parameters"),
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[track_caller]
fn assert_close(a: f64, b: f64, tol: f64) {
    assert!(close(a, b, tol), "{a} != {b} (tolerance {tol})");
}

fn named(c: &Constant) -> Option<(&str, f64)> {
    c.symbol.as_ref().map(|s| (s.name.as_str(), s.sign))
}

// ---------------------------------------------------------------------------------------
// The KUKA KR500-2MT file.

const DEG: f64 = PI / 180.0;

#[test]
fn kr500_geometry_is_table_i() {
    let r = kr500();
    assert_eq!(r.name, "kuka_kr500_2mt");
    assert_eq!(r.gravity, [0.0, 0.0, -9.81]);
    let names: Vec<&str> = r.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["1", "2", "3", "4", "5", "6", "t"]);
    assert_eq!(r.dof(), 6);
    for f in &r.frames[..6] {
        assert_eq!(f.kind, JointKind::Revolute);
        assert!(f.actuated);
    }
    assert_eq!(r.frames[6].kind, JointKind::Fixed);
    assert!(!r.frames[6].actuated);

    // (alpha, d, theta, r) of Table I, SI; names of the named lengths with their signs.
    let table: [(f64, f64, f64, f64); 7] = [
        (PI, 0.0, 0.0, -1.045),
        (FRAC_PI_2, 0.5, 0.0, 0.0),
        (0.0, 1.3, FRAC_PI_2, 0.0),
        (-FRAC_PI_2, -0.055, 0.0, -1.025),
        (FRAC_PI_2, 0.0, 0.0, 0.0),
        (-FRAC_PI_2, 0.0, -FRAC_PI_2, -0.235),
        (0.0, 0.0, 0.0, -0.435),
    ];
    for (f, (alpha, d, theta, rr)) in r.frames.iter().zip(table) {
        let dh = f.dh.as_ref().expect("a DH row");
        assert_eq!(dh.alpha.value, alpha, "frame {} alpha", f.name);
        assert_eq!(dh.d.value, d, "frame {} d", f.name);
        assert_eq!(dh.theta.value, theta, "frame {} theta", f.name);
        assert_eq!(dh.r.value, rr, "frame {} r", f.name);
    }
    let dh = |j: usize| r.frames[j].dh.as_ref().unwrap();
    assert_eq!(named(&dh(0).r), Some(("L1z", -1.0)));
    assert_eq!(named(&dh(1).d), Some(("L1x", 1.0)));
    assert_eq!(named(&dh(2).d), Some(("L2", 1.0)));
    assert_eq!(named(&dh(3).d), Some(("D4", -1.0)));
    assert_eq!(named(&dh(3).r), Some(("L34", -1.0)));
    assert_eq!(named(&dh(5).r), Some(("L5", -1.0)));
    assert_eq!(named(&dh(6).r), Some(("Ltz", -1.0)));
    assert_eq!(named(&dh(0).alpha), None);
}

#[test]
fn kr500_placements_and_offsets() {
    let r = kr500();
    let f = &r.frames;
    // Frame 1: RotX(pi), TransZ(-L1z); the zero d is omitted.
    assert_eq!(
        f[0].placement,
        vec![
            Elementary::RotX(Constant::number(PI)),
            Elementary::TransZ(f[0].dh.as_ref().unwrap().r.clone()),
        ]
    );
    assert!(f[0].offset.is_zero());
    // Frame 3: only TransX(L2); theta = pi/2 is the offset.
    assert_eq!(f[2].placement.len(), 1);
    assert!(matches!(&f[2].placement[0], Elementary::TransX(c) if c.value == 1.3));
    assert_eq!(f[2].offset.value, FRAC_PI_2);
    // Frame 4: RotX(-pi/2), TransX(-D4), TransZ(-L34).
    assert!(matches!(
        f[3].placement.as_slice(),
        [Elementary::RotX(a), Elementary::TransX(d), Elementary::TransZ(rr)]
            if a.value == -FRAC_PI_2 && d.value == -0.055 && rr.value == -1.025
    ));
    // Frame 5: RotX(pi/2) only.
    assert_eq!(
        f[4].placement,
        vec![Elementary::RotX(Constant::number(FRAC_PI_2))]
    );
    // Frame 6: offset -pi/2.
    assert_eq!(f[5].offset.value, -FRAC_PI_2);
    assert_eq!(f[5].placement.len(), 2);
    // Tool frame: TransZ(-Ltz), no offset.
    assert!(matches!(
        f[6].placement.as_slice(),
        [Elementary::TransZ(c)] if c.value == -0.435 && named(c) == Some(("Ltz", -1.0))
    ));
    assert!(f[6].offset.is_zero());
}

#[test]
fn kr500_lengths_are_table_vi() {
    let r = kr500();
    let expected = [
        ("D4", 0.055),
        ("L1x", 0.5),
        ("L1z", 1.045),
        ("L2", 1.3),
        ("L34", 1.025),
        ("L5", 0.235),
        ("Ltz", 0.435),
    ];
    let got: Vec<(&str, f64)> = r.lengths.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    assert_eq!(got, expected);
}

#[test]
fn kr500_workspace_is_table_ii() {
    let r = kr500();
    let w = &r.workspace;
    let pos = [
        (-185.0, 185.0),
        (-130.0, 20.0),
        (-94.0, 150.0),
        (-350.0, 350.0),
        (-118.0, 118.0),
        (-350.0, 350.0),
    ];
    let vel = [42.0, 42.0, 42.0, 76.0, 74.0, 123.0];
    let acc = [59.0, 43.0, 78.0, 42.0, 92.0, 68.0];
    assert_eq!(w.position.len(), 6);
    for i in 0..6 {
        assert_close(w.position[i].lo, pos[i].0 * DEG, 1e-15);
        assert_close(w.position[i].hi, pos[i].1 * DEG, 1e-15);
        assert_close(w.velocity[i].hi, vel[i] * DEG, 1e-15);
        assert_eq!(w.velocity[i].lo, -w.velocity[i].hi);
        assert_close(w.acceleration[i].hi, acc[i] * DEG, 1e-15);
        assert_eq!(w.acceleration[i].lo, -w.acceleration[i].hi);
    }
    assert_eq!(r.state_box(None), Some(w));
    assert_eq!(r.state_box(Some("workspace")), Some(w));
}

#[test]
#[allow(clippy::approx_constant)] // 1.5707 is Table VII's number, not pi/2
fn kr500_fsw_test_box_is_table_vii() {
    let r = kr500();
    let b = r.state_box(Some("fsw_test")).expect("the fsw_test box");
    assert_eq!(r.boxes.len(), 1);
    let pos = [
        (-1.3457, 0.6393),
        (-1.9929, -0.9411),
        (-0.1359, 1.5707),
        (-0.8298, 0.5699),
        (-0.5254, 1.5709),
        (-2.4747, 0.0),
    ];
    let vel = [
        (-0.7091, 0.7141),
        (-0.2951, 0.5056),
        (-0.6485, 0.7263),
        (-0.9569, 0.6014),
        (-0.7805, 1.3723),
        (-0.7331, 0.9391),
    ];
    let acc = [
        (-2.5811, 2.2603),
        (-1.4035, 1.2476),
        (-3.0617, 1.6341),
        (-1.3964, 1.2582),
        (-1.9199, 1.6932),
        (-3.9371, 1.5219),
    ];
    for i in 0..6 {
        assert_eq!((b.position[i].lo, b.position[i].hi), pos[i]);
        assert_eq!((b.velocity[i].lo, b.velocity[i].hi), vel[i]);
        assert_eq!((b.acceleration[i].lo, b.acceleration[i].hi), acc[i]);
    }
}

/// The base parameters of the paper's M44 example (Eq. 12, 15, Tables III and IV), from the
/// file's standard parameters with the KR500's regrouping.
struct M44 {
    zz4r: f64,
    zz6: f64,
    xx6r: f64,
    xy5: f64,
    xy6: f64,
    xx5r: f64,
    t1: f64,
    t2: f64,
}

fn m44_parameters(r: &Robot) -> M44 {
    let l = standard(r);
    let l5 = r.lengths["L5"];
    let (k4, k5, k6) = (&l[3], &l[4], &l[5]);
    M44 {
        zz4r: k4.zz + k5.yy,
        zz6: k6.zz,
        xx6r: k6.xx - k6.yy,
        xy5: k5.xy,
        xy6: k6.xy,
        xx5r: k5.xx - k5.yy + k6.yy - 2.0 * l5 * k6.mz + l5 * l5 * k6.m,
        t1: l5 * k6.mx + k6.xz,
        t2: l5 * k6.my + k6.yz,
    }
}

#[test]
fn kr500_m44_base_parameters_match_the_paper() {
    let p = m44_parameters(&kr500());
    assert_close(p.zz4r, 142.5, 1e-6);
    assert_close(p.zz6, 23.4, 1e-6);
    assert_close(p.xx6r, -40.5, 1e-6);
    assert_close(p.xy5, 17.1, 1e-6);
    assert_close(p.xy6, 11.6, 1e-6);
    assert_close(p.xx5r, -16.8, 1e-6);
    assert_close(p.t1.hypot(p.t2), 1.6, 1e-6);
}

#[test]
fn kr500_m44_term_norms_match_tables_iii_and_iv() {
    let p = m44_parameters(&kr500());
    let t10 = |zz6: f64, xx5r: f64, xx6r: f64, xy5: f64| {
        0.25 * (2.0 * zz6 - 2.0 * xx5r - xx6r).hypot(4.0 * xy5)
    };
    let full = t10(p.zz6, p.xx5r, p.xx6r, p.xy5);
    // Table IV.
    assert_close(full, 34.727, 1e-3);
    assert_close(t10(p.zz6, 0.0, p.xx6r, p.xy5), 27.726, 1e-3);
    assert_close(t10(p.zz6, p.xx5r, p.xx6r, 0.0), 30.225, 1e-3);
    assert_close(t10(p.zz6, p.xx5r, 0.0, p.xy5), 26.390, 1e-3);
    assert_close(t10(0.0, p.xx5r, p.xx6r, p.xy5), 25.211, 1e-3);
    // Table III: T5 = t0/4, T6 = T7 = t0/8, T8 = T9 = |(t1, t2)|/2.
    let t0 = p.xx6r.hypot(2.0 * p.xy6);
    assert_close(100.0 * (t0 / 4.0) / full, 33.6, 0.05);
    assert_close(100.0 * (t0 / 8.0) / full, 16.8, 0.05);
    assert_close(100.0 * (p.t1.hypot(p.t2) / 2.0) / full, 2.30, 0.005);
    // The compressed interval of Section III-B: constant ± the sum of the harmonics' norms
    // (every harmonic's argument sweeps a full turn over Table II's box).
    let constant = p.zz4r + p.zz6 / 2.0 + p.xx5r / 2.0 + p.xx6r / 4.0;
    let radius = t0 / 4.0 + 2.0 * t0 / 8.0 + p.t1.hypot(p.t2) + full;
    assert_close(constant - radius, 76.007, 0.01);
    assert_close(constant + radius, 195.34, 0.01);
}

#[test]
fn kr500_masses_are_plausible() {
    let r = kr500();
    let l = standard(&r);
    assert_eq!(l.len(), 6);
    let masses: Vec<f64> = l.iter().map(|k| k.m).collect();
    assert_eq!(masses, [600.0, 550.0, 450.0, 180.0, 80.0, 150.0]);
    let total: f64 = masses.iter().sum();
    assert!((1800.0..=2400.0).contains(&total), "moving mass {total} kg");
    assert!(l.iter().all(|k| k.ia == 0.0));
    // Centres of mass within the links' reach (metres).
    for k in l {
        let c = [k.mx / k.m, k.my / k.m, k.mz / k.m];
        assert!(c.iter().all(|x| x.abs() < 1.0), "{c:?}");
    }
}

// ---------------------------------------------------------------------------------------
// The PUMA 560 file.

#[test]
fn puma560_geometry() {
    let r = puma();
    assert_eq!(r.dof(), 6);
    assert_eq!(r.frames.len(), 6);
    let table: [(f64, f64, f64); 6] = [
        (0.0, 0.0, 0.0),
        (-FRAC_PI_2, 0.0, 0.2435),
        (0.0, 0.4318, -0.0934),
        (FRAC_PI_2, -0.0203, 0.4331),
        (-FRAC_PI_2, 0.0, 0.0),
        (FRAC_PI_2, 0.0, 0.0),
    ];
    for (f, (alpha, d, rr)) in r.frames.iter().zip(table) {
        let dh = f.dh.as_ref().unwrap();
        assert_eq!((dh.alpha.value, dh.d.value, dh.r.value), (alpha, d, rr));
        assert!(f.offset.is_zero());
    }
    assert!(r.frames[0].placement.is_empty());
    assert_eq!(r.gravity, [0.0, 0.0, -9.81]);
}

#[test]
fn puma560_inertials_by_parallel_axis() {
    let r = puma();
    let l = standard(&r);
    let masses: Vec<f64> = l.iter().map(|k| k.m).collect();
    assert_eq!(masses, [0.0, 17.4, 4.8, 0.82, 0.34, 0.09]);
    assert_close(l[0].zz, 0.35, 1e-15);
    // Link 2: m = 17.4, c = (0.068, 0.006, -0.016), I_c = diag(0.13, 0.524, 0.539).
    let (m, cx, cy, cz) = (17.4, 0.068, 0.006, -0.016);
    let k = &l[1];
    assert_close(k.xx, 0.13 + m * (cy * cy + cz * cz), 1e-14);
    assert_close(k.yy, 0.524 + m * (cx * cx + cz * cz), 1e-14);
    assert_close(k.zz, 0.539 + m * (cx * cx + cy * cy), 1e-14);
    assert_close(k.xy, -m * cx * cy, 1e-14);
    assert_close(k.xz, -m * cx * cz, 1e-14);
    assert_close(k.yz, -m * cy * cz, 1e-14);
    assert_close(k.mx, m * cx, 1e-14);
    assert_close(k.my, m * cy, 1e-14);
    assert_close(k.mz, m * cz, 1e-14);
    // Link 6: centre of mass 0.032 along z6.
    assert_close(l[5].mz, 0.09 * 0.032, 1e-15);
    assert_close(l[5].xx, 0.15e-3 + 0.09 * 0.032 * 0.032, 1e-15);
}

#[test]
fn puma560_workspace() {
    let r = puma();
    let w = &r.workspace;
    let pos = [
        (20.0, 340.0),
        (-225.0, 45.0),
        (-45.0, 225.0),
        (-110.0, 170.0),
        (-100.0, 100.0),
        (-266.0, 266.0),
    ];
    for (range, (lo, hi)) in w.position.iter().zip(pos) {
        assert_close(range.lo, lo * DEG, 1e-14);
        assert_close(range.hi, hi * DEG, 1e-14);
    }
    assert_eq!(w.velocity.len(), 6);
    assert!(w.velocity.iter().all(|v| v.lo < 0.0 && v.hi > 0.0));
}

// ---------------------------------------------------------------------------------------
// The format, on a small file.

const MINIMAL: &str = r#"
name = "two_link"
angle_unit = "deg"
length_unit = "m"
gravity = [0.0, 0.0, -9.81]

[lengths]
L1 = 0.5

[[frames]]
name = "1"
type = "revolute"
alpha = 0.0

[[frames]]
name = "2"
type = "revolute"
alpha = 90.0
d = "L1"

[workspace]
position = [[-90, 90], [-45, 45]]
velocity = [30, [-20, 20]]
acceleration = [10, 10]

[[links]]
XX = 1.0
XY = 0.0
XZ = 0.0
YY = 1.0
YZ = 0.0
ZZ = 1.0
MX = 0.0
MY = 0.0
MZ = 0.0
M = 1.0

[[links]]
mass = 2.0
com = [0.1, 0.0, 0.0]
inertia_com = { xx = 0.1, yy = 0.2, zz = 0.2 }
"#;

fn minimal_path() -> &'static Path {
    Path::new("robots/test.toml")
}

fn parse(text: &str) -> Result<Robot, RobotError> {
    parse_str(text, minimal_path())
}

/// `MINIMAL` with `from` replaced by `to` (which must occur).
fn mutated(from: &str, to: &str) -> String {
    assert!(MINIMAL.contains(from), "{from:?} is not in the test file");
    MINIMAL.replacen(from, to, 1)
}

#[track_caller]
fn expect_error(text: &str, field: &str, reason_part: &str) -> RobotError {
    let e = match parse(text) {
        Ok(_) => panic!("expected an error at {field}"),
        Err(e) => e,
    };
    assert_eq!(e.field, field, "field of {e}");
    assert!(
        e.reason
            .to_lowercase()
            .contains(&reason_part.to_lowercase()),
        "reason {:?} does not contain {reason_part:?}",
        e.reason
    );
    assert_eq!(e.file, minimal_path());
    e
}

#[test]
fn minimal_file_loads_with_defaults() {
    let r = parse(MINIMAL).unwrap();
    assert_eq!(r.source, minimal_path());
    assert!(r.frames.iter().all(|f| f.actuated));
    assert!(r.frames[0].placement.is_empty());
    assert_eq!(r.frames[1].placement.len(), 2);
    assert!(r.boxes.is_empty());
    // A single number v is [-v, v]; a pair is taken as is.
    assert_eq!(r.workspace.velocity[0].lo, -30.0 * DEG);
    assert_eq!(r.workspace.velocity[0].hi, 30.0 * DEG);
    assert_eq!(r.workspace.velocity[1].lo, -20.0 * DEG);
    // Quarter turns are exact.
    assert_eq!(r.workspace.position[0].hi, FRAC_PI_2);
    assert_eq!(r.workspace.position[0].lo, -FRAC_PI_2);
    let l = standard(&r);
    assert_eq!(l[0].m, 1.0);
    // URDF style, parallel axis: c = (0.1, 0, 0), m = 2.
    assert_close(l[1].xx, 0.1, 1e-15);
    assert_close(l[1].yy, 0.2 + 2.0 * 0.01, 1e-15);
    assert_close(l[1].zz, 0.2 + 2.0 * 0.01, 1e-15);
    assert_close(l[1].mx, 0.2, 1e-15);
}

#[test]
fn quarter_turns_are_exact() {
    let angles = [
        ("0.0", 0.0),
        ("90.0", FRAC_PI_2),
        ("-90", -FRAC_PI_2),
        ("180", PI),
        ("-180.0", -PI),
        ("270", 3.0 * FRAC_PI_2),
        ("360", 4.0 * FRAC_PI_2),
        ("-0.0", 0.0),
        ("45", 45.0_f64.to_radians()),
    ];
    for (text, expected) in angles {
        let r = parse(&mutated("alpha = 0.0", &format!("alpha = {text}"))).unwrap();
        let a = r.frames[0].dh.as_ref().unwrap().alpha.value;
        assert_eq!(a.to_bits(), expected.to_bits(), "alpha = {text}");
    }
}

#[test]
fn prismatic_and_fixed_placements() {
    let text = mutated(
        "[workspace]",
        "[[frames]]\nname = \"3\"\ntype = \"prismatic\"\nalpha = 90\nd = 0.2\ntheta = 90\nr = \"-L1\"\n\n\
         [[frames]]\nname = \"tool\"\ntype = \"fixed\"\nalpha = 0\ntheta = 180\nr = 0.1\n\n[workspace]",
    )
    .replace("[[-90, 90], [-45, 45]]", "[[-90, 90], [-45, 45], [0, 500]]")
    .replace("velocity = [30, [-20, 20]]", "velocity = [30, [-20, 20], 100]")
    .replace("acceleration = [10, 10]", "acceleration = [10, 10, [-1, 2]]");
    let text = text
        + "\n[[links]]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia_com = { xx = 0.0, yy = 0.0, zz = 0.0 }\n";
    let text = text.replace("length_unit = \"m\"", "length_unit = \"mm\"");
    let r = parse(&text).unwrap();
    assert_eq!(r.dof(), 3);
    let p = &r.frames[2];
    assert_eq!(p.kind, JointKind::Prismatic);
    // [RotX(alpha), TransX(d), RotZ(theta)], offset r.
    assert!(matches!(
        p.placement.as_slice(),
        [Elementary::RotX(a), Elementary::TransX(d), Elementary::RotZ(t)]
            if a.value == FRAC_PI_2 && close(d.value, 0.2e-3, 1e-18) && t.value == FRAC_PI_2
    ));
    assert_close(p.offset.value, -0.5e-3, 1e-18);
    assert_eq!(named(&p.offset), Some(("L1", -1.0)));
    let t = &r.frames[3];
    assert_eq!(t.kind, JointKind::Fixed);
    assert!(!t.actuated);
    assert!(t.offset.is_zero());
    assert!(matches!(
        t.placement.as_slice(),
        [Elementary::RotZ(a), Elementary::TransZ(z)] if a.value == PI && close(z.value, 1e-4, 1e-18)
    ));
    // Prismatic ranges are lengths: mm → m.
    assert_close(r.workspace.position[2].hi, 0.5, 1e-15);
    assert_close(r.workspace.velocity[2].lo, -0.1, 1e-15);
    assert_close(r.workspace.acceleration[2].hi, 2e-3, 1e-18);
    // Lengths in mm are converted, and so are the URDF centre of mass and MX.
    assert_close(r.lengths["L1"], 0.5e-3, 1e-18);
    let l = standard(&r);
    assert_close(l[1].mx, 2.0 * 0.1e-3, 1e-18);
    assert_close(l[1].yy, 0.2 + 2.0 * 1e-8, 1e-15);
}

#[test]
fn millimetres_convert_khalil_first_moments() {
    let text = mutated("length_unit = \"m\"", "length_unit = \"mm\"").replacen(
        "MX = 0.0",
        "MX = 100.0",
        1,
    );
    let r = parse(&text).unwrap();
    assert_close(standard(&r)[0].mx, 0.1, 1e-15);
    assert_close(standard(&r)[0].xx, 1.0, 0.0);
}

#[test]
fn further_boxes_and_unit_override() {
    let text = MINIMAL.to_string()
        + "\n[boxes.slow]\nangle_unit = \"rad\"\nposition = [[-1, 1], [0, 0.5]]\n\
           velocity = [0.1, 0.2]\nacceleration = [[-1, 1], 1]\n";
    let r = parse(&text).unwrap();
    let b = r.state_box(Some("slow")).unwrap();
    assert_eq!(b.position[1].hi, 0.5);
    assert_eq!(b.velocity[1].lo, -0.2);
    // The workspace keeps the file's unit.
    assert_eq!(r.workspace.position[0].hi, FRAC_PI_2);
    assert_eq!(r.state_box(Some("fast")), None);
}

#[test]
fn base_parameters_form_loads() {
    let start = MINIMAL.find("[[links]]").unwrap();
    let text = MINIMAL[..start].to_string() + "[base_parameters]\nZZ1R = 1.5\nXX2R = -0.25\n";
    let r = parse(&text).unwrap();
    match &r.inertials {
        Inertials::Base(map) => {
            assert_eq!(map.len(), 2);
            assert_eq!(map["ZZ1R"], 1.5);
            assert_eq!(map["XX2R"], -0.25);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn psd_check_accepts_a_tensor_that_breaks_the_triangle_inequality() {
    let bad = "inertia_com = { xx = 0.1, yy = 0.1, zz = 0.5 }";
    let text = mutated("inertia_com = { xx = 0.1, yy = 0.2, zz = 0.2 }", bad);
    expect_error(&text, "links[1]", "triangle inequality");
    let text = mutated(
        "inertia_com = { xx = 0.1, yy = 0.2, zz = 0.2 }",
        &format!("inertia_check = \"psd\"\n{bad}"),
    );
    assert!(parse(&text).is_ok());
    // "psd" still requires positive semi-definiteness.
    let text = mutated(
        "inertia_com = { xx = 0.1, yy = 0.2, zz = 0.2 }",
        "inertia_check = \"psd\"\ninertia_com = { xx = 0.1, yy = -0.1, zz = 0.5 }",
    );
    expect_error(&text, "links[1]", "not positive semi-definite");
}

#[test]
fn degenerate_bodies_are_valid() {
    // A point mass at the origin of the frame (zero tensor) and a thin rod along x.
    let point = "XX = 0.0\nXY = 0.0\nXZ = 0.0\nYY = 0.0\nYZ = 0.0\nZZ = 0.0\nMX = 0.0\nMY = 0.0\nMZ = 0.0\nM = 1.0";
    let text = MINIMAL.replacen(
        "XX = 1.0\nXY = 0.0\nXZ = 0.0\nYY = 1.0\nYZ = 0.0\nZZ = 1.0\nMX = 0.0\nMY = 0.0\nMZ = 0.0\nM = 1.0",
        point,
        1,
    );
    assert!(parse(&text).is_ok());
    let rod = mutated(
        "inertia_com = { xx = 0.1, yy = 0.2, zz = 0.2 }",
        "inertia_com = { xx = 0.0, yy = 0.2, zz = 0.2 }",
    );
    assert!(parse(&rod).is_ok());
}

#[test]
fn load_reports_a_missing_file() {
    let e = load(Path::new("/nonexistent/robot.toml")).unwrap_err();
    assert_eq!(e.field, "file");
    assert!(e
        .to_string()
        .starts_with("/nonexistent/robot.toml: file: cannot read"));
}

// ---------------------------------------------------------------------------------------
// One test per error.

#[test]
fn error_toml_syntax() {
    let e = expect_error(&mutated("L1 = 0.5", "L1 = = 0.5"), "lengths.L1", "line 8");
    assert!(e.to_string().contains("robots/test.toml"));
}

#[test]
fn error_toml_syntax_without_key_reports_the_line() {
    let e = parse(&mutated("[lengths]", "[lengths")).unwrap_err();
    assert!(
        e.field == "lengths" || e.field.starts_with("line "),
        "{}",
        e.field
    );
    assert!(e.reason.contains("line 7"), "{}", e.reason);
}

#[test]
fn error_unknown_key() {
    expect_error(
        &mutated("alpha = 90.0", "alhpa = 90.0"),
        "frames[1].alhpa",
        "unknown field",
    );
}

#[test]
fn error_unknown_top_level_key() {
    expect_error(
        &mutated("gravity =", "gravitation = 1\ngravity ="),
        "gravitation",
        "unknown field",
    );
}

#[test]
fn error_unknown_key_in_inline_table() {
    expect_error(
        &mutated("zz = 0.2 }", "zz = 0.2, ixx = 1 }"),
        "links[1].inertia_com",
        "unknown field `ixx`",
    );
}

#[test]
fn error_wrong_type() {
    expect_error(
        &mutated("alpha = 90.0", "alpha = \"90\""),
        "frames[1].alpha",
        "invalid type",
    );
    expect_error(
        &mutated("d = \"L1\"", "d = true"),
        "frames[1].d",
        "a length",
    );
    expect_error(
        &mutated(
            "velocity = [30, [-20, 20]]",
            "velocity = [30, [-20, \"x\"]]",
        ),
        "workspace.velocity[1][1]",
        "invalid type",
    );
}

#[test]
fn error_missing_required_field() {
    expect_error(
        &mutated("angle_unit = \"deg\"\n", ""),
        "angle_unit",
        "missing field",
    );
    expect_error(
        &mutated("name = \"2\"\n", ""),
        "frames[1].name",
        "missing field",
    );
    expect_error(
        &mutated("acceleration = [10, 10]\n", ""),
        "workspace.acceleration",
        "missing field",
    );
}

#[test]
fn error_unknown_angle_unit() {
    expect_error(
        &mutated("angle_unit = \"deg\"", "angle_unit = \"grad\""),
        "angle_unit",
        "unknown angle unit",
    );
}

#[test]
fn error_unknown_length_unit() {
    expect_error(
        &mutated("length_unit = \"m\"", "length_unit = \"in\""),
        "length_unit",
        "unknown length unit",
    );
}

#[test]
fn error_unknown_box_angle_unit() {
    expect_error(
        &mutated("[workspace]", "[workspace]\nangle_unit = \"turns\""),
        "workspace.angle_unit",
        "unknown angle unit",
    );
}

#[test]
fn error_unknown_frame_type() {
    expect_error(
        &mutated(
            "type = \"revolute\"\nalpha = 90.0",
            "type = \"spherical\"\nalpha = 90.0",
        ),
        "frames[1].type",
        "unknown frame type",
    );
}

#[test]
fn error_duplicate_frame_name() {
    expect_error(
        &mutated("name = \"2\"", "name = \"1\""),
        "frames[1].name",
        "duplicate frame name",
    );
}

#[test]
fn error_empty_frame_name() {
    expect_error(
        &mutated("name = \"2\"", "name = \"\""),
        "frames[1].name",
        "empty",
    );
}

#[test]
fn error_empty_chain() {
    let start = MINIMAL.find("[[frames]]").unwrap();
    let end = MINIMAL.find("[workspace]").unwrap();
    let text = format!("{}{}", &MINIMAL[..start], &MINIMAL[end..]);
    expect_error(&text, "frames", "empty");
}

#[test]
fn error_no_joint() {
    let text = MINIMAL.replace("type = \"revolute\"", "type = \"fixed\"");
    expect_error(&text, "frames", "no joint");
}

#[test]
fn error_fixed_frame_actuated() {
    expect_error(
        &mutated(
            "type = \"revolute\"\nalpha = 90.0",
            "type = \"fixed\"\nactuated = true\nalpha = 90.0",
        ),
        "frames[1].actuated",
        "fixed",
    );
}

#[test]
fn error_unknown_named_length() {
    expect_error(
        &mutated("d = \"L1\"", "d = \"-L2\""),
        "frames[1].d",
        "not in [lengths]",
    );
}

#[test]
fn error_malformed_length_string() {
    for bad in ["\"--L1\"", "\"+L1\"", "\"L 1\"", "\"\"", "\"1L\""] {
        expect_error(
            &mutated("d = \"L1\"", &format!("d = {bad}")),
            "frames[1].d",
            "malformed length",
        );
    }
    let e = expect_error(
        &mutated("d = \"L1\"", "d = \"0.5\""),
        "frames[1].d",
        "malformed length",
    );
    assert!(e.reason.contains("without quotes"));
}

#[test]
fn error_invalid_length_name() {
    expect_error(
        &mutated("L1 = 0.5", "\"-L1\" = 0.5"),
        "lengths.-L1",
        "not a name",
    );
}

#[test]
fn error_nan_gravity() {
    expect_error(
        &mutated("[0.0, 0.0, -9.81]", "[0.0, nan, -9.81]"),
        "gravity[1]",
        "NaN",
    );
}

#[test]
fn error_gravity_wrong_length() {
    expect_error(
        &mutated("[0.0, 0.0, -9.81]", "[0.0, -9.81]"),
        "gravity",
        "3 components",
    );
}

#[test]
fn error_infinite_length() {
    expect_error(&mutated("L1 = 0.5", "L1 = inf"), "lengths.L1", "infinite");
}

#[test]
fn error_nan_dh_angle() {
    expect_error(
        &mutated("alpha = 90.0", "alpha = nan"),
        "frames[1].alpha",
        "NaN",
    );
}

#[test]
fn error_infinite_dh_length() {
    expect_error(
        &mutated("d = \"L1\"", "d = -inf"),
        "frames[1].d",
        "infinite",
    );
}

#[test]
fn error_nan_range() {
    expect_error(
        &mutated("[[-90, 90], [-45, 45]]", "[[-90, 90], [-45, nan]]"),
        "workspace.position[1]",
        "NaN",
    );
    expect_error(
        &mutated("acceleration = [10, 10]", "acceleration = [10, inf]"),
        "workspace.acceleration[1]",
        "infinite",
    );
}

#[test]
fn error_nan_inertial_value() {
    expect_error(&mutated("YY = 1.0", "YY = nan"), "links[0].YY", "NaN");
    expect_error(
        &mutated("com = [0.1, 0.0, 0.0]", "com = [0.1, inf, 0.0]"),
        "links[1].com[1]",
        "infinite",
    );
    expect_error(
        &mutated("zz = 0.2 }", "zz = nan }"),
        "links[1].inertia_com.zz",
        "NaN",
    );
}

#[test]
fn error_overflowing_inertial_values() {
    expect_error(
        &mutated(
            "mass = 2.0\ncom = [0.1, 0.0, 0.0]",
            "mass = 1e300\ncom = [1e300, 0.0, 0.0]",
        ),
        "links[1].mass",
        "1e300 is beyond the largest accepted magnitude 1e6 kg",
    );
}

#[test]
fn error_nan_base_parameter() {
    let start = MINIMAL.find("[[links]]").unwrap();
    let text = MINIMAL[..start].to_string() + "[base_parameters]\nZZ1R = 1.5\nZZ4R = nan\n";
    expect_error(&text, "base_parameters.ZZ4R", "NaN");
}

#[test]
fn error_range_lo_above_hi() {
    expect_error(
        &mutated("[[-90, 90], [-45, 45]]", "[[-90, 90], [45, -45]]"),
        "workspace.position[1]",
        "lo > hi",
    );
    expect_error(
        &mutated("[30, [-20, 20]]", "[30, [20, -20]]"),
        "workspace.velocity[1]",
        "lo > hi",
    );
}

#[test]
fn error_negative_velocity_number() {
    expect_error(
        &mutated("[30, [-20, 20]]", "[-30, [-20, 20]]"),
        "workspace.velocity[0]",
        ">= 0",
    );
    expect_error(
        &mutated("acceleration = [10, 10]", "acceleration = [10, -1]"),
        "workspace.acceleration[1]",
        ">= 0",
    );
}

#[test]
fn error_wrong_number_of_ranges() {
    expect_error(
        &mutated("[[-90, 90], [-45, 45]]", "[[-90, 90]]"),
        "workspace.position",
        "1 ranges given, expected 2",
    );
    let text = MINIMAL.to_string()
        + "\n[boxes.slow]\nposition = [[-1, 1], [0, 0.5]]\nvelocity = [0.1, 0.2, 0.3]\nacceleration = [1, 1]\n";
    expect_error(&text, "boxes.slow.velocity", "3 ranges given");
}

#[test]
fn error_range_not_two_numbers() {
    expect_error(
        &mutated("[[-90, 90], [-45, 45]]", "[[-90, 0, 90], [-45, 45]]"),
        "workspace.position[0]",
        "two numbers",
    );
    expect_error(
        &mutated("[30, [-20, 20]]", "[30, [-20]]"),
        "workspace.velocity[1]",
        "two numbers",
    );
    expect_error(
        &mutated("[[-90, 90], [-45, 45]]", "[[-90, 90], 45]"),
        "workspace.position[1]",
        "two numbers",
    );
}

#[test]
fn error_reserved_box_name() {
    let text = MINIMAL.to_string()
        + "\n[boxes.workspace]\nposition = [[-1, 1], [0, 0.5]]\nvelocity = [1, 1]\nacceleration = [1, 1]\n";
    expect_error(&text, "boxes.workspace", "reserved");
}

#[test]
fn error_box_field_path() {
    let text = MINIMAL.to_string()
        + "\n[boxes.fsw_test]\nposition = [[-1, 1], [0, 0.5]]\nvelocity = [[1, -1], 1]\nacceleration = [1, 1]\n";
    expect_error(&text, "boxes.fsw_test.velocity[0]", "lo > hi");
}

#[test]
fn error_invalid_robot_name() {
    expect_error(
        &mutated("name = \"two_link\"", "name = \"two-link\""),
        "name",
        "not a name",
    );
    expect_error(
        &mutated("name = \"two_link\"", "name = \"2link\""),
        "name",
        "not a name",
    );
    expect_error(
        &mutated("name = \"two_link\"", "name = \"mod\""),
        "name",
        "module name",
    );
}

#[test]
fn error_wrong_number_of_links() {
    let start = MINIMAL.rfind("[[links]]").unwrap();
    expect_error(
        &MINIMAL[..start],
        "links",
        "1 [[links]] entries given, expected 2",
    );
}

#[test]
fn error_links_and_base_parameters() {
    let text = MINIMAL.replacen("[[links]]", "[base_parameters]\nZZ1R = 1.0\n\n[[links]]", 1);
    expect_error(&text, "base_parameters", "not both");
}

#[test]
fn error_no_inertial_parameters() {
    let start = MINIMAL.find("[[links]]").unwrap();
    expect_error(&MINIMAL[..start], "links", "no inertial parameters");
}

#[test]
fn error_empty_link() {
    let start = MINIMAL.rfind("[[links]]").unwrap();
    let text = MINIMAL[..start].to_string() + "[[links]]\nIa = 0.1\n";
    expect_error(&text, "links[1]", "no inertial parameters");
}

#[test]
fn error_negative_mass() {
    expect_error(
        &mutated("M = 1.0", "M = -1.0"),
        "links[0].M",
        "negative mass",
    );
    expect_error(
        &mutated("mass = 2.0", "mass = -2.0"),
        "links[1].mass",
        "negative mass",
    );
}

#[test]
fn error_negative_rotor_inertia() {
    expect_error(
        &mutated("M = 1.0", "M = 1.0\nIa = -0.5"),
        "links[0].Ia",
        "negative rotor inertia",
    );
}

#[test]
fn error_zero_mass_with_first_moments() {
    expect_error(
        &mutated("MY = 0.0\nMZ = 0.0\nM = 1.0", "MY = 0.5\nMZ = 0.0\nM = 0.0"),
        "links[0]",
        "M = 0 but the first moments",
    );
}

#[test]
fn error_tensor_not_positive_semidefinite() {
    let e = expect_error(
        &mutated("XY = 0.0", "XY = 2.0"),
        "links[0]",
        "not positive semi-definite",
    );
    assert!(e.reason.contains("eigenvalues -1.0"), "{}", e.reason);
    // Valid about the origin, not about the centre of mass: c = (1, 0, 0), M = 1 removes 1
    // from YY and ZZ.
    expect_error(
        &mutated("MX = 0.0", "MX = 1.0").replace("ZZ = 1.0", "ZZ = 0.5"),
        "links[0]",
        "not positive semi-definite",
    );
}

#[test]
fn error_tensor_triangle_inequality() {
    let e = expect_error(
        &mutated("ZZ = 1.0", "ZZ = 2.5"),
        "links[0]",
        "triangle inequality",
    );
    assert!(e.reason.contains("2.5"), "{}", e.reason);
}

#[test]
fn error_unknown_inertia_check() {
    expect_error(
        &mutated("M = 1.0", "M = 1.0\ninertia_check = \"none\""),
        "links[0].inertia_check",
        "unknown check",
    );
}

#[test]
fn error_mixed_styles() {
    expect_error(
        &mutated("mass = 2.0", "mass = 2.0\nMX = 0.2"),
        "links[1]",
        "mixes",
    );
}

#[test]
fn error_khalil_parameter_missing() {
    expect_error(
        &mutated("YZ = 0.0\n", ""),
        "links[0].YZ",
        "parameter has no value",
    );
}

#[test]
fn error_urdf_part_missing() {
    expect_error(
        &mutated("com = [0.1, 0.0, 0.0]\n", ""),
        "links[1].com",
        "missing",
    );
    expect_error(
        &mutated("com = [0.1, 0.0, 0.0]", "com = [0.1, 0.0]"),
        "links[1].com",
        "3 coordinates",
    );
}

// ---------------------------------------------------------------------------------------
// No input makes the loader panic.

fn kr500_text() -> String {
    std::fs::read_to_string(robot_file("kuka_kr500_2mt.toml")).unwrap()
}

/// Small pieces of TOML (and of non-TOML) to splice into a valid file.
const SNIPPETS: &[&str] = &[
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    ",",
    "\"",
    "'",
    "\"\"\"",
    "#",
    "\n",
    ".",
    "-",
    "nan",
    "-inf",
    "inf",
    "1e308",
    "-1e308",
    "0",
    "-0.0",
    "1",
    "\"L9\"",
    "\"-L5\"",
    "[[links]]",
    "[[frames]]",
    "[workspace]",
    "[boxes.workspace]",
    "[base_parameters]",
    "type = \"fixed\"",
    "M = -1",
    "XY = 1e200",
    "angle_unit = \"rad\"",
    "é",
    "\u{0}",
    "true",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, snippet: usize },
    Digit { at: usize, digit: u8 },
}

fn edit_strategy() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), 0..SNIPPETS.len()).prop_map(|(at, snippet)| Edit::Insert { at, snippet }),
        (any::<usize>(), 0u8..10).prop_map(|(at, digit)| Edit::Digit { at, digit }),
    ]
}

fn apply(text: &str, edit: &Edit) -> String {
    let chars: Vec<char> = text.chars().collect();
    let n = chars.len().max(1);
    let mut out = chars.clone();
    match *edit {
        Edit::Delete { at, len } => {
            let at = at % n;
            let end = (at + len).min(out.len());
            out.drain(at.min(out.len())..end);
        }
        Edit::Insert { at, snippet } => {
            let at = (at % n).min(out.len());
            let s: Vec<char> = SNIPPETS[snippet].chars().collect();
            out.splice(at..at, s);
        }
        Edit::Digit { at, digit } => {
            // Replace the at-th digit of the file.
            let digits: Vec<usize> = (0..out.len())
                .filter(|&i| out[i].is_ascii_digit())
                .collect();
            if !digits.is_empty() {
                let i = digits[at % digits.len()];
                out[i] = char::from(b'0' + digit);
            }
        }
    }
    out.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_str(&text, Path::new("random.toml"));
    }

    #[test]
    fn mutations_of_the_kr500_file_never_panic(edits in proptest::collection::vec(edit_strategy(), 1..6)) {
        let mut text = kr500_text();
        for e in &edits {
            text = apply(&text, e);
        }
        match parse_str(&text, Path::new("kr500.toml")) {
            Ok(r) => prop_assert_eq!(r.dof(), r.workspace.position.len()),
            Err(e) => prop_assert!(!e.reason.is_empty()),
        }
    }

    /// Any set of point masses is a rigid body, so its parameters must be accepted, however
    /// degenerate (one mass: zero tensor about the centre of mass; two: a rod).
    #[test]
    fn point_mass_bodies_are_accepted(
        points in proptest::collection::vec(
            (0.01f64..100.0, -2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0), 1..5),
    ) {
        let mut p = [0.0f64; 10]; // XX XY XZ YY YZ ZZ MX MY MZ M
        for &(m, x, y, z) in &points {
            p[0] += m * (y * y + z * z);
            p[1] -= m * x * y;
            p[2] -= m * x * z;
            p[3] += m * (x * x + z * z);
            p[4] -= m * y * z;
            p[5] += m * (x * x + y * y);
            p[6] += m * x;
            p[7] += m * y;
            p[8] += m * z;
            p[9] += m;
        }
        let names = ["XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M"];
        let link: String = names.iter().zip(p).map(|(k, v)| format!("{k} = {v:?}\n")).collect();
        let start = MINIMAL.find("[[links]]").unwrap();
        let text = format!(
            "{}[[links]]\n{link}\n[[links]]\n{link}",
            &MINIMAL[..start]
        );
        let r = parse(&text);
        prop_assert!(r.is_ok(), "{:?}", r.err());
    }
}
