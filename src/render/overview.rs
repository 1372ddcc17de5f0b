//! The overview camera: pictures of the whole scene for people (the controller never sees it),
//! with the person's path in red and the robot's in pink, as the paper's Fig. 11.
//!
//! Paths are drawn here only: drawn in the world, the red path would be seen by the robot's
//! camera and taken for the shirt.

use glam::Vec3;

use super::camera::ViewPose;
use super::draw::{Globals, Painter, Target, projection};
use super::gpu::Gpu;
use super::{Frame, Intrinsics};
use crate::Result;
use crate::scene::{OverviewDef, OverviewMode, SceneDef};
use crate::world::World;

/// Near plane of the overview, m.
pub const NEAR: f64 = 0.05;
/// Margin around the floor in the `Top` view, as a fraction of its size.
pub const TOP_MARGIN: f64 = 0.05;
/// In `Chase`, the point looked at: this far ahead of the robot, m ...
pub const CHASE_LOOK_AHEAD: f64 = 1.0;
/// ... and this high, m.
pub const CHASE_LOOK_HEIGHT: f64 = 0.3;

/// The overview camera.
pub struct Overview {
    /// The scene's overview section.
    pub def: OverviewDef,
    /// Read depth back with each frame (default false: pictures need RGB only).
    pub read_depth: bool,
    floor: [f64; 2],
    tallest: f64,
    painter: Painter,
    target: Target,
}

impl Overview {
    /// An overview camera for `scene` (its `overview` section).
    pub fn new(gpu: &Gpu, scene: &SceneDef) -> Result<Overview> {
        let def = scene.overview.clone();
        let painter = Painter::new(gpu, scene)?;
        let k = def.intrinsics();
        let target = Target::new(gpu, &painter, k)?;
        let tallest = scene
            .obstacles
            .iter()
            .map(|o| o.solid().height)
            .chain(scene.human.as_ref().map(|h| h.height))
            .fold(0.0, f64::max);
        Ok(Overview {
            def,
            read_depth: false,
            floor: scene.world.floor.size,
            tallest,
            painter,
            target,
        })
    }

    /// The camera's intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        self.target.intrinsics
    }

    /// Eye, point looked at and the image's up, world frame, m.
    pub fn eye(&self, world: &World) -> (Vec3, Vec3, Vec3) {
        match &self.def.mode {
            OverviewMode::Top => {
                // High enough that the whole floor (plus a margin, plus the tallest thing on it,
                // which stands nearer the eye) fits both fields of view.
                let k = self.target.intrinsics;
                let tan_h = (k.width as f64 / 2.0) / k.fx;
                let tan_v = (k.height as f64 / 2.0) / k.fy;
                let m = 1.0 + TOP_MARGIN;
                let h = (self.floor[0] / 2.0 * m / tan_h).max(self.floor[1] / 2.0 * m / tan_v)
                    + self.tallest;
                (Vec3::new(0.0, 0.0, h as f32), Vec3::ZERO, Vec3::Y)
            }
            OverviewMode::Fixed(f) => {
                let eye = Vec3::new(f.eye[0] as f32, f.eye[1] as f32, f.eye[2] as f32);
                let target = Vec3::new(f.target[0] as f32, f.target[1] as f32, f.target[2] as f32);
                // Looking (nearly) straight down, z cannot be the image's up: take +y.
                let dir = (target - eye).normalize_or_zero();
                let up = if dir.z.abs() > 0.999 {
                    Vec3::Y
                } else {
                    Vec3::Z
                };
                (eye, target, up)
            }
            OverviewMode::Chase(c) => {
                let p = world.robot_pose();
                let (s, co) = p.yaw.sin_cos();
                let eye = Vec3::new(
                    (p.x - co * c.distance) as f32,
                    (p.y - s * c.distance) as f32,
                    c.height as f32,
                );
                let target = Vec3::new(
                    (p.x + co * CHASE_LOOK_AHEAD) as f32,
                    (p.y + s * CHASE_LOOK_AHEAD) as f32,
                    CHASE_LOOK_HEIGHT as f32,
                );
                (eye, target, Vec3::Z)
            }
        }
    }

    /// The camera's world pose now.
    pub fn pose(&self, world: &World) -> ViewPose {
        let (eye, target, up) = self.eye(world);
        ViewPose::looking(eye, target - eye, up)
    }

    fn globals(&self, world: &World) -> Globals {
        let (eye, target, up) = self.eye(world);
        let view = glam::camera::rh::view::look_at_mat4(eye, target, up);
        // Far enough for the whole floor from wherever the eye is.
        let far = eye.length() as f64 + self.floor[0].hypot(self.floor[1]) + 10.0;
        Globals::new(view, projection(&self.target.intrinsics, NEAR, far))
    }

    /// Renders `world` and the paths (positions on the floor, m, oldest first; drawn only when
    /// `draw_paths`) and submits the frame; [`Overview::read`] returns it.
    pub fn submit(
        &mut self,
        gpu: &Gpu,
        world: &World,
        human_path: &[(f32, f32)],
        robot_path: &[(f32, f32)],
    ) -> Result<()> {
        let paths = self.def.draw_paths.then_some((human_path, robot_path));
        self.painter.prepare(gpu, world, None, paths);
        let g = self.globals(world);
        self.target
            .submit(gpu, &self.painter, &g, self.read_depth, world.time)
    }

    /// Waits for the oldest submitted frame and returns it.
    pub fn read(&mut self, gpu: &Gpu) -> Result<Frame> {
        self.target.read(gpu)
    }

    /// Renders and reads back one frame: [`Overview::submit`] then [`Overview::read`]. An error
    /// while frames submitted earlier are unread.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        world: &World,
        human_path: &[(f32, f32)],
        robot_path: &[(f32, f32)],
    ) -> Result<Frame> {
        super::draw::none_in_flight(&self.target)?;
        self.submit(gpu, world, human_path, robot_path)?;
        self.read(gpu)
    }
}
