//! Every bound of the scene validator, each met by a scene just past it (a named error with
//! the field and the value) and, where a scene just inside it is cheap, by one that loads.

use std::fmt::Write as _;
use std::path::Path;

use followbot::Error;
use followbot::scene::validate::{
    MAX_DURATION, MAX_FLOOR_SIDE, MAX_IMAGE_SIDE, MAX_LASER_STEPS, MAX_LIST, MAX_NAME_BYTES,
    MAX_OBSTACLES, MAX_STEPS,
};
use followbot::scene::{load::MAX_SCENE_BYTES, load_file, load_str};

fn load(text: &str) -> followbot::Result<followbot::scene::SceneDef> {
    load_str(text, Path::new("l.ron"))
}

/// Loads `text` and demands an `Error::Limit` (`limit`) or `Error::Invalid` on `field`
/// whose message holds each of `words`. Returns the rendered message.
fn expect(text: &str, limit: bool, field: &str, words: &[&str]) -> String {
    let Err(err) = load(text) else {
        panic!("{field}: loaded {}", &text[..text.len().min(300)])
    };
    let msg = err.to_string();
    let (f, m) = match (&err, limit) {
        (Error::Limit { field, message, .. }, true)
        | (Error::Invalid { field, message, .. }, false) => (field, message),
        _ => panic!(
            "wanted {} on {field}, got {msg}",
            if limit { "Limit" } else { "Invalid" }
        ),
    };
    assert_eq!(f, field, "{msg}");
    for w in words {
        assert!(m.contains(w), "{msg} lacks {w:?}");
    }
    msg
}

#[test]
fn image_sides() {
    let max = MAX_IMAGE_SIDE;
    for (sect, side) in [
        ("camera", "width"),
        ("camera", "height"),
        ("overview", "width"),
        ("overview", "height"),
    ] {
        let e = expect(
            &format!("(name: \"l\", {sect}: ({side}: {}))", max + 1),
            true,
            &format!("{sect}.{side}"),
            &[&format!("{} px, at most {max}", max + 1)],
        );
        assert!(e.starts_with("l.ron:1:"), "{e}");
        load(&format!("(name: \"l\", {sect}: ({side}: {max}))")).expect("largest side loads");
        expect(
            &format!("(name: \"l\", {sect}: ({side}: 0))"),
            false,
            &format!("{sect}.{side}"),
            &["got 0"],
        );
    }
}

#[test]
fn obstacle_count() {
    let scene = |n: usize| {
        let mut t = String::from("(name: \"l\", obstacles: [\n");
        for i in 0..n {
            let _ = writeln!(t, "Cylinder(center: ({}.0, 5.0), radius: 0.1),", i % 100);
        }
        t + "])"
    };
    load(&scene(MAX_OBSTACLES)).expect("the most obstacles load");
    expect(
        &scene(MAX_OBSTACLES + 1),
        true,
        "obstacles",
        &["10001 obstacles, at most 10000"],
    );
}

#[test]
fn duration_and_step_count() {
    expect(
        &format!("(name: \"l\", sim: (duration: {}))", MAX_DURATION + 1.0),
        true,
        "sim.duration",
        &["604801 s, at most 604800 s"],
    );
    // A week is allowed at the default step, but not at a step that makes it too many steps.
    load(&format!("(name: \"l\", sim: (duration: {MAX_DURATION}, dt: 0.01, control_hz: 25.0), camera: (rate_hz: 20.0))"))
        .expect("a week at 100 Hz");
    expect(
        &format!("(name: \"l\", sim: (duration: {MAX_DURATION}, dt: 0.001, control_hz: 25.0))"),
        true,
        "sim.duration",
        &["604800000 physics steps", &format!("at most {MAX_STEPS}")],
    );
    expect(
        "(name: \"l\", sim: (duration: 0.0))",
        false,
        "sim.duration",
        &["must be > 0, got 0"],
    );
}

#[test]
fn rates_above_the_physics_rate() {
    for field in ["laser.rate_hz", "camera.rate_hz", "sim.control_hz"] {
        let (sect, key) = field.split_once('.').expect("dotted");
        let e = expect(
            &format!("(name: \"l\", {sect}: ({key}: 120.0))"),
            true,
            field,
            &["120 Hz is above the physics rate of 60.000000 Hz"],
        );
        assert!(e.starts_with("l.ron:1:"), "{e}");
        load(&format!("(name: \"l\", {sect}: ({key}: 60.0))")).expect("the physics rate itself");
    }
}

#[test]
fn list_lengths() {
    let path = |n: usize| {
        let mut t = String::from("(name: \"l\", human: (start: (x: 2.0), motion: Path([");
        for i in 0..n {
            let _ = write!(t, "(x: {}.0, y: 1.0),", i % 7);
        }
        t + "])))"
    };
    expect(
        &path(MAX_LIST + 1),
        true,
        "human.motion",
        &["100001 waypoints, at most 100000"],
    );
    let script = |n: usize| {
        let mut t = String::from("(name: \"l\", controller: Script([");
        for _ in 0..n {
            t.push_str("(duration: 0.1),");
        }
        t + "]))"
    };
    load(&script(MAX_LIST)).expect("the longest script loads");
    expect(
        &script(MAX_LIST + 1),
        true,
        "controller",
        &["100001 steps, at most 100000"],
    );
}

#[test]
fn laser_steps_floor_side_and_name() {
    expect(
        &format!("(name: \"l\", laser: (steps: {}))", MAX_LASER_STEPS + 1),
        true,
        "laser.steps",
        &["100001 rays, at most 100000"],
    );
    load(&format!("(name: \"l\", laser: (steps: {MAX_LASER_STEPS}))")).expect("most rays");
    expect(
        "(name: \"l\", world: (floor: (size: (20.0, 10001.0))))",
        true,
        "world.floor.size[1]",
        &[&format!("10001 m, at most {MAX_FLOOR_SIDE} m")],
    );
    let long = "n".repeat(MAX_NAME_BYTES + 1);
    expect(
        &format!("(name: \"{long}\")"),
        true,
        "name",
        &["256 bytes, at most 255"],
    );
    load(&format!("(name: \"{}\")", &long[1..])).expect("the longest name");
    expect(
        "(name: \"a\u{7}b\")",
        false,
        "name",
        &["control characters", "'\\u{7}'"],
    );
}

#[test]
fn file_size() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("big.ron");
    let mut text = String::from("(name: \"big\")\n");
    text.push_str(&"//".repeat(MAX_SCENE_BYTES as usize / 2));
    std::fs::write(&p, &text).expect("write");
    let err = load_file(&p).expect_err("too big");
    assert!(
        matches!(&err, Error::Limit { field, .. } if field == "file size"),
        "{err}"
    );
    assert!(err.to_string().contains("at most 4194304"), "{err}");
    // Just under the limit it loads: the size alone is not the error.
    text.truncate(MAX_SCENE_BYTES as usize);
    std::fs::write(&p, &text).expect("write");
    load_file(&p).expect("a large comment is fine");
}

#[test]
fn human_path_must_move_or_pause() {
    let e = expect(
        "(name: \"l\", human: (start: (x: 2.0, y: 1.0), motion: Path([(x: 2.0, y: 1.0), (x: 2.0, y: 1.0)])))",
        false,
        "human.motion",
        &["no length and no pause"],
    );
    assert!(e.starts_with("l.ron:1:"), "{e}");
    expect(
        "(name: \"l\", human: (start: (x: 2.0), motion: Path([])))",
        false,
        "human.motion",
        &["at least one waypoint"],
    );
    // Standing still with a pause is a valid path; so is one that moves.
    load("(name: \"l\", human: (start: (x: 2.0), motion: Path([(x: 2.0, y: 0.0, pause: 1.0)])))")
        .expect("a pause");
    load("(name: \"l\", human: (start: (x: 2.0), motion: Path([(x: 2.0, y: 1e-3)])))")
        .expect("a millimetre");
}

#[test]
fn robot_must_not_start_inside_an_obstacle() {
    // The robot's footprint reaches 0.2675 m behind the axle and 0.1875 m ahead (chassis
    // 0.455 m long, centred 0.04 m behind), and 0.1905 m to each side.
    let cases = [
        ("Box(center: (0.5, 0.0), size: (0.7, 0.6, 1.0))", true),
        ("Box(center: (0.5, 0.0), size: (0.6, 0.6, 1.0))", false),
        // A small box 0.3 m ahead: square-on it clears the robot's front at 0.1875 m;
        // turned 45 deg, its corner reaches in.
        ("Box(center: (0.3, 0.0), size: (0.2, 0.2, 1.0))", false),
        (
            "Box(center: (0.3, 0.0), size: (0.2, 0.2, 1.0), yaw_deg: 45.0)",
            true,
        ),
        ("Cylinder(center: (0.0, 0.5), radius: 0.35)", true),
        ("Cylinder(center: (0.0, 0.5), radius: 0.3)", false),
        (
            "Wall(from: (-1.0, 0.25), to: (1.0, 0.25), thickness: 0.2)",
            true,
        ),
        (
            "Wall(from: (-1.0, 0.3), to: (1.0, 0.3), thickness: 0.2)",
            false,
        ),
        // A wall reaches half its thickness past its ends: this one ends at y = -0.25 and
        // reaches -0.15, inside the robot's side at -0.1905.
        (
            "Wall(from: (0.0, -1.0), to: (0.0, -0.25), thickness: 0.2)",
            true,
        ),
        (
            "Wall(from: (0.0, -1.0), to: (0.0, -0.4), thickness: 0.2)",
            false,
        ),
    ];
    for (obstacle, inside) in cases {
        let text = format!(
            "(name: \"l\", obstacles: [Cylinder(center: (5.0, 5.0)), {obstacle}], robot: (start: (x: 0.0)))"
        );
        if inside {
            let e = expect(&text, false, "robot.start", &["inside obstacles[1]"]);
            assert!(e.starts_with("l.ron:1:"), "{e}");
        } else {
            load(&text).unwrap_or_else(|e| panic!("{obstacle}: {e}"));
        }
    }
    // The footprint turns with the robot: the box 0.2 m behind the axle is inside the
    // robot's tail facing +x, and clear of its side facing +y.
    let behind = "Box(center: (-0.5, 0.0), size: (0.6, 0.4, 1.0))";
    load(&format!(
        "(name: \"l\", obstacles: [{behind}], robot: (start: (yaw_deg: 90.0)))"
    ))
    .expect("turned away");
    expect(
        &format!("(name: \"l\", obstacles: [{behind}], robot: (start: (yaw_deg: 0.0)))"),
        false,
        "robot.start",
        &["inside obstacles[0] (Box at (-0.5, 0))"],
    );
}

#[test]
fn person_must_not_start_inside_an_obstacle_or_the_robot() {
    let scene = |obstacle: &str, x: f64| {
        format!(
            "(name: \"l\", obstacles: [{obstacle}], human: (start: (x: {x}, y: 0.0), radius: 0.25))"
        )
    };
    let wall = "Wall(from: (3.0, -2.0), to: (3.0, 2.0), thickness: 0.1)";
    let e = expect(
        &scene(wall, 2.8),
        false,
        "human.start",
        &[
            "inside obstacles[0] (Wall from (3, -2) to (3, 2))",
            "human.radius = 0.25",
        ],
    );
    assert!(e.starts_with("l.ron:1:"), "{e}");
    load(&scene(wall, 2.7)).expect("touching the wall");
    let cyl = "Cylinder(center: (3.0, 0.0), radius: 0.5)";
    expect(
        &scene(cyl, 2.3),
        false,
        "human.start",
        &["inside obstacles[0] (Cylinder"],
    );
    load(&scene(cyl, 2.2)).expect("clear of the cylinder");
    let rotated = "Box(center: (3.0, 0.0), size: (1.0, 0.2, 1.0), yaw_deg: 90.0)";
    expect(
        &scene(rotated, 2.8),
        false,
        "human.start",
        &["inside obstacles[0] (Box"],
    );
    load(&scene(rotated, 2.5)).expect("clear of the turned box");
    // On the robot: the footprint's front edge is 0.1875 m ahead of the axle.
    expect(
        &scene("Cylinder(center: (5.0, 5.0))", 0.4),
        false,
        "human.start",
        &["on the robot"],
    );
    load(&scene("Cylinder(center: (5.0, 5.0))", 0.45)).expect("just ahead of the robot");
}

#[test]
fn robot_and_person_must_stay_on_the_floor() {
    let floor = "world: (floor: (size: (10.0, 6.0)))";
    // The robot off the floor would fall.
    let e = expect(
        &format!("(name: \"l\", {floor}, robot: (start: (x: 5.5, y: 0.0)))"),
        false,
        "robot.start",
        &["off the 10 x 6 m floor", "(5.5, 0)"],
    );
    assert!(e.starts_with("l.ron:1:"), "{e}");
    // The person's start, and a waypoint past the floor's edge.
    expect(
        &format!("(name: \"l\", {floor}, human: (start: (x: 0.0, y: -3.5)))"),
        false,
        "human.start",
        &["off the 10 x 6 m floor"],
    );
    expect(
        &format!(
            "(name: \"l\", {floor}, human: (start: (x: 2.0, y: 0.0), motion: Path([(x: 4.0, y: 0.0), (x: 4.0, y: 3.2)])))"
        ),
        false,
        "human.motion[1]",
        &["a waypoint at (4, 3.2)"],
    );
    // On the edge is still on the floor.
    load(&format!(
        "(name: \"l\", {floor}, human: (start: (x: 2.0, y: 0.0), motion: Path([(x: 5.0, y: 3.0)])))"
    ))
    .expect("a waypoint on the edge");
}
