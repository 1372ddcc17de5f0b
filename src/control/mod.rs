//! Controllers: what turns observations into wheel commands.
//!
//! A controller sees only an [`Observation`]: what a real robot would have. It never reads the
//! world or the ground truth.

pub mod avoid;
pub mod follower;
pub mod potential;
pub mod safety;
pub mod script;
#[cfg(test)]
mod testkit;
pub mod vfh;

use serde::Serialize;

use crate::geom::Pose2;
use crate::sensors::laser::LaserScan;
use crate::vision::Detection;

/// A body velocity command for the differential drive.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct WheelCommand {
    /// Forward speed, m/s.
    pub v: f64,
    /// Turn rate, rad/s, counter-clockwise positive (REP 103: the paper's "turn right" is w < 0).
    pub w: f64,
}

impl WheelCommand {
    /// Standing still.
    pub const STOP: WheelCommand = WheelCommand { v: 0.0, w: 0.0 };
}

/// What the controller knows at a control tick.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Wheel-odometry pose of the robot in the odometry frame (starts at the origin).
    pub odom: Pose2,
    /// The latest laser scan, if one has been taken.
    pub scan: Option<&'a LaserScan>,
    /// Time of the latest camera frame, s, if one has been taken.
    pub frame_time: Option<f64>,
    /// The target found in the latest camera frame, or `None` when that frame showed none.
    pub detection: Option<&'a Detection>,
}

pub use follower::{Follower, FollowerEvent, State};
pub use script::Script;

/// The controller a run uses.
#[derive(Debug, Clone)]
pub enum Controller {
    /// The paper's follower.
    Follower(Box<Follower>),
    /// A timed script.
    Script(Script),
}

impl Controller {
    /// The controller a scene asks for.
    pub fn from_scene(scene: &crate::scene::SceneDef) -> Self {
        match &scene.controller {
            crate::scene::ControllerDef::Follower => {
                Controller::Follower(Box::new(Follower::new(&scene.follower, &scene.robot)))
            }
            crate::scene::ControllerDef::Script(steps) => Controller::Script(Script::new(steps)),
        }
    }

    /// One control tick.
    pub fn update(&mut self, obs: &Observation) -> WheelCommand {
        match self {
            Controller::Follower(f) => f.update(obs),
            Controller::Script(s) => s.update(obs),
        }
    }

    /// Moves the follower's events since the last call into `out` (a script has none).
    pub fn take_events(&mut self, out: &mut Vec<FollowerEvent>) {
        if let Controller::Follower(f) = self {
            out.extend(f.drain_events());
        }
    }

    /// The follower's state name, or `Script`.
    pub fn state_name(&self) -> &'static str {
        match self {
            Controller::Follower(f) => f.state().name(),
            Controller::Script(_) => "Script",
        }
    }
}
