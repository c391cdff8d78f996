//! The generator as a library: the `Builder` and the command line are one pipeline with one
//! set of defaults, and give the same bytes and the same errors.

use std::path::Path;
use std::process::Command;

use dynsimp_codegen::pipeline::Options;
use dynsimp_codegen::{Builder, Error};

mod common;
use common::scratch;

const PUMA: &str = "../robots/puma560.toml";

/// `dynsimp ARGS`: (success, stderr).
fn cli(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_dynsimp"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn builder_error(robot: &Path) -> String {
    match Builder::new(robot).cargo_metadata(false).generate_code() {
        Ok(_) => panic!("{} generated", robot.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_command_line_and_the_builder_write_the_same_bytes() {
    let out = scratch("same-bytes");
    let (ok, err) = cli(&["generate", PUMA, "--out-dir", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let files = Builder::new(PUMA)
        .cargo_metadata(false)
        .generate_code()
        .unwrap()
        .emitted
        .files;
    for (name, text) in &files.files {
        let written = std::fs::read_to_string(out.join("puma560").join(name)).unwrap();
        assert!(written == *text, "puma560/{name} differs");
    }
    assert_eq!(
        std::fs::read_to_string(out.join(&files.kernel.0)).unwrap(),
        files.kernel.1
    );
}

#[test]
fn a_urdf_or_a_missing_file_is_the_same_error_from_the_builder_and_the_command_line() {
    let dir = scratch("errors");
    for robot in [
        Path::new("../robots/ur5.urdf").to_path_buf(),
        dir.join("missing.toml"),
    ] {
        let from_builder = builder_error(&robot);
        let (ok, from_cli) = cli(&["generate", robot.to_str().unwrap(), "--out-dir", "x"]);
        assert!(!ok);
        assert!(
            from_cli.contains(&from_builder),
            "the builder says `{from_builder}`, the command line `{from_cli}`"
        );
        assert!(
            from_builder.starts_with(robot.to_str().unwrap()),
            "{from_builder}"
        );
    }
    assert!(builder_error(Path::new("../robots/ur5.urdf")).contains("acceleration limits"));
}

#[test]
fn a_threshold_out_of_range_is_an_error_of_the_option_not_of_the_robot_file() {
    let e = Builder::new(PUMA)
        .kt(1.5)
        .cargo_metadata(false)
        .generate_code()
        .unwrap_err();
    assert!(matches!(e, Error::Option { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.starts_with("option Builder::kt: 1.5 is not a fraction"),
        "{text}"
    );
    assert!(!text.contains("puma560.toml"), "{text}");
    let (ok, err) = cli(&["generate", PUMA, "--kp=-0.1", "--out-dir", "x"]);
    assert!(!ok);
    assert!(err.contains("option --kp: -0.1 is not a fraction"), "{err}");
    let (ok, err) = cli(&["simplify", PUMA, "--kt", "2"]);
    assert!(!ok);
    assert!(err.contains("option --kt: 2 is not a fraction"), "{err}");
}

#[test]
fn without_out_dir_the_builder_names_the_environment() {
    // cargo sets OUT_DIR only for packages with a build script, which this one has not
    assert!(std::env::var_os("OUT_DIR").is_none());
    let e = Builder::new(PUMA)
        .cargo_metadata(false)
        .generate()
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Environment {
                variable: "OUT_DIR",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e
        .to_string()
        .starts_with("environment variable OUT_DIR: not set"));
}

#[test]
fn one_set_of_defaults() {
    // what generate, simplify, explain and report start from, and the Builder
    let d = Options::default();
    assert_eq!((d.kt, d.kp), (0.03, 0.01));
    let help = |sub: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_dynsimp"))
            .args([sub, "--help"])
            .output()
            .unwrap();
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    for sub in ["generate", "simplify", "explain", "report"] {
        let text = help(sub);
        assert!(
            text.contains("[default: 0.03]") && text.contains("[default: 0.01]"),
            "{sub} --help: {text}"
        );
    }
}
