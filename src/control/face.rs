//! The smallest useful controller: stand still and turn toward the latest detection. It shows
//! the controller seam (one file and one line in the registry) and serves as a baseline.

use super::{Controller, Observation, State, Status, WheelCommand};
use crate::scene::FollowerDef;

/// Turns in place toward the target; never drives forward.
#[derive(Debug, Clone)]
pub struct FaceTarget {
    turn_gain: f64,
    max_turn_rate: f64,
    seen: bool,
}

impl FaceTarget {
    /// Uses the follower's turn gain and turn-rate limit.
    pub fn new(def: &FollowerDef) -> Self {
        Self {
            turn_gain: def.turn_gain,
            max_turn_rate: def.max_turn_rate.abs(),
            seen: false,
        }
    }
}

impl Controller for FaceTarget {
    fn update(&mut self, obs: &Observation) -> WheelCommand {
        let Some(d) = obs.detection.filter(|d| d.x.is_finite() && d.y.is_finite()) else {
            return WheelCommand::STOP;
        };
        self.seen = true;
        let theta = d.y.atan2(d.x);
        let w = (self.turn_gain * theta).clamp(-self.max_turn_rate, self.max_turn_rate);
        WheelCommand { v: 0.0, w }
    }

    fn state_name(&self) -> &'static str {
        self.state().name()
    }

    fn status(&self) -> Status {
        Status {
            state: Some(self.state()),
            ..Status::default()
        }
    }
}

impl FaceTarget {
    fn state(&self) -> State {
        if self.seen {
            State::Follow
        } else {
            State::Search
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pose2;
    use crate::types::Detection;

    #[test]
    fn turns_toward_the_detection_and_stands() {
        let mut c = FaceTarget::new(&FollowerDef::default());
        let obs = |det: Option<&'static Detection>| Observation {
            time: 0.0,
            odom: Pose2::default(),
            scan: None,
            frame_time: Some(0.0),
            detection: det,
            sonar: &[],
        };
        assert_eq!(c.update(&obs(None)), WheelCommand::STOP);
        assert_eq!(c.state_name(), "Search");
        let left: &'static Detection = Box::leak(Box::new(Detection {
            cx: 100.0,
            cy: 120.0,
            pixels: 400,
            bbox: [90, 100, 110, 140],
            rel_size: 0.005,
            bearing: 0.46,
            range: 2.24,
            x: 2.0,
            y: 1.0,
        }));
        let cmd = c.update(&obs(Some(left)));
        assert_eq!(cmd.v, 0.0);
        assert!(cmd.w > 0.0, "a target on the left turns left: {cmd:?}");
        assert_eq!(c.state_name(), "Follow");
    }
}
