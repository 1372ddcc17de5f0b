//! The Hokuyo URG-04LX laser scanner: parry ray casts through rapier's query pipeline.

use serde::Serialize;

use crate::geom::Pose2;

/// One scan, mirroring ROS sensor_msgs/LaserScan. Angles in rad, counter-clockwise from the
/// sensor's forward axis; ranges in m, `+inf` for no return and `-inf` for closer than
/// `range_min` (REP 117).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaserScan {
    /// Simulated time of the scan, s.
    pub stamp: f64,
    /// The laser's pose in the robot's base frame.
    pub frame: Pose2,
    /// Angle of the first ray, rad.
    pub angle_min: f32,
    /// Angle of the last ray, rad.
    pub angle_max: f32,
    /// Angle between rays, rad.
    pub angle_increment: f32,
    /// Time between rays, s.
    pub time_increment: f32,
    /// Time between scans, s.
    pub scan_time: f32,
    /// Nearest valid range, m.
    pub range_min: f32,
    /// Farthest valid range, m.
    pub range_max: f32,
    /// One range per ray, m.
    pub ranges: Vec<f32>,
}

impl LaserScan {
    /// Angle of ray `i`, rad.
    pub fn angle(&self, i: usize) -> f32 {
        self.angle_min + self.angle_increment * i as f32
    }
}
