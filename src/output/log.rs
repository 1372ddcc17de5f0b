//! Atomic files and the run's line-oriented logs (CSV, JSON lines).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// A file written under a temporary name and renamed into place by [`AtomicFile::commit`];
/// dropped without a commit, the temporary file is removed and the target is left untouched.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
    budget: Option<WriteBudget>,
}

/// Bytes that a group of files may still take before their writes fail as on a full disk: a
/// test hook for the disk-full path ([`AtomicFile::with_budget`]).
pub type WriteBudget = Arc<AtomicU64>;

impl AtomicFile {
    /// Starts writing `path` (through `.<name>.<pid>.<n>.tmp` beside it, created
    /// exclusively and never through a symlink: see [`crate::output::rundir`]).
    pub fn create(path: &Path) -> Result<Self> {
        // A hidden name beside the target, so that the rename stays on one file system.
        let tmp = crate::output::rundir::temp_path(path);
        let f = crate::output::rundir::create_exclusive(&tmp)
            .map_err(|e| Error::io("creating", path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(BufWriter::with_capacity(1 << 16, f)),
            budget: None,
        })
    }

    /// The same file, whose writes fail with "no space left on device" once `budget` (shared
    /// with other files) is spent. A test hook.
    pub fn with_budget(mut self, budget: Option<WriteBudget>) -> Self {
        self.budget = budget;
        self
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        if let Some(b) = &self.budget {
            let n = bytes.len() as u64;
            if b.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |left| {
                left.checked_sub(n)
            })
            .is_err()
            {
                b.store(0, Ordering::SeqCst);
                return Err(Error::io(
                    "writing",
                    &self.path,
                    std::io::Error::new(
                        std::io::ErrorKind::StorageFull,
                        "no space left on device (simulated by a test hook)",
                    ),
                ));
            }
        }
        match self.out.as_mut() {
            Some(w) => w
                .write_all(bytes)
                .map_err(|e| Error::io("writing", &self.path, e)),
            None => Ok(()),
        }
    }

    /// Flushes, syncs and renames the file into place. On failure the temporary file is
    /// removed and the target is left as it was.
    pub fn commit(mut self) -> Result<()> {
        let result = self.commit_inner();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }

    fn commit_inner(&mut self) -> Result<()> {
        match self.out.take() {
            Some(w) => sync_and_rename(w, &self.tmp, &self.path),
            None => std::fs::rename(&self.tmp, &self.path)
                .map_err(|e| Error::io("renaming into", &self.path, e)),
        }
    }
}

/// Flushes `w`, syncs its file and renames `tmp` into place as `path`: the end of every
/// atomic write (run files, frames, recordings).
pub fn sync_and_rename(w: BufWriter<File>, tmp: &Path, path: &Path) -> Result<()> {
    let f = w
        .into_inner()
        .map_err(|e| Error::io("writing", path, e.into_error()))?;
    f.sync_all().map_err(|e| Error::io("writing", path, e))?;
    std::fs::rename(tmp, path).map_err(|e| Error::io("renaming into", path, e))
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes a whole file atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// Creates a folder and its parents, with an error naming it.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io("creating folder", path, e))
}

/// Header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str =
    "t,x,y,yaw,odom_x,odom_y,odom_yaw,human_x,human_y,cmd_v,cmd_w,state\n";

/// One row of `trajectory.csv`: a control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// Simulated time, s.
    pub t: f64,
    /// Ground-truth robot pose (x, y m; yaw rad).
    pub truth: crate::geom::Pose2,
    /// Odometry pose.
    pub odom: crate::geom::Pose2,
    /// Person position, m (NaN when the scene has none).
    pub human: (f64, f64),
    /// Commanded (v, w).
    pub cmd: crate::types::WheelCommand,
    /// Controller state name.
    pub state: &'static str,
}

impl TrajectoryRow {
    /// Appends the row as CSV, with fixed precision so that equal runs give equal bytes.
    pub fn write_csv(&self, out: &mut String) {
        use std::fmt::Write as _;
        let f = |v: f64| {
            if v.is_finite() {
                format!("{v:.5}")
            } else {
                String::new()
            }
        };
        let _ = writeln!(
            out,
            "{:.4},{},{},{},{},{},{},{},{},{},{},{}",
            self.t,
            f(self.truth.x),
            f(self.truth.y),
            f(self.truth.yaw),
            f(self.odom.x),
            f(self.odom.y),
            f(self.odom.yaw),
            f(self.human.0),
            f(self.human.1),
            f(self.cmd.v),
            f(self.cmd.w),
            self.state
        );
    }
}
