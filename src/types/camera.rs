//! The camera convention, written once: where a sensor sits on the robot ([`Mount`]) and the
//! pinhole model ([`Intrinsics`]) that takes a point to a pixel and a pixel back to a ray.
//! Plain data and arithmetic, no GPU, no physics. The world places sensors with it, ground
//! truth projects the shirt with it, the detector turns blobs into rays with it and the
//! renderer builds its view from the same mount.
//!
//! Frames: the camera frame here is the camera's body frame, REP 103 style (x along the optical
//! axis, y left, z up), not the optical frame (z forward, x right, y down).
//!
//! * Projection: a point (x, y, z) with x > 0 lands on the continuous pixel
//!   `(cx - fx y / x, cy - fy z / x)` ([`Intrinsics::project`]).
//! * Back-projection: the pixel (u, v) looks along `(1, (cx - u) / fx, (cy - v) / fy)`
//!   ([`Intrinsics::slopes`], [`Intrinsics::pixel_ray`]); the bearing of a column is
//!   `atan((cx - u) / fx)`, left positive ([`Intrinsics::bearing_of`]).
//! * Mount: rotate by pitch (positive looks up), then by yaw (counter-clockwise), then translate
//!   by (x, y, z): `p_robot = Rz(yaw) Ry(-pitch) p_sensor + (x, y, z)`. Ry(-pitch) because with y
//!   left a positive rotation about y tips the x axis down, and positive pitch looks up. The
//!   same transform is given in f64 ([`Mount::to_robot`], for estimates) and in the physics'
//!   f32 ([`Mount::local_f32`], for placing sensors in the world).

use glam::{DMat3, DVec3, Quat, Vec3};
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
        self.slopes(u, self.cy).0.atan()
    }

    /// The ray through the continuous pixel (u, v) as slopes per metre along the optical axis:
    /// `((cx - u) / fx, (cy - v) / fy)`, left and up positive. The ray is `(1, left, up)`.
    pub fn slopes(&self, u: f64, v: f64) -> (f64, f64) {
        ((self.cx - u) / self.fx, (self.cy - v) / self.fy)
    }

    /// Unit vector, camera body frame, of the ray through continuous pixel coordinates (u, v).
    pub fn pixel_ray(&self, u: f64, v: f64) -> DVec3 {
        let (a, b) = self.slopes(u, v);
        DVec3::new(1.0, a, b).normalize()
    }

    /// The continuous pixel (u, v) where the camera-frame point (x forward, y left, z up, m)
    /// lands; `None` when it is not in front of the camera (x <= 1e-6 m). It may lie outside
    /// the image.
    pub fn project(&self, x: f64, y: f64, z: f64) -> Option<(f64, f64)> {
        if x <= 1e-6 {
            return None;
        }
        Some((self.cx - self.fx * y / x, self.cy - self.fy * z / x))
    }
}

/// Where a sensor sits on the robot: a rigid transform from the sensor's body frame to the
/// robot's base frame (see the module docs for the convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mount {
    /// Sensor-to-robot rotation.
    pub rotation: DMat3,
    /// Sensor origin in the robot frame, m.
    pub translation: DVec3,
    /// Heading relative to the robot, rad, counter-clockwise.
    pub yaw: f64,
    /// Tilt, rad, positive looking up.
    pub pitch: f64,
}

impl Mount {
    /// The mount at (x, y, z) m, turned by `yaw_deg` and tilted by `pitch_deg` (degrees,
    /// positive looking up), as the scene's `MountDef` writes it.
    pub fn new(x: f64, y: f64, z: f64, yaw_deg: f64, pitch_deg: f64) -> Mount {
        let (yaw, pitch) = (yaw_deg.to_radians(), pitch_deg.to_radians());
        Mount {
            rotation: DMat3::from_rotation_z(yaw) * DMat3::from_rotation_y(-pitch),
            translation: DVec3::new(x, y, z),
            yaw,
            pitch,
        }
    }

    /// Maps a point from the sensor's body frame into the robot frame.
    pub fn to_robot(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }

    /// The same transform in f32, as the physics' poses hold it: (translation, rotation) of
    /// the sensor in the robot's base frame.
    pub fn local_f32(&self) -> (Vec3, Quat) {
        let t = self.translation;
        (
            Vec3::new(t.x as f32, t.y as f32, t.z as f32),
            Quat::from_rotation_z(self.yaw as f32) * Quat::from_rotation_y(-self.pitch as f32),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn projection_and_back_projection_agree() {
        let k = Intrinsics::from_hfov(320, 240, 130.0);
        let (u, v) = k.project(2.0, 0.5, -0.25).expect("in front");
        let (a, b) = k.slopes(u, v);
        assert!(
            (a - 0.25).abs() < 1e-12 && (b + 0.125).abs() < 1e-12,
            "{a} {b}"
        );
        assert!(close(
            k.pixel_ray(u, v),
            DVec3::new(2.0, 0.5, -0.25).normalize()
        ));
        // Left of the axis is left of the image centre, and its bearing is positive.
        assert!(u < k.cx && v > k.cy && k.bearing_of(u) > 0.0);
        assert_eq!(k.project(0.0, 1.0, 0.0), None);
        assert_eq!(k.project(-1.0, 0.0, 0.0), None);
        assert!(close(k.pixel_ray(k.cx, k.cy), DVec3::X));
    }

    #[test]
    fn mount_yaw_pitch_and_offset() {
        // Looking left: a point 2 m ahead of the sensor is 2 m left of it.
        let m = Mount::new(0.2, 0.0, 0.5, 90.0, 0.0);
        assert!(close(
            m.to_robot(DVec3::new(2.0, 0.0, 0.0)),
            DVec3::new(0.2, 2.0, 0.5)
        ));
        // Positive pitch looks up.
        let up = Mount::new(0.0, 0.0, 0.0, 0.0, 30.0);
        let p = up.to_robot(DVec3::X);
        assert!(close(p, DVec3::new(30f64.to_radians().cos(), 0.0, 0.5)));
    }

    #[test]
    fn f32_and_f64_mounts_are_the_same_transform() {
        for (yaw, pitch) in [(0.0, 0.0), (90.0, 0.0), (35.0, -20.0), (-120.0, 45.0)] {
            let m = Mount::new(0.2, -0.1, 0.5, yaw, pitch);
            let (t, q) = m.local_f32();
            for p in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(1.5, -0.5, 2.0)] {
                let want = m.to_robot(p);
                let got = q * Vec3::new(p.x as f32, p.y as f32, p.z as f32) + t;
                let got = DVec3::new(got.x as f64, got.y as f64, got.z as f64);
                assert!(
                    (got - want).length() < 1e-5,
                    "{yaw} {pitch}: {got} vs {want}"
                );
            }
        }
    }
}
