//! The paper's four experiments (section IV) as shipped scenes, run through the library with
//! the camera and with the oracle: each must show its figure's behaviour (the states entered,
//! in order, with the logged causes; dummy points) and meet its own `expect` bounds.

use std::path::{Path, PathBuf};

use followbot::output::metrics::Metrics;
use followbot::scene::{SceneDef, VisionSource, load_file, load_str};
use followbot::sim::RunOptions;
#[path = "common/gpu.rs"]
mod gpu_common;

use serde_json::Value;

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.ron"))
}

/// What a run left: its metrics and the follower's events from `events.jsonl`.
struct Run {
    label: String,
    m: Metrics,
    events: Vec<Value>,
}

impl Run {
    /// The state transitions (from, to, cause kind, t) in order: the `cause` key of
    /// events.jsonl, not the wording of `reason`.
    fn transitions(&self) -> Vec<(String, String, String, f64)> {
        self.events
            .iter()
            .filter(|e| e["event"] == "state")
            .map(|e| {
                (
                    e["from"].as_str().unwrap_or_default().to_string(),
                    e["to"].as_str().unwrap_or_default().to_string(),
                    e["cause"].as_str().unwrap_or_default().to_string(),
                    e["t"].as_f64().unwrap_or(f64::NAN),
                )
            })
            .collect()
    }

    fn dummy_points(&self) -> usize {
        self.events
            .iter()
            .filter(|e| e["event"] == "dummy_point")
            .count()
    }

    /// The first transition `from -> to` at or after `after` s whose cause is `cause`.
    fn find(&self, from: &str, to: &str, cause: &str, after: f64) -> Option<f64> {
        self.transitions()
            .into_iter()
            .find(|(f, t, c, at)| f == from && t == to && c == cause && *at >= after)
            .map(|x| x.3)
    }

    /// A readable account of the run for failure messages.
    fn story(&self) -> String {
        let mut s = format!(
            "{}: collisions {:?}, final distance {:?}, min clearance {:?}, states {:?}\n",
            self.label,
            self.m.collisions,
            self.m.final_distance,
            self.m.min_clearance,
            self.m.state_seconds
        );
        if let Some(v) = &self.m.verdict {
            s.push_str(&format!("  verdict {}\n", v.outcome.name()));
            for f in &v.failed {
                s.push_str(&format!(
                    "    failed {}: {} (value {}, bound {})\n",
                    f.criterion, f.reason, f.value, f.bound
                ));
            }
        }
        for (f, t, r, at) in self.transitions() {
            s.push_str(&format!("  {at:.2} s {f} -> {t}: {r}\n"));
        }
        s
    }
}

fn run(mut scene: SceneDef, vision: VisionSource) -> Run {
    scene.vision.source = vision;
    let dir = tempfile::tempdir().expect("tempdir");
    let label = format!("{} ({vision:?})", scene.name);
    let opts = RunOptions {
        out: Some(dir.path().to_path_buf()),
        plot: false,
        ..RunOptions::default()
    };
    let m = gpu_common::run(&scene, &opts).unwrap_or_else(|e| panic!("{label}: {e}"));
    let events = std::fs::read_to_string(dir.path().join("events.jsonl"))
        .expect("events.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("an event is JSON"))
        .collect();
    Run { label, m, events }
}

/// Runs a shipped scene with both vision sources and checks what every scene must do: a pass
/// verdict against its own `expect`, and, checked here too so that a verdict bug cannot hide
/// a failure, no contact, the bounds on clearance and final distance, every `must_enter` state.
fn run_both(name: &str) -> Vec<Run> {
    let scene = load_file(&scene_path(name)).unwrap_or_else(|e| panic!("{e}"));
    let expect = scene
        .expect
        .clone()
        .expect("a paper scene has an expect section");
    [VisionSource::Camera, VisionSource::Oracle]
        .into_iter()
        .map(|v| {
            let r = run(scene.clone(), v);
            let story = r.story();
            let verdict =
                r.m.verdict
                    .as_ref()
                    .expect("a scene with expect gets a verdict");
            assert!(verdict.passed(), "verdict fail\n{story}");
            let c = r.m.collisions;
            assert_eq!(c.obstacles + c.human, 0, "contact\n{story}");
            if let Some(min) = expect.min_clearance {
                let got = r.m.min_clearance.expect("obstacles give a clearance");
                assert!(got >= min, "clearance {got} < {min}\n{story}");
            }
            let [lo, hi] = expect.final_distance.expect("a final distance bound");
            let d = r.m.final_distance.expect("a person gives a distance");
            assert!((lo..=hi).contains(&d), "final distance {d}\n{story}");
            for s in &expect.must_enter {
                assert!(
                    r.m.state_seconds.contains_key(s) || r.transitions().iter().any(|t| &t.1 == s),
                    "never entered {s}\n{story}"
                );
            }
            r
        })
        .collect()
}

/// Fig. 6: searched, then followed from the first detection on, never lost.
#[test]
fn fig_6_follow_simple() {
    for r in run_both("follow_simple") {
        let story = r.story();
        let tr = r.transitions();
        assert_eq!(tr.len(), 1, "one transition only\n{story}");
        assert_eq!((tr[0].0.as_str(), tr[0].1.as_str()), ("Search", "Follow"));
        assert_eq!(tr[0].2, "target_seen", "{story}");
        // the person came into view from the side, not straight ahead: the robot had to turn
        assert!(
            tr[0].3 > 0.5,
            "seen at once: the start is not out of view\n{story}"
        );
        assert!(r.m.state_seconds["Search"] > 0.5, "{story}");
        // Fig. 6(c): the person passed closer than 1 m while the robot only turned
        let f = r.m.following.expect("following statistics");
        assert!(f.min < 1.25, "the person never came near: {f:?}\n{story}");
    }
}

/// Figs. 7-8: a dummy point round the box, reached, then following on.
#[test]
fn fig_7_8_avoid_two_boxes() {
    for r in run_both("avoid_two_boxes") {
        let story = r.story();
        let t = r
            .find("Follow", "Avoid", "obstacle", 0.0)
            .unwrap_or_else(|| panic!("no avoidance\n{story}"));
        assert!(r.dummy_points() >= 1, "{story}");
        r.find("Avoid", "Follow", "avoid_reached_dummy_point", t)
            .unwrap_or_else(|| panic!("never followed on from a dummy point\n{story}"));
        assert_eq!(
            r.transitions().last().map(|x| x.1.clone()).as_deref(),
            Some("Follow"),
            "{story}"
        );
    }
}

/// Figs. 9-11: stands while the person waits in the corner, goes round the middle wall's end,
/// follows to the end position.
#[test]
fn fig_9_11_maze() {
    for r in run_both("maze") {
        let story = r.story();
        let t = r
            .find("Follow", "Avoid", "obstacle", 0.0)
            .unwrap_or_else(|| panic!("never went round the wall\n{story}"));
        // the person waits in the corner from about 4.5 s to 7.5 s; the robot went round the
        // wall after that, when the person had gone round its end
        assert!(t > 7.5, "avoided at {t} s\n{story}");
        assert_eq!(
            r.transitions().last().map(|x| x.1.clone()).as_deref(),
            Some("Follow"),
            "{story}"
        );
        assert!(r.m.state_seconds["Follow"] > 20.0, "{story}");
    }
}

/// Fig. 12: lost behind the corner's wall, to the last seen position, seen again, followed.
#[test]
fn fig_12_lost_corner() {
    for r in run_both("lost_corner") {
        let story = r.story();
        let lost = r
            .find("Follow", "Reacquire", "target_unseen", 0.0)
            .unwrap_or_else(|| panic!("never lost the person\n{story}"));
        let found = r
            .find("Reacquire", "Follow", "target_seen_again", lost)
            .unwrap_or_else(|| panic!("never saw the person again\n{story}"));
        assert!(found - lost < 6.0, "lost for {} s\n{story}", found - lost);
        assert_eq!(
            r.transitions().last().map(|x| x.1.clone()).as_deref(),
            Some("Follow"),
            "{story}"
        );
    }
}

/// A deliberately impossible bound fails the verdict, and the failure names the criterion.
#[test]
fn an_impossible_final_distance_fails_the_verdict() {
    let path = scene_path("follow_simple");
    let text = std::fs::read_to_string(&path).expect("read the scene");
    let old = "final_distance: (1.0, 1.5)";
    assert!(
        text.contains(old),
        "the scene's bound moved: update this test"
    );
    let text = text.replace(old, "final_distance: (5.0, 6.0)");
    let scene = load_str(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let r = run(scene, VisionSource::Oracle);
    let v = r.m.verdict.as_ref().expect("a verdict");
    assert!(!v.passed(), "{}", r.story());
    assert_eq!(v.failed_names(), ["final_distance"], "{}", r.story());
}
