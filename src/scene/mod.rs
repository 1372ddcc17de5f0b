//! Scene definitions: the typed form of a `.ron` scene file.
//!
//! Every struct here is plain data with `Default` set to the Pioneer 3-DX, Hokuyo URG-04LX or
//! paper value, and `deny_unknown_fields` so that a misspelt field is an error, not a silent
//! default. Units are SI and given on each field. Frames follow ROS REP 103 (world x east,
//! y north, z up; yaw counter-clockwise positive).
//!
//! [`load`] parses and validates a file; [`validate`] holds the range checks.

pub mod avoidance;
pub mod bounds;
mod footprint;
mod invalid;
pub mod load;
mod locate;
mod mount;
pub mod p3dx;
mod path_check;
pub mod people;
pub mod read;
pub mod solid;
pub mod tracker;
pub mod validate;

pub use avoidance::{AvoidanceDef, PfDef, SafetyDef, VfhDef};
pub use load::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, load_bytes, load_file, load_str};
pub use people::{CrowdDef, Heed, PedestrianDef, Role};
pub use tracker::TrackerDef;

use serde::{Deserialize, Serialize};

/// Linear RGB colour, each channel in 0..1.
pub type Rgb = [f32; 3];

/// A whole scene: world, robot, person, sensors, controller and pass criteria.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDef {
    /// Scene name; names the default output folder `out/<name>`.
    pub name: String,
    /// Time stepping and the random seed.
    #[serde(default)]
    pub sim: SimDef,
    /// The floor and global settings.
    #[serde(default)]
    pub world: WorldDef,
    /// Static obstacles standing on the floor.
    #[serde(default)]
    pub obstacles: Vec<ObstacleDef>,
    /// The Pioneer 3-DX.
    #[serde(default)]
    pub robot: RobotDef,
    /// The person to follow; left out, the scene has no person (unless `people` lists one
    /// with `role: Target`, which loading moves here: `human` is the target's shorthand).
    #[serde(default)]
    pub human: Option<HumanDef>,
    /// More people: bystanders (and at most one `Target`, when `human` is left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub people: Vec<HumanDef>,
    /// Bystanders generated from a seed (see [`people::CrowdDef`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crowd: Option<people::CrowdDef>,
    /// How people walk (the social force model's parameters).
    #[serde(default, skip_serializing_if = "people::is_default_model")]
    pub pedestrians: people::PedestrianDef,
    /// What drives the wheels.
    #[serde(default)]
    pub controller: ControllerDef,
    /// The Hokuyo URG-04LX laser scanner.
    #[serde(default)]
    pub laser: LaserDef,
    /// The P3-DX's optional rear sonar ring (off by default, as in the paper).
    #[serde(default)]
    pub sonar: SonarDef,
    /// The robot's camera (the paper's vision sensor).
    #[serde(default)]
    pub camera: CameraDef,
    /// An overview camera for pictures of the whole scene.
    #[serde(default)]
    pub overview: OverviewDef,
    /// The red-target detector.
    #[serde(default)]
    pub vision: VisionDef,
    /// The paper's follower state machine.
    #[serde(default)]
    pub follower: FollowerDef,
    /// Pass criteria checked by `followbot suite`; left out, the scene is not a test.
    #[serde(default)]
    pub expect: Option<ExpectDef>,
}

/// Time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimDef {
    /// Physics step, s. Default 1/60.
    pub dt: f64,
    /// Simulated time of a run, s. Default 30.
    pub duration: f64,
    /// Seed for every random draw in the run (sensor noise, random walks). Default 0.
    pub seed: u64,
    /// Controller rate, Hz: the follower runs and `trajectory.csv` gets a row this often.
    /// Default 30.
    pub control_hz: f64,
}

impl Default for SimDef {
    fn default() -> Self {
        Self {
            dt: 1.0 / 60.0,
            duration: 30.0,
            seed: 0,
            control_hz: 30.0,
        }
    }
}

/// The world around the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct WorldDef {
    /// The floor, a flat box whose top is at z = 0, centred on the origin.
    pub floor: FloorDef,
}

/// The floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FloorDef {
    /// Extent along x and y, m. Default 20 x 20.
    pub size: [f64; 2],
    /// Colour. Default mid grey.
    pub color: Rgb,
}

impl Default for FloorDef {
    fn default() -> Self {
        Self {
            size: [20.0, 20.0],
            color: [0.6, 0.6, 0.6],
        }
    }
}

/// The default obstacle colour: the paper's green boxes and walls.
pub const OBSTACLE_GREEN: Rgb = [0.0, 0.8, 0.0];

/// A static obstacle standing on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ObstacleDef {
    /// An upright box.
    Box(BoxDef),
    /// An upright cylinder.
    Cylinder(CylinderDef),
    /// A straight wall segment.
    Wall(WallDef),
}

/// An upright box: `Box(center: (x, y), size: (sx, sy, sz), yaw_deg: 0.0, color: (r, g, b))`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDef {
    /// Centre of the footprint, m (x, y).
    pub center: [f64; 2],
    /// Extents along the box's own x, y and z, m. Default 0.6 x 0.6 x 1.0.
    #[serde(default = "default_box_size")]
    pub size: [f64; 3],
    /// Rotation about z, degrees counter-clockwise. Default 0.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Colour. Default green.
    #[serde(default = "default_obstacle_color")]
    pub color: Rgb,
}

/// An upright cylinder: `Cylinder(center: (x, y), radius: r, height: h, color: (r, g, b))`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderDef {
    /// Centre of the footprint, m (x, y).
    pub center: [f64; 2],
    /// Radius, m. Default 0.3.
    #[serde(default = "default_cylinder_radius")]
    pub radius: f64,
    /// Height, m. Default 1.0.
    #[serde(default = "default_one")]
    pub height: f64,
    /// Colour. Default green.
    #[serde(default = "default_obstacle_color")]
    pub color: Rgb,
}

/// A wall from one floor point to another: `Wall(from: (x, y), to: (x, y), height, thickness)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallDef {
    /// One end of the wall's centre line, m (x, y).
    pub from: [f64; 2],
    /// The other end, m (x, y).
    pub to: [f64; 2],
    /// Height, m. Default 2.0 (the paper's "high green walls").
    #[serde(default = "default_wall_height")]
    pub height: f64,
    /// Thickness, m. Default 0.1.
    #[serde(default = "default_wall_thickness")]
    pub thickness: f64,
    /// Colour. Default green.
    #[serde(default = "default_obstacle_color")]
    pub color: Rgb,
}

fn default_box_size() -> [f64; 3] {
    [0.6, 0.6, 1.0]
}
fn default_obstacle_color() -> Rgb {
    OBSTACLE_GREEN
}
fn default_cylinder_radius() -> f64 {
    0.3
}
fn default_one() -> f64 {
    1.0
}
fn default_wall_height() -> f64 {
    2.0
}
fn default_wall_thickness() -> f64 {
    0.1
}

/// A pose on the floor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PoseDef {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, degrees counter-clockwise from +x.
    pub yaw_deg: f64,
}

/// The Pioneer 3-DX: a differential-drive base with a rear caster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotDef {
    /// Where the robot starts.
    pub start: PoseDef,
    /// Drive wheel radius, m. Default 0.0975.
    pub wheel_radius: f64,
    /// Distance between the drive wheels' contact points, m. Default 0.33.
    pub track: f64,
    /// Chassis extents (length, width, height), m. Default 0.455 x 0.381 x 0.237.
    pub body_size: [f64; 3],
    /// Total mass, kg. Default 9.
    pub mass: f64,
    /// Wheel speed limit, rad/s. Default 12.3 (1.2 m/s at the rim).
    pub max_wheel_speed: f64,
    /// Velocity-motor gain of the wheel joints (rapier's motor damping factor). Default 500:
    /// rapier's wheel motors need a large factor to turn a loaded wheel.
    pub motor_gain: f64,
    /// Chassis colour. Default blue-grey: the real P3-DX is red, which would fool the
    /// red-shirt detector when another robot or the overview camera sees it.
    pub color: Rgb,
}

impl Default for RobotDef {
    fn default() -> Self {
        Self {
            start: PoseDef::default(),
            wheel_radius: 0.0975,
            track: 0.33,
            body_size: [0.455, 0.381, 0.237],
            mass: 9.0,
            max_wheel_speed: 12.3,
            motor_gain: 500.0,
            color: [0.2, 0.25, 0.35],
        }
    }
}

/// The person: a capsule wearing a red shirt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanDef {
    /// Where the person starts.
    pub start: PoseDef,
    /// Capsule radius, m. Default 0.25.
    pub radius: f64,
    /// Height, m. Default 1.75.
    pub height: f64,
    /// Shirt colour. Default red, the paper's target colour.
    pub shirt_color: Rgb,
    /// Trousers colour. Default dark blue.
    pub legs_color: Rgb,
    /// Head colour. Default skin tone.
    pub head_color: Rgb,
    /// Walking speed, m/s. Default 1.0 (the paper's person reaches 2.0).
    pub speed: f64,
    /// How the person moves. Default: stands still.
    pub motion: MotionDef,
    /// The person's id in logs, labels and metrics. Default: the target 1, bystanders the
    /// next free ids in list order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<u32>,
    /// `Target` (the person to follow) or `Bystander`. Default: `Target` for `human`,
    /// `Bystander` in `people`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub role: Option<people::Role>,
    /// People of the same group walk together (they keep near the group's centre).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group: Option<u32>,
    /// How much the person heeds the robot. Default `Regular`.
    #[serde(skip_serializing_if = "people::Heed::is_regular")]
    pub heed: people::Heed,
}

impl Default for HumanDef {
    fn default() -> Self {
        Self {
            start: PoseDef::default(),
            radius: 0.25,
            height: 1.75,
            shirt_color: [0.8, 0.03, 0.03],
            legs_color: [0.1, 0.12, 0.3],
            head_color: [0.85, 0.65, 0.5],
            speed: 1.0,
            motion: MotionDef::Stand,
            id: None,
            role: None,
            group: None,
            heed: people::Heed::Regular,
        }
    }
}

/// How the person moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum MotionDef {
    /// Stands at the start pose.
    #[default]
    Stand,
    /// Walks through the waypoints in order at `speed`, then stands.
    Path(Vec<WaypointDef>),
    /// Walks through the waypoints in order at `speed`, then again from the first, for ever.
    Cycle(Vec<WaypointDef>),
    /// Walks straight, turning at random and away from obstacles ahead (V-REP's Walking Bill).
    RandomWalk(RandomWalkDef),
    /// Walks at a velocity set from outside before each physics step (`followbot play`: the
    /// keyboard or a gamepad). With nobody driving (a batch run) the person stands.
    Driven,
    /// Replays a recorded session: `[(t, vx, vy), ...]`, times in s from the start, in
    /// non-decreasing order; from each sample's time on the person walks at its velocity
    /// (world frame, m/s) until the next. Before the first sample the person stands.
    /// `followbot play --record` writes it.
    Replay(Vec<(f64, f64, f64)>),
}

/// A waypoint of a path: `(x: 6.0, y: 3.0, pause: 2.0)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointDef {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Time to stand at the waypoint on arrival, s. Default 0.
    #[serde(default)]
    pub pause: f64,
}

/// A random walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomWalkDef {
    /// Mean time between random heading changes, s. Default 4.
    pub turn_every: f64,
    /// Largest random heading change, degrees. Default 90.
    pub max_turn_deg: f64,
    /// An obstacle closer than this ahead makes the person turn away, m. Default 1.0.
    pub avoid_distance: f64,
}

impl Default for RandomWalkDef {
    fn default() -> Self {
        Self {
            turn_every: 4.0,
            max_turn_deg: 90.0,
            avoid_distance: 1.0,
        }
    }
}

/// What drives the wheels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum ControllerDef {
    /// The paper's follower (section III), fed by the camera and the laser.
    #[default]
    Follower,
    /// Timed (v, w) commands played in order, then stop: for calibration and tests.
    Script(Vec<ScriptStepDef>),
    /// A controller registered by name in `control::registry` (for example `"face_target"`,
    /// which stands and turns toward the detection).
    Named(String),
}

/// One timed command of a script: `(duration: 4.0, v: 0.5, w: 0.0)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptStepDef {
    /// How long the command holds, s.
    pub duration: f64,
    /// Forward speed, m/s.
    #[serde(default)]
    pub v: f64,
    /// Turn rate, rad/s, counter-clockwise positive.
    #[serde(default)]
    pub w: f64,
}

/// Where a sensor sits on the robot, in the robot's base frame (x forward, y left, z up from
/// the floor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MountDef {
    /// Forward offset, m.
    pub x: f64,
    /// Left offset, m.
    pub y: f64,
    /// Height above the floor, m.
    pub z: f64,
    /// Heading relative to the robot, degrees counter-clockwise.
    pub yaw_deg: f64,
    /// Tilt, degrees, positive looking up.
    pub pitch_deg: f64,
}

impl Default for MountDef {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
        }
    }
}

/// The P3-DX's optional rear sonar ring: eight beams from the back of the chassis, pointing
/// 90, 130, 150 and 170 degrees to each side, each read as the nearest echo within its cone.
/// The laser sees 240 degrees; the ring covers the 120 behind it, where a robot backing off or
/// turning in place would otherwise meet whoever walked in since it last saw the place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SonarDef {
    /// Whether the robot carries the rear ring (its echoes go to the safety layer). Default
    /// false.
    pub rear: bool,
    /// Farthest echo, m. Default 3.0 (the hardware reaches about 5 m; nothing past a few
    /// metres matters to a robot backing off at under 1 m/s).
    pub range_max: f64,
    /// Half the opening of a beam's cone, degrees: each beam is read by three rays, at its
    /// axis and this far to either side. Default 10.
    pub half_cone_deg: f64,
    /// Height of the beams above the floor, m. Default 0.2 (the ring sits on the chassis'
    /// sides, at a person's shins).
    pub height: f64,
}

impl Default for SonarDef {
    fn default() -> Self {
        Self {
            rear: false,
            range_max: 3.0,
            half_cone_deg: 10.0,
            height: 0.2,
        }
    }
}

/// The Hokuyo URG-04LX laser scanner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LaserDef {
    /// Mount on the robot. Default on the top plate, 0.17 m ahead of the centre, 0.3 m up.
    pub mount: MountDef,
    /// Field of view, degrees, centred ahead. Default 239.77 (682 steps of 360/1024 deg: the
    /// datasheet's "240 deg").
    pub fov_deg: f64,
    /// Number of rays. Default 683.
    pub steps: u32,
    /// Nearest measurable range, m. Default 0.02.
    pub range_min: f64,
    /// Farthest range, m. Default 5.0 (the paper's setting; the hardware reaches 5.6).
    pub range_max: f64,
    /// Scans per second, Hz. Default 10 (100 ms a scan).
    pub rate_hz: f64,
    /// Standard deviation of Gaussian range noise, m. Default 0.
    pub noise_std: f64,
    /// Probability that a ray returns nothing, 0..1. Default 0.
    pub dropout: f64,
}

impl Default for LaserDef {
    fn default() -> Self {
        Self {
            mount: MountDef {
                x: 0.17,
                z: 0.3,
                ..MountDef::default()
            },
            fov_deg: 682.0 * 360.0 / 1024.0,
            steps: 683,
            range_min: 0.02,
            range_max: 5.0,
            rate_hz: 10.0,
            noise_std: 0.0,
            dropout: 0.0,
        }
    }
}

/// The robot's camera: an RGB-D pinhole camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraDef {
    /// Mount on the robot. Default 0.2 m ahead of the centre, 0.5 m up, level.
    pub mount: MountDef,
    /// Image width, px. Default 320.
    pub width: u32,
    /// Image height, px. Default 240.
    pub height: u32,
    /// Horizontal field of view, degrees. Default 130 (the paper's vision sensor).
    pub hfov_deg: f64,
    /// Near clipping plane, m. Default 0.05.
    pub near: f64,
    /// Far clipping plane, m. Default 30.
    pub far: f64,
    /// Frames per second, Hz. Default 15.
    pub rate_hz: f64,
}

impl Default for CameraDef {
    fn default() -> Self {
        Self {
            mount: MountDef {
                x: 0.2,
                z: 0.5,
                ..MountDef::default()
            },
            width: 320,
            height: 240,
            hfov_deg: 130.0,
            near: 0.05,
            far: 30.0,
            rate_hz: 15.0,
        }
    }
}

/// An overview camera that watches the whole scene (for pictures; the controller never sees it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OverviewDef {
    /// Where the camera is. Default `Top`: looking straight down on the whole floor.
    pub mode: OverviewMode,
    /// Image width, px. Default 640.
    pub width: u32,
    /// Image height, px. Default 480.
    pub height: u32,
    /// Horizontal field of view, degrees. Default 60.
    pub hfov_deg: f64,
    /// Draw the person's path (red) and the robot's (pink), as the paper's Fig. 11. Default true.
    pub draw_paths: bool,
}

impl Default for OverviewDef {
    fn default() -> Self {
        Self {
            mode: OverviewMode::Top,
            width: 640,
            height: 480,
            hfov_deg: 60.0,
            draw_paths: true,
        }
    }
}

/// Where the overview camera stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum OverviewMode {
    /// Straight down over the floor's centre, high enough to see all of it.
    #[default]
    Top,
    /// A fixed eye looking at a fixed point: `Fixed(eye: (x, y, z), target: (x, y, z))`.
    Fixed(FixedViewDef),
    /// Behind and above the robot, following it: `Chase(distance: 3.0, height: 2.0)`.
    Chase(ChaseViewDef),
}

/// A fixed overview pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedViewDef {
    /// Eye position, m.
    pub eye: [f64; 3],
    /// Point looked at, m.
    pub target: [f64; 3],
}

/// A chase overview.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChaseViewDef {
    /// Distance behind the robot, m. Default 3.
    pub distance: f64,
    /// Height above the floor, m. Default 2.
    pub height: f64,
}

impl Default for ChaseViewDef {
    fn default() -> Self {
        Self {
            distance: 3.0,
            height: 2.0,
        }
    }
}

/// The red-target detector: a per-pixel colour rule, then connected blobs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VisionDef {
    /// A pixel is red when its red channel is at least this (0..255). Default 100, the paper's
    /// RGB (100, 0, 0).
    pub r_min: u8,
    /// ... and its green channel at most this. Default 60.
    pub g_max: u8,
    /// ... and its blue channel at most this. Default 60.
    pub b_max: u8,
    /// Blobs smaller than this many pixels are ignored. Default 12.
    pub min_blob_pixels: u32,
    /// Where the controller's detections come from. Default `Camera`.
    pub source: VisionSource,
    /// The target tracker among several red blobs (issue 16). Default: on, with the values
    /// documented on [`TrackerDef`].
    pub tracker: TrackerDef,
}

impl Default for VisionDef {
    fn default() -> Self {
        Self {
            r_min: 100,
            g_max: 60,
            b_max: 60,
            min_blob_pixels: 12,
            source: VisionSource::Camera,
            tracker: TrackerDef::default(),
        }
    }
}

/// Where the follower's target detections come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum VisionSource {
    /// Rendered camera frames, thresholded for red: the real path.
    #[default]
    Camera,
    /// Ground truth, on frames where the shirt is visible: for comparison and fast runs.
    Oracle,
}

/// The paper's follower (section III).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FollowerDef {
    /// Distance kept to the person, m. Default 1.0 (the paper's).
    pub follow_distance: f64,
    /// Laser returns nearer than this are obstacles, m. Default 0.5 (the paper's); must stay
    /// under `follow_distance`, or the person is taken for an obstacle.
    pub obstacle_range: f64,
    /// Half-width of the sector ahead watched for obstacles, degrees. Default 45. Since
    /// issue 17 the trigger is the swept path ahead (`obstacle_range` past the front, the
    /// robot's width): this field is validated but no longer read.
    pub obstacle_sector_deg: f64,
    /// Heading error under which the robot drives forward, degrees. Default 10.
    pub heading_tolerance_deg: f64,
    /// Forward speed per metre beyond the follow distance, 1/s. Default 1.0.
    pub speed_gain: f64,
    /// Turn rate per radian of heading error, 1/s. Default 2.5.
    pub turn_gain: f64,
    /// Top forward speed, m/s. Default 1.2 (the P3-DX's).
    pub max_speed: f64,
    /// Top turn rate, rad/s. Default 2.0.
    pub max_turn_rate: f64,
    /// Speed toward a dummy point or a last-seen position ("fast speed"), m/s. Default 0.6.
    pub fast_speed: f64,
    /// Clearance added to half the robot's width when placing a dummy point, m. Default 0.25.
    pub dummy_margin: f64,
    /// A point counts as reached within this distance, m. Default 0.2.
    pub arrive_radius: f64,
    /// The target counts as lost after this long unseen, s. Default 0.5.
    pub lost_after: f64,
    /// Turn rate while searching, rad/s. Default 0.8.
    pub search_turn_rate: f64,
    /// Laser returns within this distance of the tracked person's estimated position are the
    /// person's own and never obstacles, m. Default 0.5: a 0.25 m body radius, plus room for
    /// where on the body the camera's estimate lands and for the walk between frames.
    pub person_radius: f64,
    /// Hard stop: no forward motion while a return ahead, within half the robot's width of
    /// its centre line, is nearer the laser than this, m. Default 0.25; must stay under
    /// `obstacle_range`, or the robot stops before it plans a way round.
    pub stop_distance: f64,
    /// Consecutive laser returns closer together than this belong to one obstacle, m.
    /// Default 0.15.
    pub cluster_gap: f64,
    /// Longest time spent avoiding one obstacle (re-plans included) before giving up and
    /// looking for the target again, s. Default 10.
    pub avoid_timeout: f64,
    /// Longest time a dummy point is kept while something that moves lies on the way there,
    /// s. Default 2.0. Among walkers the way to a point is crossed again and again: a plan
    /// replaced at each crossing means turning in place to face each new point, and the robot
    /// creeps on alternating sides while the person walks on. Kept, the robot stands facing
    /// the point while the walker crosses, and goes on once the way is free (or plans round
    /// whatever is still on it when the time is up). What has not moved over the last two
    /// scans (a wall, someone standing) is planned round at once, as before. 0: re-plan the
    /// moment the way is blocked (the behaviour before 2026-12-22).
    pub replan_hold: f64,
    /// Largest change of forward speed, m/s²: commands ramp at this rate, as the P3-DX's
    /// firmware ramps them (its TransAccel / TransDecel). Default 1.0. A step from standing
    /// to full speed, or from full speed to a stop, makes the simulated wheels slip, which
    /// throws the wheel odometry (and every target estimate kept in its frame) off.
    /// The hard stop is not ramped.
    pub max_accel: f64,
    /// Largest change of turn rate, rad/s². Default 8.
    pub max_turn_accel: f64,
    /// How obstacles in the way are gone round (issue 17): `DummyPoint` (default, the
    /// paper's), `Vfh(...)` or `PotentialField(...)`.
    pub avoidance: AvoidanceDef,
    /// The safety layer under every strategy (issue 17): stopping distance, swept footprint,
    /// slowing near obstacles, backing off from a person closing in.
    pub safety: SafetyDef,
}

impl Default for FollowerDef {
    fn default() -> Self {
        Self {
            follow_distance: 1.0,
            obstacle_range: 0.5,
            obstacle_sector_deg: 45.0,
            heading_tolerance_deg: 10.0,
            speed_gain: 1.0,
            turn_gain: 2.5,
            max_speed: 1.2,
            max_turn_rate: 2.0,
            fast_speed: 0.6,
            dummy_margin: 0.25,
            arrive_radius: 0.2,
            lost_after: 0.5,
            search_turn_rate: 0.8,
            person_radius: 0.5,
            stop_distance: 0.25,
            cluster_gap: 0.15,
            avoid_timeout: 10.0,
            replan_hold: 2.0,
            max_accel: 1.0,
            max_turn_accel: 8.0,
            avoidance: AvoidanceDef::DummyPoint,
            safety: SafetyDef::default(),
        }
    }
}

/// Pass criteria of a scenario; every criterion left out is not checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ExpectDef {
    /// Most robot contacts allowed (obstacles and person together).
    pub max_collisions: Option<u32>,
    /// Smallest allowed ground-truth gap between the robot's chassis and any obstacle, m.
    pub min_clearance: Option<f64>,
    /// Allowed range of the final robot-person distance, m (min, max).
    pub final_distance: Option<[f64; 2]>,
    /// Follower states the run must enter (`Search`, `Follow`, `Avoid`, `Reacquire`).
    pub must_enter: Vec<String>,
    /// Longest allowed loss, s: from the follower's first entry into `Reacquire` or `Search`
    /// after it has followed, to its next `Follow` (a loss still open at the end counts for
    /// its length so far).
    pub max_lost_seconds: Option<f64>,
    /// Longest allowed time from losing the target to seeing it again, s.
    pub reacquire_within: Option<f64>,
    /// Most identity switches allowed: changes of the person the robot's detection lies on
    /// (ground truth; `social.identity_switches`).
    pub max_identity_switches: Option<u32>,
    /// Longest allowed time with the detection on someone other than the target, s
    /// (`social.wrong_person_seconds`).
    pub max_wrong_person_seconds: Option<f64>,
}

impl SceneDef {
    /// Number of physics steps in the run.
    pub fn total_steps(&self) -> u64 {
        (self.sim.duration / self.sim.dt).round() as u64
    }

    /// Physics steps between two events at `rate_hz` (validated to be a whole number).
    pub fn steps_per(&self, rate_hz: f64) -> u64 {
        ((1.0 / (rate_hz * self.sim.dt)).round() as u64).max(1)
    }
}
