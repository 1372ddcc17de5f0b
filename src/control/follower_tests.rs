//! Unit tests of the follower on hand-built observations: no GPU, no physics.

use super::*;
use crate::control::{AfterAvoid, AvoidEnd};
use crate::types::{Detection, LaserScan};

fn follower() -> Follower {
    follower_with(|_| {})
}

/// A follower with the default parameters but no speed ramp (`max_accel` and
/// `max_turn_accel` infinite), so that one tick's command shows the state machine's decision;
/// `edit` may set a ramp back.
fn follower_with(edit: impl FnOnce(&mut FollowerDef)) -> Follower {
    let mut def = FollowerDef {
        max_accel: f64::INFINITY,
        max_turn_accel: f64::INFINITY,
        ..FollowerDef::default()
    };
    edit(&mut def);
    Follower::new(&def, &RobotDef::default())
}

/// A detection of the target at (x, y) in the robot frame.
fn det(x: f64, y: f64) -> Detection {
    Detection {
        cx: 160.0,
        cy: 120.0,
        pixels: 400,
        bbox: [150, 100, 170, 140],
        rel_size: 400.0 / 76800.0,
        bearing: y.atan2(x),
        range: x.hypot(y),
        x,
        y,
    }
}

use crate::control::testkit::{Shape, hit, scan_at as scan};

fn obs<'a>(
    t: f64,
    odom: Pose2,
    scan: Option<&'a LaserScan>,
    frame_time: Option<f64>,
    detection: Option<&'a Detection>,
) -> Observation<'a> {
    Observation {
        time: t,
        odom,
        scan,
        frame_time,
        detection,
        sonar: &[],
    }
}

const HOME: Pose2 = Pose2::new(0.0, 0.0, 0.0);

/// The state changes logged since the last call: (from, to, cause).
fn transitions(f: &mut Follower) -> Vec<(State, State, Cause)> {
    f.drain_events()
        .filter_map(|e| match e {
            ControlEvent::State {
                from, to, cause, ..
            } => Some((from, to, cause)),
            ControlEvent::DummyPoint { .. } | ControlEvent::Track(_) => None,
        })
        .collect()
}

/// Both coordinates of `p` within 5 mm of `q`'s (the logs' precision is 1 cm).
fn near(p: (f64, f64), q: (f64, f64)) -> bool {
    (p.0 - q.0).abs() < 0.005 && (p.1 - q.1).abs() < 0.005
}

/// A follower that saw the target at (x, y) at t = 0 from the origin; events drained.
fn following(f: &mut Follower, x: f64, y: f64) -> WheelCommand {
    let d = det(x, y);
    let cmd = f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    f.drain_events().for_each(drop);
    cmd
}

/// Drives a follower from `following` into `Reacquire` by frames without the target.
fn lose(f: &mut Follower) {
    for k in 1..=6 {
        let t = 0.1 * k as f64;
        f.update(&obs(t, HOME, None, Some(t), None));
    }
    assert_eq!(f.state(), State::Reacquire);
    f.drain_events().for_each(drop);
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn search_turns_in_place_until_the_first_detection() {
    let mut f = follower();
    let cmd = f.update(&obs(0.0, HOME, None, None, None));
    assert_eq!(f.state(), State::Search);
    assert_eq!(cmd, WheelCommand { v: 0.0, w: 0.8 });
    // a frame without the target changes nothing
    let cmd = f.update(&obs(0.07, HOME, None, Some(0.07), None));
    assert_eq!((f.state(), cmd.v), (State::Search, 0.0));
    assert!(transitions(&mut f).is_empty());

    let d = det(3.0, 0.5);
    let cmd = f.update(&obs(0.13, HOME, None, Some(0.13), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    let tr = transitions(&mut f);
    assert_eq!(tr.len(), 1);
    assert_eq!((tr[0].0, tr[0].1), (State::Search, State::Follow));
    let Cause::TargetSeen { d, theta } = tr[0].2 else {
        panic!("{:?}", tr[0].2)
    };
    assert!((d - 3.04).abs() < 0.005 && (theta.to_degrees() - 9.5).abs() < 0.05);
    assert_eq!(
        tr[0].2.to_string(),
        "target seen at D = 3.04 m, theta = 9.5 deg"
    );
    assert!(cmd.v > 0.0 && cmd.w > 0.0, "{cmd:?}");
}

#[test]
fn between_frames_the_estimate_moves_with_odometry() {
    let mut f = follower();
    following(&mut f, 2.0, 0.0);
    let d = det(2.0, 0.0);
    // same frame (time 0) still the latest: drove 0.5 m straight
    let cmd = f.update(&obs(
        0.2,
        Pose2::new(0.5, 0.0, 0.0),
        None,
        Some(0.0),
        Some(&d),
    ));
    assert!(close(cmd.v, 0.5), "{cmd:?}");
    // and turned left by 0.3 rad: the person is now to the right, out of the tolerance
    let cmd = f.update(&obs(
        0.3,
        Pose2::new(0.5, 0.0, 0.3),
        None,
        Some(0.0),
        Some(&d),
    ));
    assert_eq!(cmd.v, 0.0);
    assert!(cmd.w < 0.0, "{cmd:?}");
    assert_eq!(f.state(), State::Follow);
    assert!(transitions(&mut f).is_empty());
}

#[test]
fn follow_turns_into_reacquire_after_lost_after() {
    let mut f = follower();
    following(&mut f, 2.0, 0.0);
    for k in 1..=5 {
        let t = 0.1 * k as f64;
        f.update(&obs(t, HOME, None, Some(t), None));
        assert_eq!(f.state(), State::Follow, "still within lost_after at {t}");
    }
    let cmd = f.update(&obs(0.6, HOME, None, Some(0.6), None));
    assert_eq!(f.state(), State::Reacquire);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Follow, State::Reacquire));
    let Cause::TargetUnseen {
        unseen,
        lost_after,
        last,
    } = tr[0].2
    else {
        panic!("{:?}", tr[0].2)
    };
    assert!((unseen - 0.6).abs() < 0.005 && lost_after == 0.5 && near(last, (2.0, 0.0)));
    assert_eq!(f.last_seen(), Some((2.0, 0.0)));
    // the last-seen position is straight ahead: drive there at the fast speed
    assert_eq!(cmd, WheelCommand { v: 0.6, w: 0.0 });
}

#[test]
fn reacquire_follows_on_the_first_detection() {
    let mut f = follower();
    following(&mut f, 2.0, 0.0);
    lose(&mut f);
    let d = det(2.5, -0.2);
    f.update(&obs(0.7, HOME, None, Some(0.7), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Reacquire, State::Follow));
    assert!(
        matches!(tr[0].2, Cause::TargetSeenAgain { d, .. } if (d - 2.51).abs() < 0.005),
        "{:?}",
        tr[0].2
    );
}

#[test]
fn reacquire_searches_on_arrival_unseen() {
    let mut f = follower();
    following(&mut f, 2.0, 0.0);
    lose(&mut f);
    let cmd = f.update(&obs(0.7, Pose2::new(1.0, 0.0, 0.0), None, Some(0.7), None));
    assert_eq!((f.state(), cmd.v), (State::Reacquire, 0.6));
    let cmd = f.update(&obs(
        2.5,
        Pose2::new(1.85, 0.05, 0.0),
        None,
        Some(2.5),
        None,
    ));
    assert_eq!(f.state(), State::Search);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Reacquire, State::Search));
    assert!(
        matches!(tr[0].2, Cause::ReachedLastSeen { last } if near(last, (2.0, 0.0))),
        "{:?}",
        tr[0].2
    );
    assert_eq!(cmd.v, 0.0);
    assert!(close(cmd.w.abs(), 0.8));
}

#[test]
fn reacquire_searches_when_something_stands_at_the_last_seen_position() {
    let mut f = follower();
    following(&mut f, 0.8, 0.0);
    lose(&mut f);
    // an undetected person right at the last-seen position, within obstacle range
    let s = scan(0.7, &[Shape::Circle((0.85, 0.0), 0.25)]);
    f.update(&obs(0.7, HOME, Some(&s), Some(0.7), None));
    assert_eq!(f.state(), State::Search);
    let tr = transitions(&mut f);
    assert!(
        matches!(tr[0].2, Cause::SomethingAtLastSeen { .. }),
        "{:?}",
        tr[0].2
    );
}

/// Issue 7 (lost_corner): a wall that passes near the last-seen position, the corner the person
/// went round, is not someone standing there: the robot goes round it, it does not search.
#[test]
fn issue_7_a_wall_beside_the_last_seen_position_is_avoided_not_taken_for_the_person() {
    let mut f = follower();
    following(&mut f, 1.6, 0.0);
    lose(&mut f);
    // a long wall on the left, from 0.45 m from the laser to well past the last-seen
    // position, 0.2 m beside it: inside person_radius of it, but far longer than a person
    // (issue 17: 0.2 m, not 0.3 m, so that it is in the swept path ahead)
    let s = scan(0.7, &[Shape::Segment((0.5, 0.2), (3.0, 0.2))]);
    f.update(&obs(0.7, HOME, Some(&s), Some(0.7), None));
    assert_eq!(f.state(), State::Avoid, "{:?}", transitions(&mut f));
}

/// A follower following a target at `target`, then shown `scan` with an obstacle: in Avoid.
/// Returns the dummy point (odometry frame = robot frame here).
fn avoiding(f: &mut Follower, target: (f64, f64), s: &LaserScan) -> (f64, f64) {
    let d = det(target.0, target.1);
    f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    f.drain_events().for_each(drop);
    let cmd = f.update(&obs(0.1, HOME, Some(s), Some(0.0), Some(&d)));
    assert_eq!(f.state(), State::Avoid);
    assert_eq!(cmd.v, 0.0, "turns to face the dummy point first");
    let events: Vec<ControlEvent> = f.drain_events().collect();
    assert_eq!(events.len(), 2, "{events:?}");
    let ControlEvent::State {
        from, to, cause, ..
    } = &events[0]
    else {
        panic!("{events:?}")
    };
    assert_eq!((*from, *to), (State::Follow, State::Avoid));
    assert!(
        matches!(cause, Cause::Obstacle { range, .. } if (range - 0.38).abs() < 0.005),
        "{cause:?}"
    );
    let ControlEvent::DummyPoint { x, y, .. } = events[1] else {
        panic!("{events:?}")
    };
    assert_eq!(f.dummy_point(), Some((x, y)));
    (x, y)
}

/// A box face 0.55 m ahead of the robot's origin (0.38 m from the laser) from y0 to y1.
fn face(y0: f64, y1: f64) -> LaserScan {
    scan(0.1, &[Shape::Segment((0.55, y0), (0.55, y1))])
}

#[test]
fn follow_avoids_an_obstacle_in_the_sector() {
    let mut f = follower();
    avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
}

#[test]
fn an_obstacle_outside_the_sector_or_the_range_is_ignored() {
    let mut f = follower();
    let d = det(3.0, 0.0);
    f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    // 0.38 m from the laser but 60 degrees to the side; and 0.8 m ahead
    let s = scan(
        0.1,
        &[
            Shape::Circle((0.3, 0.5), 0.05),
            Shape::Segment((1.0, -0.2), (1.0, 0.2)),
        ],
    );
    let cmd = f.update(&obs(0.1, HOME, Some(&s), Some(0.0), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    assert!(cmd.v > 0.0);
}

/// The obstacle's returns, robot frame.
fn points(s: &LaserScan) -> Vec<Return> {
    avoid::returns(s, s.frame)
}

#[test]
fn dummy_point_is_on_the_side_nearer_the_target_and_clears_the_edge() {
    let clearance = RobotDef::default().body_size[1] / 2.0 + FollowerDef::default().dummy_margin;
    // target left of the obstacle's left edge (5.2 deg) -> left; mirrored -> right
    for (target, (y0, y1), left) in [
        ((4.0, 0.6), (-0.3, 0.05), true),
        ((4.0, -0.6), (-0.05, 0.3), false),
    ] {
        let mut f = follower();
        let s = face(y0, y1);
        let d = avoiding(&mut f, target, &s);
        let pts = points(&s);
        let edge = if left {
            pts.iter()
                .max_by(|a, b| a.bearing().total_cmp(&b.bearing()))
        } else {
            pts.iter()
                .min_by(|a, b| a.bearing().total_cmp(&b.bearing()))
        }
        .copied()
        .expect("the face is seen");
        let b = d.1.atan2(d.0);
        if left {
            assert!(
                d.1 > 0.0 && b > edge.bearing(),
                "{d:?} not left of {edge:?}"
            );
        } else {
            assert!(
                d.1 < 0.0 && b < edge.bearing(),
                "{d:?} not right of {edge:?}"
            );
        }
        assert!(
            edge.distance_to(d) >= clearance,
            "{d:?} only {} from the edge",
            edge.distance_to(d)
        );
        let nearest = pts
            .iter()
            .map(|p| p.distance_to(d))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest >= clearance - 1e-9, "{nearest}");
    }
}

#[test]
fn a_target_behind_the_obstacle_goes_round_the_nearer_edge() {
    // the face runs from -10 to +35 deg, the target at +8.5 deg: the right edge is nearer
    let mut f = follower();
    let d = avoiding(&mut f, (4.0, 0.6), &face(-0.1, 0.385));
    assert!(d.1 < -0.1, "{d:?}");
}

#[test]
fn avoid_follows_when_the_target_is_seen_at_the_dummy_point() {
    let mut f = follower();
    let (x, y) = avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
    let at = Pose2::new(x + 0.05, y, 0.0);
    let empty = scan(1.0, &[]);
    let d = det(2.5, -0.1);
    f.update(&obs(1.0, at, Some(&empty), Some(1.0), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Avoid, State::Follow));
    assert_eq!(
        tr[0].2,
        Cause::AvoidEnded {
            end: AvoidEnd::Reached { at: (x, y) },
            next: AfterAvoid::TargetInView,
        }
    );
}

#[test]
fn reacquire_avoids_then_reacquires_when_the_target_is_not_seen() {
    let mut f = follower();
    following(&mut f, 3.0, 0.0);
    lose(&mut f);
    let s = scan(0.7, &[Shape::Segment((0.55, -0.15), (0.55, 0.15))]);
    f.update(&obs(0.7, HOME, Some(&s), Some(0.7), None));
    assert_eq!(f.state(), State::Avoid);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Reacquire, State::Avoid));
    let (x, y) = f.dummy_point().expect("a dummy point");
    let empty = scan(2.0, &[]);
    f.update(&obs(
        2.0,
        Pose2::new(x, y, 1.0),
        Some(&empty),
        Some(2.0),
        None,
    ));
    assert_eq!(f.state(), State::Reacquire);
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Avoid, State::Reacquire));
    let Cause::AvoidEnded {
        end: AvoidEnd::Reached { at },
        next: AfterAvoid::GoingToLastSeen { last },
    } = tr[0].2
    else {
        panic!("{:?}", tr[0].2)
    };
    assert_eq!(at, (x, y));
    assert!(near(last, (3.0, 0.0)), "{last:?}");
}

#[test]
fn avoid_replans_for_a_new_obstacle_and_gives_up_in_time() {
    let mut f = follower();
    let (x, y) = avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
    // facing the dummy point, something new on the way there
    let facing = Pose2::new(0.0, 0.0, y.atan2(x));
    let s = scan(0.2, &[Shape::Circle((0.65, 0.0), 0.1)]);
    let d = det(3.0, 0.0);
    f.update(&obs(0.2, facing, Some(&s), Some(0.2), Some(&d)));
    assert_eq!(f.state(), State::Avoid);
    let events: Vec<ControlEvent> = f.drain_events().collect();
    assert!(
        matches!(events.as_slice(), [ControlEvent::DummyPoint { .. }]),
        "{events:?}"
    );
    let moved = f.dummy_point().expect("re-planned");
    assert!(moved != (x, y));
    // the robot never gets there: give up after avoid_timeout
    f.update(&obs(10.05, facing, Some(&s), Some(10.05), None));
    assert_eq!(f.state(), State::Avoid);
    f.update(&obs(10.2, facing, Some(&s), Some(10.2), None));
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Avoid, State::Reacquire));
    assert!(
        matches!(
            tr[0].2,
            Cause::AvoidEnded {
                end: AvoidEnd::GaveUp { .. },
                ..
            }
        ),
        "{:?}",
        tr[0].2
    );
    // the obstacle is still in the way to the last-seen position: a new plan, on the other
    // side than the one given up on, so the give-up never replays the same plan
    assert_eq!((tr[1].0, tr[1].1), (State::Reacquire, State::Avoid));
    let again = f.dummy_point().expect("a new plan");
    let side = |p: (f64, f64)| facing.inverse_transform_point(p.0, p.1).1.signum();
    assert_eq!(side(again), -side(moved), "{moved:?} then {again:?}");
}

#[test]
fn the_persons_own_returns_never_trigger_avoid() {
    // the person's body, 0.45 m ahead of the robot (0.28 m from the laser)
    let body = scan(0.1, &[Shape::Circle((0.7, 0.0), 0.25)]);
    let d = det(0.45, 0.0);
    // the paper's values: in the stop band, so standing anyway
    let mut f = follower();
    f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    let cmd = f.update(&obs(0.1, HOME, Some(&body), Some(0.1), Some(&d)));
    assert_eq!((f.state(), cmd.v), (State::Follow, 0.0));
    // a short follow distance: the robot drives on with the person inside obstacle range
    let short = |def: &mut FollowerDef| {
        def.follow_distance = 0.4;
        def.obstacle_range = 0.39;
    };
    let mut f = follower_with(short);
    f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    let cmd = f.update(&obs(0.1, HOME, Some(&body), Some(0.1), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    assert!(cmd.v > 0.0, "{cmd:?}");
    assert!(transitions(&mut f).iter().all(|t| t.1 != State::Avoid));
    // the same returns with no person exclusion are an obstacle: the test means something
    let mut f = follower_with(|def| {
        short(def);
        def.person_radius = 0.0;
    });
    f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    f.update(&obs(0.1, HOME, Some(&body), Some(0.1), Some(&d)));
    assert_eq!(f.state(), State::Avoid);
}

#[test]
fn stop_band_stands_and_keeps_facing_the_person() {
    for (dist, theta) in [
        (1.0, 0.0),
        (1.0, 0.3),
        (1.0, -0.05),
        (0.8, -0.3),
        (0.8, 0.05),
        (0.5, 1.0),
    ] {
        let mut f = follower();
        let cmd = following(&mut f, dist * f64::cos(theta), dist * f64::sin(theta));
        assert_eq!(cmd.v, 0.0, "D = {dist}, theta = {theta}");
        if theta == 0.0 {
            assert!(cmd.w.abs() < 1e-12);
        } else {
            assert_eq!(
                cmd.w.signum(),
                f64::signum(theta),
                "D = {dist}, theta = {theta}: {cmd:?}"
            );
        }
    }
}

#[test]
fn forward_speed_grows_with_distance_and_is_capped() {
    // the cap: max_speed 1.2, or the P3-DX's wheels' 12.3 rad/s x 0.0975 m if less
    let cap = f64::min(1.2, 12.3 * 0.0975);
    let mut last = 0.0;
    for dist in [1.05, 1.2, 1.5, 2.0, 2.2, 3.0, 10.0] {
        let cmd = following(&mut follower(), dist, 0.0);
        assert!(
            close(cmd.v, f64::min(dist - 1.0, cap)),
            "D = {dist}: {cmd:?}"
        );
        assert!(cmd.v >= last);
        last = cmd.v;
    }
    assert_eq!(last, cap);
    let cmd = following(&mut follower_with(|d| d.max_speed = 0.5), 3.0, 0.0);
    assert_eq!(cmd.v, 0.5);
    // the robot's own top speed caps too
    let slow = RobotDef {
        max_wheel_speed: 5.0,
        ..RobotDef::default()
    };
    let unramped = FollowerDef {
        max_accel: f64::INFINITY,
        max_turn_accel: f64::INFINITY,
        ..FollowerDef::default()
    };
    let mut f = Follower::new(&unramped, &slow);
    let cmd = following(&mut f, 5.0, 0.0);
    assert!(close(cmd.v, 5.0 * 0.0975));
    // and turning is capped at max_turn_rate
    let cmd = following(&mut follower(), -1.0, 0.1);
    assert_eq!(cmd, WheelCommand { v: 0.0, w: 2.0 });
}

#[test]
fn odd_input_never_gives_nan() {
    let mut nan = scan(0.1, &[]);
    nan.ranges.iter_mut().step_by(3).for_each(|r| *r = f32::NAN);
    let mut neg = scan(0.2, &[]);
    neg.ranges.iter_mut().for_each(|r| *r = f32::NEG_INFINITY);
    let mut none = scan(0.3, &[]);
    none.ranges.clear();
    let mut bad_angles = scan(0.4, &[Shape::Circle((1.0, 0.0), 0.2)]);
    bad_angles.angle_increment = f32::NAN;
    bad_angles.range_min = f32::NAN;
    let good = det(3.0, 0.0);
    let broken = det(f64::NAN, 1.0);
    let mut f = follower();
    let max = f.def().max_speed;
    let wmax = f.def().max_turn_rate;
    let cases: Vec<Observation> = vec![
        obs(0.0, HOME, Some(&nan), Some(0.0), Some(&good)),
        obs(0.1, HOME, Some(&neg), Some(0.1), Some(&good)),
        obs(0.2, HOME, Some(&none), Some(0.2), Some(&good)),
        obs(0.3, HOME, Some(&bad_angles), Some(0.3), Some(&broken)),
        obs(f64::NAN, HOME, Some(&nan), Some(f64::NAN), None),
        obs(
            0.5,
            Pose2::new(f64::NAN, 0.0, 0.0),
            Some(&neg),
            Some(0.5),
            Some(&good),
        ),
        obs(
            f64::INFINITY,
            Pose2::new(0.0, 0.0, f64::INFINITY),
            None,
            None,
            Some(&broken),
        ),
        obs(0.7, HOME, Some(&neg), None, Some(&good)),
    ];
    for (i, o) in cases.iter().enumerate() {
        let cmd = f.update(o);
        assert!(cmd.v.is_finite() && cmd.w.is_finite(), "case {i}: {cmd:?}");
        assert!(
            (0.0..=max).contains(&cmd.v) && cmd.w.abs() <= wmax,
            "case {i}: {cmd:?}"
        );
    }
    // something closer than range_min everywhere: never forward
    let mut f = follower();
    following(&mut f, 3.0, 0.0);
    let cmd = f.update(&obs(0.1, HOME, Some(&neg), Some(0.1), Some(&good)));
    assert_eq!(cmd.v, 0.0);
}

#[test]
fn hard_stop_turns_instead_of_driving_into_a_near_return() {
    // a narrow watched sector: the post at 18 deg is not in the sector, but in the swath;
    // issue 17: the trigger is the swept path, so it is avoided, turning first
    let mut f = follower_with(|d| d.obstacle_sector_deg = 10.0);
    following(&mut f, 3.0, 0.0);
    let s = scan(0.1, &[Shape::Circle((0.36, 0.12), 0.02)]);
    let d = det(3.0, 0.0);
    let cmd = f.update(&obs(0.1, HOME, Some(&s), Some(0.1), Some(&d)));
    assert_eq!(f.state(), State::Avoid);
    assert_eq!(cmd.v, 0.0);
}

#[test]
fn events_serialize_to_the_logged_shape() {
    let e = ControlEvent::State {
        t: 1.5,
        from: State::Search,
        to: State::Follow,
        cause: Cause::TargetSeen {
            d: 3.04,
            theta: 9.5f64.to_radians(),
        },
    };
    assert_eq!(
        serde_json::to_string(&e).expect("serializes"),
        r#"{"event":"state","t":1.5,"from":"Search","to":"Follow","reason":"target seen at D = 3.04 m, theta = 9.5 deg","cause":"target_seen"}"#
    );
    let e = ControlEvent::DummyPoint {
        t: 2.0,
        x: 1.25,
        y: -0.5,
    };
    assert_eq!(
        serde_json::to_string(&e).expect("serializes"),
        r#"{"event":"dummy_point","t":2.0,"x":1.25,"y":-0.5}"#
    );
}

#[test]
fn closed_loop_unicycle_settles_at_the_follow_distance() {
    // control at 60 Hz, camera at 15 Hz, laser at 10 Hz; odometry is exact
    let dt = 1.0 / 60.0;
    let target = (4.0, 0.0);
    let mut pose = Pose2::new(0.0, 0.0, 0.4);
    let mut f = follower();
    let (mut frame, mut det_now): (Option<f64>, Option<Detection>) = (None, None);
    let mut sc: Option<LaserScan> = None;
    let mut min_d = f64::INFINITY;
    for k in 0..(20 * 60) {
        let t = k as f64 * dt;
        let (tx, ty) = pose.inverse_transform_point(target.0, target.1);
        if k % 4 == 0 {
            frame = Some(t);
            det_now = (tx > 0.0 && ty.atan2(tx).abs() < 65f64.to_radians()).then(|| det(tx, ty));
        }
        if k % 6 == 0 {
            sc = Some(scan(t, &[Shape::Circle((tx, ty), 0.2)]));
        }
        let cmd = f.update(&obs(t, pose, sc.as_ref(), frame, det_now.as_ref()));
        assert!(cmd.v.is_finite() && cmd.w.is_finite());
        assert!(
            matches!(f.state(), State::Search | State::Follow),
            "{:?} at {t}",
            f.state()
        );
        // unicycle, midpoint heading
        let yaw = pose.yaw + 0.5 * cmd.w * dt;
        pose = Pose2::new(
            pose.x + cmd.v * dt * yaw.cos(),
            pose.y + cmd.v * dt * yaw.sin(),
            wrap_angle(pose.yaw + cmd.w * dt),
        );
        min_d = min_d.min(pose.distance_to(target.0, target.1));
    }
    let end = pose.distance_to(target.0, target.1);
    assert!((0.95..=1.1).contains(&end), "ended {end} m away");
    assert!(min_d >= 0.8, "overshot to {min_d} m");
    assert_eq!(f.state(), State::Follow);
}

#[test]
fn closed_loop_unicycle_goes_round_a_post_and_follows_on() {
    // a post of 0.3 m radius in the way of a person standing 4.5 m away (just visible past it); the camera
    // does not see through the post
    let dt = 1.0 / 60.0;
    let (post, post_r) = ((2.0, 0.35), 0.3);
    let person = (4.5, 0.0);
    let mut pose = HOME;
    let mut f = follower();
    let (mut frame, mut det_now): (Option<f64>, Option<Detection>) = (None, None);
    let mut sc: Option<LaserScan> = None;
    let mut entered = Vec::new();
    let mut min_gap = f64::INFINITY;
    for k in 0..(40 * 60) {
        let t = k as f64 * dt;
        let here = |p: (f64, f64)| pose.inverse_transform_point(p.0, p.1);
        let (tx, ty) = here(person);
        let (px, py) = here(post);
        if k % 4 == 0 {
            frame = Some(t);
            let hidden = hit(
                (0.0, 0.0),
                (tx / tx.hypot(ty), ty / tx.hypot(ty)),
                Shape::Circle((px, py), post_r),
            )
            .is_some_and(|s| s < tx.hypot(ty));
            let in_view = tx > 0.0 && ty.atan2(tx).abs() < 65f64.to_radians();
            det_now = (in_view && !hidden).then(|| det(tx, ty));
        }
        if k % 6 == 0 {
            let body = Shape::Circle(
                (tx + 0.25 * tx / tx.hypot(ty), ty + 0.25 * ty / tx.hypot(ty)),
                0.25,
            );
            sc = Some(scan(t, &[Shape::Circle((px, py), post_r), body]));
        }
        let cmd = f.update(&obs(t, pose, sc.as_ref(), frame, det_now.as_ref()));
        entered.extend(transitions(&mut f).into_iter().map(|t| t.1));
        let yaw = pose.yaw + 0.5 * cmd.w * dt;
        pose = Pose2::new(
            pose.x + cmd.v * dt * yaw.cos(),
            pose.y + cmd.v * dt * yaw.sin(),
            wrap_angle(pose.yaw + cmd.w * dt),
        );
        min_gap = min_gap.min(pose.distance_to(post.0, post.1) - post_r);
    }
    assert!(entered.contains(&State::Avoid), "{entered:?}");
    let half_width = RobotDef::default().body_size[1] / 2.0;
    assert!(min_gap > half_width, "came within {min_gap} m of the post");
    let end = pose.distance_to(person.0, person.1);
    assert!(
        (0.95..=1.15).contains(&end),
        "ended {end} m away: {entered:?}"
    );
    assert_eq!(f.state(), State::Follow);
}

/// Issue 7: commands ramp at `max_accel` / `max_turn_accel` (a step from standing to full
/// speed made the simulated wheels slip and the odometry drift), but the hard stop does not.
#[test]
fn issue_7_commands_ramp_but_the_hard_stop_does_not() {
    let def = FollowerDef::default();
    let mut f = Follower::new(&def, &RobotDef::default());
    let d = det(4.0, 0.0);
    // the first tick starts from standing
    let cmd = f.update(&obs(0.0, HOME, None, Some(0.0), Some(&d)));
    assert_eq!(cmd, WheelCommand::STOP);
    let mut last = cmd;
    for k in 1..=30 {
        let t = k as f64 / 30.0;
        let cmd = f.update(&obs(t, HOME, None, Some(t), Some(&d)));
        assert!(
            cmd.v - last.v <= def.max_accel / 30.0 + 1e-9,
            "{last:?} -> {cmd:?} at {t}"
        );
        assert!(cmd.v >= last.v);
        last = cmd;
    }
    assert!(close(last.v, def.max_accel), "{last:?}");
    // the turn rate ramps too: the target jumps to the left
    let d = det(0.0, 2.0);
    let cmd = f.update(&obs(1.1, HOME, None, Some(1.1), Some(&d)));
    assert!(close(cmd.w, def.max_turn_accel * 0.1), "{cmd:?}");
    // something right ahead: stop now, not at the ramp's rate
    let d = det(4.0, 0.0);
    f.update(&obs(1.2, HOME, None, Some(1.2), Some(&d)));
    let wall = scan(1.3, &[Shape::Segment((0.3, -0.5), (0.3, 0.5))]);
    let cmd = f.update(&obs(1.3, HOME, Some(&wall), Some(1.3), Some(&d)));
    assert_eq!(cmd.v, 0.0, "{cmd:?}");
}

/// Returns at robot-frame points `pts` (bearing and range from them).
fn returns_at(pts: &[(f64, f64)]) -> Vec<crate::control::avoid::Return> {
    pts.iter()
        .enumerate()
        .map(|(index, &(x, y))| crate::control::avoid::Return::new(index, x, y, (0.0, 0.0)))
        .collect()
}

#[test]
fn the_front_watch_sees_what_walks_at_the_robot_and_not_what_stands() {
    use super::steer::FrontWatch;
    // The robot drives forward 5 cm a scan toward a wall 0.6 m ahead; the wall's points,
    // in the robot frame, come nearer only by the robot's own motion: nothing walks at it.
    let mut w = FrontWatch::default();
    for k in 0..4 {
        let odom = Pose2::new(0.05 * k as f64, 0.0, 0.0);
        let wall: Vec<(f64, f64)> = (-3..=3)
            .map(|i| (0.6 - 0.05 * k as f64, 0.1 * i as f64))
            .collect();
        w.push(0.1 * k as f64, odom, &returns_at(&wall), 1.55, false);
        assert_eq!(w.approaching(odom, 0.55, 0.3, None), None, "scan {k}");
    }
    // Standing still, a person walks at the robot at 0.5 m/s: seen once three scans show
    // it, nearer than 0.55 m.
    let mut w = FrontWatch::default();
    let odom = Pose2::new(0.0, 0.0, 0.0);
    let mut seen = None;
    for k in 0..10 {
        let x = 0.8 - 0.05 * k as f64;
        w.push(0.1 * k as f64, odom, &returns_at(&[(x, 0.02)]), 1.55, false);
        if let Some((p, closing)) = w.approaching(odom, 0.55, 0.3, None) {
            seen = seen.or(Some((k, p, closing)));
        }
    }
    let (k, p, closing) = seen.expect("the walker is seen");
    assert!(
        k >= 2 && (p.0 - (0.8 - 0.05 * k as f64)).abs() < 1e-9,
        "{k} {p:?}"
    );
    // its closing speed, from the nearest point's distance over two scan periods
    assert!((closing - 0.5).abs() < 0.01, "{closing}");
    // A standing person with a centimetre of range noise is not walking.
    let mut w = FrontWatch::default();
    for k in 0..6 {
        let noise = if k % 2 == 0 { 0.01 } else { -0.01 };
        w.push(
            0.1 * k as f64,
            odom,
            &returns_at(&[(0.4 + noise, 0.0)]),
            1.55,
            false,
        );
        assert_eq!(w.approaching(odom, 0.55, 0.3, None), None, "scan {k}");
    }
}

#[test]
fn the_front_watch_tells_what_moved_from_what_stood() {
    use super::steer::FrontWatch;
    // The robot drives 6 cm a scan along a wall 0.5 m to its left, sampled every 2 cm: the
    // wall's points of the latest scan lie where the scan two periods back saw the wall.
    let wall = |k: usize| -> Vec<(f64, f64)> {
        let x0 = 0.06 * k as f64;
        (0..60)
            .map(|i| (0.02 * i as f64 - 0.3 + 0.013 * (k % 2) as f64, 0.5))
            .map(|(x, y)| (x - x0, y))
            .collect()
    };
    let mut w = FrontWatch::default();
    let pose = |k: usize| Pose2::new(0.06 * k as f64, 0.0, 0.0);
    for k in 0..2 {
        w.push(0.1 * k as f64, pose(k), &returns_at(&wall(k)), 1.55, false);
        // two scans kept: nothing to compare with yet
        assert!(!w.moved(pose(k), wall(k).into_iter()), "scan {k}");
    }
    for k in 2..6 {
        w.push(0.1 * k as f64, pose(k), &returns_at(&wall(k)), 1.55, false);
        assert!(!w.moved(pose(k), wall(k).into_iter()), "the wall, scan {k}");
    }
    // A walker crossing ahead at 1 m/s (0.2 m over two periods) has moved; so has one who
    // walked in since, and 4 cm (the noise and the sampling of a standing body) has not.
    let mut w = FrontWatch::default();
    let odom = Pose2::new(1.0, 2.0, 0.5);
    for k in 0..3 {
        let body = [(0.8, -0.3 + 0.1 * k as f64), (0.82, -0.28 + 0.1 * k as f64)];
        w.push(0.1 * k as f64, odom, &returns_at(&body), 1.55, false);
    }
    assert!(w.moved(odom, [(0.8, -0.1)].into_iter()));
    assert!(w.moved(odom, [(0.5, 0.4)].into_iter()));
    assert!(!w.moved(odom, [(0.8, -0.26)].into_iter()));
    assert!(!w.moved(odom, std::iter::empty()));
}

/// A walker crossing the way to the dummy point holds the plan (no new point while they
/// cross, the robot standing, facing the point) for `replan_hold`; past that, and for
/// anything that stood where it is, the robot plans round it at once.
#[test]
fn a_walker_crossing_the_way_holds_the_plan_and_what_stands_does_not() {
    let cross = |hold: f64| {
        let mut f = follower_with(|d| d.replan_hold = hold);
        let (x, y) = avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
        let facing = Pose2::new(0.0, 0.0, y.atan2(x));
        let d = det(3.0, 0.0);
        // at 1 m/s across the way, 0.65 m ahead (its near side 0.31 m from the laser)
        let mut planned = Vec::new();
        for k in 0..6 {
            let t = 0.2 + 0.1 * k as f64;
            let walker = Shape::Circle((0.65, -0.6 + 0.1 * k as f64), 0.17);
            let s = scan(t, &[walker]);
            let cmd = f.update(&obs(t, facing, Some(&s), Some(t), Some(&d)));
            assert_eq!(f.state(), State::Avoid);
            let events: Vec<ControlEvent> = f.drain_events().collect();
            if events.is_empty() && k >= 2 && t - 0.1 < hold {
                // held, the walker on the way: standing, facing the point
                assert_eq!(cmd.v, 0.0, "t = {t}: {cmd:?}");
            }
            if !events.is_empty() {
                assert!(
                    matches!(events.as_slice(), [ControlEvent::DummyPoint { .. }]),
                    "{events:?}"
                );
                planned.push(t);
            }
        }
        planned
    };
    // The walker is on the way from t = 0.4 (its body within the corridor): held through the
    // crossing, whether or not it is past by then.
    assert_eq!(cross(2.0), Vec::<f64>::new());
    // Held for 0.35 s from the plan at t = 0.1, then planned round while still crossing.
    let after = cross(0.35);
    assert!(
        after.first().is_some_and(|&t| (t - 0.5).abs() < 1e-9),
        "{after:?}"
    );
    // With no hold the walker is planned round the moment it is on the way.
    let at_once = cross(0.0);
    assert!(
        at_once.first().is_some_and(|&t| (t - 0.4).abs() < 1e-9),
        "{at_once:?}"
    );

    // A post that stood there while the robot turned toward the dummy point: planned round
    // once it is on the way, hold or not.
    let mut f = follower();
    let (x, y) = avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
    let heading = y.atan2(x);
    let post = Pose2::new(0.0, 0.0, heading).transform_point(0.62, 0.0);
    let d = det(3.0, 0.0);
    let mut planned = Vec::new();
    for (k, turned) in [0.6, 0.4, 0.2, 0.0].into_iter().enumerate() {
        let t = 0.2 + 0.1 * k as f64;
        let pose = Pose2::new(0.0, 0.0, heading + turned);
        let s = scan(
            t,
            &[Shape::Circle(
                pose.inverse_transform_point(post.0, post.1),
                0.1,
            )],
        );
        f.update(&obs(t, pose, Some(&s), Some(t), Some(&d)));
        if f.drain_events().next().is_some() {
            planned.push(t);
        }
    }
    assert!(
        planned.first().is_some_and(|&t| (t - 0.5).abs() < 1e-9),
        "{planned:?}"
    );
}

/// Going round by a dummy point, the robot follows again (and stands) once the person, in
/// view, is within the follow distance, instead of driving on to a point beside them.
#[test]
fn avoid_ends_when_the_target_comes_within_the_follow_distance() {
    let mut f = follower();
    let (x, y) = avoiding(&mut f, (3.0, 0.0), &face(-0.15, 0.15));
    // the dummy point not reached yet; the person has walked back to 0.9 m
    assert!(x.hypot(y) > 0.3, "({x}, {y})");
    let empty = scan(1.0, &[]);
    let d = det(0.9, 0.1);
    let cmd = f.update(&obs(1.0, HOME, Some(&empty), Some(1.0), Some(&d)));
    assert_eq!(f.state(), State::Follow);
    assert_eq!(cmd.v, 0.0, "stands within the follow distance: {cmd:?}");
    let tr = transitions(&mut f);
    assert_eq!((tr[0].0, tr[0].1), (State::Avoid, State::Follow));
    assert_eq!(
        tr[0].2,
        Cause::AvoidEnded {
            end: AvoidEnd::NearTarget,
            next: AfterAvoid::TargetInView,
        }
    );
}

/// A return at robot-frame `(x, y)` seen from a laser at (0.17, 0).
fn ret(x: f64, y: f64) -> Return {
    Return::new(0, x, y, (0.17, 0.0))
}

#[test]
fn what_left_the_lasers_view_is_remembered_until_seen_again() {
    let mount = Pose2::new(0.17, 0.0, 0.0);
    let view = (-2.0923, 2.0923, 5.0);
    let mut unseen = steer::Unseen::default();
    // Beside the robot (119 degrees from the laser: just in view) and ahead.
    let first = Pose2::new(0.0, 0.0, 0.0);
    unseen.push(0.0, first, mount, view, &[ret(0.0, 0.3), ret(0.5, 0.0)]);
    let mut out = Vec::new();
    unseen.extend_into(first, &mut out);
    assert!(
        out.is_empty(),
        "the newest scan is the follower's own: {out:?}"
    );
    // Turned 60 degrees clockwise: the point beside is behind the field of view now, the one
    // ahead is still in it (the new scan sees it, or sees that it is gone).
    let turned = Pose2::new(0.0, 0.0, -60f64.to_radians());
    let (ax, ay) = turned.inverse_transform_point(0.5, 0.0);
    unseen.push(0.1, turned, mount, view, &[ret(ax, ay)]);
    out.clear();
    unseen.extend_into(turned, &mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    let (bx, by) = turned.inverse_transform_point(0.0, 0.3);
    assert!(
        (out[0].0 - bx).abs() < 1e-9 && (out[0].1 - by).abs() < 1e-9,
        "{out:?}"
    );
    // Too far from the robot to matter: not kept.
    unseen.push(0.2, turned, mount, view, &[ret(ax, ay), ret(-0.9, 0.3)]);
    out.clear();
    unseen.extend_into(turned, &mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    // Turned back: the place beside is in view again, and forgotten.
    unseen.push(0.3, first, mount, view, &[ret(0.5, 0.0)]);
    out.clear();
    unseen.extend_into(first, &mut out);
    assert!(out.is_empty(), "{out:?}");
    // Seen beside again, then out of view: kept a second, not longer.
    unseen.push(0.4, first, mount, view, &[ret(0.0, 0.3)]);
    let mut later = unseen.clone();
    unseen.push(1.3, turned, mount, view, &[]);
    out.clear();
    unseen.extend_into(turned, &mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    later.push(1.5, turned, mount, view, &[]);
    out.clear();
    later.extend_into(turned, &mut out);
    assert!(out.is_empty(), "{out:?}");
}

/// Issue 16: the rear sonar ring's echoes reach the safety layer with the scan they came
/// with, carried through odometry like the scan: a robot that would back off from the person
/// over the ground it has just covered does not reverse into an echo behind it (someone who
/// walked in since, in the laser's blind sector).
#[test]
fn issue16_an_echo_of_the_rear_ring_keeps_the_robot_from_backing_into_it() {
    let backing = |echo: &[(f64, f64)]| {
        let mut f = follower();
        // 1 m driven straight toward the person, a scan and a frame every tick
        let mut t = 0.0;
        for k in 0..=25 {
            t = 0.1 * k as f64;
            let odom = Pose2::new(0.04 * k as f64, 0.0, 0.0);
            let d = det(2.0, 0.0);
            let s = scan(t, &[]);
            f.update(&obs(t, odom, Some(&s), Some(t), Some(&d)));
        }
        f.drain_events().for_each(drop);
        // the person steps in to 0.35 m; the echo (if any) comes with this scan and is read
        // again at the next tick, 2 cm of odometry later
        let here = Pose2::new(1.0, 0.0, 0.0);
        let d = det(0.35, 0.0);
        let body = Shape::Circle((0.35 + 0.25 + 0.17, 0.0), 0.25);
        let s = scan(t + 0.1, &[body]);
        let mut cmds = Vec::new();
        for (k, odom) in [here, Pose2::new(0.98, 0.0, 0.0)].into_iter().enumerate() {
            let t = t + 0.1 * (k + 1) as f64;
            let mut o = obs(t, odom, Some(&s), Some(t), Some(&d));
            // the echoes come with the scan; the second tick has the same scan
            o.sonar = if k == 0 { echo } else { &[] };
            cmds.push(f.update(&o));
        }
        cmds
    };
    let free = backing(&[]);
    assert!(free.iter().all(|c| c.v < 0.0), "backs off: {free:?}");
    // someone 6 cm behind the chassis' rear edge (at -0.27 m; the margin is 5 cm): the
    // robot stays put
    let blocked = backing(&[(-0.33, 0.05)]);
    assert!(blocked.iter().all(|c| c.v >= 0.0), "{blocked:?}");
}

/// Issue 16: the front watch reads a walker's pace from its centroid over two scan periods;
/// a wall, a standing body and something too wide are not walkers; `walker_lead` carries the
/// walker's points on at that pace.
#[test]
fn issue16_the_front_watch_reads_a_walkers_pace_and_carries_it_on() {
    use super::steer::FrontWatch;
    // A body's near side (9 points over 0.3 m) 1 m ahead, crossing to the left at 1 m/s.
    let body = |k: usize, dx: f64| -> Vec<(f64, f64)> {
        (0..9)
            .map(|i| (1.0 + dx, -0.15 + 0.0375 * i as f64 + 0.1 * k as f64))
            .collect()
    };
    let odom = Pose2::new(0.5, -1.0, 0.3);
    let mut w = FrontWatch::default();
    let mut out = Vec::new();
    for k in 0..3 {
        w.push(0.1 * k as f64, odom, &returns_at(&body(k, 0.0)), 1.55, true);
        out.clear();
        w.walkers_into(odom, 0.5, &mut out);
        if k < 2 {
            assert!(out.is_empty(), "scan {k}: nothing to compare with yet");
        }
    }
    // the latest points carried 0.25 s and 0.5 s on at 1 m/s to the left
    assert_eq!(out.len(), 18, "{out:?}");
    for (i, p) in out.iter().enumerate() {
        let q = body(2, 0.0)[i % 9];
        let ahead = if i < 9 { 0.25 } else { 0.5 };
        assert!(
            (p.0 - q.0).abs() < 1e-9 && (p.1 - (q.1 + ahead)).abs() < 1e-9,
            "{i}: {p:?}"
        );
    }
    // no lead: nothing
    out.clear();
    w.walkers_into(odom, 0.0, &mut out);
    assert!(out.is_empty());
    // scans taken without looking for walkers (a follower with no lead) hold none
    let mut off = FrontWatch::default();
    for k in 0..3 {
        off.push(
            0.1 * k as f64,
            odom,
            &returns_at(&body(k, 0.0)),
            1.55,
            false,
        );
    }
    off.walkers_into(odom, 0.5, &mut out);
    assert!(out.is_empty());

    // What three scans of `scan(k)` leave the watch as walkers' points.
    let walkers_of = |scan: &dyn Fn(usize) -> Vec<(f64, f64)>| {
        let mut w = FrontWatch::default();
        for k in 0..3 {
            w.push(0.1 * k as f64, odom, &returns_at(&scan(k)), 2.5, true);
        }
        let mut out = Vec::new();
        w.walkers_into(odom, 0.5, &mut out);
        out
    };
    // A standing body re-sampled with 1 cm of noise, and a wall, are not walkers.
    let standing = walkers_of(&|k| {
        let mut pts = body(0, 0.01 * (k % 2) as f64);
        pts.extend((0..60).map(|i| (2.0, -1.0 + 0.02 * i as f64 + 0.013 * k as f64)));
        pts
    });
    assert!(standing.is_empty(), "{standing:?}");
    // A post's face coming into view as the robot drives by (0.15 m of it, then 0.3 m): its
    // centroid moves at 0.375 m/s, but two thirds of its points lie where they were seen.
    let post = walkers_of(&|k| {
        let n = 5 + 2 * k;
        (0..n).map(|i| (1.2, -0.15 + 0.0375 * i as f64)).collect()
    });
    assert!(post.is_empty(), "{post:?}");
    // A 1.2 m wide thing moving at 1 m/s is not a walker either (a wall seen past a corner).
    let wide = walkers_of(&|k| {
        (0..40)
            .map(|i| (1.5, -0.6 + 0.03 * i as f64 + 0.1 * k as f64))
            .collect()
    });
    assert!(wide.is_empty(), "{wide:?}");
}
