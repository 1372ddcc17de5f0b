//! The red-target detector: the paper's vision sensor path, from camera pixels to the angle
//! theta (eq. 1) and distance D (eq. 2) that drive the follower. Pure code, no GPU.

use serde::Serialize;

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
