//! One 683-ray scan of the URG-04LX in a 40-obstacle scene (issue 3), at a generic pose and at
//! poses on the scene's coordinate axes (where a prototype that walked rapier's BVH once per ray
//! took 1.3 ms) and at the same poses nudged by 0.1 mm; in a scene of 40 boxes and in one of
//! boxes, cylinders and walls with a person. `reference/*` is the per-ray BVH walk
//! ([`Laser::scan_reference`]), for comparison; `scan/*` is what the simulator runs.
//!
//! `cargo bench --bench laser -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use followbot::geom::Pose2;
use followbot::scene::load_str;
use followbot::sensors::laser::Laser;
use followbot::world::World;

/// 40 boxes of assorted sizes on the 20 m x 20 m floor, placed by a fixed generator, with the
/// squares around (0, 0) and (5, 0) kept clear; every fifth box sits exactly on an axis.
/// (The same generator as tests/laser.rs.)
fn forty_boxes() -> String {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut boxes = Vec::new();
    while boxes.len() < 40 {
        let k = boxes.len();
        let (mut x, mut y) = (-9.0 + 18.0 * next(), -9.0 + 18.0 * next());
        if k % 5 == 0 {
            if k % 10 == 0 { y = 0.0 } else { x = 0.0 }
        }
        let (sx, sy, sz) = (0.2 + 1.3 * next(), 0.2 + 1.3 * next(), 0.5 + next());
        let yaw = if k % 2 == 0 { 0.0 } else { 180.0 * next() };
        let clear = |cx: f64, cy: f64| (x - cx).abs().max((y - cy).abs()) < 1.5;
        if clear(0.0, 0.0) || clear(5.0, 0.0) {
            continue;
        }
        boxes.push(format!(
            "Box(center: ({x}, {y}), size: ({sx}, {sy}, {sz}), yaw_deg: {yaw})"
        ));
    }
    format!(r#"(name: "forty", obstacles: [{}])"#, boxes.join(", "))
}

/// 40 obstacles of every kind: 20 boxes, 12 cylinders and 8 walls, from the same generator,
/// and a person 1.5 m ahead of the first pose.
fn forty_mixed() -> String {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut obs = Vec::new();
    while obs.len() < 40 {
        let k = obs.len();
        let (mut x, mut y) = (-9.0 + 18.0 * next(), -9.0 + 18.0 * next());
        if k % 5 == 0 {
            if k % 10 == 0 { y = 0.0 } else { x = 0.0 }
        }
        let clear = |cx: f64, cy: f64| (x - cx).abs().max((y - cy).abs()) < 2.5;
        if clear(0.0, 0.0) || clear(5.0, 0.0) {
            continue;
        }
        let (a, b) = (next(), next());
        obs.push(match k % 5 {
            0 | 1 => format!(
                "Box(center: ({x}, {y}), size: ({}, {}, 1.0), yaw_deg: {})",
                0.2 + a,
                0.2 + b,
                90.0 * a
            ),
            2 | 3 => format!("Cylinder(center: ({x}, {y}), radius: {})", 0.1 + 0.4 * a),
            _ => format!(
                "Wall(from: ({x}, {y}), to: ({}, {}))",
                x + 3.0 * (a - 0.5),
                y + 3.0 * (b - 0.5)
            ),
        });
    }
    format!(
        r#"(name: "mixed", obstacles: [{}], human: (start: (x: 2.8, y: -0.7)))"#,
        obs.join(", ")
    )
}

fn bench(c: &mut Criterion) {
    bench_scene(c, "laser_scan_683", &forty_boxes());
    bench_scene(c, "laser_scan_683_mixed", &forty_mixed());
}

fn bench_scene(c: &mut Criterion, group: &str, text: &str) {
    let scene = match load_str(text, Path::new("bench.ron")) {
        Ok(s) => s,
        Err(e) => panic!("bench scene: {e}"),
    };
    let mut world = match World::build(&scene) {
        Ok(w) => w,
        Err(e) => panic!("bench world: {e}"),
    };
    let mut laser = Laser::new(&scene.laser, scene.sim.seed);
    let mut out = laser.empty_scan();
    let poses = [
        (
            "generic (1.3, -0.7, 37 deg)",
            Pose2::new(1.3, -0.7, 37f64.to_radians()),
        ),
        ("on axis (0, 0, 0 deg)", Pose2::new(0.0, 0.0, 0.0)),
        (
            "nudged (0.0001, 0.0001, 0.01 deg)",
            Pose2::new(1e-4, 1e-4, 0.01f64.to_radians()),
        ),
        (
            "on axis (0, 0, 90 deg)",
            Pose2::new(0.0, 0.0, 90f64.to_radians()),
        ),
        (
            "on axis (5, 0, 180 deg)",
            Pose2::new(5.0, 0.0, 180f64.to_radians()),
        ),
        (
            "nudged (5.0001, 0.0001, 180.01 deg)",
            Pose2::new(5.0001, 1e-4, 180.01f64.to_radians()),
        ),
    ];
    let mut g = c.benchmark_group(group);
    for (name, pose) in poses {
        world.place_robot(pose);
        g.bench_function(format!("scan/{name}"), |b| {
            b.iter(|| laser.scan_into(black_box(&world), 0.0, &mut out))
        });
        g.bench_function(format!("reference/{name}"), |b| {
            b.iter(|| black_box(laser.scan_reference(black_box(&world), 0.0)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
