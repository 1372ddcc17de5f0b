//! Run-level fuzzing (issue 14): random valid scenes (obstacles up to the bounds, starts,
//! paths, follower, laser and camera parameters, extreme but legal values) are run for a few
//! simulated seconds each, most with the oracle and some with the camera, into an output
//! folder. For every scene:
//! - the run does not panic (`catch_unwind`) and does not fail;
//! - every number in trajectory.csv is finite (the person's columns may be empty when the
//!   scene has none), every events.jsonl line and metrics.json parse, and vision.csv rows are
//!   whole;
//! - the robot's base and the person's capsule never stand inside an obstacle's footprint
//!   beyond 5 cm (the solver's and the people's sweeps' tolerance); obstacles lower
//!   than the robot's wheel radius, or than the person's bottom hemisphere, are climbed and
//!   are not checked for that body;
//! - a verdict is computed (every generated scene has an `expect` section).
//!
//! Count: `FOLLOWBOT_FUZZ_RUNS` (default 12, a few seconds); `FOLLOWBOT_FUZZ_SEED` picks the
//! first seed. Scenes it ever found a failure with are kept in tests/fuzz_regressions/runs/
//! and run by `regressions_run_clean`.

use std::fmt::Write as _;
use std::path::Path;

use followbot::scene::{self, ObstacleDef, SceneDef};
use followbot::sim::RunOptions;
#[path = "common/gpu.rs"]
mod gpu_common;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How deep a body may stand inside an obstacle's footprint, m.
const TOLERANCE: f64 = 0.05;

fn pick<'a>(r: &mut ChaCha8Rng, xs: &[&'a str]) -> &'a str {
    xs[r.random_range(0..xs.len())]
}

/// A value: mostly ordinary, sometimes at an extreme of its legal range.
fn val(r: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    match r.random_range(0..10) {
        0 => lo,
        1 => hi,
        _ => r.random_range(lo..=hi),
    }
}

fn obstacle(r: &mut ChaCha8Rng, half: f64) -> String {
    let c = |r: &mut ChaCha8Rng| r.random_range(-half..half);
    let far = |r: &mut ChaCha8Rng| {
        if r.random_bool(0.1) {
            r.random_range(-10_000.0..10_000.0)
        } else {
            r.random_range(-half..half)
        }
    };
    match r.random_range(0..3) {
        0 => {
            let big = r.random_bool(0.05);
            let s = |r: &mut ChaCha8Rng| {
                if big {
                    val(r, 0.01, 10_000.0)
                } else {
                    val(r, 0.01, 3.0)
                }
            };
            format!(
                "Box(center: ({:.4}, {:.4}), size: ({:.4}, {:.4}, {:.4}), yaw_deg: {:.3})",
                far(r),
                far(r),
                s(r),
                s(r),
                val(r, 0.01, 1000.0),
                val(r, -3600.0, 3600.0)
            )
        }
        1 => format!(
            "Cylinder(center: ({:.4}, {:.4}), radius: {:.4}, height: {:.4})",
            far(r),
            far(r),
            if r.random_bool(0.05) {
                val(r, 0.01, 1000.0)
            } else {
                val(r, 0.01, 2.0)
            },
            val(r, 0.01, 1000.0)
        ),
        _ => {
            let (x, y) = (c(r), c(r));
            let len = if r.random_bool(0.05) {
                4999.0
            } else {
                r.random_range(0.01..6.0)
            };
            let a: f64 = r.random_range(0.0..std::f64::consts::TAU);
            format!(
                "Wall(from: ({x:.4}, {y:.4}), to: ({:.4}, {:.4}), height: {:.4}, thickness: {:.4})",
                x + len * a.cos(),
                y + len * a.sin(),
                val(r, 0.01, 100.0),
                val(r, 0.01, 1.0)
            )
        }
    }
}

/// A random scene's text (it may fail validation: starts inside obstacles are common).
pub fn scene_text(seed: u64) -> String {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let side: f64 = if r.random_bool(0.1) {
        10_000.0
    } else {
        r.random_range(4.0..30.0)
    };
    let half = side / 2.0 - 0.5;
    let mut t = String::new();
    let dt = pick(&mut r, &["0.016666667", "0.01", "0.033333333", "0.005"]);
    let control = match dt {
        "0.01" => "20.0",
        "0.005" => "40.0",
        _ => "30.0",
    };
    let _ = write!(
        t,
        "(name: \"fuzz{seed}\", sim: (dt: {dt}, duration: 3.0, seed: {seed}, control_hz: {control}), world: (floor: (size: ({side}, {side}))), obstacles: ["
    );
    let n = match r.random_range(0..10) {
        0 => 0,
        1 => r.random_range(50..200),
        _ => r.random_range(1..12),
    };
    let near = half.min(8.0);
    for _ in 0..n {
        let o = obstacle(&mut r, near);
        let _ = write!(t, "{o}, ");
    }
    let _ = write!(
        t,
        "], robot: (start: (x: {:.3}, y: {:.3}, yaw_deg: {:.2})",
        r.random_range(-near..near),
        r.random_range(-near..near),
        val(&mut r, -3600.0, 3600.0)
    );
    if r.random_bool(0.2) {
        let _ = write!(
            t,
            ", mass: {:.3}, max_wheel_speed: {:.3}, motor_gain: {:.3}",
            val(&mut r, 1.0, 100.0),
            val(&mut r, 0.5, 40.0),
            val(&mut r, 10.0, 5000.0)
        );
    }
    t.push(')');
    if r.random_bool(0.85) {
        let (hx, hy) = (r.random_range(-near..near), r.random_range(-near..near));
        let _ = write!(
            t,
            ", human: (start: (x: {hx:.3}, y: {hy:.3}), radius: {:.3}, speed: {:.3}, motion: ",
            val(&mut r, 0.1, 0.5),
            val(&mut r, 0.0, 10.0)
        );
        if r.random_bool(0.3) {
            t.push_str("RandomWalk(turn_every: 1.0, max_turn_deg: 180.0, avoid_distance: 0.5))");
        } else if r.random_bool(0.1) {
            t.push_str("Stand)");
        } else {
            t.push_str("Path([");
            for _ in 0..r.random_range(1..6) {
                let _ = write!(
                    t,
                    "(x: {:.3}, y: {:.3}, pause: {:.2}), ",
                    r.random_range(-near..near),
                    r.random_range(-near..near),
                    val(&mut r, 0.0, 2.0)
                );
            }
            t.push_str("]))");
        }
    }
    if r.random_bool(0.5) {
        let steps = if r.random_bool(0.1) {
            100_000
        } else {
            r.random_range(2..2000)
        };
        let hz = pick(&mut r, &["10.0", "5.0", "2.0"]);
        let _ = write!(
            t,
            ", laser: (steps: {steps}, fov_deg: {:.2}, range_max: {:.2}, rate_hz: {hz}, noise_std: {:.3}, dropout: {:.2})",
            val(&mut r, 1.0, 360.0),
            val(&mut r, 0.5, 1000.0),
            val(&mut r, 0.0, 1.0),
            val(&mut r, 0.0, 1.0)
        );
    }
    if r.random_bool(0.5) {
        let fd = val(&mut r, 0.3, 5.0);
        let or = fd * r.random_range(0.2..0.9);
        let _ = write!(
            t,
            ", follower: (follow_distance: {fd:.3}, obstacle_range: {or:.3}, stop_distance: {:.3}, max_speed: {:.3}, max_turn_rate: {:.3}, lost_after: {:.2})",
            or * 0.5,
            val(&mut r, 0.05, 5.0),
            val(&mut r, 0.1, 10.0),
            val(&mut r, 0.0, 5.0)
        );
    }
    if r.random_bool(0.3) {
        let _ = write!(
            t,
            ", camera: (width: {}, height: {}, hfov_deg: {:.1})",
            r.random_range(1..200),
            r.random_range(1..200),
            val(&mut r, 1.0, 179.0)
        );
    }
    t.push_str(", expect: (max_collisions: 1000))");
    t
}

fn obstacle_height(o: &ObstacleDef) -> f64 {
    match o {
        ObstacleDef::Box(b) => b.size[2],
        ObstacleDef::Cylinder(c) => c.height,
        ObstacleDef::Wall(w) => w.height,
    }
}

/// The signed distance from (x, y) to an obstacle's footprint, m (negative inside).
fn footprint_distance(o: &ObstacleDef, x: f64, y: f64) -> f64 {
    let rect = |c: [f64; 2], hx: f64, hy: f64, yaw: f64| {
        let (dx, dy) = (x - c[0], y - c[1]);
        let (s, co) = yaw.sin_cos();
        let (lx, ly) = (
            (dx * co + dy * s).abs() - hx,
            (-dx * s + dy * co).abs() - hy,
        );
        if lx > 0.0 || ly > 0.0 {
            lx.max(0.0).hypot(ly.max(0.0))
        } else {
            lx.max(ly)
        }
    };
    match o {
        ObstacleDef::Box(b) => rect(
            b.center,
            b.size[0] / 2.0,
            b.size[1] / 2.0,
            b.yaw_deg.to_radians(),
        ),
        ObstacleDef::Cylinder(c) => (x - c.center[0]).hypot(y - c.center[1]) - c.radius,
        ObstacleDef::Wall(w) => {
            let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
            let c = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
            rect(
                c,
                (dx.hypot(dy) + w.thickness) / 2.0,
                w.thickness / 2.0,
                dy.atan2(dx),
            )
        }
    }
}

/// Runs one scene into `dir` and checks everything the module promises. `Err` says what broke.
fn check(mut s: SceneDef, dir: &Path, camera: bool) -> Result<(), String> {
    let human_r = s.human.as_ref().map(|h| h.radius);
    let wheel_radius = s.robot.wheel_radius;
    let obstacles = s.obstacles.clone();
    s.vision.source = if camera {
        scene::VisionSource::Camera
    } else {
        scene::VisionSource::Oracle
    };
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        plot: camera,
        ..RunOptions::default()
    };
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| gpu_common::run(&s, &opts)));
    let m = match run {
        Err(_) => return Err("panicked".into()),
        Ok(Err(e)) => return Err(format!("run failed: {e}")),
        Ok(Ok(m)) => m,
    };
    if m.verdict.is_none() {
        return Err("no verdict".into());
    }
    let read = |n: &str| std::fs::read_to_string(dir.join(n)).map_err(|e| format!("{n}: {e}"));
    let metrics: serde_json::Value =
        serde_json::from_str(&read("metrics.json")?).map_err(|e| format!("metrics.json: {e}"))?;
    if metrics["error"] != serde_json::Value::Null {
        return Err(format!("metrics error {}", metrics["error"]));
    }
    for (i, l) in read("events.jsonl")?.lines().enumerate() {
        serde_json::from_str::<serde_json::Value>(l)
            .map_err(|e| format!("events line {i}: {e}"))?;
    }
    let traj = read("trajectory.csv")?;
    if !traj.ends_with('\n') {
        return Err("trajectory.csv cut".into());
    }
    for (i, row) in traj.lines().skip(1).enumerate() {
        let f: Vec<&str> = row.split(',').collect();
        if f.len() != 12 {
            return Err(format!("trajectory row {i} has {} fields", f.len()));
        }
        for (k, v) in f[..11].iter().enumerate() {
            let person = k == 7 || k == 8;
            if v.is_empty() && person && human_r.is_none() {
                continue;
            }
            let n: f64 = v.parse().map_err(|_| format!("row {i} field {k}: {v:?}"))?;
            if !n.is_finite() {
                return Err(format!("row {i} field {k} not finite"));
            }
        }
        let num = |k: usize| f[k].parse::<f64>().unwrap_or(f64::NAN);
        for (oi, o) in obstacles.iter().enumerate() {
            let d = footprint_distance(o, num(1), num(2));
            // A robot drives up onto an obstacle lower than its wheels' radius (found by
            // this fuzzer: 1 cm slabs); only taller ones must hold it off.
            if d < -TOLERANCE && obstacle_height(o) >= wheel_radius {
                return Err(format!(
                    "row {i}: the robot's base is {:.3} m inside obstacles[{oi}]",
                    -d
                ));
            }
            if let Some(r) = human_r {
                // The capsule's bottom is a hemisphere 2 cm above the floor: the character
                // controller climbs an obstacle lower than that (found by this fuzzer).
                if obstacle_height(o) < followbot::world::human::FOOT_CLEARANCE + r {
                    continue;
                }
                let d = footprint_distance(o, num(7), num(8)) - r;
                if d < -TOLERANCE {
                    return Err(format!(
                        "row {i}: the person is {:.3} m inside obstacles[{oi}]",
                        -d
                    ));
                }
            }
        }
    }
    for (i, row) in read("vision.csv")?.lines().enumerate() {
        if row.split(',').count() != 13 {
            return Err(format!("vision.csv row {i} is not whole"));
        }
    }
    Ok(())
}

/// Runs `count` generated scenes from `first`; returns (ran, rejected by validation, failures).
fn fuzz(first: u64, count: u64) -> (u64, u64, Vec<(u64, String)>) {
    let (mut ran, mut rejected, mut bad) = (0, 0, Vec::new());
    let tmp = tempfile::tempdir().expect("tmp");
    for seed in first..first + count {
        // Random starts often land inside an obstacle: draw again (up to 32 times).
        let Some((text, s)) = (0..32).find_map(|k| {
            let text = scene_text(seed * 32 + k);
            let r = scene::load_str(&text, Path::new("fuzz.ron"));
            rejected += u64::from(r.is_err());
            r.ok().map(|s| (text, s))
        }) else {
            continue;
        };
        let dir = tmp.path().join(seed.to_string());
        // One in eight with the camera (kept small: 8 camera runs a CI minute).
        let camera = seed % 8 == 0;
        if let Err(e) = check(s, &dir, camera) {
            bad.push((seed, format!("{e}\n{text}")));
        }
        let _ = std::fs::remove_dir_all(&dir);
        ran += 1;
    }
    (ran, rejected, bad)
}

#[test]
fn generated_scenes_run_clean() {
    let count = std::env::var("FOLLOWBOT_FUZZ_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12);
    let first = std::env::var("FOLLOWBOT_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let t0 = std::time::Instant::now();
    let (ran, rejected, bad) = fuzz(first, count);
    eprintln!(
        "fuzz_runs: {ran} scenes ran, {rejected} rejected by validation, {} failed, {:.1} s",
        bad.len(),
        t0.elapsed().as_secs_f64()
    );
    for (seed, e) in &bad {
        eprintln!("seed {seed}: {e}");
    }
    assert!(ran > 0, "every generated scene was rejected");
    assert!(bad.is_empty(), "{} scenes failed", bad.len());
}

#[test]
fn regressions_run_clean() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions/runs");
    let tmp = tempfile::tempdir().expect("tmp");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("tests/fuzz_regressions/runs") {
        let p = e.expect("entry").path();
        if p.extension().is_none_or(|x| x != "ron") {
            continue;
        }
        let s = scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
        let out = tmp.path().join(n.to_string());
        check(s, &out, false).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        n += 1;
    }
    assert!(n > 0, "no regression scenes");
}
