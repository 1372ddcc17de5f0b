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
    }
}

#[test]
fn the_pushes_four_at_a_time_are_the_one_at_a_time_pushes_to_the_bit() {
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
            let g = social(&def, p, v, q, w, 1.0);
            one.0 += g.0;
            one.1 += g.1;
        }
        let mut four = (0.0, 0.0);
        let mut batch = lanes::Batch::default();
        for &(q, w) in &others {
            if batch.push(q, w) {
                lanes::add_pushes(&def, p, v, &mut batch, &mut four);
            }
        }
        lanes::add_pushes(&def, p, v, &mut batch, &mut four);
        assert_eq!(
            (one.0.to_bits(), one.1.to_bits()),
            (four.0.to_bits(), four.1.to_bits()),
            "round {round}: {one:?} against {four:?}"
        );
        checked += others.len();
    }
    assert!(checked > 15_000, "{checked} neighbours checked");
}
