//! Triangle meshes of the scene, built on the CPU: the static world (floor and obstacles)
//! merged into one mesh, unit shapes (cube, cylinder, sphere) instanced for the robot and the
//! person, and ribbons for the overview's paths.
//!
//! Every triangle winds counter-clockwise seen from outside (the pipelines cull back faces).
//! Colours are linear RGB; lighting and the sRGB encoding happen in the vertex shader. Far
//! people are no mesh but [`Round`] parts, ray-cast per pixel by the shader.

use glam::{Mat3, Mat4, Quat, Vec3};

use super::redcull::RedCull;
use super::rounds::{FarPeople, Round};
use crate::scene::solid::Footprint;
use crate::scene::{ObstacleDef, Rgb, SceneDef};
use crate::world::{BodyParts, World, build::FLOOR_THICKNESS, robot};

/// Segments around a cylinder.
pub const CYLINDER_SEGMENTS: usize = 32;
/// Rings from pole to pole of a sphere.
pub const SPHERE_RINGS: usize = 12;
/// Segments around a sphere.
pub const SPHERE_SEGMENTS: usize = 24;
/// Colour of the robot's wheels and caster: near black.
pub const WHEEL_COLOR: Rgb = [0.03, 0.03, 0.03];
/// Colour of the person's path on the overview: pure red, as the paper's Fig. 11.
pub const HUMAN_PATH_COLOR: Rgb = [1.0, 0.0, 0.0];
/// Colour of the robot's path on the overview: pink (sRGB 255, 105, 180), not red.
pub const ROBOT_PATH_COLOR: Rgb = [1.0, 0.141, 0.456];
/// Width of a path ribbon, m.
pub const PATH_WIDTH: f32 = 0.08;

/// One vertex: position, normal and colour, all f32.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position, m.
    pub pos: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Linear RGB colour.
    pub color: [f32; 3],
}

/// Per-instance data: the model matrix, its normal matrix, and a tint (rgb multiplies the
/// vertex colour; w = 1 lit, 0 unlit).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Instance {
    /// Model matrix, column-major.
    pub model: [[f32; 4]; 4],
    /// Normal matrix (inverse transpose of the model's 3x3), columns padded to 4.
    pub normal: [[f32; 4]; 3],
    /// Tint and lit flag.
    pub tint: [f32; 4],
}

impl Instance {
    /// An instance with model matrix `m`, colour `color` and lighting on or off.
    pub fn new(m: Mat4, color: Rgb, lit: bool) -> Instance {
        let n = Mat3::from_mat4(m).inverse().transpose();
        let c = |v: Vec3| [v.x, v.y, v.z, 0.0];
        Instance {
            model: m.to_cols_array_2d(),
            normal: [c(n.x_axis), c(n.y_axis), c(n.z_axis)],
            tint: [color[0], color[1], color[2], if lit { 1.0 } else { 0.0 }],
        }
    }
}

/// Vertices and triangle indices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle indices, three per triangle.
    pub indices: Vec<u32>,
}

impl MeshData {
    fn push(&mut self, pos: Vec3, normal: Vec3, color: Rgb) -> u32 {
        let i = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            pos: pos.into(),
            normal: normal.into(),
            color,
        });
        i
    }

    /// Appends `other`, its indices moved past this mesh's vertices.
    pub fn append(&mut self, other: &MeshData) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// A quad with centre `c`, half-edges `u` and `v` (u x v points outward).
    fn quad(&mut self, c: Vec3, u: Vec3, v: Vec3, color: Rgb) {
        let n = u.cross(v).normalize();
        let a = self.push(c - u - v, n, color);
        let b = self.push(c + u - v, n, color);
        let d = self.push(c + u + v, n, color);
        let e = self.push(c - u + v, n, color);
        self.indices.extend_from_slice(&[a, b, d, a, d, e]);
    }

    /// Transforms positions by `m` and normals by its normal matrix.
    pub fn transformed(mut self, m: Mat4) -> MeshData {
        let n = Mat3::from_mat4(m).inverse().transpose();
        for v in &mut self.vertices {
            v.pos = m.transform_point3(v.pos.into()).into();
            v.normal = (n * Vec3::from(v.normal)).normalize().into();
        }
        self
    }
}

/// A box centred on the origin with half extents `h`.
pub fn cuboid(h: Vec3, color: Rgb) -> MeshData {
    let mut m = MeshData::default();
    let (x, y, z) = (Vec3::X * h.x, Vec3::Y * h.y, Vec3::Z * h.z);
    m.quad(x, y, z, color);
    m.quad(-x, -y, z, color);
    m.quad(y, z, x, color);
    m.quad(-y, -z, x, color);
    m.quad(z, x, y, color);
    m.quad(-z, -x, y, color);
    m
}

/// An upright cylinder of radius `r` from z0 to z1, axis on the origin, with caps.
pub fn cylinder(r: f32, z0: f32, z1: f32, color: Rgb) -> MeshData {
    cylinder_of(r, z0, z1, color, CYLINDER_SEGMENTS)
}

/// As [`cylinder`], with `n` segments round.
pub fn cylinder_of(r: f32, z0: f32, z1: f32, color: Rgb, n: usize) -> MeshData {
    let mut m = MeshData::default();
    for i in 0..n {
        let (d0, d1) = (round_dir(i, n), round_dir(i + 1, n));
        let b0 = m.push(d0 * r + Vec3::Z * z0, d0, color);
        let b1 = m.push(d1 * r + Vec3::Z * z0, d1, color);
        let t1 = m.push(d1 * r + Vec3::Z * z1, d1, color);
        let t0 = m.push(d0 * r + Vec3::Z * z1, d0, color);
        m.indices.extend_from_slice(&[b0, b1, t1, b0, t1, t0]);
    }
    cap_of(&mut m, r, z1, true, color, n);
    cap_of(&mut m, r, z0, false, color, n);
    m
}

/// The unit direction of vertex `i` of `n` round a cylinder (counter-clockwise from +x).
fn round_dir(i: usize, n: usize) -> Vec3 {
    let a = i as f32 / n as f32 * std::f32::consts::TAU;
    Vec3::new(a.cos(), a.sin(), 0.0)
}

/// Appends a cylinder's cap at height `z`, facing up (`up`) or down: a fan round its centre
/// through the `n + 1` vertices of [`round_dir`] (the last repeats the first's angle, as the
/// sides have it).
fn cap_of(m: &mut MeshData, r: f32, z: f32, up: bool, color: Rgb, n: usize) {
    let nz = if up { Vec3::Z } else { -Vec3::Z };
    let c = m.push(Vec3::Z * z, nz, color);
    let ring: Vec<u32> = (0..=n)
        .map(|i| m.push(round_dir(i, n) * r + Vec3::Z * z, nz, color))
        .collect();
    for i in 0..n {
        let (a, b) = (ring[i], ring[i + 1]);
        if up {
            m.indices.extend_from_slice(&[c, a, b]);
        } else {
            m.indices.extend_from_slice(&[c, b, a]);
        }
    }
}

/// Which cap of an upright cylinder faces the eye: none where the eye's height lies between
/// the cylinder's ends (both caps then face away), else the one on the eye's side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cap {
    /// The eye level with the sides: no cap seen.
    None,
    /// The eye above the top: the top cap seen.
    Top,
    /// The eye below the bottom: the bottom cap seen.
    Bottom,
}

impl Cap {
    /// The cap an eye at height `eye_z` sees of a cylinder from `z0` to `z1`.
    pub fn seen(eye_z: f32, z0: f32, z1: f32) -> Cap {
        if eye_z > z1 {
            Cap::Top
        } else if eye_z < z0 {
            Cap::Bottom
        } else {
            Cap::None
        }
    }
}

/// The part of an upright `n`-sided cylinder (as [`cylinder_of`]) that an eye can see once the
/// cylinder is turned by [`outline_turn`]: the sides that may face an eye at angle 0 or at
/// -pi / n about the axis (the two directions the turn leaves it in), their vertices shared
/// between neighbours, and the one cap `cap`. Every side left out faces away from the eye
/// whatever its distance, so a back-face-culled draw of the whole cylinder and of this part
/// cover the same pixels; the part saves the culled triangles' set-up and their vertices.
pub fn cylinder_front_of(r: f32, z0: f32, z1: f32, color: Rgb, n: usize, cap: Cap) -> MeshData {
    let mut m = MeshData::default();
    let side = std::f32::consts::TAU / n as f32;
    // Side i runs from vertex i to i + 1; its outward normal lies at (i + 1/2) side.
    let faces = |i: usize, eye: f32| ((i as f32 + 0.5) * side - eye).cos() > 1e-6;
    // Bottom and top vertex of each vertex round (0 to n, `round_dir` as `cylinder_of` has
    // them: the same bits, so the same pixels where both are drawn), pushed once for the
    // sides that share it.
    let mut at: Vec<Option<(u32, u32)>> = vec![None; n + 1];
    for i in (0..n).filter(|&i| faces(i, 0.0) || faces(i, -side / 2.0)) {
        let mut corner = |k: usize, m: &mut MeshData| {
            *at[k].get_or_insert_with(|| {
                let d = round_dir(k, n);
                (
                    m.push(d * r + Vec3::Z * z0, d, color),
                    m.push(d * r + Vec3::Z * z1, d, color),
                )
            })
        };
        let (b0, t0) = corner(i, &mut m);
        let (b1, t1) = corner(i + 1, &mut m);
        m.indices.extend_from_slice(&[b0, b1, t1, b0, t1, t0]);
    }
    match cap {
        Cap::None => {}
        Cap::Top => cap_of(&mut m, r, z1, true, color, n),
        Cap::Bottom => cap_of(&mut m, r, z0, false, color, n),
    }
    m
}

/// A sphere of radius `r` centred on the origin.
pub fn sphere(r: f32, color: Rgb) -> MeshData {
    sphere_of(r, color, SPHERE_RINGS, SPHERE_SEGMENTS)
}

/// As [`sphere`], with `rings` rings of `segs` segments.
pub fn sphere_of(r: f32, color: Rgb, rings: usize, segs: usize) -> MeshData {
    let mut m = MeshData::default();
    for i in 0..=rings {
        let theta = i as f32 / rings as f32 * std::f32::consts::PI;
        for j in 0..=segs {
            let phi = j as f32 / segs as f32 * std::f32::consts::TAU;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            m.push(n * r, n, color);
        }
    }
    let row = (segs + 1) as u32;
    for i in 0..rings as u32 {
        for j in 0..segs as u32 {
            // Ring i is above ring i + 1: lower j, lower j+1, upper j+1, upper j winds outward.
            let (up0, up1) = (i * row + j, i * row + j + 1);
            let (lo0, lo1) = (up0 + row, up1 + row);
            // At the poles one of the two triangles is degenerate: leave it out.
            if i + 1 < rings as u32 {
                m.indices.extend_from_slice(&[lo0, lo1, up1]);
            }
            if i > 0 {
                m.indices.extend_from_slice(&[lo0, up1, up0]);
            }
        }
    }
    m
}

/// The mesh of one obstacle, placed in the world as `world::build` places its collider: its
/// solid ([`crate::scene::solid`]).
pub fn obstacle(o: &ObstacleDef) -> MeshData {
    let s = o.solid();
    let (x, y) = (s.center[0] as f32, s.center[1] as f32);
    match s.footprint {
        Footprint::Rect { half } => {
            let h = Vec3::new(half[0] as f32, half[1] as f32, s.half_height() as f32);
            let m = Mat4::from_rotation_translation(
                Quat::from_rotation_z(s.yaw as f32),
                Vec3::new(x, y, h.z),
            );
            cuboid(h, s.color).transformed(m)
        }
        Footprint::Disc { radius } => cylinder(radius as f32, 0.0, s.height as f32, s.color)
            .transformed(Mat4::from_translation(Vec3::new(x, y, 0.0))),
    }
}

/// One obstacle's share of the static mesh: its index range and its bounding box (world, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its triangles' indices in [`StaticScene::mesh`].
    pub indices: std::ops::Range<u32>,
    /// Least corner of its bounding box.
    pub min: Vec3,
    /// Greatest corner of its bounding box.
    pub max: Vec3,
}

impl Part {
    /// Squared distance from `p` to the bounding box (zero inside).
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        (p.clamp(self.min, self.max) - p).length_squared()
    }
}

/// The static world in one mesh: every obstacle, then the floor slab (top at z = 0).
#[derive(Debug, Clone, Default)]
pub struct StaticScene {
    /// The merged mesh.
    pub mesh: MeshData,
    /// Each obstacle's part, in scene order.
    pub obstacles: Vec<Part>,
    /// The floor's indices (the last ones).
    pub floor: std::ops::Range<u32>,
}

/// The static world of `scene` (see [`StaticScene`]).
pub fn static_scene(scene: &SceneDef) -> StaticScene {
    let f = &scene.world.floor;
    let t = FLOOR_THICKNESS as f32;
    let mut m = MeshData::default();
    let mut obstacles = Vec::with_capacity(scene.obstacles.len());
    for o in &scene.obstacles {
        let part = obstacle(o);
        let start = m.indices.len() as u32;
        let (min, max) = part.vertices.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(Vec3::from(v.pos)), hi.max(Vec3::from(v.pos))),
        );
        m.append(&part);
        obstacles.push(Part {
            indices: start..m.indices.len() as u32,
            min,
            max,
        });
    }
    // The floor last: the obstacles' fragments are in the z-buffer first, so the floor's
    // behind them fail the early depth test instead of being shaded and then overwritten
    // (a software rasteriser pays for every shaded fragment).
    let start = m.indices.len() as u32;
    m.append(
        &cuboid(
            Vec3::new(f.size[0] as f32 / 2.0, f.size[1] as f32 / 2.0, t / 2.0),
            f.color,
        )
        .transformed(Mat4::from_translation(Vec3::new(0.0, 0.0, -t / 2.0))),
    );
    let floor = start..m.indices.len() as u32;
    StaticScene {
        mesh: m,
        obstacles,
        floor,
    }
}

/// Unit shapes for instancing: which one an instance draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The unit cube, [-0.5, 0.5]^3.
    Cube,
    /// The unit cylinder: radius 1, z in [-0.5, 0.5].
    Cylinder,
    /// The unit sphere: radius 1.
    Sphere,
    /// The part of the unit cylinder a robot camera's eye can see once the cylinder is turned
    /// by [`outline_turn`] ([`cylinder_front_of`]), with the cap it sees.
    CylinderFront(Cap),
}

/// How far a meshed person's drawn outline may depart from round, in pixels at the robot
/// camera's image centre: each part is drawn with the coarsest shape that stays within it
/// (levels of detail by depth and focal length). A cylinder is turned about its axis to face
/// the eye ([`outline_turn`]), which keeps its outline as near round as twice the sides would
/// unturned. At 0.3 px the default 320x240, 130-degree camera (74.6 px focal length) draws a
/// 0.25 m body with 16 sides within 0.53 m, 12 to 1.2 m, 8 to 2.1 m and 6 past that, and a
/// 0.12 m head with 6x12 faces within 2.3 m, 4x8 to 4.0 m, 3x6 to 8.7 m and 2x4 past that; a
/// sharper camera draws finer shapes farther out. (Unturned, the body needed 16 sides to
/// 2.1 m and 12 to 4.7 m: the turn saved about a twelfth of the instructions of the bench's
/// 200-person camera run, 3973 to 3637 million in 10 s.)
/// Past [`ROUND_BELOW_PX`] (3.7 m for that body and camera) people are ray-cast instead, so
/// the two coarsest head levels serve only wide people. On a software renderer a near
/// person's cost is mostly its pixels, the more the thinner its faces (llvmpipe shades each
/// 4x4 block once per triangle that touches it), and the set-up of the triangles it draws; a
/// culled triangle costs little, a front-facing one about 0.25 us.
pub const PERSON_ERROR_PX: f32 = 0.3;
/// People narrower than this many pixels (their body's diameter at the middle of their height,
/// at the image centre's scale) are drawn exactly by ray casting ([`Round`]: two triangles a
/// part) instead of as meshes: on llvmpipe a far person's mesh costs more in per-triangle
/// set-up than the ray cast costs in its few pixels, a near one's less (where the cast writes
/// its own depth every pixel of its rectangle is shaded: [`super::rounds`]). For the default camera and a 0.25 m body:
/// from 3.7 m. With 50 people on the bench floor a frame costs about a quarter less (`cargo
/// bench --bench crowd_render`); 6 and 16 px measured the same within the host's noise.
pub const ROUND_BELOW_PX: f32 = 10.0;
/// Levels of detail of a person's parts.
pub const LEVELS: usize = 4;
/// Segments of a person's cylinders at each level, finest first; the first is also the
/// robot's wheels'.
const CYLINDER_LEVELS: [usize; LEVELS] = [16, 12, 8, 6];
/// Rings and segments of a person's head at each level, finest first; the first is also the
/// robot's caster's.
const SPHERE_LEVELS: [(usize, usize); LEVELS] = [(6, 12), (4, 8), (3, 6), (2, 4)];

/// Instance groups, in draw order: the cube, then each level's cylinder and sphere, then each
/// level's cylinder fronts (with no cap, with the top, with the bottom), finest first
/// ([`shape_group`]).
pub const SHAPES: usize = 1 + 5 * LEVELS;

/// The instance group of a part drawn as `shape` at level of detail `level` (the cube has one).
pub fn shape_group(shape: Shape, level: usize) -> usize {
    let level = level.min(LEVELS - 1);
    let front = 1 + 2 * LEVELS + 3 * level;
    match shape {
        Shape::Cube => 0,
        Shape::Cylinder => 1 + 2 * level,
        Shape::Sphere => 2 + 2 * level,
        Shape::CylinderFront(Cap::None) => front,
        Shape::CylinderFront(Cap::Top) => front + 1,
        Shape::CylinderFront(Cap::Bottom) => front + 2,
    }
}

/// The unit shapes in one mesh, white, and each group's index range in it.
pub fn unit_shapes() -> (MeshData, [std::ops::Range<u32>; SHAPES]) {
    let mut m = MeshData::default();
    let mut ranges: [std::ops::Range<u32>; SHAPES] = Default::default();
    let mut add = |group: usize, part: MeshData| {
        let start = m.indices.len() as u32;
        m.append(&part);
        ranges[group] = start..m.indices.len() as u32;
    };
    add(0, cuboid(Vec3::splat(0.5), [1.0; 3]));
    for level in 0..LEVELS {
        let n = CYLINDER_LEVELS[level];
        add(
            shape_group(Shape::Cylinder, level),
            cylinder_of(1.0, -0.5, 0.5, [1.0; 3], n),
        );
        let (rings, segs) = SPHERE_LEVELS[level];
        add(
            shape_group(Shape::Sphere, level),
            sphere_of(1.0, [1.0; 3], rings, segs),
        );
    }
    for (level, &n) in CYLINDER_LEVELS.iter().enumerate() {
        for cap in [Cap::None, Cap::Top, Cap::Bottom] {
            add(
                shape_group(Shape::CylinderFront(cap), level),
                cylinder_front_of(1.0, -0.5, 0.5, [1.0; 3], n, cap),
            );
        }
    }
    (m, ranges)
}

/// How far a polygon of `n` sides departs from its circle, per unit radius.
fn off_round(n: usize) -> f32 {
    1.0 - (std::f32::consts::PI / n as f32).cos()
}

/// The coarsest level whose shape of `radius` (m) departs from round by at most `allowed` (m);
/// `sides` gives a level's sides round.
fn level_for(radius: f32, allowed: f32, sides: impl Fn(usize) -> usize) -> usize {
    (1..LEVELS)
        .take_while(|&k| radius * off_round(sides(k)) <= allowed)
        .last()
        .unwrap_or(0)
}

/// The turn about the vertical (rad, counter-clockwise from +x) of an upright `n`-sided
/// cylinder of radius `r` on `axis` (the unit mesh's side k at angle 2 pi k / n, turned by it)
/// that puts a vertex, or the middle of a side, toward `eye` (both on the floor plan),
/// whichever brings the two points where the eye's lines touch the circle nearer to vertices:
/// within a quarter of a side's angle, where any turn may leave them half a side's angle off.
/// The outline then departs from the circle's by at most r (1 - cos(pi / 2n)), as a polygon of
/// twice the sides at its worst would. The eye inside the circle: the turn toward it.
pub fn outline_turn(eye: glam::Vec2, axis: glam::Vec2, r: f32, n: usize) -> f32 {
    let to_eye = eye - axis;
    let toward = to_eye.y.atan2(to_eye.x);
    let d = to_eye.length();
    if !(d > r && n > 0) {
        return toward;
    }
    let side = std::f32::consts::TAU / n as f32;
    // The angle at the axis between the eye and either touching point, and how far an angle
    // lies from the nearest vertex when a vertex points at the eye.
    let touch = (r / d).acos();
    let off = |a: f32| {
        let m = a.rem_euclid(side);
        m.min(side - m)
    };
    if off(touch) <= off(touch - side / 2.0) {
        toward
    } else {
        toward + side / 2.0
    }
}

/// The robot camera as the people's shapes are chosen for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonView {
    /// Projection times view (wgpu clip space): people wholly outside it are left out.
    pub view_proj: Mat4,
    /// World to view (x right, y up, z backward).
    pub view: Mat4,
    /// The larger of the two focal lengths, px.
    pub focal_px: f32,
    /// The view's size, px.
    pub width: f32,
    /// The view's height, px.
    pub height: f32,
    /// The eye, world frame: near people's cylinders are turned to face it
    /// ([`outline_turn`]).
    pub eye: Vec3,
}

impl PersonView {
    /// True when a person whose middle is at `at` (world frame) with radius `radius` (m) is
    /// narrower than [`ROUND_BELOW_PX`] at the image centre: its parts are ray-cast.
    pub fn drawn_round(&self, at: Vec3, radius: f32) -> bool {
        let depth = self.depth(at);
        depth > 0.0 && 2.0 * radius * self.focal_px < ROUND_BELOW_PX * depth
    }

    /// Depth of `at` (world frame) along the optical axis, m (negative behind the eye).
    fn depth(&self, at: Vec3) -> f32 {
        -self.view.transform_point3(at).z
    }

    /// The levels of detail of the cylinders and of the head of a person whose middle is at
    /// `at` (world frame), with body radius `body` and head radius `head` (m): at depth z one
    /// pixel at the image centre spans z / f metres.
    pub fn levels(&self, at: Vec3, body: f32, head: f32) -> (usize, usize) {
        let depth = self.depth(at);
        let allowed = PERSON_ERROR_PX * depth / self.focal_px;
        // Behind the eye (or a NaN): the finest.
        if !(depth > 0.0 && allowed > 0.0) {
            return (0, 0);
        }
        (
            // Turned to the eye, a cylinder's outline departs from round as little as that of
            // a polygon of twice its sides ([`outline_turn`]).
            level_for(body, allowed, |k| 2 * CYLINDER_LEVELS[k]),
            level_for(head, allowed, |k| SPHERE_LEVELS[k].1),
        )
    }
}

/// Colours of the moving bodies, taken from the scene (people are drawn from their own
/// definitions in the world, `Human::def`).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyLook {
    /// Robot chassis colour.
    pub robot: Rgb,
}

impl BodyLook {
    /// The look of the scene's robot.
    pub fn of(scene: &SceneDef) -> BodyLook {
        BodyLook {
            robot: scene.robot.color,
        }
    }
}

/// Where [`body_instances`] puts a frame's moving bodies.
pub struct Bodies<'a> {
    /// A scratch buffer (reused, cleared).
    pub parts: &'a mut Vec<(u8, Instance)>,
    /// The instances, grouped by shape (appended to).
    pub out: &'a mut Vec<Instance>,
    /// How many of each shape.
    pub counts: &'a mut [u32; SHAPES],
    /// The far people and the boxes round them (added to, not cleared).
    pub far: &'a mut FarPeople,
}

/// The moving bodies' instances this frame, grouped by shape ([`SHAPES`], [`shape_group`]),
/// into `to`. With `view` (the robot camera), people wholly outside its view are left out, far
/// ones go to `to.far` to be ray-cast ([`ROUND_BELOW_PX`]), with the boxes of the robot and of
/// the near people, whose parts get their level of detail; without (the overview), every
/// person is meshed at the finest. With `red` as well (a frame for the detector alone), the
/// people it could not tell from what lies behind them are left out ([`RedCull`]).
pub fn body_instances(
    world: &World,
    look: &BodyLook,
    view: Option<&PersonView>,
    mut red: Option<&mut RedCull>,
    to: Bodies<'_>,
) {
    let Bodies {
        parts,
        out,
        counts,
        far,
    } = to;
    parts.clear();
    let put = |parts: &mut Vec<(u8, Instance)>, group: usize, m: Mat4, color: Rgb| {
        parts.push((group as u8, Instance::new(m, color, true)));
    };
    let base = world.robot_base_pose();
    let base = Mat4::from_rotation_translation(base.rotation, base.translation);
    let [len, width, height] = world.robot.body_size.map(|v| v as f32);
    let r = world.robot.wheel_radius as f32;
    let track = world.robot.track as f32;
    let clear = robot::CHASSIS_CLEARANCE as f32;
    let ww = robot::WHEEL_WIDTH as f32;
    let cr = robot::CASTER_RADIUS as f32;
    let scaled = |t: Vec3, s: Vec3| Mat4::from_translation(t) * Mat4::from_scale(s);
    // The chassis, its underside CHASSIS_CLEARANCE above the floor.
    put(
        parts,
        0,
        base * scaled(
            Vec3::new(0.0, 0.0, clear + height / 2.0),
            Vec3::new(len, width, height),
        ),
        look.robot,
    );
    // The wheels (the unit cylinder stands along z; tip it onto the axle, y).
    let tip = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    for side in [1.0f32, -1.0] {
        let m = base
            * Mat4::from_translation(Vec3::new(0.0, side * track / 2.0, r))
            * tip
            * Mat4::from_scale(Vec3::new(r, r, ww));
        put(parts, shape_group(Shape::Cylinder, 0), m, WHEEL_COLOR);
    }
    // The rear caster.
    put(
        parts,
        shape_group(Shape::Sphere, 0),
        base * scaled(Vec3::new(-len / 2.0 + cr + 0.02, 0.0, cr), Vec3::splat(cr)),
        WHEEL_COLOR,
    );
    // The robot's box, for the far people's depth test (each unit shape lies within the
    // cube from -1 to 1), and as something the detector may see red in where its colours
    // can pass.
    if let Some(v) = view {
        let (lo, hi) = parts.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), (_, i)| {
                let m = Mat4::from_cols_array_2d(&i.model);
                (0..8).fold((lo, hi), |(lo, hi), k| {
                    let pick = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    let p = m.transform_point3(Vec3::new(pick(1), pick(2), pick(4)));
                    (lo.min(p), hi.max(p))
                })
            },
        );
        far.push_other(lo, hi);
        if let Some(red) = red.as_deref_mut()
            && !(red.never_red(look.robot) && red.never_red(WHEEL_COLOR))
        {
            red.push_box(&v.view_proj, &v.view, lo, hi);
        }
    }
    let person_box = |x: f32, y: f32, r: f32, tall: f32| {
        (Vec3::new(x - r, y - r, 0.0), Vec3::new(x + r, y + r, tall))
    };
    // For a frame the detector alone reads, first the people who may show red.
    if let (Some(v), Some(red)) = (view, red.as_deref_mut()) {
        for (i, h) in world.people.iter().enumerate() {
            let d = &h.def;
            if !red.person_never_red(i, [d.legs_color, d.shirt_color, d.head_color]) {
                let (x, y) = h.position();
                let (min, max) = person_box(x as f32, y as f32, d.radius as f32, d.height as f32);
                red.push_box(&v.view_proj, &v.view, min, max);
            }
        }
    }
    // Every person in view: legs and shirt (cylinders), head (a sphere); a far one's parts
    // ray-cast exactly ([`Round`]), a near one's as meshes at their level of detail. For the
    // detector alone, one who cannot show red and shares pixels with nothing that can but
    // what lies wholly in front is left out ([`RedCull`]), arranged among the far people as
    // if drawn.
    for (i, h) in world.people.iter().enumerate() {
        let (x, y) = h.position();
        let (def, body) = (&h.def, BodyParts::of(&h.def));
        let (xf, yf) = (x as f32, y as f32);
        let (radius, tall) = (def.radius as f32, def.height as f32);
        if view.is_some_and(|v| outside_view(&v.view_proj, xf, yf, radius, tall)) {
            continue;
        }
        let middle = Vec3::new(xf, yf, tall / 2.0);
        let (min, max) = person_box(xf, yf, radius, tall);
        let left_out = match (view, red.as_deref_mut()) {
            (Some(v), Some(red)) => {
                let out = red
                    .person_never_red(i, [def.legs_color, def.shirt_color, def.head_color])
                    && red.clear_of(&v.view_proj, &v.view, min, max);
                red.left_out += u32::from(out);
                out
            }
            _ => false,
        };
        if view.is_some_and(|v| v.drawn_round(middle, radius)) {
            let round = [
                Round::cylinder(xf, yf, body.legs, body.legs_radius, def.legs_color).under(),
                Round::cylinder(xf, yf, body.shirt, body.shirt_radius, def.shirt_color),
                Round::sphere(
                    Vec3::new(xf, yf, body.head_z as f32),
                    body.head_radius as f32,
                    def.head_color,
                ),
            ];
            if left_out {
                far.push_hidden_person(round);
            } else {
                far.push_person(round);
            }
            continue;
        }
        if view.is_some() {
            far.push_other(min, max);
        }
        if left_out {
            continue;
        }
        let (cylinders, head) = view.map_or((0, 0), |v| {
            let widest = body.shirt_radius.max(body.legs_radius) as f32;
            v.levels(
                Vec3::new(xf, yf, tall / 2.0),
                widest,
                body.head_radius as f32,
            )
        });
        let at = Mat4::from_rotation_translation(
            Quat::from_rotation_z(h.heading() as f32),
            Vec3::new(xf, yf, 0.0),
        );
        // Seen from the robot camera, each cylinder is turned so that its outline keeps
        // closest to round ([`outline_turn`]) and only the part that can face the eye is
        // drawn ([`cylinder_front_of`]); the overview draws whole cylinders as the person
        // faces.
        let sides = CYLINDER_LEVELS[cylinders.min(LEVELS - 1)];
        let upright = |(z0, z1): (f64, f64), radius: f64| {
            let (z0, z1, radius) = (z0 as f32, z1 as f32, radius as f32);
            let (turned, group) = view.map_or((at, shape_group(Shape::Cylinder, 0)), |v| {
                let turn = outline_turn(v.eye.truncate(), glam::Vec2::new(xf, yf), radius, sides);
                let cap = Cap::seen(v.eye.z, z0, z1);
                (
                    Mat4::from_rotation_translation(
                        Quat::from_rotation_z(turn),
                        Vec3::new(xf, yf, 0.0),
                    ),
                    shape_group(Shape::CylinderFront(cap), cylinders),
                )
            });
            let m = turned
                * scaled(
                    Vec3::new(0.0, 0.0, (z0 + z1) / 2.0),
                    Vec3::new(radius, radius, z1 - z0),
                );
            (group, m)
        };
        let (group, m) = upright(body.legs, body.legs_radius);
        put(parts, group, m, def.legs_color);
        let (group, m) = upright(body.shirt, body.shirt_radius);
        put(parts, group, m, def.shirt_color);
        put(
            parts,
            shape_group(Shape::Sphere, head),
            at * scaled(
                Vec3::new(0.0, 0.0, body.head_z as f32),
                Vec3::splat(body.head_radius as f32),
            ),
            def.head_color,
        );
    }
    // Group by group, each in the order put.
    for (g, count) in counts.iter_mut().enumerate() {
        let before = out.len();
        out.extend(
            parts
                .iter()
                .filter(|(group, _)| *group as usize == g)
                .map(|(_, i)| *i),
        );
        *count = (out.len() - before) as u32;
    }
}

/// True when the upright box round a person (axis at (x, y), radius `r`, height `h`) lies
/// wholly outside one plane of the clip volume of `m` (projection times view; wgpu's depth
/// runs 0..w): nothing of it can be drawn.
fn outside_view(m: &Mat4, x: f32, y: f32, r: f32, h: f32) -> bool {
    box_outside_view(m, Vec3::new(x - r, y - r, 0.0), Vec3::new(x + r, y + r, h))
}

/// True when the box from `min` to `max` lies wholly outside the view of `m` (projection
/// times view, wgpu clip space): all eight corners beyond one clip plane. A box that passes
/// may still be out of view (a conservative test); one that fails cannot add a pixel.
pub fn box_outside_view(m: &Mat4, min: Vec3, max: Vec3) -> bool {
    let corners = [
        (min.x, min.y, min.z),
        (max.x, min.y, min.z),
        (min.x, max.y, min.z),
        (max.x, max.y, min.z),
        (min.x, min.y, max.z),
        (max.x, min.y, max.z),
        (min.x, max.y, max.z),
        (max.x, max.y, max.z),
    ]
    .map(|(a, b, c)| *m * glam::Vec4::new(a, b, c, 1.0));
    let all = |f: &dyn Fn(&glam::Vec4) -> bool| corners.iter().all(f);
    all(&|c| c.x < -c.w)
        || all(&|c| c.x > c.w)
        || all(&|c| c.y < -c.w)
        || all(&|c| c.y > c.w)
        || all(&|c| c.z < 0.0)
        || all(&|c| c.z > c.w)
}

/// Appends a flat ribbon along `path` at height `z` (unlit colour `color`, normal up) to
/// `out` as a triangle list. Each segment runs half a width past its ends to close the joins.
pub fn ribbon(path: &[(f32, f32)], z: f32, color: Rgb, out: &mut Vec<Vertex>) {
    let hw = PATH_WIDTH / 2.0;
    for w in path.windows(2) {
        let (a, b) = (Vec3::new(w[0].0, w[0].1, z), Vec3::new(w[1].0, w[1].1, z));
        let d = b - a;
        let len = d.length();
        // Also skips NaN lengths.
        if len.is_nan() || len <= 1e-6 {
            continue;
        }
        let u = d / len * hw;
        let l = Vec3::new(-u.y, u.x, 0.0);
        let (a, b) = (a - u, b + u);
        let v = |p: Vec3| Vertex {
            pos: p.into(),
            normal: [0.0, 0.0, 1.0],
            color,
        };
        // Counter-clockwise seen from above: right-back, right-front, left-front, left-back.
        let q = [v(a - l), v(b - l), v(b + l), v(a + l)];
        out.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_out_of_view_are_told_from_those_in_it() {
        // A 90-degree frustum at the origin looking along +x (z up), near 0.1 m, far 50 m,
        // depth 0 to 1 as in wgpu.
        let view = glam::camera::rh::view::look_to_mat4(Vec3::ZERO, Vec3::X, Vec3::Z);
        let proj = glam::camera::rh::proj::directx::perspective(
            std::f32::consts::FRAC_PI_2,
            1.0,
            0.1,
            50.0,
        );
        let m = proj * view;
        let unit = |c: Vec3| (c - Vec3::splat(0.5), c + Vec3::splat(0.5));
        let out = |(a, b): (Vec3, Vec3)| box_outside_view(&m, a, b);
        assert!(!out(unit(Vec3::new(5.0, 0.0, 0.0))), "ahead");
        assert!(out(unit(Vec3::new(-5.0, 0.0, 0.0))), "behind");
        assert!(out(unit(Vec3::new(2.0, 6.0, 0.0))), "far to the left");
        assert!(out(unit(Vec3::new(80.0, 0.0, 0.0))), "past the far plane");
        // Straddling the left edge and the camera's own position: not culled.
        assert!(!out(unit(Vec3::new(3.0, 3.4, 0.0))), "on the edge");
        assert!(
            !out((Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0))),
            "round the eye"
        );
    }

    /// Every triangle's winding agrees with its vertices' normals (outward, counter-clockwise).
    fn outward(m: &MeshData) -> bool {
        m.indices.chunks(3).all(|t| {
            let p = |i: u32| Vec3::from(m.vertices[i as usize].pos);
            let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            let vn = Vec3::from(m.vertices[t[0] as usize].normal);
            n.length() < 1e-9 || n.dot(vn) > 0.0
        })
    }

    #[test]
    fn static_parts_tile_the_mesh_and_bound_their_obstacles() {
        let s = crate::scene::load_str(
            "(name: \"p\", obstacles: [Box(center: (2.0, 1.0), size: (1.0, 0.5, 0.8)), \
             Cylinder(center: (-1.0, 0.0), radius: 0.25, height: 1.2), \
             Wall(from: (0.0, -3.0), to: (4.0, -3.0))], human: None)",
            std::path::Path::new("p.ron"),
        )
        .expect("scene");
        let st = static_scene(&s);
        assert_eq!(st.obstacles.len(), 3);
        // The parts, then the floor, cover the indices once, in order.
        let mut next = 0;
        for p in st.obstacles.iter().map(|p| &p.indices).chain([&st.floor]) {
            assert_eq!(p.start, next);
            assert!(p.end > p.start);
            next = p.end;
        }
        assert_eq!(next as usize, st.mesh.indices.len());
        let b = &st.obstacles[0];
        assert!(
            (b.min - Vec3::new(1.5, 0.75, 0.0)).length() < 1e-5,
            "{:?}",
            b.min
        );
        assert!(
            (b.max - Vec3::new(2.5, 1.25, 0.8)).length() < 1e-5,
            "{:?}",
            b.max
        );
        // Distances to a box: zero inside, to the nearest face or corner outside.
        assert_eq!(b.distance_squared(Vec3::new(2.0, 1.0, 0.4)), 0.0);
        assert!((b.distance_squared(Vec3::new(0.5, 1.0, 0.4)) - 1.0).abs() < 1e-5);
        assert!((b.distance_squared(Vec3::new(3.5, 2.25, 0.8)) - 2.0).abs() < 1e-5);
        let c = &st.obstacles[1];
        assert!((c.max.z - 1.2).abs() < 1e-5 && (c.min.x + 1.25).abs() < 1e-3);
    }

    #[test]
    fn shapes_wind_outward() {
        assert!(outward(&cuboid(Vec3::new(1.0, 2.0, 3.0), [1.0; 3])));
        assert!(outward(&cylinder(0.5, 0.0, 1.0, [1.0; 3])));
        assert!(outward(&sphere(1.0, [1.0; 3])));
        let (m, r) = unit_shapes();
        assert!(outward(&m));
        assert_eq!(r[SHAPES - 1].end as usize, m.indices.len());
    }

    #[test]
    fn people_get_coarser_with_depth_and_finer_with_focal_length() {
        let view = |f: f32| PersonView {
            view_proj: Mat4::IDENTITY,
            // An eye at the origin looking along +x, z up (x right, y up, z backward).
            view: Mat4::from_cols(
                glam::Vec4::new(0.0, 0.0, -1.0, 0.0),
                glam::Vec4::new(-1.0, 0.0, 0.0, 0.0),
                glam::Vec4::new(0.0, 1.0, 0.0, 0.0),
                glam::Vec4::W,
            ),
            focal_px: f,
            width: 320.0,
            height: 240.0,
            eye: Vec3::ZERO,
        };
        // The default camera: 320 px across 130 degrees; the default person's 0.25 m body and
        // 0.12 m head, at the distances PERSON_ERROR_PX's documentation gives.
        let f = 160.0 / 65f32.to_radians().tan();
        let v = view(f);
        let at = |d: f32| Vec3::new(d, 0.0, 0.9);
        for (d, want) in [
            (0.5, (0, 0)),
            (0.55, (1, 0)),
            (1.1, (1, 0)),
            (1.3, (2, 0)),
            (2.0, (2, 0)),
            (2.2, (3, 0)),
            (2.4, (3, 1)),
            (4.1, (3, 2)),
            (8.8, (3, 3)),
            (25.0, (3, 3)),
        ] {
            assert_eq!(v.levels(at(d), 0.25, 0.12), want, "at {d} m");
        }
        // Twice the focal length: the same levels twice as far; behind the eye, the finest.
        let sharp = view(2.0 * f);
        for d in [0.5, 0.55, 1.1, 1.3, 2.2, 2.4, 4.1, 8.8] {
            assert_eq!(
                sharp.levels(at(2.0 * d), 0.25, 0.12),
                v.levels(at(d), 0.25, 0.12),
                "at {d} m"
            );
            assert_eq!(v.levels(at(-d), 0.25, 0.12), (0, 0));
        }
        // Every coarser level chosen keeps the outline within the budget at that depth.
        for d in [1.0f32, 3.0, 6.0, 12.0] {
            let (c, h) = v.levels(at(d), 0.25, 0.12);
            let px = |r: f32, n: usize| r * off_round(n) * f / d;
            // (the finest is drawn whatever it departs by; a cylinder turned to the eye
            // departs as a polygon of twice its sides)
            assert!(
                px(0.25, 2 * CYLINDER_LEVELS[c]) <= PERSON_ERROR_PX || c == 0,
                "body at {d} m"
            );
            assert!(
                px(0.12, SPHERE_LEVELS[h].1) <= PERSON_ERROR_PX || h == 0,
                "head at {d} m"
            );
        }
    }

    /// How far inside the circle's outline, seen from `eye`, the outline of the `n`-gon
    /// inscribed in it (radius `r`, on the origin, vertex k at `turn` + 2 pi k / n) lies on
    /// either side, m: the largest distance from the lines through the eye that touch the
    /// circle to the nearest vertex on each side.
    fn outline_gap(eye: glam::Vec2, r: f32, n: usize, turn: f32) -> f32 {
        let d = eye.length();
        let half = (r / d).asin();
        let toward_axis = (-eye.y).atan2(-eye.x);
        let (mut left, mut right) = (f32::NEG_INFINITY, f32::INFINITY);
        for k in 0..n {
            let a = turn + k as f32 * std::f32::consts::TAU / n as f32;
            let v = glam::Vec2::new(a.cos(), a.sin()) * r - eye;
            let rel = (v.y.atan2(v.x) - toward_axis + std::f32::consts::PI)
                .rem_euclid(std::f32::consts::TAU)
                - std::f32::consts::PI;
            left = left.max(rel);
            right = right.min(rel);
        }
        // an angle short of the tangent, times the distance to the touching point
        let reach = (d * d - r * r).sqrt();
        ((half - left).max(0.0) * reach).max((half + right).max(0.0) * reach)
    }

    #[test]
    fn issue16_cylinders_turned_to_the_eye_keep_their_outline_within_a_quarter_side() {
        // Eyes all round and at many distances, each level's sides: the turned polygon's
        // outline stays within r (1 - cos(pi / 2n)) of the circle's on both sides, where the
        // person's own heading leaves it up to r (1 - cos(pi / n)) off.
        let r = 0.25f32;
        let mut worst_heading = 0.0f32;
        for n in CYLINDER_LEVELS {
            let bound = r * off_round(2 * n);
            for i in 0..97 {
                let a = i as f32 * 0.0647;
                for d in [0.4f32, 0.7, 1.0, 1.9, 3.3, 6.0] {
                    let eye = glam::Vec2::new(a.cos(), a.sin()) * d;
                    let turn = outline_turn(eye, glam::Vec2::ZERO, r, n);
                    let gap = outline_gap(eye, r, n, turn);
                    assert!(
                        gap <= bound * 1.02 + 1e-6,
                        "n {n}, eye {eye}: {gap} > {bound}"
                    );
                    worst_heading = worst_heading.max(outline_gap(eye, r, n, 0.3) / bound);
                }
            }
        }
        // Unturned, some eyes see the polygon more than twice as far off.
        assert!(worst_heading > 2.0, "{worst_heading}");
        // On the axis or inside the circle: toward the eye, no NaN.
        assert!(outline_turn(glam::Vec2::ZERO, glam::Vec2::ZERO, r, 8).is_finite());
        assert!(outline_turn(glam::Vec2::new(0.1, 0.0), glam::Vec2::ZERO, r, 8).abs() < 1e-6);
    }

    /// The triangles of `m` after `model`, each as its three corners' bits (in winding order,
    /// starting from the least) and whether it faces `eye` (the eye on the outer side of its
    /// plane by more than `slack`, m).
    fn placed_triangles(m: &MeshData, model: Mat4, eye: Vec3, slack: f32) -> Vec<([u32; 9], bool)> {
        m.indices
            .chunks(3)
            .map(|t| {
                let p = [t[0], t[1], t[2]]
                    .map(|i| model.transform_point3(Vec3::from(m.vertices[i as usize].pos)));
                let n = (p[1] - p[0]).cross(p[2] - p[0]);
                let facing = n.length() > 1e-12 && n.normalize().dot(eye - p[0]) > slack;
                let first = (0..3)
                    .min_by_key(|&k| p[k].to_array().map(f32::to_bits))
                    .unwrap_or(0);
                let mut bits = [0u32; 9];
                for k in 0..3 {
                    let q = p[(first + k) % 3];
                    bits[3 * k..3 * k + 3].copy_from_slice(&q.to_array().map(f32::to_bits));
                }
                (bits, facing)
            })
            .collect()
    }

    #[test]
    fn issue16_front_parts_of_cylinders_keep_every_face_the_eye_sees() {
        // Legs and shirt of a 0.25 m person, eyes all round at many distances and three
        // heights: every triangle of the whole cylinder that faces the eye is in the front
        // part, bit for bit (the culled draws of both cover the same pixels), and the part
        // has no triangle the whole lacks.
        let r = 0.25f32;
        for n in CYLINDER_LEVELS {
            for (z0, z1) in [(0.0f32, 0.875), (0.875, 1.48)] {
                for eye_z in [0.3f32, 0.7, 1.6] {
                    let cap = Cap::seen(eye_z, z0, z1);
                    let whole = cylinder_of(1.0, -0.5, 0.5, [1.0; 3], n);
                    let front = cylinder_front_of(1.0, -0.5, 0.5, [1.0; 3], n, cap);
                    assert!(front.indices.len() < whole.indices.len() * 3 / 4, "n {n}");
                    for i in 0..61 {
                        let a = i as f32 * 0.103;
                        for d in [0.3f32, 0.5, 1.0, 2.2, 6.0] {
                            let axis = glam::Vec2::new(0.4, -0.2);
                            let eye2 = axis + glam::Vec2::new(a.cos(), a.sin()) * d;
                            let eye = eye2.extend(eye_z);
                            let turn = outline_turn(eye2, axis, r, n);
                            let model =
                                Mat4::from_rotation_translation(
                                    Quat::from_rotation_z(turn),
                                    axis.extend(0.0),
                                ) * Mat4::from_translation(Vec3::new(0.0, 0.0, (z0 + z1) / 2.0))
                                    * Mat4::from_scale(Vec3::new(r, r, z1 - z0));
                            let all = placed_triangles(&whole, model, eye, 1e-6);
                            let kept = placed_triangles(&front, model, eye, 0.0);
                            let kept_bits: std::collections::BTreeSet<_> =
                                kept.iter().map(|t| t.0).collect();
                            let all_bits: std::collections::BTreeSet<_> =
                                all.iter().map(|t| t.0).collect();
                            for (bits, facing) in &all {
                                assert!(
                                    !facing || kept_bits.contains(bits),
                                    "n {n}, eye {eye}: a face seen is left out"
                                );
                            }
                            assert!(kept_bits.is_subset(&all_bits), "n {n}, eye {eye}");
                        }
                    }
                }
            }
        }
        assert_eq!(Cap::seen(0.5, 0.0, 0.875), Cap::None);
        assert_eq!(Cap::seen(1.0, 0.0, 0.875), Cap::Top);
        assert_eq!(Cap::seen(0.5, 0.875, 1.48), Cap::Bottom);
    }

    #[test]
    fn shape_groups_are_the_unit_shapes_ranges() {
        let (m, r) = unit_shapes();
        let mut seen = std::collections::BTreeSet::new();
        let shapes = [
            Shape::Cylinder,
            Shape::Sphere,
            Shape::CylinderFront(Cap::None),
            Shape::CylinderFront(Cap::Top),
            Shape::CylinderFront(Cap::Bottom),
        ];
        for level in 0..LEVELS {
            for shape in shapes {
                assert!(seen.insert(shape_group(shape, level)));
            }
        }
        assert!(seen.insert(shape_group(Shape::Cube, 0)));
        assert_eq!(seen.len(), SHAPES);
        // Coarser levels have fewer triangles, front parts fewer than the whole shapes, and
        // the ranges tile the mesh in group order.
        let tris = |g: usize| r[g].len() / 3;
        for level in 1..LEVELS {
            for shape in shapes {
                assert!(tris(shape_group(shape, level)) < tris(shape_group(shape, level - 1)));
            }
        }
        for level in 0..LEVELS {
            let whole = tris(shape_group(Shape::Cylinder, level));
            for cap in [Cap::None, Cap::Top, Cap::Bottom] {
                assert!(tris(shape_group(Shape::CylinderFront(cap), level)) < whole);
            }
        }
        for g in 1..SHAPES {
            assert_eq!(r[g].start, r[g - 1].end);
        }
        assert_eq!(r[SHAPES - 1].end as usize, m.indices.len());
    }

    #[test]
    fn ribbon_faces_up() {
        let mut v = Vec::new();
        ribbon(
            &[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (1.0, 1.0)],
            0.01,
            [1.0, 0.0, 0.0],
            &mut v,
        );
        assert_eq!(v.len(), 12);
        for t in v.chunks(3) {
            let p = |i: usize| Vec3::from(t[i].pos);
            assert!((p(1) - p(0)).cross(p(2) - p(0)).z > 0.0);
        }
    }
}
