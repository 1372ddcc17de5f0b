//! The camera convention: pinhole intrinsics (and, with them, the projection of a point to a
//! pixel and back). Plain data, no GPU needed.

use serde::Serialize;

/// Pinhole intrinsics, in pixels. Pixel centres are at half-integers: column u covers
/// [u, u+1), so the image centre of a W-wide image is cx = W / 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Intrinsics {
    /// Focal length along x, px.
    pub fx: f64,
    /// Focal length along y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
}

impl Intrinsics {
    /// Square-pixel intrinsics from a resolution and a horizontal field of view (degrees).
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f64) -> Self {
        let fx = (width as f64 / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
        Self {
            fx,
            fy: fx,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            width,
            height,
        }
    }

    /// Vertical field of view, rad.
    pub fn vfov(&self) -> f64 {
        2.0 * ((self.height as f64 / 2.0) / self.fy).atan()
    }

    /// Bearing of image column `u` (px, continuous), rad, left positive: atan((cx - u) / fx).
    pub fn bearing_of(&self, u: f64) -> f64 {
        ((self.cx - u) / self.fx).atan()
    }
}
