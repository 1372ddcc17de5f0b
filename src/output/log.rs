//! Atomic files and the run's line-oriented logs (CSV, JSON lines).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A file written under a temporary name and renamed into place by [`AtomicFile::commit`];
/// dropped without a commit, the temporary file is removed and the target is left untouched.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (through `.<name>.tmp` beside it).
    pub fn create(path: &Path) -> Result<Self> {
        // A hidden name beside the target, so that the rename stays on one file system.
        let mut name = std::ffi::OsString::from(".");
        name.push(path.file_name().unwrap_or_default());
        name.push(".tmp");
        let tmp = path.with_file_name(name);
        let f = File::create(&tmp).map_err(|e| Error::io("creating", path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(BufWriter::with_capacity(1 << 16, f)),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        match self.out.as_mut() {
            Some(w) => w
                .write_all(bytes)
                .map_err(|e| Error::io("writing", &self.tmp, e)),
            None => Ok(()),
        }
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        if let Some(w) = self.out.take() {
            let f = w
                .into_inner()
                .map_err(|e| Error::io("writing", &self.tmp, e.into_error()))?;
            f.sync_all()
                .map_err(|e| Error::io("writing", &self.tmp, e))?;
        }
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|e| Error::io("renaming into", &self.path, e))
    }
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
    pub cmd: crate::control::WheelCommand,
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
