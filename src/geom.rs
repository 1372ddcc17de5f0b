//! Small planar geometry shared by the controller, the sensors and the logs.

use serde::{Deserialize, Serialize};

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// `dx.hypot(dy)` compared with `limit`, as `partial_cmp` compares them, mostly without the
/// square root: where the squares differ by more than a part in a billion (their rounding is
/// a few parts in 10^16, the hypotenuse's under one unit in the last place), they decide;
/// near the limit, and for limits too small or large to square, the hypotenuse does.
pub fn hypot_cmp(dx: f64, dy: f64, limit: f64) -> Option<std::cmp::Ordering> {
    let d2 = dx * dx + dy * dy;
    if (1e-145..=1e145).contains(&limit) && d2.is_finite() {
        let l2 = limit * limit;
        if d2 < l2 * (1.0 - 1e-9) {
            return Some(std::cmp::Ordering::Less);
        }
        if d2 > l2 * (1.0 + 1e-9) {
            return Some(std::cmp::Ordering::Greater);
        }
    }
    dx.hypot(dy).partial_cmp(&limit)
}

/// `dx.hypot(dy) <= limit`, by [`hypot_cmp`] (mostly without the square root).
pub fn hypot_at_most(dx: f64, dy: f64, limit: f64) -> bool {
    matches!(
        hypot_cmp(dx, dy, limit),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    )
}

/// `dx.hypot(dy) > limit`, by [`hypot_cmp`].
pub fn hypot_exceeds(dx: f64, dy: f64, limit: f64) -> bool {
    hypot_cmp(dx, dy, limit) == Some(std::cmp::Ordering::Greater)
}

/// `dx.hypot(dy) < limit`, by [`hypot_cmp`].
pub fn hypot_under(dx: f64, dy: f64, limit: f64) -> bool {
    hypot_cmp(dx, dy, limit) == Some(std::cmp::Ordering::Less)
}

/// A repeatable stream of numbers in [0, 1) for tests: a 64-bit linear congruential generator
/// (Knuth's MMIX constants), the top 53 bits of each state.
#[cfg(test)]
pub(crate) fn test_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A pose on the floor: position (m) and heading (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
}

impl Pose2 {
    /// A pose from its parts.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        Self { x, y, yaw }
    }

    /// Maps a point given in this pose's frame into the parent frame.
    pub fn transform_point(&self, px: f64, py: f64) -> (f64, f64) {
        let (s, c) = self.yaw.sin_cos();
        (self.x + c * px - s * py, self.y + s * px + c * py)
    }

    /// Maps a point given in the parent frame into this pose's frame.
    pub fn inverse_transform_point(&self, px: f64, py: f64) -> (f64, f64) {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (px - self.x, py - self.y);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// The pose `other` (given in this pose's frame) expressed in the parent frame.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (x, y) = self.transform_point(other.x, other.y);
        Pose2::new(x, y, wrap_angle(self.yaw + other.yaw))
    }

    /// Distance between the positions of two poses, m.
    pub fn distance_to(&self, x: f64, y: f64) -> f64 {
        (x - self.x).hypot(y - self.y)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_squares_compare_hypotenuses_as_the_square_root_does() {
        let mut next = super::test_stream(5);
        for _ in 0..200_000 {
            let (dx, dy) = (20.0 * next() - 10.0, 20.0 * next() - 10.0);
            // Limits far off, near and at the hypotenuse itself (one ulp either side).
            let h = dx.hypot(dy);
            let far = 15.0 * next();
            for limit in [
                far,
                h,
                h.next_up(),
                h.next_down(),
                h * (1.0 + 1e-10),
                0.0,
                -1.0,
            ] {
                assert_eq!(
                    hypot_cmp(dx, dy, limit),
                    h.partial_cmp(&limit),
                    "{dx} {dy} {limit}"
                );
            }
        }
        for (dx, dy, limit) in [
            (f64::NAN, 0.0, 1.0),
            (f64::INFINITY, 0.0, 1.0),
            (1e200, 1e200, 1e201),
            (1e-200, 0.0, 1e-201),
            (1e-160, 0.0, 1e-160),
            (3.0, 4.0, f64::INFINITY),
            (3.0, 4.0, f64::NAN),
        ] {
            assert_eq!(
                hypot_cmp(dx, dy, limit),
                dx.hypot(dy).partial_cmp(&limit),
                "{dx} {dy} {limit}"
            );
        }
    }

    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_stays_in_range() {
        for a in [-10.0, -PI, -1.0, 0.0, 1.0, PI, 3.5, 10.0] {
            let w = wrap_angle(a);
            assert!(w > -PI - 1e-12 && w <= PI + 1e-12, "{a} -> {w}");
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9
                    || ((a - w) / std::f64::consts::TAU).fract().abs() > 1.0 - 1e-9
            );
        }
    }

    #[test]
    fn transforms_round_trip() {
        let p = Pose2::new(1.0, 2.0, 0.7);
        let (x, y) = p.transform_point(0.3, -0.4);
        let (bx, by) = p.inverse_transform_point(x, y);
        assert!((bx - 0.3).abs() < 1e-12 && (by + 0.4).abs() < 1e-12);
        let (fx, fy) = Pose2::new(0.0, 0.0, PI / 2.0).transform_point(1.0, 0.0);
        assert!(fx.abs() < 1e-12 && (fy - 1.0).abs() < 1e-12);
    }
}
