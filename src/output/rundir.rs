//! Safety of the run folder (issue 14): temporary files that no one else can plant or share,
//! a lock so that two runs never write one folder, and the clean-up of what dead runs and
//! earlier runs left there.
//!
//! - Temporary names are `.<file>.<pid>.<n>.tmp`, created with `O_CREAT | O_EXCL` and
//!   `O_NOFOLLOW`: a name planted beforehand (a symlink to another file) makes the create
//!   fail instead of being written through.
//! - `.followbot.lock` in the run folder holds the pid of the run writing it, created the
//!   same exclusive way; a second run fails naming that pid. A lock whose pid is dead (a
//!   SIGKILLed run) is taken over.
//! - Under the lock, temporary files of dead processes are removed, and so are the files of
//!   an earlier run that this run does not write (see [`RunLock::prune`]).

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// The lock file's name in a run folder.
pub const LOCK_NAME: &str = ".followbot.lock";

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary name for `path`: `.<name>.<pid>.<n>.tmp` beside it.
pub fn temp_path(path: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Creates `path` for writing only if nothing (not even a dangling symlink) is there.
pub fn create_exclusive(path: &Path) -> std::io::Result<File> {
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
        .mode(0o644)
        .open(path)
}

/// True when process `pid` exists (it may belong to someone else: then it counts as alive).
pub fn pid_alive(pid: u32) -> bool {
    let Ok(p) = libc::pid_t::try_from(pid) else {
        return false;
    };
    if p <= 0 {
        return false;
    }
    // SAFETY: kill with signal 0 only checks that the process exists; it sends nothing.
    let r = unsafe { libc::kill(p, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// The pid in a temporary file's name `.<file>.<pid>.<n>.tmp`, if it is one.
fn temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let mut parts = rest.rsplitn(3, '.');
    let _n: u64 = parts.next()?.parse().ok()?;
    let pid: u32 = parts.next()?.parse().ok()?;
    parts.next().filter(|f| !f.is_empty())?;
    Some(pid)
}

/// Removes from `dir` the temporary files of processes that are gone (a run killed with
/// SIGKILL leaves them), and the fixed-name ones (`.<file>.tmp`) of followbot versions before
/// issue 14 when `all_old` (the caller holds the folder's lock). Returns how many it removed.
pub fn clean_stale_temps(dir: &Path, all_old: bool) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let stale = match temp_pid(name) {
            Some(pid) => pid != std::process::id() && !pid_alive(pid),
            None => all_old && name.starts_with('.') && name.ends_with(".tmp"),
        };
        if stale && e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink()) {
            removed += usize::from(std::fs::remove_file(e.path()).is_ok());
        }
    }
    removed
}

/// The lock on a run folder, released (the file removed) when dropped.
#[derive(Debug)]
pub struct RunLock {
    dir: PathBuf,
    path: PathBuf,
}

fn locked(path: &Path, message: String) -> Error {
    Error::io("locking", path, std::io::Error::other(message))
}

/// Reads the pid written in a lock file (a few bytes, never through a symlink).
fn holder(path: &Path) -> Option<u32> {
    let f = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
        .ok()?;
    let mut text = String::new();
    f.take(64).read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

impl RunLock {
    /// Takes the lock on `dir` (which must exist). Fails with an error naming the pid that
    /// holds it when that process is alive; takes over a lock whose process is gone.
    pub fn acquire(dir: &Path) -> Result<RunLock> {
        let path = dir.join(LOCK_NAME);
        for _ in 0..2 {
            match create_exclusive(&path) {
                Ok(mut f) => {
                    f.write_all(format!("{}\n", std::process::id()).as_bytes())
                        .map_err(|e| Error::io("writing", &path, e))?;
                    return Ok(RunLock {
                        dir: dir.to_path_buf(),
                        path,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match holder(&path) {
                    Some(pid) if pid_alive(pid) => {
                        return Err(locked(
                            dir,
                            format!(
                                "the folder is in use by another followbot run (pid {pid}); wait for it, pick another --out, or remove {} if pid {pid} is not followbot",
                                path.display()
                            ),
                        ));
                    }
                    // A dead run's lock, or one not written whole: take it over.
                    _ => {
                        tracing::info!(lock = %path.display(), "taking over a stale lock");
                        let _ = std::fs::remove_file(&path);
                    }
                },
                Err(e) => return Err(Error::io("creating", &path, e)),
            }
        }
        Err(locked(
            dir,
            format!(
                "another run took {} while a stale lock was replaced",
                path.display()
            ),
        ))
    }

    /// Removes, under the lock, what earlier runs left that this run will not overwrite:
    /// temporary files of dead runs (here and in `frames/`), `scans.jsonl` when `scans` is
    /// off, `trajectory.png` when `plot` is off, and every `frames/camera_*.png` and
    /// `frames/overview_*.png` (a new sequence may be shorter than the old one; `frames/` is
    /// removed when that leaves it empty). Returns the names removed.
    pub fn prune(&self, scans: bool, plot: bool) -> Vec<String> {
        let mut removed = Vec::new();
        clean_stale_temps(&self.dir, true);
        let drop_file = |p: PathBuf, removed: &mut Vec<String>| {
            if std::fs::symlink_metadata(&p).is_ok() && std::fs::remove_file(&p).is_ok() {
                removed.push(p.display().to_string());
            }
        };
        if !scans {
            drop_file(self.dir.join("scans.jsonl"), &mut removed);
        }
        if !plot {
            drop_file(self.dir.join("trajectory.png"), &mut removed);
        }
        let frames = self.dir.join("frames");
        if std::fs::symlink_metadata(&frames).is_ok_and(|m| m.is_dir()) {
            clean_stale_temps(&frames, true);
            if let Ok(entries) = std::fs::read_dir(&frames) {
                for e in entries.flatten() {
                    let n = e.file_name().to_string_lossy().into_owned();
                    if (n.starts_with("camera_") || n.starts_with("overview_"))
                        && n.ends_with(".png")
                    {
                        drop_file(e.path(), &mut removed);
                    }
                }
            }
            let _ = std::fs::remove_dir(&frames); // only when empty
        }
        removed
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        if holder(&self.path) == Some(std::process::id()) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_carry_the_pid_and_parse_back() {
        let p = temp_path(Path::new("/x/trajectory.csv"));
        let name = p.file_name().unwrap().to_str().unwrap().to_owned();
        assert!(name.starts_with(".trajectory.csv."), "{name}");
        assert_eq!(temp_pid(&name), Some(std::process::id()));
        assert_ne!(temp_path(Path::new("a")), temp_path(Path::new("a")));
        assert_eq!(temp_pid(".a.b.12.3.tmp"), Some(12));
        assert_eq!(temp_pid(".trajectory.csv.tmp"), None);
        assert_eq!(temp_pid("..1.2.tmp"), None);
    }

    #[test]
    fn pids_alive_and_dead() {
        assert!(pid_alive(std::process::id()));
        assert!(!pid_alive(0));
        assert!(!pid_alive(u32::MAX));
    }
}
