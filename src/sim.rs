//! The simulation loop: [`Sim`] owns the world, the sensors, the controller and the recorder,
//! and [`Sim::tick`] runs one physics step in the order of the design's diagram.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::control::{Controller, Observation, WheelCommand};
use crate::error::Result;
use crate::output::log::{TRAJECTORY_HEADER, TrajectoryRow, create_dir};
use crate::output::metrics::{Metrics, MetricsAccumulator};
use crate::output::{AtomicFile, write_atomic};
use crate::scene::{SceneDef, VisionSource};
use crate::sensors::laser::LaserScan;
use crate::sensors::odometry::Odometry;
use crate::vision::Detection;
use crate::world::World;

/// Run options that override or extend the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder; `None` writes nothing.
    pub out: Option<PathBuf>,
    /// Replaces `sim.duration`.
    pub duration: Option<f64>,
    /// Replaces `sim.seed`.
    pub seed: Option<u64>,
    /// Replaces `vision.source`.
    pub vision: Option<VisionSource>,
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

/// Files open during a run.
struct Recorder {
    dir: PathBuf,
    trajectory: AtomicFile,
    line: String,
}

impl Recorder {
    fn new(dir: &Path) -> Result<Self> {
        create_dir(dir)?;
        let mut trajectory = AtomicFile::create(&dir.join("trajectory.csv"))?;
        trajectory.write_all(TRAJECTORY_HEADER.as_bytes())?;
        Ok(Self {
            dir: dir.to_path_buf(),
            trajectory,
            line: String::with_capacity(256),
        })
    }

    fn row(&mut self, row: &TrajectoryRow) -> Result<()> {
        self.line.clear();
        row.write_csv(&mut self.line);
        self.trajectory.write_all(self.line.as_bytes())
    }

    fn finish(self, metrics: &Metrics) -> Result<()> {
        self.trajectory.commit()?;
        let json = serde_json::to_vec_pretty(metrics).map_err(|e| crate::Error::Io {
            op: "serializing",
            path: self.dir.join("metrics.json"),
            source: std::io::Error::other(e),
        })?;
        write_atomic(&self.dir.join("metrics.json"), &json)
    }
}

/// A running simulation.
pub struct Sim {
    /// The scene, with the run's overrides applied.
    pub scene: SceneDef,
    /// The physics world.
    pub world: World,
    /// Wheel odometry, the controller's pose source.
    pub odometry: Odometry,
    /// The controller.
    pub controller: Controller,
    /// The command in force.
    pub cmd: WheelCommand,
    /// The latest laser scan.
    pub scan: Option<LaserScan>,
    /// Time of the latest camera frame.
    pub frame_time: Option<f64>,
    /// The detection of the latest camera frame.
    pub detection: Option<Detection>,
    control_every: u64,
    recorder: Option<Recorder>,
    metrics: MetricsAccumulator,
    started: Instant,
}

impl Sim {
    /// Builds a simulation of `scene` with `opts` applied.
    pub fn new(mut scene: SceneDef, opts: &RunOptions) -> Result<Sim> {
        opts.apply(&mut scene);
        let world = World::build(&scene)?;
        let odometry = Odometry::new(scene.robot.wheel_radius, scene.robot.track);
        let controller = Controller::from_scene(&scene);
        let recorder = opts.out.as_deref().map(Recorder::new).transpose()?;
        let source = match scene.vision.source {
            VisionSource::Camera => "camera",
            VisionSource::Oracle => "oracle",
        };
        let metrics = MetricsAccumulator::new(&scene.name, scene.sim.seed, source);
        Ok(Sim {
            control_every: scene.steps_per(scene.sim.control_hz),
            scene,
            world,
            odometry,
            controller,
            cmd: WheelCommand::STOP,
            scan: None,
            frame_time: None,
            detection: None,
            recorder,
            metrics,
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

    /// One physics step, and the sensors and controller that fall due on it.
    pub fn tick(&mut self) -> Result<()> {
        let dt = self.scene.sim.dt;
        // robot.apply(cmd): wheel motor targets from the last command
        self.world.robot.apply(&mut self.world.physics, self.cmd);
        // human.walk(dt), world.step(dt): rapier, contacts counted
        self.world.step(dt);
        // odometry.update(): from the wheel joints, not the body pose
        self.odometry
            .update(self.world.robot.wheel_angles(&self.world.physics));
        let step = self.world.steps;
        // follower.update(&obs) at the control rate
        if step.is_multiple_of(self.control_every) {
            self.control()?;
        }
        Ok(())
    }

    fn control(&mut self) -> Result<()> {
        let obs = Observation {
            time: self.world.time,
            odom: self.odometry.pose(),
            scan: self.scan.as_ref(),
            frame_time: self.frame_time,
            detection: self.detection.as_ref(),
        };
        self.cmd = self.controller.update(&obs);
        // recorder.record(): ground truth for logs and metrics only
        let truth = self.world.robot_pose();
        let human = self.world.human_position();
        let state = self.controller.state_name();
        let clearance = self.world.robot_clearance();
        self.metrics
            .tick(self.world.time, (truth.x, truth.y), human, state, clearance);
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
    pub fn run(mut self, stop: &AtomicBool, mut progress: impl FnMut(u64, u64)) -> Result<Metrics> {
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
        if let Err(e) = &result {
            self.metrics.m.error = Some(e.to_string());
        }
        let metrics = self.finish()?;
        result.map(|_| metrics)
    }

    /// Closes the run: final metrics, and the output files when there is a folder.
    pub fn finish(mut self) -> Result<Metrics> {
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
        let start = &self.scene.robot.start;
        let base = crate::geom::Pose2::new(start.x, start.y, start.yaw_deg.to_radians());
        let odom_world = base.compose(&self.odometry.pose());
        m.odometry_error = odom_world.distance_to(truth.x, truth.y);
        let metrics = self.metrics.finish();
        if let Some(rec) = self.recorder.take() {
            rec.finish(&metrics)?;
        }
        Ok(metrics)
    }
}
