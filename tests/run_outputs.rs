//! What `followbot run`, `scan` and `render` write, through the binary, as a user calls them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn followbot(args: &[&str]) -> Output {
    followbot_env(args, &[])
}

fn followbot_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("run followbot");
    assert!(
        out.status.success(),
        "followbot {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn default_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.ron")
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn a_short_run_writes_every_file_and_the_expected_frames() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("run");
    let scene = default_scene();
    followbot(&[
        "run",
        scene.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
        "--duration",
        "2",
        "--frames",
        "camera,overview",
        "--frame-every",
        "3",
        "--log",
        "scans",
        "--quiet",
    ]);
    // 2 s: 60 control ticks, 20 scans, 30 camera frames of which every 3rd is written.
    assert_eq!(lines(&out.join("trajectory.csv")).len(), 1 + 60);
    assert_eq!(lines(&out.join("scans.jsonl")).len(), 20);
    let vision = lines(&out.join("vision.csv"));
    assert_eq!(
        vision[0],
        "t,detected,cx,cy,pixels,bearing,range,gt_visible,gt_cx,gt_cy,gt_bearing,gt_range,person"
    );
    assert_eq!(vision.len(), 1 + 30);
    let mut frames: Vec<String> = std::fs::read_dir(out.join("frames"))
        .expect("frames/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    frames.sort();
    let mut want: Vec<String> = (0..10)
        .flat_map(|i| [format!("camera_{i:06}.png"), format!("overview_{i:06}.png")])
        .collect();
    want.sort();
    assert_eq!(frames, want);
    let png = image::open(out.join("frames/camera_000000.png")).expect("a PNG");
    assert_eq!((png.width(), png.height()), (320, 240));
    let scan: serde_json::Value =
        serde_json::from_str(&lines(&out.join("scans.jsonl"))[0]).expect("JSON line");
    assert_eq!(scan["ranges"].as_array().map(Vec::len), Some(683));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("metrics"))
            .expect("JSON");
    assert_eq!(m["interrupted"], false);
    assert!(m["adapter"].as_str().is_some());
    assert!(out.join("trajectory.png").exists());
    assert!(out.join("events.jsonl").exists());
    // Nothing temporary is left behind.
    let hidden: Vec<_> = std::fs::read_dir(&out)
        .expect("out")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
}

/// Same scene and seed, same bytes: also when Mesa's rasterizer runs on one thread
/// (`LP_NUM_THREADS=1`) instead of one per core, and the physics is single-threaded anyway.
#[test]
fn camera_runs_are_deterministic_across_runs_and_thread_counts() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = default_scene();
    let run = |name: &str, env: &[(&str, &str)]| {
        let out = tmp.path().join(name);
        followbot_env(
            &[
                "run",
                scene.to_str().expect("utf-8 path"),
                "--out",
                out.to_str().expect("utf-8 path"),
                "--duration",
                "6",
                "--quiet",
            ],
            env,
        );
        out
    };
    let a = run("a", &[]);
    for (name, env) in [("b", &[][..]), ("c", &[("LP_NUM_THREADS", "1")][..])] {
        let b = run(name, env);
        for f in ["trajectory.csv", "vision.csv", "events.jsonl"] {
            let (x, y) = (
                std::fs::read(a.join(f)).expect("a"),
                std::fs::read(b.join(f)).expect("b"),
            );
            assert!(x == y, "{f} differs between runs a and {name} ({env:?})");
        }
    }
}

#[test]
fn scan_prints_one_scan_as_json() {
    let scene = default_scene();
    let out = followbot(&[
        "scan",
        scene.to_str().expect("utf-8 path"),
        "--pose",
        "0,0,0",
    ]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    for key in [
        "angle_min",
        "angle_max",
        "angle_increment",
        "time_increment",
        "scan_time",
        "range_min",
        "range_max",
        "ranges",
        "origin",
    ] {
        assert!(j.get(key).is_some(), "no {key}");
    }
    let ranges = j["ranges"].as_array().expect("ranges");
    assert_eq!(ranges.len(), 683);
    // Behind the person and the boxes, most of the 240 deg sees nothing within 5 m...
    assert!(ranges.iter().any(|r| r.is_null()));
    // ...and the person 1.8 m ahead is hit by the central ray: 1.8 - 0.17 - 0.25 m.
    let mid = ranges[341].as_f64().expect("central ray hits the person");
    assert!((mid - 1.38).abs() < 0.01, "central range {mid}");
    let o = &j["origin"];
    assert!((o["x"].as_f64().unwrap_or(f64::NAN) - 0.17).abs() < 1e-6);
    assert!((o["z"].as_f64().unwrap_or(f64::NAN) - 0.3).abs() < 1e-6);
    assert!(o["yaw"].as_f64().unwrap_or(f64::NAN).abs() < 1e-6);
}

#[test]
fn render_writes_detection_and_ground_truth() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let f = tmp.path().join("F.png");
    let scene = default_scene();
    followbot(&[
        "render",
        scene.to_str().expect("utf-8 path"),
        "--pose",
        "0,0,-10",
        "--out",
        f.to_str().expect("utf-8 path"),
    ]);
    assert!(f.exists() && tmp.path().join("F_depth.png").exists());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("F.json")).expect("F.json"))
            .expect("JSON");
    let d = &j["detection"];
    let g = &j["ground_truth"];
    for key in ["cx", "cy", "pixels", "bearing", "range"] {
        assert!(d[key].is_number(), "detection.{key}: {d}");
    }
    for key in ["visible", "cx", "cy", "bearing", "range"] {
        assert!(!g[key].is_null(), "ground_truth.{key}: {g}");
    }
    assert_eq!(g["visible"], true);
    // The robot turned 10 deg right: the person straight ahead of the base is left of the axis.
    let (db, gb) = (
        d["bearing"].as_f64().unwrap_or(f64::NAN),
        g["bearing"].as_f64().unwrap_or(f64::NAN),
    );
    assert!(
        db > 0.1 && (db - gb).abs() < 1f64.to_radians(),
        "{db} vs {gb}"
    );
}

#[test]
fn bad_pose_is_an_input_error() {
    let scene = default_scene();
    let out = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(["scan", scene.to_str().expect("utf-8 path"), "--pose", "1,2"])
        .output()
        .expect("run followbot");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("X,Y,YAW_DEG"));
}

/// `suite` judges each scene with an `expect`, skips those without, reports a scene whose
/// criteria cannot be met as a failure (exit 1), and writes both summaries.
#[test]
fn suite_reports_an_unmeetable_expect_as_a_failure() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scenes = tmp.path().join("scenes");
    std::fs::create_dir(&scenes).expect("mkdir");
    let base = followbot::scene::DEFAULT_SCENE.replace("duration: 40.0", "duration: 8.0");
    let with = |name: &str, expect: &str| {
        base.replace("name: \"default\"", &format!("name: \"{name}\""))
            .replace(
                "    follower: (),",
                &format!("    follower: (),\n    expect: {expect},"),
            )
    };
    std::fs::write(
        scenes.join("a_good.ron"),
        with("good", "(max_collisions: 0, must_enter: [\"Follow\"])"),
    )
    .expect("write");
    std::fs::write(
        scenes.join("b_impossible.ron"),
        with("impossible", "(final_distance: (5.0, 6.0))"),
    )
    .expect("write");
    std::fs::write(scenes.join("c_no_expect.ron"), &base).expect("write");
    // A broken controller setting: a follow distance under the obstacle range.
    std::fs::write(
        scenes.join("d_broken.ron"),
        with("broken", "(max_collisions: 0)").replace(
            "    follower: (),",
            "    follower: (follow_distance: 0.2, obstacle_range: 0.5),",
        ),
    )
    .expect("write");
    let out = tmp.path().join("suite");
    let o = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(["suite", "--quiet", "--vision", "oracle", "--out"])
        .arg(&out)
        .arg(&scenes)
        .output()
        .expect("run followbot");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("good") && stdout.contains("impossible"),
        "{stdout}"
    );
    assert!(!stdout.contains("c_no_expect"), "{stdout}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(summary["all_passed"], false, "{summary}");
    let md = std::fs::read_to_string(out.join("summary.md")).expect("summary.md");
    assert!(md.contains("| impossible | fail |"), "{md}");
    assert!(md.contains("final_distance"), "{md}");
    assert!(md.contains("| good | pass |"), "{md}");
    // The broken scene is reported, by file name, as an error that names the setting.
    assert!(md.contains("| d_broken | error |"), "{md}");
    assert!(md.contains("follower.obstacle_range"), "{md}");
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("impossible/metrics.json")).expect("metrics"),
    )
    .expect("JSON");
    assert_eq!(m["verdict"]["outcome"], "fail");
    assert_eq!(m["verdict"]["failed"][0]["criterion"], "final_distance");
}

/// A robot driven into a box: the contact is counted once in metrics.json and logged in
/// events.jsonl with the obstacle's index and the robot's position.
#[test]
fn contacts_are_logged_as_events() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = tmp.path().join("bump.ron");
    std::fs::write(
        &scene,
        r#"(
            name: "bump",
            sim: (duration: 4.0),
            obstacles: [
                Cylinder(center: (-3.0, 3.0), radius: 0.3),
                Box(center: (1.5, 0.0), size: (0.6, 2.0, 1.0)),
            ],
            controller: Script([(duration: 4.0, v: 0.5, w: 0.0)]),
            vision: (source: Oracle),
        )"#,
    )
    .expect("write");
    let out = tmp.path().join("run");
    followbot(&[
        "run",
        scene.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
        "--quiet",
    ]);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("metrics"))
            .expect("JSON");
    assert_eq!(m["collisions"]["obstacles"], 1, "{}", m["collisions"]);
    let contacts: Vec<serde_json::Value> = lines(&out.join("events.jsonl"))
        .iter()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .filter(|e: &serde_json::Value| e["event"] == "contact")
        .collect();
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let c = &contacts[0];
    assert_eq!(c["with"], "obstacle");
    assert_eq!(c["obstacle"], 1);
    // The box's near face is at x = 1.2; the chassis front is about 0.19 m ahead of the base.
    let x = c["x"].as_f64().expect("x");
    assert!((0.8..1.1).contains(&x), "contact at x = {x}");
}
