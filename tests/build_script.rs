//! The root package's `build.rs`: a robot file with an error fails the build with that
//! error's message (file, field, reason) and leaves no output behind.
//!
//! Its logic is tested in-process (the file is included as a module); the whole thing — cargo
//! running it as a build script and failing — on a throw-away crate with a broken robot in
//! its `robots/`, whose build script runs the root package's, the binary cargo compiled for
//! this test (so the generator is not compiled a second time).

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

/// The root package's build script as cargo compiled it for this test: the newest
/// `build-script-build` of a `dynsimp-<hash>` folder beside this test's `OUT_DIR` (cargo
/// compiles it before the tests, so none is older than the sources; a newer one, of another
/// profile, is compiled from them too).
fn compiled_build_script() -> std::path::PathBuf {
    let build = Path::new(env!("OUT_DIR"))
        .ancestors()
        .nth(2)
        .expect("OUT_DIR is target/<profile>/build/dynsimp-<hash>/out");
    std::fs::read_dir(build)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|dir| {
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            name.strip_prefix("dynsimp-")
                .is_some_and(|hash| hash.chars().all(|c| c.is_ascii_hexdigit()))
        })
        .map(|dir| dir.join("build-script-build"))
        .filter(|script| script.is_file())
        .max_by_key(|script| std::fs::metadata(script).and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| panic!("no dynsimp-*/build-script-build in {}", build.display()))
}

/// Cargo runs `build.rs` on a crate whose `robots/` holds a broken file: the build fails,
/// cargo shows the message, and the build script's `OUT_DIR` holds no module.
#[test]
fn cargo_build_fails_with_the_message() {
    let dir = scratch("crate");
    let manifest = r#"# written by tests/build_script.rs
[package]
name = "broken-robot"
version = "0.0.0"
edition = "2021"
publish = false
build = "build.rs"

[lib]
path = "lib.rs"

[profile.release]
debug = false

[workspace]
"#;
    // cargo runs this in the crate's folder with the crate's OUT_DIR, and the root package's
    // build script inherits both, its output and its exit status
    let shim = format!(
        "// written by tests/build_script.rs: the root package's build script, compiled\n\
         fn main() {{\n    \
             let status = std::process::Command::new({script:?}).status().expect(\"it runs\");\n    \
             std::process::exit(status.code().unwrap_or(1));\n\
         }}\n",
        script = compiled_build_script().display().to_string(),
    );
    std::fs::write(dir.join("build.rs"), shim).unwrap();
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    std::fs::write(dir.join("lib.rs"), "#![no_std]\n").unwrap();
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
