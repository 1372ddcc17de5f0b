//! Faults in the middle of a run (issue 9): each ends the run with an error that says what
//! happened, and leaves whole output files with `metrics.json` saying so.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use followbot::scene::{self, SceneDef, VisionSource};
use followbot::sim::{FaultHooks, RunOptions, Sim};
#[path = "common/gpu.rs"]
mod gpu_common;


/// The default scene, cut to 6 s.
fn default_scene() -> SceneDef {
    let mut s =
        scene::load_str(scene::DEFAULT_SCENE, Path::new("default.ron")).expect("default scene");
    s.sim.duration = 6.0;
    s
}

/// Every row of trajectory.csv is whole: the header's 12 fields, and a final newline.
fn assert_whole_trajectory(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    assert!(text.ends_with('\n'), "last line is cut");
    let rows: Vec<&str> = text.lines().collect();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.split(',').count(), 12, "row {i} is not whole: {r}");
    }
    rows.len() - 1
}

fn metrics(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).expect("metrics"))
        .expect("metrics.json is valid JSON")
}

fn assert_no_temporary_files(dir: &Path) {
    let left: Vec<_> = std::fs::read_dir(dir)
        .expect("out")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

fn opts(dir: &Path, faults: FaultHooks) -> RunOptions {
    RunOptions {
        out: Some(dir.to_path_buf()),
        faults,
        ..RunOptions::default()
    }
}

/// Runs the default scene with `faults` into `dir`; the run must fail (`why` says why).
fn failed_run(dir: &Path, faults: FaultHooks, why: &str) -> followbot::Error {
    gpu_common::run(&default_scene(), &opts(dir, faults)).expect_err(why)
}

/// metrics.json records the run's error, containing `word`.
fn assert_error_recorded(dir: &Path, word: &str) -> serde_json::Value {
    let m = metrics(dir);
    assert!(m["error"].as_str().is_some_and(|e| e.contains(word)), "{m}");
    m
}

#[test]
fn non_finite_physics_stops_the_run_naming_the_body() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = default_scene();
    let o = opts(tmp.path(), FaultHooks::default());
    let mut sim = Sim::new(&scene, gpu_common::gpu_for(&scene, &o), &o).expect("sim");
    let stop = AtomicBool::new(false);
    for _ in 0..60 {
        sim.tick().expect("a healthy step");
    }
    let chassis = sim.world.robot.chassis;
    let body = sim.world.physics.bodies.get_mut(chassis).expect("chassis");
    // What a solver blow-up leaves behind: a position that is no number.
    body.set_translation(glam::Vec3::new(f32::NAN, 0.0, 0.1), true);
    let err = sim
        .run(&stop, |_, _| {})
        .expect_err("a NaN body must stop the run");
    let msg = err.to_string();
    assert!(
        msg.contains("robot chassis") && msg.contains("non-finite"),
        "{msg}"
    );
    let rows = assert_whole_trajectory(tmp.path());
    assert!(rows >= 30, "the first second is kept: {rows} rows");
    assert_error_recorded(tmp.path(), "robot chassis");
    assert_no_temporary_files(tmp.path());
}

#[test]
fn device_loss_is_a_clear_error_and_the_outputs_stay_valid() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let faults = FaultHooks {
        readback_fails_at: Some(20),
        ..FaultHooks::default()
    };
    let err = failed_run(tmp.path(), faults, "the lost device must end the run");
    assert!(matches!(err, followbot::Error::Gpu(_)), "{err:?}");
    assert!(err.to_string().contains("device lost"), "{err}");
    assert_whole_trajectory(tmp.path());
    let vision = std::fs::read_to_string(tmp.path().join("vision.csv")).expect("vision.csv");
    assert_eq!(
        vision.lines().count(),
        1 + 20,
        "the 20 frames read before the loss"
    );
    let m = assert_error_recorded(tmp.path(), "device lost");
    assert!(
        m["sim_seconds"]
            .as_f64()
            .is_some_and(|t| t > 1.0 && t < 2.0),
        "{m}"
    );
    assert_no_temporary_files(tmp.path());
}

#[test]
fn full_disk_names_the_file_and_leaves_no_partial_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let faults = FaultHooks {
        disk_bytes: Some(10_000),
        ..FaultHooks::default()
    };
    let err = failed_run(tmp.path(), faults, "the full disk must end the run");
    let msg = err.to_string();
    assert!(msg.contains("no space left"), "{msg}");
    assert!(msg.contains(&tmp.path().display().to_string()), "{msg}");
    assert_whole_trajectory(tmp.path());
    assert_error_recorded(tmp.path(), "no space");
    assert_no_temporary_files(tmp.path());
}

#[test]
fn an_output_folder_that_cannot_be_made_is_named() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // A folder under a plain file cannot be created, even by root.
    let file = tmp.path().join("plain");
    std::fs::write(&file, b"x").expect("write");
    let out = file.join("run");
    let o = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    let mut scene = default_scene();
    scene.sim.duration = 1.0;
    scene.vision.source = VisionSource::Oracle;
    let err = Sim::new(&scene, None, &o)
        .err()
        .expect("the folder cannot be made");
    assert!(
        err.to_string().contains(&out.display().to_string()),
        "{err}"
    );
}

/// Starts a long run, signals it after a second, and checks the clean stop.
fn interrupt_with(signal: &str) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("run");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(["run", "--quiet", "--duration", "3000", "--out"])
        .arg(&out)
        .arg(dir.join("scenes/default.ron"))
        .spawn()
        .expect("start followbot");
    // Wait until the run is under way (its folder exists), then a little more.
    let start = Instant::now();
    while !out.exists() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1000));
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "{signal}: {status:?}");
    let rows = assert_whole_trajectory(&out);
    assert!(rows > 10, "{rows} rows");
    let m = metrics(&out);
    assert_eq!(m["interrupted"], true, "{m}");
    assert!(
        m["sim_seconds"]
            .as_f64()
            .is_some_and(|t| t > 0.0 && t < 3000.0)
    );
    assert_no_temporary_files(&out);
}

#[test]
fn sigint_mid_run_leaves_whole_outputs() {
    interrupt_with("-INT");
}

#[test]
fn sigterm_mid_run_leaves_whole_outputs() {
    interrupt_with("-TERM");
}
