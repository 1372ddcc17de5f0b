//! Long runs (issue 9), outside the default test run:
//! `cargo test --release --test soak -- --ignored --nocapture`.
//!
//! One hour simulated in a walled maze with a random-walking person: no panic, whole outputs,
//! and resident memory flat (the last sample within 10 % of the one taken at 6 minutes).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use followbot::scene;
use followbot::sim::{RunOptions, Sim};
#[path = "common/gpu.rs"]
mod gpu_common;


const MAZE: &str = r#"(
    name: "soak_maze",
    sim: (duration: 3600.0, seed: 11),
    world: (floor: (size: (14.0, 14.0))),
    obstacles: [
        Wall(from: (-6.0, -6.0), to: (6.0, -6.0), height: 2.0),
        Wall(from: (6.0, -6.0), to: (6.0, 6.0), height: 2.0),
        Wall(from: (6.0, 6.0), to: (-6.0, 6.0), height: 2.0),
        Wall(from: (-6.0, 6.0), to: (-6.0, -6.0), height: 2.0),
        Wall(from: (-2.0, -6.0), to: (-2.0, 1.0), height: 2.0),
        Wall(from: (2.0, 6.0), to: (2.0, -1.0), height: 2.0),
        Box(center: (-4.0, 3.0), size: (0.8, 0.8, 1.0)),
        Cylinder(center: (4.0, -3.5), radius: 0.4, height: 1.0),
    ],
    robot: (start: (x: -4.5, y: -4.0, yaw_deg: 90.0)),
    human: (
        start: (x: -4.5, y: -2.5),
        speed: 0.7,
        motion: RandomWalk(turn_every: 4.0),
    ),
)"#;

/// Resident memory of this process, bytes (Linux).
fn rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn soak(vision: followbot::scene::VisionSource) {
    let mut s = scene::load_str(MAZE, Path::new("soak_maze.ron")).expect("scene");
    s.vision.source = vision;
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = RunOptions {
        out: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    let sim = Sim::new(&s, gpu_common::gpu_for(&s, &opts), &opts).expect("sim");
    let total = sim.total_steps();
    let mut samples: Vec<(u64, u64)> = Vec::new();
    let mut next = total / 20;
    let m = sim
        .run(&AtomicBool::new(false), |step, _| {
            if step >= next {
                next += total / 20;
                if let Some(r) = rss_bytes() {
                    samples.push((step, r));
                }
            }
        })
        .expect("an hour without an error");
    for (step, r) in &samples {
        eprintln!(
            "t = {:7.1} s  rss = {:6.1} MB",
            *step as f64 / 60.0,
            *r as f64 / 1e6
        );
    }
    eprintln!(
        "{:.0} s simulated in {:.1} s ({:.0}x), collisions {:?}",
        m.sim_seconds, m.wall_seconds, m.real_time_factor, m.collisions
    );
    assert!((m.sim_seconds - 3600.0).abs() < 0.1);
    let at_6_min = samples
        .iter()
        .find(|(s, _)| *s >= total / 10)
        .map(|s| s.1)
        .expect("a sample at 6 minutes");
    let last = samples.last().map(|s| s.1).expect("a last sample");
    assert!(
        (last as f64) <= at_6_min as f64 * 1.10,
        "memory grew from {at_6_min} to {last} bytes"
    );
    let rows = std::fs::read_to_string(dir.path().join("trajectory.csv"))
        .expect("trajectory")
        .lines()
        .count();
    assert_eq!(rows, 1 + 3600 * 30);
    let metrics: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("metrics.json")).expect("metrics"),
    )
    .expect("JSON");
    assert_eq!(metrics["interrupted"], false);
}

#[test]
#[ignore = "an hour simulated: run on purpose"]
fn soak_one_hour_maze_random_walk_oracle() {
    soak(followbot::scene::VisionSource::Oracle);
}

#[test]
#[ignore = "an hour simulated with rendering (minutes): run on purpose"]
fn soak_one_hour_maze_random_walk_camera() {
    soak(followbot::scene::VisionSource::Camera);
}
