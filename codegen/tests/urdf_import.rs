//! URDF import: the KR500 written as URDF is the KR500 of its DH file; a chain with every
//! URDF feature (fixed joints before, between and after the moving ones, a fixed side
//! branch, rotated origins and inertials, axes along ±x, ±y and a general one, prismatic and
//! continuous joints) against a direct computation from the URDF's own semantics; and one
//! test per error case.

mod common;
use common::scratch;

use std::path::{Path, PathBuf};

use common::{random_state, reference, relative_difference};
use dynsimp_codegen::model::Model;
use dynsimp_codegen::params::base_model;
use dynsimp_codegen::robot::{
    load, load_urdf, parse_str, Elementary, Inertials, JointKind, Range, Robot, RobotError,
};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use rand::rngs::StdRng;
use rand::SeedableRng;

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

fn standard_values(robot: &Robot) -> Vec<f64> {
    let Inertials::Standard(links) = &robot.inertials else {
        panic!("standard parameters expected")
    };
    links.iter().flat_map(|l| l.as_array()).collect()
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn flat_ref(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    (0..n * n).map(|k| m[(k / n, k % n)]).collect()
}

// ---------------------------------------------------------------------------------------
// The KR500 as URDF.

#[test]
fn kr500_urdf_gives_the_m_and_h_of_its_dh_file() {
    let dh = load(&robots().join("kuka_kr500_2mt.toml")).unwrap();
    let urdf = load(&robots().join("kuka_kr500_2mt_urdf.toml")).unwrap();
    assert_eq!(urdf.dof(), 6);
    assert!(urdf.frames.iter().all(|f| f.dh.is_none()));
    assert_eq!(urdf.frames.last().unwrap().kind, JointKind::Fixed);
    let (md, mu) = (Model::derive(&dh).unwrap(), Model::derive(&urdf).unwrap());
    let (vd, vu) = (standard_values(&dh), standard_values(&urdf));
    let (ed, eu) = (md.evaluator(), mu.evaluator());
    let mut rng = StdRng::seed_from_u64(500);
    for _ in 0..1000 {
        let (q, qd, _) = random_state(&dh, &mut rng);
        let (m1, h1) = ed.eval(&q, &qd, &vd);
        let (m2, h2) = eu.eval(&q, &qd, &vu);
        let err = relative_difference(&flat(&m1), &flat(&m2)).max(relative_difference(&h1, &h2));
        assert!(err < 1e-9, "relative difference {err:e} at q = {q:?}");
    }
    // the same workspace (Table II, in rad in the URDF)
    for (a, b) in dh.workspace.position.iter().zip(&urdf.workspace.position) {
        assert!((a.lo - b.lo).abs() < 1e-9 && (a.hi - b.hi).abs() < 1e-9);
    }
    // exact geometry: no round-off term, so the same number of terms everywhere
    let bd = base_model(&dh, md).unwrap();
    let bu = base_model(&urdf, mu).unwrap();
    assert_eq!(bd.params.len(), 36);
    assert_eq!(bu.params.len(), bd.params.len());
    let counts = |b: &dynsimp_codegen::params::BaseModel| -> Vec<usize> {
        b.model.components().iter().map(|(_, p)| p.len()).collect()
    };
    assert_eq!(counts(&bd), counts(&bu));
    // the rank analysis alone (URDF) finds the parameters Khalil's rules find (DH)
    for (a, b) in bd.params.iter().zip(&bu.params) {
        assert_eq!(a.name, b.name);
        assert!(
            (a.value - b.value).abs() < 1e-9 * a.value.abs().max(1.0),
            "{}",
            a.name
        );
    }
}

// ---------------------------------------------------------------------------------------
// Every URDF feature against the URDF's own semantics.

#[derive(Clone)]
struct J {
    name: &'static str,
    kind: &'static str,
    parent: &'static str,
    child: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
}

/// An inertial: origin xyz, rpy, mass, `ixx ixy ixz iyy iyz izz`.
type Inertial = ([f64; 3], [f64; 3], f64, [f64; 6]);

#[derive(Clone)]
struct L {
    name: &'static str,
    inertial: Option<Inertial>,
}

fn v3(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn urdf_text(links: &[L], joints: &[J]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"test-arm\">\n");
    for l in links {
        match &l.inertial {
            None => s.push_str(&format!("  <link name=\"{}\"/>\n", l.name)),
            Some((xyz, rpy, m, i)) => s.push_str(&format!(
                "  <link name=\"{}\">\n    <inertial>\n      <origin xyz=\"{}\" rpy=\"{}\"/>\n      \
                 <mass value=\"{m}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" \
                 iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n    <visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n  </link>\n",
                l.name,
                v3(xyz),
                v3(rpy),
                i[0],
                i[1],
                i[2],
                i[3],
                i[4],
                i[5]
            )),
        }
    }
    for j in joints {
        s.push_str(&format!(
            "  <joint name=\"{}\" type=\"{}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    \
             <origin xyz=\"{}\" rpy=\"{}\"/>\n    <axis xyz=\"{}\"/>\n",
            j.name,
            j.kind,
            j.parent,
            j.child,
            v3(&j.xyz),
            v3(&j.rpy),
            v3(&j.axis)
        ));
        match j.kind {
            "revolute" => {
                s.push_str("    <limit lower=\"-2\" upper=\"2.5\" velocity=\"3\" effort=\"10\"/>\n")
            }
            "prismatic" => s.push_str(
                "    <limit lower=\"-0.3\" upper=\"0.4\" velocity=\"0.5\" effort=\"10\"/>\n",
            ),
            "continuous" => s.push_str("    <limit velocity=\"4\" effort=\"10\"/>\n"),
            _ => {}
        }
        s.push_str("  </joint>\n");
    }
    s.push_str("  <material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/></material>\n</robot>\n");
    s
}

#[allow(clippy::approx_constant)] // 1.5708 on purpose: URDF files write π/2 so
fn features() -> (Vec<L>, Vec<J>) {
    let body = |xyz: [f64; 3], rpy: [f64; 3], m: f64, i: [f64; 6]| Some((xyz, rpy, m, i));
    let links = vec![
        L {
            name: "base",
            inertial: body(
                [0.0, 0.0, 0.1],
                [0.0; 3],
                20.0,
                [1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            ),
        },
        L {
            name: "mount",
            inertial: None,
        },
        L {
            name: "l1",
            inertial: body(
                [0.05, -0.02, 0.15],
                [0.2, -0.4, 0.7],
                6.0,
                [0.09, 0.01, -0.005, 0.08, 0.002, 0.05],
            ),
        },
        L {
            name: "l2",
            inertial: None,
        },
        L {
            name: "l2b",
            inertial: body(
                [0.2, 0.01, -0.03],
                [0.0, std::f64::consts::FRAC_PI_2, 0.0],
                4.0,
                [0.02, 0.0, 0.001, 0.12, 0.0, 0.11],
            ),
        },
        L {
            name: "camera",
            inertial: body(
                [0.0, 0.03, 0.0],
                [0.5, 0.0, 0.0],
                0.4,
                [0.001, 0.0, 0.0, 0.002, 0.0, 0.0025],
            ),
        },
        L {
            name: "l3",
            inertial: body(
                [-0.1, 0.0, 0.02],
                [0.0, 0.0, 0.3],
                2.5,
                [0.004, 0.0005, 0.0, 0.03, 0.0, 0.031],
            ),
        },
        L {
            name: "l4",
            inertial: body(
                [0.01, 0.02, 0.05],
                [0.1, 0.2, 0.3],
                1.2,
                [0.003, 0.0, 0.0004, 0.0025, 0.0001, 0.002],
            ),
        },
        L {
            name: "tool",
            inertial: body(
                [0.0, 0.0, 0.04],
                [0.0; 3],
                0.8,
                [0.0008, 0.0, 0.0, 0.0008, 0.0, 0.0004],
            ),
        },
        L {
            name: "tcp",
            inertial: None,
        },
    ];
    let j = |name, kind, parent, child, xyz, rpy, axis| J {
        name,
        kind,
        parent,
        child,
        xyz,
        rpy,
        axis,
    };
    let joints = vec![
        j(
            "to_mount",
            "fixed",
            "base",
            "mount",
            [0.1, 0.2, 0.3],
            [0.1, 0.2, 0.3],
            [1.0, 0.0, 0.0],
        ),
        j(
            "j1",
            "revolute",
            "mount",
            "l1",
            [0.0, 0.0, 0.4],
            [0.0, 0.0, 0.3],
            [0.0, 0.0, 1.0],
        ),
        // a quarter turn as URDF files often write it, and an axis along y
        j(
            "j2",
            "revolute",
            "l1",
            "l2",
            [0.1, 0.0, 0.2],
            [1.5708, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        j(
            "to_l2b",
            "fixed",
            "l2",
            "l2b",
            [0.3, 0.0, 0.0],
            [0.2, -0.1, 0.4],
            [1.0, 0.0, 0.0],
        ),
        j(
            "to_camera",
            "fixed",
            "l2",
            "camera",
            [0.1, 0.1, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ),
        j(
            "j3",
            "prismatic",
            "l2b",
            "l3",
            [0.0, 0.1, 0.0],
            [0.0; 3],
            [-1.0, 0.0, 0.0],
        ),
        j(
            "j4",
            "continuous",
            "l3",
            "l4",
            [0.05, 0.05, 0.2],
            [0.3, 0.2, 0.1],
            [0.3, -0.4, 0.866],
        ),
        j(
            "to_tool",
            "fixed",
            "l4",
            "tool",
            [0.0, 0.0, 0.1],
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        j(
            "to_tcp",
            "fixed",
            "tool",
            "tcp",
            [0.0, 0.02, 0.08],
            [0.0, std::f64::consts::PI, 0.0],
            [1.0, 0.0, 0.0],
        ),
    ];
    (links, joints)
}

const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

thread_local! {
    /// Whether [`direct`] reads angles within 1e-5 of a quarter turn as the quarter turn,
    /// as the importer does by default (`snap_quarter_turns`).
    static SNAP: std::cell::Cell<bool> = const { std::cell::Cell::new(true) };
}

fn rpy_rotation(rpy: &[f64; 3]) -> Matrix3<f64> {
    // as the importer documents: within 1e-5 rad of a quarter turn is the quarter turn
    let snap = |x: f64| {
        let k = (x / std::f64::consts::FRAC_PI_2).round();
        if SNAP.get() && (x - k * std::f64::consts::FRAC_PI_2).abs() < 1e-5 {
            k * std::f64::consts::FRAC_PI_2
        } else {
            x
        }
    };
    // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    Rotation3::from_euler_angles(snap(rpy[0]), snap(rpy[1]), snap(rpy[2])).into_inner()
}

/// `M(q)` and the gravity torques `G(q)` straight from the URDF's semantics (child frame =
/// parent · origin · motion about/along the axis), by the Jacobians of every link's centre
/// of mass: `M = Σ m JvᵀJv + JωᵀIJω`, `G = −Σ m Jvᵀ g`. Shares nothing with the importer.
fn direct(links: &[L], joints: &[J], q: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let moving: Vec<&J> = joints.iter().filter(|j| j.kind != "fixed").collect();
    let n = moving.len();
    // world pose of every link, and for each link the joints (index, world axis, origin)
    // above it
    type Above = Vec<(usize, Vector3<f64>, Vector3<f64>, bool)>;
    let mut pose: Vec<(&str, Matrix3<f64>, Vector3<f64>, Above)> =
        vec![("base", Matrix3::identity(), Vector3::zeros(), Vec::new())];
    let mut pending: Vec<&J> = joints.iter().collect();
    while !pending.is_empty() {
        let k = pending
            .iter()
            .position(|j| pose.iter().any(|p| p.0 == j.parent))
            .expect("tree");
        let j = pending.remove(k);
        let (_, r, p, above) = pose.iter().find(|p| p.0 == j.parent).unwrap().clone();
        let r_o = r * rpy_rotation(&j.rpy);
        let p_o = p + r * Vector3::from(j.xyz);
        let axis = Vector3::from(j.axis).normalize();
        let world_axis = r_o * axis;
        let mut above = above;
        let (r_c, p_c) = match j.kind {
            "fixed" => (r_o, p_o),
            kind => {
                let i = moving.iter().position(|m| m.name == j.name).unwrap();
                above.push((i, world_axis, p_o, kind == "prismatic"));
                if kind == "prismatic" {
                    (r_o, p_o + world_axis * q[i])
                } else {
                    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(axis), q[i]);
                    (r_o * rot.into_inner(), p_o)
                }
            }
        };
        pose.push((j.child, r_c, p_c, above));
    }
    let mut m = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    for l in links {
        let Some((xyz, rpy, mass, i)) = &l.inertial else {
            continue;
        };
        let (_, r, p, above) = pose.iter().find(|p| p.0 == l.name).unwrap();
        if above.is_empty() {
            continue; // the fixed base
        }
        let r_i = r * rpy_rotation(rpy);
        let c = p + r * Vector3::from(*xyz);
        let inertia = Matrix3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5]);
        let i_w = r_i * inertia * r_i.transpose();
        let mut jv = DMatrix::zeros(3, n);
        let mut jw = DMatrix::zeros(3, n);
        for (k, z, o, prismatic) in above {
            let (v, w) = if *prismatic {
                (*z, Vector3::zeros())
            } else {
                (z.cross(&(c - o)), *z)
            };
            jv.fixed_view_mut::<3, 1>(0, *k).copy_from(&v);
            jw.fixed_view_mut::<3, 1>(0, *k).copy_from(&w);
        }
        let i_w = DMatrix::from_iterator(3, 3, i_w.iter().copied());
        m += *mass * jv.transpose() * &jv + jw.transpose() * i_w * &jw;
        let gv = DVector::from_column_slice(&GRAVITY);
        g -= *mass * jv.transpose() * gv;
    }
    (m, g)
}

fn write_robot(dir: &Path, urdf: &str, extra: &str) -> PathBuf {
    std::fs::write(dir.join("arm.urdf"), urdf).unwrap();
    let toml = format!(
        "name = \"test_arm\"\nangle_unit = \"rad\"\nlength_unit = \"m\"\ngravity = [0.0, 0.0, -9.81]\n\
         {extra}\n"
    );
    let path = dir.join("arm.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

const URDF_OK: &str =
    "[urdf]\nfile = \"arm.urdf\"\ntip = \"tcp\"\n\n[workspace]\nacceleration = [5, 5, 1, 5]\n";

#[test]
fn every_urdf_feature_matches_the_urdf_semantics() {
    let (links, joints) = features();
    let dir = scratch("features");
    let robot = load(&write_robot(&dir, &urdf_text(&links, &joints), URDF_OK)).unwrap();
    assert_eq!(robot.dof(), 4);
    let kinds: Vec<JointKind> = robot.frames.iter().map(|f| f.kind).collect();
    use JointKind::*;
    assert_eq!(kinds, [Revolute, Revolute, Prismatic, Revolute, Fixed]);
    assert_eq!(robot.frames[4].name, "tcp");
    // limits: revolute, prismatic, continuous (one turn), velocities
    let ws = &robot.workspace;
    assert_eq!(ws.position[0], Range { lo: -2.0, hi: 2.5 });
    assert_eq!(ws.position[2], Range { lo: -0.3, hi: 0.4 });
    assert_eq!(
        ws.position[3],
        Range {
            lo: -std::f64::consts::PI,
            hi: std::f64::consts::PI
        }
    );
    assert_eq!(ws.velocity[3], Range { lo: -4.0, hi: 4.0 });
    assert_eq!(ws.acceleration[2], Range { lo: -1.0, hi: 1.0 });
    // 1.5708 is taken as the quarter turn it means
    let j2 = &robot.frames[1].placement;
    assert!(
        j2.contains(&Elementary::RotX(dynsimp_codegen::robot::Constant::number(
            std::f64::consts::FRAC_PI_2
        )))
    );

    let model = Model::derive(&robot).unwrap();
    let evaluator = model.evaluator();
    let values = standard_values(&robot);
    let mut rng = StdRng::seed_from_u64(44);
    for _ in 0..300 {
        let (q, qd, _) = random_state(&robot, &mut rng);
        let (m_direct, g_direct) = direct(&links, &joints, &q);
        let m_ref = reference::crba(&robot, &q);
        let g_ref = reference::gravity_vector(&robot, &q);
        let err = relative_difference(&flat_ref(&m_direct), &flat_ref(&m_ref))
            .max(relative_difference(g_direct.as_slice(), g_ref.as_slice()));
        assert!(
            err < 1e-9,
            "importer vs URDF semantics: {err:e} at q = {q:?}"
        );
        // and the symbolic model of the imported robot is the reference's
        let (m, h) = evaluator.eval(&q, &qd, &values);
        let h_ref = reference::h_vector(&robot, &q, &qd);
        let err = relative_difference(&flat(&m), &flat_ref(&m_ref))
            .max(relative_difference(&h, h_ref.as_slice()));
        assert!(err < 1e-9, "symbolic vs reference: {err:e}");
    }
    // the base parameters of a chain without DH rows: rank analysis alone
    let base = base_model(&robot, model).unwrap();
    assert!(base.params.len() < 4 * 10);
}

#[test]
fn load_urdf_takes_the_accelerations_as_an_argument() {
    let (links, joints) = features();
    let dir = scratch("load_urdf");
    let path = dir.join("arm.urdf");
    std::fs::write(&path, urdf_text(&links, &joints)).unwrap();
    let acc = vec![Range { lo: -5.0, hi: 5.0 }; 4];
    let robot = load_urdf(&path, Some("tcp"), &acc).unwrap();
    assert_eq!(robot.name, "test_arm");
    assert_eq!(robot.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(robot.workspace.acceleration, acc);
    // the same robot as through the TOML
    let toml = write_robot(&dir, &urdf_text(&links, &joints), URDF_OK);
    let via_toml = load(&toml).unwrap();
    assert_eq!(robot.frames, via_toml.frames);
    assert_eq!(robot.inertials, via_toml.inertials);
    let e = load_urdf(&path, Some("tcp"), &acc[..3]).unwrap_err();
    assert_eq!(e.field, "acceleration");
    // `load` explains what a bare URDF lacks
    let e = load(&path).unwrap_err();
    assert!(e.reason.contains("load_urdf"), "{e}");
}

#[test]
fn the_only_leaf_is_the_default_tip_and_positions_may_be_overridden() {
    let (links, mut joints) = features();
    joints.retain(|j| j.name != "to_camera");
    let links: Vec<L> = links.into_iter().filter(|l| l.name != "camera").collect();
    let dir = scratch("default_tip");
    let extra = "[urdf]\nfile = \"arm.urdf\"\n\n[workspace]\nangle_unit = \"deg\"\n\
                 position = [[-90, 90], [-45, 45], [-0.1, 0.1], [-180, 180]]\nacceleration = [5, 5, 1, 5]\n";
    let robot = load(&write_robot(&dir, &urdf_text(&links, &joints), extra)).unwrap();
    assert_eq!(robot.frames.last().unwrap().name, "tcp");
    let p = &robot.workspace.position;
    assert_eq!(
        p[0],
        Range {
            lo: -std::f64::consts::FRAC_PI_2,
            hi: std::f64::consts::FRAC_PI_2
        }
    );
    assert_eq!(p[2], Range { lo: -0.1, hi: 0.1 });
    // velocities still from the URDF
    assert_eq!(robot.workspace.velocity[0], Range { lo: -3.0, hi: 3.0 });
}

// ---------------------------------------------------------------------------------------
// Errors: one test per case, each naming the file, the field and the reason.

fn error_with(urdf: &str, extra: &str) -> RobotError {
    let dir = scratch(&format!("error_{:x}", fxhash(urdf, extra)));
    load(&write_robot(&dir, urdf, extra)).expect_err("an error")
}

fn fxhash(a: &str, b: &str) -> u64 {
    a.bytes()
        .chain(b.bytes())
        .fold(0xcbf2_9ce4_8422_2325u64, |h, x| {
            (h ^ u64::from(x)).wrapping_mul(0x100_0000_01b3)
        })
}

fn expect(e: &RobotError, file_ends: &str, field: &str, reason: &str) {
    assert!(
        e.file.to_string_lossy().ends_with(file_ends),
        "file {} (want …{file_ends}): {e}",
        e.file.display()
    );
    assert_eq!(e.field, field, "{e}");
    assert!(
        e.reason.contains(reason),
        "reason {:?} lacks {reason:?}",
        e.reason
    );
}

fn features_urdf() -> String {
    let (links, joints) = features();
    urdf_text(&links, &joints)
}

#[test]
fn error_malformed_xml_names_the_line() {
    let text = features_urdf().replacen("<link name=\"mount\"/>", "<link name=\"mount\">", 1);
    let e = error_with(&text, URDF_OK);
    expect(&e, "arm.urdf", &e.field.clone(), "malformed XML");
    assert!(e.field.starts_with("line "), "{e}");
}

#[test]
fn error_floating_joint() {
    let text = features_urdf().replacen("type=\"prismatic\"", "type=\"floating\"", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j3].type",
        "floating joint is not supported",
    );
}

#[test]
fn error_planar_joint() {
    let text = features_urdf().replacen("type=\"continuous\"", "type=\"planar\"", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j4].type",
        "planar joint is not supported",
    );
}

#[test]
fn error_unknown_joint_type() {
    let text = features_urdf().replacen("type=\"continuous\"", "type=\"spherical\"", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j4].type",
        "unknown joint type",
    );
}

#[test]
fn error_unknown_tip() {
    let extra = URDF_OK.replace("tip = \"tcp\"", "tip = \"flange\"");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "urdf.tip",
        "unknown tip `flange`",
    );
}

#[test]
fn error_several_leaves_and_no_tip() {
    let extra = URDF_OK.replace("tip = \"tcp\"\n", "");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "urdf.tip",
        "leaves (camera, tcp)",
    );
}

#[test]
fn error_branch_with_a_moving_joint() {
    let text = features_urdf().replacen(
        "<joint name=\"to_camera\" type=\"fixed\"",
        "<joint name=\"to_camera\" type=\"continuous\"",
        1,
    );
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[to_camera]",
        "not on the chain from the root",
    );
}

#[test]
fn error_tip_beyond_which_a_joint_moves() {
    // the tip `l3`: the continuous joint j4 beyond it moves a part the chain cannot carry
    let extra = URDF_OK.replace("tip = \"tcp\"", "tip = \"l3\"");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.urdf",
        "joint[j4]",
        "not on the chain from the root",
    );
}

#[test]
fn error_tip_not_reached_by_a_moving_joint() {
    let extra = URDF_OK.replace("tip = \"tcp\"", "tip = \"mount\"");
    let e = error_with(&features_urdf(), &extra);
    // j1 is beyond the tip, so it is reported first
    expect(&e, "arm.urdf", "joint[j1]", "not on the chain");
}

#[test]
fn error_missing_inertial_on_a_moving_link() {
    let (mut links, joints) = features();
    for l in &mut links {
        if l.name == "l3" {
            l.inertial = None;
        }
    }
    let e = error_with(&urdf_text(&links, &joints), URDF_OK);
    expect(&e, "arm.urdf", "link[l3].inertial", "moved by joint `j3`");
}

#[test]
fn error_missing_mass_in_an_inertial() {
    let text = features_urdf().replacen("<mass value=\"6\"/>", "", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "link[l1].inertial.mass",
        "no <mass>",
    );
}

#[test]
fn error_inertia_of_no_rigid_body() {
    let text = features_urdf().replacen("ixx=\"0.09\"", "ixx=\"0.9\"", 1);
    let e = error_with(&text, URDF_OK);
    expect(
        &e,
        "arm.urdf",
        "link[l1].inertial.inertia",
        "triangle inequality",
    );
    // unless the robot file says the values are identified ones
    let extra = URDF_OK.replace(
        "tip = \"tcp\"\n",
        "tip = \"tcp\"\ninertia_check = { l1 = \"psd\" }\n",
    );
    let dir = scratch("psd");
    assert!(load(&write_robot(&dir, &text, &extra)).is_ok());
}

#[test]
fn error_inertia_check_of_an_unknown_link() {
    let extra = URDF_OK.replace(
        "tip = \"tcp\"\n",
        "tip = \"tcp\"\ninertia_check = { l9 = \"psd\" }\n",
    );
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "urdf.inertia_check.l9",
        "no link `l9`",
    );
}

#[test]
fn error_mimic_joint() {
    let text = features_urdf().replacen(
        "<axis xyz=\"0.3 -0.4 0.866\"/>",
        "<axis xyz=\"0.3 -0.4 0.866\"/><mimic joint=\"j1\"/>",
        1,
    );
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j4].mimic",
        "mimic joint",
    );
}

#[test]
fn error_zero_axis() {
    let text = features_urdf().replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j2].axis",
        "zero vector",
    );
}

#[test]
fn error_malformed_number() {
    let text = features_urdf().replacen("xyz=\"0 0 0.4\"", "xyz=\"0 0 0,4\"", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j1].origin.xyz",
        "not a number",
    );
    let text = features_urdf().replacen("xyz=\"0 0 0.4\"", "xyz=\"0 0.4\"", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j1].origin.xyz",
        "three numbers",
    );
}

#[test]
fn error_joint_to_an_unknown_link() {
    let text = features_urdf().replacen("<child link=\"l3\"/>", "<child link=\"l33\"/>", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j3].child",
        "no link named `l33`",
    );
}

#[test]
fn error_two_trees() {
    let text = features_urdf().replacen(
        "<link name=\"tcp\"/>",
        "<link name=\"tcp\"/>\n  <link name=\"loose\"/>",
        1,
    );
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "robot",
        "do not form one tree",
    );
}

#[test]
fn error_xacro_file() {
    let text = features_urdf().replacen(
        "<robot name=\"test-arm\">",
        "<robot name=\"test-arm\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <xacro:property name=\"a\" value=\"1\"/>",
        1,
    );
    expect(&error_with(&text, URDF_OK), "arm.urdf", "robot", "xacro");
}

#[test]
fn error_no_velocity_limit() {
    let text = features_urdf().replacen("<limit velocity=\"4\" effort=\"10\"/>", "", 1);
    let e = error_with(&text, URDF_OK);
    expect(&e, "arm.toml", "workspace.velocity", "no velocity limit");
}

#[test]
fn error_missing_urdf_file() {
    let extra = URDF_OK.replace("arm.urdf", "nowhere.urdf");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "urdf.file",
        "cannot read",
    );
}

#[test]
fn error_urdf_and_frames() {
    let extra = format!("{URDF_OK}\n[[frames]]\nname = \"1\"\ntype = \"revolute\"\n");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "frames",
        "either [[frames]]",
    );
}

#[test]
fn error_missing_accelerations() {
    let extra = URDF_OK.replace("acceleration = [5, 5, 1, 5]\n", "");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "workspace.acceleration",
        "missing field",
    );
}

#[test]
fn error_wrong_number_of_accelerations() {
    let extra = URDF_OK.replace("[5, 5, 1, 5]", "[5, 5, 1]");
    expect(
        &error_with(&features_urdf(), &extra),
        "arm.toml",
        "workspace.acceleration",
        "expected 4",
    );
}

#[test]
fn parse_str_resolves_the_urdf_beside_the_file() {
    let dir = scratch("parse_str");
    write_robot(&dir, &features_urdf(), URDF_OK);
    let text = std::fs::read_to_string(dir.join("arm.toml")).unwrap();
    let robot = parse_str(&text, &dir.join("arm.toml")).unwrap();
    assert_eq!(robot.dof(), 4);
    let inputs = dynsimp_codegen::robot::inputs(&dir.join("arm.toml")).unwrap();
    assert_eq!(inputs, [dir.join("arm.toml"), dir.join("arm.urdf")]);
}

// ---------------------------------------------------------------------------------------
// Nothing silent: misspellings inside the elements that are read, placeholder
// limits, whole field paths, and a reader linear in the number of links.

#[test]
fn error_misspelled_element_in_a_joint() {
    // `<orgin>` used to leave the joint's origin at identity
    let text = features_urdf().replacen("<origin xyz=\"0 0 0.4\"", "<orgin xyz=\"0 0 0.4\"", 1);
    assert_ne!(text, features_urdf(), "the test edits the URDF");
    let e = error_with(&text, URDF_OK);
    assert!(
        e.field.starts_with("joint[") && e.field.ends_with("].orgin"),
        "{e}"
    );
    expect(
        &e,
        "arm.urdf",
        &e.field.clone(),
        "unknown element <orgin> in <joint>",
    );
    assert!(
        e.reason.contains("origin, parent, child, axis, limit"),
        "{e}"
    );
}

#[test]
fn error_misspelled_limit_attribute() {
    // `lowr` used to make the lower limit 0: a box without the negative angles
    let text = features_urdf().replacen("<limit lower=\"-2\"", "<limit lowr=\"-2\"", 1);
    let e = error_with(&text, URDF_OK);
    expect(
        &e,
        "arm.urdf",
        "joint[j1].limit.lowr",
        "unknown attribute `lowr` of <limit>: did you mean `lower`?",
    );
    assert!(e.reason.contains("lower, upper, velocity, effort"), "{e}");
}

#[test]
fn error_misspelled_axis_attribute_and_whole_paths() {
    // `xzy` used to leave the axis at its default, x
    let text = features_urdf().replacen("<axis xyz=\"0 1 0\"/>", "<axis xzy=\"0 1 0\"/>", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j2].axis.xzy",
        "unknown attribute `xzy` of <axis>: did you mean `xyz`?",
    );
    let text = features_urdf().replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 one 0\"/>", 1);
    expect(
        &error_with(&text, URDF_OK),
        "arm.urdf",
        "joint[j2].axis.xyz",
        "\"one\" is not a number",
    );
}

#[test]
fn error_misspelled_inertial_parts() {
    let text = features_urdf().replacen("<mass value=", "<mass valeu=", 1);
    let e = error_with(&text, URDF_OK);
    assert!(e.field.ends_with(".inertial.mass.valeu"), "{e}");
    let text = features_urdf().replacen("<inertial>", "<inertial><inertias/>", 1);
    let e = error_with(&text, URDF_OK);
    assert!(e.field.ends_with(".inertial.inertias"), "{e}");
    expect(
        &e,
        "arm.urdf",
        &e.field.clone(),
        "unknown element <inertias> in <inertial>: did you mean `inertia`?",
    );
    // a name that is no near miss is noted and ignored, or refused when strict
    let text = features_urdf().replacen("<inertial>", "<inertial><centre/>", 1);
    let robot = load(&write_robot(&scratch("centre"), &text, URDF_OK)).expect("noted");
    assert!(
        robot
            .notes
            .iter()
            .any(|n| n.field.ends_with(".inertial.centre")),
        "{:?}",
        robot.notes
    );
    let strict = URDF_OK.replace("tip = \"tcp\"", "tip = \"tcp\"\nstrict = true");
    let e = error_with(&text, &strict);
    expect(
        &e,
        "arm.urdf",
        &e.field.clone(),
        "unknown element <centre> in <inertial>",
    );
    // what is not read stays ignored, misspelled or not
    let text = features_urdf().replacen("<box size=", "<bx sise=", 1);
    load(&write_robot(&scratch("ignored_visual"), &text, URDF_OK)).expect("visuals are not read");
}

#[test]
fn error_placeholder_zero_limits() {
    // lower = upper = velocity = 0 used to give a one-point box
    let text = features_urdf().replacen(
        "<limit lower=\"-2\" upper=\"2.5\" velocity=\"3\"",
        "<limit lower=\"0\" upper=\"0\" velocity=\"3\"",
        1,
    );
    let e = error_with(&text, URDF_OK);
    expect(
        &e,
        "arm.toml",
        "workspace.position",
        "lower = upper = 0 (placeholder limits?)",
    );
    assert!(e.reason.contains("j1") && e.reason.contains("give the position ranges here"));
    let text = features_urdf().replacen("velocity=\"3\"", "velocity=\"0\"", 1);
    let e = error_with(&text, URDF_OK);
    expect(&e, "arm.toml", "workspace.velocity", "the velocity limit 0");
    // the robot file's own ranges are the fix
    let fixed = URDF_OK.replace(
        "[workspace]\n",
        "[workspace]\nposition = [[-2, 2], [-2, 2], [-0.3, 0.4], [-3, 3]]\n\
         velocity = [3, 3, 0.5, 4]\n",
    );
    load(&write_robot(&scratch("placeholder_fixed"), &text, &fixed)).expect("the file's ranges");
}

#[test]
fn the_reader_is_linear_in_the_number_of_links() {
    // one moving joint, then 100 000 links fixed to each other: used to take over 120 s
    let n = 100_000;
    let mut text = String::from("<robot name=\"long\">\n<link name=\"base\"/>\n");
    let inertial = "<inertial><mass value=\"0.001\"/><inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" \
                    iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>";
    for i in 0..n {
        // an inertial on every 1000th link keeps the file below the input limit
        let body = if i % 1000 == 0 { inertial } else { "" };
        text += &format!("<link name=\"l{i}\">{body}</link>\n");
    }
    text += "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"l0\"/>\
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\"/></joint>\n";
    for i in 1..n {
        text += &format!(
            "<joint name=\"f{i}\" type=\"fixed\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0.00001 0 0\"/></joint>\n",
            i - 1
        );
    }
    text += "</robot>\n";
    let dir = scratch("linear");
    let extra = "[urdf]\nfile = \"arm.urdf\"\n[workspace]\nacceleration = [1]\n";
    let start = std::time::Instant::now();
    let robot = load(&write_robot(&dir, &text, extra)).expect("a long URDF loads");
    let took = start.elapsed();
    assert_eq!(robot.dof(), 1);
    let Inertials::Standard(links) = &robot.inertials else {
        panic!()
    };
    assert!(
        (links[0].m - 0.001 * (n / 1000) as f64).abs() < 1e-9,
        "{}",
        links[0].m
    );
    assert!(took.as_secs_f64() < 10.0, "{took:?} for {n} links");
}

// ---------------------------------------------------------------------------------------
// Freezing and locking joints: a torso lift, a left arm with a mimic gripper, a right arm.

/// `tests/data/two_arms_gripper.urdf`: the chain is the left arm (l1, l2, l3 to `tcp`); the
/// torso lift, the gripper (finger_r mimics finger_l) and the right arm are made rigid by
/// `tests/data/two_arms_gripper.toml`.
fn two_arms() -> (Vec<L>, Vec<J>) {
    let body = |name: &'static str, m: f64, c: [f64; 3]| L {
        name,
        inertial: Some((
            c,
            [0.2, -0.1, 0.3],
            m,
            [0.02, 0.001, -0.002, 0.03, 0.0015, 0.025],
        )),
    };
    let links = vec![
        L {
            name: "base",
            inertial: None,
        },
        body("torso", 20.0, [0.0, 0.0, 0.2]),
        body("lift", 8.0, [0.01, 0.0, 0.05]),
        body("l1", 3.0, [0.0, 0.02, 0.07]),
        body("l2", 2.5, [0.15, 0.0, 0.01]),
        body("l3", 1.5, [0.05, 0.01, 0.0]),
        L {
            name: "tcp",
            inertial: None,
        },
        body("finger_l", 0.1, [0.02, 0.0, 0.0]),
        body("finger_r", 0.1, [0.02, 0.0, 0.0]),
        body("r1", 3.0, [0.0, -0.02, 0.07]),
        body("r2", 2.5, [0.0, 0.0, 0.2]),
    ];
    let j = |name, kind, parent, child, xyz, rpy, axis| J {
        name,
        kind,
        parent,
        child,
        xyz,
        rpy,
        axis,
    };
    let z = [0.0, 0.0, 1.0];
    let joints = vec![
        j(
            "torso_fixed",
            "fixed",
            "base",
            "torso",
            [0.0, 0.0, 0.3],
            [0.0; 3],
            z,
        ),
        j(
            "torso_lift",
            "prismatic",
            "torso",
            "lift",
            [0.0, 0.0, 0.5],
            [0.0; 3],
            z,
        ),
        j(
            "l1",
            "revolute",
            "lift",
            "l1",
            [0.0, 0.2, 0.1],
            [0.3, 0.0, 0.0],
            z,
        ),
        j(
            "l2",
            "revolute",
            "l1",
            "l2",
            [0.0, 0.0, 0.15],
            [0.0; 3],
            [0.0, 1.0, 0.0],
        ),
        j(
            "l3",
            "revolute",
            "l2",
            "l3",
            [0.3, 0.0, 0.0],
            [0.0, 0.0, 0.4],
            [0.0, 1.0, 0.0],
        ),
        j(
            "tcp_joint",
            "fixed",
            "l3",
            "tcp",
            [0.1, 0.0, 0.0],
            [0.0; 3],
            z,
        ),
        j(
            "finger_l",
            "prismatic",
            "l3",
            "finger_l",
            [0.12, 0.01, 0.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
        ),
        j(
            "finger_r",
            "prismatic",
            "l3",
            "finger_r",
            [0.12, -0.01, 0.0],
            [0.0; 3],
            [0.0, -1.0, 0.0],
        ),
        j(
            "r1",
            "revolute",
            "lift",
            "r1",
            [0.0, -0.2, 0.1],
            [-0.3, 0.0, 0.0],
            z,
        ),
        j(
            "r2",
            "revolute",
            "r1",
            "r2",
            [0.0, 0.0, 0.15],
            [0.0; 3],
            [1.0, 0.0, 0.0],
        ),
    ];
    (links, joints)
}

fn two_arms_urdf() -> String {
    let (links, joints) = two_arms();
    urdf_text(&links, &joints).replacen(
        "<child link=\"finger_r\"/>",
        "<child link=\"finger_r\"/>\n    <mimic joint=\"finger_l\" multiplier=\"-1\" offset=\"0.01\"/>",
        1,
    )
}

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

#[test]
fn frozen_gripper_and_second_arm_equal_the_locked_full_tree() {
    let text = two_arms_urdf();
    // the checked-in file (which bench/pinocchio reads) is this test's URDF; rewrite it with
    // `DYNSIMP_WRITE_TEST_DATA=1 cargo test --release -p dynsimp-codegen --test urdf_import`
    if std::env::var_os("DYNSIMP_WRITE_TEST_DATA").is_some() {
        std::fs::write(data().join("two_arms_gripper.urdf"), &text).unwrap();
    }
    let file = std::fs::read_to_string(data().join("two_arms_gripper.urdf")).unwrap();
    assert_eq!(file, text, "tests/data/two_arms_gripper.urdf is stale");
    let robot = load(&data().join("two_arms_gripper.toml")).expect("frozen joints import");
    assert_eq!(robot.dof(), 3);
    let names: Vec<&str> = robot.joints().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["l1", "l2", "l3"]);
    // the locks of the TOML (torso_lift = 0.1 m, finger_l = 0.02 m, r1 = 0.7 rad), and the
    // mimic finger at -1 * 0.02 + 0.01
    let (links, joints) = two_arms();
    let moving: Vec<&J> = joints.iter().filter(|j| j.kind != "fixed").collect();
    let lock = |name: &str| match name {
        "torso_lift" => 0.1,
        "finger_l" => 0.02,
        "finger_r" => -0.01,
        "r1" => 0.7,
        _ => 0.0,
    };
    let chain: Vec<usize> = ["l1", "l2", "l3"]
        .iter()
        .map(|n| moving.iter().position(|j| j.name == *n).unwrap())
        .collect();
    let model = Model::derive(&robot).unwrap();
    let evaluator = model.evaluator();
    let values = standard_values(&robot);
    let mut rng = StdRng::seed_from_u64(18);
    for _ in 0..200 {
        let (q, qd, _) = random_state(&robot, &mut rng);
        // the full tree with every other joint at its lock position
        let mut full: Vec<f64> = moving.iter().map(|j| lock(j.name)).collect();
        for (k, &i) in chain.iter().enumerate() {
            full[i] = q[k];
        }
        let (m_full, g_full) = direct(&links, &joints, &full);
        let m_direct = DMatrix::from_fn(3, 3, |a, b| m_full[(chain[a], chain[b])]);
        let g_direct: Vec<f64> = chain.iter().map(|&i| g_full[i]).collect();
        let m_ref = reference::crba(&robot, &q);
        let g_ref = reference::gravity_vector(&robot, &q);
        let err = relative_difference(&flat_ref(&m_direct), &flat_ref(&m_ref))
            .max(relative_difference(&g_direct, g_ref.as_slice()));
        assert!(
            err < 1e-9,
            "frozen import vs locked tree: {err:e} at q = {q:?}"
        );
        let (m, h) = evaluator.eval(&q, &qd, &values);
        let h_ref = reference::h_vector(&robot, &q, &qd);
        let err = relative_difference(&flat(&m), &flat_ref(&m_ref))
            .max(relative_difference(&h, h_ref.as_slice()));
        assert!(err < 1e-9, "symbolic vs reference: {err:e}");
    }
}

#[test]
fn error_lists_every_moving_joint_off_the_chain_with_the_line_to_add() {
    let extra = "[urdf]\nfile = \"arm.urdf\"\ntip = \"tcp\"\nlock = { torso_lift = 0.1 }\n\
                 [workspace]\nacceleration = [5, 5, 5]\n";
    let e = error_with(&two_arms_urdf(), extra);
    expect(
        &e,
        "arm.urdf",
        "joint[finger_l]",
        "4 moving joint(s) not on the chain",
    );
    assert!(
        e.reason
            .contains("`freeze = [\"finger_l\", \"finger_r\", \"r1\", \"r2\"]`"),
        "{e}"
    );
    // the line it says, added, is the fix
    let fixed = extra.replace(
        "lock = {",
        "freeze = [\"finger_l\", \"finger_r\", \"r1\", \"r2\"]\nlock = {",
    );
    let dir = scratch("freeze_fix");
    let robot = load(&write_robot(&dir, &two_arms_urdf(), &fixed)).expect("the fix works");
    assert_eq!(robot.dof(), 3);
}

#[test]
fn error_mimic_joint_with_a_moving_leader_or_unknown_frozen_joint() {
    let base = "[urdf]\nfile = \"arm.urdf\"\ntip = \"tcp\"\n\
                [workspace]\nacceleration = [5, 5, 5]\n";
    let with =
        |freeze: &str| base.replace("tip = \"tcp\"\n", &format!("tip = \"tcp\"\n{freeze}\n"));
    // the gripper frozen without its leader
    let e = error_with(
        &two_arms_urdf(),
        &with("freeze = [\"torso_lift\", \"finger_r\", \"r1\", \"r2\"]"),
    );
    assert!(e.reason.contains("`finger_l` (line"), "{e}");
    let e = error_with(
        &two_arms_urdf(),
        &with("freeze = [\"torso_lift\", \"finger_r\", \"r1\", \"r2\", \"nope\"]"),
    );
    expect(&e, "arm.toml", "urdf.freeze[nope]", "has no joint `nope`");
    let e = error_with(&two_arms_urdf(), &with("freeze = [\"tcp_joint\"]"));
    expect(
        &e,
        "arm.toml",
        "urdf.freeze[tcp_joint]",
        "already fixed in the URDF",
    );
}

#[test]
fn snapping_is_reported_and_off_keeps_the_urdf_as_written() {
    let (links, joints) = features();
    let text = urdf_text(&links, &joints);
    let on = load(&write_robot(&scratch("snap_on"), &text, URDF_OK)).unwrap();
    let snapped: Vec<String> = on.notes.iter().map(|n| n.to_string()).collect();
    assert!(
        snapped.iter().any(|n| n.starts_with("adjusted: joint[j2].origin.rpy[0]: 1.5708 taken as the quarter turn 1.5707963267948966")),
        "{snapped:?}"
    );
    let off_toml = URDF_OK.replace(
        "tip = \"tcp\"\n",
        "tip = \"tcp\"\nsnap_quarter_turns = false\n",
    );
    let off = load(&write_robot(&scratch("snap_off"), &text, &off_toml)).unwrap();
    assert!(
        off.notes.iter().all(|n| !n.text.contains("quarter turn")),
        "{:?}",
        off.notes
    );
    let mut rng = StdRng::seed_from_u64(1857);
    let mut largest_snap_effect = 0.0f64;
    SNAP.set(false);
    for _ in 0..100 {
        let (q, _, _) = random_state(&off, &mut rng);
        let (m_direct, g_direct) = direct(&links, &joints, &q);
        let exact =
            relative_difference(&flat_ref(&m_direct), &flat_ref(&reference::crba(&off, &q))).max(
                relative_difference(
                    g_direct.as_slice(),
                    reference::gravity_vector(&off, &q).as_slice(),
                ),
            );
        assert!(
            exact < 1e-9,
            "snapping off vs the URDF as written: {exact:e}"
        );
        let snapped =
            relative_difference(&flat_ref(&m_direct), &flat_ref(&reference::crba(&on, &q))).max(
                relative_difference(
                    g_direct.as_slice(),
                    reference::gravity_vector(&on, &q).as_slice(),
                ),
            );
        largest_snap_effect = largest_snap_effect.max(snapped);
    }
    SNAP.set(true);
    // 1.5708 is 3.7e-6 from pi/2: snapping changes the model by about that, relatively
    assert!(largest_snap_effect > 1e-7, "{largest_snap_effect:e}");
}

/// A URDF handed over without a robot file has the same options as `[urdf]`: locks (the
/// two-arm robot equals its TOML import), snapping off (the URDF as written, no snapping
/// note), an unknown joint to lock named in the error, and the plausibility warnings.
#[test]
fn a_bare_urdf_takes_every_option_of_the_urdf_table() {
    use dynsimp_codegen::robot::{load_urdf_with, UrdfOptions};
    let acc = vec![Range { lo: -5.0, hi: 5.0 }; 3];
    let lock: std::collections::BTreeMap<String, f64> = [
        ("finger_r", 0.0),
        ("r2", 0.0),
        ("torso_lift", 0.1),
        ("finger_l", 0.02),
        ("r1", 0.7),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let path = data().join("two_arms_gripper.urdf");
    let options = UrdfOptions {
        tip: Some("tcp"),
        acceleration: &acc,
        lock: lock.clone(),
        ..UrdfOptions::default()
    };
    let bare = load_urdf_with(&path, &options).expect("the frozen URDF imports");
    let via_toml = load(&data().join("two_arms_gripper.toml")).unwrap();
    assert_eq!(bare.frames, via_toml.frames);
    assert_eq!(bare.inertials, via_toml.inertials);
    assert_eq!(bare.workspace.position, via_toml.workspace.position);

    // without the locks the second arm is off the chain, and the error says what to lock
    let e = load_urdf_with(
        &path,
        &UrdfOptions {
            tip: Some("tcp"),
            acceleration: &acc,
            ..UrdfOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("freeze"), "{e}");
    let mut typo = lock.clone();
    typo.insert("r9".to_string(), 0.0);
    let e = load_urdf_with(
        &path,
        &UrdfOptions {
            lock: typo,
            ..options.clone()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("r9"), "{e}");

    // snapping: on by default and reported, off keeps the file as written
    let (links, joints) = features();
    let dir = scratch("bare_snap");
    let arm = dir.join("arm.urdf");
    std::fs::write(&arm, urdf_text(&links, &joints)).unwrap();
    let acc4 = vec![Range { lo: -5.0, hi: 5.0 }; 4];
    let snap = |on: bool| {
        load_urdf_with(
            &arm,
            &UrdfOptions {
                tip: Some("tcp"),
                acceleration: &acc4,
                snap_quarter_turns: on,
                ..UrdfOptions::default()
            },
        )
        .unwrap()
    };
    let (on, off) = (snap(true), snap(false));
    assert!(
        on.notes.iter().any(|n| n.text.contains("quarter turn")),
        "{:?}",
        on.notes
    );
    assert!(
        off.notes.iter().all(|n| !n.text.contains("quarter turn")),
        "{:?}",
        off.notes
    );
    assert_ne!(on.frames, off.frames);
    let via_toml_off = load(&write_robot(
        &dir,
        &urdf_text(&links, &joints),
        &URDF_OK.replace(
            "tip = \"tcp\"\n",
            "tip = \"tcp\"\nsnap_quarter_turns = false\n",
        ),
    ))
    .unwrap();
    assert_eq!(off.frames, via_toml_off.frames);

    // plausibility: a 50 m link is worth a warning, as through a robot file
    let mut long = joints.clone();
    let j = long
        .iter_mut()
        .find(|j| j.kind == "revolute")
        .expect("a revolute joint");
    j.xyz = [0.0, 0.0, 50.0];
    std::fs::write(&arm, urdf_text(&links, &long)).unwrap();
    let warned = snap(true);
    assert!(
        warned.notes.iter().any(|n| n.text.contains("50")),
        "no plausibility warning: {:?}",
        warned.notes
    );
}

/// `[base_parameters]` replaces a URDF's `<dynamics>`: a `[friction]` table next to it would
/// be dropped, so it is an error naming the table.
#[test]
fn error_friction_next_to_base_parameters_on_a_urdf_robot() {
    let extra =
        format!("{URDF_OK}\n[base_parameters]\nZZ1R = 1.0\n\n[friction]\nFV = [1, 1, 1, 1]\n");
    let e = error_with(&features_urdf(), &extra);
    expect(
        &e,
        "arm.toml",
        "friction",
        "not allowed next to [base_parameters]",
    );
    // without [friction] the same file is not refused for friction
    let dir = scratch("base_parameters_alone");
    let extra = format!("{URDF_OK}\n[base_parameters]\nZZ1R = 1.0\n");
    let loaded = load(&write_robot(&dir, &features_urdf(), &extra));
    assert!(
        loaded.as_ref().err().is_none_or(|e| e.field != "friction"),
        "{loaded:?}"
    );
}

/// The `[urdf]` table of the two-arm robot with `lock` set to `locks`.
fn two_arms_toml(locks: &str) -> String {
    format!(
        "[urdf]\nfile = \"arm.urdf\"\ntip = \"tcp\"\nfreeze = [\"finger_r\", \"r2\"]\n\
         lock = {{ {locks} }}\n[workspace]\nacceleration = [5, 5, 5]\n"
    )
}

/// A mimic of a mimic is frozen at its mimic position: `finger_r` mimicking `finger_l`
/// (`-1 * finger_l + 0.01`), itself mimicking `r1` (`0.05 * r1`), with `r1` locked at 0.7,
/// gives the model of the fingers locked explicitly at 0.035 and -0.025 (no mimic at all).
#[test]
fn a_mimic_chain_freezes_at_its_mimic_positions() {
    let chained = two_arms_urdf().replacen(
        "<child link=\"finger_l\"/>",
        "<child link=\"finger_l\"/>\n    <mimic joint=\"r1\" multiplier=\"0.05\" offset=\"0\"/>",
        1,
    );
    let toml = |locks: &str| two_arms_toml(locks).replace("[\"finger_r\", \"r2\"]", "[\"r2\"]");
    let a = load(&write_robot(
        &scratch("mimic_chain"),
        &chained,
        &toml("torso_lift = 0.1, r1 = 0.7, finger_l = 0, finger_r = 0"),
    ))
    .unwrap();
    let (links, joints) = two_arms();
    let plain = urdf_text(&links, &joints);
    let explicit = |l: f64, r: f64| {
        let locks = format!("torso_lift = 0.1, r1 = 0.7, finger_l = {l}, finger_r = {r}");
        let dir = scratch(&format!("mimic_explicit_{}", (l * 1e3) as i64));
        load(&write_robot(&dir, &plain, &toml(&locks))).unwrap()
    };
    let b = explicit(0.035, -0.025);
    // the leader's own lock value (0) instead of its mimic position gives another model
    let c = explicit(0.0, 0.01);
    let mut rng = StdRng::seed_from_u64(5);
    let mut apart = 0.0_f64;
    for _ in 0..20 {
        let (q, _, _) = random_state(&a, &mut rng);
        let (ma, mb) = (reference::crba(&a, &q), reference::crba(&b, &q));
        let (ga, gb) = (
            reference::gravity_vector(&a, &q),
            reference::gravity_vector(&b, &q),
        );
        let e = relative_difference(&flat_ref(&ma), &flat_ref(&mb))
            .max(relative_difference(ga.as_slice(), gb.as_slice()));
        assert!(e < 1e-12, "mimic chain vs explicit locks: {e:e}");
        let mc = reference::crba(&c, &q);
        apart = apart.max(relative_difference(&flat_ref(&ma), &flat_ref(&mc)));
    }
    assert!(
        apart > 1e-6,
        "the fingers' positions should change M: {apart:e}"
    );
}

#[test]
fn error_mimic_cycles_and_locks_beyond_the_limits() {
    let locks = "torso_lift = 0.1, finger_l = 0.02, r1 = 0.7";
    let own = two_arms_urdf().replacen("<mimic joint=\"finger_l\"", "<mimic joint=\"finger_r\"", 1);
    let e = error_with(&own, &two_arms_toml(locks));
    expect(&e, "arm.toml", "urdf.freeze[finger_r]", "mimics itself");
    let cycle = two_arms_urdf().replacen(
        "<child link=\"finger_l\"/>",
        "<child link=\"finger_l\"/>\n    <mimic joint=\"finger_r\"/>",
        1,
    );
    let e = error_with(
        &cycle,
        &two_arms_toml("torso_lift = 0.1, finger_l = 0, r1 = 0.7"),
    );
    assert!(e.reason.contains("form a cycle"), "{e}");
    // the prismatic finger's limits are [-0.3, 0.4] m, the revolute r1's [-2, 2.5] rad
    let e = error_with(
        &two_arms_urdf(),
        &two_arms_toml("torso_lift = 0.1, finger_l = 0.5, r1 = 0.7"),
    );
    expect(
        &e,
        "arm.toml",
        "urdf.lock.finger_l",
        "outside its limits [-0.3, 0.4]",
    );
    let e = error_with(
        &two_arms_urdf(),
        &two_arms_toml("torso_lift = 0.1, finger_l = 0.02, r1 = -2.5"),
    );
    expect(
        &e,
        "arm.toml",
        "urdf.lock.r1",
        "outside its limits [-2, 2.5]",
    );
    // a mimic's own position is checked too: finger_l at 0.4 puts finger_r at -0.39 < -0.3
    let e = error_with(
        &two_arms_urdf(),
        &two_arms_toml("torso_lift = 0.1, finger_l = 0.4, r1 = 0.7"),
    );
    assert!(
        e.to_string().contains("finger_r") && e.reason.contains("outside"),
        "{e}"
    );
}
