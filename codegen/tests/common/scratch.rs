//! Scratch directories: one empty directory per use, removed when the value is dropped
//! (also when the test fails), so that tests running side by side never share a file.

use std::path::{Path, PathBuf};

/// An empty directory of its own; derefs to its path.
pub struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

/// A new empty directory named after `name` (the name shows which test left a file behind
/// if the process is killed before the drop).
pub fn scratch(name: &str) -> Scratch {
    let dir = tempfile::Builder::new()
        .prefix(&format!("dynsimp-{name}-"))
        .tempdir()
        .expect("a scratch directory under the system's temporary directory");
    Scratch(dir)
}

/// Writes `text` to `dir/name` and returns the file's path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("a file in the scratch directory");
    path
}
