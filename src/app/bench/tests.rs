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

fn mk(variant: Variant, wall: f64, peak: f64, render: f64) -> VariantReport {
    VariantReport {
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
        stages: [("render", render), ("readback", 0.0), ("detect", 0.0)]
            .into_iter()
            .map(|(stage, us)| StageFigures {
                stage: stage.into(),
                calls: 1,
                median_us: Some(us),
                mean_us: Some(us),
                total_s: 0.0,
            })
            .collect(),
    }
}

#[test]
fn judge_compares_against_the_standard() {
    let checks = judge(&[vec![
        mk(Variant::Standard, 1.0, 100.0, 100.0),
        mk(Variant::Long, 10.0, 120.0, 100.0),
        mk(Variant::Obstacles2x, 1.1, 100.0, 100.0),
        mk(Variant::Camera640, 2.0, 100.0, 300.0),
    ]]);
    let pass: Vec<(String, bool)> = checks.iter().map(|c| (c.what.clone(), c.pass)).collect();
    assert_eq!(pass.len(), 7, "{pass:?}");
    assert!(pass[0].1, "60x >= 40x");
    assert!(pass[1].1, "100 MB");
    assert!(!pass[2].1, "1.2 > 1.1");
    assert!(pass[3].1, "1.1 <= 1.15");
    assert!(!pass[4].1, "3 > 2.5");
    assert!(!pass[5].1, "3 > 2.5");
    assert!(!pass[6].1, "3 > 2.5");
}

#[test]
fn ratios_pair_the_runs_of_a_round() {
    // Three rounds on a machine whose speed changes from round to round: within the first two
    // the 80-obstacle run costs 10 % more; in the third it caught a slow moment. Unpaired,
    // the median-wall rows (1.0 s and 2.2 s) would read 2.2 and miss; paired, the rounds read
    // 1.1, 1.1 and 3.3, and their median is 1.1.
    let rounds: Vec<Vec<VariantReport>> = [(1.0, 1.1), (2.0, 2.2), (0.9, 3.0)]
        .iter()
        .map(|&(standard, obstacles)| {
            vec![
                mk(Variant::Standard, standard, 100.0, 100.0),
                mk(Variant::Obstacles2x, obstacles, 100.0, 100.0),
            ]
        })
        .collect();
    let checks = judge(&rounds);
    let c = checks
        .iter()
        .find(|c| c.what.starts_with("wall time, 2x obstacles"))
        .expect("the obstacles check");
    assert!((c.value - 1.1).abs() < 1e-9, "{}", c.value);
    assert!(c.pass);
    // The rows are each variant's median-wall run.
    let rows = median_rows(&rounds);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].wall_seconds, 1.0);
    assert_eq!(rows[1].wall_seconds, 2.2);
}
