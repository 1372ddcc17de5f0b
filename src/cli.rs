//! Command-line types (clap derive). `main.rs` turns them into library calls.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// followbot: a simulator and reference controller for a human-following Pioneer 3-DX.
///
/// Scenes are RON files (see README.md, "Writing a scene"). Exit codes: 0 success,
/// 1 run-time failure, 2 bad input (scene or arguments), 130 interrupted.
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
    /// Run a scene and write trajectory.csv, metrics.json (and more) to the output folder.
    Run(RunArgs),
    /// Check scene files: syntax, unknown fields, ranges. Exit 0 when all are valid, 2 if not.
    Validate {
        /// Scene files to check.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
}

/// Where the follower's detections come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VisionArg {
    /// Rendered camera frames, thresholded for red (the real path).
    Camera,
    /// Ground truth on frames where the shirt is visible (no rendering).
    Oracle,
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
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
}
