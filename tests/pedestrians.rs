//! The pedestrian model against hand cases (issue 16): two people head-on pass each other, a
//! person beside a wall keeps off it, a group stays together, nobody squeezes through a gap
//! narrower than a body, people step round a standing robot, and a crowd never overlaps.
//! The robot stands still (an empty script) and detections come from the oracle: no GPU.

use std::path::Path;

use followbot::scene::load_str;
use followbot::sim::{RunOptions, Sim};

fn sim_of(text: &str) -> followbot::scene::SceneDef {
    load_str(text, Path::new("pedestrians.ron")).expect("scene")
}

/// Runs the scene to its end, calling `each` with every person's (id, x, y) after each tick.
fn walk(text: &str, mut each: impl FnMut(&[(u32, f64, f64)])) -> Sim<'static> {
    let scene: &'static _ = Box::leak(Box::new(sim_of(text)));
    let mut sim = Sim::new(scene, None, &RunOptions::default()).expect("sim");
    let mut at = Vec::new();
    while !sim.done() {
        sim.tick().expect("tick");
        at.clear();
        at.extend(sim.world.people.iter().map(|h| {
            let (x, y) = h.position();
            (h.id, x, y)
        }));
        each(&at);
    }
    sim
}

fn closest_pair(at: &[(u32, f64, f64)]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in at.iter().enumerate() {
        for b in &at[i + 1..] {
            best = best.min((a.1 - b.1).hypot(a.2 - b.2));
        }
    }
    best
}

const STANDING_ROBOT: &str =
    "vision: (source: Oracle), controller: Script([]), world: (floor: (size: (30.0, 30.0)))";

#[test]
fn two_people_head_on_pass_each_other() {
    let text = format!(
        r#"(name: "head_on", sim: (duration: 10.0), {STANDING_ROBOT},
            robot: (start: (x: 0.0, y: -6.0, yaw_deg: 90.0)),
            human: (start: (x: -4.0, y: 0.0, yaw_deg: 0.0), speed: 1.0,
                    motion: Path([(x: 4.0, y: 0.0)])),
            people: [(start: (x: 4.0, y: 0.0, yaw_deg: 180.0), speed: 1.0,
                      motion: Path([(x: -4.0, y: 0.0)]))])"#
    );
    let mut closest = f64::INFINITY;
    let mut widest: f64 = 0.0;
    let sim = walk(&text, |at| {
        closest = closest.min(closest_pair(at));
        widest = widest.max(at[0].2.abs()).max(at[1].2.abs());
    });
    // Two bodies of 0.25 m: their axes never come within 0.5 m (they never touch).
    assert!(closest >= 0.5, "the two came within {closest} m");
    assert!(
        widest > 0.1,
        "nobody stepped aside ({widest} m off the line)"
    );
    let ends: Vec<_> = sim.world.people.iter().map(|h| h.position()).collect();
    assert!(
        ends[0].0 > 3.7 && ends[1].0 < -3.7,
        "did not pass: {ends:?}"
    );
}

#[test]
fn a_person_walking_beside_a_wall_keeps_off_it() {
    // The path runs 0.3 m from the wall's face: the push keeps the body (0.25 m) off it.
    let text = format!(
        r#"(name: "wall", sim: (duration: 9.0), {STANDING_ROBOT},
            robot: (start: (x: 0.0, y: -4.0, yaw_deg: 0.0)),
            obstacles: [Wall(from: (-5.0, 1.0), to: (5.0, 1.0), thickness: 0.1)],
            human: (start: (x: -4.0, y: 0.65, yaw_deg: 0.0), speed: 1.2,
                    motion: Path([(x: 4.0, y: 0.65)])))"#
    );
    let mut nearest = f64::INFINITY;
    walk(&text, |at| nearest = nearest.min((1.0 - 0.05) - at[0].2));
    assert!(
        nearest >= 0.25,
        "the axis came {nearest} m from the wall's face (radius 0.25)"
    );
}

#[test]
fn a_group_walks_together_past_a_crossing_person() {
    let text = format!(
        r#"(name: "group", sim: (duration: 14.0), {STANDING_ROBOT},
            robot: (start: (x: 0.0, y: -7.0, yaw_deg: 90.0)),
            human: (start: (x: 6.0, y: 3.0, yaw_deg: -90.0), speed: 1.3,
                    motion: Path([(x: 6.0, y: -4.0)])),
            people: [
                (group: 1, start: (x: -5.0, y: 0.0, yaw_deg: 0.0), speed: 1.0, motion: Path([(x: 9.0, y: 0.0)])),
                (group: 1, start: (x: -5.0, y: 0.8, yaw_deg: 0.0), speed: 1.1, motion: Path([(x: 9.0, y: 0.8)])),
                (group: 1, start: (x: -5.7, y: 0.4, yaw_deg: 0.0), speed: 0.9, motion: Path([(x: 9.0, y: 0.4)])),
            ])"#
    );
    let mut spread: f64 = 0.0;
    let mut overlap = f64::INFINITY;
    walk(&text, |at| {
        let g = &at[1..];
        let (cx, cy) = (
            g.iter().map(|p| p.1).sum::<f64>() / 3.0,
            g.iter().map(|p| p.2).sum::<f64>() / 3.0,
        );
        for p in g {
            spread = spread.max((p.1 - cx).hypot(p.2 - cy));
        }
        overlap = overlap.min(closest_pair(at));
    });
    // Speeds 0.9 to 1.1 m/s over 14 s would spread them 2.8 m apart without the pull.
    assert!(
        spread < 1.6,
        "a member strayed {spread} m from the group's centre"
    );
    assert!(overlap >= 0.5, "two people overlapped ({overlap} m apart)");
}

#[test]
fn nobody_squeezes_through_a_gap_narrower_than_a_body() {
    // Two boxes leave a 0.4 m gap at x = 0; the person (0.5 m wide) wants to go through.
    let text = format!(
        r#"(name: "gap", sim: (duration: 12.0), {STANDING_ROBOT},
            robot: (start: (x: -6.0, y: -6.0, yaw_deg: 0.0)),
            obstacles: [
                Box(center: (0.0, 2.7), size: (0.4, 5.0, 1.5)),
                Box(center: (0.0, -2.7), size: (0.4, 5.0, 1.5)),
            ],
            human: (start: (x: -3.0, y: 0.0, yaw_deg: 0.0), speed: 1.0,
                    motion: Path([(x: 3.0, y: 0.0)])))"#
    );
    let mut furthest = f64::NEG_INFINITY;
    walk(&text, |at| {
        if at[0].2.abs() < 5.2 {
            furthest = furthest.max(at[0].1);
        }
    });
    // The near faces are at x = -0.2 and the corners 0.2 m off the axis: a disc of 0.25 m
    // nestles into the mouth with its axis at most sqrt(0.25² - 0.2²) = 0.15 m short of the
    // faces, and never gets further (let alone through).
    assert!(
        furthest <= -0.2 - 0.15 + 0.01,
        "the person got to x = {furthest}"
    );
}

#[test]
fn people_step_round_a_standing_robot() {
    // Both walk straight through where the robot stands; neither may touch it.
    let text = format!(
        r#"(name: "round_robot", sim: (duration: 12.0), {STANDING_ROBOT},
            robot: (start: (x: 0.0, y: 0.0, yaw_deg: 90.0)),
            human: (start: (x: -4.0, y: 0.0, yaw_deg: 0.0), speed: 1.0,
                    motion: Path([(x: 4.0, y: 0.0)])),
            people: [(start: (x: 0.0, y: 4.0, yaw_deg: -90.0), speed: 1.2,
                      motion: Path([(x: 0.0, y: -4.0)]))])"#
    );
    let sim = walk(&text, |_| {});
    let c = sim.world.contacts;
    assert_eq!(
        (c.human, c.bystanders),
        (0, 0),
        "people touched the standing robot"
    );
    let ends: Vec<_> = sim.world.people.iter().map(|h| h.position()).collect();
    assert!(
        (ends[0].0 - 4.0).hypot(ends[0].1) < 0.3 && (ends[1].1 + 4.0).hypot(ends[1].0) < 0.3,
        "they did not get round: {ends:?}"
    );
}

#[test]
fn a_crowd_of_forty_never_overlaps_and_keeps_walking() {
    let text = format!(
        r#"(name: "crowd", sim: (duration: 20.0, seed: 5), {STANDING_ROBOT},
            obstacles: [Box(center: (2.0, 2.0), size: (1.0, 1.0, 1.0)),
                        Cylinder(center: (-2.0, -1.0), radius: 0.5, height: 1.0)],
            robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
            crowd: (count: 40, area: ((-7.0, -7.0), (7.0, 7.0))))"#
    );
    let mut overlap = f64::INFINITY;
    let sim = walk(&text, |at| overlap = overlap.min(closest_pair(at)));
    // Capsules of 0.25 m. Each body moves against the others' positions before the step,
    // so two stepping into the same spot at once may overlap by a step or two of walking
    // (a few cm); nobody passes through anybody.
    assert!(
        overlap >= 0.5 - 0.05,
        "two people overlapped: {overlap} m apart"
    );
    let walked: f64 = sim.world.people.iter().map(|h| h.walked).sum::<f64>() / 40.0;
    assert!(walked > 10.0, "people walked {walked} m on average in 20 s");
    assert_eq!(
        sim.world.contacts.bystanders, 0,
        "someone touched the robot"
    );
}

#[test]
fn how_much_a_person_heeds_the_robot_sets_the_room_they_give_it() {
    // A path straight past a standing robot, 0.9 m from its centre: the closest approach
    // grows from impassive to regular to scared, and a curious person walks up and stops.
    let closest = |heed: &str, path: &str| {
        let text = format!(
            r#"(name: "heed", sim: (duration: 10.0), {STANDING_ROBOT},
                robot: (start: (x: 0.0, y: 0.0, yaw_deg: 90.0)),
                human: (start: (x: -4.0, y: 0.9, yaw_deg: 0.0), speed: 1.0, heed: {heed},
                        motion: {path}))"#
        );
        let mut best = f64::INFINITY;
        walk(&text, |at| best = best.min(at[0].1.hypot(at[0].2)));
        best
    };
    let past = "Path([(x: 4.0, y: 0.9)])";
    let (imp, reg, scared) = (
        closest("Impassive", past),
        closest("Regular", past),
        closest("Scared", past),
    );
    assert!(
        imp < reg && reg < scared,
        "impassive {imp}, regular {reg}, scared {scared}"
    );
    // Curious: standing 3 m off, it walks up to about 1.2 m and stays there.
    let text = format!(
        r#"(name: "curious", sim: (duration: 8.0), {STANDING_ROBOT},
            robot: (start: (x: 0.0, y: 0.0, yaw_deg: 90.0)),
            human: (start: (x: 3.0, y: 0.0, yaw_deg: 180.0), speed: 1.0, heed: Curious,
                    motion: Cycle([(x: 3.0, y: 2.0), (x: 3.0, y: -2.0)])))"#
    );
    let sim = walk(&text, |_| {});
    let (x, y) = sim.world.human_position().expect("person");
    let d = x.hypot(y);
    assert!(
        (1.0..1.6).contains(&d),
        "the curious person ended {d} m from the robot"
    );
}

/// The pedestrian model's grid of obstacles gives what rapier's query pipeline gives: the
/// nearest obstacle within the reach, or none, at points all over a floor of boxes,
/// cylinders and walls (people in the world, which the pipeline's filter passes over).
#[test]
fn the_obstacle_grid_answers_as_the_query_pipeline_does() {
    use followbot::world::statics::ObstacleGrid;
    use followbot::world::{GROUP_HUMAN, GROUP_OBSTACLE, World};
    use rapier3d::prelude::*;
    let scene = sim_of(&format!(
        "(name: \"grid\", {STANDING_ROBOT}, obstacles: [
            Box(center: (2.0, 1.0), size: (0.6, 0.4, 1.0), yaw_deg: 30.0),
            Box(center: (-3.0, -2.0), size: (1.0, 1.0, 0.3), yaw_deg: 0.0),
            Cylinder(center: (0.5, -4.0), radius: 0.3, height: 1.2),
            Wall(from: (-6.0, 5.0), to: (6.0, 6.0), thickness: 0.2, height: 2.0),
        ], crowd: (count: 20, area: ((-8.0, -8.0), (8.0, 8.0)), seed: 4))"
    ));
    let world = World::build(&scene).expect("world");
    let reach = 1.45;
    let grid = ObstacleGrid::build(&world.physics, &world.obstacles, reach);
    let qp = world.physics.broad_phase.as_query_pipeline(
        world.physics.narrow_phase.query_dispatcher(),
        &world.physics.bodies,
        &world.physics.colliders,
        QueryFilter::default().groups(InteractionGroups::new(
            GROUP_HUMAN,
            GROUP_OBSTACLE,
            InteractionTestMode::And,
        )),
    );
    let (mut found, mut none) = (0, 0);
    for i in 0..120 {
        for j in 0..120 {
            let at = Vector::new(-12.0 + 0.2 * i as Real, -12.0 + 0.2 * j as Real, 0.5);
            for max in [0.4, reach as Real] {
                let want = qp.project_point(at, max, true).map(|(_, p)| p);
                let got = grid.nearest(&world.physics, at, max);
                match (want, got) {
                    (Some(w), Some(g)) => {
                        found += 1;
                        assert_eq!(w.is_inside, g.is_inside, "{at:?}");
                        assert!((w.point - g.point).length() < 1e-6, "{at:?}: {w:?} {g:?}");
                    }
                    (None, None) => none += 1,
                    (w, g) => panic!("{at:?} within {max}: pipeline {w:?}, grid {g:?}"),
                }
            }
        }
    }
    assert!(found > 1000 && none > 1000, "{found} found, {none} none");
}

/// Who moved into whom (SEAN's split of contacts): a robot turning in place sweeps its
/// corners into a person who edges toward its flank. The chassis' centre hardly moves, but
/// its corner does, at about 0.3 m from the centre times the turn rate: the touch is the
/// robot's. (Judged by the centre's speed, the person's 0.15 m/s would make it theirs.)
#[test]
fn a_robot_turning_in_place_into_a_person_is_the_robots_contact() {
    let text = r#"(name: "turn_into", sim: (duration: 4.0),
        vision: (source: Oracle), world: (floor: (size: (30.0, 30.0))),
        controller: Script([(duration: 4.0, v: 0.0, w: 2.5)]),
        robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
        human: (start: (x: 0.0, y: 0.58, yaw_deg: -90.0), speed: 0.05, heed: Impassive,
                motion: Path([(x: 0.0, y: -3.0)])))"#;
    let sim = walk(text, |_| {});
    let c = sim.world.contacts;
    assert!(
        c.human >= 1,
        "the turning chassis never met the person: {c:?}"
    );
    assert_eq!(c.robot_on_person, c.human, "{c:?}");
    assert_eq!(c.person_on_robot, 0, "{c:?}");
}
