//! Keys and a gamepad's stick to the person's velocity: pure, unit-tested.
//!
//! Walking is 1.2 m/s and running 2.0 m/s (the paper's person walks at 2 m/s). Directions are
//! relative to the view: "forward" is the view's heading on the floor, so that W walks away
//! from the camera. A diagonal is as fast as a straight line.

/// Walking speed, m/s.
pub const WALK_SPEED: f64 = 1.2;
/// Running speed (Shift, or the gamepad's run button), m/s: the paper's 2 m/s.
pub const RUN_SPEED: f64 = 2.0;
/// A stick deflection below this (of full travel) reads as none.
pub const DEAD_ZONE: f64 = 0.15;

/// The direction keys held, and Shift.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Keys {
    /// W or Up.
    pub forward: bool,
    /// S or Down.
    pub back: bool,
    /// A or Left.
    pub left: bool,
    /// D or Right.
    pub right: bool,
    /// Shift: run.
    pub run: bool,
}

impl Keys {
    /// The union of two sets of held keys (the keyboard's and a script's).
    pub fn or(self, o: Keys) -> Keys {
        Keys {
            forward: self.forward || o.forward,
            back: self.back || o.back,
            left: self.left || o.left,
            right: self.right || o.right,
            run: self.run || o.run,
        }
    }

    /// Keys from a script's letters: `W`, `A`, `S`, `D` and `Shift` (`"W+D+Shift"`, any
    /// case, `+`, `,` or spaces between). An unknown name is an error naming it.
    pub fn parse(s: &str) -> std::result::Result<Keys, String> {
        let mut k = Keys::default();
        for name in s.split(['+', ',', ' ']).filter(|n| !n.is_empty()) {
            match name.to_ascii_lowercase().as_str() {
                "w" | "up" => k.forward = true,
                "s" | "down" => k.back = true,
                "a" | "left" => k.left = true,
                "d" | "right" => k.right = true,
                "shift" | "run" => k.run = true,
                other => {
                    return Err(format!(
                        "unknown key `{other}` (expected W, A, S, D, Up, Down, Left, Right, Shift)"
                    ));
                }
            }
        }
        Ok(k)
    }

    /// The velocity these keys ask for, world frame, m/s, when the view faces `view_yaw`
    /// (rad, counter-clockwise from +x). Opposite keys cancel.
    pub fn velocity(&self, view_yaw: f64) -> (f64, f64) {
        let f = f64::from(i8::from(self.forward) - i8::from(self.back));
        let l = f64::from(i8::from(self.left) - i8::from(self.right));
        let n = f.hypot(l);
        if n == 0.0 {
            return (0.0, 0.0);
        }
        let speed = if self.run { RUN_SPEED } else { WALK_SPEED };
        rotate(f / n * speed, l / n * speed, view_yaw)
    }
}

/// A stick's deflection `(x right, y up)`, each in -1..1, to a velocity, world frame, m/s:
/// nothing inside the dead zone, then the speed grows from 0 to the walking speed at full
/// deflection (the running speed with `run`); a deflection past the unit circle counts as 1.
pub fn stick_velocity(x: f64, y: f64, run: bool, view_yaw: f64) -> (f64, f64) {
    let (x, y) = (
        if x.is_finite() { x } else { 0.0 },
        if y.is_finite() { y } else { 0.0 },
    );
    let r = x.hypot(y);
    if r <= DEAD_ZONE {
        return (0.0, 0.0);
    }
    let amount = ((r.min(1.0) - DEAD_ZONE) / (1.0 - DEAD_ZONE)).clamp(0.0, 1.0);
    let speed = amount * if run { RUN_SPEED } else { WALK_SPEED };
    // Stick up is forward, stick right is the view's right (negative left).
    rotate(y / r * speed, -x / r * speed, view_yaw)
}

/// `(forward, left)` in a frame facing `yaw` to the world frame. Rounding residue (a
/// component under a nanometre per second, as cos(pi/2) leaves) is made exactly 0, so that
/// recordings read cleanly.
fn rotate(forward: f64, left: f64, yaw: f64) -> (f64, f64) {
    let (s, c) = yaw.sin_cos();
    let clean = |v: f64| if v.abs() < 1e-9 { 0.0 } else { v };
    (clean(forward * c - left * s), clean(forward * s + left * c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn speed(v: (f64, f64)) -> f64 {
        v.0.hypot(v.1)
    }

    #[test]
    fn no_keys_no_motion() {
        assert_eq!(Keys::default().velocity(0.3), (0.0, 0.0));
        let opposite = Keys {
            forward: true,
            back: true,
            ..Keys::default()
        };
        assert_eq!(opposite.velocity(0.0), (0.0, 0.0));
    }

    #[test]
    fn forward_follows_the_view() {
        let w = Keys {
            forward: true,
            ..Keys::default()
        };
        let v = w.velocity(0.0);
        assert!((v.0 - WALK_SPEED).abs() < 1e-12 && v.1.abs() < 1e-12);
        // Facing north (+y), W walks north and A walks west.
        let v = w.velocity(FRAC_PI_2);
        assert!(v.0.abs() < 1e-12 && (v.1 - WALK_SPEED).abs() < 1e-12);
        let a = Keys {
            left: true,
            ..Keys::default()
        };
        let v = a.velocity(FRAC_PI_2);
        assert!(
            (v.0 + WALK_SPEED).abs() < 1e-12 && v.1.abs() < 1e-12,
            "{v:?}"
        );
    }

    #[test]
    fn shift_runs_at_the_papers_speed() {
        let k = Keys {
            right: true,
            run: true,
            ..Keys::default()
        };
        assert!((speed(k.velocity(1.0)) - RUN_SPEED).abs() < 1e-12);
        assert_eq!(RUN_SPEED, 2.0);
    }

    #[test]
    fn diagonal_is_not_faster() {
        for run in [false, true] {
            let k = Keys {
                forward: true,
                left: true,
                run,
                ..Keys::default()
            };
            let straight = Keys {
                forward: true,
                run,
                ..Keys::default()
            };
            let (d, s) = (speed(k.velocity(0.7)), speed(straight.velocity(0.7)));
            assert!((d - s).abs() < 1e-12, "diagonal {d} vs straight {s}");
            // And it does go diagonally: 45 degrees left of the view.
            let v = k.velocity(0.0);
            assert!((v.0 - v.1).abs() < 1e-12 && v.0 > 0.0);
        }
    }

    #[test]
    fn stick_dead_zone_and_full_deflection() {
        assert_eq!(stick_velocity(0.1, -0.1, false, 0.0), (0.0, 0.0));
        assert_eq!(stick_velocity(DEAD_ZONE, 0.0, true, 0.0), (0.0, 0.0));
        // Just past the dead zone: slow, not a jump to walking speed.
        let v = stick_velocity(0.0, DEAD_ZONE + 0.01, false, 0.0);
        assert!(speed(v) > 0.0 && speed(v) < 0.1 * WALK_SPEED, "{v:?}");
        // Full up: forward at walking speed; with run, at running speed.
        let v = stick_velocity(0.0, 1.0, false, 0.0);
        assert!((v.0 - WALK_SPEED).abs() < 1e-12 && v.1.abs() < 1e-12);
        assert!((speed(stick_velocity(0.0, 1.0, true, 0.0)) - RUN_SPEED).abs() < 1e-12);
        // Right is the view's right: facing +x, right is -y.
        let v = stick_velocity(1.0, 0.0, false, 0.0);
        assert!(
            v.0.abs() < 1e-12 && (v.1 + WALK_SPEED).abs() < 1e-12,
            "{v:?}"
        );
    }

    #[test]
    fn stick_diagonal_is_not_faster() {
        // A square gate lets a stick reach (1, 1): that is still full speed, no more.
        let d = speed(stick_velocity(1.0, 1.0, false, 0.0));
        assert!((d - WALK_SPEED).abs() < 1e-12, "{d}");
        assert!(!stick_velocity(f64::NAN, 1.0, false, 0.0).0.is_nan());
    }

    #[test]
    fn script_keys_parse() {
        let k = Keys::parse("W+d shift").unwrap_or_default();
        assert!(k.forward && k.right && k.run && !k.left && !k.back);
        assert_eq!(Keys::parse(""), Ok(Keys::default()));
        let e = Keys::parse("W+Q").err().unwrap_or_default();
        assert!(e.contains("`q`"), "{e}");
    }
}
