//! The potential field on hand-made scans: the heading it gives.

use super::*;
use crate::control::testkit::{Shape, corridor, gap, points, wall_ahead};
use crate::scene::RobotDef;

const SPACING: f64 = std::f64::consts::TAU / 1024.0;

fn steer_for(shapes: &[Shape], goal: (f64, f64), goal_free: bool) -> PfSteer {
    let fp = Footprint::of(&RobotDef::default());
    let mut mem = PfMemory::default();
    steer(
        &points(shapes),
        SPACING,
        goal,
        goal_free,
        &fp,
        &PfDef::default(),
        &mut mem,
    )
}

#[test]
fn with_nothing_near_the_field_points_at_the_goal() {
    let s = steer_for(&[], (2.0, 1.0), true);
    assert!((s.heading - 0.5f64.atan()).abs() < 1e-9);
    assert!(!s.escaping);
}

#[test]
fn a_wall_ahead_is_a_local_minimum_and_its_edge_is_followed() {
    let s = steer_for(&wall_ahead(0.5, 3.0), (3.0, 0.0), false);
    assert!(s.escaping, "{s:?}");
    assert!(
        s.heading.abs() > 60f64.to_radians(),
        "{}",
        s.heading.to_degrees()
    );
}

#[test]
fn the_escape_turns_toward_the_goals_side() {
    let s = steer_for(&wall_ahead(0.5, 3.0), (3.0, 1.0), false);
    assert!(s.escaping && s.heading > 60f64.to_radians(), "{s:?}");
    let s = steer_for(&wall_ahead(0.5, 3.0), (3.0, -1.0), false);
    assert!(s.escaping && s.heading < -60f64.to_radians(), "{s:?}");
}

#[test]
fn a_post_on_the_target_line_is_passed_beside() {
    // a little off the line, as a real one always is
    let post = ((0.7, 0.03), 0.125);
    let s = steer_for(&[Shape::Circle(post.0, post.1)], (3.0, 0.0), false);
    let miss = (-post.0.0 * s.heading.sin() + post.0.1 * s.heading.cos()).abs();
    assert!(s.heading < -15f64.to_radians(), "{s:?}");
    assert!(miss > post.1 + 0.19, "{s:?} passes {miss} from the centre");
}

#[test]
fn a_gap_just_wider_than_the_robot_is_taken() {
    let s = steer_for(&gap(0.8, 0.6, 0.0), (3.0, 0.0), true);
    assert!(!s.escaping);
    assert!(
        s.heading.abs() < 3f64.to_radians(),
        "{}",
        s.heading.to_degrees()
    );
    // and off-centre, the field pushes toward the gap's middle
    let s = steer_for(&gap(0.8, 0.6, 0.1), (3.0, 0.1), true);
    let y = 0.8 * s.heading.tan();
    assert!((0.0..0.2).contains(&y), "crosses at y = {y}");
}

#[test]
fn a_corridor_is_driven_down_its_middle() {
    let s = steer_for(&corridor(1.0), (4.0, 0.0), true);
    assert!(
        s.heading.abs() < 2f64.to_radians(),
        "{}",
        s.heading.to_degrees()
    );
    assert!(s.force.0 > 0.5, "the walls hold the robot back: {s:?}");
    // nearer the left wall: pushed right
    let shapes = [
        Shape::Segment((-3.0, 0.35), (6.0, 0.35)),
        Shape::Segment((-3.0, -0.65), (6.0, -0.65)),
    ];
    let s = steer_for(&shapes, (4.0, -0.15), true);
    assert!(s.heading < 0.0 && s.heading > -30f64.to_radians(), "{s:?}");
}
