//! The robot files of `robots/`, and a thread with the stack the emission needs.

use std::path::{Path, PathBuf};

/// `robots/`.
pub fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// The robot files of `robots/` and `robots/large/`, sorted by stem.
pub fn robot_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in [robots_dir(), robots_dir().join("large")] {
        if !dir.is_dir() {
            continue;
        }
        files.extend(
            std::fs::read_dir(dir)
                .expect("robots/ is readable")
                .map(|e| e.expect("robots/ entry").path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml")),
        );
    }
    files.sort_by_key(|p| p.file_stem().map(|s| s.to_os_string()));
    files
}

/// Emission formats long sums recursively: run the work on a thread with a large stack.
pub fn with_large_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(f)
        .expect("thread")
        .join()
        .unwrap_or_else(|e| std::panic::resume_unwind(e))
}
