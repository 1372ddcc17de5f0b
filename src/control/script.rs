//! A scripted controller: timed (v, w) commands played in order, then stop.

use super::{Controller, Observation, WheelCommand};
use crate::scene::ScriptStepDef;

/// Plays a list of timed commands.
#[derive(Debug, Clone)]
pub struct Script {
    /// (end time, command) for each step, end times increasing.
    steps: Vec<(f64, WheelCommand)>,
}

impl Script {
    /// A script from the scene's steps.
    pub fn new(steps: &[ScriptStepDef]) -> Self {
        let mut t = 0.0;
        let steps = steps
            .iter()
            .map(|s| {
                t += s.duration;
                (t, WheelCommand { v: s.v, w: s.w })
            })
            .collect();
        Self { steps }
    }

    /// The command in force at the observation's time; `STOP` after the last step.
    pub fn update(&mut self, obs: &Observation) -> WheelCommand {
        let i = self
            .steps
            .partition_point(|(end, _)| *end <= obs.time + 1e-9);
        self.steps.get(i).map(|s| s.1).unwrap_or(WheelCommand::STOP)
    }
}

impl Controller for Script {
    fn update(&mut self, obs: &Observation) -> WheelCommand {
        Script::update(self, obs)
    }

    fn state_name(&self) -> &'static str {
        "Script"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pose2;

    fn obs(t: f64) -> Observation<'static> {
        Observation {
            time: t,
            odom: Pose2::default(),
            scan: None,
            frame_time: None,
            detection: None,
            sonar: &[],
        }
    }

    #[test]
    fn plays_in_order_then_stops() {
        let mut s = Script::new(&[
            ScriptStepDef {
                duration: 1.0,
                v: 0.5,
                w: 0.0,
            },
            ScriptStepDef {
                duration: 2.0,
                v: 0.0,
                w: 1.0,
            },
        ]);
        assert_eq!(s.update(&obs(0.0)).v, 0.5);
        assert_eq!(s.update(&obs(0.99)).v, 0.5);
        assert_eq!(s.update(&obs(1.5)).w, 1.0);
        assert_eq!(s.update(&obs(3.0)), WheelCommand::STOP);
    }
}
