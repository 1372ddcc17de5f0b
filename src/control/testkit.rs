//! Hand-made laser scans for the avoidance tests (issue 17): walls, gaps, posts, corridors
//! in the robot frame, seen by a URG-04LX-like laser 0.17 m ahead of the axle.

use super::avoid;
use crate::geom::Pose2;
use crate::types::LaserScan;

/// The laser's mount, m ahead of the axle.
pub const LASER_X: f64 = 0.17;

/// Something the synthetic laser sees, robot frame.
#[derive(Debug, Clone, Copy)]
pub enum Shape {
    /// A post: centre and radius, m.
    Circle((f64, f64), f64),
    /// A straight face between two ends, m.
    Segment((f64, f64), (f64, f64)),
}

/// Distance along the ray from `o` in direction `u` to `shape`, if it is hit.
pub fn hit(o: (f64, f64), u: (f64, f64), shape: Shape) -> Option<f64> {
    match shape {
        Shape::Circle(c, r) => {
            let (dx, dy) = (o.0 - c.0, o.1 - c.1);
            let b = u.0 * dx + u.1 * dy;
            let disc = b * b - (dx * dx + dy * dy - r * r);
            let s = -b - disc.sqrt();
            (disc >= 0.0 && s > 0.0).then_some(s)
        }
        Shape::Segment(a, b) => {
            let (ex, ey) = (b.0 - a.0, b.1 - a.1);
            let den = u.0 * ey - u.1 * ex;
            if den.abs() < 1e-12 {
                return None;
            }
            let (wx, wy) = (a.0 - o.0, a.1 - o.1);
            let s = (wx * ey - wy * ex) / den;
            let k = (wx * u.1 - wy * u.0) / den;
            (s > 0.0 && (0.0..=1.0).contains(&k)).then_some(s)
        }
    }
}

/// A 683-ray, 240-degree, 5 m scan of `shapes`.
pub fn scan(shapes: &[Shape]) -> LaserScan {
    scan_at(0.0, shapes)
}

/// A URG-04LX-like scan (683 rays, 360/1024 deg apart, 5 m) taken at `stamp` by a laser at
/// (`LASER_X`, 0) in the robot frame, of `shapes` given in the robot frame.
pub fn scan_at(stamp: f64, shapes: &[Shape]) -> LaserScan {
    let inc = std::f32::consts::TAU / 1024.0;
    let mut s = LaserScan {
        stamp,
        frame: Pose2::new(LASER_X, 0.0, 0.0),
        angle_min: -341.0 * inc,
        angle_max: 341.0 * inc,
        angle_increment: inc,
        time_increment: 0.0,
        scan_time: 0.1,
        range_min: 0.02,
        range_max: 5.0,
        ranges: Vec::new(),
    };
    s.ranges = (0..683)
        .map(|i| {
            let a = f64::from(s.angle(i));
            let best = shapes
                .iter()
                .filter_map(|&sh| hit((LASER_X, 0.0), (a.cos(), a.sin()), sh))
                .fold(f64::INFINITY, f64::min);
            if best <= 5.0 {
                best as f32
            } else {
                f32::INFINITY
            }
        })
        .collect();
    s
}

/// The scan's returns as robot-frame points.
pub fn points(shapes: &[Shape]) -> Vec<(f64, f64)> {
    let s = scan(shapes);
    avoid::returns(&s, s.frame)
        .iter()
        .map(|r| (r.x, r.y))
        .collect()
}

/// A wall across the way `x` m ahead, `half` m either side.
pub fn wall_ahead(x: f64, half: f64) -> Vec<Shape> {
    vec![Shape::Segment((x, -half), (x, half))]
}

/// A wall `x` m ahead with a gap `width` m wide centred on `y`.
pub fn gap(x: f64, width: f64, y: f64) -> Vec<Shape> {
    vec![
        Shape::Segment((x, y + width / 2.0), (x, 4.0)),
        Shape::Segment((x, -4.0), (x, y - width / 2.0)),
    ]
}

/// A straight corridor along x, `width` m wide between its walls, centred on y = 0.
pub fn corridor(width: f64) -> Vec<Shape> {
    let h = width / 2.0;
    vec![
        Shape::Segment((-3.0, h), (6.0, h)),
        Shape::Segment((-3.0, -h), (6.0, -h)),
    ]
}
