//! The drawing core shared by the robot camera and the overview: a [`Painter`] holds the
//! pipelines and the scene's GPU buffers; a [`Target`] holds one view's textures and its
//! readback buffers, and splits a frame into `submit` (encode, submit, start mapping) and
//! `read` (wait, copy out, unmap).

use std::collections::VecDeque;
use std::ops::Range;
use std::sync::mpsc;

use glam::Mat4;
use wgpu::util::DeviceExt;

use super::gpu::Gpu;
use super::light::{AMBIENT, DIFFUSE, LIGHT_DIR, SKY, srgb};
use super::mesh::{self, BodyLook, Instance, Vertex};
use super::redcull::RedCull;
use super::rounds::{FarPeople, Round};
use super::{Frame, FrameView, Intrinsics};
use crate::scene::SceneDef;
use crate::world::World;
use crate::{Error, Result};

/// Colour target: the shader writes linear colour, the target stores sRGB, as PNGs expect.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth-as-bits target (see the shader: GL cannot render R32Float nor copy depth textures).
pub const DEPTH_BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The z-buffer used for hidden-surface removal only; never read back.
pub const ZBUF_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Readback buffers per view: two allow submitting frame n + 1 before reading frame n.
pub const SLOTS: usize = 2;
const INSTANCE_CAPACITY: usize = 16;

/// Instances a scene's frames need: the fixed ones, then three per person (legs, shirt, head).
fn instance_capacity(scene: &SceneDef) -> usize {
    let people = usize::from(scene.human.is_some())
        + scene.people.len()
        + scene.crowd.as_ref().map_or(0, |c| c.count as usize);
    INSTANCE_CAPACITY + 3 * people
}

/// Round parts a scene's frames may need: three per person (legs, shirt, head), at least one.
fn round_capacity(scene: &SceneDef) -> usize {
    (instance_capacity(scene) - INSTANCE_CAPACITY).max(1)
}

/// The uniform block of the shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    /// Projection times view.
    pub view_proj: [[f32; 4]; 4],
    /// World to view (x right, y up, z backward).
    pub view: [[f32; 4]; 4],
    /// Toward the light, world frame, unit.
    pub light_dir: [f32; 4],
    /// Ambient, diffuse, unused, unused.
    pub shade: [f32; 4],
    /// The eye, world frame (w unused): far people's shapes are ray-cast from it.
    pub eye: [f32; 4],
    /// The inverse of `view_proj`: far people's rectangles find their rays' world points.
    pub inv_view_proj: [[f32; 4]; 4],
}

impl Globals {
    /// The uniforms for a view and projection.
    pub fn new(view: Mat4, proj: Mat4) -> Globals {
        let l = glam::Vec3::from(LIGHT_DIR).normalize();
        let eye = view.inverse().transform_point3(glam::Vec3::ZERO);
        let view_proj = proj * view;
        Globals {
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            view: view.to_cols_array_2d(),
            light_dir: [l.x, l.y, l.z, 0.0],
            shade: [AMBIENT, DIFFUSE, 0.0, 0.0],
            eye: [eye.x, eye.y, eye.z, 0.0],
        }
    }
}

/// Projection from pinhole intrinsics to wgpu clip space (depth 0 at `near`, 1 at `far`) for a
/// view frame with x right, y up, z backward. Pixel column u spans [u, u + 1): the left edge of
/// the image is NDC x = -1, so u = cx + fx * x / d exactly.
pub fn projection(k: &Intrinsics, near: f64, far: f64) -> Mat4 {
    let (w, h) = (k.width as f64, k.height as f64);
    let a = far / (near - far);
    let b = near * far / (near - far);
    let c = |x: f64| x as f32;
    Mat4::from_cols_array(&[
        c(2.0 * k.fx / w),
        0.0,
        0.0,
        0.0,
        0.0,
        c(2.0 * k.fy / h),
        0.0,
        0.0,
        c(-(2.0 * k.cx / w - 1.0)),
        c(-(1.0 - 2.0 * k.cy / h)),
        c(a),
        -1.0,
        0.0,
        0.0,
        c(b),
        0.0,
    ])
}

/// The person's and the robot's paths on the floor, m, oldest first.
pub type Paths<'a> = (&'a [(f32, f32)], &'a [(f32, f32)]);

/// Pipelines and the scene's buffers.
pub struct Painter {
    rgbd: wgpu::RenderPipeline,
    rgb: wgpu::RenderPipeline,
    round_rgbd: wgpu::RenderPipeline,
    round_rgb: wgpu::RenderPipeline,
    round_early_rgbd: wgpu::RenderPipeline,
    round_early_rgb: wgpu::RenderPipeline,
    /// Far people's parts this frame ([`Round`]): the exact ones, then the early ones;
    /// how many the buffer holds, and how many of each it holds now.
    rounds: wgpu::Buffer,
    round_capacity: usize,
    round_counts: (u32, u32),
    /// This frame's far people and the boxes round them.
    far: FarPeople,
    layout: wgpu::BindGroupLayout,
    static_vb: wgpu::Buffer,
    static_ib: wgpu::Buffer,
    static_count: u32,
    /// The static mesh's indices in scene order, and each obstacle's share of them.
    static_indices: Vec<u32>,
    parts: Vec<mesh::Part>,
    floor: Range<u32>,
    /// The obstacle order of the index buffer now, nearest first from the last eye.
    order: Vec<u32>,
    order_scratch: Vec<(f32, u32)>,
    index_scratch: Vec<u32>,
    shape_vb: wgpu::Buffer,
    shape_ib: wgpu::Buffer,
    shape_ranges: [Range<u32>; mesh::SHAPES],
    instances: wgpu::Buffer,
    /// Instances the buffer holds.
    capacity: usize,
    scratch: Vec<Instance>,
    /// The moving parts before grouping (reused by `mesh::body_instances`).
    parts_scratch: Vec<(u8, Instance)>,
    counts: [u32; mesh::SHAPES],
    path_vb: Option<wgpu::Buffer>,
    path_count: u32,
    path_scratch: Vec<Vertex>,
    look: BodyLook,
    /// The detector's rule, for frames only the detector reads ([`super::redcull`]).
    red: RedCull,
    /// Whether the next frames leave out the people the detector cannot tell from what is
    /// behind them.
    red_only: bool,
    /// Per obstacle (scene order), whether any of its vertex colours can pass the rule; the
    /// same for the floor or the sky (either makes everything in the way).
    static_red: Vec<bool>,
    floor_red: bool,
}

/// The round-shape pipelines' one buffer, [`Round`]s (each instance's six corners come
/// from the vertex index: see the shader's `vs_round`).
fn round_layouts() -> [wgpu::VertexBufferLayout<'static>; 1] {
    const I: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
        3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4
    ];
    [wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Round>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &I,
    }]
}

fn vertex_layouts() -> [wgpu::VertexBufferLayout<'static>; 2] {
    const V: [wgpu::VertexAttribute; 3] =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
    const I: [wgpu::VertexAttribute; 8] = wgpu::vertex_attr_array![
        3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4,
        7 => Float32x4, 8 => Float32x4, 9 => Float32x4, 10 => Float32x4
    ];
    [
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &V,
        },
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &I,
        },
    ]
}

impl Painter {
    /// Builds the pipelines and uploads the scene's static mesh and the unit shapes.
    pub fn new(gpu: &Gpu, scene: &SceneDef) -> Result<Painter> {
        let d = &gpu.device;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("followbot shader"),
            source: wgpu::ShaderSource::Wgsl(
                include_str!("../../assets/shaders/scene.wgsl").into(),
            ),
        });
        let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("followbot"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let (meshes, rounds) = (vertex_layouts(), round_layouts());
        // The round shapes draw one rectangle each, facing the eye (see the shader).
        let pipeline = |fs: &str, targets: &[Option<wgpu::ColorTargetState>]| {
            let (vs, buffers, cull) = if fs.starts_with("fs_round") {
                ("vs_round", &rounds[..], None)
            } else {
                ("vs_main", &meshes[..], Some(wgpu::Face::Back))
            };
            let buffers: Vec<_> = buffers.iter().cloned().map(Some).collect();
            d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(fs),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: ZBUF_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let color = Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        });
        // Integer targets take no blending.
        let bits = Some(wgpu::ColorTargetState {
            format: DEPTH_BITS_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        });
        let rgbd = pipeline("fs_rgbd", &[color.clone(), bits.clone()]);
        let round_rgbd = pipeline("fs_round_rgbd", &[color.clone(), bits.clone()]);
        let rgb = pipeline("fs_rgb", std::slice::from_ref(&color));
        let round_rgb = pipeline("fs_round_rgb", std::slice::from_ref(&color));
        let round_early_rgbd = pipeline("fs_round_early_rgbd", &[color.clone(), bits]);
        let round_early_rgb = pipeline("fs_round_early_rgb", &[color]);

        let buf = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let stat = mesh::static_scene(scene);
        let red = RedCull::new(&scene.vision, scene.camera.width, scene.camera.height);
        let can_pass = |r: &Range<u32>| {
            stat.mesh.indices[r.start as usize..r.end as usize]
                .iter()
                .any(|&i| !red.never_red(stat.mesh.vertices[i as usize].color))
        };
        let static_red = stat
            .obstacles
            .iter()
            .map(|p| can_pass(&p.indices))
            .collect();
        // The sky, where nothing is drawn, counts as the floor does: everywhere.
        let floor_red = can_pass(&stat.floor) || !red.never_red_unlit(SKY);
        let (shapes, shape_ranges) = mesh::unit_shapes();
        let capacity = instance_capacity(scene);
        let round_capacity = round_capacity(scene);
        let painter = Painter {
            rounds: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("round parts"),
                size: (round_capacity * std::mem::size_of::<Round>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            round_capacity,
            round_counts: (0, 0),
            far: FarPeople::new(),
            round_rgbd,
            round_rgb,
            round_early_rgbd,
            round_early_rgb,
            static_vb: buf(
                "static vertices",
                bytemuck::cast_slice(&stat.mesh.vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            static_ib: buf(
                "static indices",
                bytemuck::cast_slice(&stat.mesh.indices),
                wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
            ),
            static_count: stat.mesh.indices.len() as u32,
            order: (0..stat.obstacles.len() as u32).collect(),
            order_scratch: Vec::with_capacity(stat.obstacles.len()),
            index_scratch: Vec::with_capacity(stat.mesh.indices.len()),
            static_indices: stat.mesh.indices,
            parts: stat.obstacles,
            floor: stat.floor,
            shape_vb: buf(
                "shape vertices",
                bytemuck::cast_slice(&shapes.vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            shape_ib: buf(
                "shape indices",
                bytemuck::cast_slice(&shapes.indices),
                wgpu::BufferUsages::INDEX,
            ),
            shape_ranges,
            instances: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("instances"),
                size: (capacity * std::mem::size_of::<Instance>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            scratch: Vec::with_capacity(capacity),
            parts_scratch: Vec::with_capacity(capacity),
            capacity,
            counts: [0; mesh::SHAPES],
            path_vb: None,
            path_count: 0,
            path_scratch: Vec::new(),
            look: BodyLook::of(scene),
            red,
            red_only: false,
            static_red,
            floor_red,
            rgbd,
            rgb,
            layout,
        };
        gpu.check()?;
        Ok(painter)
    }

    /// Uploads this frame's moving bodies and, for the overview, its path ribbons. With an
    /// `eye` (the view's position, world frame), the obstacles are reordered nearest first.
    pub fn prepare(
        &mut self,
        gpu: &Gpu,
        world: &World,
        eye: Option<glam::Vec3>,
        paths: Option<Paths<'_>>,
    ) {
        self.prepare_with(gpu, world, eye, paths, None);
    }

    /// As [`Painter::prepare`] from `view`'s eye, for the robot camera: obstacles and people
    /// wholly outside the view are left out (the image is the same: they would be clipped; in
    /// a crowd most of the rasteriser's work is people behind or beside the camera), and each
    /// person's parts are drawn at their level of detail ([`mesh::PERSON_ERROR_PX`]), a far
    /// person's ray-cast ([`mesh::ROUND_BELOW_PX`]).
    pub fn prepare_culled(&mut self, gpu: &Gpu, world: &World, view: &mesh::PersonView) {
        self.prepare_with(gpu, world, Some(view.eye), None, Some(view));
    }

    fn prepare_with(
        &mut self,
        gpu: &Gpu,
        world: &World,
        eye: Option<glam::Vec3>,
        paths: Option<Paths<'_>>,
        view: Option<&mesh::PersonView>,
    ) {
        if let Some(eye) = eye {
            self.order_nearest_first(gpu, eye, view.map(|v| &v.view_proj));
        }
        self.scratch.clear();
        self.far.clear();
        self.red.clear();
        // A frame for the detector alone: the rectangles round what can pass its rule, the
        // obstacles' and the floor's first (the people's follow in `body_instances`).
        let red = match view {
            Some(v) if self.red_only => {
                for &i in &self.order {
                    if self.static_red[i as usize] {
                        let p = &self.parts[i as usize];
                        self.red.push_box(&v.view_proj, &v.view, p.min, p.max);
                    }
                }
                if self.floor_red {
                    self.red.push_everywhere();
                }
                Some(&mut self.red)
            }
            _ => None,
        };
        // Instance 0 draws the static mesh, lit; instance 1 the paths, unlit.
        self.scratch
            .push(Instance::new(Mat4::IDENTITY, [1.0; 3], true));
        self.scratch
            .push(Instance::new(Mat4::IDENTITY, [1.0; 3], false));
        mesh::body_instances(
            world,
            &self.look,
            view,
            red,
            mesh::Bodies {
                parts: &mut self.parts_scratch,
                out: &mut self.scratch,
                counts: &mut self.counts,
                far: &mut self.far,
            },
        );
        self.scratch.truncate(self.capacity);
        gpu.queue
            .write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.scratch));
        self.round_counts = (0, 0);
        if let (Some(v), Some(eye)) = (view, eye)
            && self.far.drawn() > 0
        {
            for &i in &self.order {
                let p = &self.parts[i as usize];
                self.far.push_other(p.min, p.max);
            }
            self.far.arrange(&v.view_proj, (v.width, v.height), eye);
            let (exact, early) = (self.far.exact(), self.far.early());
            let n = exact.len().min(self.round_capacity);
            let m = early.len().min(self.round_capacity - n);
            let size = std::mem::size_of::<Round>() as u64;
            if n > 0 {
                gpu.queue
                    .write_buffer(&self.rounds, 0, bytemuck::cast_slice(&exact[..n]));
            }
            if m > 0 {
                gpu.queue.write_buffer(
                    &self.rounds,
                    n as u64 * size,
                    bytemuck::cast_slice(&early[..m]),
                );
            }
            self.round_counts = (n as u32, m as u32);
        }

        self.path_count = 0;
        if let Some((human, robot)) = paths {
            self.path_scratch.clear();
            // The person's path a little above the robot's, both above the floor.
            mesh::ribbon(robot, 0.010, mesh::ROBOT_PATH_COLOR, &mut self.path_scratch);
            mesh::ribbon(human, 0.014, mesh::HUMAN_PATH_COLOR, &mut self.path_scratch);
            let need = (self.path_scratch.len() * std::mem::size_of::<Vertex>()) as u64;
            if need > 0 {
                let have = self.path_vb.as_ref().map_or(0, |b| b.size());
                if have < need {
                    // Grow by doubling: paths lengthen every frame, buffers are made rarely.
                    self.path_vb = Some(gpu.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("paths"),
                        size: need.next_power_of_two().max(64 * 1024),
                        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    }));
                }
                if let Some(b) = &self.path_vb {
                    gpu.queue
                        .write_buffer(b, 0, bytemuck::cast_slice(&self.path_scratch));
                    self.path_count = self.path_scratch.len() as u32;
                }
            }
        }
    }

    /// Far people's parts in the last frame prepared: drawn with depth from the shader, and
    /// with the early depth test.
    pub fn far_parts(&self) -> (u32, u32) {
        self.round_counts
    }

    /// With `on`, the robot camera's next frames leave out every person who cannot change
    /// what the red detector finds ([`super::redcull`]): for frames that only the detector
    /// reads. Off by default; the overview never leaves anyone out.
    pub fn set_red_only(&mut self, on: bool) {
        self.red_only = on;
    }

    /// People left out of the last frame prepared (see [`Painter::set_red_only`]).
    pub fn people_left_out(&self) -> u32 {
        self.red.left_out
    }

    /// With `on` false, every far person's parts are drawn with depth from the shader, none
    /// with the early depth test ([`super::rounds`]): the image is the same, only slower (for
    /// comparing the two).
    pub fn set_early_far_people(&mut self, on: bool) {
        self.far.early_allowed = on;
    }

    /// Reorders the static mesh's obstacles nearest first from `eye` (by distance to their
    /// bounding boxes; ties in scene order), the floor last, and uploads the index buffer when
    /// the order changed. Hidden surfaces then fail the early depth test before they are
    /// shaded: on a software rasteriser, whose cost is the fragments it shades, a scene of
    /// many obstacles costs less. With `view_proj`, obstacles whose bounding box lies wholly
    /// outside the view are left out (they would be clipped whole: the image is the same, and
    /// llvmpipe spends per-triangle set-up on every triangle it is given).
    fn order_nearest_first(&mut self, gpu: &Gpu, eye: glam::Vec3, view_proj: Option<&Mat4>) {
        if self.parts.is_empty() {
            return;
        }
        self.order_scratch.clear();
        self.order_scratch.extend(
            self.parts
                .iter()
                .enumerate()
                .filter(|(_, p)| view_proj.is_none_or(|m| !mesh::box_outside_view(m, p.min, p.max)))
                .map(|(i, p)| (p.distance_squared(eye), i as u32)),
        );
        self.order_scratch
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if self
            .order_scratch
            .iter()
            .map(|&(_, i)| i)
            .eq(self.order.iter().copied())
        {
            return;
        }
        self.order.clear();
        self.order
            .extend(self.order_scratch.iter().map(|&(_, i)| i));
        self.index_scratch.clear();
        for &i in &self.order {
            let r = &self.parts[i as usize].indices;
            self.index_scratch
                .extend_from_slice(&self.static_indices[r.start as usize..r.end as usize]);
        }
        let floor = self.floor.start as usize..self.floor.end as usize;
        self.index_scratch
            .extend_from_slice(&self.static_indices[floor]);
        gpu.queue.write_buffer(
            &self.static_ib,
            0,
            bytemuck::cast_slice(&self.index_scratch),
        );
        self.static_count = self.index_scratch.len() as u32;
    }

    /// Records the draws: each unit shape's instances in one call, the static world in one,
    /// the paths in one, and last the far people's round parts in one (a second pipeline:
    /// changing pipelines once a frame instead of twice took a frame with one far person from
    /// about 0.61 to 0.49 ms on llvmpipe, `cargo bench --bench crowd_render`). Nearest first:
    /// the robot's and the person's bodies fill much of the robot camera's view, and what they
    /// hide then fails the early depth test unshaded.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, with_depth: bool) {
        pass.set_pipeline(if with_depth { &self.rgbd } else { &self.rgb });
        pass.set_vertex_buffer(1, self.instances.slice(..));
        pass.set_vertex_buffer(0, self.shape_vb.slice(..));
        pass.set_index_buffer(self.shape_ib.slice(..), wgpu::IndexFormat::Uint32);
        let mut first = 2u32;
        for (range, &n) in self.shape_ranges.iter().zip(&self.counts) {
            let end = (first + n).min(self.capacity as u32);
            if end > first {
                pass.draw_indexed(range.clone(), 0, first..end);
            }
            first += n;
        }
        pass.set_vertex_buffer(0, self.static_vb.slice(..));
        pass.set_index_buffer(self.static_ib.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.static_count, 0, 0..1);
        if let (Some(b), n) = (&self.path_vb, self.path_count)
            && n > 0
        {
            pass.set_vertex_buffer(0, b.slice(..));
            pass.draw(0..n, 1..2);
        }
        // The far people last: those drawn exactly, then those with the early depth test.
        let (exact, early) = self.round_counts;
        if exact + early > 0 {
            pass.set_vertex_buffer(0, self.rounds.slice(..));
        }
        if exact > 0 {
            pass.set_pipeline(if with_depth {
                &self.round_rgbd
            } else {
                &self.round_rgb
            });
            pass.draw(0..6, 0..exact);
        }
        if early > 0 {
            pass.set_pipeline(if with_depth {
                &self.round_early_rgbd
            } else {
                &self.round_early_rgb
            });
            pass.draw(0..6, exact..exact + early);
        }
    }
}

/// An error when `t` has frames submitted and not read: `render()` would return an old one.
pub fn none_in_flight(t: &Target) -> Result<()> {
    match t.in_flight() {
        0 => Ok(()),
        n => Err(Error::Gpu(format!(
            "render() with {n} submitted frames unread: read() them first"
        ))),
    }
}

struct Slot {
    color: wgpu::Buffer,
    depth: wgpu::Buffer,
    tx: mpsc::Sender<std::result::Result<(), wgpu::BufferAsyncError>>,
    rx: mpsc::Receiver<std::result::Result<(), wgpu::BufferAsyncError>>,
    /// The submission that fills this slot, the frame's time and whether depth was copied.
    filled: Option<(wgpu::SubmissionIndex, f64, bool)>,
}

/// One view's render targets and readback buffers.
pub struct Target {
    /// The view's intrinsics.
    pub intrinsics: Intrinsics,
    color_view: wgpu::TextureView,
    color: wgpu::Texture,
    bits_view: wgpu::TextureView,
    bits: wgpu::Texture,
    zbuf_view: wgpu::TextureView,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    padded_row: u32,
    slots: Vec<Slot>,
    next: usize,
    pending: VecDeque<usize>,
}

impl Target {
    /// Textures and readback buffers for a view of intrinsics `k`.
    pub fn new(gpu: &Gpu, painter: &Painter, k: Intrinsics) -> Result<Target> {
        let d = &gpu.device;
        let size = wgpu::Extent3d {
            width: k.width,
            height: k.height,
            depth_or_array_layers: 1,
        };
        let tex = |label: &str, format: wgpu::TextureFormat, usage: wgpu::TextureUsages| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let out = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let color = tex("color", COLOR_FORMAT, out);
        let bits = tex("depth bits", DEPTH_BITS_FORMAT, out);
        let zbuf = tex(
            "z-buffer",
            ZBUF_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let globals = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &painter.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        // bytes_per_row must be a multiple of 256: pad, then strip on readback. Both targets
        // hold 4 bytes a texel, so they share the padding.
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (k.width * 4).div_ceil(align) * align;
        let readback = |label: &str| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: padded_row as u64 * k.height as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let slots = (0..SLOTS)
            .map(|_| {
                let (tx, rx) = mpsc::channel();
                Slot {
                    color: readback("color readback"),
                    depth: readback("depth readback"),
                    tx,
                    rx,
                    filled: None,
                }
            })
            .collect();
        let t = Target {
            intrinsics: k,
            color_view: color.create_view(&Default::default()),
            bits_view: bits.create_view(&Default::default()),
            zbuf_view: zbuf.create_view(&Default::default()),
            color,
            bits,
            globals,
            bind_group,
            padded_row,
            slots,
            next: 0,
            pending: VecDeque::new(),
        };
        gpu.check()?;
        Ok(t)
    }

    /// Frames submitted and not yet read.
    pub fn in_flight(&self) -> usize {
        self.pending.len()
    }

    /// Renders with `globals` (the painter already prepared), copies the targets into the next
    /// readback slot, submits and starts mapping it. `time` is stamped on the frame.
    pub fn submit(
        &mut self,
        gpu: &Gpu,
        painter: &Painter,
        globals: &Globals,
        with_depth: bool,
        time: f64,
    ) -> Result<()> {
        let i = self.next;
        if self.slots[i].filled.is_some() {
            return Err(Error::Gpu(format!(
                "{} frames submitted and not read: read one before submitting another",
                self.pending.len()
            )));
        }
        gpu.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(globals));
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let sky = wgpu::Color {
                r: srgb(SKY[0]),
                g: srgb(SKY[1]),
                b: srgb(SKY[2]),
                a: 1.0,
            };
            // Nothing hit reads back as +inf: clear the depth bits to inf's bit pattern
            // (exact in the f64 of a clear colour).
            let inf = wgpu::Color {
                r: f32::INFINITY.to_bits() as f64,
                g: 0.0,
                b: 0.0,
                a: 0.0,
            };
            let att = |view, clear| {
                Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })
            };
            let both = [att(&self.color_view, sky), att(&self.bits_view, inf)];
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: if with_depth { &both } else { &both[..1] },
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.zbuf_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            painter.draw(&mut pass, with_depth);
        }
        let k = self.intrinsics;
        let extent = wgpu::Extent3d {
            width: k.width,
            height: k.height,
            depth_or_array_layers: 1,
        };
        let slot = &self.slots[i];
        let copy = |enc: &mut wgpu::CommandEncoder, tex: &wgpu::Texture, buf: &wgpu::Buffer| {
            enc.copy_texture_to_buffer(
                tex.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: buf,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(self.padded_row),
                        rows_per_image: Some(k.height),
                    },
                },
                extent,
            );
        };
        copy(&mut enc, &self.color, &slot.color);
        if with_depth {
            copy(&mut enc, &self.bits, &slot.depth);
        }
        let index = gpu.queue.submit([enc.finish()]);
        // Map now: the mapping completes once the copy has run, so a caller that submits the
        // next frame before reading this one overlaps the two.
        let bufs: &[&wgpu::Buffer] = if with_depth {
            &[&slot.color, &slot.depth]
        } else {
            &[&slot.color]
        };
        for b in bufs {
            let tx = slot.tx.clone();
            b.map_async(wgpu::MapMode::Read, .., move |r| {
                // The receiver lives as long as the slot; a send can only fail after drop.
                let _ = tx.send(r);
            });
        }
        self.slots[i].filled = Some((index, time, with_depth));
        self.pending.push_back(i);
        self.next = (i + 1) % self.slots.len();
        gpu.check()
    }

    /// Waits for the oldest submitted frame and copies it out (RGB8, depth when it has some).
    /// To reuse a frame's buffers, `read_with(gpu, |v| v.copy_into(&mut frame))`.
    pub fn read(&mut self, gpu: &Gpu) -> Result<Frame> {
        self.read_with(gpu, |v| v.to_frame())
    }

    /// Waits for the oldest submitted frame and hands `f` a view of it in the mapped readback
    /// buffers (RGBA8 rows and depth rows, both padded to the copy alignment), then unmaps
    /// them: a caller that only needs to look at the pixels copies nothing.
    pub fn read_with<R>(&mut self, gpu: &Gpu, f: impl FnOnce(&FrameView<'_>) -> R) -> Result<R> {
        let Some(i) = self.pending.pop_front() else {
            return Err(Error::Gpu("read() with no frame submitted".into()));
        };
        let Some((index, time, with_depth)) = self.slots[i].filled.take() else {
            return Err(Error::Gpu("readback slot lost its frame".into()));
        };
        let slot = &self.slots[i];
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: Some(std::time::Duration::from_secs(60)),
            })
            .map_err(|e| Error::Gpu(format!("{}: waiting for a frame: {e}", gpu.adapter_name())))?;
        let maps = if with_depth { 2 } else { 1 };
        for _ in 0..maps {
            let r = match slot.rx.try_recv() {
                Ok(r) => r,
                // The callbacks run inside poll; one more wait covers a late one.
                Err(_) => {
                    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
                    slot.rx
                        .recv_timeout(std::time::Duration::from_secs(60))
                        .map_err(|e| Error::Gpu(format!("readback never mapped: {e}")))?
                }
            };
            r.map_err(|e| {
                Error::Gpu(format!(
                    "{}: mapping a readback buffer: {e}",
                    gpu.adapter_name()
                ))
            })?;
        }
        let out = {
            let color = slot
                .color
                .get_mapped_range(..)
                .map_err(|e| Error::Gpu(format!("reading the colour readback: {e}")))?;
            let depth = if with_depth {
                Some(
                    slot.depth
                        .get_mapped_range(..)
                        .map_err(|e| Error::Gpu(format!("reading the depth readback: {e}")))?,
                )
            } else {
                None
            };
            let row = self.padded_row as usize;
            f(&FrameView {
                time,
                intrinsics: self.intrinsics,
                color: &color,
                channels: 4,
                color_stride: row,
                depth: depth.as_deref().unwrap_or(&[]),
                depth_stride: row,
            })
        };
        slot.color.unmap();
        if with_depth {
            slot.depth.unmap();
        }
        gpu.check()?;
        Ok(out)
    }
}
