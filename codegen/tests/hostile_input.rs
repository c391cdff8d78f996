//! Inputs that used to crash, hang or fool the generator, each with the exit
//! code, the message and the absence of output files it must give now.

mod common;

use std::path::Path;

use common::*;

/// A two-joint robot whose mass, length and velocity limit are given (in the file's units:
/// kg, m, deg/s); everything else is ordinary.
fn two_joints(mass: &str, length: &str, velocity: &str) -> String {
    format!(
        r#"name = "two"
angle_unit = "deg"
length_unit = "m"
gravity = [0.0, 0.0, -9.81]

[[frames]]
name = "1"
type = "revolute"

[[frames]]
name = "2"
type = "revolute"
alpha = 90.0
d = {length}

[workspace]
position = [[-170, 170], [-120, 120]]
velocity = [{velocity}, 100]
acceleration = [300, 300]

[[links]]
mass = 2.0
com = [0.1, 0.0, 0.0]
inertia_com = {{ xx = 0.01, yy = 0.02, zz = 0.02 }}

[[links]]
mass = {mass}
com = [0.2, 0.0, 0.01]
inertia_com = {{ xx = 0.01, yy = 0.02, zz = 0.02 }}
"#
    )
}

/// Every command that reads a robot fails on `robot` with a message containing `expect`,
/// and `generate` and `report` leave their output directories absent.
#[track_caller]
fn rejected_everywhere(dir: &Path, robot: &Path, expect: &str) {
    let out = dir.join("out");
    let report = dir.join("report");
    let runs: [Vec<&str>; 4] = [
        vec!["model", s(robot)],
        vec!["simplify", s(robot)],
        vec!["generate", s(robot), "--out-dir", s(&out)],
        vec![
            "report",
            s(robot),
            "--out",
            s(&report),
            "--duration",
            "0.1",
            "--no-sweep",
        ],
    ];
    for args in &runs {
        let o = dynsimp(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "dynsimp {args:?}: {err}");
        let last = err.lines().last().unwrap_or("");
        assert!(
            last.starts_with("error: ") && last.contains(expect),
            "dynsimp {args:?}: {err}"
        );
        assert!(!err.contains("panicked") && !err.contains("NaN"), "{err}");
        assert!(stdout(&o).is_empty());
    }
    assert!(!out.exists(), "generate wrote {}", out.display());
    assert!(!report.exists(), "report wrote {}", report.display());
}

#[test]
fn huge_masses_are_rejected_with_their_field() {
    let dir = scratch("huge-mass");
    for mass in ["1e40", "1e308"] {
        let robot = write(&dir, "two.toml", &two_joints(mass, "0.5", "100"));
        rejected_everywhere(
            &dir,
            &robot,
            "two.toml: links[1].mass: 1e40 is beyond the largest accepted magnitude"
                .replace("1e40", mass)
                .as_str(),
        );
    }
}

#[test]
fn huge_lengths_and_velocities_are_rejected_with_their_field() {
    let dir = scratch("huge-length");
    let robot = write(&dir, "two.toml", &two_joints("1e300", "1e10", "100"));
    rejected_everywhere(&dir, &robot, "two.toml: frames[1].d: 1e10 is beyond");
    let robot = write(&dir, "two.toml", &two_joints("3.0", "0.5", "1e200"));
    rejected_everywhere(&dir, &robot, "two.toml: workspace.velocity[0]: ");
}

#[test]
fn the_largest_accepted_values_give_finite_bounds_and_a_module() {
    // at the limits (1e3 m, 1e6 kg, 1e4 rad/s ≈ 5.7e5 deg/s) everything stays finite
    let dir = scratch("at-limits");
    let robot = write(&dir, "two.toml", &two_joints("1e6", "1e3", "5.7e5"));
    let text = ok(&["simplify", s(&robot)]);
    assert!(!text.contains("inf") && !text.contains("NaN"), "{text}");
    // serde_json writes a non-finite number as null
    let json = ok(&["simplify", s(&robot), "--json"]);
    assert!(!json.contains("null"), "{json}");
    let out = dir.join("out");
    ok(&["generate", s(&robot), "--out-dir", s(&out)]);
    let code = std::fs::read_to_string(out.join("two/mod.rs")).unwrap();
    // (a non-finite constant cannot even be written: the emitter would have panicked)
    assert!(code.contains("pub const TORQUE_ERROR_BOUND"));
}

#[test]
fn too_many_joints_are_rejected_before_any_work() {
    let dir = scratch("many-joints");
    let n = dynsimp_codegen::robot::MAX_JOINTS + 1;
    let mut text = "name = \"many\"\nangle_unit = \"deg\"\nlength_unit = \"m\"\n\
                    gravity = [0.0, 0.0, -9.81]\n"
        .to_string();
    for j in 0..n {
        text += &format!("[[frames]]\nname = \"{j}\"\ntype = \"revolute\"\nalpha = 90\nd = 0.3\n");
    }
    let row = |x: &str| vec![x; n].join(", ");
    text += &format!(
        "[workspace]\nposition = [{}]\nvelocity = [{}]\nacceleration = [{}]\n",
        row("[-90, 90]"),
        row("60"),
        row("100")
    );
    for _ in 0..n {
        text += "[[links]]\nmass = 1.0\ncom = [0.1, 0, 0]\ninertia_com = { xx = 0.01, yy = 0.01, zz = 0.01 }\n";
    }
    let robot = write(&dir, "many.toml", &text);
    let start = std::time::Instant::now();
    rejected_everywhere(
        &dir,
        &robot,
        &format!(
            "many.toml: frames: {n} joints: at most {} are supported",
            n - 1
        ),
    );
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    // the advice fits a DH table: a fixed frame, not the URDF's freeze
    let e = dynsimp_codegen::robot::load(&robot).unwrap_err();
    assert!(e.reason.contains("type = \"fixed\""), "{e}");
    assert!(!e.reason.contains("[urdf]"), "{e}");
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_are_not_read() {
    let dir = scratch("fifo");
    let fifo = dir.join("robot.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let err = fails(&["model", s(&fifo)]);
    assert!(
        err.contains("robot.toml: file: not a regular file (a FIFO)"),
        "{err}"
    );
    let err = fails(&["model", "/dev/zero"]);
    assert!(
        err.contains("/dev/zero: file: not a regular file (a device)"),
        "{err}"
    );
    // the URDF a robot names, and the states of eval, are checked the same way
    let urdf = write(
        &dir,
        "r.toml",
        "name = \"r\"\nangle_unit = \"rad\"\nlength_unit = \"m\"\ngravity = [0, 0, -9.81]\n\
         [urdf]\nfile = \"robot.toml\"\n[workspace]\nacceleration = [1]\n",
    );
    let err = fails(&["model", s(&urdf)]);
    assert!(
        err.contains("r.toml: urdf.file: cannot read")
            && err.contains("not a regular file (a FIFO)"),
        "{err}"
    );
    let puma = robot_file("puma560.toml");
    let err = fails(&["eval", s(&puma), "--states", s(&fifo)]);
    assert!(err.contains("not a regular file (a FIFO)"), "{err}");
}

#[test]
fn an_oversized_input_is_rejected() {
    let dir = scratch("oversized");
    let big = dir.join("big.toml");
    let file = std::fs::File::create(&big).unwrap();
    file.set_len(dynsimp_codegen::robot::MAX_DESCRIPTION_BYTES + 1)
        .unwrap();
    let err = fails(&["model", s(&big)]);
    assert!(err.contains("beyond the limit of 16777216 bytes"), "{err}");
}

#[cfg(target_os = "linux")]
#[test]
fn a_closed_stdout_is_an_error() {
    let puma = robot_file("puma560.toml");
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "'{}' model '{}' >&-",
            env!("CARGO_BIN_EXE_dynsimp"),
            s(&puma)
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error: cannot write the output: standard output is closed"));
    // writing to /dev/null on purpose is fine
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "'{}' model '{}' > /dev/null",
            env!("CARGO_BIN_EXE_dynsimp"),
            s(&puma)
        ))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn generate_writes_every_module_or_none() {
    let dir = scratch("generate-atomic");
    let good = write(&dir, "two.toml", &two_joints("3.0", "0.5", "100"));
    let other = write(
        &dir,
        "three.toml",
        &two_joints("3.0", "0.4", "90").replace("name = \"two\"", "name = \"three\""),
    );
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "other work").unwrap();
    // the second module's folder is taken by a file: neither module is written
    std::fs::write(out.join("three"), "not a folder").unwrap();
    let err = fails(&["generate", s(&good), s(&other), "--out-dir", s(&out)]);
    assert!(
        err.contains(
            "three: cannot write the file: a file has this name, where a folder of the output goes"
        ),
        "{err}"
    );
    assert_eq!(listing(&out), ["keep.txt", "three"]);
    std::fs::remove_file(out.join("three")).unwrap();
    ok(&["generate", s(&good), s(&other), "--out-dir", s(&out)]);
    assert_eq!(listing(&out), ["keep.txt", "kernel.rs", "three", "two"]);
    assert!(listing(&out.join("two")).contains(&"mod.rs".to_string()));
}

#[test]
fn report_replaces_its_directory_as_a_whole() {
    let dir = scratch("report-atomic");
    let robot = write(&dir, "two.toml", &two_joints("3.0", "0.5", "100"));
    let out = dir.join("report");
    let args = [
        "report",
        s(&robot),
        "--out",
        s(&out),
        "--duration",
        "0.2",
        "--no-sweep",
    ];
    let o = dynsimp(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let written = listing(&out);
    assert_eq!(
        written,
        [
            "h.svg",
            "m.svg",
            "report.json",
            "report.md",
            "tau.svg",
            "top_h.svg",
            "top_m.svg",
            "top_tau.svg"
        ]
    );
    // a second run leaves exactly its own files, and no temporary names beside them
    std::fs::write(out.join("stale.svg"), "<svg/>").unwrap();
    assert!(dynsimp(&args).status.success());
    assert_eq!(listing(&out), written);
    assert_eq!(listing(&dir), ["report", "two.toml"]);
    // a directory with other work in it is not replaced
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = dynsimp(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("holds `notes.txt`, which is not part of a report"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn likely_unit_mistakes_are_warned_about_and_recorded() {
    let dir = scratch("warnings");
    let text = two_joints("3.0", "0.5", "100")
        .replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -981]")
        .replace("angle_unit = \"deg\"", "angle_unit = \"rad\"")
        .replace("alpha = 90.0", "alpha = 1.5707963267948966")
        .replace("velocity = [100, 100]", "velocity = [2, 2]")
        .replace("acceleration = [300, 300]", "acceleration = [5, 5]");
    let robot = write(&dir, "two.toml", &text);
    let o = dynsimp(&["model", s(&robot)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let gravity = "gravity: |g| = 981 m/s^2, far from 9.81 (a unit mistake?)";
    let degrees = "workspace.position[0]: [-170, 170] rad reaches beyond a turn";
    assert!(
        err.contains(&format!("warning: {}: {gravity}", s(&robot))),
        "{err}"
    );
    assert!(err.contains(degrees), "{err}");
    assert!(stdout(&o).contains(&format!("warning: {gravity}")));
    let out = dir.join("out");
    let o = dynsimp(&["generate", s(&robot), "--out-dir", s(&out)]);
    assert!(stderr(&o).contains(gravity));
    let code = std::fs::read_to_string(out.join("two/mod.rs")).unwrap();
    assert!(code.contains(&format!("// warning: {gravity}")));
    assert!(code.contains(&format!("// warning: {degrees}")));
}

#[test]
fn rust_keywords_are_not_robot_names() {
    let dir = scratch("keyword");
    for name in ["Self", "self", "crate", "async"] {
        let text = two_joints("3.0", "0.5", "100").replace("\"two\"", &format!("\"{name}\""));
        let robot = write(&dir, "k.toml", &text);
        let err = fails(&["model", s(&robot)]);
        assert!(
            err.contains(&format!(
                "k.toml: name: \"{name}\" cannot be a Rust module name"
            )),
            "{err}"
        );
    }
}

#[test]
fn a_file_name_cannot_leave_the_header_comment() {
    let dir = scratch("injection");
    let robot = write(
        &dir,
        "two\npub fn injected() {}\n.toml",
        &two_joints("3.0", "0.5", "100"),
    );
    let out = dir.join("out");
    ok(&["generate", s(&robot), "--out-dir", s(&out)]);
    let code = std::fs::read_to_string(out.join("two/mod.rs")).unwrap();
    assert!(code.contains("two\\npub fn injected() {}\\n.toml sha256"));
    assert!(!code.lines().any(|l| l.starts_with("pub fn injected")));
}

/// SIGTERM at any moment of a `generate` run leaves the output directory with every old
/// module or every new one, and no temporary file: a real signal, sent at fractions of the
/// run's own duration so that it lands in the derivation, the emission and the writing.
#[test]
fn sigterm_during_generate_leaves_the_old_modules_or_all_new_ones() {
    let dir = scratch("generate-sigterm");
    let robots = ["puma560.toml", "kuka_kr500_2mt.toml", "ur5.toml"].map(robot_file);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let mut args: Vec<String> = vec!["generate".into()];
    args.extend(robots.iter().map(|p| s(p).to_string()));
    args.extend(["--out-dir".to_string(), s(&out).to_string()]);
    let modules = ["puma560/mod.rs", "kuka_kr500_2mt/mod.rs", "ur5/mod.rs"];
    let old = |name: &str| format!("// the old {name}\n");
    let reset = || {
        for m in modules {
            std::fs::create_dir_all(out.join(m).parent().unwrap()).unwrap();
            std::fs::write(out.join(m), old(m)).unwrap();
        }
    };
    // the new modules, and how long a whole run takes here
    reset();
    let start = std::time::Instant::now();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_dynsimp"))
        .args(&args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = start.elapsed();
    let new: Vec<Vec<u8>> = modules
        .iter()
        .map(|m| std::fs::read(out.join(m)).unwrap())
        .collect();
    let mut interrupted = 0;
    for fraction in [0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.99] {
        reset();
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_dynsimp"))
            .args(&args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(whole.mul_f64(fraction));
        let _ = std::process::Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status();
        let status = child.wait().unwrap();
        if !status.success() {
            interrupted += 1;
        }
        let mut names = listing(&out);
        for m in modules {
            names.extend(listing(out.join(m).parent().unwrap()));
        }
        assert!(
            names.iter().all(|n| !n.contains("dynsimp-tmp")),
            "temporary files left at {fraction} of the run: {names:?}"
        );
        let now: Vec<Vec<u8>> = modules
            .iter()
            .map(|m| std::fs::read(out.join(m)).unwrap())
            .collect();
        let all_old = modules
            .iter()
            .zip(&now)
            .all(|(m, b)| *b == old(m).into_bytes());
        assert!(
            all_old || now == new,
            "a mix of old and new modules after SIGTERM at {fraction} of the run ({status})"
        );
        // a signal after the last rename (while exiting) may still end the process
        assert!(
            !status.success() || now == new,
            "success ({status}) without the new files"
        );
    }
    assert!(
        interrupted > 0,
        "no run was interrupted: the test sent its signals too late"
    );
}

/// Friction coefficients have a magnitude limit like every other quantity, in the robot
/// file's `[friction]` table and in a URDF's `<dynamics>`.
#[test]
fn huge_friction_is_refused_with_its_field() {
    let dir = scratch("huge-friction");
    let text = two_joints("3.0", "0.5", "100") + "\n[friction]\nFV = [1e300, 0.0]\n";
    let robot = write(&dir, "two.toml", &text);
    rejected_everywhere(
        &dir,
        &robot,
        "friction.FV[0]: 1e300 is beyond the largest accepted magnitude",
    );
    // just inside the limit is accepted
    let text = two_joints("3.0", "0.5", "100") + "\n[friction]\nFV = [1e7, 0.0]\n";
    ok(&["model", s(&write(&dir, "ok.toml", &text))]);
}
