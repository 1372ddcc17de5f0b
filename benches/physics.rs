//! One physics step (robot on jointed wheels driving, person walking) in a 40-obstacle scene.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use followbot::control::WheelCommand;
use followbot::scene::load_str;
use followbot::world::World;

/// A 20 m x 20 m floor with 40 boxes on a jittered grid, away from the robot's lane.
pub fn forty_box_scene() -> String {
    let mut obstacles = String::new();
    for i in 0..40 {
        let gx = (i % 8) as f64 * 2.4 - 8.4;
        let gy = (i / 8) as f64 * 3.6 - 7.2 + if i % 2 == 0 { 0.4 } else { -0.4 };
        let gy = if gy.abs() < 1.0 { gy + 1.8 } else { gy };
        obstacles.push_str(&format!(
            "Box(center: ({gx:.2}, {gy:.2}), size: ({:.2}, {:.2}, 1.0), yaw_deg: {}),\n",
            0.4 + (i % 3) as f64 * 0.2,
            0.4 + (i % 5) as f64 * 0.1,
            (i * 17) % 90
        ));
    }
    format!(
        "(name: \"bench40\", obstacles: [{obstacles}], robot: (start: (x: -8.0, y: 0.0)),
          human: (start: (x: -6.5, y: 0.0), motion: Path([(x: 8.0, y: 0.0), (x: -8.0, y: 0.0)])))"
    )
}

fn physics_step(c: &mut Criterion) {
    let scene = load_str(&forty_box_scene(), Path::new("bench40.ron")).expect("bench scene");
    let mut world = World::build(&scene).expect("world");
    let dt = scene.sim.dt;
    let cmd = WheelCommand { v: 0.6, w: 0.1 };
    // Settle, and get moving.
    for _ in 0..60 {
        world.robot.apply(&mut world.physics, cmd);
        world.step(dt);
    }
    c.bench_function("physics_step_40_obstacles", |b| {
        b.iter(|| {
            world.robot.apply(&mut world.physics, cmd);
            world.step(dt);
        })
    });
}

criterion_group!(benches, physics_step);
criterion_main!(benches);
