//! Sweep files, axis expansion and run ids.

use super::*;

/// A scene file and a sweep file beside it in a fresh folder.
fn files(sweep: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("base.ron"),
        r#"(
    name: "base",
    sim: (duration: 2.0, seed: 3),
    obstacles: [Box(center: (3.0, 1.0))],
    human: (start: (x: 2.0, y: 0.0), speed: 1.0, motion: Path([(x: 4.0, y: 0.0)])),
    expect: (max_collisions: 0),
)"#,
    )
    .expect("scene");
    let p = dir.path().join("s.ron");
    std::fs::write(&p, sweep).expect("sweep");
    (dir, p)
}

const SWEEP: &str = r#"(
    name: "t",
    scene: "base.ron",
    axes: {
        "human.speed": Range(0.8, 1.2, 0.2),
        "vision.source": [Oracle, Camera],
        "follower.follow_distance": [1.0, 1.50],
    },
    seeds: (0, 3),
)"#;

#[test]
fn axes_expand_to_every_combination_in_order() {
    let (_d, p) = files(SWEEP);
    let s = Sweep::load(&p).expect("sweep loads");
    let axes: Vec<(&str, Vec<&str>)> = s
        .plan
        .axes
        .iter()
        .map(|a| {
            (
                a.path.as_str(),
                a.values.iter().map(String::as_str).collect(),
            )
        })
        .collect();
    assert_eq!(
        axes,
        [
            ("human.speed", vec!["0.8", "1.0", "1.2"]),
            ("vision.source", vec!["Oracle", "Camera"]),
            ("follower.follow_distance", vec!["1.0", "1.5"]),
        ]
    );
    assert_eq!(s.plan.seeds, [0, 1, 2]);
    let runs = s.plan.runs();
    assert_eq!(runs.len(), 3 * 2 * 2 * 3);
    assert_eq!(s.plan.len(), runs.len());
    // The last axis varies fastest, then the seed.
    assert_eq!((runs[0].index.clone(), runs[0].seed), (vec![0, 0, 0], 0));
    assert_eq!((runs[2].index.clone(), runs[2].seed), (vec![0, 0, 0], 2));
    assert_eq!((runs[3].index.clone(), runs[3].seed), (vec![0, 0, 1], 0));
    assert_eq!(runs[35].index, vec![2, 1, 1]);
    let ids: std::collections::BTreeSet<&str> = runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids.len(), runs.len(), "ids are distinct");
    // Each run's scene carries its values, set where the base left them at their default.
    let k = &runs[35];
    let scene = s.scene_for(&k.index, k.seed).expect("scene");
    assert_eq!(scene.human.as_ref().map(|h| h.speed), Some(1.2));
    assert_eq!(scene.vision.source, crate::scene::VisionSource::Camera);
    assert_eq!(scene.follower.follow_distance, 1.5);
    assert_eq!(scene.sim.seed, 2);
    // The rest is the base scene's.
    assert_eq!(scene.sim.duration, 2.0);
    assert_eq!(scene.obstacles.len(), 1);
}

#[test]
fn the_base_scene_survives_its_round_trip() {
    for name in ["lost_corner", "bench_standard", "maze", "default"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.ron"));
        let scene = crate::scene::load_file(&path).expect("scene");
        let text = scene_text(&scene).expect("text");
        let back: SceneDef = scene_options().from_str(&text).expect("reads back");
        assert_eq!(back, scene, "{name}");
    }
}

#[test]
fn ids_are_stable_and_change_with_any_parameter() {
    // Fixed values: the id must not change between builds, versions or machines.
    assert_eq!(
        canonical_string(&[("vision.source", "Oracle"), ("human.speed", "1.4")], 7),
        "followbot-sweep-v1\nhuman.speed=1.4\nvision.source=Oracle\nseed=7\n"
    );
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    let id = run_id(&[("human.speed", "1.4"), ("vision.source", "Oracle")], 7);
    // Pinned; the same figure comes from an independent FNV-1a + splitmix64 in Python.
    assert_eq!(id, "5584fc949e883e3e");
    // Axis order in the file does not matter; every parameter and the seed do.
    assert_eq!(
        id,
        run_id(&[("vision.source", "Oracle"), ("human.speed", "1.4")], 7)
    );
    assert_ne!(
        id,
        run_id(&[("human.speed", "1.5"), ("vision.source", "Oracle")], 7)
    );
    assert_ne!(
        id,
        run_id(&[("human.speed", "1.4"), ("vision.source", "Camera")], 7)
    );
    assert_ne!(
        id,
        run_id(&[("human.speed", "1.4"), ("vision.source", "Oracle")], 8)
    );
    assert_ne!(id, run_id(&[("human.speed", "1.4")], 7));
    // The same value written two ways is one value.
    let (_d, p) = files(&SWEEP.replace("[1.0, 1.50]", "[1.00, 1.5]"));
    let (_e, q) = files(SWEEP);
    let a = Sweep::load(&p).expect("a").plan.runs();
    let b = Sweep::load(&q).expect("b").plan.runs();
    assert_eq!(a, b);
}

fn load_err(sweep: &str) -> String {
    let (_d, p) = files(sweep);
    let e = Sweep::load(&p).expect_err("must fail");
    assert!(e.is_input_error(), "{e}");
    let s = e.to_string();
    let path = p.display().to_string();
    s.strip_prefix(&path).map(str::to_string).unwrap_or(s)
}

#[test]
fn bad_axis_values_are_located_in_the_sweep_file() {
    let bad = SWEEP.replace("Range(0.8, 1.2, 0.2)", "[1.0, -1.0]");
    assert_eq!(
        load_err(&bad),
        ":5:30: axes[\"human.speed\"] = -1.0: human.speed must be >= 0, got -1"
    );
    let bad = SWEEP.replace("[Oracle, Camera]", "[Oracle, Kamera]");
    let e = load_err(&bad);
    assert!(
        e.starts_with(":6:35: axes[\"vision.source\"] = Kamera: does not fit"),
        "{e}"
    );
    assert!(e.contains("Camera"), "{e}");
    let bad = SWEEP.replace("\"human.speed\"", "\"human.sped\"");
    let e = load_err(&bad);
    assert!(
        e.starts_with(":5:23: axes[\"human.sped\"] = 0.8: human has no field `sped`"),
        "{e}"
    );
    // Valid alone, not together: the follower's obstacle range must stay under its distance.
    let bad = SWEEP.replace(
        "\"follower.follow_distance\": [1.0, 1.50]",
        "\"follower.follow_distance\": [0.6, 1.0], \"follower.obstacle_range\": [0.3, 0.7]",
    );
    let e = load_err(&bad);
    assert!(
        e.contains("the combination") && e.contains("follower.follow_distance = 0.6"),
        "{e}"
    );
    assert!(
        load_err(&SWEEP.replace("Range(0.8, 1.2, 0.2)", "Range(1.2, 0.8, 0.2)")).contains("start")
    );
    assert!(load_err(&SWEEP.replace("(0, 3)", "(3, 3)")).contains("seeds"));
    assert!(load_err(&SWEEP.replace("name: \"t\"", "name: \"a/b\"")).contains("name"));
    assert!(load_err(&SWEEP.replace("seeds:", "sedes:")).contains("sedes"));
    let e = load_err(&SWEEP.replace("\"vision.source\"", "\"sim.seed\": [1], \"vision.source\""));
    assert!(e.contains("conflicts with `seeds`"), "{e}");
}

#[test]
fn seeds_may_be_an_axis_or_the_scenes_own() {
    let (_d, p) = files(r#"(name: "t", scene: "base.ron", axes: {"sim.seed": [5, 9]})"#);
    let s = Sweep::load(&p).expect("loads");
    assert!(s.plan.axes.is_empty());
    assert_eq!(s.plan.seeds, [5, 9]);
    let (_d, p) = files(r#"(name: "t", scene: "base.ron", axes: {"human.speed": [1.5]})"#);
    let s = Sweep::load(&p).expect("loads");
    assert_eq!(s.plan.seeds, [3], "the base scene's seed");
    let (_d, p) = files(r#"(name: "t", scene: "base.ron")"#);
    assert_eq!(Sweep::load(&p).expect("no axes").plan.runs().len(), 1);
}
