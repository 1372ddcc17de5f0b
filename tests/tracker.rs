//! The target tracker in closed loop with the camera (issue 16, "Which person"): the person
//! walks past and behind a red post of the shirt's size and colour, a look-alike the detector
//! cannot tell from the shirt by its pixels. Several people in one scene do not exist yet, so
//! the look-alike is a static red cylinder.
//!
//! What happens, on the rendered frames: the person walks 3 m ahead, turns left past the
//! post, which stands between the robot and the person's way, and walks back behind it. At
//! about 4.9 s the post and the shirt meet in the image and merge into one blob (its median
//! depth is the post's, far from the track: the tracker coasts); at about 9.4 s the post hides
//! the shirt altogether (ground truth: not visible). The tracker keeps track 1 through both
//! and the robot ends 1.2 m from the person. The old rule (the blob nearest the last target's
//! centroid in the image, `vision.tracker.enabled: false`) takes the merged blob and then the
//! post, and the robot stays by the post, 3.7 m from the person.

use std::path::Path;

use followbot::output::metrics::Metrics;
use followbot::scene;
use followbot::sim::RunOptions;

#[path = "common/gpu.rs"]
mod gpu_common;

/// The post: radius and colour of the shirt (`human.radius` 0.25 m, the default red), tall
/// enough (1.4 m) to hide the shirt from the camera (0.5 m up) across the way behind it.
const POST: (f64, f64) = (3.6, 1.2);

fn scene_text(tracker: bool) -> String {
    format!(
        r#"(
    name: "lookalike_post",
    sim: (duration: 20.0, seed: 1),
    obstacles: [
        Cylinder(center: ({}, {}), radius: 0.25, height: 1.4, color: (0.8, 0.03, 0.03)),
    ],
    vision: (tracker: (enabled: {tracker})),
    human: (
        start: (x: 1.5, y: 0.0),
        speed: 1.0,
        motion: Path([(x: 4.6, y: 0.0), (x: 4.6, y: 4.0), (x: 1.0, y: 4.0)]),
    ),
)"#,
        POST.0, POST.1
    )
}

/// Runs the scene with the camera; returns the metrics, events.jsonl's lines and the robot's
/// last ground-truth position.
fn run(tracker: bool) -> (Metrics, Vec<serde_json::Value>, (f64, f64)) {
    let s = scene::load_str(&scene_text(tracker), Path::new("lookalike_post.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = RunOptions {
        out: Some(dir.path().to_path_buf()),
        plot: false,
        ..RunOptions::default()
    };
    let m = gpu_common::run(&s, &opts).expect("run");
    assert_eq!(m.vision_source, "camera");
    let text = std::fs::read_to_string(dir.path().join("events.jsonl")).expect("events");
    let events = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let traj = std::fs::read_to_string(dir.path().join("trajectory.csv")).expect("trajectory");
    let last: Vec<f64> = traj
        .lines()
        .last()
        .expect("rows")
        .split(',')
        .take(3)
        .map(|v| v.parse().expect("a number"))
        .collect();
    (m, events, (last[1], last[2]))
}

fn track_kinds(events: &[serde_json::Value]) -> Vec<String> {
    events
        .iter()
        .filter(|e| e["event"] == "track")
        .map(|e| e["kind"].as_str().expect("a kind").to_string())
        .collect()
}

#[test]
fn issue_16_the_target_is_kept_past_and_behind_a_red_look_alike() {
    let (m, events, _) = run(true);
    let kinds = track_kinds(&events);
    eprintln!(
        "tracker: final distance {:?} m, {:?}, events {kinds:?}",
        m.final_distance, m.tracker
    );
    // The scene does what it is for: the shirt was hidden (ground truth) and the tracker
    // coasted and recovered.
    assert!(
        m.vision.visible < m.vision.frames,
        "the post never hid the shirt: {:?}",
        m.vision
    );
    assert!(
        m.tracker.coasts >= 1 && m.tracker.recoveries >= 1,
        "{:?}",
        m.tracker
    );
    // One identity all the way: no loss, no switch, in the metrics and in events.jsonl.
    assert_eq!(m.tracker.tracks, 1, "{:?}", m.tracker);
    assert_eq!(
        (m.tracker.switches, m.tracker.losses),
        (0, 0),
        "{:?}",
        m.tracker
    );
    assert!(
        !kinds.iter().any(|k| k == "switched" || k == "lost"),
        "{kinds:?}"
    );
    assert_eq!(kinds.first().map(String::as_str), Some("started"));
    // Ground truth: the robot ends at its follow distance from the person (1 m to the shirt,
    // 1.25 m centre to centre, +- 0.25 m as tests/follow.rs bounds it), without a collision.
    let d = m.final_distance.expect("a person");
    assert!((1.0..=1.5).contains(&d), "final distance {d} m");
    assert_eq!(m.collisions.obstacles + m.collisions.human, 0);
}

/// The same scene defeats the old image-space rule: it follows the post.
#[test]
fn issue_16_the_old_pixel_rule_is_taken_by_the_look_alike() {
    let (m, events, robot) = run(false);
    assert!(
        track_kinds(&events).is_empty(),
        "no tracker, no track events"
    );
    assert_eq!(m.tracker.tracks, 0);
    let d = m.final_distance.expect("a person");
    let post = (robot.0 - POST.0).hypot(robot.1 - POST.1);
    eprintln!("old rule: final distance {d:.2} m, robot {post:.2} m from the post");
    assert!(d > 2.5, "the old rule kept the person ({d} m)");
    assert!(post < 1.6, "the robot is not by the post ({post} m)");
}
