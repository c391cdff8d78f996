//! The root package's `build.rs`: a robot file with an error fails the build with that
//! error's message (file, field, reason) and leaves no output behind.
//!
//! Its logic is tested in-process (the file is included as a module); the whole thing — cargo
//! running it as a build script and failing — on a throw-away crate whose `build` is this
//! `build.rs`, with a broken robot in its `robots/`.

#[path = "../build.rs"]
#[allow(dead_code)]
mod build_script;
mod common;

use common::scratch;

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn puma560() -> String {
    std::fs::read_to_string(root().join("robots/puma560.toml")).unwrap()
}

/// The PUMA with frame 2's `r` naming a length the file does not define.
fn broken_puma560() -> String {
    let text = puma560();
    assert!(text.contains("r = \"D2\""));
    text.replacen("r = \"D2\"", "r = \"D9\"", 1)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn writes_every_robot_and_the_index() {
    let dir = scratch("good");
    let (robots, out) = (dir.join("robots"), dir.join("out"));
    std::fs::create_dir_all(&robots).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(robots.join("puma560.toml"), puma560()).unwrap();
    std::fs::write(robots.join("notes.txt"), "not a robot").unwrap();
    build_script::run(&robots, &out).expect("generation succeeds");
    assert_eq!(files_in(&out), ["puma560.rs", "robots.rs"]);
    let index = std::fs::read_to_string(out.join("robots.rs")).unwrap();
    assert!(index.contains("pub mod puma560 {"), "{index}");
    assert!(
        index.contains(r#"include!(concat!(env!("OUT_DIR"), "/puma560.rs"));"#),
        "{index}"
    );
}

#[test]
fn a_broken_robot_fails_with_its_message_and_writes_nothing() {
    let dir = scratch("broken");
    let (robots, out) = (dir.join("robots"), dir.join("out"));
    std::fs::create_dir_all(&robots).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    // a good robot sorted first: its module must not be written either
    std::fs::write(robots.join("a_good.toml"), puma560()).unwrap();
    std::fs::write(robots.join("b_broken.toml"), broken_puma560()).unwrap();
    let err = match build_script::run(&robots, &out) {
        Ok(_) => panic!("a broken robot file was accepted"),
        Err(e) => e,
    };
    assert!(err.contains("b_broken.toml"), "the file is named: {err}");
    assert!(err.contains("frames[1].r"), "the field is named: {err}");
    assert!(
        err.contains("D9") && err.contains("[lengths]"),
        "the reason is given: {err}"
    );
    assert!(
        files_in(&out).is_empty(),
        "nothing written: {:?}",
        files_in(&out)
    );
}

#[test]
fn two_files_with_one_robot_name_are_refused() {
    let dir = scratch("duplicate");
    let (robots, out) = (dir.join("robots"), dir.join("out"));
    std::fs::create_dir_all(&robots).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(robots.join("one.toml"), puma560()).unwrap();
    std::fs::write(robots.join("two.toml"), puma560()).unwrap();
    let err = build_script::run(&robots, &out).expect_err("refused");
    assert!(
        err.contains("two.toml") && err.contains("one.toml") && err.contains("puma560"),
        "{err}"
    );
    assert!(files_in(&out).is_empty());
}

#[test]
fn no_robot_is_an_error() {
    let dir = scratch("empty");
    let (robots, out) = (dir.join("robots"), dir.join("out"));
    std::fs::create_dir_all(&robots).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let err = build_script::run(&robots, &out).expect_err("refused");
    assert!(err.contains("no robot description"), "{err}");
}

/// Cargo runs `build.rs` on a crate whose `robots/` holds a broken file: the build fails,
/// cargo shows the message, and the build script's `OUT_DIR` holds no module.
#[test]
fn cargo_build_fails_with_the_message() {
    let dir = scratch("crate");
    let manifest = format!(
        r#"# written by tests/build_script.rs
[package]
name = "broken-robot"
version = "0.0.0"
edition = "2021"
publish = false
build = {build:?}

[lib]
path = "lib.rs"

[build-dependencies]
dynsimp-codegen = {{ path = {codegen:?}, default-features = false }}

# the build script runs the generator unoptimised (cargo's default), which compiles fastest:
# this build only has to generate one PUMA and fail on the second file
[profile.release]
debug = false

[workspace]
"#,
        build = root().join("build.rs").display().to_string(),
        codegen = root().join("codegen").display().to_string(),
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    std::fs::write(dir.join("lib.rs"), "#![no_std]\n").unwrap();
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::write(dir.join("robots/a_good.toml"), puma560()).unwrap();
    std::fs::write(dir.join("robots/b_broken.toml"), broken_puma560()).unwrap();

    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("build_script/target");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args(["build", "--release", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .expect("cargo runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "the build succeeded:\n{stderr}");
    let expected = "error: robots/b_broken.toml: frames[1].r: \"D9\" is not in [lengths]";
    assert!(
        stderr.contains(expected),
        "`{expected}` not in cargo's output:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");

    // the build script's OUT_DIR(s) of this crate hold no module
    let build = target.join("release/build");
    for entry in std::fs::read_dir(&build).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("broken-robot-") && path.join("out").is_dir() {
            let left = files_in(&path.join("out"));
            assert!(left.is_empty(), "{}: {left:?} left behind", path.display());
        }
    }
}
