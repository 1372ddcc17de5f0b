//! When each sensor and the controller fall due: the one place rates become step counts.
//! Every rate is a whole number of physics steps (validated), counted from the step counter,
//! never from the wall clock.

use crate::scene::SceneDef;

/// Steps between runs of each rate-driven stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Steps per laser scan.
    pub laser: u64,
    /// Steps per camera frame.
    pub camera: u64,
    /// Steps per control tick.
    pub control: u64,
}

/// Which stages fall due on a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Due {
    /// A laser scan.
    pub laser: bool,
    /// A camera frame.
    pub camera: bool,
    /// A control tick.
    pub control: bool,
}

impl Schedule {
    /// The scene's rates in steps.
    pub fn of(scene: &SceneDef) -> Self {
        Self {
            laser: scene.steps_per(scene.laser.rate_hz),
            camera: scene.steps_per(scene.camera.rate_hz),
            control: scene.steps_per(scene.sim.control_hz),
        }
    }

    /// What falls due on physics step `step` (counted from 1 after the first step).
    pub fn due(&self, step: u64) -> Due {
        Due {
            laser: step.is_multiple_of(self.laser),
            camera: step.is_multiple_of(self.camera),
            control: step.is_multiple_of(self.control),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rates_fall_on_whole_steps() {
        let scene = crate::scene::load_str("(name: \"rates\")", std::path::Path::new("t.ron"))
            .expect("a minimal scene");
        let s = Schedule::of(&scene);
        // 60 Hz physics: laser 10 Hz, camera 15 Hz, control 30 Hz
        assert_eq!((s.laser, s.camera, s.control), (6, 4, 2));
        let d = s.due(12);
        assert!(d.laser && d.camera && d.control);
        assert_eq!(
            s.due(2),
            Due {
                control: true,
                ..Due::default()
            }
        );
    }
}
