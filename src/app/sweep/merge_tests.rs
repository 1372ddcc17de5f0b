//! Merge: the Wilson interval, percentiles, and the tables against hand-computed ones.

use super::*;
use crate::app::sweep::report::merge;
use crate::app::sweep::{Axis, run_id};

#[test]
fn wilson_interval_matches_known_values() {
    // Reference figures of the Wilson score interval (95 %), to 6 decimals.
    for (k, n, lo, hi) in [
        (0, 20, 0.0, 0.161125),
        (8, 10, 0.490162, 0.943318),
        (50, 100, 0.403832, 0.596168),
        (20, 20, 0.838875, 1.0),
        (1, 3, 0.061492, 0.792340),
    ] {
        let (l, h) = wilson(k, n, Z95);
        assert!(
            (l - lo).abs() < 5e-7 && (h - hi).abs() < 5e-7,
            "{k}/{n}: {l} {h}"
        );
    }
    assert_eq!(wilson(0, 0, Z95), (0.0, 1.0));
}

#[test]
fn percentile_is_nearest_rank() {
    assert_eq!(p95(&[]), None);
    assert_eq!(p95(&[3.0]), Some(3.0));
    let v: Vec<f64> = (1..=20).map(f64::from).collect();
    assert_eq!(p95(&v), Some(19.0));
    let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
    assert_eq!(p95(&v), Some(95.0));
    assert_eq!(mean(&[1.0, 2.0, 6.0]), Some(3.0));
}

fn metrics(obstacles: u32, clearance: f64, lost: Option<f64>, failed: &[&str]) -> String {
    let failed: Vec<serde_json::Value> = failed
        .iter()
        .map(|c| serde_json::json!({"criterion": c, "value": null, "bound": "", "reason": ""}))
        .collect();
    let outcome = if failed.is_empty() { "pass" } else { "fail" };
    serde_json::json!({
        "scene": "s", "seed": 0, "interrupted": false, "error": null, "wall_seconds": 1.25,
        "collisions": {"obstacles": obstacles, "human": 0},
        "min_clearance": clearance,
        "follower": {"max_lost_seconds": lost},
        "verdict": {"outcome": outcome, "checked": [], "failed": failed},
    })
    .to_string()
}

#[test]
fn merge_gives_the_hand_computed_tables() {
    let dir = tempfile::tempdir().expect("dir");
    let plan = Plan {
        name: "m".into(),
        scene: "s.ron".into(),
        axes: vec![Axis {
            path: "human.speed".into(),
            values: vec!["1.0".into(), "2.0".into()],
        }],
        seeds: vec![0, 1, 2],
    };
    std::fs::write(
        dir.path().join("sweep.json"),
        serde_json::to_string(&plan).expect("plan"),
    )
    .expect("write");
    let id = |v: &str, s: u64| run_id(&[("human.speed", v)], s);
    let put = |v: &str, s: u64, file: &str, text: String| {
        let d = run::run_dir(dir.path(), &id(v, s));
        std::fs::create_dir_all(&d).expect("dir");
        std::fs::write(d.join(file), text).expect("write");
    };
    put("1.0", 0, "metrics.json", metrics(0, 0.2, Some(1.0), &[]));
    put("1.0", 1, "metrics.json", metrics(0, 0.4, Some(3.0), &[]));
    put(
        "1.0",
        2,
        "metrics.json",
        metrics(0, 0.3, Some(8.0), &["reacquire_within"]),
    );
    put(
        "2.0",
        0,
        "failed.json",
        r#"{"id": "x", "error": "GPU: lost"}"#.into(),
    );
    // Interrupted: not complete, so missing (it will be run again).
    let interrupted =
        metrics(0, 0.1, None, &[]).replace("\"interrupted\":false", "\"interrupted\":true");
    put("2.0", 1, "metrics.json", interrupted);
    put(
        "2.0",
        2,
        "metrics.json",
        metrics(1, 0.1, None, &["max_collisions"]),
    );
    let r = merge(dir.path(), "min_clearance").expect("merge");
    assert_eq!((r.runs, r.ok, r.errors, r.missing), (6, 4, 1, 1));
    let results = std::fs::read_to_string(dir.path().join("results.csv")).expect("csv");
    let expect = format!(
        "id,human.speed,seed,status,success,verdict,failed,error,collisions.human,collisions.obstacles,collisions.total,follower.max_lost_seconds,min_clearance\n\
         {},1.0,0,ok,true,pass,,,0,0,0,1.0,0.2\n\
         {},1.0,1,ok,true,pass,,,0,0,0,3.0,0.4\n\
         {},1.0,2,ok,false,fail,reacquire_within,,0,0,0,8.0,0.3\n\
         {},2.0,0,error,,,,GPU: lost,,,,,\n\
         {},2.0,1,missing,,,,,,,,,\n\
         {},2.0,2,ok,false,fail,max_collisions,,0,1,1,,0.1\n",
        id("1.0", 0),
        id("1.0", 1),
        id("1.0", 2),
        id("2.0", 0),
        id("2.0", 1),
        id("2.0", 2)
    );
    assert_eq!(results, expect);
    let summary = std::fs::read_to_string(dir.path().join("summary.csv")).expect("csv");
    // 1.0: 2 of 3, Wilson (0.2077, 0.9385); clearance mean 0.3, p95 the 3rd of 3 (0.4);
    // lost mean 4, p95 8. 2.0: 0 of 1, Wilson (0, 0.7935), one collision.
    assert_eq!(
        summary,
        "human.speed,runs,errors,missing,successes,success_rate,wilson95_low,wilson95_high,\
         collisions_mean,collisions_p95,min_clearance_mean,min_clearance_p95,mean_distance_mean,\
         mean_distance_p95,final_distance_mean,final_distance_p95,max_lost_s_mean,max_lost_s_p95\n\
         1.0,3,0,0,2,0.6667,0.2077,0.9385,0.0000,0.0000,0.3000,0.4000,,,,,4.0000,8.0000\n\
         2.0,1,1,1,0,0.0000,0.0000,0.7935,1.0000,1.0000,0.1000,0.1000,,,,,,\n"
    );
    let md = std::fs::read_to_string(dir.path().join("summary.md")).expect("md");
    assert!(
        md.contains("| 1.0 | 3 | 0 | 0 | 2 | 0.6667 | 0.2077 | 0.9385 | 0.0000 |"),
        "{md}"
    );
    // Plots: the success rate and the chosen metric against the one axis; the same
    // inputs give the same bytes.
    let a = dir.path().join("plots/success_human.speed.png");
    let b = dir.path().join("plots/min_clearance_human.speed.png");
    let first = (std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    assert!(image::load_from_memory(&first.0).is_ok());
    merge(dir.path(), "min_clearance").expect("again");
    let e = merge(dir.path(), "min_clearence").expect_err("no such metric");
    assert!(e.to_string().contains("min_clearance"), "{e}");
    assert_eq!(first.0, std::fs::read(&a).expect("a"));
    assert_eq!(first.1, std::fs::read(&b).expect("b"));
}
