//! Every shipped scene at its seed gives the outputs kept in `tests/baseline/` (written by the
//! release binary before the architecture change of issue 13, `followbot run SCENE --out DIR`):
//! `trajectory.csv` and `vision.csv` byte for byte, `events.jsonl` byte for byte apart from the
//! `cause` key the change added and the target tracker's lines (issue 16), and `metrics.json`
//! apart from the timings, the adapter's name and the tracker's section. With one person in
//! view the tracker must choose as the old rule did: the same trajectories and detections.
//!
//! A change that means to alter behaviour regenerates the baseline with
//! `for s in scenes/*.ron; do n=$(basename $s .ron); target/release/followbot run $s --quiet
//! --out tests/baseline/$n; rm tests/baseline/$n/trajectory.png; done` and says why in its commit.

use std::path::{Path, PathBuf};

use followbot::scene;
use followbot::sim::RunOptions;

#[path = "common/gpu.rs"]
mod gpu_common;

/// Keys of metrics.json that measure the machine, not the run, and the tracker's section
/// (issue 16), which the baseline predates.
const LEFT_OUT_KEYS: [&str; 5] = [
    "wall_seconds",
    "real_time_factor",
    "stages",
    "adapter",
    "tracker",
];

/// The target tracker's lines of events.jsonl (issue 16), which the baseline predates.
fn is_track_event(line: &str) -> bool {
    line.starts_with(r#"{"event":"track","#)
}

fn baseline_dirs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("tests/baseline"))
        .expect("tests/baseline")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs
}

/// `line` without its `,"cause":"..."` member.
fn without_cause(line: &str) -> String {
    match line.find(",\"cause\":\"") {
        Some(i) => {
            let rest = &line[i + 10..];
            let end = rest.find('"').map_or(line.len(), |j| i + 10 + j + 1);
            format!("{}{}", &line[..i], &line[end..])
        }
        None => line.to_string(),
    }
}

fn metrics_without_timings(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).expect("metrics.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("metrics.json is JSON");
    let map = v.as_object_mut().expect("an object");
    for k in LEFT_OUT_KEYS {
        map.remove(k);
    }
    v
}

#[test]
fn without_cause_strips_only_the_cause() {
    assert_eq!(
        without_cause(r#"{"event":"state","t":1,"reason":"x","cause":"target_seen"}"#),
        r#"{"event":"state","t":1,"reason":"x"}"#
    );
    assert_eq!(
        without_cause(r#"{"event":"dummy_point"}"#),
        r#"{"event":"dummy_point"}"#
    );
}

#[test]
fn every_shipped_scene_gives_the_kept_outputs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dirs = baseline_dirs();
    assert!(dirs.len() >= 6, "the baseline holds every shipped scene");
    let tmp = tempfile::tempdir().expect("tempdir");
    let mut differ = Vec::new();
    for kept in &dirs {
        let name = kept.file_name().and_then(|n| n.to_str()).expect("a name");
        let path = root.join("scenes").join(format!("{name}.ron"));
        let s = scene::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let out = tmp.path().join(name);
        let opts = RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        };
        gpu_common::run(&s, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
        for file in ["trajectory.csv", "vision.csv"] {
            let a = std::fs::read(kept.join(file)).expect("kept file");
            let b = std::fs::read(out.join(file)).expect("new file");
            if a != b {
                differ.push(format!("{name}/{file}"));
            }
        }
        let a = std::fs::read_to_string(kept.join("events.jsonl")).expect("kept events");
        let b = std::fs::read_to_string(out.join("events.jsonl")).expect("new events");
        let b: Vec<String> = b
            .lines()
            .filter(|l| !is_track_event(l))
            .map(without_cause)
            .collect();
        let a: Vec<&str> = a.lines().collect();
        if a != b {
            differ.push(format!("{name}/events.jsonl"));
        }
        if metrics_without_timings(&kept.join("metrics.json"))
            != metrics_without_timings(&out.join("metrics.json"))
        {
            differ.push(format!("{name}/metrics.json"));
        }
    }
    assert!(differ.is_empty(), "outputs changed: {differ:?}");
}
