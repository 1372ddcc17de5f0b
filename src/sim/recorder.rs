//! The run folder: every file a run writes, each written atomically (under a hidden temporary
//! name, renamed into place when the run closes), so that a run stopped by an error or a
//! signal leaves whole files and never half-written ones.
//!
//! | file | what |
//! |---|---|
//! | `trajectory.csv` | one row per control tick ([`TRAJECTORY_HEADER`]) |
//! | `events.jsonl` | the follower's state changes and dummy points, and the robot's contacts, one JSON object a line |
//! | `vision.csv` | one row per camera frame: detection and ground truth ([`VISION_HEADER`]) |
//! | `scans.jsonl` | with `--log scans`: every laser scan (LaserScan fields, `null` = no return) |
//! | `frames/*.png` | with `--frames`: camera and overview PNG sequences |
//! | `trajectory.png` | the top-down plot of the run |
//! | `metrics.json` | written last: the run's metrics and verdict |

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::eyes::Seen;
use crate::control::FollowerEvent;
use crate::error::{Error, Result};
use crate::output::frames::{FrameWriter, FramesWritten, Stream};
use crate::output::log::{TRAJECTORY_HEADER, TrajectoryRow, create_dir};
use crate::output::metrics::Metrics;
use crate::output::plot::{PlotData, plot_trajectory, save_png};
use crate::output::{AtomicFile, write_atomic};
use crate::render::Frame;
use crate::sensors::laser::{LaserScan, write_jsonl};
use crate::world::ColliderKind;

/// Header of `vision.csv`. Empty fields: no detection, or no ground truth.
pub const VISION_HEADER: &str =
    "t,detected,cx,cy,pixels,bearing,range,gt_visible,gt_cx,gt_cy,gt_bearing,gt_range\n";

/// A contact line of `events.jsonl`.
#[derive(serde::Serialize)]
struct ContactLine {
    t: f64,
    event: &'static str,
    with: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    obstacle: Option<usize>,
    x: f64,
    y: f64,
}

/// Frames the PNG writer may hold before the simulation waits for it.
const FRAME_QUEUE: usize = 8;

/// Size of `trajectory.png`, px.
const PLOT_SIZE: (u32, u32) = (960, 720);

/// What the run asks the recorder to write beyond the fixed files.
#[derive(Debug, Clone, Default)]
pub struct RecordOptions {
    /// Write `scans.jsonl`.
    pub scans: bool,
    /// Write PNG frames (camera or overview).
    pub frames: bool,
    /// Write `trajectory.png`.
    pub plot: bool,
    /// Test hook: the log files fail as on a full disk after this many bytes.
    pub budget: Option<crate::output::log::WriteBudget>,
}

/// The open files of a run.
pub struct Recorder {
    dir: PathBuf,
    trajectory: AtomicFile,
    events: AtomicFile,
    vision: AtomicFile,
    scans: Option<AtomicFile>,
    frames: Option<FrameWriter>,
    plot: bool,
    line: String,
    bytes: Vec<u8>,
    /// Held until the run's files are closed (issue 14).
    _lock: crate::output::rundir::RunLock,
}

/// Appends a number to a CSV line, or nothing when it is not finite.
fn num(line: &mut String, v: f64) {
    line.push(',');
    if v.is_finite() {
        let _ = write!(line, "{v:.6}");
    }
}

impl Recorder {
    /// Creates the folder and opens the files.
    pub fn new(dir: &Path, opts: RecordOptions) -> Result<Self> {
        create_dir(dir)?;
        // Issue 14: one run per folder; what dead or earlier runs left is removed.
        let lock = crate::output::rundir::RunLock::acquire(dir)?;
        lock.prune(opts.scans, opts.plot);
        let open = |name: &str| {
            AtomicFile::create(&dir.join(name)).map(|f| f.with_budget(opts.budget.clone()))
        };
        let mut trajectory = open("trajectory.csv")?;
        trajectory.write_all(TRAJECTORY_HEADER.as_bytes())?;
        let events = open("events.jsonl")?;
        let mut vision = open("vision.csv")?;
        vision.write_all(VISION_HEADER.as_bytes())?;
        let scans = if opts.scans {
            Some(open("scans.jsonl")?)
        } else {
            None
        };
        let frames = if opts.frames {
            Some(FrameWriter::new(&dir.join("frames"), FRAME_QUEUE)?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            trajectory,
            events,
            vision,
            scans,
            frames,
            plot: opts.plot,
            line: String::with_capacity(256),
            bytes: Vec::with_capacity(16 * 1024),
            _lock: lock,
        })
    }

    /// The run folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// One `trajectory.csv` row.
    pub fn row(&mut self, row: &TrajectoryRow) -> Result<()> {
        self.line.clear();
        row.write_csv(&mut self.line);
        self.trajectory.write_all(self.line.as_bytes())
    }

    /// One `events.jsonl` line.
    pub fn event(&mut self, ev: &FollowerEvent) -> Result<()> {
        self.bytes.clear();
        serde_json::to_writer(&mut self.bytes, ev)
            .map_err(|e| Error::io("encoding", self.dir.join("events.jsonl"), e.into()))?;
        self.bytes.push(b'\n');
        self.events.write_all(&self.bytes)
    }

    /// One `events.jsonl` line for a contact the robot began: `{"t", "event": "contact",
    /// "with": "obstacle" | "person", "obstacle": index (obstacles only), "x", "y"}` (the
    /// robot's ground-truth position).
    pub fn contact(&mut self, t: f64, kind: ColliderKind, x: f64, y: f64) -> Result<()> {
        let (with, obstacle) = match kind {
            ColliderKind::Obstacle(i) => ("obstacle", Some(i)),
            ColliderKind::Human => ("person", None),
            _ => return Ok(()),
        };
        let line = ContactLine {
            t,
            event: "contact",
            with,
            obstacle,
            x,
            y,
        };
        self.bytes.clear();
        serde_json::to_writer(&mut self.bytes, &line)
            .map_err(|e| Error::io("encoding", self.dir.join("events.jsonl"), e.into()))?;
        self.bytes.push(b'\n');
        self.events.write_all(&self.bytes)
    }

    /// One `vision.csv` row.
    pub fn vision(&mut self, seen: &Seen) -> Result<()> {
        let l = &mut self.line;
        l.clear();
        let _ = write!(l, "{:.6}", seen.t);
        match &seen.detection {
            Some(d) => {
                l.push_str(",1");
                num(l, d.cx);
                num(l, d.cy);
                let _ = write!(l, ",{}", d.pixels);
                num(l, d.bearing);
                num(l, d.range);
            }
            None => l.push_str(",0,,,,,"),
        }
        match &seen.truth {
            Some(t) => {
                l.push_str(if t.visible { ",1" } else { ",0" });
                num(l, t.cx);
                num(l, t.cy);
                num(l, t.bearing);
                num(l, t.range);
            }
            None => l.push_str(",,,,,"),
        }
        l.push('\n');
        self.vision.write_all(self.line.as_bytes())
    }

    /// One `scans.jsonl` line, when scans are logged.
    pub fn scan(&mut self, scan: &LaserScan) -> Result<()> {
        let Some(f) = self.scans.as_mut() else {
            return Ok(());
        };
        self.bytes.clear();
        write_jsonl(scan, &mut self.bytes)
            .map_err(|e| Error::io("encoding", self.dir.join("scans.jsonl"), e))?;
        f.write_all(&self.bytes)
    }

    /// Hands a frame to the PNG writer (taking its pixels).
    pub fn frame(&mut self, stream: Stream, frame: Frame) -> Result<()> {
        if let Some(w) = self.frames.as_mut() {
            let (width, height) = (frame.width(), frame.height());
            w.push_rgb(stream, frame.rgb, width, height)?;
        }
        Ok(())
    }

    /// Closes the run: waits for the frames, renames every file into place, draws the plot and
    /// writes `metrics.json` last. Every file is attempted; the first error is returned.
    pub fn finish(self, metrics: &Metrics, plot: &PlotData) -> Result<FramesWritten> {
        let mut first: Option<Error> = None;
        let mut keep = |r: Result<()>| {
            if let Err(e) = r
                && first.is_none()
            {
                first = Some(e);
            }
        };
        let frames = match self.frames {
            Some(w) => match w.finish() {
                Ok(n) => n,
                Err(e) => {
                    keep(Err(e));
                    FramesWritten::default()
                }
            },
            None => FramesWritten::default(),
        };
        keep(self.trajectory.commit());
        keep(self.events.commit());
        keep(self.vision.commit());
        if let Some(s) = self.scans {
            keep(s.commit());
        }
        if self.plot {
            let img = plot_trajectory(plot, PLOT_SIZE.0, PLOT_SIZE.1);
            keep(save_png(&img, &self.dir.join("trajectory.png")));
        }
        let path = self.dir.join("metrics.json");
        // Issue 14: a file that failed to close is the run's error in metrics.json too.
        let mut metrics = metrics.clone();
        if let (Some(e), None) = (&first, &metrics.error) {
            metrics.error = Some(e.to_string());
        }
        let written = serde_json::to_vec_pretty(&metrics)
            .map_err(|e| Error::io("encoding", &path, e.into()))
            .and_then(|mut json| {
                json.push(b'\n');
                write_atomic(&path, &json)
            });
        match (first, written) {
            (Some(e), _) | (None, Err(e)) => Err(e),
            (None, Ok(())) => Ok(frames),
        }
    }
}
