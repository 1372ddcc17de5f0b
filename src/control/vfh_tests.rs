//! VFH+ on hand-made scans: the heading it chooses.

use super::*;
use crate::control::testkit::{Shape, corridor, gap, points, wall_ahead};

const HALF_WIDTH: f64 = 0.1905;

fn input(target: (f64, f64)) -> VfhInput {
    VfhInput {
        target: target.1.atan2(target.0),
        yaw: 0.0,
        half_width: HALF_WIDTH,
        speed: 0.3,
        max_turn_rate: 2.0,
    }
}

fn choose_for(shapes: &[Shape], target: (f64, f64)) -> Option<f64> {
    let mut mem = VfhMemory::default();
    choose(
        &points(shapes),
        &input(target),
        &VfhDef::default(),
        &mut mem,
    )
}

/// Distance from a point to the straight ray at `heading` from the origin.
fn miss(heading: f64, p: (f64, f64)) -> f64 {
    (-p.0 * heading.sin() + p.1 * heading.cos()).abs()
}

#[test]
fn nothing_in_the_window_goes_straight_at_the_target() {
    let h = choose_for(&[], (3.0, 1.0)).expect("free");
    assert!((h - (1.0f64).atan2(3.0)).abs() < 1e-9, "{h}");
}

#[test]
fn a_wall_ahead_turns_the_robot_past_its_end() {
    // a wall 0.7 m ahead, 6 m long, square across the way to the target behind it
    let h = choose_for(&wall_ahead(0.7, 3.0), (3.0, 0.0)).expect("a valley to the side");
    assert!(h.abs() > 50f64.to_radians(), "{}", h.to_degrees());
}

#[test]
fn a_gap_just_wider_than_the_robot_is_taken() {
    // 0.6 m: the robot's 0.381 m and the safety layer's 0.05 m margins, with 0.12 m to spare
    // 0.6 m ahead, off to the left: the straight line to the target grazes the right post
    let shapes = gap(0.6, 0.6, 0.2);
    let target = (3.0, 0.2);
    let h = choose_for(&shapes, target).expect("the gap is a valley");
    // through the gap: the line at h crosses x = 0.6 between the gap's edges, clearing each
    // by half the robot's width less a few centimetres of sector rounding
    let y = 0.6 * h.tan();
    assert!(
        (y - 0.2).abs() < 0.3 - HALF_WIDTH + 0.03,
        "crosses at y = {y}"
    );
}

#[test]
fn a_post_on_the_target_line_is_passed_beside() {
    let post = ((0.8, 0.0), 0.125);
    let h = choose_for(&[Shape::Circle(post.0, post.1)], (3.0, 0.0)).expect("free beside");
    // the straight line at h clears the post by the robot's half-width
    assert!(
        miss(h, post.0) >= post.1 + HALF_WIDTH,
        "heading {} passes {} from the post's centre",
        h.to_degrees(),
        miss(h, post.0)
    );
}

#[test]
fn a_corridor_is_driven_down_its_middle() {
    for target in [(4.0, 0.0), (4.0, 0.3), (4.0, -0.3)] {
        let h = choose_for(&corridor(1.0), target).expect("the corridor is free ahead");
        assert!(
            h.abs() < 5f64.to_radians(),
            "{target:?}: {}",
            h.to_degrees()
        );
    }
}

#[test]
fn the_previous_choice_holds_between_equal_valleys() {
    // a post dead ahead: left and right are equal for the target; the first choice sticks
    let shapes = [Shape::Circle((0.8, 0.0), 0.125)];
    let pts = points(&shapes);
    let mut mem = VfhMemory::default();
    let first = choose(&pts, &input((3.0, 0.0)), &VfhDef::default(), &mut mem).expect("free");
    for _ in 0..5 {
        let again = choose(&pts, &input((3.0, 0.0)), &VfhDef::default(), &mut mem).expect("free");
        assert_eq!(again.signum(), first.signum());
    }
}

#[test]
fn closed_all_round_gives_none() {
    let ring: Vec<Shape> = (0..36)
        .map(|k| {
            let a = f64::from(k) * 10f64.to_radians();
            Shape::Circle((0.5 * a.cos(), 0.5 * a.sin()), 0.06)
        })
        .collect();
    // the laser sees 240 degrees; the mask and the enlargement close the rest in front
    let mut mem = VfhMemory::default();
    let mut inp = input((3.0, 0.0));
    inp.speed = 0.0;
    let got = choose(&points(&ring), &inp, &VfhDef::default(), &mut mem);
    if let Some(h) = got {
        // only the blind sector behind can be open
        assert!(h.abs() > 120f64.to_radians(), "{}", h.to_degrees());
    }
}
