//! The one rule every `--out` (`report`, `trajectory`, `identify`, `simulate`) and every
//! file of `generate --out-dir` follows before anything is written: the tool replaces only
//! what can be its own output.
//!
//! - A symbolic link is followed: the file (or folder) it points to is replaced, the link
//!   stays. A link to nothing is refused.
//! - A device, FIFO or socket is refused (a regular file would replace it).
//! - A folder where a file goes, or a file where a folder goes, is refused.
//! - One of the command's own inputs (the robot file, its URDF, `--data`, `--trajectory`) is
//!   refused, compared by device and inode so that another name of the same file is caught;
//!   a folder output (which replaces the whole folder) is refused when it holds an input.

use std::path::{Path, PathBuf};

use crate::Error;

/// What the output is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A file, replaced as a whole.
    File,
    /// A folder, replaced as a whole (`report`).
    Folder,
    /// A folder that files are written into, each checked as a [`Shape::File`] (`generate`).
    FilesIn,
}

/// `path` checked as the output `option` of a command that reads `inputs`: the path to write
/// (a symbolic link resolved), or an error saying why not and what to give instead.
pub fn checked(
    path: &Path,
    option: &str,
    shape: Shape,
    inputs: &[PathBuf],
) -> Result<PathBuf, Error> {
    let refuse = |reason: String| Error::input(path, option, reason);
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    let resolved = if is_link {
        std::fs::canonicalize(path).map_err(|e| {
            refuse(format!(
                "a symbolic link to nothing ({e}); give the path of the output itself"
            ))
        })?
    } else {
        path.to_path_buf()
    };
    let Ok(meta) = std::fs::metadata(&resolved) else {
        return Ok(resolved); // a new file or folder
    };
    let kind = special_kind(&meta);
    if let Some(kind) = kind {
        return Err(refuse(format!(
            "a {kind}: the output is written as a regular file, which would replace it; give \
             the path of a file (to print the output, leave {option} out)"
        )));
    }
    match (shape, meta.is_dir()) {
        (Shape::File, true) => {
            return Err(refuse(
                "a directory: the output is a file; give a file's path in it".into(),
            ))
        }
        (Shape::Folder | Shape::FilesIn, false) => {
            return Err(refuse(
                "a file: the output is a folder, which would replace it; give the path of a \
                 new or an output folder"
                    .into(),
            ))
        }
        _ => {}
    }
    for input in inputs {
        let clash = match shape {
            Shape::File => same_file(&resolved, input),
            Shape::Folder => std::fs::canonicalize(input)
                .ok()
                .zip(std::fs::canonicalize(&resolved).ok())
                .is_some_and(|(i, dir)| i.starts_with(dir)),
            Shape::FilesIn => false,
        };
        if clash {
            let what = if shape == Shape::File { "is" } else { "holds" };
            return Err(refuse(format!(
                "{what} this command's input {}, which the output would replace; write the \
                 output elsewhere",
                input.display()
            )));
        }
    }
    Ok(resolved)
}

/// What a file that is neither regular nor a folder is.
fn special_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return Some("FIFO");
        }
        if t.is_char_device() || t.is_block_device() {
            return Some("device");
        }
        if t.is_socket() {
            return Some("socket");
        }
    }
    (!meta.is_file() && !meta.is_dir()).then_some("special file")
}

/// `a` and `b` are one file (both existing): the same device and inode.
#[cfg(unix)]
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// `a` and `b` are one file (both existing): the same canonical path.
#[cfg(not(unix))]
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The files a command reads about `robot`: the TOML and, for `[urdf]`, its URDF (none when
/// the file cannot be read: loading it reports that).
pub fn robot_inputs(robot: &Path) -> Vec<PathBuf> {
    crate::robot::inputs(robot).unwrap_or_else(|_| vec![robot.to_path_buf()])
}
