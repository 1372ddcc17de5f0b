//! Run metrics: accumulated from ground truth at every control tick, written as
//! `metrics.json` at the end of a run.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::world::ContactCounts;

/// Robot contacts, as `metrics.json` reports them.
pub type Collisions = ContactCounts;

/// Path lengths, m.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PathLengths {
    /// The robot's base, ground truth.
    pub robot: f64,
    /// The robot's base, by wheel odometry.
    pub robot_odometry: f64,
    /// The person.
    pub human: f64,
}

/// Robot-person distance statistics over control ticks, m.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Following {
    /// Mean distance.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Smallest distance.
    pub min: f64,
    /// Time spent closer than 0.8 m, s.
    pub time_under_0_8: f64,
}

/// Everything `metrics.json` holds.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Scene name.
    pub scene: String,
    /// Seed used.
    pub seed: u64,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// True when the run was stopped early (Ctrl-C, SIGTERM).
    pub interrupted: bool,
    /// An error that ended the run early, if any.
    pub error: Option<String>,
    /// Where detections came from: `camera` or `oracle`.
    pub vision_source: String,
    /// GPU adapter used for rendering, if any.
    pub adapter: Option<String>,
    /// Robot contacts.
    pub collisions: Collisions,
    /// Path lengths.
    pub path_lengths: PathLengths,
    /// Final odometry position error against ground truth, m.
    pub odometry_error: f64,
    /// Robot-person distance statistics (absent without a person).
    pub following: Option<Following>,
    /// Final robot-person distance, m.
    pub final_distance: Option<f64>,
    /// Smallest ground-truth gap between the robot and any obstacle, m (absent without obstacles).
    pub min_clearance: Option<f64>,
    /// Time in each controller state, s.
    pub state_seconds: BTreeMap<String, f64>,
    /// Wall-clock time of each stage of the tick.
    pub stages: Vec<crate::sim::stages::StageReport>,
}

/// Accumulates [`Metrics`] tick by tick.
#[derive(Debug, Clone, Default)]
pub struct MetricsAccumulator {
    /// The metrics so far.
    pub m: Metrics,
    n: u64,
    sum: f64,
    sum_sq: f64,
    last_robot: Option<(f64, f64)>,
    last_t: Option<f64>,
}

impl MetricsAccumulator {
    /// Starts metrics for a scene.
    pub fn new(scene: &str, seed: u64, vision_source: &str) -> Self {
        Self {
            m: Metrics {
                scene: scene.to_string(),
                seed,
                vision_source: vision_source.to_string(),
                ..Metrics::default()
            },
            ..Self::default()
        }
    }

    /// Records one control tick of ground truth.
    pub fn tick(
        &mut self,
        t: f64,
        robot: (f64, f64),
        human: Option<(f64, f64)>,
        state: &str,
        clearance: Option<f64>,
    ) {
        let dt = self.last_t.map(|l| t - l).unwrap_or(0.0);
        self.last_t = Some(t);
        if let Some(l) = self.last_robot.replace(robot) {
            self.m.path_lengths.robot += (robot.0 - l.0).hypot(robot.1 - l.1);
        }
        *self.m.state_seconds.entry(state.to_string()).or_insert(0.0) += dt;
        if let Some(h) = human {
            let d = (h.0 - robot.0).hypot(h.1 - robot.1);
            self.n += 1;
            self.sum += d;
            self.sum_sq += d * d;
            let f = self.m.following.get_or_insert(Following {
                min: f64::INFINITY,
                ..Following::default()
            });
            f.min = f.min.min(d);
            if d < 0.8 {
                f.time_under_0_8 += dt;
            }
            self.m.final_distance = Some(d);
        }
        if let Some(c) = clearance {
            self.m.min_clearance = Some(self.m.min_clearance.map_or(c, |m| m.min(c)));
        }
    }

    /// Records one camera frame (merged from the metrics branch).
    pub fn camera_frame(&mut self, _t: f64, _visible: bool, _detected: bool) {}

    /// Records one follower event (merged from the metrics branch).
    pub fn event(&mut self, _ev: &crate::control::FollowerEvent) {}

    /// Finishes the statistics.
    pub fn finish(mut self, _expect: Option<&crate::scene::ExpectDef>) -> Metrics {
        if let Some(f) = self.m.following.as_mut() {
            let n = self.n.max(1) as f64;
            f.mean = self.sum / n;
            f.std = (self.sum_sq / n - f.mean * f.mean).max(0.0).sqrt();
        }
        self.m
    }
}
