//! Every social metric against a trajectory worked out by hand (the sums are in the comments).
//! Unless a test says otherwise the robot's radius is 0.25 m and every person's 0.25 m, so a
//! surface distance is the centre distance less 0.5 m.

use super::*;

const R: f64 = 0.25;

fn person(id: u32, x: f64, y: f64) -> PersonSample {
    PersonSample {
        id,
        x,
        y,
        radius: R,
    }
}

/// A tick at `t` with the control period `dt`, the robot at the origin facing +x, no one in
/// the scene, no frame yet, following no one, no contact.
fn at(t: f64, dt: f64) -> SocialTick<'static> {
    SocialTick {
        t,
        dt,
        robot: Pose2::new(0.0, 0.0, 0.0),
        robot_radius: R,
        target: None,
        bystanders: &[],
        target_visible: None,
        target_detected: None,
        followed: None,
        in_contact: false,
    }
}

/// A tick with the target (id 1) at centre distance `d` ahead of the robot.
fn target_at(t: f64, dt: f64, d: f64) -> SocialTick<'static> {
    SocialTick {
        target: Some(person(TARGET_ID, d, 0.0)),
        ..at(t, dt)
    }
}

fn run<'a>(ticks: impl IntoIterator<Item = SocialTick<'a>>) -> Option<SocialMetrics> {
    let mut a = SocialAccumulator::new();
    for k in ticks {
        a.push(&k);
    }
    a.finish()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn identity_switches_and_time_on_a_wrong_person() {
    // followed, dt 0.5 s, target id 1:
    //   none, 1, 1, none, 1, 2, 2, none, 3, 1
    // switches: 1 -> 1 no; none skipped; 1 -> 1 (across none) no; 1 -> 2 one; 2 -> 2 no;
    // 2 -> 3 (across none) two; 3 -> 1 three. Wrong person: the ticks on 2, 2, 3: 1.5 s.
    let seq = [
        None,
        Some(1),
        Some(1),
        None,
        Some(1),
        Some(2),
        Some(2),
        None,
        Some(3),
        Some(1),
    ];
    let m = run(seq.iter().enumerate().map(|(i, f)| SocialTick {
        followed: *f,
        ..target_at(i as f64 * 0.5, 0.5, 1.5)
    }))
    .expect("a target");
    assert_eq!(m.identity_switches, 3);
    assert_eq!(m.wrong_person_seconds, Some(1.5));
}

#[test]
fn bystander_distances_personal_zone_and_proxemic_fractions() {
    // dt 0.5 s; surface = centre - 0.5 m.
    //   k0: target (2.5, 0) s 2.0 social;   bystander (0, 0.8) s 0.3 intimate (private)
    //       nearest 0.3: intimate
    //   k1: target (1.5, 0) s 1.0 personal (target's personal zone); bystander (0, 3) s 2.5
    //       nearest 1.0: personal
    //   k2: target (6, 0) s 5.5 public;     bystander (0, -5) s 4.5 public
    //       nearest 4.5: public
    //   k3: target (0.9, 0) s 0.4 intimate; bystanders (0, 2) s 1.5 and (-0.4, 0) s -0.1
    //       (the circles overlap; private) nearest -0.1: intimate
    //   k4: target (3, 0) s 2.5 social;     no bystander
    //       nearest 2.5: social
    // private zone: k0, k3 = 1.0 s; target's personal zone: k1 = 0.5 s; min bystander -0.1 m;
    // bands of 2.5 s: intimate 1.0 (0.4), personal 0.5 (0.2), social 0.5 (0.2), public 0.5
    // (0.2).
    let b0 = [person(2, 0.0, 0.8)];
    let b1 = [person(2, 0.0, 3.0)];
    let b2 = [person(2, 0.0, -5.0)];
    let b3 = [person(2, 0.0, 2.0), person(3, -0.4, 0.0)];
    let ticks = [
        (2.5, &b0[..]),
        (1.5, &b1[..]),
        (6.0, &b2[..]),
        (0.9, &b3[..]),
        (3.0, &[][..]),
    ];
    let m = run(ticks.iter().enumerate().map(|(i, (d, b))| SocialTick {
        bystanders: b,
        ..target_at(i as f64 * 0.5, 0.5, *d)
    }))
    .expect("people");
    assert!(close(m.min_bystander_distance.expect("bystanders"), -0.1));
    assert_eq!(m.bystander_private_seconds, 1.0);
    assert_eq!(m.target_personal_seconds, Some(0.5));
    let p = m.proxemics;
    assert!(close(p.intimate, 0.4), "{p:?}");
    assert!(close(p.personal, 0.2), "{p:?}");
    assert!(close(p.social, 0.2), "{p:?}");
    assert!(close(p.public, 0.2), "{p:?}");
}

/// The target at `d` m for each tick, dt 0.5 s, the `contact` tick (if any) touching.
fn follow_run(ds: &[f64], contact: Option<usize>) -> SocialMetrics {
    run(ds.iter().enumerate().map(|(i, d)| SocialTick {
        in_contact: contact == Some(i),
        ..target_at(i as f64 * 0.5, 0.5, *d)
    }))
    .expect("a target")
}

/// 2 ticks at 2 m, `lost` ticks at 3.5 m, one at exactly 3 m (not lost: more than 3 m is),
/// 3 at 4 m, then `last`.
fn distances(lost: usize, last: f64) -> Vec<f64> {
    let mut v = vec![2.0, 2.0];
    v.extend(std::iter::repeat_n(3.5, lost));
    v.push(3.0);
    v.extend([4.0, 4.0, 4.0]);
    v.push(last);
    v
}

#[test]
fn target_loss_long_term_loss_and_task_success() {
    // 20 ticks of 0.5 s lost = 10.0 s, not more than 10 s: no long-term loss. Loss in all:
    // 10.0 + 1.5 = 11.5 s. Final distance 2.5 m, no contact: success.
    let m = follow_run(&distances(20, 2.5), None);
    assert_eq!(m.target_loss_seconds, Some(11.5));
    assert_eq!(m.longest_target_loss_seconds, Some(10.0));
    assert_eq!(m.long_term_loss, Some(false));
    assert_eq!(m.task_success, Some(true));
    // 21 ticks: 10.5 s, a long-term loss, no success.
    let m = follow_run(&distances(21, 2.5), None);
    assert_eq!(m.longest_target_loss_seconds, Some(10.5));
    assert_eq!(m.long_term_loss, Some(true));
    assert_eq!(m.task_success, Some(false));
    // One touch fails the task.
    let m = follow_run(&distances(20, 2.5), Some(5));
    assert_eq!(m.task_success, Some(false));
    // Final distance 3 m is in, 3.5 m (and inside a loss that is short) is out.
    assert_eq!(
        follow_run(&distances(4, 3.0), None).task_success,
        Some(true)
    );
    let m = follow_run(&distances(4, 3.5), None);
    assert_eq!(m.longest_target_loss_seconds, Some(2.0));
    assert_eq!(m.task_success, Some(false));
}

#[test]
fn ten_seconds_of_loss_at_thirty_hertz_is_not_more_than_ten() {
    // 300 ticks of 1/30 s add up to 10 s within rounding: not a long-term loss; 301 are.
    let dt = 1.0 / 30.0;
    for (n, long) in [(300, false), (301, true)] {
        let m = run((0..n).map(|i| target_at(i as f64 * dt, dt, 3.5))).expect("a target");
        assert_eq!(m.long_term_loss, Some(long), "{n} ticks");
        assert!(close(m.target_loss_seconds.expect("target"), n as f64 * dt));
    }
}

/// (visible, detected, centre distance) per tick of 1 s.
fn seen_run(ticks: &[(Option<bool>, Option<bool>, f64)]) -> SocialMetrics {
    run(ticks
        .iter()
        .enumerate()
        .map(|(i, &(v, det, d))| SocialTick {
            target_visible: v,
            target_detected: det,
            followed: (det == Some(true)).then_some(TARGET_ID),
            ..target_at(i as f64, 1.0, d)
        }))
    .expect("a target")
}

const SEEN: [(Option<bool>, Option<bool>, f64); 8] = [
    (None, None, 0.5),               // k0 no frame yet
    (Some(false), Some(false), 3.0), // k1
    (Some(true), Some(true), 1.0),   // k2 first sight, first detection; in band (1 m in)
    (Some(true), Some(false), 2.0),  // k3 in band (2 m in); unseen 1 s
    (Some(false), Some(false), 2.5), // k4 unseen 2 s
    (Some(false), Some(false), 1.5), // k5 in band; unseen 3 s
    (Some(true), Some(true), 0.9),   // k6 seen again
    (Some(true), Some(true), 1.2),   // k7 in band
];

#[test]
fn visibility_search_and_following_ratio() {
    // Visibility: ticks with a frame k1..k7 = 7, visible k2, k3, k6, k7 = 4: 4/7.
    // First sight k2 (t = 2 s); from then on 6 ticks, in [1, 2] m: k2, k3, k5, k7 = 4: 2/3.
    // Unseen after the first detection: k3..k5 = 3 s, at most 5 s: search success.
    let m = seen_run(&SEEN);
    assert!(close(m.visibility_ratio.expect("frames"), 4.0 / 7.0));
    assert_eq!(m.first_sight_t, Some(2.0));
    assert!(close(m.following_ratio.expect("seen"), 2.0 / 3.0));
    assert_eq!(m.max_unseen_seconds, Some(3.0));
    assert_eq!(m.search_success, Some(true));
    assert_eq!(m.identity_switches, 0);
    assert_eq!(m.wrong_person_seconds, Some(0.0));
    // Then unseen for 5 ticks (5 s, not more than 5 s): still a success; for 6: a failure.
    for (n, ok) in [(5, true), (6, false)] {
        let mut v = SEEN.to_vec();
        v.extend(std::iter::repeat_n((Some(false), Some(false), 1.5), n));
        let m = seen_run(&v);
        assert_eq!(m.max_unseen_seconds, Some(n as f64), "{n}");
        assert_eq!(m.search_success, Some(ok), "{n}");
    }
}

#[test]
fn a_target_never_seen() {
    // Frames every tick, the shirt never visible, never detected: visibility 0, no first
    // sight (no following ratio), no unseen stretch to measure, the search failed.
    let m = seen_run(&[(Some(false), Some(false), 1.5); 4]);
    assert_eq!(m.visibility_ratio, Some(0.0));
    assert_eq!(m.first_sight_t, None);
    assert_eq!(m.following_ratio, None);
    assert_eq!(m.max_unseen_seconds, None);
    assert_eq!(m.search_success, Some(false));
    // No frame at all: no visibility ratio either.
    let m = seen_run(&[(None, None, 1.5); 4]);
    assert_eq!(m.visibility_ratio, None);
    assert_eq!(m.search_success, Some(false));
}

#[test]
fn no_bystanders_no_target_no_person() {
    // The target alone: no bystander distance, no time in a private zone.
    let m = run((0..3).map(|i| target_at(i as f64, 1.0, 1.5))).expect("a target");
    assert_eq!(m.min_bystander_distance, None);
    assert_eq!(m.bystander_private_seconds, 0.0);
    // k0..k2 at s 1.0 m: personal, all of the time.
    assert_eq!(m.proxemics.personal, 1.0);
    // Bystanders alone: every target metric is absent, and absent from the JSON.
    let b = [person(7, 0.0, 1.0)];
    let m = run((0..4).map(|i| SocialTick {
        bystanders: &b,
        followed: Some(7),
        ..at(i as f64, 1.0)
    }))
    .expect("a bystander");
    assert_eq!(m.min_bystander_distance, Some(0.5));
    assert_eq!(m.proxemics.personal, 1.0);
    assert_eq!(m.wrong_person_seconds, None);
    assert_eq!(m.task_success, None);
    assert_eq!(m.search_success, None);
    assert_eq!(m.path_irregularity, None);
    let json = serde_json::to_value(&m).expect("JSON");
    let keys: Vec<&str> = json
        .as_object()
        .expect("an object")
        .keys()
        .map(String::as_str)
        .collect();
    // (serde_json's map sorts its keys)
    assert_eq!(
        keys,
        [
            "bystander_private_seconds",
            "identity_switches",
            "jerk_rms",
            "min_bystander_distance",
            "proxemics",
        ]
    );
    // No one at all: no social metrics.
    assert_eq!(run((0..3).map(|i| at(i as f64, 1.0))), None);
    assert_eq!(SocialAccumulator::new().finish(), None);
}

#[test]
fn a_run_shorter_than_ten_seconds() {
    // 8 ticks of 0.5 s (4 s), all lost at 3.5 m: 4 s of loss cannot be a long-term loss, but
    // the final distance fails the task. Fewer than four ticks have no jerk.
    let m = run((0..8).map(|i| target_at(i as f64 * 0.5, 0.5, 3.5))).expect("a target");
    assert_eq!(m.target_loss_seconds, Some(4.0));
    assert_eq!(m.long_term_loss, Some(false));
    assert_eq!(m.task_success, Some(false));
    let m = run((0..3).map(|i| target_at(i as f64 * 0.5, 0.5, 1.5))).expect("a target");
    assert_eq!(m.jerk_rms, None);
    assert_eq!(m.long_term_loss, Some(false));
    assert_eq!(m.task_success, Some(true));
}

/// Ticks of `dt` with the robot at `ps` (yaw 0) and the target standing at (10, 0).
fn robot_at(ps: &[(f64, f64)], dt: f64) -> SocialMetrics {
    run(ps.iter().enumerate().map(|(i, &(x, y))| SocialTick {
        robot: Pose2::new(x, y, 0.0),
        ..target_at(i as f64 * dt, dt, 10.0)
    }))
    .expect("a target")
}

#[test]
fn jerk_from_third_differences() {
    // x = 0.5 t^3 at dt 0.1 s: the third difference of a cubic is exact, 6 * 0.5 = 3 m/s^3
    // at every one of the 4 windows of 7 ticks; RMS 3.
    let ps: Vec<(f64, f64)> = (0..7)
        .map(|k| (0.5 * (k as f64 * 0.1).powi(3), 0.0))
        .collect();
    let j = robot_at(&ps, 0.1).jerk_rms.expect("four ticks");
    assert!((j - 3.0).abs() < 1e-6, "{j}");
    // Constant velocity: no jerk.
    let ps: Vec<(f64, f64)> = (0..6).map(|k| (0.3 * k as f64, 0.1 * k as f64)).collect();
    assert!(robot_at(&ps, 0.1).jerk_rms.expect("four ticks") < 1e-6);
    // A step of (1, 1) m on the fifth tick at dt 1 s: windows (0,0,0,0) j = 0 and (0,0,0,p)
    // j = (1, 1), |j|^2 = 2; RMS = sqrt((0 + 2) / 2) = 1 m/s^3.
    let ps = [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (1.0, 1.0)];
    assert_eq!(robot_at(&ps, 1.0).jerk_rms, Some(1.0));
}

/// Ticks of 1 s with the robot at `poses` and the target at `targets` (None: none).
fn turning(poses: &[(f64, f64, f64)], targets: &[Option<(f64, f64)>]) -> Option<f64> {
    let m = run(poses
        .iter()
        .zip(targets)
        .enumerate()
        .map(|(i, (&(x, y, yaw), tg))| SocialTick {
            robot: Pose2::new(x, y, yaw),
            target: tg.map(|(tx, ty)| person(TARGET_ID, tx, ty)),
            bystanders: if tg.is_none() {
                &[PersonSample {
                    id: 9,
                    x: 50.0,
                    y: 50.0,
                    radius: R,
                }]
            } else {
                &[]
            },
            ..at(i as f64, 1.0)
        }))
    .expect("people");
    m.path_irregularity
}

#[test]
fn path_irregularity_is_turning_beyond_facing_the_target_per_metre() {
    use std::f64::consts::FRAC_PI_2;
    // Straight at a standing target: no turning needed or done: 0 rad/m.
    let line = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)];
    let t = [Some((10.0, 0.0)); 3];
    assert_eq!(turning(&line, &t), Some(0.0));
    // Along x over 3 m, the target 2 m ahead all along (no turning needed), yaw 0, 0.5,
    // -0.5, 0: turned 0.5 + 1.0 + 0.5 = 2 rad; 2 / 3 rad/m.
    let wiggle = [
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.5),
        (2.0, 0.0, -0.5),
        (3.0, 0.0, 0.0),
    ];
    let ahead: Vec<_> = wiggle.iter().map(|p| Some((p.0 + 2.0, 0.0))).collect();
    assert!(close(turning(&wiggle, &ahead).expect("a path"), 2.0 / 3.0));
    // Passing a target standing at (0, 1) from (-1, 0) to (1, 0): its direction turns from
    // pi/4 to pi/2 to 3pi/4, pi/2 in all.
    let t = [Some((0.0, 1.0)); 3];
    let facing = [
        (-1.0, 0.0, FRAC_PI_2 / 2.0),
        (0.0, 0.0, FRAC_PI_2),
        (1.0, 0.0, 1.5 * FRAC_PI_2),
    ];
    // Facing it all along: turned pi/2, needed pi/2: 0.
    assert!(close(turning(&facing, &t).expect("a path"), 0.0));
    // Not turning at all: 0 - pi/2 clamped at 0.
    let straight = [(-1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)];
    assert_eq!(turning(&straight, &t), Some(0.0));
    // Yaw 0, 1, 0: turned 2, needed pi/2, over 2 m: (2 - pi/2) / 2 = 1 - pi/4.
    let swing = [(-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)];
    let v = turning(&swing, &t).expect("a path");
    assert!(close(v, 1.0 - std::f64::consts::FRAC_PI_4), "{v}");
    // A tick without the target in the middle: both pairs through it are skipped, the path
    // too; with it the only pair left is the last (1 m, yaw 0 to 0.5, the target ahead).
    let gap = [
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 1.0),
        (2.0, 0.0, 0.0),
        (3.0, 0.0, 0.5),
    ];
    let tg = [
        Some((10.0, 0.0)),
        None,
        Some((10.0, 0.0)),
        Some((10.0, 0.0)),
    ];
    // needed: the direction from (2, 0) to (10, 0) and from (3, 0): 0 both.
    assert!(close(turning(&gap, &tg).expect("a path"), 0.5));
    // Standing still (no path): absent.
    let still = [(0.0, 0.0, 0.0), (0.0, 0.0, 1.0)];
    assert_eq!(turning(&still, &[Some((3.0, 0.0)); 2]), None);
}

#[test]
fn the_pioneer_circle_holds_its_footprint() {
    // Chassis 0.455 m long centred 0.04 m behind the axle: 0.2675 m behind, 0.1875 m ahead;
    // half width max(0.381 / 2, 0.33 / 2 + 0.05 / 2) = 0.1905 m.
    let r = robot_radius(&RobotDef::default());
    assert!(close(r, 0.2675f64.hypot(0.1905)), "{r}");
    let robot = Pose2::new(1.0, 1.0, 2.0);
    let p = person(1, 4.0, 5.0);
    assert!(close(centre_distance(&robot, &p), 5.0));
    assert!(close(surface_distance(&robot, r, &p), 5.0 - r - R));
}
