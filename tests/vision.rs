//! The red-target detector on rendered frames (llvmpipe in CI), against geometric ground
//! truth; and `followbot eval-vision` on a shipped scene. Never skipped: with no adapter these
//! fail with the adapter error.

use std::path::Path;
use std::process::Command;

use followbot::geom::Pose2;
use followbot::app::at_pose::{Which, render_at_pose};
#[path = "common/gpu.rs"]
mod gpu_common;
use followbot::scene::{self, SceneDef};
use followbot::vision::Detector;

fn scene(text: &str) -> SceneDef {
    scene::load_str(text, Path::new("test.ron")).expect("scene")
}

/// A scene with the person's axis `d` m from the camera at `bearing_deg` (left positive), the
/// robot at the origin facing +x; `obstacles` as RON.
fn person_at(d: f64, bearing_deg: f64, obstacles: &str) -> SceneDef {
    // The camera sits 0.2 m ahead of the base (CameraDef's default mount).
    let cam_x = followbot::scene::CameraDef::default().mount.x;
    let b = bearing_deg.to_radians();
    let (x, y) = (cam_x + d * b.cos(), d * b.sin());
    scene(&format!(
        "(name: \"t\", obstacles: [{obstacles}], human: (start: (x: {x}, y: {y})), controller: Script([]))"
    ))
}

#[test]
fn person_two_metres_away_at_twenty_degrees() {
    let s = person_at(2.0, 20.0, "");
    let view =
        render_at_pose(&s, Pose2::new(0.0, 0.0, 0.0), Which::Robot, gpu_common::gpu()).expect("render");
    let truth = view.truth.expect("the scene has a person");
    assert!(truth.visible);
    let det = Detector::new(&s.vision, &s.camera)
        .detect(&view.frame)
        .expect("the shirt is detected");
    let bearing_err = (det.bearing - truth.bearing).abs().to_degrees();
    let range_err = (det.range - truth.range).abs();
    eprintln!(
        "bearing {:.3} deg (truth {:.3}), range {:.4} m (truth {:.4}), centroid ({:.2}, {:.2}) vs ({:.2}, {:.2})",
        det.bearing.to_degrees(),
        truth.bearing.to_degrees(),
        det.range,
        truth.range,
        det.cx,
        det.cy,
        truth.cx,
        truth.cy
    );
    assert!(bearing_err < 1.0, "bearing error {bearing_err} deg");
    assert!(range_err < 0.03, "range error {range_err} m");
    // Left of the axis is positive (REP 103), and near 20 deg: the shirt's centroid is seen a
    // little off the axis's bearing because the camera is not on the person's axis line.
    assert!(det.bearing.to_degrees() > 15.0 && det.bearing.to_degrees() < 25.0);
    // The robot-frame position points the same way.
    assert!(det.y > 0.0 && det.x > 1.5);
}

#[test]
fn person_behind_a_wall_is_neither_detected_nor_visible() {
    let s = person_at(
        3.0,
        0.0,
        "Wall(from: (1.5, -2.0), to: (1.5, 2.0), height: 2.0)",
    );
    let view =
        render_at_pose(&s, Pose2::new(0.0, 0.0, 0.0), Which::Robot, gpu_common::gpu()).expect("render");
    let truth = view.truth.expect("the scene has a person");
    assert!(!truth.visible, "ground truth must say hidden");
    let det = Detector::new(&s.vision, &s.camera).detect(&view.frame);
    assert!(det.is_none(), "detected through a wall: {det:?}");
}

#[test]
fn eval_vision_on_the_default_scene() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(["eval-vision", "--json", "--duration", "20"])
        .arg(dir.join("scenes/default.ron"))
        .output()
        .expect("run followbot");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    eprintln!("{r}");
    let frames = r["frames"].as_u64().expect("frames");
    assert!(frames >= 290, "20 s at 15 Hz is 300 frames, got {frames}");
    let rate = r["detection_rate"].as_f64().expect("detection rate");
    assert!(rate >= 0.95, "detection rate {rate}");
    let median = r["centroid_error_px"]["median"]
        .as_f64()
        .expect("centroid error");
    assert!(median <= 1.5, "median centroid error {median} px");
    assert_eq!(r["false_positives"].as_u64(), Some(0));
}

/// A second red object in view (the paper assumed one): both blobs are reported, and the
/// target is the larger, the person's shirt (the tracking rule for comparable blobs is tested
/// on synthetic frames in src/vision/detector_tests.rs).
#[test]
fn red_distractor_is_reported_and_the_shirt_stays_the_target() {
    let s = person_at(
        2.0,
        0.0,
        "Box(center: (2.0, -1.8), size: (0.2, 0.2, 0.6), color: (0.8, 0.03, 0.03))",
    );
    let view =
        render_at_pose(&s, Pose2::new(0.0, 0.0, 0.0), Which::Robot, gpu_common::gpu()).expect("render");
    let truth = view.truth.expect("the scene has a person");
    let mut det = Detector::new(&s.vision, &s.camera);
    let d = det.detect(&view.frame).expect("a target");
    assert_eq!(det.blobs().len(), 2, "shirt and red box: {:?}", det.blobs());
    let (tx, ty) = (truth.cx, truth.cy);
    assert!(
        (d.cx - tx).hypot(d.cy - ty) < 3.0,
        "target at ({:.1}, {:.1}), shirt at ({tx:.1}, {ty:.1})",
        d.cx,
        d.cy
    );
    // The box is on the right (negative bearing) and smaller than the shirt.
    let index = det.target_index().expect("target index");
    let other = det.blobs()[1 - index];
    assert!(other.cx > d.cx && other.pixels < d.pixels, "{other:?}");
}
