//! Writing output files all or nothing: a reader (or the next build) finds either the old
//! files or the new ones, never half a file or a mix of two runs, and nothing is left behind
//! on an error or on SIGINT/SIGTERM.
//!
//! Every file is first written under a temporary name (ending in [`TEMP_SUFFIX`], which
//! `.gitignore` covers) and synced to disk; only when all are complete are they renamed into
//! place, and the directory is synced so that the renames survive a crash. A directory of
//! files (`report --out`) is staged as a whole temporary directory and swapped in.

use std::ffi::OsString;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::Error;

/// What every temporary name ends with (followed by the process id).
pub(crate) const TEMP_SUFFIX: &str = ".dynsimp-tmp";

/// Writes `bytes` to `path` atomically.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    write_files(dir, &[(name.into_owned(), bytes.to_vec())])
}

/// Writes the files `(name, bytes)` into `dir` (created if missing): all of them, or on any
/// error none (the old files stay as they were).
pub fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let mut staged = Staged::default();
    if !dir.as_os_str().is_empty() {
        make_dirs(dir, &mut staged.made)?;
    }
    let guard = Interrupt::watch()?;
    // a name may hold a folder (`robot/mod.rs`): one taken by a file is found before anything
    // is written, and the folders are made before the first file
    for (name, _) in files {
        let path = dir.join(name);
        let mut at = path.parent();
        while let Some(p) = at.filter(|p| *p != dir && p.starts_with(dir)) {
            if p.exists() && !p.is_dir() {
                return Err(Error::write(
                    p,
                    std::io::Error::other(
                        "a file has this name, where a folder of the output goes",
                    ),
                ));
            }
            at = p.parent();
        }
    }
    for (name, _) in files {
        if let Some(parent) = dir.join(name).parent() {
            make_dirs(parent, &mut staged.made)?;
        }
    }
    for (name, bytes) in files {
        let path = dir.join(name);
        let tmp = temp_name(&path);
        staged.paths.push(tmp.clone());
        write_synced(&tmp, bytes)?;
        guard.check()?;
    }
    // a rename can still fail where a directory has the file's name: find out before any
    for (name, _) in files {
        let path = dir.join(name);
        if path.is_dir() {
            return Err(Error::write(
                &path,
                std::io::Error::other("a directory has this name"),
            ));
        }
    }
    // the files being replaced are kept (hard links) until every rename is done, so that a
    // rename failing half-way puts them back: the directory holds the old set or the new
    let temps = staged.paths.clone();
    let mut replaced: Vec<(PathBuf, Option<PathBuf>)> = Vec::new();
    for (name, _) in files {
        let path = dir.join(name);
        let backup = if path.is_file() {
            let mut b = temp_name(&path).into_os_string();
            b.push("-old");
            let b = PathBuf::from(b);
            let _ = std::fs::remove_file(&b);
            std::fs::hard_link(&path, &b).map_err(|e| Error::write(&b, e))?;
            staged.paths.push(b.clone());
            Some(b)
        } else {
            None
        };
        replaced.push((path, backup));
    }
    for (k, tmp) in temps.iter().enumerate() {
        let path = &replaced[k].0;
        if let Err(e) = std::fs::rename(tmp, path) {
            for (done, backup) in &replaced[..k] {
                match backup {
                    Some(b) => {
                        let _ = std::fs::rename(b, done);
                    }
                    None => {
                        let _ = std::fs::remove_file(done);
                    }
                }
            }
            return Err(Error::write(path, e));
        }
    }
    // committed: the temporary files are renamed away, the backups go with `staged`, the
    // folders made stay
    staged.made.clear();
    sync_dir(dir);
    Ok(())
}

/// Creates `dir` and the folders above it that are missing, recording each one made (the
/// outermost first) so that a failed run can remove them again.
fn make_dirs(dir: &Path, made: &mut Vec<PathBuf>) -> Result<(), Error> {
    let mut missing = Vec::new();
    let mut at = Some(dir);
    while let Some(p) = at.filter(|p| !p.as_os_str().is_empty() && !p.is_dir()) {
        missing.push(p.to_path_buf());
        at = p.parent();
    }
    for p in missing.into_iter().rev() {
        match std::fs::create_dir(&p) {
            Ok(()) => made.push(p),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && p.is_dir() => {}
            Err(e) => return Err(Error::write(&p, e)),
        }
    }
    Ok(())
}

/// Replaces the directory `dir` by one holding exactly `files`: staged in a temporary
/// directory beside it, then swapped in (the old one renamed away and removed).
#[cfg(feature = "cli")]
pub(crate) fn replace_dir(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let tmp = temp_name(dir);
    let mut staged = Staged::default();
    staged.dirs.push(tmp.clone());
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| Error::write(&tmp, e))?;
    let guard = Interrupt::watch()?;
    for (name, bytes) in files {
        write_synced(&tmp.join(name), bytes)?;
        guard.check()?;
    }
    sync_dir(&tmp);
    let old = {
        let mut n = temp_name(dir).into_os_string();
        n.push("-old");
        PathBuf::from(n)
    };
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| Error::write(dir, e))?;
        staged.dirs.push(old.clone());
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        // put the old directory back
        let _ = std::fs::rename(&old, dir);
        return Err(Error::write(dir, e));
    }
    staged.dirs.retain(|d| *d != tmp);
    sync_dir(dir.parent().unwrap_or(Path::new(".")));
    Ok(())
}

/// `.NAME.dynsimp-tmpPID` beside `path`.
fn temp_name(path: &Path) -> PathBuf {
    let mut name = OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!("{TEMP_SUFFIX}{}", std::process::id()));
    path.with_file_name(name)
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let mut f = File::create(path).map_err(|e| Error::write(path, e))?;
    f.write_all(bytes).map_err(|e| Error::write(path, e))?;
    f.sync_all().map_err(|e| Error::write(path, e))
}

/// Syncs a directory's entries (the renames); not every platform can, so failure is ignored.
fn sync_dir(dir: &Path) {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Temporary files and directories removed when dropped unless committed (emptied).
#[derive(Default)]
struct Staged {
    paths: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
    /// Folders this run created, outermost first: removed (when empty) on failure.
    made: Vec<PathBuf>,
}

impl Drop for Staged {
    fn drop(&mut self) {
        for p in &self.paths {
            let _ = std::fs::remove_file(p);
        }
        for d in &self.dirs {
            let _ = std::fs::remove_dir_all(d);
        }
        for d in self.made.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// SIGINT and SIGTERM turned into a flag while files are staged, so that the staging can
/// stop and remove what it wrote instead of dying half-way; the default action is restored
/// when dropped.
struct Interrupt {
    flag: Arc<AtomicBool>,
    ids: Vec<signal_hook::SigId>,
}

impl Interrupt {
    fn watch() -> Result<Interrupt, Error> {
        let flag = Arc::new(AtomicBool::new(false));
        let mut ids = Vec::new();
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            let id = signal_hook::flag::register(sig, Arc::clone(&flag))
                .map_err(|e| Error::Output(std::io::Error::other(e)))?;
            ids.push(id);
        }
        Ok(Interrupt { flag, ids })
    }

    fn check(&self) -> Result<(), Error> {
        if self.flag.load(Ordering::SeqCst) {
            Err(Error::Output(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "interrupted: nothing was written",
            )))
        } else {
            Ok(())
        }
    }
}

impl Drop for Interrupt {
    fn drop(&mut self) {
        for id in self.ids.drain(..) {
            signal_hook::low_level::unregister(id);
        }
    }
}
