//! The `followbot` binary: parses arguments, calls the library, prints, picks exit codes.

mod cli;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;
use cli::{Cli, Command, RunArgs, VisionArg};
use followbot::scene::{self, VisionSource};
use followbot::sim::{RunOptions, Sim};
use indicatif::{ProgressBar, ProgressStyle};

/// Exit code for bad input.
const EXIT_INPUT: u8 = 2;
/// Exit code for a run-time failure.
const EXIT_FAILURE: u8 = 1;
/// Exit code for an interrupted run (128 + SIGINT).
const EXIT_INTERRUPTED: u8 = 130;

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Validate { scenes } => Ok(validate(&scenes)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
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
            Ok(s) => println!("{}: ok ({})", path.display(), s.name),
            Err(e) => {
                eprintln!("{e}");
                bad += 1;
            }
        }
    }
    if bad == 0 {
        ExitCode::SUCCESS
    } else {
        eprintln!("{bad} of {} scene files invalid", scenes.len());
        ExitCode::from(EXIT_INPUT)
    }
}

/// A flag set by Ctrl-C or SIGTERM: the run stops at the next step and writes its files.
fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || s.store(true, Ordering::SeqCst)) {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
    stop
}

fn progress_bar(quiet: bool, total: u64) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps ({eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    Some(pb)
}

fn run(args: RunArgs) -> followbot::Result<ExitCode> {
    let (scene, _path) = scene::load::load_or_default(args.scene.as_deref())?;
    let out = args
        .out
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    let opts = RunOptions {
        out: Some(out.clone()),
        duration: args.duration,
        seed: args.seed,
        vision: args.vision.map(|v| match v {
            VisionArg::Camera => VisionSource::Camera,
            VisionArg::Oracle => VisionSource::Oracle,
        }),
    };
    if let Some(d) = opts.duration
        && !(d.is_finite() && d > 0.0)
    {
        return Err(followbot::Error::Arg {
            arg: "--duration",
            message: format!("must be a positive number of seconds, got {d}"),
        });
    }
    let stop = stop_flag();
    let sim = Sim::new(scene, &opts)?;
    let pb = progress_bar(args.quiet, sim.total_steps());
    let metrics = sim.run(&stop, |step, _| {
        if let Some(pb) = &pb {
            pb.set_position(step);
        }
    })?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    if !args.quiet {
        println!(
            "{}: {:.1} s simulated in {:.2} s ({:.1}x real time); collisions: {} obstacle, {} person; output in {}",
            metrics.scene,
            metrics.sim_seconds,
            metrics.wall_seconds,
            metrics.real_time_factor,
            metrics.collisions.obstacles,
            metrics.collisions.human,
            out.display()
        );
        if metrics.interrupted {
            println!(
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
