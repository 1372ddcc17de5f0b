//! What goes on each MCAP channel: followbot's records as Foxglove's well-known schemas
//! (protobuf, from the `foxglove` crate) and two JSON channels of its own (`/follower`,
//! `/truth`). Pure functions, cheap enough for the simulation thread; the PNG encoding of the
//! camera frames is the writer thread's.
//!
//! Frames follow REP 105: `world` (the scene's fixed frame) → `odom` (the robot's start pose,
//! drifted so that `odom` → `base_link` is the odometry and the chain lands on the true pose) →
//! `base_link` → `laser`, and → `camera` → `camera_optical` (z forward, x right, y down, as
//! images are projected).

use std::borrow::Cow;

use foxglove::Encode;
use foxglove::messages::{
    CameraCalibration, CircleAnnotation, Color, CompressedImage, CubePrimitive, CylinderPrimitive,
    FrameTransform, FrameTransforms, ImageAnnotations, KeyValuePair, LaserScan as FoxScan,
    LinePrimitive, Point2, Point3, PointsAnnotation, Pose, PoseInFrame, Quaternion, RawImage,
    SceneEntity, SceneUpdate, TextPrimitive, Timestamp, Vector3, line_primitive, points_annotation,
};
use glam::{DMat3, DQuat, DVec3};
use serde_json::json;

use crate::control::ControlEvent;
use crate::geom::Pose2;
use crate::output::sink::{CameraSeen, Tick};
use crate::render::{Frame, Intrinsics};
use crate::scene::{MountDef, ObstacleDef, Rgb, SceneDef};
use crate::sensors::laser::LaserScan;

/// The scene's fixed frame.
pub const WORLD: &str = "world";
/// The odometry frame (REP 105), whose origin is the robot's start pose.
pub const ODOM: &str = "odom";
/// The robot's base frame (origin on the floor between the wheels).
pub const BASE: &str = "base_link";
/// The laser's frame.
pub const LASER: &str = "laser";
/// The camera's body frame (x forward, y left, z up).
pub const CAMERA: &str = "camera";
/// The camera's optical frame (z forward, x right, y down), the images' frame.
pub const CAMERA_OPTICAL: &str = "camera_optical";

/// One channel of the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// `/scan`: foxglove.LaserScan in `laser`, every scan.
    Scan,
    /// `/camera/image`: foxglove.CompressedImage (PNG) in `camera_optical`.
    Image,
    /// `/camera/depth`: foxglove.RawImage, 16UC1 millimetres (runs that read depth).
    Depth,
    /// `/camera/calibration`: foxglove.CameraCalibration, with every image.
    Calibration,
    /// `/tf`: foxglove.FrameTransforms, every control tick.
    Tf,
    /// `/odom`: foxglove.PoseInFrame, the odometry pose in `odom`.
    Odom,
    /// `/robot/pose`: foxglove.PoseInFrame, the ground-truth pose in `world`.
    RobotPose,
    /// `/people`: foxglove.SceneUpdate, the person's body, every control tick.
    People,
    /// `/obstacles`: foxglove.SceneUpdate, once at t = 0 (the floor and the obstacles).
    Obstacles,
    /// `/paths`: foxglove.SceneUpdate, the robot's and the person's paths so far.
    Paths,
    /// `/follower`: JSON, what the controller believes, every control tick.
    Follower,
    /// `/detections`: foxglove.ImageAnnotations, every camera frame.
    Detections,
    /// `/truth`: JSON, the ground-truth label of every camera frame.
    Truth,
    /// `/sonar`: foxglove.SceneUpdate, the rear sonar ring's echoes in `base_link`, with
    /// every scan (runs with the ring; an empty channel otherwise).
    Sonar,
}

impl Topic {
    /// Every channel, in the order they are registered (channel id = index + 1).
    pub const ALL: [Topic; 14] = [
        Topic::Scan,
        Topic::Image,
        Topic::Depth,
        Topic::Calibration,
        Topic::Tf,
        Topic::Odom,
        Topic::RobotPose,
        Topic::People,
        Topic::Obstacles,
        Topic::Paths,
        Topic::Follower,
        Topic::Detections,
        Topic::Truth,
        Topic::Sonar,
    ];

    /// The topic's name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Scan => "/scan",
            Topic::Image => "/camera/image",
            Topic::Depth => "/camera/depth",
            Topic::Calibration => "/camera/calibration",
            Topic::Tf => "/tf",
            Topic::Odom => "/odom",
            Topic::RobotPose => "/robot/pose",
            Topic::People => "/people",
            Topic::Obstacles => "/obstacles",
            Topic::Paths => "/paths",
            Topic::Follower => "/follower",
            Topic::Detections => "/detections",
            Topic::Truth => "/truth",
            Topic::Sonar => "/sonar",
        }
    }

    /// The index of the topic in [`Topic::ALL`].
    pub fn index(self) -> usize {
        Topic::ALL.iter().position(|&t| t == self).unwrap_or(0)
    }

    /// The schema (name, encoding, data) and the message encoding of the channel.
    pub fn schema(self) -> (String, String, Cow<'static, [u8]>, &'static str) {
        fn of<M: Encode>() -> (String, String, Cow<'static, [u8]>, &'static str) {
            match M::get_schema() {
                Some(s) => (s.name, s.encoding, s.data, "protobuf"),
                None => (String::new(), String::new(), Cow::Borrowed(&[]), "protobuf"),
            }
        }
        let json = |name: &str, schema: &'static str| {
            (
                name.to_string(),
                "jsonschema".to_string(),
                Cow::Borrowed(schema.as_bytes()),
                "json",
            )
        };
        match self {
            Topic::Scan => of::<FoxScan>(),
            Topic::Image => of::<CompressedImage>(),
            Topic::Depth => of::<RawImage>(),
            Topic::Calibration => of::<CameraCalibration>(),
            Topic::Tf => of::<FrameTransforms>(),
            Topic::Odom | Topic::RobotPose => of::<PoseInFrame>(),
            Topic::People | Topic::Obstacles | Topic::Paths | Topic::Sonar => of::<SceneUpdate>(),
            Topic::Detections => of::<ImageAnnotations>(),
            Topic::Follower => json("followbot.Follower", FOLLOWER_SCHEMA),
            Topic::Truth => json("followbot.Truth", TRUTH_SCHEMA),
        }
    }
}

const FOLLOWER_SCHEMA: &str = r#"{"type":"object","description":"What the controller believes at a control tick; positions in the odometry frame, m","properties":{"t":{"type":"number","description":"simulated time, s"},"state":{"type":["string","null"]},"state_index":{"type":["integer","null"],"description":"0 Search, 1 Follow, 2 Avoid, 3 Reacquire"},"reason":{"type":["string","null"],"description":"why the last state change happened"},"target":{"type":["array","null"],"items":{"type":"number"}},"d":{"type":["number","null"],"description":"distance to the target estimate, m"},"theta":{"type":["number","null"],"description":"bearing of the target estimate, rad, counter-clockwise positive"},"dummy_point":{"type":["array","null"],"items":{"type":"number"}},"last_seen":{"type":["array","null"],"items":{"type":"number"}},"cmd_v":{"type":"number"},"cmd_w":{"type":"number"}}}"#;

const TRUTH_SCHEMA: &str = r#"{"type":"object","description":"Ground truth of the person's shirt in a camera frame (null without a person)","properties":{"t":{"type":"number"},"frame":{"type":"integer"},"truth":{"type":["object","null"],"properties":{"visible":{"type":"boolean"},"visible_fraction":{"type":"number"},"cx":{"type":"number"},"cy":{"type":"number"},"bbox":{"type":"array","items":{"type":"number"}},"area":{"type":"number"},"bearing":{"type":"number"},"range":{"type":"number"},"surface_range":{"type":"number"},"x":{"type":"number"},"y":{"type":"number"}}}}}"#;

/// Simulated time in nanoseconds (MCAP's log and publish time).
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// Simulated time as a Foxglove timestamp.
pub fn stamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A message's protobuf bytes.
pub fn encode<M: Encode>(m: &M) -> Vec<u8> {
    let mut buf = Vec::new();
    encode_into(m, &mut buf);
    buf
}

/// As [`encode`], into `buf` (cleared first), so that a caller can keep one buffer for its
/// large messages.
pub fn encode_into<M: Encode>(m: &M, buf: &mut Vec<u8>) {
    buf.clear();
    buf.reserve(m.encoded_len().unwrap_or(256));
    // Encoding into a Vec cannot run out of room.
    let _ = m.encode(buf);
}

fn vec3(v: DVec3) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quat(q: DQuat) -> Quaternion {
    Quaternion {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    }
}

fn color(c: Rgb, a: f64) -> Color {
    Color {
        r: c[0] as f64,
        g: c[1] as f64,
        b: c[2] as f64,
        a,
    }
}

fn pose(p: DVec3, q: DQuat) -> Pose {
    Pose {
        position: Some(vec3(p)),
        orientation: Some(quat(q)),
    }
}

fn transform(t: f64, parent: &str, child: &str, p: DVec3, q: DQuat) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp(t)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(vec3(p)),
        rotation: Some(quat(q)),
    }
}

/// A sensor mount's rotation, as `world::mount_pose` turns it: yaw about z, then the tilt
/// (positive looking up) about -y.
pub fn mount_rotation(m: &MountDef) -> DQuat {
    DQuat::from_rotation_z(m.yaw_deg.to_radians())
        * DQuat::from_rotation_y(-m.pitch_deg.to_radians())
}

/// The camera's optical frame in its body frame: optical z is body x (forward), optical x
/// is body -y (right), optical y is body -z (down).
pub fn optical_rotation() -> DQuat {
    DQuat::from_mat3(&DMat3::from_cols(
        DVec3::new(0.0, -1.0, 0.0),
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::X,
    ))
}

/// The inverse of a planar pose.
fn inverse(p: Pose2) -> Pose2 {
    let (s, c) = p.yaw.sin_cos();
    Pose2::new(-(c * p.x + s * p.y), s * p.x - c * p.y, -p.yaw)
}

fn planar(t: f64, parent: &str, child: &str, p: Pose2) -> FrameTransform {
    transform(
        t,
        parent,
        child,
        DVec3::new(p.x, p.y, 0.0),
        DQuat::from_rotation_z(p.yaw),
    )
}

/// `/tf` at a control tick: world → odom (the true pose composed with the inverse of the
/// odometry, so that the chain ends on the truth), odom → base_link (the odometry), and the
/// fixed mounts base_link → laser, base_link → camera → camera_optical.
pub fn transforms(scene: &SceneDef, tick: &Tick) -> FrameTransforms {
    let t = tick.t;
    let world_odom = tick.robot.compose(&inverse(tick.odom));
    let mount = |child: &str, m: &MountDef| {
        transform(t, BASE, child, DVec3::new(m.x, m.y, m.z), mount_rotation(m))
    };
    FrameTransforms {
        transforms: vec![
            planar(t, WORLD, ODOM, world_odom),
            planar(t, ODOM, BASE, tick.odom),
            mount(LASER, &scene.laser.mount),
            mount(CAMERA, &scene.camera.mount),
            transform(t, CAMERA, CAMERA_OPTICAL, DVec3::ZERO, optical_rotation()),
        ],
    }
}

/// A planar pose in `frame`.
pub fn pose_in_frame(t: f64, frame: &str, p: Pose2) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(stamp(t)),
        frame_id: frame.into(),
        pose: Some(pose(
            DVec3::new(p.x, p.y, 0.0),
            DQuat::from_rotation_z(p.yaw),
        )),
    }
}

/// `/scan`: the scan in the laser's frame, its ranges as they are (`+inf` no return, `-inf`
/// closer than `range_min`).
pub fn laser_scan(scan: &LaserScan) -> FoxScan {
    FoxScan {
        timestamp: Some(stamp(scan.stamp)),
        frame_id: LASER.into(),
        pose: Some(pose(DVec3::ZERO, DQuat::IDENTITY)),
        start_angle: scan.angle_min as f64,
        end_angle: scan.angle_max as f64,
        ranges: scan.ranges.iter().map(|&r| r as f64).collect(),
        intensities: Vec::new(),
    }
}

/// `/camera/calibration`: a pinhole camera without distortion.
pub fn calibration(t: f64, k: &Intrinsics) -> CameraCalibration {
    CameraCalibration {
        timestamp: Some(stamp(t)),
        frame_id: CAMERA_OPTICAL.into(),
        width: k.width,
        height: k.height,
        distortion_model: "plumb_bob".into(),
        d: vec![0.0; 5],
        k: vec![k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        r: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: vec![
            k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
    }
}

/// `/camera/image`: PNG bytes.
pub fn png_image(t: f64, png: Vec<u8>) -> CompressedImage {
    CompressedImage {
        timestamp: Some(stamp(t)),
        frame_id: CAMERA_OPTICAL.into(),
        data: png.into(),
        format: "png".into(),
    }
}

/// `/camera/depth`: 16-bit millimetres (0: no depth), little-endian; `None` when the frame
/// carries no depth (runs that do not read it: the oracle's).
pub fn depth_image(t: f64, frame: &Frame) -> Option<RawImage> {
    if frame.depth.is_empty() {
        return None;
    }
    // Millimetres (a loop the compiler vectorises), then their little-endian bytes: on a
    // little-endian machine the values' own memory, not a copy (150 kB a frame at 320x240).
    let mm = crate::output::frames::depth_to_mm(&frame.depth);
    let data = if cfg!(target_endian = "little") {
        bytes::Bytes::from_owner(LeMillimetres(mm))
    } else {
        bytes::Bytes::from(mm.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
    };
    Some(RawImage {
        timestamp: Some(stamp(t)),
        frame_id: CAMERA_OPTICAL.into(),
        width: frame.width(),
        height: frame.height(),
        encoding: "16UC1".into(),
        step: frame.width() * 2,
        data,
    })
}

/// 16-bit values seen as their bytes in memory: little-endian ones where the machine is.
struct LeMillimetres(Vec<u16>);

impl AsRef<[u8]> for LeMillimetres {
    fn as_ref(&self) -> &[u8] {
        bytemuck::cast_slice(&self.0)
    }
}

fn box_loop(t: f64, b: [f64; 4], c: Color) -> PointsAnnotation {
    // Pixel coordinates put the origin at the top-left corner of the top-left pixel: an
    // inclusive box (x0, y0, x1, y1) covers x0 .. x1 + 1.
    let [x0, y0, x1, y1] = b;
    PointsAnnotation {
        timestamp: Some(stamp(t)),
        r#type: points_annotation::Type::LineLoop as i32,
        points: vec![
            Point2 { x: x0, y: y0 },
            Point2 { x: x1 + 1.0, y: y0 },
            Point2 {
                x: x1 + 1.0,
                y: y1 + 1.0,
            },
            Point2 { x: x0, y: y1 + 1.0 },
        ],
        outline_color: Some(c),
        outline_colors: Vec::new(),
        fill_color: None,
        thickness: 2.0,
        metadata: Vec::new(),
    }
}

/// `/detections`: the detection's box (yellow) and centroid, and the ground truth's box
/// (green) when the shirt is visible; empty when there is neither.
pub fn annotations(seen: &CameraSeen) -> ImageAnnotations {
    let t = seen.t;
    let mut a = ImageAnnotations {
        timestamp: Some(stamp(t)),
        ..Default::default()
    };
    let yellow = Color {
        r: 1.0,
        g: 0.9,
        b: 0.0,
        a: 1.0,
    };
    if let Some(d) = &seen.detection {
        a.points.push(box_loop(t, d.bbox.map(|v| v as f64), yellow));
        a.circles.push(CircleAnnotation {
            timestamp: Some(stamp(t)),
            position: Some(Point2 { x: d.cx, y: d.cy }),
            diameter: 6.0,
            thickness: 2.0,
            fill_color: Some(yellow),
            outline_color: Some(yellow),
            metadata: Vec::new(),
        });
    }
    if let Some(truth) = seen.truth.filter(|t| t.visible) {
        let green = Color {
            r: 0.1,
            g: 1.0,
            b: 0.2,
            a: 0.8,
        };
        a.points.push(box_loop(t, truth.bbox, green));
    }
    a
}

/// `/truth`: the frame's ground-truth label as JSON.
pub fn truth_json(seen: &CameraSeen) -> Vec<u8> {
    serde_json::to_vec(&json!({"t": seen.t, "frame": seen.index, "truth": seen.truth}))
        .unwrap_or_default()
}

/// `/follower`: the controller's state, the reason of its last state change, its target
/// estimate (odometry frame) with D and θ from the robot's odometry pose, the dummy point and
/// the last seen position.
pub fn follower_json(tick: &Tick, reason: Option<&str>) -> Vec<u8> {
    let s = &tick.status;
    let rel = s
        .target
        .map(|(x, y)| tick.odom.inverse_transform_point(x, y));
    let state_index = s.state.map(|st| st as u8);
    let v = json!({
        "t": tick.t,
        "state": tick.state,
        "state_index": state_index,
        "reason": reason,
        "target": s.target.map(|(x, y)| [x, y]),
        "d": rel.map(|(x, y)| x.hypot(y)),
        "theta": rel.map(|(x, y)| y.atan2(x)),
        "dummy_point": s.dummy_point.map(|(x, y)| [x, y]),
        "last_seen": s.last_seen.map(|(x, y)| [x, y]),
        "cmd_v": tick.cmd.v,
        "cmd_w": tick.cmd.w,
    });
    serde_json::to_vec(&v).unwrap_or_default()
}

/// The reason a controller event gives, when it is a state change.
pub fn event_reason(e: &ControlEvent) -> Option<String> {
    match e {
        ControlEvent::State { cause, .. } => Some(cause.to_string()),
        ControlEvent::DummyPoint { .. } | ControlEvent::Track(_) => None,
    }
}

fn entity(t: f64, frame: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: frame.into(),
        id: id.into(),
        frame_locked: true,
        ..Default::default()
    }
}

/// `/people`: the target's body (a cylinder of the scene's radius and height, in the shirt's
/// colour) at `at`, marked as the target, and each bystander's (`person/<id>`, marked
/// `target: false`, its shirt colour and height from `looks`: (id, colour, height)); empty
/// in scenes without people.
pub fn people(
    scene: &SceneDef,
    t: f64,
    at: Option<(f64, f64)>,
    bystanders: &[crate::output::social::PersonSample],
    looks: &[(u32, Rgb, f64)],
) -> SceneUpdate {
    let mut u = SceneUpdate::default();
    for b in bystanders {
        let (c, height) = looks
            .iter()
            .find(|l| l.0 == b.id)
            .map_or(([0.5, 0.5, 0.5], 1.75), |l| (l.1, l.2));
        let mut e = entity(t, WORLD, &format!("person/{}", b.id));
        e.metadata.push(KeyValuePair {
            key: "target".into(),
            value: "false".into(),
        });
        e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(DVec3::new(b.x, b.y, height / 2.0), DQuat::IDENTITY)),
            size: Some(vec3(DVec3::new(2.0 * b.radius, 2.0 * b.radius, height))),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(color(c, 0.9)),
        });
        u.entities.push(e);
    }
    if let (Some(h), Some((x, y))) = (&scene.human, at) {
        let mut e = entity(t, WORLD, "person/0");
        e.metadata.push(KeyValuePair {
            key: "target".into(),
            value: "true".into(),
        });
        e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(DVec3::new(x, y, h.height / 2.0), DQuat::IDENTITY)),
            size: Some(vec3(DVec3::new(2.0 * h.radius, 2.0 * h.radius, h.height))),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(color(h.shirt_color, 0.9)),
        });
        e.texts.push(TextPrimitive {
            pose: Some(pose(DVec3::new(x, y, h.height + 0.25), DQuat::IDENTITY)),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Some(color([1.0, 1.0, 1.0], 1.0)),
            text: "target".into(),
        });
        u.entities.push(e);
    }
    u
}

fn cube(center: DVec3, yaw: f64, size: DVec3, c: Rgb) -> CubePrimitive {
    CubePrimitive {
        pose: Some(pose(center, DQuat::from_rotation_z(yaw))),
        size: Some(vec3(size)),
        color: Some(color(c, 1.0)),
    }
}

/// `/obstacles`: the floor (a slab whose top is z = 0) and every obstacle, as the world
/// builds them.
pub fn obstacles(scene: &SceneDef) -> SceneUpdate {
    let mut floor = entity(0.0, WORLD, "floor");
    let f = &scene.world.floor;
    floor.cubes.push(cube(
        DVec3::new(0.0, 0.0, -0.005),
        0.0,
        DVec3::new(f.size[0], f.size[1], 0.01),
        f.color,
    ));
    let mut u = SceneUpdate::default();
    u.entities.push(floor);
    for (i, o) in scene.obstacles.iter().enumerate() {
        let mut e = entity(0.0, WORLD, &format!("obstacle/{i}"));
        match o {
            ObstacleDef::Box(b) => e.cubes.push(cube(
                DVec3::new(b.center[0], b.center[1], b.size[2] / 2.0),
                b.yaw_deg.to_radians(),
                DVec3::from_array(b.size),
                b.color,
            )),
            ObstacleDef::Cylinder(c) => e.cylinders.push(CylinderPrimitive {
                pose: Some(pose(
                    DVec3::new(c.center[0], c.center[1], c.height / 2.0),
                    DQuat::IDENTITY,
                )),
                size: Some(vec3(DVec3::new(2.0 * c.radius, 2.0 * c.radius, c.height))),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(color(c.color, 1.0)),
            }),
            ObstacleDef::Wall(w) => {
                let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
                // As the world builds it: half a thickness past each end.
                e.cubes.push(cube(
                    DVec3::new(
                        (w.from[0] + w.to[0]) / 2.0,
                        (w.from[1] + w.to[1]) / 2.0,
                        w.height / 2.0,
                    ),
                    dy.atan2(dx),
                    DVec3::new(dx.hypot(dy) + w.thickness, w.thickness, w.height),
                    w.color,
                ))
            }
        }
        u.entities.push(e);
    }
    u
}

fn strip(points: &[(f64, f64)], z: f64, c: Color) -> LinePrimitive {
    LinePrimitive {
        pose: Some(pose(DVec3::ZERO, DQuat::IDENTITY)),
        r#type: line_primitive::Type::LineStrip as i32,
        thickness: 0.03,
        scale_invariant: false,
        points: points.iter().map(|&(x, y)| Point3 { x, y, z }).collect(),
        color: Some(c),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// `/sonar`: a 4 cm cube at each echo of the rear sonar ring (robot base frame, at the
/// ring's `height`), in one entity `sonar` that replaces the last.
pub fn sonar(t: f64, echoes: &[(f64, f64)], height: f64) -> SceneUpdate {
    let mut e = entity(t, BASE, "sonar");
    let orange = [1.0, 0.55, 0.0];
    e.cubes.extend(echoes.iter().map(|p| {
        cube(
            DVec3::new(p.0, p.1, height),
            0.0,
            DVec3::splat(0.04),
            orange,
        )
    }));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

/// `/paths`: the robot's (blue) and the person's (red) ground-truth paths so far.
pub fn paths(t: f64, robot: &[(f64, f64)], human: &[(f64, f64)]) -> SceneUpdate {
    let mut e = entity(t, WORLD, "paths");
    let blue = Color {
        r: 0.2,
        g: 0.4,
        b: 1.0,
        a: 1.0,
    };
    let red = Color {
        r: 1.0,
        g: 0.2,
        b: 0.2,
        a: 1.0,
    };
    e.lines.push(strip(robot, 0.01, blue));
    if !human.is_empty() {
        e.lines.push(strip(human, 0.01, red));
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_rotations() {
        assert_eq!(nanos(1.5), 1_500_000_000);
        assert_eq!(nanos(-1.0), 0);
        let s = stamp(2.25);
        assert_eq!((s.sec(), s.nsec()), (2, 250_000_000));
        // The optical frame's z axis is the body's x axis; its x is the body's -y.
        let q = optical_rotation();
        assert!((q * DVec3::Z - DVec3::X).length() < 1e-12);
        assert!((q * DVec3::X + DVec3::Y).length() < 1e-12);
        // ROS's camera_optical quaternion (x, y, z, w) = (-0.5, 0.5, -0.5, 0.5), up to sign.
        let v = [q.x, q.y, q.z, q.w];
        let sign = v[3].signum();
        for (a, b) in v.iter().zip([-0.5, 0.5, -0.5, 0.5]) {
            assert!((a * sign - b).abs() < 1e-12, "{v:?}");
        }
        // The inverse of a planar pose undoes it.
        let p = Pose2::new(1.0, -2.0, 0.7);
        let id = p.compose(&inverse(p));
        assert!(id.x.abs() < 1e-12 && id.y.abs() < 1e-12 && id.yaw.abs() < 1e-12);
    }

    #[test]
    fn every_topic_has_a_schema() {
        for t in Topic::ALL {
            let (name, encoding, data, msg) = t.schema();
            assert!(!name.is_empty() && !data.is_empty(), "{}", t.name());
            match msg {
                "json" => {
                    assert_eq!(encoding, "jsonschema");
                    let _: serde_json::Value =
                        serde_json::from_slice(&data).expect("the JSON schema is JSON");
                }
                _ => assert_eq!(encoding, "protobuf"),
            }
        }
        assert_eq!(Topic::Sonar.index(), Topic::ALL.len() - 1);
    }
}
