//! Plain data at the bottom of the layers: what one layer hands the next, with no behaviour
//! beyond pure arithmetic on itself. Every layer may use these; they use only [`crate::geom`].
//!
//! * [`WheelCommand`]: the controller's output, the robot's input;
//! * [`LaserScan`]: the laser's output, the controller's input;
//! * [`Detection`]: the detector's output, the controller's input;
//! * [`frame`]: camera images, owned ([`Frame`]) or borrowed ([`FrameView`]);
//! * [`camera`]: the camera convention, pinhole [`Intrinsics`];
//! * [`track`]: the target tracker's events, [`TrackEvent`] (issue 16).
//!
//! Each is re-exported from the path it had before (`control::WheelCommand`,
//! `sensors::laser::LaserScan`, `vision::Detection`, `render::{Frame, FrameView, Intrinsics}`).

pub mod camera;
pub mod frame;
pub mod track;

use serde::Serialize;

use crate::geom::Pose2;

pub use camera::Intrinsics;
pub use frame::{Frame, FrameView};
pub use track::{TrackEvent, TrackEventKind};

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

/// A target found in a camera frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Detection {
    /// Blob centroid column, px (continuous; pixel u's centre is u + 0.5).
    pub cx: f64,
    /// Blob centroid row, px.
    pub cy: f64,
    /// Pixels in the blob.
    pub pixels: u32,
    /// Bounding box (x0, y0, x1, y1), px, inclusive.
    pub bbox: [u32; 4],
    /// Blob pixels over image pixels (CoppeliaSim's relSize).
    pub rel_size: f64,
    /// Bearing from the camera's axis, rad, left positive: atan((cx_image - cx) / fx).
    pub bearing: f64,
    /// Euclidean distance from the camera to the target's surface, m (median over the blob).
    pub range: f64,
    /// Target position in the robot frame, m (x forward, y left).
    pub x: f64,
    /// Target position in the robot frame, m.
    pub y: f64,
}
