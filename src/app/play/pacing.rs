//! Simulated time paced to the wall clock: how many whole physics steps a frame runs.
//!
//! The simulation still advances by whole physics steps only; the pacer decides how many to
//! run before each window frame so that simulated time keeps up with the wall clock times the
//! speed (x0.25 to x8). Paused, it runs none, except one step when asked. When the simulation
//! cannot keep up, a frame runs at most [`MAX_STEPS_PER_FRAME`] and the lag is dropped rather
//! than caught up later in a burst. Pure: the caller passes the wall-clock time in seconds.

/// The speeds `+` and `-` step through.
pub const SPEEDS: [f64; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
/// Most physics steps in one frame (at x8 and 60 steps/s a 30 fps window needs 16).
pub const MAX_STEPS_PER_FRAME: u64 = 32;

/// The pacing state.
#[derive(Debug, Clone, PartialEq)]
pub struct Pacer {
    dt: f64,
    speed_index: usize,
    paused: bool,
    step_once: bool,
    /// Wall-clock time of the last frame, s.
    last_wall: Option<f64>,
    /// Simulated time owed, s (less than a step, or up to the frame's cap).
    owed: f64,
}

impl Pacer {
    /// A pacer for physics steps of `dt` seconds, at x1, running.
    pub fn new(dt: f64) -> Pacer {
        Pacer {
            dt,
            speed_index: 2,
            paused: false,
            step_once: false,
            last_wall: None,
            owed: 0.0,
        }
    }

    /// The speed factor.
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed_index]
    }

    /// Sets the speed to the nearest of [`SPEEDS`] at or below `speed` (x0.25 when below all).
    pub fn set_speed(&mut self, speed: f64) {
        self.speed_index = SPEEDS.iter().rposition(|&s| s <= speed).unwrap_or(0);
    }

    /// `+`: the next speed up (stays at x8).
    pub fn faster(&mut self) {
        self.speed_index = (self.speed_index + 1).min(SPEEDS.len() - 1);
    }

    /// `-`: the next speed down (stays at x0.25).
    pub fn slower(&mut self) {
        self.speed_index = self.speed_index.saturating_sub(1);
    }

    /// True while paused.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// `P`: pauses or resumes. Resuming does not owe the paused time.
    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.owed = 0.0;
        self.last_wall = None;
    }

    /// `N`: pauses, and the next frame runs exactly one step.
    pub fn step_once(&mut self) {
        self.paused = true;
        self.step_once = true;
        self.owed = 0.0;
    }

    /// The number of physics steps to run before the frame drawn at wall-clock time `wall`, s.
    pub fn steps_for_frame(&mut self, wall: f64) -> u64 {
        let elapsed = match self.last_wall {
            Some(w) if wall >= w => wall - w,
            _ => 0.0,
        };
        self.last_wall = Some(wall);
        if self.paused {
            return if std::mem::take(&mut self.step_once) {
                1
            } else {
                0
            };
        }
        self.owed += elapsed * self.speed();
        // Whole steps only; a little slack so that a frame exactly one step long runs one.
        let n = ((self.owed + 1e-9 * self.dt) / self.dt).floor().max(0.0) as u64;
        if n > MAX_STEPS_PER_FRAME {
            // Falling behind: run the cap and forget the rest (no burst later).
            self.owed = 0.0;
            return MAX_STEPS_PER_FRAME;
        }
        self.owed -= n as f64 * self.dt;
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1.0 / 60.0;

    /// Frames at a steady rate from a fake clock; the steps run in all.
    fn run(p: &mut Pacer, fps: f64, seconds: f64) -> u64 {
        let frames = (seconds * fps).round() as u64;
        let start = p.last_wall.unwrap_or(0.0);
        (1..=frames)
            .map(|i| p.steps_for_frame(start + i as f64 / fps))
            .sum()
    }

    #[test]
    fn real_time_keeps_the_wall_clock() {
        for fps in [24.0, 30.0, 60.0, 144.0] {
            let mut p = Pacer::new(DT);
            p.steps_for_frame(0.0);
            let steps = run(&mut p, fps, 10.0);
            // 10 s at 60 steps/s, give or take the step still owed.
            assert!((599..=600).contains(&steps), "{fps} fps: {steps} steps");
        }
    }

    #[test]
    fn speed_scales_and_is_bounded() {
        let mut p = Pacer::new(DT);
        p.set_speed(0.25);
        assert_eq!(p.speed(), 0.25);
        p.steps_for_frame(0.0);
        let steps = run(&mut p, 30.0, 8.0);
        assert!((119..=120).contains(&steps), "{steps}");
        for _ in 0..10 {
            p.faster();
        }
        assert_eq!(p.speed(), 8.0);
        let steps = run(&mut p, 30.0, 2.0);
        assert!((959..=960).contains(&steps), "{steps}");
        for _ in 0..10 {
            p.slower();
        }
        assert_eq!(p.speed(), 0.25);
        p.set_speed(3.0);
        assert_eq!(p.speed(), 2.0);
    }

    #[test]
    fn pause_runs_nothing_and_step_runs_one() {
        let mut p = Pacer::new(DT);
        p.steps_for_frame(0.0);
        p.toggle_pause();
        assert!(p.paused());
        assert_eq!(run(&mut p, 30.0, 5.0), 0);
        p.step_once();
        assert_eq!(p.steps_for_frame(100.0), 1);
        assert_eq!(p.steps_for_frame(101.0), 0);
        // N while running pauses after the one step.
        let mut q = Pacer::new(DT);
        q.steps_for_frame(0.0);
        q.step_once();
        assert_eq!(q.steps_for_frame(1.0), 1);
        assert!(q.paused());
        // Resuming owes nothing for the paused time.
        p.toggle_pause();
        assert_eq!(p.steps_for_frame(1000.0), 0);
        assert_eq!(p.steps_for_frame(1000.0 + 2.0 * DT), 2);
    }

    #[test]
    fn a_slow_frame_is_capped_not_caught_up() {
        let mut p = Pacer::new(DT);
        p.steps_for_frame(0.0);
        assert_eq!(p.steps_for_frame(5.0), MAX_STEPS_PER_FRAME);
        // The lag is dropped: the next frame owes only its own time.
        assert_eq!(p.steps_for_frame(5.0 + 3.0 * DT), 3);
        // A clock that goes back runs nothing.
        assert_eq!(p.steps_for_frame(1.0), 0);
    }
}
