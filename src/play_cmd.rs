//! `followbot play`: arguments to [`followbot::app::play::play`], and its summary printed.

use std::process::ExitCode;

use followbot::app::play::{self, PlayOptions, ViewKind};

use crate::cli::PlayArgs;

/// Runs `followbot play` and prints its summary (JSON with `--bench-fps`).
pub fn play(args: PlayArgs) -> followbot::Result<ExitCode> {
    let camera = ViewKind::parse(&args.camera).ok_or_else(|| followbot::Error::Arg {
        arg: "--camera",
        message: format!(
            "expected chase-robot, chase-person, top or orbit, got `{}`",
            args.camera
        ),
    })?;
    let opts = PlayOptions {
        scene: args.scene,
        record: args.record,
        exit_after: args.exit_after,
        screenshot: args.screenshot,
        script: args.script,
        out: args.out,
        backend: crate::backend(args.backend),
        camera,
        size: args.size,
        speed: args.speed,
    };
    let s = play::play(&opts)?;
    if args.bench_fps {
        say!(
            "{{\"width\": {}, \"height\": {}, \"frames\": {}, \"median_fps\": {:.2}, \"sim_seconds\": {:.3}, \"wall_seconds\": {:.3}, \"real_time_factor\": {:.3}, \"adapter\": {:?}}}",
            s.size.0,
            s.size.1,
            s.frames,
            s.median_fps,
            s.sim_seconds,
            s.wall_seconds,
            s.real_time_factor,
            s.adapter
        );
    } else {
        let person = s
            .person
            .map(|(x, y)| format!("({x:.3}, {y:.3})"))
            .unwrap_or_else(|| "none".into());
        say!(
            "played {:.2} s in {:.2} s wall ({} frames, median {:.1} fps); robot at ({:.3}, {:.3}), person at {person}; {} collisions",
            s.sim_seconds,
            s.wall_seconds,
            s.frames,
            s.median_fps,
            s.robot.x,
            s.robot.y,
            s.collisions
        );
    }
    Ok(ExitCode::SUCCESS)
}
