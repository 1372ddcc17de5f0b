//! The safety layer on hand-made scans.

use super::*;
use crate::control::testkit::{Shape, corridor, points};
use crate::geom::Pose2;

fn fp() -> Footprint {
    Footprint::of(&RobotDef::default())
}

fn situation(points: &[(f64, f64)]) -> Situation<'_> {
    Situation {
        points,
        person: None,
        behind: 0.0,
        max_speed: 1.2,
        closing: 0.0,
        approaching: None,
        walkers: &[],
    }
}

#[test]
fn the_footprint_is_the_p3dx_body_round_the_axle() {
    let f = fp();
    assert!((f.front - f.back - 0.455).abs() < 1e-9, "{f:?}");
    assert!((f.half_width - 0.1905).abs() < 1e-9, "{f:?}");
    assert!(f.front < 0.2 && f.back < -0.25, "{f:?}");
}

#[test]
fn arcs_are_exact() {
    let q = arc_pose(1.0, 1.0, std::f64::consts::PI);
    assert!(q.x.abs() < 1e-9 && (q.y - 2.0).abs() < 1e-9, "{q:?}");
    let q = arc_pose(0.5, 0.0, 2.0);
    assert!((q.x - 1.0).abs() < 1e-12 && q.y == 0.0);
}

/// The strategy drives full speed at a box; the robot, braking at the layer's deceleration
/// with a tick of latency, stops short of it.
#[test]
fn the_safety_layer_stops_before_a_box_the_strategy_drives_at() {
    let def = SafetyDef::default();
    let f = fp();
    let face = 2.0; // the box's near face, world x
    let (mut x, mut v) = (0.0f64, 1.2f64);
    let dt = 1.0 / 30.0;
    let mut pending = WheelCommand { v, w: 0.0 }; // one tick of latency
    let mut stopped_at = None;
    for tick in 0..300 {
        let shapes = [Shape::Segment((face - x, -0.3), (face - x, 0.3))];
        let pts = points(&shapes);
        let (cmd, _) = guard(&def, &f, WheelCommand { v: 1.2, w: 0.0 }, &situation(&pts));
        // the wheels follow the previous command, braking at most at `decel`
        let target = pending.v;
        v = if target < v {
            (v - def.decel * dt).max(target)
        } else {
            target
        };
        pending = cmd;
        x += v * dt;
        assert!(
            x + f.front < face,
            "tick {tick}: the front at {} touches {face}",
            x + f.front
        );
        if v == 0.0 && stopped_at.is_none() {
            stopped_at = Some(x + f.front);
        }
    }
    let front = stopped_at.expect("the robot stopped");
    // and not absurdly early: within the margin and a few centimetres of slack
    assert!(
        face - front < def.margin + 0.15,
        "stopped {} short",
        face - front
    );
}

#[test]
fn walls_alongside_do_not_slow_the_robot() {
    let def = SafetyDef::default();
    let pts = points(&corridor(1.0));
    let cmd = WheelCommand { v: 0.6, w: 0.0 };
    let (out, action) = guard(&def, &fp(), cmd, &situation(&pts));
    assert_eq!(action, Action::Clear);
    assert_eq!(out, cmd);
}

#[test]
fn a_wall_within_the_margin_alongside_does_not_freeze_it_but_turning_into_it_does() {
    let def = SafetyDef::default();
    // a wall 3 cm from the left side
    let y = fp().half_width + 0.03;
    let pts = points(&[Shape::Segment((-3.0, y), (6.0, y))]);
    let (out, _) = guard(
        &def,
        &fp(),
        WheelCommand { v: 0.5, w: 0.0 },
        &situation(&pts),
    );
    assert!(out.v > 0.4, "{out:?}");
    let (out, _) = guard(
        &def,
        &fp(),
        WheelCommand { v: 0.5, w: 1.5 },
        &situation(&pts),
    );
    assert!(out.v < 0.1, "turning into the wall: {out:?}");
}

#[test]
fn a_turn_in_place_that_sweeps_a_corner_into_a_post_is_withheld() {
    let def = SafetyDef::default();
    let f = fp();
    // a thin post beside the front left corner: turning left swings the corner into it,
    // turning right swings it away (and the rear corner's first quarter second misses it)
    let pts = points(&[Shape::Circle((0.16, 0.229), 0.02)]);
    assert!(!pts.is_empty(), "the laser sees the post");
    let s = situation(&pts);
    let (out, action) = guard(&def, &f, WheelCommand { v: 0.0, w: 1.0 }, &s);
    assert_eq!(action, Action::TurnWithheld, "{out:?}");
    assert_eq!(out.w, 0.0);
    let (out, action) = guard(&def, &f, WheelCommand { v: 0.0, w: -1.0 }, &s);
    assert_eq!((out.w, action), (-1.0, Action::Clear));
}

#[test]
fn track_behind_is_the_straight_ground_just_covered() {
    let track: Vec<Pose2> = (0..=10)
        .map(|k| Pose2::new(0.1 * f64::from(k), 0.0, 0.0))
        .collect();
    let now = Pose2::new(1.0, 0.0, 0.0);
    assert!((track_behind(&track, now, 0.05) - 1.0).abs() < 1e-9);
    // turned round since: nothing behind is known
    let now = Pose2::new(1.0, 0.0, std::f64::consts::PI);
    assert_eq!(track_behind(&track, now, 0.05), 0.0);
    // standing at the start: nothing
    assert_eq!(
        track_behind(&[Pose2::default()], Pose2::default(), 0.05),
        0.0
    );
    // forward 1 m, then 0.2 m back over it: the poses just reversed over lie ahead and
    // the 0.8 m behind are still known (backing off used to end after a centimetre here)
    let mut back = track.clone();
    back.extend((1..=4).map(|k| Pose2::new(1.0 - 0.05 * f64::from(k), 0.0, 0.0)));
    let now = Pose2::new(0.8, 0.0, 0.0);
    assert!((track_behind(&back, now, 0.05) - 0.8).abs() < 1e-9);
}

#[test]
fn a_person_closing_in_is_backed_away_from_only_over_known_ground() {
    let def = SafetyDef::default();
    let person = (0.35, 0.0);
    let pts = points(&[Shape::Circle((person.0 + 0.25 + 0.17, 0.0), 0.25)]);
    let mut s = situation(&pts);
    s.person = Some(person);
    // never driven: stands
    let (out, action) = guard(&def, &fp(), WheelCommand::STOP, &s);
    assert_eq!((out, action), (WheelCommand::STOP, Action::Clear));
    // 1 m of its own track behind it: backs off
    s.behind = 1.0;
    let (out, action) = guard(&def, &fp(), WheelCommand::STOP, &s);
    assert!(matches!(action, Action::BackOff { .. }), "{action:?}");
    assert!((out.v + def.back_speed).abs() < 1e-12, "{out:?}");
    // the laser cannot see straight behind the chassis (its blind 120 degrees): the same
    // scan with a wall right behind the robot has no return there, which is why the layer
    // trusts only the track
    let mut shapes = vec![Shape::Circle((person.0 + 0.25 + 0.17, 0.0), 0.25)];
    shapes.push(Shape::Segment((-0.35, -0.2), (-0.35, 0.2)));
    assert!(points(&shapes).iter().all(|p| p.0 > -0.3));
    // far enough away: no back-off
    s.points = &[];
    s.person = Some((0.9, 0.0));
    let (_, action) = guard(&def, &fp(), WheelCommand::STOP, &s);
    assert_eq!(action, Action::Clear);
}

#[test]
fn something_walking_at_the_robot_gets_room_when_the_way_back_is_known() {
    let def = SafetyDef::default();
    // A bystander 0.4 m ahead (not the tracked person), 1 m of track behind.
    let pts = [(0.4, 0.05)];
    let mut s = situation(&pts);
    s.behind = 1.0;
    s.approaching = Some(((0.4, 0.05), 0.5));
    let (out, action) = guard(&def, &fp(), WheelCommand { v: 0.0, w: 0.0 }, &s);
    assert!(matches!(action, Action::BackOff { .. }), "{action:?}");
    // a little faster than the walker closes in, so that the gap holds
    assert!((out.v + 0.55).abs() < 1e-12, "{out:?}");
    assert_eq!(out.w, 0.0, "{out:?}");
    // The strategy driving forward (round it, say) does not keep the robot in their way.
    let ahead = WheelCommand { v: 0.3, w: -0.4 };
    let (out, action) = guard(&def, &fp(), ahead, &s);
    assert!(matches!(action, Action::BackOff { .. }), "{action:?}");
    assert!((out.v + 0.55).abs() < 1e-12 && out.w == 0.0, "{out:?}");
    // A slow walker: backed off from at `back_speed`; a fast one: at most the top speed.
    s.approaching = Some(((0.4, 0.05), 0.1));
    let (out, _) = guard(&def, &fp(), ahead, &s);
    assert!((out.v + def.back_speed).abs() < 1e-12, "{out:?}");
    s.approaching = Some(((0.4, 0.05), 3.0));
    let (out, _) = guard(&def, &fp(), ahead, &s);
    assert!((out.v + s.max_speed).abs() < 1e-12, "{out:?}");
    s.approaching = Some(((0.4, 0.05), 0.5));
    // Nothing known behind: it stands.
    s.behind = 0.0;
    let (out, action) = guard(&def, &fp(), WheelCommand { v: 0.0, w: 0.0 }, &s);
    assert!(!matches!(action, Action::BackOff { .. }), "{action:?}");
    assert!(out.v >= 0.0, "{out:?}");
}

/// Every sample of the arc against every point (the same points, limit and samples): the
/// sweep as it was before the skipping, kept to check that the skipping finds the same first
/// contact.
fn first_contact_every_sample(
    sweep: &Sweep,
    (v, w, t_max): (f64, f64, f64),
    fp: &Footprint,
) -> Option<f64> {
    let Sweep { near, limit, steps } = sweep;
    let (limit, steps) = (*limit, *steps);
    (1..=steps)
        .map(|k| t_max * k as f64 / steps as f64)
        .find(|&t| {
            let q = arc_pose(v, w, t);
            let bound = v.abs() * t + fp.reach() + limit + 1e-9;
            near.iter().filter(|p| p.0 <= bound).any(|p| {
                let (x, y) = q.inverse_transform_point(p.1, p.2);
                let c2 = clearance_squared(fp, x, y);
                c2 <= 0.0 || c2 < limit * limit
            })
        })
}

/// The sweep that skips samples a point cannot touch finds, to the bit, the contact that
/// trying every point at every sample finds: scans of scattered points, posts and walls
/// alongside, arcs forward, back, turning in place and standing, margins from none to 0.3 m.
#[test]
fn skipping_samples_finds_the_same_first_contact() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(17);
    let fp = fp();
    let (mut hits, mut misses) = (0, 0);
    for case in 0..3000 {
        let n = rng.random_range(0..60);
        let spread = rng.random_range(0.3..4.0);
        let mut pts: Vec<(f64, f64)> = (0..n)
            .map(|_| {
                (
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                )
            })
            .collect();
        if case % 3 == 0 {
            // a wall alongside, a few centimetres to a few decimetres off
            let off = fp.half_width + rng.random_range(0.0..0.3);
            pts.extend((0..40).map(|i| (-1.0 + 0.05 * i as f64, off)));
        }
        let v = match case % 5 {
            0 => 0.0,
            1 => -rng.random_range(0.0..0.6),
            _ => rng.random_range(0.0..1.2),
        };
        let w = match case % 4 {
            0 => 0.0,
            _ => rng.random_range(-1.5..1.5),
        };
        let margin = [0.0, 0.05, 0.15, 0.3][case % 4];
        let t_max = rng.random_range(0.1..3.0);
        let got = first_contact(&pts, v, w, &fp, margin, t_max);
        let sweep = sweep_of(&pts, (v, w, t_max), &fp, margin);
        let want = first_contact_every_sample(&sweep, (v, w, t_max), &fp);
        assert_eq!(
            got.map(f64::to_bits),
            want.map(f64::to_bits),
            "case {case}: v {v}, w {w}, margin {margin}, t_max {t_max}: {got:?} against {want:?}"
        );
        if got.is_some() {
            hits += 1;
        } else {
            misses += 1;
        }
    }
    // both outcomes are well represented
    assert!(
        hits > 500 && misses > 500,
        "{hits} contacts, {misses} clear"
    );
}

/// Issue 16: where walkers will be (`Situation::walkers`) bounds the sweep ahead like a scan
/// point, and only the sweep ahead: a turn in place is not withheld for it.
#[test]
fn walkers_where_they_will_be_slow_the_robot_ahead_and_leave_turns_alone() {
    let def = SafetyDef::default();
    let drive = WheelCommand { v: 1.0, w: 0.0 };
    let s = situation(&[]);
    assert_eq!(guard(&def, &fp(), drive, &s).1, Action::Clear);
    // a walker about to cross 0.6 m ahead of the front
    let ahead = [(fp().front + 0.6, 0.0), (fp().front + 0.6, 0.1)];
    let mut s = situation(&[]);
    s.walkers = &ahead;
    let (out, action) = guard(&def, &fp(), drive, &s);
    assert!(matches!(action, Action::Slowed { .. }), "{action:?}");
    assert!(out.v < 0.9, "{out:?}");
    // the same as scan points slows it alike
    let same = situation(&ahead);
    assert_eq!(guard(&def, &fp(), drive, &same).0, out);
    // a walker's future place right beside the chassis does not withhold a turn in place
    let beside = [(0.0, fp().half_width + 0.02)];
    let turn = WheelCommand { v: 0.0, w: 1.0 };
    let mut s = situation(&[]);
    s.walkers = &beside;
    assert_eq!(guard(&def, &fp(), turn, &s), (turn, Action::Clear));
    let as_points = situation(&beside);
    assert_ne!(guard(&def, &fp(), turn, &as_points).1, Action::Clear);
}
