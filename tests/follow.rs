//! The follower in closed loop with the real camera path (issue 6): rendered frames, the red
//! detector, the laser and the physics.

use std::path::Path;

use followbot::scene::{self, VisionSource};
use followbot::sim::RunOptions;
#[path = "common/gpu.rs"]
mod gpu_common;

/// The person starts 1.5 m ahead and walks 6 m straight away, then stops.
///
/// The bounds are the shipped scenes' (scenes/follow_simple.ron): `final_distance` is measured
/// centre to centre from ground truth, while the follower keeps its 1 m to the camera's
/// estimate, the near surface of the shirt (0.25 m body radius); a robot at rest 1 m from the
/// person stands 1.25 m from their centre, and (1.0, 1.5) is that +- 0.25 m. A robot 0.45 m
/// from the shirt (0.7 m centre to centre) fails.
const WALK_AWAY: &str = r#"(
    name: "walk_away",
    sim: (duration: 16.0, seed: 3),
    human: (
        start: (x: 1.5, y: 0.0),
        speed: 0.8,
        motion: Path([(x: 7.5, y: 0.0)]),
    ),
    expect: (
        max_collisions: 0,
        final_distance: (1.0, 1.5),
    ),
)"#;

/// Checks the final distance against the scene's own bounds, and those bounds against the
/// definition above: the follow distance plus the body radius, +- 0.25 m.
fn assert_final_distance(m: &followbot::output::metrics::Metrics) {
    let s = scene::load_str(WALK_AWAY, Path::new("walk_away.ron")).expect("scene");
    let [lo, hi] = s
        .expect
        .as_ref()
        .and_then(|e| e.final_distance)
        .expect("the scene bounds the final distance");
    let person = s.human.as_ref().expect("a person");
    let centre = s.follower.follow_distance + person.radius;
    assert!(
        (lo - (centre - 0.25)).abs() < 1e-12 && (hi - (centre + 0.25)).abs() < 1e-12,
        "bounds [{lo}, {hi}] are not {centre} +- 0.25 m"
    );
    let d = m.final_distance.expect("distance");
    eprintln!(
        "final distance {d:.3} m (centre to centre), collisions {:?}",
        m.collisions
    );
    assert!(
        (lo..=hi).contains(&d),
        "final distance {d} m, not in [{lo}, {hi}]"
    );
    let v = m.verdict.as_ref().expect("the scene has an expect section");
    assert!(v.passed(), "{:?}", v.failed);
}

fn run(source: VisionSource) -> (followbot::output::metrics::Metrics, tempfile::TempDir) {
    let mut s = scene::load_str(WALK_AWAY, Path::new("walk_away.ron")).expect("scene");
    s.vision.source = source;
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = RunOptions {
        out: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    let m = gpu_common::run(&s, &opts).expect("run");
    (m, dir)
}

#[test]
fn issue_6_person_walking_away_is_followed_to_one_metre() {
    let (m, dir) = run(VisionSource::Camera);
    assert_eq!(m.vision_source, "camera");
    assert!(m.adapter.is_some(), "the camera path must render");
    assert_final_distance(&m);
    assert_eq!(m.collisions.obstacles + m.collisions.human, 0);
    // The person walked the whole 6 m.
    assert!(
        (m.path_lengths.human - 6.0).abs() < 0.1,
        "{:?}",
        m.path_lengths
    );
    // The robot followed and never drove into the person's personal space.
    let f = m.following.expect("following stats");
    assert!(f.min > 0.5, "closest approach {} m", f.min);
    assert!(m.state_seconds.get("Follow").copied().unwrap_or(0.0) > 10.0);
    // The first transition is Search -> Follow, with its reason, in events.jsonl (the
    // tracker's first track starts a frame before it: issue 16).
    let events = std::fs::read_to_string(dir.path().join("events.jsonl")).expect("events");
    let first: serde_json::Value = events
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("JSON line"))
        .find(|e| e["event"] != "track")
        .expect("an event");
    assert_eq!(first["event"], "state");
    assert_eq!(first["from"], "Search");
    assert_eq!(first["to"], "Follow");
    assert!(first["reason"].as_str().is_some_and(|r| !r.is_empty()));
}

#[test]
fn same_walk_with_the_oracle() {
    let (m, _dir) = run(VisionSource::Oracle);
    assert_eq!(m.adapter, None, "the oracle renders nothing");
    assert_final_distance(&m);
    assert_eq!(m.collisions.obstacles + m.collisions.human, 0);
}
