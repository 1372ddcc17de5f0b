//! Issue 17: every shipped scene with an `expect` section, with every avoidance strategy (the
//! dummy point, VFH+, the potential field), through `followbot::app::compare`'s runner: each must
//! pass its own bounds with no contact of any kind. The oracle runs all of them; the camera
//! runs the four new scenes (the paper's four already run with the camera in
//! `tests/scenarios.rs`, with the dummy point).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use followbot::app::GpuCache;
use followbot::app::compare::{self, CompareRow};
use followbot::render::Backend;
use followbot::scene::{AvoidanceDef, VisionSource, load_file};

const PAPER: [&str; 4] = ["follow_simple", "avoid_two_boxes", "maze", "lost_corner"];
const NEW: [&str; 4] = ["slalom_posts", "doorway", "corridor_turn", "head_on"];

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.ron"))
}

fn strategies() -> Vec<AvoidanceDef> {
    compare::parse_strategies("dummy,vfh,pf").expect("the three strategies")
}

fn run(name: &str, strategy: &AvoidanceDef, vision: VisionSource) -> CompareRow {
    run_for(name, strategy, vision, None)
}

fn run_for(
    name: &str,
    strategy: &AvoidanceDef,
    vision: VisionSource,
    duration: Option<f64>,
) -> CompareRow {
    let path = scene_path(name);
    let mut scene = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.expect.is_some(), "{name} has pass criteria");
    if let Some(d) = duration {
        scene.sim.duration = d;
    }
    // one GPU per run here: the test threads run in parallel
    let mut gpus = GpuCache::new(Backend::Auto);
    compare::run_one(
        &path,
        &scene,
        strategy,
        Some(vision),
        &mut gpus,
        None,
        &AtomicBool::new(false),
    )
}

/// The run passed its `expect`, and, checked here too, touched nothing and no one.
fn check(r: &CompareRow, vision: VisionSource) {
    let label = format!("{} with {} ({vision:?})", r.row.scene, r.strategy);
    let m = r
        .row
        .metrics
        .as_ref()
        .unwrap_or_else(|| panic!("{label}: {:?}", r.row.error_message()));
    let c = m.collisions;
    assert_eq!((c.obstacles, c.human), (0, 0), "{label}: contact");
    let v = m.verdict.as_ref().expect("a verdict");
    let failed: Vec<_> = v
        .failed
        .iter()
        .map(|f| {
            format!(
                "{}: {} (value {}, bound {})",
                f.criterion, f.reason, f.value, f.bound
            )
        })
        .collect();
    assert!(v.passed(), "{label}: {failed:?}");
}

#[test]
fn issue_17_every_scene_passes_with_every_strategy_oracle() {
    for name in PAPER.iter().chain(NEW.iter()) {
        for s in strategies() {
            check(&run(name, &s, VisionSource::Oracle), VisionSource::Oracle);
        }
    }
}

#[test]
fn issue_17_the_new_scenes_pass_with_every_strategy_camera() {
    for name in NEW {
        for s in strategies() {
            check(&run(name, &s, VisionSource::Camera), VisionSource::Camera);
        }
    }
}

/// The strategies really differ: VFH+ and the potential field steer (no dummy point) where
/// the dummy point places points, in the slalom.
#[test]
fn issue_17_strategies_steer_differently_in_the_slalom() {
    let rows: Vec<CompareRow> = strategies()
        .iter()
        .map(|s| run("slalom_posts", s, VisionSource::Oracle))
        .collect();
    let m: Vec<_> = rows
        .iter()
        .map(|r| r.row.metrics.clone().expect("metrics"))
        .collect();
    assert!(
        m[0].follower.dummy_points > 0,
        "the dummy point places points"
    );
    for (r, m) in rows.iter().zip(&m).skip(1) {
        assert_eq!(m.follower.dummy_points, 0, "{} places none", r.strategy);
        assert!(m.follower.avoid_count > 0, "{} avoids", r.strategy);
    }
    let paths: Vec<f64> = m.iter().map(|m| m.path_lengths.robot).collect();
    assert!(
        paths[0] != paths[1] && paths[1] != paths[2],
        "three different drives: {paths:?}"
    );
}

/// The doorway and the corridor's straight part: the posts and walls alongside never trigger
/// avoidance with the dummy point (the trigger is the swept path ahead). The corridor run is
/// cut at 6 s, before the robot reaches the turn, where the end wall is in the way.
#[test]
fn issue_17_walls_alongside_do_not_trigger_avoidance() {
    for (name, duration) in [("doorway", None), ("corridor_turn", Some(6.0))] {
        let r = run_for(
            name,
            &AvoidanceDef::DummyPoint,
            VisionSource::Oracle,
            duration,
        );
        let m = r.row.metrics.expect("metrics");
        assert_eq!(m.follower.avoid_count, 0, "{name}: the robot weaved");
        assert!(m.path_lengths.robot > 2.0, "{name}: it drove");
    }
}
