//! A rendered camera frame and its pinhole intrinsics: plain data, kept in the bottom layer
//! ([`crate::types`]) and re-exported here under their old paths.

pub use crate::types::camera::Intrinsics;
pub use crate::types::frame::{Frame, FrameView};
