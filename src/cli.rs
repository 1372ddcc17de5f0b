//! Command-line types (clap derive). `main.rs` turns them into library calls.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// followbot: a simulator and reference controller for a human-following Pioneer 3-DX.
///
/// The robot finds a person by the red of their shirt in rendered camera frames, follows at
/// 1 m, goes round obstacles seen by its laser through a "dummy point", and goes to where the
/// person was last seen when it loses them. Scenes are RON files (README.md, "Writing a
/// scene"). Exit codes: 0 success, 1 run-time failure (or a failed suite), 2 bad input (scene
/// or arguments), 130 interrupted.
#[derive(Debug, Parser)]
#[command(name = "followbot", version, about, long_about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene: trajectory.csv, events.jsonl, vision.csv, metrics.json, trajectory.png
    /// (and frames, scans on request) in the output folder.
    Run(RunArgs),
    /// Check scene files: syntax, unknown fields, ranges, limits. Exit 0 when all are valid,
    /// 2 if any is not.
    Validate {
        /// Scene files to check.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Place the robot at a pose and print one laser scan as JSON on stdout (`ranges`: null
    /// for no return; `below_min`: indices closer than range_min; `origin`: the laser's world
    /// pose).
    Scan {
        /// Scene file.
        scene: PathBuf,
        /// Robot pose: X,Y,YAW_DEG (m, m, degrees counter-clockwise from +x).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_pose)]
        pose: (f64, f64, f64),
    },
    /// Place the robot at a pose and render one frame: F.png, F_depth.png (16-bit mm, 0 = no
    /// depth) and F.json (intrinsics, camera pose, the detector's result and the ground truth).
    Render {
        /// Scene file.
        scene: PathBuf,
        /// Robot pose: X,Y,YAW_DEG (m, m, degrees counter-clockwise from +x).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_pose)]
        pose: (f64, f64, f64),
        /// Which camera: the robot's, or the overview.
        #[arg(long, value_enum, default_value_t = CameraArg::Robot)]
        camera: CameraArg,
        /// Output image, F.png.
        #[arg(long)]
        out: PathBuf,
        /// Also write F_labels.png: each pixel's person id (16-bit grey, 0 = nobody), from
        /// geometry (robot camera only).
        #[arg(long)]
        labels: bool,
        /// wgpu backend.
        #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
        backend: BackendArg,
    },
    /// Run a scene with the camera and score the red-target detector against ground truth:
    /// detection rate, false positives, centroid, bearing and range errors.
    EvalVision {
        /// Scene file.
        scene: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Simulated duration, s (replaces sim.duration).
        #[arg(long, allow_hyphen_values = true)]
        duration: Option<f64>,
        /// wgpu backend.
        #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
        backend: BackendArg,
    },
    /// Run every scene with an `expect` section and judge it: prints a table, writes
    /// summary.json and summary.md, exits 1 when any scene fails.
    Suite(SuiteArgs),
    /// Run every scene with every avoidance strategy: prints one table, writes compare.json,
    /// compare.md and the trajectories of one scene side by side (issue 17).
    Compare(CompareArgs),
    /// Run the standard workload and report the real-time factor, peak memory and per-stage
    /// medians; also with camera frames written and with the oracle.
    Bench(BenchArgs),
    /// Draw a scene's layout without running it: floor, obstacles, start poses, the person's
    /// planned path, axes in metres.
    Preview {
        /// Scene file.
        scene: PathBuf,
        /// Output image (PNG).
        #[arg(long, default_value = "layout.png")]
        out: PathBuf,
    },
    /// Open a window and drive the person live (keyboard) while the robot follows: the same
    /// follower, sensors and rates as `run`, paced to the wall clock. Needs a display (or
    /// `xvfb-run -a followbot play`).
    #[cfg(feature = "play")]
    Play(PlayArgs),
    /// Run a sweep: a base scene, axes over its fields, seeds; one folder per run under
    /// OUT/runs/<id>/, complete runs skipped (a stopped sweep resumes). `sweep merge DIR`
    /// writes the tables and plots.
    Sweep(SweepArgs),
}

/// `followbot sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge DIR`: results.csv, summary.csv, summary.md and plots/ from a sweep's folder.
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// Sweep file (README.md, "Sweeps").
    #[arg(required = true)]
    pub file: Option<PathBuf>,
    /// Output folder [default: out/<sweep name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at once, each on a thread of its own [default: the machine's cores].
    #[arg(long, short, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Take only shard I of N: I counts from 0 (0/4 .. 3/4). A run goes to shard id % N.
    /// Without it: SLURM_ARRAY_TASK_ID (less SLURM_ARRAY_TASK_MIN) of
    /// SLURM_ARRAY_TASK_COUNT, JOB_COMPLETION_INDEX of --shard-count,
    /// AWS_BATCH_JOB_ARRAY_INDEX of AWS_BATCH_JOB_ARRAY_SIZE, BATCH_TASK_INDEX of
    /// BATCH_TASK_COUNT; none of them: every run.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The number of shards when the index is JOB_COMPLETION_INDEX (a Kubernetes Indexed
    /// Job's completions).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub shard_count: Option<u64>,
    /// Merge when the runs are done (every shard's, as far as the folder has them).
    #[arg(long)]
    pub merge: bool,
    /// The metric plotted against each axis, by its results.csv column.
    #[arg(long, default_value = "follower.max_lost_seconds")]
    pub metric: String,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// No progress bar and no summary line.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `followbot sweep` subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepAction {
    /// Merge a sweep's folder into results.csv, summary.csv, summary.md and plots/*.png.
    Merge {
        /// The sweep's output folder (holding sweep.json and runs/).
        dir: PathBuf,
        /// The metric plotted against each axis, by its results.csv column.
        #[arg(long, default_value = "follower.max_lost_seconds")]
        metric: String,
    },
}

/// `followbot play`.
#[cfg(feature = "play")]
#[derive(Debug, clap::Args)]
pub struct PlayArgs {
    /// Scene file [default: the embedded default scene]. Its person (or a default one) is
    /// driven live.
    pub scene: Option<PathBuf>,
    /// At exit, write the session as a scene whose person replays it (`followbot run FILE`).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Stop after this many simulated seconds.
    #[arg(long, allow_hyphen_values = true)]
    pub exit_after: Option<f64>,
    /// At exit, save the window's last frame as a PNG.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Timed key presses in simulated time: `[(t: 0.0, keys: "W"), (t: 2.0, keys: "")]`.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Also write the run folder (trajectory.csv, events.jsonl, metrics.json, ...) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The camera shown first: chase-robot, chase-person, top or orbit (Tab cycles).
    #[arg(long, default_value = "chase-robot")]
    pub camera: String,
    /// The window's size, WIDTHxHEIGHT px.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Simulation speed to start at, x0.25 .. x8 (`+` and `-` change it).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Print frame-rate figures (median fps, real-time factor) as JSON at exit.
    #[arg(long)]
    pub bench_fps: bool,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
}

#[cfg(feature = "play")]
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got `{s}`"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("`{v}` in `{s}`: {e}"))
    };
    Ok((n(w)?, n(h)?))
}

/// `followbot suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// Scene files or folders of them [default: scenes/].
    pub scenes: Vec<PathBuf>,
    /// Output folder: one subfolder per scene, and the summary.
    #[arg(long, default_value = "out/suite")]
    pub out: PathBuf,
    /// Detection source for every scene (replaces vision.source).
    #[arg(long, value_enum)]
    pub vision: Option<VisionArg>,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// No progress lines.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `followbot compare` (issue 17).
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Scene files or folders of them [default: scenes/]; scenes without `expect` are run too.
    pub scenes: Vec<PathBuf>,
    /// Strategies, comma-separated: dummy (the paper's dummy point), vfh (VFH+), pf
    /// (potential field).
    #[arg(long, default_value = "dummy,vfh,pf")]
    pub strategies: String,
    /// Output folder: OUT/<scene>/<strategy>/ per run, compare.json, compare.md and
    /// trajectories.png.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// The scene (by name) whose trajectories are drawn side by side [default: the first].
    #[arg(long)]
    pub plot: Option<String>,
    /// Detection source for every run (replaces vision.source).
    #[arg(long, value_enum)]
    pub vision: Option<VisionArg>,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// No progress lines.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `followbot bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Scene [default: scenes/bench_standard.ron].
    pub scene: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Simulated duration, s (replaces sim.duration).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Only the standard configuration (no frames, no oracle variant).
    #[arg(long)]
    pub quick: bool,
    /// Rounds of every variant: each row is the variant's median-wall run, each ratio between
    /// variants the median of the rounds' ratios (five rounds keep one noisy round from
    /// deciding a verdict).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=50))]
    pub repeat: u64,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Instead of the variants: a sweep of the standard workload on --jobs threads, its
    /// simulated seconds per wall second against one run's real-time factor.
    #[arg(long)]
    pub sweep: bool,
    /// Worker threads of --sweep.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=64))]
    pub jobs: u64,
    /// Internal: run one variant in this process and print its figures as one JSON line
    /// (the bench runs each variant so, in a child process of its own).
    #[arg(long, hide = true)]
    pub variant: Option<String>,
}

/// Where the follower's detections come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VisionArg {
    /// Rendered camera frames, thresholded for red (the real path).
    Camera,
    /// Ground truth on frames where the shirt is visible (no rendering).
    Oracle,
}

/// Which camera `render` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CameraArg {
    /// The robot's camera.
    Robot,
    /// The overview camera.
    Overview,
}

/// The wgpu backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// WGPU_BACKEND if set, else the best adapter found (hardware first, then Vulkan).
    Auto,
    /// OpenGL through EGL (Mesa llvmpipe without a GPU).
    Gl,
    /// Vulkan (Mesa lavapipe without a GPU: Debian's mesa-vulkan-drivers).
    Vulkan,
}

/// A PNG frame sequence `run` can write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FrameArg {
    /// The robot's camera: frames/camera_NNNNNN.png.
    Camera,
    /// The overview camera: frames/overview_NNNNNN.png.
    Overview,
}

/// A log `run` can write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogArg {
    /// Every laser scan, as JSON lines: scans.jsonl.
    Scans,
}

/// `followbot run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scene file; without it, the default scene built into the binary.
    pub scene: Option<PathBuf>,
    /// Output folder [default: out/<scene name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated duration, s (replaces sim.duration).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Random seed (replaces sim.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Detection source (replaces vision.source).
    #[arg(long, value_enum)]
    pub vision: Option<VisionArg>,
    /// PNG frame sequences to write, comma-separated: camera, overview.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub frames: Vec<FrameArg>,
    /// Write every N-th camera frame (overview frames are taken at the camera's rate).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub frame_every: u64,
    /// Extra logs, comma-separated: scans.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub log: Vec<LogArg>,
    /// Record the run as MCAP for Foxglove: `--mcap` writes run.mcap in the output folder,
    /// `--mcap=FILE` writes FILE.
    #[arg(long, value_name = "FILE", num_args = 0..=1, require_equals = true)]
    pub mcap: Option<Option<PathBuf>>,
    /// Record every N-th camera image in the MCAP file (annotations: every frame).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub mcap_every: u64,
    /// wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Parses `X,Y,YAW_DEG`.
fn parse_pose(s: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, yaw] = parts.as_slice() else {
        return Err(format!("expected X,Y,YAW_DEG (three numbers), got `{s}`"));
    };
    let num = |name: &str, v: &str| -> Result<f64, String> {
        match v.parse::<f64>() {
            Ok(n) if n.is_finite() => Ok(n),
            _ => Err(format!("{name} must be a finite number, got `{v}`")),
        }
    };
    let (x, y, yaw) = (num("X", x)?, num("Y", y)?, num("YAW_DEG", yaw)?);
    // The scene's own bounds on poses (issue 14): `--pose 1e300,0,0` is not a place.
    followbot::scene::bounds::pose("pose", x, y, yaw)
        .map_err(|e| format!("{} {}", e.field, e.message))?;
    Ok((x, y, yaw))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_parse_and_bad_ones_are_named() {
        assert_eq!(parse_pose("1,-2.5, 90"), Ok((1.0, -2.5, 90.0)));
        assert!(parse_pose("1,2").is_err());
        assert!(parse_pose("1,2,nan").unwrap_err().contains("YAW_DEG"));
        assert!(parse_pose("a,2,3").unwrap_err().contains('X'));
    }
}
