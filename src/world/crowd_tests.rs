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
