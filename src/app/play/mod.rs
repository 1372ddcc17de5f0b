//! `followbot play`: a window where the person is driven live by the keyboard or a gamepad while
//! the robot follows, with the same follower, sensors and rates as `run`.
//!
//! The window's view is drawn by its own overview camera on the same GPU (the robot camera
//! still sees only its own frames), composed with the robot camera inset and the panel on the
//! CPU, and shown on a wgpu surface. Simulated time is paced to the wall clock ([`pacing`]);
//! the simulation still runs whole physics steps. Built only with the `play` feature: nothing
//! of it is in the batch path.
//!
//! - [`input`]: keys and a stick to the person's velocity; [`gamepad`]: the pads (gilrs);
//! - [`pacing`]: steps per frame, speed, pause, single step;
//! - [`view`]: the window's cameras; [`compose`]: inset, markers, panel;
//! - [`present`]: the surface; [`feed`]: the sink the run feeds the window;
//! - [`record`]: scripts in, recordings out; [`reload`]: the scene file watched;
//! - [`app`]: the event loop.

pub mod app;
pub mod compose;
pub mod feed;
pub mod gamepad;
pub mod input;
pub mod pacing;
pub mod present;
pub mod record;
pub mod reload;
pub mod view;

use std::path::PathBuf;

use crate::geom::Pose2;
use crate::render::Backend;
use crate::scene::{HumanDef, MotionDef, SceneDef};
use crate::{Error, Result};
pub use view::ViewKind;

/// What `followbot play` was asked to do.
#[derive(Debug, Clone)]
pub struct PlayOptions {
    /// The scene file (`None`: the embedded default scene).
    pub scene: Option<PathBuf>,
    /// Write the session as a replayable scene here at exit.
    pub record: Option<PathBuf>,
    /// Stop after this many simulated seconds.
    pub exit_after: Option<f64>,
    /// Save the window's last frame here at exit (PNG).
    pub screenshot: Option<PathBuf>,
    /// Timed key presses to drive the person with.
    pub script: Option<PathBuf>,
    /// Also write the run folder (trajectory.csv, events.jsonl, metrics.json, ...) here.
    pub out: Option<PathBuf>,
    /// wgpu backend.
    pub backend: Backend,
    /// The camera shown first.
    pub camera: ViewKind,
    /// The window's size, px.
    pub size: (u32, u32),
    /// The simulation speed to start at (x0.25 .. x8).
    pub speed: f64,
}

impl Default for PlayOptions {
    fn default() -> Self {
        Self {
            scene: None,
            record: None,
            exit_after: None,
            screenshot: None,
            script: None,
            out: None,
            backend: Backend::Auto,
            camera: ViewKind::ChaseRobot,
            size: (1280, 720),
            speed: 1.0,
        }
    }
}

/// How a session went, for `main.rs` to print.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaySummary {
    /// Simulated time at the end, s.
    pub sim_seconds: f64,
    /// Physics steps run (since the last reset).
    pub steps: u64,
    /// Window frames drawn.
    pub frames: u64,
    /// Wall-clock time in the event loop, s.
    pub wall_seconds: f64,
    /// Median frames per second (from the median frame time; 0 without frames).
    pub median_fps: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
    /// The robot's final pose (ground truth).
    pub robot: Pose2,
    /// The person's final position, m.
    pub person: Option<(f64, f64)>,
    /// Contacts the robot began.
    pub collisions: u64,
    /// The GPU adapter.
    pub adapter: String,
    /// The window's size, px.
    pub size: (u32, u32),
}

/// Longest session without `--exit-after`: a day of simulated time.
pub const MAX_SESSION_SECONDS: f64 = 86_400.0;

/// The scene as played: the person (the scene's, or a default one) is driven live, and the
/// session lasts until `--exit-after` or a day.
pub fn play_scene(scene: &SceneDef, exit_after: Option<f64>) -> SceneDef {
    let mut s = scene.clone();
    let human = s.human.get_or_insert_with(|| HumanDef {
        start: crate::scene::PoseDef {
            x: scene.robot.start.x + 1.5 * scene.robot.start.yaw_deg.to_radians().cos(),
            y: scene.robot.start.y + 1.5 * scene.robot.start.yaw_deg.to_radians().sin(),
            yaw_deg: scene.robot.start.yaw_deg,
        },
        ..HumanDef::default()
    });
    human.motion = MotionDef::Driven;
    s.sim.duration = exit_after.unwrap_or(MAX_SESSION_SECONDS);
    s
}

/// The error for a machine with no display, with how to run under Xvfb.
pub fn no_display(detail: &str) -> Error {
    Error::Window(format!(
        "no display to open a window on ({detail}); set DISPLAY (X11) or WAYLAND_DISPLAY, \
         or run under a virtual X server: `xvfb-run -a followbot play` (Debian: apt-get install xvfb)"
    ))
}

/// Runs `followbot play`.
pub fn play(opts: &PlayOptions) -> Result<PlaySummary> {
    if let Some(t) = opts.exit_after
        && !(t.is_finite() && t > 0.0 && t <= MAX_SESSION_SECONDS)
    {
        return Err(Error::Arg {
            arg: "--exit-after",
            message: format!("must be > 0 and at most {MAX_SESSION_SECONDS} s, got {t}"),
        });
    }
    if !(0.25..=8.0).contains(&opts.speed) {
        return Err(Error::Arg {
            arg: "--speed",
            message: format!("must be in 0.25..8, got {}", opts.speed),
        });
    }
    let (w, h) = opts.size;
    if !(64..=4096).contains(&w) || !(64..=4096).contains(&h) {
        return Err(Error::Arg {
            arg: "--size",
            message: format!("each side must be in 64..4096 px, got {w}x{h}"),
        });
    }
    let has = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    if !has("DISPLAY") && !has("WAYLAND_DISPLAY") {
        return Err(no_display("neither DISPLAY nor WAYLAND_DISPLAY is set"));
    }
    let (scene, _) = crate::scene::load::load_or_default(opts.scene.as_deref())?;
    let script = match &opts.script {
        Some(p) => Some(record::Script::load(p)?),
        None => None,
    };
    app::run(opts, &scene, script)
}
