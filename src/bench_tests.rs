//! Tests of the bench's pure parts: variant names, generated boxes, the judging.
use super::*;

#[test]
fn variants_round_trip_their_names() {
    for v in Variant::ALL {
        assert_eq!(Variant::parse(v.name()).expect("parses"), v);
    }
    assert!(Variant::parse("nope").is_err());
}

#[test]
fn generated_boxes_keep_off_the_path() {
    let mut scene = load_scene(None).expect("standard scene");
    let before = scene.obstacles.len();
    add_free_boxes(&mut scene, before);
    assert_eq!(scene.obstacles.len(), 2 * before);
    let h = scene.human.as_ref().expect("person");
    let MotionDef::Path(wps) = &h.motion else {
        panic!("the standard person walks a path")
    };
    for o in &scene.obstacles[before..] {
        let p = obstacle_center(o);
        for w in wps.windows(2) {
            let d = segment_distance(p, [w[0].x, w[0].y], [w[1].x, w[1].y]);
            assert!(d >= PATH_CLEARANCE, "{p:?} is {d} m from the path");
        }
    }
    crate::scene::validate::validate(&scene).expect("the generated scene validates");
}

#[test]
fn judge_compares_against_the_standard() {
    let mk = |variant, wall: f64, peak: f64, render: f64| VariantReport {
        variant,
        sim_seconds: 60.0,
        wall_seconds: wall,
        setup_seconds: 0.1,
        cpu_seconds: None,
        real_time_factor: 60.0 / wall,
        peak_mb: Some(peak),
        adapter: None,
        obstacles: 40,
        camera: [320, 240],
        frames_written: 0,
        stages: [("render", render), ("readback", 0.0)]
            .into_iter()
            .map(|(stage, us)| StageFigures {
                stage: stage.into(),
                calls: 1,
                median_us: Some(us),
                mean_us: Some(us),
                total_s: 0.0,
            })
            .collect(),
    };
    let checks = judge(&[
        mk(Variant::Standard, 1.0, 100.0, 100.0),
        mk(Variant::Long, 10.0, 120.0, 100.0),
        mk(Variant::Obstacles2x, 1.1, 100.0, 100.0),
        mk(Variant::Camera640, 2.0, 100.0, 300.0),
    ]);
    let pass: Vec<(String, bool)> = checks.iter().map(|c| (c.what.clone(), c.pass)).collect();
    assert_eq!(pass.len(), 6, "{pass:?}");
    assert!(pass[0].1, "60x >= 40x");
    assert!(pass[1].1, "100 MB");
    assert!(!pass[2].1, "1.2 > 1.1");
    assert!(pass[3].1, "1.1 <= 1.15");
    assert!(!pass[4].1, "3 > 2.5");
    assert!(!pass[5].1, "3 > 2.5");
}
