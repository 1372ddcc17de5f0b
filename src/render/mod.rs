//! Rendering: the wgpu headless camera and the frames it produces.

pub mod frame;

pub use frame::{Frame, Intrinsics};
