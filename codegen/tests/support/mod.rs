//! What the command-line tests share: running the binary, checking its exit code and
//! messages, scratch directories.
#![allow(dead_code)] // each test file uses a part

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

/// A scratch directory for one test, removed when dropped.
pub struct Scratch(pub PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("dynsimp-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
