//! The controller seam: a controller registered in the library is picked by name from a scene
//! (`controller: Named("face_target")`, one file and one registry line), and a controller made
//! by the caller runs through the same loop (`Sim::set_controller`).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use followbot::control::{Controller, Observation, WheelCommand};
use followbot::scene;
use followbot::sim::{RunOptions, Sim};

#[path = "common/gpu.rs"]
mod gpu_common;

/// The person walks across in front of the robot, from its right to its left.
const CROSSING: &str = r#"(
    name: "crossing",
    sim: (duration: 8.0, seed: 3),
    robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
    human: (start: (x: 3.0, y: -2.0, yaw_deg: 90.0), speed: 0.6,
            motion: Path([(x: 3.0, y: 2.5)])),
    vision: (source: Oracle),
    controller: Named("face_target"),
)"#;

#[test]
fn a_named_controller_stands_and_turns_toward_the_person() {
    let s = scene::load_str(CROSSING, Path::new("crossing.ron")).expect("scene");
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = RunOptions {
        out: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    let m = gpu_common::run(&s, &opts).expect("run");
    // it never drove: the wheels' odometry says it turned in place
    assert!(m.path_lengths.robot_odometry < 0.02, "{:?}", m.path_lengths);
    let rows = std::fs::read_to_string(dir.path().join("trajectory.csv")).expect("trajectory");
    let farthest = rows
        .lines()
        .skip(1)
        .map(|r| {
            let f: Vec<f64> = r
                .split(',')
                .skip(1)
                .take(2)
                .map(|v| v.parse().unwrap())
                .collect();
            f[0].hypot(f[1])
        })
        .fold(0.0, f64::max);
    assert!(
        farthest < 0.05,
        "the base strayed {farthest} m from its start"
    );
    let last = rows.lines().last().expect("a row");
    let f: Vec<&str> = last.split(',').collect();
    let (x, y, yaw) = (
        f[1].parse::<f64>().unwrap(),
        f[2].parse::<f64>().unwrap(),
        f[3].parse::<f64>().unwrap(),
    );
    let (hx, hy) = (f[7].parse::<f64>().unwrap(), f[8].parse::<f64>().unwrap());
    let bearing = (hy - y).atan2(hx - x);
    let off = (bearing - yaw).sin().atan2((bearing - yaw).cos()).abs();
    assert!(
        off < 10f64.to_radians(),
        "facing {yaw} rad, person at {bearing} rad"
    );
    assert_eq!(f[11], "Follow", "its state once it has seen the person");
}

#[test]
fn an_unknown_controller_name_is_an_input_error_listing_the_known_ones() {
    let text = CROSSING.replace("face_target", "no_such_thing");
    let s = scene::load_str(&text, Path::new("crossing.ron")).expect("scene");
    let err = Sim::new(&s, None, &RunOptions::default())
        .err()
        .expect("an unknown controller");
    assert!(err.is_input_error(), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("no_such_thing") && msg.contains("face_target"),
        "{msg}"
    );
}

/// A controller written outside the library: drive straight at 0.3 m/s.
struct Creep;

impl Controller for Creep {
    fn update(&mut self, _obs: &Observation) -> WheelCommand {
        WheelCommand { v: 0.3, w: 0.0 }
    }
    fn state_name(&self) -> &'static str {
        "Creep"
    }
}

#[test]
fn a_caller_made_controller_runs_through_the_same_loop() {
    let mut s = scene::load_str(CROSSING, Path::new("crossing.ron")).expect("scene");
    s.human = None;
    s.sim.duration = 4.0;
    let mut sim = Sim::new(&s, None, &RunOptions::default()).expect("sim");
    sim.set_controller(Box::new(Creep));
    let m = sim.run(&AtomicBool::new(false), |_, _| {}).expect("run");
    assert!(
        (m.path_lengths.robot - 1.2).abs() < 0.15,
        "{:?}",
        m.path_lengths
    );
    assert!(
        m.state_seconds.contains_key("Creep"),
        "{:?}",
        m.state_seconds
    );
}
