//! The seam where a run's products fan out: every output (the run folder's files, the plot,
//! the vision evaluation's records; later recordings and windows) is a [`Sink`] fed the same
//! records in the same order by the simulation loop.
//!
//! The loop calls, per physics step: [`Sink::contact`] for each contact the robot began; at the
//! laser rate [`Sink::scan`]; for each camera frame read back [`Sink::camera`] (the frame's pixels
//! are attached when any sink [`wants`](Sink::wants_camera_frame) them); for each overview frame
//! [`Sink::overview`]; at the control rate [`Sink::tick`], then [`Sink::social`] (issue 16),
//! then [`Sink::event`] for each controller event; after each camera frame's [`Sink::camera`],
//! [`Sink::event`] for each of the target tracker's events (`ControlEvent::Track`); and once at
//! the end [`Sink::finish`] with the run's metrics. A sink returns an error to stop the run (a
//! full disk); sinks are finished even after an error.
//!
//! Adding an output is a new file with a type that implements `Sink`, and one line where the
//! run chooses its sinks (`sim::sinks`), or a sink lent by the caller (`Sim::add_sink`).

use std::sync::Arc;

use crate::control::{ControlEvent, Status, WheelCommand};
use crate::error::Result;
use crate::geom::Pose2;
use crate::output::report::Metrics;
use crate::output::social::SocialTick;
use crate::render::Frame;
use crate::sensors::laser::LaserScan;
use crate::vision::Detection;
use crate::world::ColliderKind;
use crate::world::truth::ShirtTruth;

/// One control tick: what the controller did, and ground truth for logs and metrics.
#[derive(Debug, Clone, Copy)]
pub struct Tick {
    /// Simulated time, s.
    pub t: f64,
    /// The robot's ground-truth pose in the world (x, y m; yaw rad).
    pub robot: Pose2,
    /// The robot's odometry pose in the odometry frame (which starts at the robot's start
    /// pose).
    pub odom: Pose2,
    /// The person's ground-truth position, m, when the scene has one.
    pub human: Option<(f64, f64)>,
    /// The command the controller gave at this tick.
    pub cmd: WheelCommand,
    /// The controller's state name.
    pub state: &'static str,
    /// What the controller believes (odometry frame).
    pub status: Status,
    /// The robot's gap to the nearest obstacle, m (`None` without obstacles).
    pub clearance: Option<f64>,
    /// The id of the track the detector follows (issue 16), also while it coasts; `None`
    /// with the tracker off, the oracle, or no track.
    pub track_id: Option<u32>,
}

/// A camera frame as the controller saw it, with its ground truth.
#[derive(Debug, Clone)]
pub struct CameraSeen {
    /// The frame's index in the run, from 0.
    pub index: u64,
    /// Capture time, s.
    pub t: f64,
    /// What the detector (or the oracle) reported.
    pub detection: Option<Detection>,
    /// Ground truth at capture (`None` when the scene has no person).
    pub truth: Option<ShirtTruth>,
    /// Ground truth: the id of the person the detection lies on (`None`: no detection, or
    /// it lies on no one).
    pub person: Option<u32>,
    /// The rendered pixels, when a sink asked for this frame and the run renders.
    pub frame: Option<Arc<Frame>>,
}

/// A contact the robot began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Simulated time, s.
    pub t: f64,
    /// What the robot touched.
    pub kind: ColliderKind,
    /// The robot's ground-truth position, m.
    pub x: f64,
    /// See `x`.
    pub y: f64,
}

/// A consumer of what a run produces. Every method has a do-nothing default.
pub trait Sink {
    /// True when this sink wants the pixels of camera frame `index` (from 0).
    fn wants_camera_frame(&self, index: u64) -> bool {
        let _ = index;
        false
    }

    /// True when this sink wants an overview frame rendered beside camera frame `index`.
    fn wants_overview_frame(&self, index: u64) -> bool {
        let _ = index;
        false
    }

    /// A contact the robot began.
    fn contact(&mut self, contact: &Contact) -> Result<()> {
        let _ = contact;
        Ok(())
    }

    /// A laser scan.
    fn scan(&mut self, scan: &LaserScan) -> Result<()> {
        let _ = scan;
        Ok(())
    }

    /// The rear sonar ring's echoes at time `t` (robot base frame, m), read with each scan in
    /// runs whose robot has the ring.
    fn sonar(&mut self, t: f64, echoes: &[(f64, f64)]) -> Result<()> {
        let _ = (t, echoes);
        Ok(())
    }

    /// A camera frame read back and detected.
    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        let _ = seen;
        Ok(())
    }

    /// An overview frame.
    fn overview(&mut self, frame: &Arc<Frame>) -> Result<()> {
        let _ = frame;
        Ok(())
    }

    /// A control tick.
    fn tick(&mut self, tick: &Tick) -> Result<()> {
        let _ = tick;
        Ok(())
    }

    /// The social metrics' ground truth of a control tick (issue 16), after [`Sink::tick`].
    fn social(&mut self, tick: &SocialTick<'_>) -> Result<()> {
        let _ = tick;
        Ok(())
    }

    /// A controller event, logged after the tick it happened in; `robot` is the robot's
    /// ground-truth pose then.
    fn event(&mut self, event: &ControlEvent, robot: Pose2) -> Result<()> {
        let _ = (event, robot);
        Ok(())
    }

    /// The run is over: write what is left. Called once, after an error too.
    fn finish(&mut self, metrics: &Metrics) -> Result<()> {
        let _ = metrics;
        Ok(())
    }
}

/// A sink lent by the caller, who reads it after the run.
impl<S: Sink + ?Sized> Sink for &mut S {
    fn wants_camera_frame(&self, index: u64) -> bool {
        (**self).wants_camera_frame(index)
    }
    fn wants_overview_frame(&self, index: u64) -> bool {
        (**self).wants_overview_frame(index)
    }
    fn contact(&mut self, contact: &Contact) -> Result<()> {
        (**self).contact(contact)
    }
    fn scan(&mut self, scan: &LaserScan) -> Result<()> {
        (**self).scan(scan)
    }
    fn sonar(&mut self, t: f64, echoes: &[(f64, f64)]) -> Result<()> {
        (**self).sonar(t, echoes)
    }
    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        (**self).camera(seen)
    }
    fn overview(&mut self, frame: &Arc<Frame>) -> Result<()> {
        (**self).overview(frame)
    }
    fn tick(&mut self, tick: &Tick) -> Result<()> {
        (**self).tick(tick)
    }
    fn social(&mut self, tick: &SocialTick<'_>) -> Result<()> {
        (**self).social(tick)
    }
    fn event(&mut self, event: &ControlEvent, robot: Pose2) -> Result<()> {
        (**self).event(event, robot)
    }
    fn finish(&mut self, metrics: &Metrics) -> Result<()> {
        (**self).finish(metrics)
    }
}
