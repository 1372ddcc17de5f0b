//! Every shipped scene loads; broken scene files give located errors and exit code 2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_followbot"))
}

fn shipped_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenes/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_scene_validates() {
    let scenes = shipped_scenes();
    assert!(!scenes.is_empty());
    for s in &scenes {
        followbot::scene::load_file(s).unwrap_or_else(|e| panic!("{e}"));
    }
    let out = bin()
        .arg("validate")
        .args(&scenes)
        .output()
        .expect("run followbot");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Writes `text` to a temporary scene file and runs `followbot validate` on it.
fn validate_text(text: &[u8]) -> (i32, String) {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("broken.ron");
    std::fs::write(&p, text).expect("write");
    let out = bin()
        .arg("validate")
        .arg(&p)
        .output()
        .expect("run followbot");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn syntax_error_reports_path_line_col() {
    let (code, err) = validate_text(b"(\n  name: \"x\",\n  robot: (start: (x: 1.0 y: 2.0)),\n)");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("broken.ron:3:"), "{err}");
}

#[test]
fn unknown_field_names_field_and_expected_ones() {
    let (code, err) = validate_text(b"(name: \"x\", laser: (range_maxx: 4.0))");
    assert_eq!(code, 2);
    assert!(
        err.contains("range_maxx") && err.contains("range_max"),
        "{err}"
    );
}

#[test]
fn out_of_range_names_field_value_and_bound() {
    let (code, err) = validate_text(b"(\n name: \"x\",\n robot: (wheel_radius: -0.1),\n)");
    assert_eq!(code, 2);
    assert!(err.contains("broken.ron:3:"), "{err}");
    assert!(
        err.contains("robot.wheel_radius must be > 0, got -0.1"),
        "{err}"
    );
}

#[test]
fn nan_and_infinity_are_rejected() {
    let (code, err) = validate_text(b"(name: \"x\", human: (speed: NaN))");
    assert_eq!(code, 2);
    assert!(
        err.contains("human.speed must be a finite number, got NaN"),
        "{err}"
    );
    let (code, err) = validate_text(b"(name: \"x\", camera: (far: inf))");
    assert_eq!(code, 2);
    assert!(err.contains("camera.far must be a finite number"), "{err}");
}

#[test]
fn empty_truncated_and_binary_files_fail_cleanly() {
    let default = followbot::scene::DEFAULT_SCENE.as_bytes();
    let mut cases: Vec<Vec<u8>> = vec![
        Vec::new(),
        b"   \n".to_vec(),
        vec![0xff, 0xfe, 0x00, 0x41],
        b"(name: \"x\", obstacles: [Box(center: (1.0, 2.0)), ".to_vec(),
    ];
    // Every truncation of the default scene at 97-byte intervals.
    for cut in (1..default.len()).step_by(97) {
        cases.push(default[..cut].to_vec());
    }
    for c in cases {
        let (code, err) = validate_text(&c);
        assert_eq!(code, 2, "input {:?}: {err}", String::from_utf8_lossy(&c));
        assert!(err.contains("broken.ron"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let out = bin()
        .args(["validate", "/nonexistent/scene.ron"])
        .output()
        .expect("run followbot");
    assert_ne!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/scene.ron"));
}

#[test]
fn run_writes_outputs_and_metrics() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = bin()
        .args(["run", "--quiet", "--duration", "2", "--out"])
        .arg(dir.path())
        .output()
        .expect("run followbot");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).expect("trajectory.csv");
    assert!(
        csv.starts_with("t,x,y,yaw,odom_x,odom_y,odom_yaw,human_x,human_y,cmd_v,cmd_w,state\n")
    );
    // 2 s at the default 30 Hz control rate.
    assert_eq!(csv.lines().count(), 1 + 60);
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("metrics.json")).expect("metrics"))
            .expect("metrics.json parses");
    for key in [
        "sim_seconds",
        "wall_seconds",
        "real_time_factor",
        "steps",
        "collisions",
        "path_lengths",
        "interrupted",
    ] {
        assert!(m.get(key).is_some(), "metrics.json lacks {key}");
    }
    assert_eq!(m["steps"], 120);
    assert_eq!(m["interrupted"], false);
    assert!(m["collisions"]["obstacles"].is_u64() && m["collisions"]["human"].is_u64());
    // No temporary files are left behind.
    for e in std::fs::read_dir(dir.path()).expect("read dir") {
        let name = e.expect("entry").file_name();
        assert!(!name.to_string_lossy().ends_with(".tmp"), "left {name:?}");
    }
}

#[test]
fn bad_duration_argument_is_input_error() {
    let out = bin()
        .args(["run", "--quiet", "--duration", "-1"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--duration"));
}
