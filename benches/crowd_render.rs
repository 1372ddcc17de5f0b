//! The robot camera among people: render plus readback (waited for and read in place) of
//! the standard workload's scene with the bench's crowds (`followbot bench`'s `people_*`
//! variants: the target and 0, 49 or 199 bystanders) after 5 s of walking, from the robot's
//! start: `cargo bench --bench crowd_render -- --warm-up-time 1 --measurement-time 3`.
//! What a crowd adds to a frame on this renderer (issue 16), drawn whole (`whole`) and for the
//! detector alone (`red_only`, as a run draws the frames it writes nowhere: `render::redcull`).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use followbot::app::bench::{Variant, variant_setup};
use followbot::render::{Backend, Camera, Gpu};
use followbot::scene;
use followbot::world::World;

fn bench(c: &mut Criterion) {
    let gpu = match Gpu::new(Backend::Auto) {
        Ok(g) => g,
        Err(e) => panic!("{e}"),
    };
    eprintln!("adapter: {} ({})", gpu.adapter_name(), gpu.backend_name());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bench_standard.ron");
    let standard = scene::load_file(&path).expect("bench scene");
    for v in [Variant::Standard, Variant::People50, Variant::People200] {
        let (s, _) = variant_setup(standard.clone(), v, None, None);
        let mut world = World::build(&s).expect("world");
        for _ in 0..300 {
            world.step(s.sim.dt);
        }
        for red_only in [false, true] {
            let mut cam = Camera::new(&gpu, &s).expect("camera");
            cam.set_red_only(red_only);
            let how = if red_only { "red_only" } else { "whole" };
            c.bench_function(&format!("camera among people/{}/{how}", v.name()), |b| {
                b.iter(|| {
                    cam.submit(&gpu, &world).expect("submit");
                    cam.read_with(&gpu, |f| f.color.len()).expect("read")
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
