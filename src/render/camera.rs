//! The robot's RGB-D camera (the paper's vision sensor): a pinhole camera on the robot's mount,
//! rendering RGB8 and depth along the optical axis.
//!
//! A frame is two calls, so that a caller may overlap rendering with its own work:
//! [`Camera::submit`] encodes and submits the frame and starts mapping its readback buffers;
//! [`Camera::read`] waits for the oldest submitted frame and copies it out. Two frames may be in
//! flight (double buffering): submit n, submit n + 1, read n, ... [`Camera::render`] does both
//! at once; [`Camera::read_with`] lends the frame where it lies instead of copying it out.
//! Set [`Camera::read_depth`] to false for RGB only (no depth target, no depth copy).

use glam::{Mat4, Vec3, Vec4};
use rapier3d::prelude::Pose;
use serde::Serialize;

use super::draw::{Globals, Painter, Target, projection};
use super::gpu::Gpu;
use super::{Frame, FrameView, Intrinsics};
use crate::Result;
use crate::scene::{CameraDef, SceneDef};
use crate::world::World;

/// A camera's world pose: position (m), and heading and tilt of its optical axis (rad; yaw
/// counter-clockwise from world +x, pitch positive looking up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ViewPose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
    /// Heading of the optical axis, rad. Looking straight down, the heading of the image's up.
    pub yaw: f64,
    /// Tilt of the optical axis, rad, positive up.
    pub pitch: f64,
}

impl ViewPose {
    /// The pose of an eye at `eye` looking along `forward`, with `up` the image's up.
    pub fn looking(eye: Vec3, forward: Vec3, up: Vec3) -> ViewPose {
        let f = forward.normalize();
        let flat = if f.z.abs() > 0.9999 { up } else { f };
        ViewPose {
            x: eye.x as f64,
            y: eye.y as f64,
            z: eye.z as f64,
            yaw: (flat.y as f64).atan2(flat.x as f64),
            pitch: (f.z as f64).clamp(-1.0, 1.0).asin(),
        }
    }
}

/// World-to-view matrix of a sensor pose whose local frame is x forward, y left, z up: the
/// view frame is x right (-y), y up (z), z backward (-x).
pub fn optical_view(pose: &Pose) -> Mat4 {
    let axes = Mat4::from_cols(
        Vec4::new(0.0, 0.0, -1.0, 0.0),
        Vec4::new(-1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0, 0.0, 0.0),
        Vec4::W,
    );
    let world_from_cam = Mat4::from_rotation_translation(pose.rotation, pose.translation);
    axes * world_from_cam.inverse()
}

/// The robot's camera.
pub struct Camera {
    /// The scene's camera section.
    pub def: CameraDef,
    /// Read depth back with each frame (default true); false renders RGB only.
    pub read_depth: bool,
    painter: Painter,
    target: Target,
}

impl Camera {
    /// A camera for `scene` (its `camera` section, its static world uploaded once).
    pub fn new(gpu: &Gpu, scene: &SceneDef) -> Result<Camera> {
        let def = scene.camera.clone();
        let painter = Painter::new(gpu, scene)?;
        let k = def.intrinsics();
        let target = Target::new(gpu, &painter, k)?;
        Ok(Camera {
            def,
            read_depth: true,
            painter,
            target,
        })
    }

    /// The camera's intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        self.target.intrinsics
    }

    /// The camera's world pose now.
    pub fn pose(&self, world: &World) -> ViewPose {
        let p = world.mount_pose(&self.def.mount);
        ViewPose::looking(p.translation, p.rotation * Vec3::X, p.rotation * Vec3::Z)
    }

    /// The shader's uniforms for the camera's pose in `world`.
    pub fn globals(&self, world: &World) -> Globals {
        let view = optical_view(&world.mount_pose(&self.def.mount));
        Globals::new(
            view,
            projection(&self.target.intrinsics, self.def.near, self.def.far),
        )
    }

    /// Renders `world` from the camera and submits the frame; [`Camera::read`] returns it.
    /// At most two frames may be in flight.
    pub fn submit(&mut self, gpu: &Gpu, world: &World) -> Result<()> {
        let g = self.globals(world);
        let k = &self.target.intrinsics;
        let view = super::mesh::PersonView {
            view_proj: glam::Mat4::from_cols_array_2d(&g.view_proj),
            view: glam::Mat4::from_cols_array_2d(&g.view),
            focal_px: k.fx.max(k.fy) as f32,
            width: k.width as f32,
            height: k.height as f32,
            eye: world.mount_pose(&self.def.mount).translation,
        };
        self.painter.prepare_culled(gpu, world, &view);
        self.target
            .submit(gpu, &self.painter, &g, self.read_depth, world.time)
    }

    /// Far people's parts in the last frame submitted: drawn with depth from the shader, and
    /// with the early depth test ([`super::rounds`]).
    pub fn far_parts(&self) -> (u32, u32) {
        self.painter.far_parts()
    }

    /// With `on` false, far people are drawn without the early depth test (the same image,
    /// slower: see [`super::rounds`]); on by default.
    pub fn set_early_far_people(&mut self, on: bool) {
        self.painter.set_early_far_people(on);
    }

    /// With `on`, the next frames are for the red detector alone: people it could not tell
    /// from what lies behind them are left out ([`super::redcull`]; the detection is the same,
    /// the picture is not). Off by default; a run turns it on for each frame it writes nowhere.
    pub fn set_red_only(&mut self, on: bool) {
        self.painter.set_red_only(on);
    }

    /// People left out of the last frame submitted (see [`Camera::set_red_only`]).
    pub fn people_left_out(&self) -> u32 {
        self.painter.people_left_out()
    }

    /// Waits for the oldest submitted frame and returns it.
    pub fn read(&mut self, gpu: &Gpu) -> Result<Frame> {
        self.target.read(gpu)
    }

    /// Waits for the oldest submitted frame and hands `f` a view of it where the GPU left it
    /// (mapped readback buffers, RGBA8 and padded rows): nothing is copied unless `f` copies.
    pub fn read_with<R>(&mut self, gpu: &Gpu, f: impl FnOnce(&FrameView<'_>) -> R) -> Result<R> {
        self.target.read_with(gpu, f)
    }

    /// Frames submitted and not yet read.
    pub fn in_flight(&self) -> usize {
        self.target.in_flight()
    }

    /// Renders `world` and reads the frame back: [`Camera::submit`] then [`Camera::read`].
    /// An error while frames submitted earlier are still unread (they would come out first).
    pub fn render(&mut self, gpu: &Gpu, world: &World) -> Result<Frame> {
        super::draw::none_in_flight(&self.target)?;
        self.submit(gpu, world)?;
        self.read(gpu)
    }
}
