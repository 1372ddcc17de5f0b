//! Rendering: the wgpu headless camera and the frames it produces.
//!
//! The caller owns the GPU ([`Gpu`]) and lends it to each view: the robot's RGB-D [`Camera`]
//! and the [`Overview`]. Both draw the same scene: the floor and every obstacle merged into one
//! mesh drawn with one call, and the robot and the person as instanced unit shapes updated each
//! frame. The person wears the only red in the scene, on the shirt; the robot is blue-grey (the
//! real P3-DX is red, which would fool the red-shirt detector on an overview frame or when one
//! robot sees another).

pub mod camera;
pub mod draw;
pub mod frame;
pub mod gpu;
pub mod gpu_env;
pub mod light;
pub mod mesh;
pub mod overview;
pub mod redcull;
pub mod rounds;

pub use camera::{Camera, ViewPose};
pub use frame::{Frame, FrameView, Intrinsics};
pub use gpu::{Backend, Gpu, GpuOptions};
pub use overview::Overview;
