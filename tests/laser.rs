//! The laser scanner against geometry computed by hand (issue 3).
//!
//! The default laser sits 0.17 m ahead of the robot's base, 0.3 m up, level; the robot starts
//! at the origin facing +x unless a scene says otherwise, so the laser is at (0.17, 0, 0.3).

use std::path::Path;

use followbot::app::at_pose::scan_at_pose;
use followbot::geom::Pose2;
use followbot::scene::{SceneDef, load_str};
use followbot::sensors::laser::{Laser, LaserScan, ray_groups, scan_report};
use followbot::world::World;
use rapier3d::prelude::{QueryFilter, Ray, Real, Vector};

#[path = "common/laser_scenes.rs"]
mod laser_scenes;
use laser_scenes::forty_boxes;

/// The default laser's forward offset on the robot, m.
const MOUNT_X: f64 = 0.17;
/// One millimetre, the tolerance the issue asks for.
const MM: f64 = 1e-3;

fn scene(text: &str) -> SceneDef {
    load_str(text, Path::new("t.ron")).unwrap()
}

fn scan_of(text: &str) -> LaserScan {
    let s = scene(text);
    let world = World::build(&s).unwrap();
    Laser::new(&s.laser, s.sim.seed).scan(&world, 0.0)
}

/// A wall across the robot's path whose near face is `d` ahead of the laser.
fn wall_scene(d: f64, extra: &str) -> String {
    // The wall's centre line is half a thickness (0.05 m) behind its near face.
    let x = MOUNT_X + d + 0.05;
    format!(
        r#"(name: "wall", obstacles: [Wall(from: ({x}, -10.0), to: ({x}, 10.0), thickness: 0.1)],
            laser: ({extra}))"#
    )
}

/// Checks every ray of a scan of the wall `d` ahead: d / cos(angle) within 1 mm where that is
/// within range, +inf beyond range and behind.
fn check_wall(scan: &LaserScan, d: f64) -> usize {
    let rmax = scan.range_max as f64;
    let mut hits = 0;
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = scan.angle(i) as f64;
        let expect = if a.cos() > 0.0 {
            d / a.cos()
        } else {
            f64::INFINITY
        };
        if expect < rmax - MM {
            assert!(
                (r as f64 - expect).abs() < MM,
                "ray {i} at {a} rad: {r}, expected {expect}"
            );
            hits += 1;
        } else if expect > rmax + MM {
            assert_eq!(
                r,
                f32::INFINITY,
                "ray {i} at {a} rad: {r}, expected no return"
            );
        }
    }
    hits
}

#[test]
fn facing_a_wall_every_ray_reads_d_over_cos() {
    let d = 2.0;
    let scan = scan_of(&wall_scene(d, ""));
    let hits = check_wall(&scan, d);
    // Within 5 m the wall fills |angle| < acos(2 / 5) = 66.4 deg: about 377 rays.
    let half = (d / 5.0f64).acos();
    let expected = (2.0 * half / scan.angle_increment as f64) as usize;
    assert!(
        hits + 2 >= expected,
        "{hits} rays hit, expected about {expected}"
    );
}

#[test]
fn wall_seen_from_a_turned_robot_and_a_turned_mount() {
    // Robot at (1, 2) facing +y; the wall y = 2 + 0.17 + 1.5 (near face) runs along x.
    let (x0, y0, d) = (1.0, 2.0, 1.5);
    let y = y0 + MOUNT_X + d + 0.05;
    let s = scene(&format!(
        r#"(name: "w", robot: (start: (x: {x0}, y: {y0}, yaw_deg: 90.0)),
            obstacles: [Wall(from: (-10.0, {y}), to: (10.0, {y}))])"#
    ));
    let world = World::build(&s).unwrap();
    let scan = Laser::new(&s.laser, 0).scan(&world, 0.0);
    assert!(check_wall(&scan, d) > 300);
}

#[test]
fn tilted_mount_reads_the_wall_along_slanted_rays() {
    // Pitched 5 deg up: a ray at angle a has horizontal part cos(a) cos(p) per metre, so the
    // wall's face d ahead is d / (cos(a) cos(p)) away (the hits stay below the wall's 2 m top).
    let (d, p) = (2.0, 5f64.to_radians());
    let scan = scan_of(&wall_scene(d, "mount: (x: 0.17, z: 0.3, pitch_deg: 5.0)"));
    let mut hits = 0;
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = scan.angle(i) as f64;
        let expect = d / (a.cos() * p.cos());
        if a.cos() > 0.0 && expect < 5.0 - MM {
            assert!(
                (r as f64 - expect).abs() < MM,
                "ray {i}: {r}, expected {expect}"
            );
            hits += 1;
        }
    }
    assert!(hits > 300);
}

#[test]
fn cylinder_central_ray_and_angular_span() {
    let (dist, r) = (2.0, 0.3);
    let cx = MOUNT_X + dist;
    let scan = scan_of(&format!(
        r#"(name: "c", obstacles: [Cylinder(center: ({cx}, 0.0), radius: {r}, height: 1.0)])"#
    ));
    let centre = scan.ranges.len() / 2;
    assert!(scan.angle(centre).abs() < 1e-6);
    let c = scan.ranges[centre] as f64;
    assert!(
        (c - (dist - r)).abs() < MM,
        "central ray {c}, expected {}",
        dist - r
    );
    // Every ray that hits reads the circle's near intersection; rays hit exactly where
    // |angle| < asin(r / D).
    let mut hit = 0;
    for (i, &got) in scan.ranges.iter().enumerate() {
        let a = scan.angle(i) as f64;
        let disc = r * r - (dist * a.sin()).powi(2);
        if got.is_finite() {
            hit += 1;
            assert!(
                disc >= -1e-4,
                "ray {i} at {a} hit {got} outside the cylinder's span"
            );
            let expect = dist * a.cos() - disc.max(0.0).sqrt();
            // Exact up to f32 rounding, far inside the issue's 1 mm.
            assert!(
                (got as f64 - expect).abs() < 0.1 * MM,
                "ray {i}: {got}, expected {expect}"
            );
        }
    }
    let span = 2.0 * (r / dist).asin();
    let inc = scan.angle_increment as f64;
    assert!(
        (hit as f64 * inc - span).abs() <= inc,
        "{hit} rays span {} rad, expected {span}",
        hit as f64 * inc
    );
}

#[test]
fn nothing_in_range_reads_all_infinite() {
    // An empty floor, and a wall just past range_max.
    for text in [
        r#"(name: "empty")"#.to_string(),
        wall_scene(5.01, ""),
        // A box behind the robot out of the field of view (the laser sees +-119.9 deg).
        r#"(name: "b", obstacles: [Box(center: (-1.0, 0.0), size: (0.2, 0.2, 1.0))])"#.to_string(),
    ] {
        let scan = scan_of(&text);
        assert_eq!(scan.ranges.len(), 683);
        assert!(
            scan.ranges.iter().all(|&r| r == f32::INFINITY),
            "{text}: {:?}",
            scan.ranges
        );
    }
}

#[test]
fn robot_never_sees_itself() {
    // The laser inside the chassis (z 0.06..0.297) and level with the wheels (up to 0.195).
    for mount in [
        "(x: 0.0, z: 0.15)",
        "(x: 0.0, z: 0.25)",
        "(x: -0.1, y: 0.1, z: 0.1)",
    ] {
        let scan = scan_of(&format!(
            r#"(name: "r", laser: (mount: {mount}, fov_deg: 360.0))"#
        ));
        assert!(
            scan.ranges.iter().all(|&r| r == f32::INFINITY),
            "mount {mount}"
        );
    }
}

#[test]
fn the_person_is_seen() {
    let (dist, radius) = (2.0, 0.25);
    let hx = MOUNT_X + dist;
    let scan = scan_of(&format!(
        r#"(name: "p", human: (start: (x: {hx}, y: 0.0), radius: {radius}))"#
    ));
    let centre = scan.ranges.len() / 2;
    let c = scan.ranges[centre] as f64;
    assert!(
        (c - (dist - radius)).abs() < MM,
        "central ray {c}, expected {}",
        dist - radius
    );
    let hits = scan.ranges.iter().filter(|r| r.is_finite()).count();
    let span = 2.0 * (radius / dist).asin() / scan.angle_increment as f64;
    assert!(
        (hits as f64 - span).abs() <= 1.0,
        "{hits} rays hit, expected {span}"
    );
}

#[test]
fn closer_than_range_min_reads_minus_infinity() {
    // Wall face 0.03 m ahead of the laser (just clear of the robot's front, which the
    // validator demands), range_min 0.04: the central rays read -inf.
    let scan = scan_of(&wall_scene(0.03, "range_min: 0.04"));
    let centre = scan.ranges.len() / 2;
    assert_eq!(scan.ranges[centre], f32::NEG_INFINITY);
    // At 0.8 rad (46 deg) the wall is 0.043 m away: in range again.
    let far = scan
        .ranges
        .iter()
        .enumerate()
        .find(|(i, _)| scan.angle(*i) as f64 > 0.8)
        .unwrap();
    assert!(far.1.is_finite());
}

#[test]
fn scan_before_any_step_is_correct() {
    // Straight after building: the world's query structures must already hold the wall.
    let d = 3.0;
    let s = scene(&wall_scene(d, ""));
    let world = World::build(&s).unwrap();
    assert_eq!(world.steps, 0);
    let scan = Laser::new(&s.laser, 0).scan(&world, 0.0);
    assert!(check_wall(&scan, d) > 300);
    // After placing the robot by hand (no step): 1 m closer, and the origin follows.
    let (scan, origin) = scan_at_pose(&s, Pose2::new(1.0, 0.0, 0.0)).unwrap();
    assert!(check_wall(&scan, d - 1.0) > 300);
    assert!((origin.translation.x as f64 - (1.0 + MOUNT_X)).abs() < 1e-6);
    let json = scan_report(&scan, &origin);
    assert!((json["origin"]["x"].as_f64().unwrap() - 1.17).abs() < 1e-6);
    assert!((json["origin"]["z"].as_f64().unwrap() - 0.3).abs() < 1e-6);
    assert!(json["origin"]["yaw"].as_f64().unwrap().abs() < 1e-6);
    assert_eq!(json["ranges"].as_array().unwrap().len(), 683);
    assert!(json["ranges"][0].is_null());
    let c = json["ranges"][341].as_f64().unwrap();
    assert!((c - (d - 1.0)).abs() < MM);
}

#[test]
fn noise_is_seeded_and_has_the_set_deviation() {
    let std = 0.01;
    let d = 2.0;
    let s = scene(&wall_scene(d, &format!("noise_std: {std}")));
    let world = World::build(&s).unwrap();
    let noisy = |seed: u64, scans: usize| {
        let mut laser = Laser::new(&s.laser, seed);
        (0..scans)
            .map(|k| laser.scan(&world, k as f64 * 0.1))
            .collect::<Vec<_>>()
    };
    let bits = |v: &[LaserScan]| {
        v.iter()
            .flat_map(|s| s.ranges.iter().map(|r| r.to_bits()))
            .collect::<Vec<_>>()
    };
    let a = noisy(7, 20);
    assert_eq!(
        bits(&a),
        bits(&noisy(7, 20)),
        "same seed, same scans, bit for bit"
    );
    assert_ne!(bits(&a), bits(&noisy(8, 20)), "another seed, other scans");
    assert_ne!(bits(&a[..1]), bits(&a[1..2]), "successive scans differ");
    // Residuals against d / cos(angle), over rays well inside range.
    let mut res = Vec::new();
    for scan in &a {
        for (i, &r) in scan.ranges.iter().enumerate() {
            let expect = d / (scan.angle(i) as f64).cos();
            if scan.angle(i).abs() < 1.0 {
                res.push(r as f64 - expect);
            }
        }
    }
    let n = res.len() as f64;
    let mean = res.iter().sum::<f64>() / n;
    let sd = (res.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(n > 5000.0);
    assert!((sd - std).abs() < 0.1 * std, "measured sd {sd}, set {std}");
    assert!(mean.abs() < 4.0 * std / n.sqrt(), "mean residual {mean}");
}

#[test]
fn dropout_rate_is_near_the_setting() {
    let s = scene(&wall_scene(2.0, "dropout: 0.1"));
    let world = World::build(&s).unwrap();
    let mut laser = Laser::new(&s.laser, 3);
    let (mut dropped, mut total) = (0usize, 0usize);
    for k in 0..20 {
        let scan = laser.scan(&world, k as f64);
        for (i, &r) in scan.ranges.iter().enumerate() {
            if scan.angle(i).abs() < 1.0 {
                total += 1;
                dropped += (r == f32::INFINITY) as usize;
            }
        }
    }
    let rate = dropped as f64 / total as f64;
    // Binomial sd at p = 0.1 over ~6500 rays is 0.0037: allow about 4 sd.
    assert!((rate - 0.1).abs() < 0.015, "dropout rate {rate}");
}

#[test]
fn issue_3_on_axis_poses_read_like_nudged_ones() {
    let s = scene(&forty_boxes());
    let mut world = World::build(&s).unwrap();
    let mut laser = Laser::new(&s.laser, 0);
    let nudge = 1e-4;
    for (x, y, yaw_deg) in [
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 90.0),
        (5.0, 0.0, 90.0),
        (5.0, 0.0, 180.0),
    ] {
        let yaw = f64::to_radians(yaw_deg);
        world.place_robot(Pose2::new(x, y, yaw));
        let on = laser.scan(&world, 0.0);
        let reference = laser.scan_reference(&world, 0.0);
        // The fast scan equals one BVH walk per ray, at the very pose that used to be slow.
        for (i, (a, b)) in on.ranges.iter().zip(&reference.ranges).enumerate() {
            assert!(
                a == b || (a - b).abs() < 1e-5,
                "pose ({x}, {y}, {yaw_deg}) ray {i}: {a} vs {b}"
            );
        }
        assert!(
            on.ranges.iter().filter(|r| r.is_finite()).count() > 20,
            "boxes in view"
        );
        world.place_robot(Pose2::new(x + nudge, y + nudge, yaw + nudge));
        let off = laser.scan(&world, 0.0);
        // Nudged by 0.1 mm and 0.1 mrad: ranges move by about that much, except rays that
        // graze a face or pass a corner, where the nudge may flip a hit or slide along the face.
        let close = on
            .ranges
            .iter()
            .zip(&off.ranges)
            .filter(|(a, b)| a == b || ((**a - **b).abs() as f64) < 2e-3)
            .count();
        assert!(
            close >= on.ranges.len() - 3,
            "pose ({x}, {y}, {yaw_deg}): {close} rays agree"
        );
    }
}

/// Scans at the robot's pose both ways and checks that every ray agrees within `tol` (m);
/// the finite rays compared and the fast scan.
fn scan_against_reference(
    laser: &mut Laser,
    world: &World,
    pose: Pose2,
    tol: f32,
) -> (usize, LaserScan) {
    let a = laser.scan(world, 0.0);
    let b = laser.scan_reference(world, 0.0);
    let mut finite = 0;
    for (i, (x, y)) in a.ranges.iter().zip(&b.ranges).enumerate() {
        assert!(
            x == y || (x - y).abs() < tol,
            "pose {pose:?} ray {i}: {x} vs {y}"
        );
        finite += x.is_finite() as usize;
    }
    (finite, a)
}

#[test]
fn fast_scan_equals_reference_at_many_poses() {
    let s = scene(
        r#"(name: "mixed",
            obstacles: [
                Box(center: (2.0, 1.0), size: (0.6, 0.4, 1.0), yaw_deg: 30.0),
                Cylinder(center: (-1.5, 1.5), radius: 0.4),
                Cylinder(center: (1.0, -2.0), radius: 0.2),
                Wall(from: (-4.0, 4.0), to: (4.0, 3.0)),
                Wall(from: (-4.0, -4.0), to: (-4.0, 4.0)),
            ],
            human: (start: (x: 0.5, y: 1.8)))"#,
    );
    let mut world = World::build(&s).unwrap();
    let mut laser = Laser::new(&s.laser, 0);
    let mut compared = 0;
    for k in 0..24 {
        let t = k as f64;
        let pose = Pose2::new(-2.0 + 0.17 * t, 2.0 * (0.7 * t).sin(), 0.9 * t);
        world.place_robot(pose);
        // 1 mm: the reference casts on cylinders by parry's GJK, which near tangency is off by
        // up to about 0.5 mm (a ray passing 0.1994 m from the axis of a 0.2 m cylinder read
        // 1.73923 against the exact 1.73976); the scan's own cylinder test is exact
        // (cylinder_central_ray_and_angular_span checks it to 0.1 mm).
        compared += scan_against_reference(&mut laser, &world, pose, 1e-3).0;
    }
    assert!(compared > 2000, "{compared} finite rays compared");
}

/// Among a crowd, where people stand behind people and boxes (the casts the nearest hit so far
/// rules out are left out), the scan reads what the reference reads, ray for ray, to 10 µm:
/// only boxes and capsules here, whose casts are exact in both.
#[test]
fn fast_scan_equals_reference_among_a_crowd() {
    let s = scene(
        r#"(name: "crowd", sim: (seed: 2),
            world: (floor: (size: (12.0, 12.0))),
            obstacles: [
                Box(center: (2.0, 1.0), size: (0.6, 0.4, 1.0), yaw_deg: 30.0),
                Box(center: (-2.5, -1.0), size: (1.5, 0.3, 1.0)),
            ],
            robot: (start: (x: -5.0, y: -5.0, yaw_deg: 45.0)),
            crowd: (count: 80, area: ((-5.0, -5.0), (5.0, 5.0)), seed: 7))"#,
    );
    let mut world = World::build(&s).unwrap();
    let mut laser = Laser::new(&s.laser, 0);
    let (mut compared, mut on_people) = (0, 0);
    for k in 0..30 {
        for _ in 0..10 {
            world.step(s.sim.dt);
        }
        let t = k as f64;
        let pose = Pose2::new(-3.0 + 0.2 * t, 3.0 * (0.5 * t).sin(), 0.8 * t);
        world.place_robot(pose);
        // The reference casts in the world frame, the scan in each collider's: they round
        // differently, by about a micrometre.
        let (finite, a) = scan_against_reference(&mut laser, &world, pose, 1e-5);
        compared += finite;
        // The rays that end on someone, found the reference's way with the collider named.
        let sensor = world.mount_pose(&s.laser.mount);
        let qp = world.query_pipeline(QueryFilter::default().groups(ray_groups()));
        for i in 0..a.ranges.len() {
            let (sin, cos) = a.angle(i).sin_cos();
            let dir = sensor.rotation * Vector::new(cos, sin, 0.0);
            let ray = Ray::new(sensor.translation, dir);
            if let Some((h, _)) = qp.cast_ray(&ray, s.laser.range_max as Real, true) {
                on_people += usize::from(world.person_of(h).is_some());
            }
        }
    }
    assert!(compared > 5000, "{compared} finite rays compared");
    // People fill a good part of the scans: the crowd, not the boxes, was what was compared.
    assert!(
        on_people * 4 > compared,
        "{on_people} of {compared} rays on people"
    );
}

#[test]
fn scan_follows_the_walking_person_after_steps() {
    let s = scene(
        r#"(name: "walk", human: (start: (x: 2.0, y: 0.0), speed: 1.0,
            motion: Path([(x: 4.0, y: 1.0)])))"#,
    );
    let mut world = World::build(&s).unwrap();
    let mut laser = Laser::new(&s.laser, 0);
    let mut out = laser.empty_scan();
    laser.scan_into(&world, 0.0, &mut out);
    let buffer = out.ranges.as_ptr();
    for _ in 0..60 {
        world.step(s.sim.dt);
    }
    laser.scan_into(&world, world.time, &mut out);
    assert_eq!(
        buffer,
        out.ranges.as_ptr(),
        "scan_into reuses the ranges buffer"
    );
    assert!((out.stamp - 1.0).abs() < 1e-9);
    // The nearest return is the person's capsule where the person is now, not where they began.
    let (hx, hy) = world.human_position().unwrap();
    assert!(hx > 2.5, "the person walked: x = {hx}");
    let o = world.mount_pose(&s.laser.mount).translation;
    let expect = (hx - o.x as f64).hypot(hy - o.y as f64) - 0.25;
    let nearest = out.ranges.iter().copied().fold(f32::INFINITY, f32::min) as f64;
    assert!(
        (nearest - expect).abs() < MM,
        "nearest {nearest}, expected {expect}"
    );
}
