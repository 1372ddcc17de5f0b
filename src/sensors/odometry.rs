//! Wheel odometry: the robot's pose integrated from the wheel joints' rotation, as the P3-DX's
//! encoders give it. It drifts from the ground truth when wheels slip.

use crate::geom::{Pose2, wrap_angle};

/// Dead reckoning from wheel angles.
#[derive(Debug, Clone)]
pub struct Odometry {
    wheel_radius: f64,
    track: f64,
    last: Option<(f64, f64)>,
    pose: Pose2,
    /// Distance travelled by the base, m.
    pub distance: f64,
}

impl Odometry {
    /// Odometry for a drive of wheel radius `wheel_radius` and track `track`, starting at the
    /// origin of the odometry frame.
    pub fn new(wheel_radius: f64, track: f64) -> Self {
        Self {
            wheel_radius,
            track,
            last: None,
            pose: Pose2::default(),
            distance: 0.0,
        }
    }

    /// Integrates new wheel angles (left, right), rad, each wrapped to (-pi, pi]. The first call
    /// only records them. Wheels must turn less than half a revolution between calls.
    pub fn update(&mut self, angles: (f64, f64)) {
        let Some((l0, r0)) = self.last.replace(angles) else {
            return;
        };
        let dl = wrap_angle(angles.0 - l0) * self.wheel_radius;
        let dr = wrap_angle(angles.1 - r0) * self.wheel_radius;
        let ds = (dl + dr) / 2.0;
        let dth = (dr - dl) / self.track;
        // Midpoint integration: move along the mean heading of the interval.
        let mid = self.pose.yaw + dth / 2.0;
        self.pose.x += ds * mid.cos();
        self.pose.y += ds * mid.sin();
        self.pose.yaw = wrap_angle(self.pose.yaw + dth);
        self.distance += ds.abs();
    }

    /// The current pose in the odometry frame.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_and_turn() {
        let mut o = Odometry::new(0.1, 0.3);
        o.update((0.0, 0.0));
        for i in 1..=100 {
            let a = wrap_angle(i as f64 * 0.1);
            o.update((a, a));
        }
        assert!((o.pose().x - 1.0).abs() < 1e-9 && o.pose().y.abs() < 1e-9);
        let mut o = Odometry::new(0.1, 0.3);
        o.update((0.0, 0.0));
        // Right wheel forward, left back: counter-clockwise.
        o.update((-0.15, 0.15));
        assert!((o.pose().yaw - 0.1).abs() < 1e-12);
    }
}
