//! Running the `dynsimp` binary and checking its exit code and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn robot_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name)
}

pub fn dynsimp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynsimp"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("UTF-8 errors")
}

/// Runs successfully and returns standard output.
#[track_caller]
pub fn ok(args: &[&str]) -> String {
    let o = dynsimp(args);
    assert!(
        o.status.success(),
        "dynsimp {args:?} failed: {}",
        stderr(&o)
    );
    stdout(&o)
}

/// Fails with exit code 1, a one-line `error: …` message and no panic; returns the message.
#[track_caller]
pub fn fails(args: &[&str]) -> String {
    let o = dynsimp(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "dynsimp {args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(stdout(&o).is_empty(), "nothing on stdout on error");
    err
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
