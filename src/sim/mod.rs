//! The simulation loop: [`Sim`] borrows the scene and a GPU from its caller, owns the world,
//! the sensors and the controller, and [`Sim::tick`] runs one physics step in the order of the
//! design's diagram. What the run produces fans out to its [`Sink`]s.

pub mod eyes;
pub mod schedule;
pub mod sinks;
pub mod social_feed;
// The stage timings are an output; re-exported under their old path (issue 13).
pub use crate::output::stages;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::control::{ControlEvent, Controller, Observation, WheelCommand};
use crate::error::{Error, Result};
use crate::geom::Pose2;
use crate::output::metrics::{Metrics, MetricsAccumulator};
use crate::output::sink::{CameraSeen, Contact, Sink, Tick};
use crate::output::tracks::Track;
use crate::render::{Backend, Gpu};
use crate::scene::{SceneDef, VisionSource};
use crate::sensors::laser::{Laser, LaserScan};
use crate::sensors::odometry::Odometry;
use crate::sensors::sonar::Sonar;
use crate::vision::Detection;
use crate::world::World;
use eyes::{Eyes, Seen};
use schedule::Schedule;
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

/// Command-line overrides of a scene, applied by the caller before the run borrows it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `sim.duration`.
    pub duration: Option<f64>,
    /// Replaces `sim.seed`.
    pub seed: Option<u64>,
    /// Replaces `vision.source`.
    pub vision: Option<VisionSource>,
}

impl Overrides {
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

/// What a run writes, beyond what the scene says.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder; `None` writes nothing.
    pub out: Option<PathBuf>,
    /// PNG frame sequences to write.
    pub frames: FrameStreams,
    /// Write every N-th camera frame (1: all).
    pub frame_every: u64,
    /// Write `scans.jsonl`.
    pub log_scans: bool,
    /// Write `trajectory.png`.
    pub plot: bool,
    /// Faults to inject (tests).
    pub faults: FaultHooks,
    /// Record the run as MCAP (issue 19), to this file.
    pub mcap: Option<crate::output::mcap::McapOptions>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: None,
            frames: FrameStreams::default(),
            frame_every: 1,
            log_scans: false,
            plot: true,
            faults: FaultHooks::default(),
            mcap: None,
        }
    }
}

impl RunOptions {
    /// The PNG streams this run writes (none without an output folder).
    pub fn streams(&self) -> FrameStreams {
        if self.out.is_some() {
            self.frames
        } else {
            FrameStreams::default()
        }
    }

    /// True when a run of `scene` with these options renders, and so must be lent a GPU.
    pub fn needs_gpu(&self, scene: &SceneDef) -> bool {
        let f = self.streams();
        eyes::renders(scene, f.camera || self.mcap.is_some(), f.overview)
    }

    /// Opens a GPU on `backend` when a run of `scene` needs one.
    pub fn open_gpu(&self, scene: &SceneDef, backend: Backend) -> Result<Option<Gpu>> {
        if self.needs_gpu(scene) {
            Gpu::new(backend).map(Some)
        } else {
            Ok(None)
        }
    }
}

/// A running simulation of a scene it borrows, on a GPU its caller lends.
pub struct Sim<'a> {
    /// The scene (with the caller's overrides applied).
    pub scene: &'a SceneDef,
    /// The physics world. Between ticks the people's own state (velocities, clocks, paths)
    /// may already be the next step's, worked out while a camera frame was awaited
    /// ([`World::plan_ahead`]); their bodies stand where the last step left them. Change the
    /// world between ticks only through a `Driven` person (no plan is made ahead then).
    pub world: World,
    /// Wheel odometry, the controller's pose source.
    pub odometry: Odometry,
    /// The laser scanner.
    pub laser: Laser,
    /// The rear sonar ring, when the scene has one.
    pub sonar: Option<Sonar>,
    /// Its echoes at the latest laser scan (robot frame, m).
    pub sonar_echoes: Vec<(f64, f64)>,
    /// The controller.
    pub controller: Box<dyn Controller>,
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
    eyes: Eyes<'a>,
    schedule: Schedule,
    /// Camera frames captured, and seen, so far.
    captured: u64,
    seen: u64,
    metrics: MetricsAccumulator,
    sinks: Vec<Box<dyn Sink + 'a>>,
    events: Vec<ControlEvent>,
    /// The paths drawn on overview frames (person, robot), when overview frames are rendered.
    overview_tracks: Option<(Track, Track)>,
    /// Issue 16: the social metrics' input kept between control ticks.
    social: social_feed::SocialFeed,
    /// Whether the next step's people may be worked out while a camera frame is awaited
    /// ([`World::plan_ahead`]): not when someone is `Driven`, whose velocity the caller sets
    /// between ticks.
    plan_ahead: bool,
    /// The time the next step's people took when worked out ahead: the physics stage's of
    /// that step.
    ahead_time: std::time::Duration,
    started: Instant,
}

impl<'a> Sim<'a> {
    /// A run of `scene` with `opts`, writing the run folder when `opts.out` is set. `gpu` is
    /// needed when the run renders ([`RunOptions::needs_gpu`]).
    pub fn new(scene: &'a SceneDef, gpu: Option<&'a Gpu>, opts: &RunOptions) -> Result<Sim<'a>> {
        Self::with_sinks(scene, gpu, opts, Vec::new())
    }

    /// As [`Sim::new`], with more sinks (a caller's window, recording or evaluation), fed
    /// before the run folder's files. A sink that wants any camera (or overview) frame must
    /// want frame 0: that is how the run knows to render them.
    pub fn with_sinks(
        scene: &'a SceneDef,
        gpu: Option<&'a Gpu>,
        opts: &RunOptions,
        extra: Vec<Box<dyn Sink + 'a>>,
    ) -> Result<Sim<'a>> {
        // The caller's overrides (--duration, --seed, --vision) pass the scene's own checks
        // (issue 14).
        crate::scene::validate::validate(scene).map_err(crate::scene::bounds::override_error)?;
        let controller = crate::control::build(scene)?;
        let world = World::build(scene)?;
        let odometry = Odometry::new(scene.robot.wheel_radius, scene.robot.track);
        let laser = Laser::new(&scene.laser, scene.sim.seed);
        let mut sinks = extra;
        sinks.extend(sinks::standard(scene, opts)?);
        let camera_frames = sinks.iter().any(|s| s.wants_camera_frame(0));
        let overview_frames = sinks.iter().any(|s| s.wants_overview_frame(0));
        let mut eyes = Eyes::new(scene, gpu, camera_frames, overview_frames)?;
        eyes.readback_fails_at = opts.faults.readback_fails_at;
        let source = match scene.vision.source {
            VisionSource::Camera => "camera",
            VisionSource::Oracle => "oracle",
        };
        let mut metrics = MetricsAccumulator::new(&scene.name, scene.sim.seed, source)
            .with_expect(scene.expect.clone());
        metrics.m.adapter = eyes.adapter();
        tracing::info!(
            scene = %scene.name,
            steps = scene.total_steps(),
            vision = source,
            adapter = metrics.m.adapter.as_deref().unwrap_or("none"),
            "run built"
        );
        let world_people_driven = world.people.iter().any(|h| h.is_driven());
        Ok(Sim {
            schedule: Schedule::of(scene),
            scan: laser.empty_scan(),
            scene,
            world,
            odometry,
            laser,
            sonar: Sonar::new(&scene.sonar, &scene.robot),
            sonar_echoes: Vec::new(),
            controller,
            cmd: WheelCommand::STOP,
            frame_time: None,
            detection: None,
            stages: StageTimes::default(),
            eyes,
            captured: 0,
            seen: 0,
            metrics,
            sinks,
            events: Vec::new(),
            overview_tracks: overview_frames.then(|| (Track::new(), Track::new())),
            social: social_feed::SocialFeed::new(&scene.robot),
            plan_ahead: !world_people_driven,
            ahead_time: std::time::Duration::ZERO,
            started: Instant::now(),
        })
    }

    /// Replaces the controller (before the first tick: a controller made by the caller).
    pub fn set_controller(&mut self, controller: Box<dyn Controller>) {
        self.controller = controller;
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

    /// The odometry frame's origin in the world: the robot's start pose.
    pub fn odom_origin(&self) -> Pose2 {
        let s = &self.scene.robot.start;
        Pose2::new(s.x, s.y, s.yaw_deg.to_radians())
    }

    /// Calls `f` on every sink, in order.
    fn fan(&mut self, mut f: impl FnMut(&mut dyn Sink) -> Result<()>) -> Result<()> {
        for s in &mut self.sinks {
            f(s.as_mut())?;
        }
        Ok(())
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
        let ahead = std::mem::take(&mut self.ahead_time);
        self.stages
            .add_duration(Stage::Physics, t0.elapsed() + ahead);
        // contacts the robot began this step, to the sinks
        if !self.world.new_contacts.is_empty() {
            let p = self.world.robot_pose();
            let t = self.world.time;
            for i in 0..self.world.new_contacts.len() {
                let c = Contact {
                    t,
                    kind: self.world.new_contacts[i],
                    x: p.x,
                    y: p.y,
                };
                self.fan(|s| s.contact(&c))?;
            }
        }
        let step = self.world.steps;
        let due = self.schedule.due(step);
        // laser.scan(&world) at its rate
        if due.laser {
            let t0 = Instant::now();
            self.laser
                .scan_into(&self.world, self.world.time, &mut self.scan);
            // the rear ring, read with the scan
            if let Some(sonar) = &self.sonar {
                sonar.read_into(&self.world, &mut self.sonar_echoes);
            }
            self.stages.add(Stage::Laser, t0);
            let t0 = Instant::now();
            for s in &mut self.sinks {
                s.scan(&self.scan)?;
                if self.sonar.is_some() {
                    s.sonar(self.world.time, &self.sonar_echoes)?;
                }
            }
            self.stages.add(Stage::Record, t0);
        }
        // camera.render(&gpu, &world) at its rate: labelled and submitted now, read back at
        // the next control tick while the GPU works on
        if due.camera {
            self.capture(step)?;
        }
        if due.control {
            // While the GPU finishes the frame read next: the next step's people, which the
            // command about to be worked out does not change (World::plan_ahead). Not on the
            // last step, which has no next.
            if self.plan_ahead && self.eyes.renders_before(step) && step < self.total_steps() {
                let t0 = Instant::now();
                self.world.plan_ahead(dt);
                self.ahead_time = t0.elapsed();
            }
            // vision.detect(&frame) on every frame taken before this step
            while self.eyes.has_before(step) {
                self.see_next()?;
            }
            // controller.update(&obs) at the control rate
            let t0 = Instant::now();
            let obs = Observation {
                time: self.world.time,
                odom: self.odometry.pose(),
                // No scan yet until the first fills the ranges.
                scan: (!self.scan.ranges.is_empty()).then_some(&self.scan),
                frame_time: self.frame_time,
                detection: self.detection.as_ref(),
                sonar: &self.sonar_echoes,
            };
            self.cmd = self.controller.update(&obs);
            self.stages.add(Stage::Control, t0);
            // record(): ground truth for logs and metrics only
            let t0 = Instant::now();
            self.record()?;
            self.stages.add(Stage::Record, t0);
        }
        Ok(())
    }

    /// A camera step: the label, the frame submitted, an overview frame when due.
    fn capture(&mut self, step: u64) -> Result<()> {
        let index = self.captured;
        self.captured += 1;
        let save = self.sinks.iter().any(|s| s.wants_camera_frame(index));
        let overview = self.sinks.iter().any(|s| s.wants_overview_frame(index));
        while self.eyes.full() {
            self.see_next()?;
        }
        let t0 = Instant::now();
        // issue 16 (tracker): the frame carries the odometry pose at capture
        let odom = self.odometry.pose();
        self.eyes.capture(&self.world, step, save, odom)?;
        self.stages.add(Stage::Render, t0);
        // The frame's ground truth, from the same world, while the GPU draws it.
        let t0 = Instant::now();
        self.eyes.label_last(&self.world);
        self.stages.add(Stage::Record, t0);
        if overview && let Some((human, robot)) = &self.overview_tracks {
            let t0 = Instant::now();
            let frame = self
                .eyes
                .overview(&self.world, human.points(), robot.points())?;
            self.stages.add(Stage::Render, t0);
            if let Some(f) = frame {
                let t0 = Instant::now();
                let f = Arc::new(f);
                self.fan(|s| s.overview(&f))?;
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

    /// A frame read back: its detection becomes the controller's, and it goes to the sinks.
    fn seen(&mut self, seen: Seen) -> Result<()> {
        self.frame_time = Some(seen.t);
        self.detection = seen.detection;
        let t0 = Instant::now();
        let person = self.eyes.person_of(&self.world, &seen);
        self.social.frame(seen.truth.as_ref(), person);
        let record = CameraSeen {
            index: self.seen,
            t: seen.t,
            detection: seen.detection,
            truth: seen.truth,
            person,
            frame: seen.frame.map(Arc::new),
        };
        self.seen += 1;
        self.metrics.camera(&record)?;
        self.fan(|s| s.camera(&record))?;
        // issue 16 (tracker): the tracker's events of this frame, to the metrics and sinks
        self.eyes.take_track_events(&mut self.events);
        if !self.events.is_empty() {
            let robot = self.world.robot_pose();
            let events = std::mem::take(&mut self.events);
            for ev in &events {
                Sink::event(&mut self.metrics, ev, robot)?;
                self.fan(|s| s.event(ev, robot))?;
            }
            self.events = events;
            self.events.clear();
        }
        self.stages.add(Stage::Record, t0);
        Ok(())
    }

    /// A control tick to the metrics and the sinks, then the controller's events.
    fn record(&mut self) -> Result<()> {
        let robot = self.world.robot_pose();
        let human = self.world.human_position();
        let tick = Tick {
            t: self.world.time,
            robot,
            odom: self.odometry.pose(),
            human,
            cmd: self.cmd,
            state: self.controller.state_name(),
            status: self.controller.status(),
            clearance: self.world.robot_clearance(),
            // issue 16 (tracker): the identity the detector follows
            track_id: self.eyes.track_id(),
        };
        if let Some((h, r)) = self.overview_tracks.as_mut() {
            r.push((robot.x, robot.y));
            if let Some(p) = human {
                h.push(p);
            }
        }
        Sink::tick(&mut self.metrics, &tick)?;
        self.fan(|s| s.tick(&tick))?;
        // Issue 16 (social metrics): the tick's ground truth for the field's metrics, built
        // in sim::social_feed (the target, the bystanders, the person each frame was on).
        let dt = self.schedule.control as f64 * self.scene.sim.dt;
        let mut bystanders = std::mem::take(&mut self.social.bystanders);
        let social = self.social.tick(&self.world, robot, dt, &mut bystanders);
        let fed =
            Sink::social(&mut self.metrics, &social).and_then(|()| self.fan(|s| s.social(&social)));
        self.social.bystanders = bystanders;
        fed?;
        self.controller.take_events(&mut self.events);
        let events = std::mem::take(&mut self.events);
        for ev in &events {
            tracing::debug!(?ev, "controller event");
            Sink::event(&mut self.metrics, ev, robot)?;
            self.fan(|s| s.event(ev, robot))?;
        }
        self.events = events;
        self.events.clear();
        Ok(())
    }

    /// Runs to the end, or until `stop` is set; `progress(step, total)` is called every few
    /// hundred steps. Returns the metrics (also written when the run has an output folder).
    pub fn run(mut self, stop: &AtomicBool, progress: impl FnMut(u64, u64)) -> Result<Metrics> {
        let result = self.run_steps(stop, progress);
        self.close(result)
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
    /// seen (unless the run failed), the metrics are finished and every sink is finished.
    /// Returns the metrics, or the first error: the run's own, else a sink's.
    pub fn close(mut self, result: Result<()>) -> Result<Metrics> {
        let mut result = result;
        if result.is_ok() {
            result = self.see_all();
        }
        if let Err(e) = &result {
            tracing::warn!(error = %e, t = self.world.time, "run ended by an error");
            self.metrics.m.error = Some(e.to_string());
        }
        let metrics = self.finish_metrics();
        let mut first: Option<Error> = result.err();
        for s in &mut self.sinks {
            if let Err(e) = s.finish(&metrics)
                && first.is_none()
            {
                first = Some(e);
            }
        }
        match first {
            Some(e) => Err(e),
            None => Ok(metrics),
        }
    }

    /// Reads and detects every frame still in flight.
    pub fn see_all(&mut self) -> Result<()> {
        while self.see_next()? {}
        Ok(())
    }

    /// The metrics with the timings and the world's totals filled in.
    fn finish_metrics(&mut self) -> Metrics {
        let wall = self.started.elapsed().as_secs_f64();
        let odom_world = self.odom_origin().compose(&self.odometry.pose());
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
        if let Some(h) = self.world.human() {
            m.path_lengths.human = h.walked;
        }
        let truth = self.world.robot_pose();
        m.odometry_error = odom_world.distance_to(truth.x, truth.y);
        m.stages = self.stages.report();
        std::mem::take(&mut self.metrics).finish()
    }
}
