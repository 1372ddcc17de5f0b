//! Controllers: what turns observations into wheel commands.
//!
//! A controller sees only an [`Observation`]: what a real robot would have. It never reads the
//! world or the ground truth.

pub mod avoid;
pub mod cause;
pub mod event;
pub mod face;
pub mod follower;
pub mod potential;
pub mod registry;
pub mod safety;
pub mod script;
#[cfg(test)]
mod testkit;
pub mod vfh;

use crate::geom::Pose2;
use crate::types::{Detection, LaserScan};

pub use crate::types::WheelCommand;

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
    /// The rear sonar ring's echoes at the latest laser scan (robot frame, m; empty without a
    /// ring, [`crate::sensors::sonar`]).
    pub sonar: &'a [(f64, f64)],
}

pub use cause::{AfterAvoid, AvoidEnd, Cause};
pub use event::{ControlEvent, FollowerEvent, State, Status};
pub use follower::Follower;
pub use registry::{build, builtin_names};
pub use script::Script;

/// A controller: turns what the robot knows into wheel commands, one control tick at a time.
///
/// The run calls [`Controller::update`] at the control rate, then drains its events into the
/// logs and metrics. Adding one is a new file under `src/control/` and one line in
/// [`registry`]; a scene picks it by name (`controller: Named("face_target")`).
pub trait Controller: Send {
    /// One control tick.
    fn update(&mut self, obs: &Observation) -> WheelCommand;

    /// Moves the events logged since the last call into `out` (none by default).
    fn take_events(&mut self, out: &mut Vec<ControlEvent>) {
        let _ = out;
    }

    /// The state name for `trajectory.csv`'s `state` column and the metrics' time per state.
    fn state_name(&self) -> &'static str;

    /// What the controller believes now, for displays and recordings.
    fn status(&self) -> Status {
        Status::default()
    }
}
