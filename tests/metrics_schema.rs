//! `metrics.schema.json` against real runs (issue 16): every leaf of every run's
//! `metrics.json` is defined in the schema with its type, every metric the schema calls
//! required is in every run, and every optional one is in some run (but a listed few this
//! project's runs cannot make yet). The runs use the oracle: no GPU.

use std::collections::BTreeSet;
use std::path::Path;

use followbot::output::schema::{self, METRICS, MetricDef, SCHEMA_FILE};
use followbot::scene::{self, SceneDef, VisionSource};
use followbot::sim::{FaultHooks, RunOptions};
use serde_json::Value;

#[path = "common/gpu.rs"]
mod gpu_common;

/// The person walks round a box; the robot follows; passes its `expect`.
const FOLLOW: &str = r#"(
    name: "schema_follow",
    sim: (duration: 10.0, seed: 2),
    obstacles: [Box(center: (3.0, 1.2), size: (0.6, 0.6, 1.0))],
    robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
    human: (start: (x: 1.8, y: 0.0, yaw_deg: 0.0), speed: 0.8,
            motion: Path([(x: 4.5, y: 0.0), (x: 5.0, y: 2.5, pause: 1.0)])),
    vision: (source: Oracle),
    expect: (max_collisions: 0),
)"#;

/// No person, no obstacle.
const EMPTY: &str = r#"(
    name: "schema_empty",
    sim: (duration: 2.0),
    vision: (source: Oracle),
)"#;

/// Optional metrics no run here can fill, and why.
const NOT_MADE_HERE: &[(&str, &str)] = &[
    ("adapter", "oracle runs render nothing"),
    ("collisions.bystanders", "these runs have no bystanders"),
    ("collisions.robot_on_person", "these runs touch no person"),
    ("collisions.person_on_robot", "these runs touch no person"),
    ("tracker.max_recovered_after", "oracle runs run no tracker"),
    (
        "social.min_bystander_distance",
        "these runs have no bystanders (tests/people.rs runs scenes with them)",
    ),
];

fn inline(text: &str) -> SceneDef {
    scene::load_str(text, Path::new("schema.ron")).expect("scene")
}

/// The paper's lost-corner scene with the oracle, run for `duration` s: the person outruns
/// the robot round a corner, is lost at 2.8 s and found again at 7.3 s.
fn lost_corner(duration: f64) -> SceneDef {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lost_corner.ron");
    let mut s = scene::load_file(&path).expect("scenes/lost_corner.ron");
    s.vision.source = VisionSource::Oracle;
    s.sim.duration = duration;
    s
}

/// Runs `s` into `dir` and returns its metrics.json and metrics.schema.json.
fn run(s: &SceneDef, dir: &Path, faults: FaultHooks) -> (Value, Vec<u8>) {
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        faults,
        ..RunOptions::default()
    };
    let _ = gpu_common::run(s, &opts);
    let m = std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json");
    let schema = std::fs::read(dir.join(SCHEMA_FILE)).expect("metrics.schema.json");
    (serde_json::from_str(&m).expect("JSON"), schema)
}

/// Every leaf of `v` under `path`: (dotted path, value). Arrays of objects are entered as
/// `path[]`; arrays of scalars, empty arrays and nulls are leaves.
fn leaves(path: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match v {
        Value::Object(m) => m.iter().for_each(|(k, v)| leaves(&join(k), v, out)),
        Value::Array(a) if a.iter().any(Value::is_object) => {
            a.iter().for_each(|e| leaves(&format!("{path}[]"), e, out))
        }
        v => out.push((path.to_string(), v.clone())),
    }
}

/// The schema's entries below a null or an empty array (none for any other value).
fn entries_below(path: &str, v: &Value) -> Vec<&'static MetricDef> {
    let below = v.is_null() || v.as_array().is_some_and(Vec::is_empty);
    METRICS
        .iter()
        .filter(|d| {
            below
                && (d.name.starts_with(&format!("{path}."))
                    || d.name.starts_with(&format!("{path}[].")))
        })
        .collect()
}

fn type_fits(d: &MetricDef, v: &Value) -> bool {
    match (d.kind, v) {
        (_, Value::Null) => d.optional,
        ("any", _) => true,
        ("number", Value::Number(_)) => true,
        ("integer", Value::Number(n)) => n.is_u64() || n.is_i64(),
        ("bool", Value::Bool(_)) => true,
        ("string", Value::String(_)) => true,
        ("numbers", Value::Array(a)) => a.iter().all(Value::is_number),
        ("strings", Value::Array(a)) => a.iter().all(Value::is_string),
        _ => false,
    }
}

#[test]
fn every_metric_of_real_runs_is_in_the_schema_and_every_entry_in_a_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let full_disk = FaultHooks {
        disk_bytes: Some(4000),
        ..FaultHooks::default()
    };
    // follow: passes; lost: a loss closed (max_reacquire_seconds); lost_open: the run ends
    // inside the loss (unrecovered_loss_seconds) and fails its expect (verdict.failed[]);
    // empty: no person (no social section); full_disk: the run's error.
    let runs = [
        ("follow", inline(FOLLOW), FaultHooks::default()),
        ("lost", lost_corner(18.0), FaultHooks::default()),
        ("lost_open", lost_corner(5.0), FaultHooks::default()),
        ("empty", inline(EMPTY), FaultHooks::default()),
        ("full_disk", inline(FOLLOW), full_disk),
    ];
    let mut seen: BTreeSet<&str> = BTreeSet::new();
    let mut metrics = Vec::new();
    for (name, scene, faults) in runs {
        let (m, schema_bytes) = run(&scene, &tmp.path().join(name), faults);
        assert_eq!(
            schema_bytes,
            schema::schema_json(),
            "{name}: the schema's bytes"
        );
        let mut ls = Vec::new();
        leaves("", &m, &mut ls);
        let mut here: BTreeSet<&str> = BTreeSet::new();
        for (path, v) in &ls {
            match schema::lookup(path) {
                Some(d) => {
                    assert!(type_fits(d, v), "{name}: {path} = {v} is not a {}", d.kind);
                    here.insert(d.name);
                    if !v.is_null() {
                        seen.insert(d.name);
                    }
                }
                None => {
                    // a null or empty parent: the entries below it, every one optional
                    let below = entries_below(path, v);
                    assert!(!below.is_empty(), "{name}: {path} is not in {SCHEMA_FILE}");
                    for d in below {
                        assert!(d.optional, "{name}: {} is required, {path} is {v}", d.name);
                    }
                }
            }
        }
        for d in METRICS.iter().filter(|d| !d.optional) {
            assert!(here.contains(d.name), "{name}: required {} missing", d.name);
        }
        metrics.push((name, m));
    }
    let missing: Vec<&str> = METRICS
        .iter()
        .map(|d| d.name)
        .filter(|n| !seen.contains(n))
        .collect();
    let allowed: Vec<&str> = NOT_MADE_HERE.iter().map(|(n, _)| *n).collect();
    assert_eq!(missing, allowed, "metrics no run filled");

    // The runs themselves: the social section is there with the person, not without.
    let get = |name: &str| &metrics.iter().find(|(n, _)| *n == name).expect("run").1;
    let follow = get("follow");
    let social = &follow["social"];
    assert_eq!(social["task_success"], true, "{social}");
    assert_eq!(social["search_success"], true, "{social}");
    assert_eq!(social["identity_switches"], 0);
    // per tick against per frame: the same ratio within a frame or two of 150
    let ratio = social["visibility_ratio"].as_f64().expect("a ratio");
    let per_frame = follow["vision"]["visible_fraction"]
        .as_f64()
        .expect("a fraction");
    assert!(
        (ratio - per_frame).abs() < 2.0 / 150.0,
        "{ratio} vs {per_frame}"
    );
    let p = &social["proxemics"];
    let sum: f64 = ["intimate", "personal", "social", "public"]
        .iter()
        .map(|b| p[b].as_f64().expect("a fraction"))
        .sum();
    assert!((sum - 1.0).abs() < 1e-9, "{p}");
    // lost_corner passes the paper's criteria but not FollowBench's: the person, faster than
    // the robot, is more than 3 m away for more than 10 s on end.
    let lost = get("lost");
    assert_eq!(lost["verdict"]["outcome"], "pass");
    let social = &lost["social"];
    assert!(
        social["longest_target_loss_seconds"]
            .as_f64()
            .expect("loss")
            > 10.0
    );
    assert_eq!(social["long_term_loss"], true, "{social}");
    assert_eq!(social["task_success"], false, "{social}");
    assert_eq!(social["search_success"], true, "{social}");
    assert!(get("empty").get("social").is_none());
}
