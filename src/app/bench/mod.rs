//! `followbot bench`: the standard workload (`scenes/bench_standard.ron`) timed end to end, and
//! the variants that the performance targets of issue 8 compare against it.
//!
//! Each variant runs in its own child process (the current executable re-invoked with the
//! hidden `--variant NAME` flag), because the peak resident memory the kernel reports
//! (`VmHWM` in `/proc/self/status`) is process-wide and never goes down: measured in one
//! process, every variant would report the largest peak so far. The child runs the workload
//! with no output folder (or, for `frames`, a temporary one that is removed afterwards) and
//! answers with one JSON line, a [`VariantReport`].
//!
//! Wall time counts the stepping and the close (frames still in flight, the PNG writer's queue
//! drained), not the set-up (scene build, GPU adapter and pipelines), which is reported apart.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

mod boxes;
mod judge;
// issue 18: `followbot bench --sweep`, the sweep's throughput.
pub mod sweep;

pub use boxes::{OBSTACLE_CLEARANCE, PATH_CLEARANCE, add_free_boxes};
#[cfg(test)]
use boxes::{obstacle_center, segment_distance};
pub use judge::{figures, judge, median_rows};

use crate::output::mcap::McapOptions;
use crate::render::Backend;
use crate::scene::{MotionDef, SceneDef, VisionSource};
use crate::sim::stages::StageReport;
use crate::sim::{FrameStreams, RunOptions, Sim};
use crate::{Error, Result};

/// The standard workload, built into the binary so that `followbot bench` runs anywhere.
pub const STANDARD_SCENE: &str = include_str!("../../../scenes/bench_standard.ron");
/// The name the standard workload's errors carry.
pub const STANDARD_SCENE_PATH: &str = "scenes/bench_standard.ron";

/// Targets of issue 8.
pub mod targets {
    /// Real-time factor of the standard workload, at least.
    pub const RTF_STANDARD: f64 = 40.0;
    /// Real-time factor with every camera frame written as a PNG, at least.
    pub const RTF_FRAMES: f64 = 20.0;
    /// Real-time factor with the oracle instead of the camera, at least.
    pub const RTF_ORACLE: f64 = 300.0;
    /// Peak resident memory of the standard workload, MB (10^6 bytes), at most.
    pub const PEAK_MB: f64 = 300.0;
    /// Peak memory of a 10x longer run over that of the standard one, at most.
    pub const LONG_MEMORY_RATIO: f64 = 1.10;
    /// Wall time with twice the obstacles over the standard's, at most.
    pub const OBSTACLES_RATIO: f64 = 1.15;
    /// Render-stage median at 640x480 over that at 320x240, at most.
    pub const RENDER_RATIO: f64 = 2.5;
    /// Wall time recording everything as MCAP over the standard's, at most (issue 19).
    pub const MCAP_RATIO: f64 = 1.25;
    /// Most wall time of the run with 50 people over the standard run's (one person).
    pub const PEOPLE_50_RATIO: f64 = 1.3;
    /// Most wall time of the run with 200 people over the standard run's.
    pub const PEOPLE_200_RATIO: f64 = 2.0;
}

/// One configuration of the workload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The scene as it is: camera, detector, follower, no output.
    Standard,
    /// Every camera frame written as a PNG (to a temporary folder, with the run's logs).
    Frames,
    /// `--vision oracle`: ground truth instead of the camera; nothing rendered.
    Oracle,
    /// Twice the obstacles: the scene's, plus as many generated boxes in free space.
    Obstacles2x,
    /// The camera at 640x480 instead of the scene's resolution.
    Camera640,
    /// Ten times the duration (600 s for the standard scene), the person's path walked ten
    /// times over, for memory growth.
    Long,
    /// Everything recorded as MCAP, every camera frame's image included (to a temporary
    /// folder, without the run's logs).
    Mcap,
    /// Ten people: the target and a crowd of 9 bystanders (issue 16), camera on.
    People10,
    /// Fifty people: the target and 49 bystanders.
    People50,
    /// Two hundred people: the target and 199 bystanders.
    People200,
    /// `people_50` with the oracle: the simulation's own cost of a crowd, nothing rendered
    /// (reported beside the targets, not judged).
    People50Oracle,
    /// `people_200` with the oracle.
    People200Oracle,
    /// `people_200` on a floor wide enough (its crowd's sides twice the standard crowd's)
    /// that the 199 bystanders stand about as densely as `people_50`'s 49: the crowd's size
    /// apart from its density (reported beside the targets, not judged).
    People200Wide,
    /// `people_200_wide` with the oracle: what a bystander costs at a fixed density.
    People200WideOracle,
}

impl Variant {
    /// Every variant, in the order the bench runs them.
    pub const ALL: [Variant; 14] = [
        Variant::Standard,
        Variant::Frames,
        Variant::Oracle,
        Variant::Obstacles2x,
        Variant::Camera640,
        Variant::Long,
        Variant::Mcap,
        Variant::People10,
        Variant::People50,
        Variant::People200,
        Variant::People50Oracle,
        Variant::People200Oracle,
        Variant::People200Wide,
        Variant::People200WideOracle,
    ];

    /// The variant's name, as `--variant` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Standard => "standard",
            Variant::Frames => "frames",
            Variant::Oracle => "oracle",
            Variant::Obstacles2x => "obstacles_2x",
            Variant::Camera640 => "camera_640",
            Variant::Long => "long",
            Variant::Mcap => "mcap",
            Variant::People10 => "people_10",
            Variant::People50 => "people_50",
            Variant::People200 => "people_200",
            Variant::People50Oracle => "people_50_oracle",
            Variant::People200Oracle => "people_200_oracle",
            Variant::People200Wide => "people_200_wide",
            Variant::People200WideOracle => "people_200_wide_oracle",
        }
    }

    /// The people in the variant's crowd variants (the target included); `None` for the
    /// others, which keep the scene's people.
    pub fn people(self) -> Option<u32> {
        match self {
            Variant::People10 => Some(10),
            Variant::People50 | Variant::People50Oracle => Some(50),
            Variant::People200
            | Variant::People200Oracle
            | Variant::People200Wide
            | Variant::People200WideOracle => Some(200),
            _ => None,
        }
    }

    /// The variant named `s`.
    pub fn parse(s: &str) -> Result<Variant> {
        Variant::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| Error::Arg {
                arg: "--variant",
                message: format!(
                    "expected one of {}, got `{s}`",
                    Variant::ALL.map(Variant::name).join(", ")
                ),
            })
    }
}

/// What `followbot bench` was asked for.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Scene file; `None` is the built-in standard workload.
    pub scene: Option<PathBuf>,
    /// Replaces the scene's `sim.duration`, s (the long variant runs ten times this).
    pub duration: Option<f64>,
    /// Only the standard variant.
    pub quick: bool,
    /// Rounds of every variant (at least 1): each variant's run with the median wall time is
    /// reported and ratios are the median of the rounds' ratios, so that one busy moment of a
    /// shared machine does not decide a target.
    pub repeat: usize,
    /// The wgpu backend.
    pub backend: Backend,
    /// The program re-invoked for each variant: `std::env::current_exe()` of `followbot`.
    pub exe: PathBuf,
}

/// One variant's figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VariantReport {
    /// The variant.
    pub variant: Variant,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Wall time of the stepping and the close, s.
    pub wall_seconds: f64,
    /// Wall time of the set-up (world, GPU, pipelines), s.
    pub setup_seconds: f64,
    /// CPU time of the whole process (every thread: the renderer's too) over the stepping
    /// and the close, s, at the kernel's 10 ms tick; less sensitive than wall time to other
    /// work on the machine. `None` where `/proc/self/stat` cannot be read.
    pub cpu_seconds: Option<f64>,
    /// CPU time of the one thread that steps the run (the simulation, the camera's submits
    /// and read-backs, the detection, the sinks) over the stepping and the close, s: the
    /// renderer's own threads are not in it. Near `wall_seconds`, that thread is the run's
    /// critical path; well under it, the thread waits on the renderer. `None` where the
    /// thread's clock cannot be read.
    #[serde(default)]
    pub main_cpu_seconds: Option<f64>,
    /// Simulated over wall time.
    pub real_time_factor: f64,
    /// Peak resident memory of the variant's process (`VmHWM`), MB (10^6 bytes); `None` where
    /// `/proc/self/status` cannot be read.
    pub peak_mb: Option<f64>,
    /// The adapter, `name (backend)`; `None` when nothing was rendered.
    pub adapter: Option<String>,
    /// Obstacles in the scene.
    pub obstacles: usize,
    /// Camera resolution, px.
    pub camera: [u32; 2],
    /// Camera PNG frames written.
    pub frames_written: u64,
    /// Per-stage figures from the run's [`crate::sim::stages::StageTimes`].
    pub stages: Vec<StageFigures>,
}

/// One stage's figures, as a variant's child process sends them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageFigures {
    /// The stage's name: `physics`, `laser`, `render`, ...
    pub stage: String,
    /// Times it ran.
    pub calls: u64,
    /// Median time per call, µs (within 0.9 %).
    pub median_us: Option<f64>,
    /// Mean time per call, µs.
    pub mean_us: Option<f64>,
    /// Total time, s.
    pub total_s: f64,
}

impl From<&StageReport> for StageFigures {
    fn from(r: &StageReport) -> Self {
        StageFigures {
            stage: r.stage.to_string(),
            calls: r.calls,
            median_us: r.median_us,
            mean_us: r.mean_us,
            total_s: r.total_s,
        }
    }
}

impl VariantReport {
    /// The median of `stage`, µs.
    pub fn median_us(&self, stage: &str) -> Option<f64> {
        self.stages
            .iter()
            .find(|s| s.stage == stage)
            .and_then(|s| s.median_us)
    }
}

/// One target and how the run did against it.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is measured.
    pub what: String,
    /// The figure.
    pub value: f64,
    /// The target, as text: `>= 40`.
    pub target: String,
    /// True when the figure meets the target.
    pub pass: bool,
}

/// The machine the bench ran on.
#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    /// CPU model from `/proc/cpuinfo`.
    pub cpu: Option<String>,
    /// Cores this process may use.
    pub cores: usize,
    /// The rendering adapter of the standard variant.
    pub adapter: Option<String>,
}

/// Everything `followbot bench` reports.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// The scene's name.
    pub scene: String,
    /// The machine.
    pub machine: Machine,
    /// Rounds of every variant; each row is the variant's run with the median wall time.
    pub repeat: usize,
    /// Each variant's figures, in the order run.
    pub variants: Vec<VariantReport>,
    /// The targets, pass or miss.
    pub checks: Vec<Check>,
    /// Figures reported beside the targets and not judged: what a crowd costs without the
    /// frames, and per bystander and step.
    pub figures: Vec<Figure>,
}

/// A figure the bench reports without a target.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// What is measured.
    pub what: String,
    /// The figure.
    pub value: f64,
    /// Its unit: `x` for a ratio, `us` for microseconds.
    pub unit: &'static str,
}

/// Loads the bench scene: the file, or the built-in standard workload.
pub fn load_scene(path: Option<&Path>) -> Result<SceneDef> {
    match path {
        Some(p) => crate::scene::load_file(p),
        None => crate::scene::load_str(STANDARD_SCENE, Path::new(STANDARD_SCENE_PATH)),
    }
}

/// Runs every variant (only the standard one with `quick`), each in a child process, `repeat`
/// rounds of every variant once, and judges the targets: absolute figures on each variant's
/// median run, ratios between variants as the median of the rounds' ratios.
pub fn run(opts: &BenchOptions) -> Result<BenchReport> {
    let scene = load_scene(opts.scene.as_deref())?;
    let variants: &[Variant] = if opts.quick {
        &[Variant::Standard]
    } else {
        &Variant::ALL
    };
    let repeat = opts.repeat.max(1);
    // Round by round, every variant once a round: a machine that slows down or speeds up
    // part-way (a shared host) shifts every variant alike, not the ones run last, so the
    // ratios between variants stay fair.
    let mut rounds = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let round = variants
            .iter()
            .map(|&v| run_child(opts, v))
            .collect::<Result<Vec<_>>>()?;
        rounds.push(round);
    }
    let checks = judge(&rounds);
    let figures = figures(&rounds);
    let reports = median_rows(&rounds);
    Ok(BenchReport {
        scene: scene.name,
        machine: Machine {
            cpu: cpu_model(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            adapter: reports.first().and_then(|r| r.adapter.clone()),
        },
        repeat,
        variants: reports,
        checks,
        figures,
    })
}

/// Re-invokes `opts.exe bench [SCENE] --variant NAME ...` and reads its one-line JSON answer.
fn run_child(opts: &BenchOptions, v: Variant) -> Result<VariantReport> {
    let mut cmd = Command::new(&opts.exe);
    cmd.arg("bench");
    if let Some(s) = &opts.scene {
        cmd.arg(s);
    }
    cmd.args([
        "--variant",
        v.name(),
        "--backend",
        &opts.backend.to_string(),
    ]);
    if let Some(d) = opts.duration {
        cmd.args(["--duration", &d.to_string()]);
    }
    let child_error = |message: String| {
        Error::io(
            "running the bench variant with",
            &opts.exe,
            std::io::Error::other(message),
        )
    };
    let out = cmd
        .output()
        .map_err(|e| child_error(format!("{}: {e}", v.name())))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(child_error(format!(
            "{} exited with {}: {}",
            v.name(),
            out.status,
            err.trim()
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or("");
    serde_json::from_str(line)
        .map_err(|e| child_error(format!("{}: unreadable answer `{line}`: {e}", v.name())))
}

/// The scene of variant `v`, and the run options for it.
pub fn variant_setup(
    mut scene: SceneDef,
    v: Variant,
    duration: Option<f64>,
    frames_dir: Option<PathBuf>,
) -> (SceneDef, RunOptions) {
    if let Some(d) = duration {
        scene.sim.duration = d;
    }
    let mut opts = RunOptions {
        plot: false,
        ..RunOptions::default()
    };
    match v {
        Variant::Standard => {}
        Variant::Frames => {
            opts.out = frames_dir;
            opts.frames = FrameStreams {
                camera: true,
                overview: false,
            };
        }
        Variant::Oracle => scene.vision.source = VisionSource::Oracle,
        Variant::Mcap => {
            opts.mcap = frames_dir.map(|d| McapOptions {
                path: d.join("run.mcap"),
                image_every: 1,
            });
        }
        Variant::Obstacles2x => {
            let n = scene.obstacles.len();
            add_free_boxes(&mut scene, n.max(1));
        }
        Variant::People10
        | Variant::People50
        | Variant::People200
        | Variant::People50Oracle
        | Variant::People200Oracle
        | Variant::People200Wide
        | Variant::People200WideOracle => {
            let n = v.people().unwrap_or(1);
            // The crowd keeps this far in from the floor's edges, m.
            const INSET: f64 = 1.0;
            if matches!(v, Variant::People200Wide | Variant::People200WideOracle) {
                // The crowd's area four times the standard one's (each side twice as long),
                // for four times the bystanders of about the same density.
                let wide = |s: f64| 2.0 * (s - 2.0 * INSET) + 2.0 * INSET;
                scene.world.floor.size = scene.world.floor.size.map(wide);
            }
            // The target and n - 1 bystanders (none in red) over the floor, INSET in from
            // its edges, walking cycles of random goals.
            let [sx, sy] = scene.world.floor.size;
            let (hx, hy) = (sx / 2.0 - INSET, sy / 2.0 - INSET);
            scene.crowd = Some(crate::scene::CrowdDef {
                count: n - 1,
                area: ((-hx, -hy), (hx, hy)),
                seed: Some(16),
                ..Default::default()
            });
            if matches!(
                v,
                Variant::People50Oracle | Variant::People200Oracle | Variant::People200WideOracle
            ) {
                scene.vision.source = VisionSource::Oracle;
            }
        }
        Variant::Camera640 => {
            scene.camera.width = 640;
            scene.camera.height = 480;
        }
        Variant::Long => {
            scene.sim.duration *= 10.0;
            // Walk the path ten times over, so that the person (and the robot) keep moving
            // for the whole run: the paths kept for the plot grow with distance walked.
            if let Some(h) = scene.human.as_mut()
                && let MotionDef::Path(wps) = &mut h.motion
            {
                let once = wps.clone();
                for _ in 1..10 {
                    wps.extend_from_slice(&once);
                }
            }
        }
    }
    (scene, opts)
}

/// Runs variant `v` in this process (the child's side of [`run`]).
pub fn run_variant(
    scene_path: Option<&Path>,
    v: Variant,
    duration: Option<f64>,
    backend: Backend,
    stop: &AtomicBool,
) -> Result<VariantReport> {
    let scene = load_scene(scene_path)?;
    clean_dead_bench_dirs();
    let dir = matches!(v, Variant::Frames | Variant::Mcap)
        .then(|| std::env::temp_dir().join(format!("followbot-bench-{}", std::process::id())));
    let result = run_variant_in(scene, v, duration, backend, dir.clone(), stop);
    if let Some(d) = &dir {
        // Frames are the bench's by-product only; a failure to remove them is not the run's.
        let _ = std::fs::remove_dir_all(d);
    }
    result
}

/// Removes `followbot-bench-<pid>` folders in the temp folder whose process is gone (a
/// bench killed with SIGKILL leaves its frames there; issue 14).
fn clean_dead_bench_dirs() {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix("followbot-bench-"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if !crate::output::rundir::pid_alive(pid) && e.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

fn run_variant_in(
    scene: SceneDef,
    v: Variant,
    duration: Option<f64>,
    backend: Backend,
    dir: Option<PathBuf>,
    stop: &AtomicBool,
) -> Result<VariantReport> {
    let (scene, opts) = variant_setup(scene, v, duration, dir.clone());
    crate::scene::validate::validate(&scene).map_err(|e| e.locate("", Path::new(v.name())))?;
    let obstacles = scene.obstacles.len();
    let camera = [scene.camera.width, scene.camera.height];
    let t0 = Instant::now();
    let gpu = opts.open_gpu(&scene, backend)?;
    let mut sim = Sim::new(&scene, gpu.as_ref(), &opts)?;
    let setup_seconds = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let cpu0 = cpu_time();
    let main0 = thread_cpu_time();
    let result = sim.run_steps(stop, |_, _| {});
    let metrics = sim.close(result)?;
    let wall_seconds = t0.elapsed().as_secs_f64();
    let main_cpu_seconds = main0.zip(thread_cpu_time()).map(|(a, b)| b - a);
    let frames_written = dir.as_deref().map_or(0, count_camera_frames);
    let cpu_seconds = cpu0.zip(cpu_time()).map(|(a, b)| b - a);
    Ok(VariantReport {
        variant: v,
        sim_seconds: metrics.sim_seconds,
        wall_seconds,
        setup_seconds,
        cpu_seconds,
        main_cpu_seconds,
        real_time_factor: if wall_seconds > 0.0 {
            metrics.sim_seconds / wall_seconds
        } else {
            0.0
        },
        peak_mb: peak_memory_mb(),
        adapter: metrics.adapter,
        obstacles,
        camera,
        frames_written,
        stages: metrics.stages.iter().map(StageFigures::from).collect(),
    })
}

/// The camera PNGs in a run folder's `frames/`.
fn count_camera_frames(dir: &Path) -> u64 {
    std::fs::read_dir(dir.join("frames")).map_or(0, |entries| {
        entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("camera_"))
            .count() as u64
    })
}

/// Peak resident memory of this process, MB (10^6 bytes): `VmHWM` of `/proc/self/status`.
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0 / 1e6)
}

/// User plus system CPU time of this process so far, s: fields 14 and 15 of
/// `/proc/self/stat`, in the kernel's user-visible ticks (100 a second on Linux).
pub fn cpu_time() -> Option<f64> {
    // utime and stime: fields 14 and 15
    proc_stat_seconds(14)
}

/// CPU time of the calling thread so far, s (`CLOCK_THREAD_CPUTIME_ID`, to the nanosecond);
/// `None` where the clock cannot be read.
pub fn thread_cpu_time() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the call's whole duration.
    let r = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (r == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

/// CPU seconds of this process's waited-for children (Linux), s.
pub fn children_cpu_time() -> Option<f64> {
    // cutime and cstime: fields 16 and 17
    proc_stat_seconds(16)
}

/// The sum of `/proc/self/stat`'s clock-tick fields `field` and `field + 1` (1-based, as
/// proc(5) numbers them), in seconds.
fn proc_stat_seconds(field: usize) -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) may hold spaces: count from the closing parenthesis, after
    // which comes field 3.
    let rest = &stat[stat.rfind(')')? + 1..];
    let mut f = rest.split_whitespace().skip(field - 3);
    let a: f64 = f.next()?.parse().ok()?;
    let b: f64 = f.next()?.parse().ok()?;
    Some((a + b) / 100.0)
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map(|s| s.trim().to_string())
}

#[cfg(test)]
mod tests;
