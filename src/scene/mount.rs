//! The scene's sensor definitions in the bottom layer's terms: a [`MountDef`] as the one
//! camera convention's [`Mount`], a camera's resolution and field of view as its
//! [`Intrinsics`]. Everything that places a sensor or projects through a camera goes through
//! these, so the convention lives in [`crate::types::camera`] alone.

use super::{CameraDef, MountDef, OverviewDef};
use crate::types::camera::{Intrinsics, Mount};

impl MountDef {
    /// The mount's transform from the sensor's body frame to the robot's base frame.
    pub fn mount(&self) -> Mount {
        Mount::new(self.x, self.y, self.z, self.yaw_deg, self.pitch_deg)
    }
}

impl CameraDef {
    /// The robot camera's intrinsics: square pixels from its resolution and horizontal field
    /// of view.
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::from_hfov(self.width, self.height, self.hfov_deg)
    }
}

impl OverviewDef {
    /// The overview camera's intrinsics, as [`CameraDef::intrinsics`].
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::from_hfov(self.width, self.height, self.hfov_deg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_default_is_the_papers_130_degrees() {
        let k = CameraDef::default().intrinsics();
        assert_eq!((k.width, k.height, k.cx, k.cy), (320, 240, 160.0, 120.0));
        // The image edge is 65 degrees off the axis.
        assert!((k.bearing_of(0.0) - 65f64.to_radians()).abs() < 1e-12);
        let m = CameraDef::default().mount.mount();
        assert_eq!(m.translation.to_array(), [0.2, 0.0, 0.5]);
        assert_eq!((m.yaw, m.pitch), (0.0, 0.0));
    }
}
