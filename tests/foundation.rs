//! Foundation: calibration of the drive and odometry, the walking person, determinism.

use std::path::Path;

use followbot::scene::SceneDef;
use followbot::scene::load_str;
use followbot::sim::{RunOptions, Sim};
#[path = "common/gpu.rs"]
mod gpu_common;
use gpu_common::gpu_for;

/// A calibration scene: a timed script on a wide floor (the oracle: nothing here needs the
/// camera).
fn scripted(steps: &str, duration: f64) -> SceneDef {
    let text = format!(
        "(name: \"calib\", sim: (duration: {duration}), world: (floor: (size: (30.0, 30.0))), vision: (source: Oracle), controller: Script([{steps}]))"
    );
    load_str(&text, Path::new("calib.ron")).expect("calibration scene")
}

fn run_to_end(sim: &mut Sim) {
    while !sim.done() {
        sim.tick().expect("tick");
    }
}

#[test]
fn straight_line_calibration() {
    // v = 0.5 m/s for 4 s, then stand for 1 s to settle.
    let scene = scripted("(duration: 4.0, v: 0.5, w: 0.0)", 5.0);
    let mut sim = Sim::new(&scene, None, &RunOptions::default()).expect("sim");
    run_to_end(&mut sim);
    let truth = sim.world.robot_pose();
    let dist = truth.x.hypot(truth.y);
    assert!(
        (dist - 2.0).abs() <= 0.1,
        "ground truth moved {dist} m, want 2.0 ± 5 %"
    );
    let odom = sim.odometry.pose();
    let odist = odom.x.hypot(odom.y);
    assert!(
        (odist - dist).abs() <= 0.02 * dist,
        "odometry {odist} m vs ground truth {dist} m: more than 2 % apart"
    );
    assert!(truth.yaw.abs() < 0.05, "drifted in heading: {}", truth.yaw);
}

#[test]
fn turn_in_place_calibration() {
    // w = 1 rad/s for 4 s turns 4 rad; unwrap the heading over the run.
    let scene = scripted("(duration: 4.0, v: 0.0, w: 1.0)", 5.0);
    let mut sim = Sim::new(&scene, None, &RunOptions::default()).expect("sim");
    let mut total = 0.0;
    let mut last = sim.world.robot_pose().yaw;
    let mut last_odom = sim.odometry.pose().yaw;
    let mut total_odom = 0.0;
    while !sim.done() {
        sim.tick().expect("tick");
        let y = sim.world.robot_pose().yaw;
        total += followbot::geom::wrap_angle(y - last);
        last = y;
        let yo = sim.odometry.pose().yaw;
        total_odom += followbot::geom::wrap_angle(yo - last_odom);
        last_odom = yo;
    }
    assert!(
        (total - 4.0).abs() <= 0.2,
        "turned {total} rad, want 4 ± 5 %"
    );
    assert!(
        (total_odom - total).abs() <= 0.08 * total,
        "odometry turned {total_odom} rad vs {total}"
    );
    let p = sim.world.robot_pose();
    assert!(
        p.x.hypot(p.y) < 0.05,
        "turning in place moved the base {} m",
        p.x.hypot(p.y)
    );
}

#[test]
fn person_slides_along_wall_and_reaches_last_waypoint() {
    // The path's middle leg runs into a wall standing across it; the person must slide along
    // the wall (never closer than radius - 1 cm) and still reach the last waypoint.
    let text = r#"(
        name: "wall_walk",
        sim: (duration: 25.0),
        obstacles: [ Wall(from: (3.0, -2.0), to: (3.0, 0.6), height: 2.0, thickness: 0.1) ],
        robot: (start: (x: -6.0, y: -6.0)),
        human: (
            start: (x: 0.0, y: 0.0), radius: 0.25, speed: 1.0,
            motion: Path([(x: 2.0, y: 0.3), (x: 2.6, y: 0.9), (x: 5.0, y: 0.9), (x: 6.0, y: 0.0)]),
        ),
        controller: Script([]),
    )"#;
    let scene = load_str(text, Path::new("wall.ron")).expect("scene");
    let opts = RunOptions::default();
    let mut sim = Sim::new(&scene, gpu_for(&scene, &opts), &opts).expect("sim");
    let wall_x = 3.0;
    let half_t = 0.05;
    let r = 0.25;
    let mut min_gap = f64::INFINITY;
    while !sim.done() {
        sim.tick().expect("tick");
        let (x, y) = sim.world.human_position().expect("person");
        // Distance from the axis to the wall slab (x in [2.95, 3.05], y in [-2.05, 0.65]).
        let dx = ((x - wall_x).abs() - half_t).max(0.0);
        let dy = if y > 0.65 {
            y - 0.65
        } else if y < -2.05 {
            -2.05 - y
        } else {
            0.0
        };
        min_gap = min_gap.min(dx.hypot(dy));
    }
    assert!(
        min_gap >= r - 0.01,
        "person came within {min_gap} m of the wall (radius {r})"
    );
    let (x, y) = sim.world.human_position().expect("person");
    assert!(
        (x - 6.0).hypot(y) < 0.05,
        "person ended at ({x}, {y}), not at the last waypoint"
    );
    assert!(sim.world.human().is_some_and(|h| h.finished()));
}

#[test]
fn person_is_blocked_by_wall_across_path() {
    // A waypoint behind a long wall: the person slides but never passes through.
    let text = r#"(
        name: "blocked",
        sim: (duration: 8.0),
        obstacles: [ Wall(from: (2.0, -5.0), to: (2.0, 5.0)) ],
        robot: (start: (x: -6.0, y: -6.0)),
        human: (start: (x: 0.0, y: 0.0), motion: Stand),
        controller: Script([]),
    )"#;
    // A Path through a wall fails validation since issue 14: it is set after loading, and
    // the world is stepped directly (the Sim validates its scene).
    let mut scene = load_str(text, Path::new("blocked.ron")).expect("scene");
    if let Some(h) = scene.human.as_mut() {
        h.motion = followbot::scene::MotionDef::Path(vec![followbot::scene::WaypointDef {
            x: 4.0,
            y: 0.5,
            pause: 0.0,
        }]);
    }
    let mut world = followbot::world::World::build(&scene).expect("world");
    for _ in 0..480 {
        world.step(scene.sim.dt);
        let (x, _) = world.human_position().expect("person");
        assert!(
            x <= 2.0 - 0.05 - 0.25 + 0.01,
            "person passed into the wall: x = {x}"
        );
    }
}

#[test]
fn same_scene_and_seed_give_identical_trajectory() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut outputs = Vec::new();
    for run in 0..2 {
        let out = dir.path().join(format!("run{run}"));
        let mut scene =
            load_str(followbot::scene::DEFAULT_SCENE, Path::new("default.ron")).expect("default");
        scene.sim.duration = 6.0;
        let opts = RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        };
        gpu_common::run(&scene, &opts).expect("run");
        outputs.push(std::fs::read(out.join("trajectory.csv")).expect("trajectory.csv"));
    }
    assert!(outputs[0].len() > 1000, "trajectory too short");
    assert_eq!(
        outputs[0], outputs[1],
        "two runs of one scene and seed differ"
    );
}
