//! The run folder as a [`Sink`]: every file a run writes, each written atomically (under a hidden temporary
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
//! | `metrics.schema.json` | every metric of `metrics.json` defined ([`super::schema`]; the same bytes every run) |
//! | `metrics.json` | written last: the run's metrics and verdict |

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::control::ControlEvent;
use crate::error::{Error, Result};
use crate::geom::Pose2;
use crate::output::frames::{FrameWriter, Stream};
use crate::output::log::{TRAJECTORY_HEADER, TrajectoryRow, WriteBudget, create_dir};
use crate::output::report::Metrics;
use crate::output::sink::{CameraSeen, Contact, Sink, Tick};
use crate::output::{AtomicFile, write_atomic};
use crate::render::Frame;
use crate::sensors::laser::{LaserScan, write_jsonl};
use crate::world::ColliderKind;

/// Header of `vision.csv`. Empty fields: no detection, or no ground truth.
pub const VISION_HEADER: &str =
    "t,detected,cx,cy,pixels,bearing,range,gt_visible,gt_cx,gt_cy,gt_bearing,gt_range,person\n";

/// A contact line of `events.jsonl`.
#[derive(serde::Serialize)]
struct ContactLine {
    t: f64,
    event: &'static str,
    with: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    obstacle: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    person: Option<u32>,
    x: f64,
    y: f64,
}

/// Frames the PNG writer may hold before the simulation waits for it.
const FRAME_QUEUE: usize = 8;

/// What the run asks the run folder to hold beyond the fixed files.
#[derive(Debug, Clone, Default)]
pub struct RunFilesOptions {
    /// Write `scans.jsonl`.
    pub scans: bool,
    /// Write `frames/camera_NNNNNN.png`.
    pub camera_frames: bool,
    /// Write `frames/overview_NNNNNN.png`.
    pub overview_frames: bool,
    /// Write every N-th frame of each stream (1: all).
    pub frame_every: u64,
    /// The run draws `trajectory.png` (an earlier run's is removed otherwise).
    pub plot: bool,
    /// The run records `run.mcap` in this folder (an earlier run's is removed otherwise).
    pub mcap: bool,
    /// Test hook: the log files fail as on a full disk after this many bytes.
    pub budget: Option<WriteBudget>,
}

/// The open files of a run.
pub struct RunFiles {
    dir: PathBuf,
    /// Taken at [`Sink::finish`].
    files: Option<Files>,
    frames: Option<FrameWriter>,
    camera_frames: bool,
    overview_frames: bool,
    frame_every: u64,
    line: String,
    bytes: Vec<u8>,
    /// Held until the run's files are closed (issue 14).
    _lock: crate::output::rundir::RunLock,
}

struct Files {
    trajectory: AtomicFile,
    events: AtomicFile,
    vision: AtomicFile,
    scans: Option<AtomicFile>,
}

/// Appends a number to a CSV line, or nothing when it is not finite.
fn num(line: &mut String, v: f64) {
    line.push(',');
    if v.is_finite() {
        let _ = write!(line, "{v:.6}");
    }
}

impl RunFiles {
    /// Creates the folder and opens the files.
    pub fn new(dir: &Path, opts: RunFilesOptions) -> Result<Self> {
        create_dir(dir)?;
        // Issue 14: one run per folder; what dead or earlier runs left is removed.
        let lock = crate::output::rundir::RunLock::acquire(dir)?;
        lock.prune(opts.scans, opts.plot);
        let mcap = dir.join("run.mcap");
        if !opts.mcap && std::fs::symlink_metadata(&mcap).is_ok() {
            std::fs::remove_file(&mcap)
                .map_err(|e| Error::io("removing an earlier run's", &mcap, e))?;
        }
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
        let frames = if opts.camera_frames || opts.overview_frames {
            Some(FrameWriter::new(&dir.join("frames"), FRAME_QUEUE)?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            files: Some(Files {
                trajectory,
                events,
                vision,
                scans,
            }),
            frames,
            camera_frames: opts.camera_frames,
            overview_frames: opts.overview_frames,
            frame_every: opts.frame_every.max(1),
            line: String::with_capacity(256),
            bytes: Vec::with_capacity(16 * 1024),
            _lock: lock,
        })
    }

    /// The run folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn files(&mut self) -> Result<&mut Files> {
        self.files.as_mut().ok_or_else(|| {
            Error::io(
                "writing to",
                &self.dir,
                std::io::Error::other("the run's files are already closed"),
            )
        })
    }

    /// Appends one JSON line to `events.jsonl`.
    fn event_line<T: serde::Serialize>(&mut self, value: &T) -> Result<()> {
        self.bytes.clear();
        serde_json::to_writer(&mut self.bytes, value)
            .map_err(|e| Error::io("encoding", self.dir.join("events.jsonl"), e.into()))?;
        self.bytes.push(b'\n');
        let bytes = std::mem::take(&mut self.bytes);
        let r = self.files().and_then(|f| f.events.write_all(&bytes));
        self.bytes = bytes;
        r
    }

    /// Appends `self.line` to a file.
    fn write_line(&mut self, pick: fn(&mut Files) -> &mut AtomicFile) -> Result<()> {
        let line = std::mem::take(&mut self.line);
        let r = self
            .files()
            .and_then(|f| pick(f).write_all(line.as_bytes()));
        self.line = line;
        r
    }
}

impl Sink for RunFiles {
    fn wants_camera_frame(&self, index: u64) -> bool {
        self.camera_frames && index.is_multiple_of(self.frame_every)
    }

    fn wants_overview_frame(&self, index: u64) -> bool {
        self.overview_frames && index.is_multiple_of(self.frame_every)
    }

    /// One `events.jsonl` line for a contact the robot began: `{"t", "event": "contact",
    /// "with": "obstacle" | "person" | "bystander", "obstacle": index (obstacles only),
    /// "person": id (bystanders only), "x", "y"}` (the robot's ground-truth position).
    fn contact(&mut self, c: &Contact) -> Result<()> {
        let (with, obstacle, person) = match c.kind {
            ColliderKind::Obstacle(i) => ("obstacle", Some(i), None),
            ColliderKind::Human => ("person", None, None),
            ColliderKind::Bystander(id) => ("bystander", None, Some(id)),
            _ => return Ok(()),
        };
        self.event_line(&ContactLine {
            t: c.t,
            event: "contact",
            with,
            obstacle,
            person,
            x: c.x,
            y: c.y,
        })
    }

    /// One `scans.jsonl` line, when scans are logged.
    fn scan(&mut self, scan: &LaserScan) -> Result<()> {
        if self.files()?.scans.is_none() {
            return Ok(());
        }
        self.bytes.clear();
        write_jsonl(scan, &mut self.bytes)
            .map_err(|e| Error::io("encoding", self.dir.join("scans.jsonl"), e))?;
        let bytes = std::mem::take(&mut self.bytes);
        let r = match self.files()?.scans.as_mut() {
            Some(f) => f.write_all(&bytes),
            None => Ok(()),
        };
        self.bytes = bytes;
        r
    }

    /// One `vision.csv` row, and the frame to the PNG writer when it is one to write.
    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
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
        // The id of the person the detection lies on (issue 16); empty for none.
        match seen.person {
            Some(id) => {
                let _ = write!(l, ",{id}");
            }
            None => l.push(','),
        }
        l.push('\n');
        self.write_line(|f| &mut f.vision)?;
        if let (Some(frame), true) = (&seen.frame, self.wants_camera_frame(seen.index))
            && let Some(w) = self.frames.as_mut()
        {
            w.push_shared(Stream::Camera, Arc::clone(frame))?;
        }
        Ok(())
    }

    fn overview(&mut self, frame: &Arc<Frame>) -> Result<()> {
        if let Some(w) = self.frames.as_mut() {
            w.push_shared(Stream::Overview, Arc::clone(frame))?;
        }
        Ok(())
    }

    /// One `trajectory.csv` row.
    fn tick(&mut self, tick: &Tick) -> Result<()> {
        self.line.clear();
        TrajectoryRow {
            t: tick.t,
            truth: tick.robot,
            odom: tick.odom,
            human: tick.human.unwrap_or((f64::NAN, f64::NAN)),
            cmd: tick.cmd,
            state: tick.state,
        }
        .write_csv(&mut self.line);
        self.write_line(|f| &mut f.trajectory)
    }

    /// One `events.jsonl` line.
    fn event(&mut self, ev: &ControlEvent, _robot: Pose2) -> Result<()> {
        self.event_line(ev)
    }

    /// Closes the run: waits for the frames, renames every file into place and writes
    /// `metrics.json` last. Every file is attempted; the first error is returned.
    fn finish(&mut self, metrics: &Metrics) -> Result<()> {
        let mut first: Option<Error> = None;
        let mut keep = |r: Result<()>| {
            if let Err(e) = r
                && first.is_none()
            {
                first = Some(e);
            }
        };
        if let Some(w) = self.frames.take() {
            keep(w.finish().map(|_| ()));
        }
        if let Some(f) = self.files.take() {
            keep(f.trajectory.commit());
            keep(f.events.commit());
            keep(f.vision.commit());
            if let Some(s) = f.scans {
                keep(s.commit());
            }
        }
        // Issue 16: the metrics' definitions beside them, before them.
        keep(write_atomic(
            &self.dir.join(super::schema::SCHEMA_FILE),
            &super::schema::schema_json(),
        ));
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
            (None, Ok(())) => Ok(()),
        }
    }
}
