//! Issue 14 (reliability), library side: each numbered defect, met by the scene or the
//! files that showed it. The command-line side is tests/issue14_cli.rs.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use followbot::Error;
use followbot::output::rundir::{LOCK_NAME, RunLock};
use followbot::scene::{self, SceneDef, VisionSource};
use followbot::sim::{RunOptions, Sim};
use followbot::world::World;

fn load(text: &str) -> followbot::Result<SceneDef> {
    scene::load_str(text, Path::new("i14.ron"))
}

/// `s` with the overrides `--duration duration --vision oracle` applied, as the binary does.
fn oracle(mut s: SceneDef, duration: f64) -> SceneDef {
    followbot::sim::Overrides {
        duration: Some(duration),
        vision: Some(VisionSource::Oracle),
        ..Default::default()
    }
    .apply(&mut s);
    s
}

/// The person walks from (0, 0) towards (6, 0) through `obstacle`, whose face is at x = 3:
/// returns how far they walked in 8 s (2.75 m when the face stops them). Such a path fails
/// validation (it leads through an obstacle), so the world is built and stepped directly.
fn walked_into(obstacle: &str) -> f64 {
    ended_at(obstacle).0
}

/// Where the person of [`walked_into`] ends, both coordinates.
fn ended_at(obstacle: &str) -> (f64, f64) {
    // The path runs through the obstacle, which validation refuses: it is set after loading.
    let mut s = load(&format!(
        "(name: \"w\", robot: (start: (x: -5.0, y: 0.0)), obstacles: [{obstacle}], \
         human: (start: (x: 0.0, y: 0.0), motion: Stand))"
    ))
    .expect("scene loads");
    if let Some(h) = s.human.as_mut() {
        h.motion = followbot::scene::MotionDef::Path(vec![followbot::scene::WaypointDef {
            x: 6.0,
            y: 0.0,
            pause: 0.0,
        }]);
    }
    let mut w = World::build(&s).expect("world");
    for _ in 0..480 {
        w.step(1.0 / 60.0);
    }
    w.human_position().expect("a person")
}

#[test]
fn issue14_wall_1e20_is_rejected_or_runs() {
    // It passed validation and panicked in parry's EPA while the world was built.
    let e = load("(name: \"w\", obstacles: [Wall(from: (3.0, -1e20), to: (3.0, 1e20), height: 1.0, thickness: 0.1)])")
        .expect_err("a wall of 2e20 m");
    assert!(matches!(e, Error::Invalid { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("obstacles[0].from[1] must be within ±10000 m"),
        "{e}"
    );
    let e = load("(name: \"w\", obstacles: [Box(center: (1e300, 0.0))])").expect_err("far box");
    assert!(e.to_string().contains("obstacles[0].center[0]"), "{e}");
    let e = load("(name: \"w\", obstacles: [Wall(from: (-6000.0, 3.0), to: (6000.0, 3.0))])")
        .expect_err("12 km wall");
    assert!(e.to_string().contains("must be <= 10000 m"), "{e}");
}

#[test]
fn issue14_ten_km_box_and_wall_stop_the_person() {
    // Before: a 10 km box let the person 0.7 m in, a 10 km wall let them through.
    for o in [
        "Box(center: (5003.0, 0.0), size: (10000.0, 10000.0, 1.0))",
        "Wall(from: (3.05, -4999.0), to: (3.05, 4999.0), height: 1.0, thickness: 0.1)",
        "Cylinder(center: (1003.0, 0.0), radius: 1000.0, height: 1.0)",
    ] {
        let w = walked_into(o);
        // The face is at x = 3: the person's axis stops 0.25 m before it (5 cm of tolerance).
        assert!((2.69..2.80).contains(&w), "{o}: walked {w}");
    }
    // A small box in the way: the person stops at it, then (issue 16: stuck walkers step
    // aside) slides round it, never into it.
    let (x, y) = ended_at("Box(center: (3.3, 0.0), size: (0.6, 0.6, 1.0))");
    let gap = ((x - 3.3).abs() - 0.3)
        .max(0.0)
        .hypot(((y).abs() - 0.3).max(0.0));
    assert!(gap >= 0.24, "ended at ({x}, {y}), {gap} m from the box");
}

#[test]
fn issue14_large_obstacles_are_seen_by_the_laser() {
    let s = load(
        "(name: \"l\", obstacles: [Wall(from: (2.05, -4999.0), to: (2.05, 4999.0), height: 1.0, thickness: 0.1)])",
    )
    .expect("scene");
    let (scan, origin) =
        followbot::app::at_pose::scan_at_pose(&s, followbot::geom::Pose2::new(0.0, 0.0, 0.0))
            .expect("scan");
    let mid = scan.ranges[scan.ranges.len() / 2];
    let want = 2.0 - origin.translation.x;
    assert!(
        (mid - want).abs() < 0.01,
        "straight ahead {mid}, want {want}"
    );
}

#[test]
fn issue14_duration_override_goes_through_the_limits() {
    let s = load("(name: \"d\")").expect("scene");
    let s = oracle(s, 1e12);
    let e = Sim::new(&s, None, &RunOptions::default())
        .err()
        .expect("1e12 s");
    assert!(
        matches!(
            e,
            Error::Arg {
                arg: "--duration",
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("sim.duration exceeds the limit"),
        "{e}"
    );
}

#[test]
fn issue14_yaw_1e300_is_rejected() {
    let e = load("(name: \"y\", robot: (start: (yaw_deg: 1e300)))").expect_err("yaw");
    assert!(
        e.to_string()
            .contains("robot.start.yaw_deg must be within ±3600 degrees"),
        "{e}"
    );
    let e = load("(name: \"y\", laser: (mount: (x: 1e30)))").expect_err("mount");
    assert!(e.to_string().contains("laser.mount.x"), "{e}");
}

#[test]
fn issue14_dev_zero_and_a_fifo_are_refused_without_blocking() {
    let e = scene::load_file(Path::new("/dev/zero")).expect_err("/dev/zero");
    assert!(e.is_input_error(), "{e}");
    assert!(e.to_string().contains("character device"), "{e}");
    let dir = tempfile::tempdir().expect("tmp");
    let fifo = dir.path().join("s.ron");
    let c = std::ffi::CString::new(fifo.to_str().expect("utf-8")).expect("path");
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
    let (tx, rx) = std::sync::mpsc::channel();
    let f = fifo.clone();
    std::thread::spawn(move || {
        let _ = tx.send(scene::load_file(&f).map(|_| ()).map_err(|e| e.to_string()));
    });
    let r = rx
        .recv_timeout(std::time::Duration::from_secs(10))
        .expect("load_file blocked on a FIFO with no writer");
    let e = r.expect_err("a FIFO");
    assert!(e.contains("FIFO"), "{e}");
    let e = scene::load_file(dir.path())
        .expect_err("a folder")
        .to_string();
    assert!(e.contains("folder"), "{e}");
}

fn run_into(dir: &Path, scans: bool) -> followbot::Result<followbot::output::metrics::Metrics> {
    let s = oracle(load("(name: \"r\")")?, 1.0);
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        log_scans: scans,
        plot: false,
        ..RunOptions::default()
    };
    Sim::new(&s, None, &opts)?.run(&AtomicBool::new(false), |_, _| {})
}

#[test]
fn issue14_a_planted_temporary_symlink_is_not_followed() {
    let dir = tempfile::tempdir().expect("tmp");
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "precious").expect("victim");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("out");
    for name in [
        "trajectory.csv",
        "events.jsonl",
        "vision.csv",
        "metrics.json",
    ] {
        std::os::unix::fs::symlink(&victim, out.join(format!(".{name}.tmp"))).expect("plant");
    }
    run_into(&out, false).expect("run");
    assert_eq!(
        std::fs::read_to_string(&victim).expect("victim"),
        "precious"
    );
    let t = std::fs::symlink_metadata(out.join("trajectory.csv")).expect("trajectory");
    assert!(t.is_file(), "trajectory.csv is not a plain file");
    // The exclusive create refuses any planted name, dangling symlinks included.
    let planted = dir.path().join("planted");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &planted).expect("plant");
    assert!(followbot::output::rundir::create_exclusive(&planted).is_err());
    assert!(!dir.path().join("nowhere").exists());
}

#[test]
fn issue14_a_second_run_into_one_folder_fails_naming_the_holder() {
    let dir = tempfile::tempdir().expect("tmp");
    let held = RunLock::acquire(dir.path()).expect("first lock");
    let e = run_into(dir.path(), false)
        .expect_err("second run")
        .to_string();
    assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
    assert!(e.contains("in use by another followbot run"), "{e}");
    drop(held);
    assert!(!dir.path().join(LOCK_NAME).exists(), "the lock is released");
    // A lock left by a dead process is taken over.
    let mut child = std::process::Command::new("true").spawn().expect("true");
    let dead = child.id();
    child.wait().expect("wait");
    std::fs::write(dir.path().join(LOCK_NAME), format!("{dead}\n")).expect("stale lock");
    let stale_tmp = dir.path().join(format!(".trajectory.csv.{dead}.0.tmp"));
    std::fs::write(&stale_tmp, "").expect("stale temporary");
    run_into(dir.path(), false).expect("run takes the stale lock over");
    assert!(!dir.path().join(LOCK_NAME).exists());
    assert!(
        !stale_tmp.exists(),
        "the dead run's temporary file is cleaned"
    );
}

#[test]
fn issue14_a_reused_folder_drops_the_earlier_runs_files() {
    let dir = tempfile::tempdir().expect("tmp");
    run_into(dir.path(), true).expect("run with scans");
    assert!(dir.path().join("scans.jsonl").exists());
    let frames = dir.path().join("frames");
    std::fs::create_dir(&frames).expect("frames");
    std::fs::write(frames.join("camera_000099.png"), "old").expect("old frame");
    run_into(dir.path(), false).expect("run without");
    assert!(
        !dir.path().join("scans.jsonl").exists(),
        "old scans.jsonl kept"
    );
    assert!(!frames.exists(), "old frames kept");
}

#[test]
fn issue14_a_close_time_write_error_is_in_metrics_json() {
    let dir = tempfile::tempdir().expect("tmp");
    // trajectory.csv cannot be renamed into place over a folder that holds a file.
    std::fs::create_dir_all(dir.path().join("trajectory.csv/x")).expect("blocker");
    let e = run_into(dir.path(), false).expect_err("close fails");
    assert!(e.to_string().contains("trajectory.csv"), "{e}");
    let m: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("metrics.json")).expect("metrics.json"),
    )
    .expect("json");
    let err = m["error"].as_str().expect("error is set");
    assert!(err.contains("trajectory.csv"), "{err}");
}

/// The robot's start with a box `gap` metres in front of its footprint.
fn robot_before_box(gap: f64) -> SceneDef {
    let probe = "(name: \"c\", obstacles: [Box(center: (2.0, 0.0), size: (0.6, 0.6, 1.0))], controller: Script([(duration: 2.0, v: 0.0, w: 0.0)]))";
    let s = load(probe).expect("probe");
    let c = World::build(&s)
        .expect("world")
        .robot_clearance()
        .expect("clearance");
    let x = 2.0 - (c - gap);
    load(&probe.replace("center: (2.0, 0.0)", &format!("center: ({x}, 0.0)"))).expect("scene")
}

#[test]
fn issue14_a_robot_2cm_from_a_box_counts_no_collision() {
    for gap in [0.02, 0.0] {
        let s = oracle(robot_before_box(gap), 2.0);
        let sim = Sim::new(&s, None, &RunOptions::default()).expect("sim");
        let m = sim.run(&AtomicBool::new(false), |_, _| {}).expect("run");
        assert_eq!(
            m.collisions.obstacles, 0,
            "gap {gap}: {:?}",
            m.min_clearance
        );
    }
    // Driving into it still counts.
    let mut s = robot_before_box(0.3);
    s.controller = followbot::scene::ControllerDef::Script(vec![followbot::scene::ScriptStepDef {
        duration: 3.0,
        v: 0.5,
        w: 0.0,
    }]);
    let s = oracle(s, 3.0);
    let m = Sim::new(&s, None, &RunOptions::default())
        .expect("sim")
        .run(&AtomicBool::new(false), |_, _| {})
        .expect("run");
    assert_eq!(m.collisions.obstacles, 1);
}

#[test]
fn issue14_a_path_through_an_obstacle_is_rejected() {
    // Before, it was accepted and the person stalled against the box for the whole run.
    let text = "(name: \"p\", robot: (start: (x: -3.0, y: 0.0)), obstacles: [Box(center: (3.0, 0.0), size: (1.0, 1.0, 1.0))], human: (start: (x: 0.0, y: 0.0), motion: Path([WP])))";
    let e = load(&text.replace("WP", "(x: 6.0, y: 0.0)")).expect_err("through the box");
    assert!(matches!(e, Error::Invalid { .. }), "{e}");
    assert!(
        e.to_string().contains("human.motion[0]") && e.to_string().contains("obstacles[0]"),
        "{e}"
    );
    // Round it, and past it brushing the body: accepted.
    load(&text.replace("WP", "(x: 3.0, y: 2.0), (x: 6.0, y: 0.0)")).expect("round the box");
    load(&text.replace("WP", "(x: 0.0, y: 0.6), (x: 6.0, y: 0.6)"))
        .expect("the body brushes the box");
}
