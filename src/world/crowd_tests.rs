use super::*;

#[test]
fn the_push_is_away_falls_with_distance_and_sends_head_on_walkers_right() {
    let def = PedestrianDef::default();
    // Walking +x toward someone coming the other way, 2 m ahead.
    let near = social(&def, (0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (-1.0, 0.0), 1.0);
    let far = social(&def, (0.0, 0.0), (1.0, 0.0), (4.0, 0.0), (-1.0, 0.0), 1.0);
    assert!(near.0 < 0.0, "brakes: {near:?}");
    assert!(near.1 < 0.0, "steps to its right (-y): {near:?}");
    assert!(near.0.hypot(near.1) > far.0.hypot(far.1));
    // The one coming the other way steps to its own right (+y): they pass.
    let other = social(&def, (2.0, 0.0), (-1.0, 0.0), (0.0, 0.0), (1.0, 0.0), 1.0);
    assert!(other.1 > 0.0, "{other:?}");
    // Someone behind, walking the same way at the same speed, barely matters.
    let behind = social(&def, (0.0, 0.0), (1.0, 0.0), (-2.0, 0.0), (1.0, 0.0), 1.0);
    assert!(
        behind.0.hypot(behind.1) < 0.2 * near.0.hypot(near.1),
        "{behind:?}"
    );
    // Two at the same spot: no direction, no push (and no NaN).
    assert_eq!(
        social(&def, (1.0, 1.0), (0.0, 0.0), (1.0, 1.0), (0.0, 0.0), 1.0),
        (0.0, 0.0)
    );
}

#[test]
fn a_longer_reach_pushes_harder_at_the_same_distance() {
    let def = PedestrianDef::default();
    let a = social(&def, (0.0, 0.0), (1.0, 0.0), (2.0, 0.3), (0.0, 0.0), 1.0);
    let b = social(&def, (0.0, 0.0), (1.0, 0.0), (2.0, 0.3), (0.0, 0.0), 2.0);
    assert!(b.0.hypot(b.1) > a.0.hypot(a.1));
}

#[test]
fn atan2_matches_libm_within_its_bound_in_every_quadrant() {
    let mut worst = 0.0f64;
    for i in 0..2000 {
        let a = -std::f64::consts::PI + i as f64 * (2.0 * std::f64::consts::PI / 2000.0);
        for r in [1e-6, 0.3, 1.0, 7.5] {
            let (y, x) = (r * a.sin(), r * a.cos());
            worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            assert_eq!(atan2(y, x).to_bits(), reference_atan2(y, x).to_bits());
        }
    }
    assert!(worst < 5e-8, "worst error {worst}");
    // Axes and zeros as libm has them (zero counts as positive).
    for (y, x) in [
        (0.0, 1.0),
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, -1.0),
        (0.0, 0.0),
        (-0.0, -1.0),
    ] {
        assert!((atan2(y, x) - f64::atan2(y, x)).abs() < 1e-12, "{y} {x}");
        assert_eq!(
            atan2(y, x).to_bits(),
            reference_atan2(y, x).to_bits(),
            "{y} {x}"
        );
    }
}

/// The social force one neighbour at a time, with branches, as the model first had it: the
/// reference the lanes must give to the bit.
fn reference_social(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    q: (f64, f64),
    w: (f64, f64),
    reach: f64,
) -> (f64, f64) {
    let (ex, ey) = (q.0 - p.0, q.1 - p.1);
    let d = (ex * ex + ey * ey).sqrt();
    if d < 1e-9 {
        return (0.0, 0.0);
    }
    let e = (ex / d, ey / d);
    let dv = (
        def.lambda * (v.0 - w.0) + e.0,
        def.lambda * (v.1 - w.1) + e.1,
    );
    let dn = (dv.0 * dv.0 + dv.1 * dv.1).sqrt();
    if dn < 1e-9 {
        return (0.0, 0.0);
    }
    let b = def.gamma * dn * reach;
    if d > NEGLIGIBLE_RANGES * b {
        return (0.0, 0.0);
    }
    let t = (dv.0 / dn, dv.1 / dn);
    let theta = reference_atan2(t.0 * e.1 - t.1 * e.0, t.0 * e.0 + t.1 * e.1);
    let fall = -d / b;
    let brake = -lanes::exp(fall - (def.n_prime * b * theta).powi(2));
    let sign = if theta < 0.0 { -1.0 } else { 1.0 };
    let evade = -sign * lanes::exp(fall - (def.n * b * theta).powi(2));
    let nl = (-t.1, t.0);
    (
        def.social_factor * (brake * t.0 + evade * nl.0),
        def.social_factor * (brake * t.1 + evade * nl.1),
    )
}

/// [`atan2`] with branches, as it was first written.
fn reference_atan2(y: f64, x: f64) -> f64 {
    const A: [f64; 8] = [
        0.999_999_332_9,
        -0.333_298_560_5,
        0.199_465_359_9,
        -0.139_085_335_1,
        0.096_420_044_1,
        -0.055_909_886_1,
        0.021_861_228_8,
        -0.004_054_058_0,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if den == 0.0 {
        return if x.is_sign_negative() {
            std::f64::consts::PI.copysign(y)
        } else {
            0.0f64.copysign(y)
        };
    }
    let z = num / den;
    let z2 = z * z;
    let mut p = A[7];
    for &a in A[..7].iter().rev() {
        p = p * z2 + a;
    }
    let mut r = p * z;
    if ay > ax {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = std::f64::consts::PI - r;
    }
    if y.is_sign_negative() { -r } else { r }
}

/// The model's exponential against libm's: at most 2 units in the last place apart over its
/// whole range and the pushes' arguments (most are equal), exact at 0, 0 below the normal
/// range, infinite past ln(f64::MAX), NaN for NaN.
#[test]
fn the_models_exponential_is_libms_within_two_units_in_the_last_place() {
    use rand::{Rng, SeedableRng};
    // Both positive and finite: their bit patterns' distance counts the doubles between.
    let ulps = |x: f64| lanes::exp(x).to_bits().abs_diff(x.exp().to_bits());
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let (mut worst, mut off) = (0, 0);
    let ranges = [(-708.0, 709.78), (-20.0, 0.0), (-1.0, 1.0), (-1e-6, 1e-6)];
    for (lo, hi) in ranges {
        for _ in 0..50_000 {
            let x: f64 = rng.random_range(lo..hi);
            let d = ulps(x);
            assert!(
                d <= 2,
                "exp({x}): {} against {} ({d} apart)",
                lanes::exp(x),
                x.exp()
            );
            worst = worst.max(d);
            off += usize::from(d > 0);
        }
    }
    // Every integer multiple of ln 2 / 2 in range: the reduction's edges.
    for k in -2040..=2046 {
        let x = k as f64 * std::f64::consts::LN_2 / 2.0;
        assert!(
            ulps(x) <= 2,
            "exp({x}): {} against {}",
            lanes::exp(x),
            x.exp()
        );
    }
    assert!(
        worst > 0 && off < 100_000,
        "worst {worst}, {off} of 200000 off"
    );
    assert_eq!(lanes::exp(0.0), 1.0);
    assert_eq!(lanes::exp(-0.0), 1.0);
    assert_eq!(lanes::exp(-708.5), 0.0);
    assert_eq!(lanes::exp(-1e6), 0.0);
    assert_eq!(lanes::exp(f64::NEG_INFINITY), 0.0);
    assert_eq!(lanes::exp(709.8), f64::INFINITY);
    assert_eq!(lanes::exp(f64::INFINITY), f64::INFINITY);
    assert!(lanes::exp(f64::NAN).is_nan());
}

/// The exponential four lanes at a time in AVX2 registers gives each lane's bits of the one
/// at a time: random arguments over the whole range and the pushes', the reduction's edges
/// (multiples of ln 2 / 2), where 2^k is 2^1024 and the special values, mixed in the lanes.
#[cfg(target_arch = "x86_64")]
#[test]
fn the_exponential_four_lanes_at_a_time_is_the_one_at_a_time_to_the_bit() {
    use rand::{Rng, SeedableRng};
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this CPU: the four-lane exponential is never used here");
        return;
    }
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut xs: Vec<f64> = Vec::new();
    for (lo, hi) in [(-760.0, 760.0), (-20.0, 0.0), (-1.0, 1.0), (709.0, 710.0)] {
        xs.extend((0..40_000).map(|_| rng.random_range(lo..hi)));
    }
    xs.extend((-2100..=2100).map(|k| k as f64 * std::f64::consts::LN_2 / 2.0));
    xs.extend([
        0.0,
        -0.0,
        -708.0,
        -708.5,
        709.782_712_893_384,
        709.8,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
    ]);
    let mut checked = 0;
    for (n, w) in xs.windows(lanes::LANES).enumerate() {
        // Every window: each value meets the others in every lane.
        let x: [f64; lanes::LANES] = [w[0], w[1], w[2], w[3]];
        // SAFETY: the CPU has AVX2 (checked above).
        let got = unsafe { lanes::exp_avx2(x) };
        for k in 0..lanes::LANES {
            let want = lanes::exp(x[k]);
            assert!(
                got[k].to_bits() == want.to_bits() || (got[k].is_nan() && want.is_nan()),
                "window {n}, lane {k}: exp({}) = {} against {}",
                x[k],
                got[k],
                want
            );
            checked += 1;
        }
    }
    assert!(checked > 600_000, "{checked}");
}

#[test]
fn the_pushes_four_at_a_time_are_the_one_at_a_time_pushes_to_the_bit_and_each_pairs_is_odd() {
    use rand::{Rng, SeedableRng};
    let def = PedestrianDef::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut checked = 0;
    for round in 0..3000 {
        let p = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let v = (rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
        let n = rng.random_range(0..12);
        let mut others: Vec<((f64, f64), (f64, f64))> = (0..n)
            .map(|_| {
                let q = (
                    p.0 + rng.random_range(-3.5..3.5),
                    p.1 + rng.random_range(-3.5..3.5),
                );
                (
                    q,
                    (rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)),
                )
            })
            .collect();
        // The edge cases: someone at the same spot, and one whose interaction vanishes.
        if round % 7 == 0 {
            others.push((p, (0.3, 0.1)));
        }
        if round % 11 == 0 {
            let q = (p.0 + 0.5, p.1);
            let k = 1.0 / def.lambda;
            others.push((q, (v.0 + k, v.1)));
        }
        let mut one = (0.0, 0.0);
        for &(q, w) in &others {
            let g = reference_social(&def, p, v, q, w, 1.0);
            one.0 += g.0;
            one.1 += g.1;
            // One lane alone, at the robot's stretched reach too.
            for reach in [1.0, 2.0] {
                let want = reference_social(&def, p, v, q, w, reach);
                let got = social(&def, p, v, q, w, reach);
                assert_eq!(
                    (want.0.to_bits(), want.1.to_bits()),
                    (got.0.to_bits(), got.1.to_bits()),
                    "round {round}, reach {reach}: {want:?} against {got:?}"
                );
            }
        }
        // Four at a time, each lane's negation handed to the neighbour it came from.
        let mut four = (0.0, 0.0);
        let mut batch = lanes::Batch::default();
        let mut lane_of = [0usize; lanes::LANES];
        let mut found = vec![Pushed::default(); others.len()];
        for (k, &(q, w)) in others.iter().enumerate() {
            lane_of[batch.len] = k;
            if batch.push(q, w) {
                hand_out(&def, p, v, &mut batch, &lane_of, &mut four, &mut found);
            }
        }
        hand_out(&def, p, v, &mut batch, &lane_of, &mut four, &mut found);
        assert_eq!(
            (one.0.to_bits(), one.1.to_bits()),
            (four.0.to_bits(), four.1.to_bits()),
            "round {round}: {one:?} against {four:?}"
        );
        // What each neighbour was handed is its own push from the walker, worked out the
        // other way round (equal as numbers: a zero's sign aside, which no sum can see).
        for (k, &(q, w)) in others.iter().enumerate() {
            let back = reference_social(&def, q, w, p, v, 1.0);
            assert!(
                found[k].force == back,
                "round {round}, neighbour {k}: handed {:?}, its own push {back:?}",
                found[k].force
            );
        }
        checked += others.len();
    }
    assert!(checked > 15_000, "{checked} neighbours checked");
}

/// The neighbour scan (cell by cell, from the members' contiguous copy, each pair worked out
/// once) finds every person within the cut-off and no one else: in a dense crowd of 150 on a
/// 12 m floor (some 30 within 3 m of each), after a second of walking, each walker's summed
/// push from people equals the sum over everyone within the cut-off (to rounding), and to the
/// bit the sum of each neighbour's own push in the person-by-person scan's order (cells by
/// column then row, then by index); its kept near neighbours are exactly those within a
/// step's reach, or it is marked crowded when there are more than it keeps.
#[test]
fn the_cell_by_cell_scan_finds_exactly_the_people_within_the_cutoff() {
    let text = r#"(name: "dense", sim: (duration: 5.0, seed: 3),
        vision: (source: Oracle), controller: Script([]),
        world: (floor: (size: (12.0, 12.0))),
        robot: (start: (x: -5.5, y: -5.5, yaw_deg: 0.0)),
        crowd: (count: 150, area: ((-5.0, -5.0), (5.0, 5.0)), seed: 9))"#;
    let scene = crate::scene::load_str(text, std::path::Path::new("dense.ron")).expect("scene");
    let mut world = crate::world::World::build(&scene).expect("world");
    for _ in 0..60 {
        world.step(scene.sim.dt);
    }
    // The next step evaluates the pushes afresh; the model's buffers then hold what they
    // were worked out from.
    world.crowd.since = 0;
    world.step(scene.sim.dt);
    let def = world.pedestrians.clone();
    let span = def.steps_per_push(scene.sim.dt) as f64 * scene.sim.dt;
    let (crowd, people) = (&world.crowd, &world.people);
    // What the scan must have found, person by person, the slow way.
    let top = people
        .iter()
        .zip(&crowd.velocities)
        .map(|(h, v)| (def.max_speed_factor * h.def.speed).max(v.0.hypot(v.1)))
        .fold(0.0f64, f64::max);
    let near_gap = 2.0 * top * span + NEAR_MARGIN;
    let (mut within_total, mut compared) = (0, 0);
    for (i, h) in people.iter().enumerate() {
        let p = crowd.positions[i];
        let v = crowd.velocities[i];
        let mut want = (0.0, 0.0);
        let mut near = Vec::new();
        // (column, row, index) of each neighbour within the cut-off: the scan's order.
        let cell = |q: (f64, f64)| {
            (
                (q.0 / def.cutoff).floor() as i64,
                (q.1 / def.cutoff).floor() as i64,
            )
        };
        let mut in_order = Vec::new();
        for (j, &q) in crowd.positions.iter().enumerate() {
            let (ex, ey) = (q.0 - p.0, q.1 - p.1);
            let d2 = ex * ex + ey * ey;
            if j == i || d2 > def.cutoff * def.cutoff {
                continue;
            }
            within_total += 1;
            in_order.push((cell(q), j));
            let g = social(&def, p, v, q, crowd.velocities[j], 1.0);
            want.0 += g.0;
            want.1 += g.1;
            if d2.sqrt() - h.def.radius - crowd.radii[j] < near_gap {
                near.push(j as u32);
            }
        }
        let got = &crowd.pushed[i];
        // No obstacles and no groups here: away from the robot's corner the whole push is the
        // people's.
        if p.0.abs() < 3.0 && p.1.abs() < 3.0 {
            compared += 1;
            in_order.sort_unstable();
            let mut exact = (0.0f64, 0.0f64);
            for &(_, j) in &in_order {
                let g = social(&def, p, v, crowd.positions[j], crowd.velocities[j], 1.0);
                exact.0 += g.0;
                exact.1 += g.1;
            }
            assert_eq!(
                (got.force.0.to_bits(), got.force.1.to_bits()),
                (exact.0.to_bits(), exact.1.to_bits()),
                "person {i}: {:?} against the scan-order sum {exact:?}",
                got.force
            );
            let scale = 1e-12 * (1.0 + want.0.abs() + want.1.abs());
            assert!(
                (got.force.0 - want.0).abs() <= scale && (got.force.1 - want.1).abs() <= scale,
                "person {i}: {:?} against {want:?}",
                got.force
            );
        }
        if near.len() > NEAR_KEPT {
            assert_eq!(
                got.clear,
                0.0,
                "person {i}: {} near, not marked crowded",
                near.len()
            );
        } else {
            let mut kept: Vec<u32> = got.near[..got.n_near as usize].to_vec();
            kept.sort_unstable();
            assert_eq!(kept, near, "person {i}'s near neighbours");
        }
    }
    assert!(
        within_total > 150 * 10,
        "a sparse crowd: {within_total} pairs within 3 m"
    );
    assert!(compared > 30, "only {compared} walkers' pushes compared");
}
