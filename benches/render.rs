//! Render plus readback of the robot camera in a 40-box scene:
//! `cargo bench --bench render -- --warm-up-time 1 --measurement-time 3`.
//! The adapter is printed first; pick it with `WGPU_BACKEND=gl|vulkan`. 640x480 RGB without depth
//! is there to split the per-pixel cost. Each size is timed three ways: rendered and copied
//! out (`render`), double buffered, and "in place" (waited for and read in the mapped buffers,
//! nothing copied: what a run that does not write frames pays).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use followbot::render::{Backend, Camera, Gpu};
use followbot::scene::{self, SceneDef};
use followbot::world::World;

/// Forty 0.5 m boxes on a 5 x 8 grid ahead of the robot, and the person among them.
fn forty_boxes(width: u32, height: u32) -> SceneDef {
    let mut boxes = String::new();
    for i in 0..5 {
        for j in 0..8 {
            let (x, y) = (2.0 + 1.5 * i as f64, -5.25 + 1.5 * j as f64);
            boxes.push_str(&format!(
                "Box(center: ({x}, {y}), size: (0.5, 0.5, 1.0), yaw_deg: {}),\n",
                10 * (i + j)
            ));
        }
    }
    let text = format!(
        "(name: \"forty\", obstacles: [{boxes}], human: (start: (x: 2.7, y: 0.0)), \
         camera: (width: {width}, height: {height}))"
    );
    scene::load_str(&text, Path::new("forty.ron")).expect("bench scene")
}

fn bench(c: &mut Criterion) {
    let gpu = match Gpu::new(Backend::Auto) {
        Ok(g) => g,
        Err(e) => panic!("{e}"),
    };
    eprintln!("adapter: {} ({})", gpu.adapter_name(), gpu.backend_name());
    for (w, h, depth) in [
        (320, 240, false),
        (320, 240, true),
        (640, 480, false),
        (640, 480, true),
    ] {
        let s = forty_boxes(w, h);
        let world = World::build(&s).expect("world");
        let mut cam = Camera::new(&gpu, &s).expect("camera");
        cam.read_depth = depth;
        let name = format!("camera {w}x{h} {}", if depth { "rgb+depth" } else { "rgb" });
        c.bench_function(&name, |b| {
            b.iter(|| cam.render(&gpu, &world).expect("render"))
        });
        // Double buffered: submit frame n + 1 before reading frame n.
        let name = format!(
            "camera {w}x{h} {} pipelined",
            if depth { "rgb+depth" } else { "rgb" }
        );
        cam.submit(&gpu, &world).expect("submit");
        c.bench_function(&name, |b| {
            b.iter(|| {
                cam.submit(&gpu, &world).expect("submit");
                cam.read(&gpu).expect("read")
            })
        });
        cam.read(&gpu).expect("read");
        // As a run reads it: waited for and looked at in the mapped buffers, nothing copied.
        let name = format!(
            "camera {w}x{h} {} in place",
            if depth { "rgb+depth" } else { "rgb" }
        );
        c.bench_function(&name, |b| {
            b.iter(|| {
                cam.submit(&gpu, &world).expect("submit");
                cam.read_with(&gpu, |v| v.color.len()).expect("read")
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
