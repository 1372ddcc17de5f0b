//! The simulation loop: [`Sim`] owns the world, the sensors, the controller and the recorder,
//! and [`Sim::tick`] runs one physics step in the order of the design's diagram.

pub mod eyes;
pub mod recorder;
pub mod stages;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::control::{Controller, FollowerEvent, Observation, WheelCommand};
use crate::error::Result;
use crate::geom::Pose2;
use crate::output::frames::{FramesWritten, Stream};
use crate::output::log::TrajectoryRow;
use crate::output::metrics::{Metrics, MetricsAccumulator};
use crate::output::plot::PlotData;
use crate::render::Backend;
use crate::scene::{SceneDef, VisionSource};
use crate::sensors::laser::{Laser, LaserScan};
use crate::sensors::odometry::Odometry;
use crate::vision::Detection;
use crate::vision::eval::FrameRecord;
use crate::world::World;
use eyes::{Eyes, Seen};
use recorder::{RecordOptions, Recorder};
use stages::{Stage, StageTimes};

/// Which PNG frame sequences a run writes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStreams {
    /// `frames/camera_NNNNNN.png`: the robot's camera.
    pub camera: bool,
    /// `frames/overview_NNNNNN.png`: the overview camera.
    pub overview: bool,
}

impl FrameStreams {
    /// True when any stream is on.
    pub fn any(&self) -> bool {
        self.camera || self.overview
    }
}

/// Faults injected on purpose, to test how a run fails (none by default).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FaultHooks {
    /// Reading back this camera frame (0-based) fails as a lost GPU device would.
    pub readback_fails_at: Option<u64>,
    /// The run's log files take this many bytes in all, then fail as on a full disk.
    pub disk_bytes: Option<u64>,
}

/// Run options that override or extend the scene.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder; `None` writes nothing.
    pub out: Option<PathBuf>,
    /// Replaces `sim.duration`.
    pub duration: Option<f64>,
    /// Replaces `sim.seed`.
    pub seed: Option<u64>,
    /// Replaces `vision.source`.
    pub vision: Option<VisionSource>,
    /// PNG frame sequences to write.
    pub frames: FrameStreams,
    /// Write every N-th camera frame (1: all).
    pub frame_every: u64,
    /// Write `scans.jsonl`.
    pub log_scans: bool,
    /// The wgpu backend.
    pub backend: Backend,
    /// Write `trajectory.png`.
    pub plot: bool,
    /// Keep every camera frame's detection and label in memory, for [`Sim::frame_records`]
    /// (`followbot eval-vision`).
    pub keep_frame_records: bool,
    /// Faults to inject (tests).
    pub faults: FaultHooks,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: None,
            duration: None,
            seed: None,
            vision: None,
            frames: FrameStreams::default(),
            frame_every: 1,
            log_scans: false,
            backend: Backend::Auto,
            plot: true,
            keep_frame_records: false,
            faults: FaultHooks::default(),
        }
    }
}

impl RunOptions {
    /// Applies the overrides to a scene.
    pub fn apply(&self, scene: &mut SceneDef) {
        if let Some(d) = self.duration {
            scene.sim.duration = d;
        }
        if let Some(s) = self.seed {
            scene.sim.seed = s;
        }
        if let Some(v) = self.vision {
            scene.vision.source = v;
        }
    }
}

/// Paths kept for the overview frames and the plot: a point is added when the body has moved
/// `spacing` (1 cm at first); past [`MAX_TRACK_POINTS`] every other point is dropped and the
/// spacing doubled, so memory stays bounded however long the run.
#[derive(Debug, Clone)]
struct Track {
    points: Vec<(f32, f32)>,
    spacing: f32,
}

/// Most points a track holds before it is thinned.
const MAX_TRACK_POINTS: usize = 16_384;

impl Track {
    fn new() -> Self {
        Self {
            points: Vec::new(),
            spacing: 0.01,
        }
    }

    fn push(&mut self, p: (f64, f64)) {
        let p = (p.0 as f32, p.1 as f32);
        let far = self
            .points
            .last()
            .is_none_or(|l| (l.0 - p.0).hypot(l.1 - p.1) >= self.spacing);
        if !far {
            return;
        }
        if self.points.len() >= MAX_TRACK_POINTS {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.spacing *= 2.0;
        }
        self.points.push(p);
    }
}

/// What the overview and the plot draw besides the scene.
#[derive(Debug, Clone)]
struct Tracks {
    robot: Track,
    human: Track,
    dummy_points: Vec<(f64, f64)>,
    state_changes: Vec<(f64, f64, &'static str)>,
}

/// Most dummy points and state marks kept for the plot (the first ones; events.jsonl has all).
const MAX_MARKS: usize = 4096;

/// A running simulation.
pub struct Sim {
    /// The scene, with the run's overrides applied.
    pub scene: SceneDef,
    /// The physics world.
    pub world: World,
    /// Wheel odometry, the controller's pose source.
    pub odometry: Odometry,
    /// The laser scanner.
    pub laser: Laser,
    /// The controller.
    pub controller: Controller,
    /// The command in force.
    pub cmd: WheelCommand,
    /// The latest laser scan (no ranges until the first).
    pub scan: LaserScan,
    /// Time of the latest camera frame seen by the controller.
    pub frame_time: Option<f64>,
    /// The detection of that frame.
    pub detection: Option<Detection>,
    /// Per-stage timings.
    pub stages: StageTimes,
    eyes: Eyes,
    laser_every: u64,
    camera_every: u64,
    control_every: u64,
    frames: FrameStreams,
    frame_every: u64,
    camera_frames: u64,
    /// The odometry frame's origin in the world: the robot's start pose.
    odom_origin: Pose2,
    recorder: Option<Recorder>,
    metrics: MetricsAccumulator,
    events: Vec<FollowerEvent>,
    tracks: Tracks,
    records: Option<Vec<FrameRecord>>,
    started: Instant,
}

impl Sim {
    /// Builds a simulation of `scene` with `opts` applied.
    pub fn new(mut scene: SceneDef, opts: &RunOptions) -> Result<Sim> {
        opts.apply(&mut scene);
        // The overrides (--duration, --seed, --vision) pass the scene's own checks (issue 14).
        crate::scene::validate::validate(&scene).map_err(crate::scene::bounds::override_error)?;
        let world = World::build(&scene)?;
        let odometry = Odometry::new(scene.robot.wheel_radius, scene.robot.track);
        let controller = Controller::from_scene(&scene);
        let laser = Laser::new(&scene.laser, scene.sim.seed);
        let frames = if opts.out.is_some() {
            opts.frames
        } else {
            FrameStreams::default()
        };
        let mut eyes = Eyes::new(&scene, opts.backend, frames.camera, frames.overview)?;
        eyes.readback_fails_at = opts.faults.readback_fails_at;
        let recorder = match &opts.out {
            Some(dir) => Some(Recorder::new(
                dir,
                RecordOptions {
                    scans: opts.log_scans,
                    frames: frames.any(),
                    plot: opts.plot,
                    budget: opts
                        .faults
                        .disk_bytes
                        .map(|b| std::sync::Arc::new(std::sync::atomic::AtomicU64::new(b))),
                },
            )?),
            None => None,
        };
        let source = match scene.vision.source {
            VisionSource::Camera => "camera",
            VisionSource::Oracle => "oracle",
        };
        let mut metrics = MetricsAccumulator::new(&scene.name, scene.sim.seed, source)
            .with_expect(scene.expect.clone());
        metrics.m.adapter = eyes.adapter();
        let start = &scene.robot.start;
        tracing::info!(
            scene = %scene.name,
            steps = scene.total_steps(),
            vision = source,
            adapter = metrics.m.adapter.as_deref().unwrap_or("none"),
            "run built"
        );
        Ok(Sim {
            laser_every: scene.steps_per(scene.laser.rate_hz),
            camera_every: scene.steps_per(scene.camera.rate_hz),
            control_every: scene.steps_per(scene.sim.control_hz),
            odom_origin: Pose2::new(start.x, start.y, start.yaw_deg.to_radians()),
            scan: laser.empty_scan(),
            scene,
            world,
            odometry,
            laser,
            controller,
            cmd: WheelCommand::STOP,
            frame_time: None,
            detection: None,
            stages: StageTimes::default(),
            eyes,
            frames,
            frame_every: opts.frame_every.max(1),
            camera_frames: 0,
            recorder,
            metrics,
            events: Vec::new(),
            tracks: Tracks {
                robot: Track::new(),
                human: Track::new(),
                dummy_points: Vec::new(),
                state_changes: Vec::new(),
            },
            records: opts.keep_frame_records.then(Vec::new),
            started: Instant::now(),
        })
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.world.time
    }

    /// Physics steps in the whole run.
    pub fn total_steps(&self) -> u64 {
        self.scene.total_steps()
    }

    /// True when the run has reached its duration.
    pub fn done(&self) -> bool {
        self.world.steps >= self.total_steps()
    }

    /// Every camera frame's detection and label so far (with `keep_frame_records`).
    pub fn frame_records(&self) -> &[FrameRecord] {
        self.records.as_deref().unwrap_or(&[])
    }

    /// One physics step, and the sensors and controller that fall due on it.
    pub fn tick(&mut self) -> Result<()> {
        let dt = self.scene.sim.dt;
        // robot.apply(cmd), human.walk(dt), world.step(dt): rapier, contacts counted
        let t0 = Instant::now();
        self.world.robot.apply(&mut self.world.physics, self.cmd);
        self.world.step(dt);
        self.world.check_finite()?;
        // odometry.update(): from the wheel joints, not the body pose
        self.odometry
            .update(self.world.robot.wheel_angles(&self.world.physics));
        self.stages.add(Stage::Physics, t0);
        // contacts the robot began this step, into events.jsonl
        if !self.world.new_contacts.is_empty()
            && let Some(rec) = self.recorder.as_mut()
        {
            let p = self.world.robot_pose();
            for &kind in &self.world.new_contacts {
                rec.contact(self.world.time, kind, p.x, p.y)?;
            }
        }
        let step = self.world.steps;
        // laser.scan(&world) at its rate
        if step.is_multiple_of(self.laser_every) {
            let t0 = Instant::now();
            self.laser
                .scan_into(&self.world, self.world.time, &mut self.scan);
            self.stages.add(Stage::Laser, t0);
            if let Some(rec) = self.recorder.as_mut() {
                let t0 = Instant::now();
                rec.scan(&self.scan)?;
                self.stages.add(Stage::Record, t0);
            }
        }
        // camera.render(&gpu, &world) at its rate: labelled and submitted now, read back at
        // the next control tick while the GPU works on
        if step.is_multiple_of(self.camera_every) {
            self.capture(step)?;
        }
        if step.is_multiple_of(self.control_every) {
            // vision.detect(&frame) on every frame taken before this step
            while self.eyes.has_before(step) {
                self.see_next()?;
            }
            // follower.update(&obs) at the control rate
            let t0 = Instant::now();
            let obs = Observation {
                time: self.world.time,
                odom: self.odometry.pose(),
                // No scan yet until the first fills the ranges.
                scan: (!self.scan.ranges.is_empty()).then_some(&self.scan),
                frame_time: self.frame_time,
                detection: self.detection.as_ref(),
            };
            self.cmd = self.controller.update(&obs);
            self.stages.add(Stage::Control, t0);
            // recorder.record(): ground truth for logs and metrics only
            let t0 = Instant::now();
            self.record()?;
            self.stages.add(Stage::Record, t0);
        }
        Ok(())
    }

    /// A camera step: the label, the frame submitted, an overview frame when due.
    fn capture(&mut self, step: u64) -> Result<()> {
        let index = self.camera_frames;
        self.camera_frames += 1;
        let due = index.is_multiple_of(self.frame_every);
        let t0 = Instant::now();
        let truth = self.eyes.label(&self.world);
        self.stages.add(Stage::Record, t0);
        while self.eyes.full() {
            self.see_next()?;
        }
        let t0 = Instant::now();
        self.eyes
            .capture(&self.world, step, truth, due && self.frames.camera)?;
        self.stages.add(Stage::Render, t0);
        if due && self.frames.overview {
            let t0 = Instant::now();
            let frame = self.eyes.overview(
                &self.world,
                &self.tracks.human.points,
                &self.tracks.robot.points,
            )?;
            self.stages.add(Stage::Render, t0);
            if let (Some(f), Some(rec)) = (frame, self.recorder.as_mut()) {
                let t0 = Instant::now();
                rec.frame(Stream::Overview, f)?;
                self.stages.add(Stage::Record, t0);
            }
        }
        Ok(())
    }

    /// Reads back and detects the oldest frame in flight; false when there was none.
    fn see_next(&mut self) -> Result<bool> {
        let t0 = Instant::now();
        let Some((seen, ready)) = self.eyes.see_one()? else {
            return Ok(false);
        };
        // The wait for the GPU (and a copy of a frame to be written) is readback; the
        // detection on the mapped pixels after it is detect.
        self.stages.add_span(Stage::Readback, t0, ready);
        self.stages.add(Stage::Detect, ready);
        self.seen(seen)?;
        Ok(true)
    }

    /// A frame read back: its detection becomes the controller's, and it is logged.
    fn seen(&mut self, mut seen: Seen) -> Result<()> {
        self.frame_time = Some(seen.t);
        self.detection = seen.detection;
        let t0 = Instant::now();
        let visible = seen.truth.is_some_and(|t| t.visible);
        self.metrics
            .camera_frame(seen.t, visible, seen.detection.is_some());
        if let Some(records) = self.records.as_mut()
            && let Some(t) = &seen.truth
        {
            records.push(FrameRecord {
                detected: seen.detection,
                truth: eyes::ground_truth(t),
            });
        }
        if let Some(rec) = self.recorder.as_mut() {
            rec.vision(&seen)?;
            if let Some(f) = seen.frame.take() {
                rec.frame(Stream::Camera, f)?;
            }
        }
        self.stages.add(Stage::Record, t0);
        Ok(())
    }

    fn record(&mut self) -> Result<()> {
        let truth = self.world.robot_pose();
        let human = self.world.human_position();
        let state = self.controller.state_name();
        let clearance = self.world.robot_clearance();
        self.metrics
            .tick(self.world.time, (truth.x, truth.y), human, state, clearance);
        self.tracks.robot.push((truth.x, truth.y));
        if let Some(h) = human {
            self.tracks.human.push(h);
        }
        self.controller.take_events(&mut self.events);
        for ev in self.events.drain(..) {
            tracing::debug!(?ev, "follower event");
            self.metrics.event(&ev);
            match &ev {
                FollowerEvent::State { to, .. } if self.tracks.state_changes.len() < MAX_MARKS => {
                    self.tracks
                        .state_changes
                        .push((truth.x, truth.y, to.name()));
                }
                FollowerEvent::DummyPoint { x, y, .. }
                    if self.tracks.dummy_points.len() < MAX_MARKS =>
                {
                    let p = self.odom_origin.transform_point(*x, *y);
                    self.tracks.dummy_points.push(p);
                }
                _ => {}
            }
            if let Some(rec) = self.recorder.as_mut() {
                rec.event(&ev)?;
            }
        }
        if let Some(rec) = self.recorder.as_mut() {
            rec.row(&TrajectoryRow {
                t: self.world.time,
                truth,
                odom: self.odometry.pose(),
                human: human.unwrap_or((f64::NAN, f64::NAN)),
                cmd: self.cmd,
                state,
            })?;
        }
        Ok(())
    }

    /// Runs to the end, or until `stop` is set; `progress(step, total)` is called every few
    /// hundred steps. Returns the metrics (also written when the run has an output folder).
    pub fn run(mut self, stop: &AtomicBool, progress: impl FnMut(u64, u64)) -> Result<Metrics> {
        let result = self.run_steps(stop, progress);
        self.close(result).map(|(m, _)| m)
    }

    /// Steps to the end or until `stop` is set, without closing the run.
    pub fn run_steps(
        &mut self,
        stop: &AtomicBool,
        mut progress: impl FnMut(u64, u64),
    ) -> Result<()> {
        let total = self.total_steps();
        let mut result = Ok(());
        while !self.done() {
            if stop.load(Ordering::Relaxed) {
                self.metrics.m.interrupted = true;
                break;
            }
            if let Err(e) = self.tick() {
                result = Err(e);
                break;
            }
            if self.world.steps.is_multiple_of(256) {
                progress(self.world.steps, total);
            }
        }
        progress(self.world.steps, total);
        result
    }

    /// Closes the run after `result` (the stepping's outcome): the frames still in flight are
    /// seen (unless the run failed), the metrics are finished and the files written. Returns
    /// the metrics and the frame counts, or the first error (the run's own, else a file's).
    pub fn close(mut self, result: Result<()>) -> Result<(Metrics, FramesWritten)> {
        let mut result = result;
        if result.is_ok() {
            result = self.see_all();
        }
        if let Err(e) = &result {
            tracing::warn!(error = %e, t = self.world.time, "run ended by an error");
            self.metrics.m.error = Some(e.to_string());
        }
        let (metrics, frames) = self.finish()?;
        result.map(|_| (metrics, frames))
    }

    /// Reads and detects every frame still in flight.
    pub fn see_all(&mut self) -> Result<()> {
        while self.see_next()? {}
        Ok(())
    }

    /// The metrics as they stand, with the timings and the world's totals filled in.
    fn finish(mut self) -> Result<(Metrics, FramesWritten)> {
        let wall = self.started.elapsed().as_secs_f64();
        let m = &mut self.metrics.m;
        m.sim_seconds = self.world.time;
        m.wall_seconds = wall;
        m.real_time_factor = if wall > 0.0 {
            self.world.time / wall
        } else {
            0.0
        };
        m.steps = self.world.steps;
        m.collisions = self.world.contacts;
        m.path_lengths.robot_odometry = self.odometry.distance;
        if let Some(h) = &self.world.human {
            m.path_lengths.human = h.walked;
        }
        let truth = self.world.robot_pose();
        let odom_world = self.odom_origin.compose(&self.odometry.pose());
        m.odometry_error = odom_world.distance_to(truth.x, truth.y);
        m.stages = self.stages.report();
        let metrics = self.metrics.finish();
        let frames = match self.recorder.take() {
            Some(rec) => {
                let human: Vec<(f64, f64)> = widen(&self.tracks.human.points);
                let robot: Vec<(f64, f64)> = widen(&self.tracks.robot.points);
                let plot = PlotData {
                    scene: &self.scene,
                    human: &human,
                    robot: &robot,
                    dummy_points: &self.tracks.dummy_points,
                    state_changes: &self.tracks.state_changes,
                    title: "",
                };
                rec.finish(&metrics, &plot)?
            }
            None => FramesWritten::default(),
        };
        Ok((metrics, frames))
    }
}

fn widen(path: &[(f32, f32)]) -> Vec<(f64, f64)> {
    path.iter().map(|&(x, y)| (x as f64, y as f64)).collect()
}
