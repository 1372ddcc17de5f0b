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

#[path = "../tests/common/laser_scenes.rs"]
mod laser_scenes;
use laser_scenes::{forty_boxes, forty_mixed};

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
