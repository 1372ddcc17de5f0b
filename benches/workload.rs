//! The standard workload of `followbot bench` (`scenes/bench_standard.ron`), one camera period
//! at a time: four physics steps (1/15 s simulated) with the laser, the camera frame, the
//! detector, the follower and the metrics that fall due in them; with the camera and with the
//! oracle. `followbot bench` gives the run's real-time factor; this gives the per-period cost.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use followbot::app::bench::load_scene;
use followbot::render::Backend;
use followbot::scene::VisionSource;
use followbot::sim::{RunOptions, Sim};

/// Physics steps per camera frame in the standard scene (60 Hz / 15 Hz).
const PERIOD: usize = 4;

fn workload(c: &mut Criterion) {
    for (name, source) in [
        ("workload_period_camera", VisionSource::Camera),
        ("workload_period_oracle", VisionSource::Oracle),
    ] {
        let mut scene = load_scene(None).expect("standard scene");
        // Long enough never to end inside the bench: the person stops at the end of the
        // path, and the robot with it, which only makes later periods cheaper.
        scene.sim.duration = 3600.0;
        scene.vision.source = source;
        let opts = RunOptions::default();
        let gpu = match opts.open_gpu(&scene, Backend::Auto) {
            Ok(g) => g,
            Err(e) => panic!("{e}"),
        };
        let mut sim = match Sim::new(&scene, gpu.as_ref(), &opts) {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                for _ in 0..PERIOD {
                    sim.tick().expect("tick");
                }
                black_box(sim.time())
            })
        });
    }
}

criterion_group!(benches, workload);
criterion_main!(benches);
