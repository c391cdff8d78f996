//! Every `--out` follows one rule: nothing of the user's is replaced unless it can be the
//! command's own output, a symbolic link is followed, and a failed write leaves the folder
//! exactly as it was.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::*;

/// Every entry under `dir` with its kind and bytes (a link as its target).
fn tree(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let name = p.strip_prefix(dir).unwrap().display().to_string();
            let t = e.file_type().unwrap();
            let what = if t.is_symlink() {
                format!("link {}", std::fs::read_link(&p).unwrap().display())
            } else if t.is_dir() {
                stack.push(p.clone());
                "dir".to_string()
            } else if t.is_file() {
                format!("file {:?}", std::fs::read(&p).unwrap())
            } else {
                "special".to_string()
            };
            out.insert(name, what);
        }
    }
    out
}

/// The command fails with `--out`'s error holding `reason`, and the folder is unchanged.
fn refused(dir: &Path, args: &[&str], reason: &str) {
    let before = tree(dir);
    let err = fails(args);
    assert!(
        err.contains("--out") && err.contains(reason),
        "{args:?}: {err}"
    );
    assert_eq!(tree(dir), before, "{args:?} changed the folder");
}

#[test]
fn an_output_never_replaces_an_input_or_a_special_file() {
    let dir = scratch("outputs");
    let d: &Path = &dir;
    let robot = d.join("puma.toml");
    std::fs::copy(robot_file("puma560.toml"), &robot).unwrap();
    let ur5 = d.join("ur5.toml");
    std::fs::copy(robot_file("ur5.toml"), &ur5).unwrap();
    std::fs::copy(robot_file("ur5.urdf"), d.join("ur5.urdf")).unwrap();
    let (r, traj, data) = (s(&robot), d.join("t.csv"), d.join("m.csv"));
    ok(&["trajectory", r, "--duration", "1", "--out", s(&traj)]);
    ok(&["simulate", r, "--trajectory", s(&traj), "--out", s(&data)]);
    std::os::unix::fs::symlink("puma.toml", d.join("link.toml")).unwrap();
    std::os::unix::fs::symlink("nothing.csv", d.join("dangling.csv")).unwrap();
    std::fs::create_dir(d.join("folder")).unwrap();
    std::fs::write(d.join("rep"), "a file of the user's").unwrap();
    let fifo = d.join("fifo");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let input = "is this command's input";
    for (args, reason) in [
        (vec!["trajectory", r, "--out", r], input),
        (
            vec!["trajectory", r, "--out", s(&d.join("link.toml"))],
            input,
        ),
        (
            vec!["simulate", r, "--trajectory", s(&traj), "--out", s(&traj)],
            input,
        ),
        (
            vec!["identify", r, "--data", s(&data), "--out", s(&data)],
            input,
        ),
        (vec!["identify", r, "--data", s(&data), "--out", r], input),
        (
            vec![
                "identify",
                s(&ur5),
                "--data",
                s(&data),
                "--out",
                s(&d.join("ur5.urdf")),
            ],
            input,
        ),
        (vec!["trajectory", r, "--out", s(&fifo)], "a FIFO"),
        (vec!["trajectory", r, "--out", "/dev/null"], "a device"),
        (
            vec!["trajectory", r, "--out", s(&d.join("folder"))],
            "a directory",
        ),
        (
            vec!["trajectory", r, "--out", s(&d.join("dangling.csv"))],
            "a symbolic link to nothing",
        ),
        (
            vec!["report", r, "--no-sweep", "--out", s(&d.join("rep"))],
            "a file: the output is a folder",
        ),
        (
            vec!["report", r, "--no-sweep", "--out", s(d)],
            "holds this command's input",
        ),
    ] {
        refused(d, &args, reason);
    }
    // identify reads its data as every reader does: a FIFO is refused, not waited on
    let err = fails(&["identify", r, "--data", s(&fifo)]);
    assert!(err.contains("not a regular file (a FIFO)"), "{err}");
}

/// A link is followed: the file it points to gets the output, the link stays.
#[test]
fn a_symbolic_link_is_written_through() {
    let dir = scratch("outputs_link");
    let d: &Path = &dir;
    let robot = robot_file("puma560.toml");
    std::fs::write(d.join("old.csv"), "old").unwrap();
    std::os::unix::fs::symlink("old.csv", d.join("link.csv")).unwrap();
    ok(&[
        "trajectory",
        s(&robot),
        "--duration",
        "1",
        "--out",
        s(&d.join("link.csv")),
    ]);
    let printed = ok(&["trajectory", s(&robot), "--duration", "1"]);
    assert_eq!(std::fs::read_to_string(d.join("old.csv")).unwrap(), printed);
    assert!(std::fs::symlink_metadata(d.join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(tree(d).len(), 2, "{:?}", tree(d).keys());
}

/// A write that fails half-way (a temporary name too long for the file system, after the
/// first robot's folder was made) leaves the folder as it was: no new folder, no temporary.
#[test]
fn a_failed_write_leaves_the_folder_as_it_was() {
    let dir = scratch("outputs_failed");
    let d: &Path = &dir;
    std::fs::create_dir(d.join("kept")).unwrap();
    std::fs::write(d.join("kept/mod.rs"), "old").unwrap();
    let before = tree(d);
    // the name fits (250 bytes) but its temporary `.NAME.dynsimp-tmpPID` does not
    let long = format!("{}.rs", "x".repeat(247));
    let files = vec![
        ("kept/mod.rs".to_string(), b"new".to_vec()),
        ("new_robot/mod.rs".to_string(), b"new".to_vec()),
        (format!("other/deeper/{long}"), b"new".to_vec()),
    ];
    let err = dynsimp_codegen::output::write_files(d, &files).unwrap_err();
    assert!(err.to_string().contains("name"), "{err}");
    assert_eq!(tree(d), before);
    // and written without the failing file, everything arrives
    dynsimp_codegen::output::write_files(d, &files[..2]).unwrap();
    assert_eq!(std::fs::read(d.join("new_robot/mod.rs")).unwrap(), b"new");
    assert_eq!(std::fs::read(d.join("kept/mod.rs")).unwrap(), b"new");
}
