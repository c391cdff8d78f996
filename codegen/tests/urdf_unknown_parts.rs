//! What the URDF reader does with names it does not know, and errors that name the fix:
//! content of real robot descriptions the dynamics does not need (an `<origin>` directly in
//! a `<link>`, a vendor's `<limit command_effort>`) imports with a note and gives the robot
//! the same file without it gives; near misses of a name the reader uses (`<orgin>`,
//! `lowr`, `dampnig`) are errors naming that name; `[urdf] strict = true` refuses every
//! unknown name. The friction a `<dynamics>` gives is noted; a wrong count of ranges names
//! the chain's joints and the `freeze` or `tip` line that fits them.

mod common;

use common::*;
use dynsimp_codegen::robot::{load, NoteKind, Robot, RobotError};

/// A three-joint arm (revolute, revolute, prismatic) and a gripper finger on the path to
/// the tip, as many public descriptions are built.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="slide">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="2" effort="50"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="30"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="fore"/>
    <child link="slide"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" velocity="0.5" effort="100"/>
  </joint>
  <joint name="finger_joint" type="prismatic">
    <parent link="slide"/>
    <child link="finger"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.1" effort="10"/>
  </joint>
</robot>
"#;

/// The robot TOML naming `arm.urdf`, with `urdf` lines added to its `[urdf]` table.
fn toml(urdf: &str, acceleration: &str) -> String {
    format!(
        "name = \"arm\"\nangle_unit = \"rad\"\nlength_unit = \"m\"\ngravity = [0.0, 0.0, -9.81]\n\
         [urdf]\nfile = \"arm.urdf\"\n{urdf}\n[workspace]\nacceleration = {acceleration}\n"
    )
}

const FOUR: &str = "[5, 5, 1, 1]";

fn load_with(urdf_text: &str, toml_text: &str) -> Result<Robot, RobotError> {
    let dir = scratch("unknown-parts");
    write(&dir, "arm.urdf", urdf_text);
    load(&write(&dir, "arm.toml", toml_text))
}

/// `ARM` with `from` replaced by `to` (once, and it must be there).
fn edited(from: &str, to: &str) -> String {
    assert!(ARM.contains(from), "the test edits {from:?}");
    ARM.replacen(from, to, 1)
}

fn ignored(robot: &Robot) -> Vec<(String, String)> {
    robot
        .notes
        .iter()
        .filter(|n| n.kind == NoteKind::Ignored)
        .map(|n| (n.field.clone(), n.text.clone()))
        .collect()
}

/// The chain (frames, inertials, box, friction) of two robots is the same.
fn same_chain(a: &Robot, b: &Robot) {
    assert_eq!(a.frames, b.frames);
    assert_eq!(a.inertials, b.inertials);
    assert_eq!(a.workspace, b.workspace);
    assert_eq!(a.friction, b.friction);
}

#[test]
fn content_the_dynamics_does_not_need_imports_with_a_note() {
    let clean = load_with(ARM, &toml("", FOUR)).expect("the clean arm");
    assert!(ignored(&clean).is_empty(), "{:?}", clean.notes);
    // an <origin> directly in a <link> (urdfdom ignores it), a vendor attribute on <limit>,
    // an attribute on <robot> and an element the format does not define at the top level
    let text = edited(
        "<link name=\"fore\">",
        "<link name=\"fore\">\n    <origin xyz=\"1 2 3\" rpy=\"0 0 1\"/>",
    )
    .replacen(
        "velocity=\"2\" effort=\"30\"/>",
        "velocity=\"2\" effort=\"30\" command_effort=\"25\"/>",
        1,
    )
    .replacen(
        "<robot name=\"arm\">",
        "<robot name=\"arm\" generator=\"onshape-to-robot\">\n  <ros2_control name=\"hw\"/>",
        1,
    );
    let robot = load_with(&text, &toml("", FOUR)).expect("imports");
    same_chain(&robot, &clean);
    let fields: Vec<String> = ignored(&robot).into_iter().map(|(f, _)| f).collect();
    assert_eq!(
        fields,
        [
            "robot.generator",
            "robot.ros2_control",
            "link[fore].origin",
            "joint[elbow].limit.command_effort"
        ]
    );
    let (_, text) = &ignored(&robot)[2];
    assert!(
        text.contains("unknown element <origin> in <link>"),
        "{text}"
    );
    assert!(text.contains("urdf.strict = true"), "{text}");
    assert!(text.contains("(line 13)"), "{text}");
}

#[test]
fn strict_makes_every_unknown_name_an_error() {
    let origin_in_link = edited(
        "<link name=\"fore\">",
        "<link name=\"fore\">\n    <origin xyz=\"1 2 3\"/>",
    );
    let e = load_with(&origin_in_link, &toml("strict = true", FOUR)).unwrap_err();
    assert!(e.file.ends_with("arm.urdf"), "{e}");
    assert_eq!(e.field, "link[fore].origin", "{e}");
    assert!(
        e.reason
            .contains("<link> contains inertial, visual, collision"),
        "{e}"
    );
    let vendor = edited("effort=\"30\"/>", "effort=\"30\" command_effort=\"25\"/>");
    let e = load_with(&vendor, &toml("strict = true", FOUR)).unwrap_err();
    assert_eq!(e.field, "joint[elbow].limit.command_effort", "{e}");
    // the clean file is strict-clean
    load_with(ARM, &toml("strict = true", FOUR)).expect("nothing unknown");
}

#[test]
fn near_misses_stay_errors_that_name_the_known_name() {
    let cases = [
        // (from, to, field, the name meant)
        (
            "<origin xyz=\"0 0 0.4\"",
            "<orgin xyz=\"0 0 0.4\"",
            "joint[elbow].orgin",
            "origin",
        ),
        (
            "<origin xyz=\"0 0 0.4\"",
            "<Origin xyz=\"0 0 0.4\"",
            "joint[elbow].Origin",
            "origin",
        ),
        (
            "<limit lower=\"-0.1\"",
            "<limit lowr=\"-0.1\"",
            "joint[extend].limit.lowr",
            "lower",
        ),
        (
            "<axis xyz=\"0 1 0\"/>\n    <limit lower=\"-2\"",
            "<axis xzy=\"0 1 0\"/>\n    <limit lower=\"-2\"",
            "joint[elbow].axis.xzy",
            "xyz",
        ),
        (
            "<mass value=\"2\"/>",
            "<mass valeu=\"2\"/>",
            "link[fore].inertial.mass.valeu",
            "value",
        ),
        (
            "<inertia ixx=\"0.01\"",
            "<inertai ixx=\"0.01\"",
            "link[fore].inertial.inertai",
            "inertia",
        ),
    ];
    for (from, to, field, meant) in cases {
        let text = edited(from, to);
        for strict in ["", "strict = true"] {
            let e = load_with(&text, &toml(strict, FOUR)).unwrap_err();
            assert!(e.file.ends_with("arm.urdf"), "{e}");
            assert_eq!(e.field, field, "{e}");
            assert!(
                e.reason.contains(&format!("did you mean `{meant}`?")),
                "{e}"
            );
        }
    }
}

#[test]
fn misspelled_dynamics_is_an_error_not_zero_damping() {
    // `dampnig` used to be skipped: the joint had no damping and no one was told
    let with_damping = edited(
        "<limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/>",
        "<limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/>\n    \
         <dynamics damping=\"0.7\" friction=\"1.5\"/>",
    );
    for (from, to, field, meant) in [
        (
            "damping=\"0.7\"",
            "dampnig=\"0.7\"",
            "joint[shoulder].dynamics.dampnig",
            "damping",
        ),
        (
            "friction=\"1.5\"",
            "frcition=\"1.5\"",
            "joint[shoulder].dynamics.frcition",
            "friction",
        ),
        (
            "<dynamics damping",
            "<dynamic damping",
            "joint[shoulder].dynamic",
            "dynamics",
        ),
    ] {
        let text = with_damping.replacen(from, to, 1);
        assert_ne!(text, with_damping);
        let e = load_with(&text, &toml("", FOUR)).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(
            e.reason.contains(&format!("did you mean `{meant}`?")),
            "{e}"
        );
    }
}

#[test]
fn friction_from_dynamics_is_noted_with_how_to_remove_it() {
    let text = edited(
        "<limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/>",
        "<limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/>\n    \
         <dynamics damping=\"0.7\" friction=\"1.5\"/>",
    );
    let robot = load_with(&text, &toml("", FOUR)).unwrap();
    assert_eq!(robot.friction[0].viscous, 0.7);
    assert_eq!(robot.friction[0].coulomb, 1.5);
    assert!(robot.models_friction());
    let note = robot
        .notes
        .iter()
        .find(|n| n.field == "joint[shoulder].dynamics")
        .expect("a note on the friction read");
    assert!(
        note.text.contains("damping = 0.7 as the viscous FV"),
        "{note}"
    );
    assert!(
        note.text.contains("friction = 1.5 as the Coulomb FS"),
        "{note}"
    );
    assert!(note.text.contains("[friction]"), "{note}");
    // what the note says removes them: zeros in [friction]
    let zeros = toml("", FOUR) + "[friction]\nFV = [0, 0, 0, 0]\nFS = [0, 0, 0, 0]\n";
    let robot = load_with(&text, &zeros).unwrap();
    assert!(!robot.models_friction(), "{:?}", robot.friction);
    // a <dynamics> of zeros is no friction and no note
    let zero = edited(
        "effort=\"50\"/>",
        "effort=\"50\"/>\n    <dynamics damping=\"0\"/>",
    );
    let robot = load_with(&zero, &toml("", FOUR)).unwrap();
    assert!(robot.notes.iter().all(|n| !n.field.contains("dynamics")));
}

#[test]
fn a_range_count_that_misses_a_gripper_names_the_chain_and_the_fix() {
    let three = "[5, 5, 1]";
    let e = load_with(ARM, &toml("", three)).unwrap_err();
    assert!(e.file.ends_with("arm.toml"), "{e}");
    assert_eq!(e.field, "workspace.acceleration");
    assert!(e.reason.contains("3 ranges given, expected 4"), "{e}");
    assert!(
        e.reason
            .contains("root -> tip: shoulder, elbow, extend, finger_joint"),
        "{e}"
    );
    assert!(e.reason.contains("freeze = [\"finger_joint\"]"), "{e}");
    assert!(e.reason.contains("tip = \"slide\""), "{e}");
    // the suggested lines make the ranges fit: the same three-joint arm, with the finger's
    // mass on the last body or without it
    let frozen = load_with(ARM, &toml("freeze = [\"finger_joint\"]", three)).expect("freeze");
    let short = load_with(
        ARM,
        &toml("freeze = [\"finger_joint\"]\ntip = \"slide\"", three),
    )
    .expect("tip");
    assert_eq!(frozen.dof(), 3);
    assert_eq!(short.dof(), 3);
    assert_eq!(frozen.workspace, short.workspace);
    // a position list of the wrong length gets the same advice
    let e = load_with(
        ARM,
        &toml("", FOUR).replace(
            "[workspace]\n",
            "[workspace]\nposition = [[-1, 1], [-1, 1], [-0.1, 0.1]]\n",
        ),
    )
    .unwrap_err();
    assert_eq!(e.field, "workspace.position");
    assert!(e.reason.contains("freeze = [\"finger_joint\"]"), "{e}");
}

#[test]
fn a_misspelled_or_miscased_frozen_joint_or_tip_gets_a_did_you_mean() {
    for (given, meant) in [
        ("Finger_Joint", "finger_joint"),
        ("fingerjoint", "finger_joint"),
    ] {
        let e = load_with(ARM, &toml(&format!("freeze = [\"{given}\"]"), "[5, 5, 1]")).unwrap_err();
        assert_eq!(e.field, format!("urdf.freeze[{given}]"), "{e}");
        assert!(
            e.reason.contains(&format!("did you mean `{meant}`?")),
            "{e}"
        );
    }
    let e = load_with(ARM, &toml("freeze = [\"wrist\"]", FOUR)).unwrap_err();
    assert!(!e.reason.contains("did you mean"), "{e}");
    let e = load_with(ARM, &toml("tip = \"Slide\"", "[5, 5, 1]")).unwrap_err();
    assert_eq!(e.field, "urdf.tip");
    assert!(e.reason.contains("did you mean `slide`?"), "{e}");
}

#[test]
fn model_lists_the_notes_and_the_friction_parameters_that_join_the_base_parameters() {
    let dir = scratch("model-notes");
    let text = edited(
        "<link name=\"fore\">",
        "<link name=\"fore\">\n    <origin xyz=\"1 2 3\"/>",
    )
    .replacen(
        "effort=\"50\"/>",
        "effort=\"50\"/>\n    <dynamics damping=\"0.7\"/>",
        1,
    );
    write(&dir, "arm.urdf", &text);
    let robot = write(&dir, "arm.toml", &toml("", FOUR));
    let out = ok(&["model", s(&robot)]);
    assert!(
        out.contains("ignored: link[fore].origin: unknown element <origin>"),
        "{out}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&ok(&["model", s(&robot), "--json"])).unwrap();
    let notes = json["notes"].as_array().unwrap();
    assert!(
        notes
            .iter()
            .any(|n| n["kind"] == "ignored" && n["field"] == "link[fore].origin"),
        "{notes:?}"
    );
    // the library's counts: FV, FS, OFF of each of the 4 joints join the base parameters
    let (_, base) = dynsimp_codegen::pipeline::load_base_model(&robot).unwrap();
    assert_eq!(base.friction.len(), 12);
    let n = base.params.len();
    assert!(
        out.contains(&format!(
            "friction parameters (12; FV, FS, OFF of each joint, SI): they join the {n} base \
             parameters, so the regressor has {} columns",
            n + 12
        )),
        "{out}"
    );
    assert!(out.contains("FV1 = 0.7"), "{out}");
    assert_eq!(json["friction_parameters"]["FV1"], 0.7);
    assert_eq!(json["regressor_columns"], n + 12);
}
