//! The `followbot` binary: parses arguments, calls the library, prints, picks exit codes.

mod cli;
#[macro_use]
mod stdio;
#[cfg(feature = "play")]
mod play_cmd;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;
use cli::{BackendArg, CameraArg, Cli, Command, FrameArg, LogArg, RunArgs, VisionArg};
use followbot::app::at_pose::{self, Which};
use followbot::geom::Pose2;
use followbot::output::mcap::McapOptions;
use followbot::render::{Backend, Gpu};
use followbot::scene::{self, VisionSource};
use followbot::sim::{FrameStreams, Overrides, RunOptions, Sim};
use indicatif::{ProgressBar, ProgressStyle};

/// Exit code for bad input.
const EXIT_INPUT: u8 = 2;
/// Exit code for a run-time failure.
const EXIT_FAILURE: u8 = 1;
/// Exit code for an interrupted run (128 + SIGINT).
const EXIT_INTERRUPTED: u8 = 130;

fn main() -> ExitCode {
    // Before any thread or GPU: Mesa's "XDG_RUNTIME_DIR is invalid" line (issue 14).
    stdio::private_runtime_dir();
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    let cli = Cli::parse();
    // A panic is a bug: the default hook has printed it; the exit code is a failure's (1),
    // not Rust's 101 (issue 14).
    match std::panic::catch_unwind(move || dispatch(cli)) {
        Ok(code) => code,
        Err(_) => {
            warn!("error: internal error (a bug in followbot): see the panic message above");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

/// Runs the command and turns its result into the exit code.
fn dispatch(cli: Cli) -> ExitCode {
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Validate { scenes } => Ok(validate(&scenes)),
        Command::Scan { scene, pose } => scan(&scene, pose),
        Command::Render {
            scene,
            pose,
            camera,
            out,
            labels,
            backend,
        } => render(&scene, pose, camera, &out, labels, backend),
        Command::EvalVision {
            scene,
            json,
            duration,
            backend,
        } => eval_vision(&scene, json, duration, backend),
        Command::Suite(args) => suite(args),
        Command::Compare(args) => compare(args),
        Command::Bench(args) => bench(args),
        Command::Sweep(args) => sweep(args),
        Command::Preview { scene, out } => scene::load_file(&scene)
            .and_then(|s| followbot::app::preview::preview(&s, &out))
            .map(|()| {
                say!("wrote {}", out.display());
                ExitCode::SUCCESS
            }),
        #[cfg(feature = "play")]
        Command::Play(args) => play_cmd::play(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            warn!("error: {e}");
            ExitCode::from(if e.is_input_error() {
                EXIT_INPUT
            } else {
                EXIT_FAILURE
            })
        }
    }
}

fn validate(scenes: &[PathBuf]) -> ExitCode {
    let mut bad = 0;
    for path in scenes {
        match scene::load_file(path) {
            Ok(s) => say!("{}: ok ({})", path.display(), s.name),
            Err(e) => {
                warn!("{e}");
                bad += 1;
            }
        }
    }
    if bad == 0 {
        ExitCode::SUCCESS
    } else {
        warn!("{bad} of {} scene files invalid", scenes.len());
        ExitCode::from(EXIT_INPUT)
    }
}

/// A flag set by Ctrl-C or SIGTERM: the run stops at the next step and writes its files.
fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || s.store(true, Ordering::SeqCst)) {
        warn!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
    stop
}

/// Calls `f` with a progress callback: a bar on a terminal (none when `quiet` or not a TTY),
/// cleared when `f` returns.
fn with_progress<T>(quiet: bool, total: u64, f: impl FnOnce(&mut dyn FnMut(u64, u64)) -> T) -> T {
    let pb = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps ({eta} left)",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    });
    let result = f(&mut |step, _| {
        if let Some(pb) = &pb {
            pb.set_position(step);
        }
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    result
}

fn run(args: RunArgs) -> followbot::Result<ExitCode> {
    let (mut scene, _path) = scene::load::load_or_default(args.scene.as_deref())?;
    let out = args
        .out
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    check_duration(args.duration)?;
    Overrides {
        duration: args.duration,
        seed: args.seed,
        vision: args.vision.map(vision_source),
    }
    .apply(&mut scene);
    let opts = RunOptions {
        out: Some(out.clone()),
        frames: FrameStreams {
            camera: args.frames.contains(&FrameArg::Camera),
            overview: args.frames.contains(&FrameArg::Overview),
        },
        frame_every: args.frame_every,
        log_scans: args.log.contains(&LogArg::Scans),
        mcap: args.mcap.map(|file| McapOptions {
            path: file.unwrap_or_else(|| out.join("run.mcap")),
            image_every: args.mcap_every,
        }),
        ..RunOptions::default()
    };
    let stop = stop_flag();
    let gpu = opts.open_gpu(&scene, backend(args.backend))?;
    let sim = Sim::new(&scene, gpu.as_ref(), &opts)?;
    let total = sim.total_steps();
    let metrics = with_progress(args.quiet, total, |p| sim.run(&stop, p))?;
    if !args.quiet {
        let c = &metrics.collisions;
        let bystanders = if c.bystanders > 0 {
            format!(", {} bystander", c.bystanders)
        } else {
            String::new()
        };
        say!(
            "{}: {:.1} s simulated in {:.2} s ({:.1}x real time); collisions: {} obstacle, {} person{bystanders}; output in {}",
            metrics.scene,
            metrics.sim_seconds,
            metrics.wall_seconds,
            metrics.real_time_factor,
            c.obstacles,
            c.human,
            out.display()
        );
        if let Some(v) = &metrics.verdict {
            let failed = v.failed_names();
            if failed.is_empty() {
                say!("verdict: {}", v.outcome.name());
            } else {
                say!("verdict: {} ({})", v.outcome.name(), failed.join(", "));
            }
        }
        if metrics.interrupted {
            say!(
                "interrupted: the files hold the run up to {:.2} s",
                metrics.sim_seconds
            );
        }
    }
    Ok(if metrics.interrupted {
        ExitCode::from(EXIT_INTERRUPTED)
    } else {
        ExitCode::SUCCESS
    })
}

fn vision_source(v: VisionArg) -> VisionSource {
    match v {
        VisionArg::Camera => VisionSource::Camera,
        VisionArg::Oracle => VisionSource::Oracle,
    }
}

fn backend(b: BackendArg) -> Backend {
    match b {
        BackendArg::Auto => Backend::Auto,
        BackendArg::Gl => Backend::Gl,
        BackendArg::Vulkan => Backend::Vulkan,
    }
}

fn check_duration(d: Option<f64>) -> followbot::Result<()> {
    match d {
        Some(d) if !(d.is_finite() && d > 0.0) => Err(followbot::Error::Arg {
            arg: "--duration",
            message: format!("must be a positive number of seconds, got {d}"),
        }),
        _ => Ok(()),
    }
}

fn pose2((x, y, yaw_deg): (f64, f64, f64)) -> Pose2 {
    Pose2::new(x, y, yaw_deg.to_radians())
}

fn to_json<T: serde::Serialize>(v: &T) -> followbot::Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| followbot::Error::Io {
        op: "encoding JSON for",
        path: PathBuf::from("<stdout>"),
        source: std::io::Error::other(e),
    })
}

fn scan(path: &Path, pose: (f64, f64, f64)) -> followbot::Result<ExitCode> {
    let scene = scene::load_file(path)?;
    let (scan, origin) = at_pose::scan_at_pose(&scene, pose2(pose))?;
    let report = followbot::sensors::laser::scan_report(&scan, &origin);
    say!("{}", to_json(&report)?);
    Ok(ExitCode::SUCCESS)
}

fn render(
    path: &Path,
    pose: (f64, f64, f64),
    camera: CameraArg,
    out: &Path,
    labels: bool,
    b: BackendArg,
) -> followbot::Result<ExitCode> {
    let scene = scene::load_file(path)?;
    let which = match camera {
        CameraArg::Robot => Which::Robot,
        CameraArg::Overview => Which::Overview,
    };
    let gpu = Gpu::new(backend(b))?;
    let view = at_pose::render_at_pose_with(&scene, pose2(pose), which, &gpu, labels)?;
    let mut extra = serde_json::Map::new();
    let detection = match which {
        Which::Robot => {
            let mut det = followbot::vision::Detector::new(&scene.vision, &scene.camera);
            det.detect(&view.frame)
        }
        // The detector's range and robot-frame position assume the robot's camera.
        Which::Overview => None,
    };
    extra.insert(
        "detection".into(),
        serde_json::to_value(detection).unwrap_or_default(),
    );
    extra.insert(
        "ground_truth".into(),
        serde_json::to_value(view.truth).unwrap_or_default(),
    );
    let paths = at_pose::write_outputs(&view, out, extra)?;
    let labels = if view.labels.is_some() {
        format!(", {}", paths.labels.display())
    } else {
        String::new()
    };
    say!(
        "wrote {}, {}, {}{labels} ({} on {})",
        paths.rgb.display(),
        paths.depth.display(),
        paths.json.display(),
        view.adapter,
        view.backend
    );
    Ok(ExitCode::SUCCESS)
}

fn eval_vision(
    path: &Path,
    json: bool,
    duration: Option<f64>,
    b: BackendArg,
) -> followbot::Result<ExitCode> {
    check_duration(duration)?;
    let mut scene = scene::load_file(path)?;
    Overrides {
        duration,
        ..Overrides::default()
    }
    .apply(&mut scene);
    let stop = stop_flag();
    let total = scene.total_steps();
    let report = with_progress(json, total, |p| {
        followbot::app::eval::eval_vision(&scene, backend(b), &stop, p)
    })?;
    if json {
        say!("{}", to_json(&report)?);
    } else {
        say!("{}", report.table());
    }
    Ok(ExitCode::SUCCESS)
}

fn suite(args: cli::SuiteArgs) -> followbot::Result<ExitCode> {
    use followbot::app::suite::{self, SuiteOptions, SuiteProgress};
    let files = suite::scene_files(&args.scenes)?;
    let stop = stop_flag();
    let opts = SuiteOptions {
        out: args.out.clone(),
        vision: args.vision.map(vision_source),
        backend: backend(args.backend),
    };
    let quiet = args.quiet;
    let rows = suite::run_suite(&files, &opts, &stop, |p| {
        if quiet {
            return;
        }
        match p {
            SuiteProgress::Skipped(path) => {
                warn!("{}: skipped (no expect section)", path.display())
            }
            SuiteProgress::Running(path, name) => {
                warn!("{}: running {name} ...", path.display())
            }
        }
    });
    if rows.is_empty() {
        return Err(followbot::Error::Arg {
            arg: "SCENE",
            message: "no scene with an `expect` section to run".into(),
        });
    }
    say_raw!("{}", suite::table(&rows));
    followbot::output::log::create_dir(&args.out)?;
    suite::write_summary(&args.out, &rows)?;
    say!(
        "summary: {}, {}",
        args.out.join("summary.json").display(),
        args.out.join("summary.md").display()
    );
    Ok(if stop.load(Ordering::SeqCst) {
        ExitCode::from(EXIT_INTERRUPTED)
    } else if suite::all_passed(&rows) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_FAILURE)
    })
}

/// `followbot compare` (issue 17): the runs and files are the library's (`compare.rs`).
fn compare(args: cli::CompareArgs) -> followbot::Result<ExitCode> {
    use followbot::app::compare;
    let strategies = compare::parse_strategies(&args.strategies)?;
    let files = followbot::app::suite::scene_files(&args.scenes)?;
    let stop = stop_flag();
    let vision = args.vision.map(vision_source);
    let mut gpus = followbot::app::GpuCache::new(backend(args.backend));
    let mut rows = Vec::new();
    let mut plotted: Option<(followbot::scene::SceneDef, Vec<compare::CompareRow>)> = None;
    for path in &files {
        let scene = match scene::load_file(path) {
            Ok(s) => s,
            Err(e) => {
                for s in &strategies {
                    let row = followbot::app::suite::SuiteRow::errored(path, &e, 0.0);
                    rows.push(compare::CompareRow {
                        strategy: s.short_name(),
                        row,
                        dir: None,
                    });
                }
                continue;
            }
        };
        let mut these = Vec::new();
        for s in &strategies {
            if stop.load(Ordering::SeqCst) {
                break;
            }
            if !args.quiet {
                warn!(
                    "{}: {} with {} ...",
                    path.display(),
                    scene.name,
                    s.short_name()
                );
            }
            these.push(compare::run_one(
                path,
                &scene,
                s,
                vision,
                &mut gpus,
                Some(&args.out),
                &stop,
            ));
        }
        let wanted = args.plot.as_deref().is_none_or(|p| p == scene.name);
        if plotted.is_none() && wanted {
            plotted = Some((scene.clone(), these.clone()));
        }
        rows.extend(these);
    }
    print!("{}", compare::table(&rows));
    followbot::output::log::create_dir(&args.out)?;
    compare::write_summary(&args.out, &rows)?;
    if let Some((scene, runs)) = plotted {
        let mut tracks = Vec::new();
        for r in &runs {
            if let Some(dir) = &r.dir {
                tracks.push((r.strategy, compare::read_track(dir)?));
            }
        }
        let img = compare::side_by_side(&scene, &tracks, 640, 480);
        let png = args.out.join("trajectories.png");
        followbot::output::plot::save_png(&img, &png)?;
        say!("trajectories of {}: {}", scene.name, png.display());
    } else if let Some(p) = &args.plot {
        return Err(followbot::Error::Arg {
            arg: "--plot",
            message: format!("no scene named {p:?} among those run"),
        });
    }
    say!(
        "summary: {}, {}",
        args.out.join("compare.json").display(),
        args.out.join("compare.md").display()
    );
    let passed = rows.iter().all(|r| {
        matches!(
            r.row.outcome(),
            followbot::app::suite::RowOutcome::Pass | followbot::app::suite::RowOutcome::Untested
        )
    });
    Ok(if stop.load(Ordering::SeqCst) {
        ExitCode::from(EXIT_INTERRUPTED)
    } else if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_FAILURE)
    })
}

fn bench(args: cli::BenchArgs) -> followbot::Result<ExitCode> {
    use followbot::app::bench;
    check_duration(args.duration)?;
    let backend = backend(args.backend);
    if args.sweep {
        let r = bench::sweep::bench(args.jobs as usize, args.repeat as usize, backend)?;
        if args.json {
            say!("{}", to_json(&r)?);
        } else {
            print!("{}", r.table());
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(name) = &args.variant {
        let v = bench::Variant::parse(name)?;
        // Ctrl-C reaches the child too: it stops, removes its temporary folder (issue 14).
        let stop = stop_flag();
        let report = bench::run_variant(args.scene.as_deref(), v, args.duration, backend, &stop)?;
        if stop.load(Ordering::SeqCst) {
            return Ok(ExitCode::from(EXIT_INTERRUPTED));
        }
        let line = serde_json::to_string(&report).map_err(|e| {
            followbot::Error::io("encoding JSON for", "<stdout>", std::io::Error::other(e))
        })?;
        say!("{line}");
        return Ok(ExitCode::SUCCESS);
    }
    let exe = std::env::current_exe()
        .map_err(|e| followbot::Error::io("finding the running program", "<self>", e))?;
    // The parent waits for the child it is running to clean up, then reports the interrupt.
    let stop = stop_flag();
    let report = bench::run(&bench::BenchOptions {
        scene: args.scene,
        duration: args.duration,
        quick: args.quick,
        repeat: args.repeat as usize,
        backend,
        exe,
    });
    if stop.load(Ordering::SeqCst) {
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    let report = report?;
    if args.json {
        say!("{}", to_json(&report)?);
    } else {
        say_raw!("{}", report.table());
    }
    Ok(ExitCode::SUCCESS)
}

fn sweep(args: cli::SweepArgs) -> followbot::Result<ExitCode> {
    use followbot::app::sweep::{self, Sweep, report as merge, run::SweepOptions, shard::Shard};
    if let Some(cli::SweepAction::Merge { dir, metric }) = &args.action {
        let r = merge::merge(dir, metric)?;
        print_merge(&r);
        return Ok(ExitCode::SUCCESS);
    }
    let Some(file) = &args.file else {
        return Err(followbot::Error::Arg {
            arg: "FILE",
            message: "a sweep file, or `merge DIR`".into(),
        });
    };
    let sw = Sweep::load(file)?;
    let shard = Shard::resolve(args.shard.as_deref(), args.shard_count, |k| {
        std::env::var(k).ok()
    })?;
    let jobs = args
        .jobs
        .map(|j| j as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // Before the stop flag's thread and the workers (it sets an environment variable).
    stdio::rasterizer_threads_for(jobs);
    let opts = SweepOptions {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| Path::new("out").join(&sw.plan.name)),
        jobs,
        shard,
        backend: backend(args.backend),
    };
    let stop = stop_flag();
    let pb = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let pb = ProgressBar::new(0);
        pb.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, {msg} ({eta} left)",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    });
    let report = sweep::run::run(&sw, &opts, &stop, |p| {
        if let Some(pb) = &pb {
            pb.set_length(p.total as u64);
            pb.set_position(p.done() as u64);
            pb.set_message(format!("{} failed, {} skipped", p.failed, p.skipped));
        }
    })?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let p = report.progress;
    if !args.quiet {
        say!(
            "{}: shard {}/{}: {} runs: {} ran, {} skipped (complete), {} failed; {:.1} simulated s per wall s; {}",
            sw.plan.name,
            shard.index,
            shard.count,
            p.total,
            p.ran,
            p.skipped,
            p.failed,
            report.throughput,
            opts.out.display()
        );
        for (id, e) in &report.failures {
            warn!("run {id} failed: {e}");
        }
    }
    if args.merge && !report.interrupted {
        let r = merge::merge(&opts.out, &args.metric)?;
        if !args.quiet {
            print_merge(&r);
        }
    }
    Ok(if report.interrupted {
        ExitCode::from(EXIT_INTERRUPTED)
    } else if p.failed > 0 {
        ExitCode::from(EXIT_FAILURE)
    } else {
        ExitCode::SUCCESS
    })
}

fn print_merge(r: &followbot::app::sweep::report::MergeReport) {
    say!(
        "merged {} runs: {} ok, {} failed, {} missing",
        r.runs,
        r.ok,
        r.errors,
        r.missing
    );
    for f in &r.files {
        say!("  {}", f.display());
    }
}
