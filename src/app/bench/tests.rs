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
        main_cpu_seconds: None,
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

/// `mk` with the physics stage's call count (the run's steps) set.
fn with_steps(mut r: VariantReport, steps: u64) -> VariantReport {
    r.stages.push(StageFigures {
        stage: "physics".into(),
        calls: steps,
        median_us: Some(10.0),
        mean_us: Some(10.0),
        total_s: 0.0,
    });
    r
}

#[test]
fn issue16_crowd_figures_are_per_round_ratios_and_costs_per_bystander_step() {
    // Two rounds of 3600 steps. Round 1: the one-person runs 0.50 s (camera) and 0.10 s
    // (oracle), 50 people 0.80 s and 0.25 s, 200 people 2.00 s and 1.00 s, 200 people as
    // sparse as 50 1.10 s and 0.55 s. Round 2 on a machine twice as slow: every run takes
    // twice as long. The oracle crowds' stepping threads ran 0.24 s and 0.95 s of their walls
    // (the rest: the kernel and the set-up's threads).
    let main_cpu = |v: Variant| match v {
        Variant::People50Oracle => Some(0.24),
        Variant::People200Oracle => Some(0.95),
        _ => None,
    };
    let round = |k: f64| {
        [
            (Variant::Standard, 0.50),
            (Variant::Oracle, 0.10),
            (Variant::People50, 0.80),
            (Variant::People200, 2.00),
            (Variant::People50Oracle, 0.25),
            (Variant::People200Oracle, 1.00),
            (Variant::People200Wide, 1.10),
            (Variant::People200WideOracle, 0.55),
        ]
        .into_iter()
        .map(|(v, wall)| {
            let mut r = with_steps(mk(v, wall * k, 100.0, 100.0), 3600);
            r.main_cpu_seconds = main_cpu(v).map(|c| c * k);
            r
        })
        .collect::<Vec<_>>()
    };
    let rounds = vec![round(1.0), round(2.0)];
    let figures = figures(&rounds);
    let get = |what: &str| {
        figures
            .iter()
            .find(|f| f.what == what)
            .unwrap_or_else(|| panic!("no figure `{what}` in {figures:?}"))
            .value
    };
    assert_eq!(figures.len(), 12, "{figures:?}");
    // Ratios are the same in both rounds: 0.25 / 0.10 and 1.00 / 0.10.
    assert!((get("wall time, 50 people / 1, oracle") - 2.5).abs() < 1e-9);
    assert!((get("wall time, 200 people / 1, oracle") - 10.0).abs() < 1e-9);
    assert!((get("wall time, 200 people at 50's density / 1") - 2.2).abs() < 1e-9);
    // The floors: the oracle crowds' stepping-thread CPU over the one-person camera run's
    // wall, 0.24 / 0.50 and 0.95 / 0.50 in both rounds.
    let floor50 = get("floor of 50 people / 1: oracle's main-thread CPU / 1's wall");
    assert!((floor50 - 0.48).abs() < 1e-9, "{floor50}");
    let floor200 = get("floor of 200 people / 1: oracle's main-thread CPU / 1's wall");
    assert!((floor200 - 1.9).abs() < 1e-9, "{floor200}");
    // Per bystander-step: (0.80 - 0.50) s over 49 x 3600 in round 1, twice that in round 2;
    // the median of two is the upper one.
    let us = |extra: f64, bystanders: f64| extra / (bystanders * 3600.0) * 1e6;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b.abs().max(1.0);
    assert!(close(
        get("wall per bystander-step, 50 people, camera"),
        2.0 * us(0.30, 49.0)
    ));
    assert!(close(
        get("wall per bystander-step, 200 people, camera"),
        2.0 * us(1.50, 199.0)
    ));
    assert!(close(
        get("wall per bystander-step, 50 people, oracle"),
        2.0 * us(0.15, 49.0)
    ));
    assert!(close(
        get("wall per bystander-step, 200 people, oracle"),
        2.0 * us(0.90, 199.0)
    ));
    assert!(close(
        get("wall per bystander-step, 200 people at 50's density, oracle"),
        2.0 * us(0.45, 199.0)
    ));
    // The targets' budgets: 0.3 and 1.0 times the one-person run (the upper round's 1.0 s)
    // over the bystanders and the steps.
    assert!(close(
        get("target's budget per bystander-step, 50 people"),
        us(0.3, 49.0)
    ));
    assert!(close(
        get("target's budget per bystander-step, 200 people"),
        us(1.0, 199.0)
    ));
    // Without the oracle crowds only the camera's per-step figure and budget remain;
    // without a one-person run, none.
    let camera_only: Vec<Vec<VariantReport>> = rounds
        .iter()
        .map(|r| {
            r.iter()
                .filter(|x| x.variant.people().is_none() || x.variant == Variant::People50)
                .cloned()
                .collect()
        })
        .collect();
    let f = super::figures(&camera_only);
    assert_eq!(f.len(), 2, "{f:?}");
    assert_eq!(f[0].what, "wall per bystander-step, 50 people, camera");
    assert_eq!(f[1].what, "target's budget per bystander-step, 50 people");
    let crowds_only: Vec<Vec<VariantReport>> = rounds
        .iter()
        .map(|r| {
            r.iter()
                .filter(|x| x.variant.people().is_some())
                .cloned()
                .collect()
        })
        .collect();
    assert!(super::figures(&crowds_only).is_empty());
}

#[test]
fn issue16_the_oracle_crowds_are_the_camera_crowds_without_the_camera() {
    let scene = load_scene(None).expect("standard scene");
    for (camera, oracle) in [
        (Variant::People50, Variant::People50Oracle),
        (Variant::People200, Variant::People200Oracle),
        (Variant::People200Wide, Variant::People200WideOracle),
    ] {
        let (c, _) = variant_setup(scene.clone(), camera, None, None);
        let (o, _) = variant_setup(scene.clone(), oracle, None, None);
        assert_eq!(c.vision.source, VisionSource::Camera);
        assert_eq!(o.vision.source, VisionSource::Oracle);
        let (cc, oc) = (c.crowd.expect("crowd"), o.crowd.expect("crowd"));
        assert_eq!(cc.count, oc.count);
        assert_eq!(cc.count + 1, camera.people().expect("people"));
        assert_eq!(cc.seed, oc.seed);
        assert_eq!(cc.area, oc.area);
    }
    // The wide crowd: people_200_oracle's crowd over four times the area, as dense as
    // people_50's within 2 %, on a floor that keeps it 1 m in from the edges.
    let (w, _) = variant_setup(scene.clone(), Variant::People200WideOracle, None, None);
    let (d, _) = variant_setup(scene.clone(), Variant::People200Oracle, None, None);
    let (f, _) = variant_setup(scene.clone(), Variant::People50, None, None);
    assert_eq!(w.vision.source, VisionSource::Oracle);
    let (wc, dc, fc) = (
        w.crowd.clone().expect("crowd"),
        d.crowd.expect("crowd"),
        f.crowd.expect("crowd"),
    );
    assert_eq!((wc.count, wc.seed), (dc.count, dc.seed));
    let area = |a: ((f64, f64), (f64, f64))| (a.1.0 - a.0.0) * (a.1.1 - a.0.1);
    assert!((area(wc.area) / area(dc.area) - 4.0).abs() < 1e-9);
    let density = |c: &crate::scene::CrowdDef| c.count as f64 / area(c.area);
    let r = density(&wc) / density(&fc);
    assert!((r - 1.0).abs() < 0.02, "density ratio {r}");
    let [sx, sy] = w.world.floor.size;
    assert_eq!(
        wc.area,
        (
            (1.0 - sx / 2.0, 1.0 - sy / 2.0),
            (sx / 2.0 - 1.0, sy / 2.0 - 1.0)
        )
    );
    crate::scene::validate::validate(&w).expect("the wide crowd's scene validates");
}

#[test]
fn the_thread_clock_counts_this_threads_work_and_not_its_sleep() {
    let t0 = thread_cpu_time().expect("the thread's clock reads on Linux");
    std::thread::sleep(std::time::Duration::from_millis(200));
    let t1 = thread_cpu_time().expect("clock");
    // Asleep, the thread uses next to no CPU: far under the 200 ms slept.
    assert!(t1 >= t0 && t1 - t0 < 0.1, "slept 0.2 s, CPU {} s", t1 - t0);
    // Working, it uses CPU, and another thread's work is not counted on this one's clock.
    let spin = |until: f64| {
        let start = thread_cpu_time().expect("clock");
        let mut x = 0u64;
        while thread_cpu_time().expect("clock") - start < until {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
    };
    let t2 = thread_cpu_time().expect("clock");
    std::thread::spawn(move || spin(0.2))
        .join()
        .expect("the spinning thread ends");
    let t3 = thread_cpu_time().expect("clock");
    assert!(
        t3 - t2 < 0.1,
        "another thread's 0.2 s counted here: {} s",
        t3 - t2
    );
    spin(0.05);
    assert!(thread_cpu_time().expect("clock") - t3 >= 0.05);
}
