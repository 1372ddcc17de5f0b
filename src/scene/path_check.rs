//! A person's `Path` must not lead through an obstacle (issue 14): the person's axis walking
//! straight from one waypoint to the next (from the start to the first) may not cross an
//! obstacle's footprint. The person is a capsule that slides along what it meets,
//! so passing close by, or brushing an obstacle with the body, is fine; but a leg that goes
//! through one stalls the person against it for the rest of the run.

use super::footprint::Shape;
use super::invalid::ValidationError;
use super::{HumanDef, MotionDef, ObstacleDef};

/// Obstacles no taller than this stand under the capsule (its bottom is 2 cm up), m.
const UNDERFOOT: f64 = 0.02;

fn height(o: &ObstacleDef) -> f64 {
    match o {
        ObstacleDef::Box(b) => b.size[2],
        ObstacleDef::Cylinder(c) => c.height,
        ObstacleDef::Wall(w) => w.height,
    }
}

/// True when the segment a-b passes through the inside of `shape` (touching is not).
fn crosses(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> bool {
    const IN: f64 = 1e-6;
    match *shape {
        Shape::Disc { c, r } => {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a[0] + t * dx - c[0]).hypot(a[1] + t * dy - c[1]) < r - IN
        }
        Shape::Rect { c, half, yaw } => {
            // Into the rectangle's frame, then the slab test against its box.
            let (s, co) = yaw.sin_cos();
            let local = |p: [f64; 2]| {
                let (x, y) = (p[0] - c[0], p[1] - c[1]);
                [x * co + y * s, -x * s + y * co]
            };
            let (p, q) = (local(a), local(b));
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            for k in 0..2 {
                let h = half[k] - IN;
                if h <= 0.0 {
                    return false;
                }
                let d = q[k] - p[k];
                if d.abs() < 1e-15 {
                    if p[k].abs() >= h {
                        return false;
                    }
                } else {
                    let (mut u, mut v) = ((-h - p[k]) / d, (h - p[k]) / d);
                    if u > v {
                        std::mem::swap(&mut u, &mut v);
                    }
                    t0 = t0.max(u);
                    t1 = t1.min(v);
                }
            }
            t0 < t1
        }
    }
}

/// Checks the person's path against the obstacles. Legs and obstacles are compared through
/// their bounding boxes first, so the cost is about one comparison per pair.
pub fn check(h: &HumanDef, obstacles: &[ObstacleDef]) -> Result<(), ValidationError> {
    check_at("human", h, obstacles)
}

/// As [`check`], for the person at field path `field` (`people[3]`); a `Cycle`'s closing leg,
/// from its last waypoint back to its first, is checked too.
pub fn check_at(
    field: &str,
    h: &HumanDef,
    obstacles: &[ObstacleDef],
) -> Result<(), ValidationError> {
    let (wps, cycle) = match &h.motion {
        MotionDef::Path(w) => (w, false),
        MotionDef::Cycle(w) => (w, true),
        _ => return Ok(()),
    };
    let shapes: Vec<(usize, Shape, [f64; 4])> = obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| height(o) > UNDERFOOT)
        .map(|(i, o)| {
            let s = Shape::obstacle(o);
            let bb = match s {
                Shape::Disc { c, r } => [c[0] - r, c[1] - r, c[0] + r, c[1] + r],
                Shape::Rect { c, half, yaw } => {
                    let (s, co) = yaw.sin_cos();
                    let ex = half[0] * co.abs() + half[1] * s.abs();
                    let ey = half[0] * s.abs() + half[1] * co.abs();
                    [c[0] - ex, c[1] - ey, c[0] + ex, c[1] + ey]
                }
            };
            (i, s, bb)
        })
        .collect();
    if shapes.is_empty() {
        return Ok(());
    }
    let mut from = [h.start.x, h.start.y];
    let closing = wps.first().filter(|_| cycle && wps.len() > 1);
    for (k, w) in wps.iter().chain(closing).enumerate() {
        let k = k % wps.len();
        let to = [w.x, w.y];
        let (x0, x1) = (from[0].min(to[0]), from[0].max(to[0]));
        let (y0, y1) = (from[1].min(to[1]), from[1].max(to[1]));
        for (i, s, bb) in &shapes {
            if x1 < bb[0] || x0 > bb[2] || y1 < bb[1] || y0 > bb[3] {
                continue;
            }
            if crosses(s, from, to) {
                return Err(ValidationError {
                    field: format!("{field}.motion[{k}]"),
                    message: format!(
                        "the path from ({}, {}) to ({}, {}) goes through obstacles[{i}]: the person would stall against it; add a waypoint round it",
                        from[0], from[1], to[0], to[1]
                    ),
                    limit: false,
                });
            }
        }
        from = to;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legs_through_and_past_shapes() {
        let disc = Shape::Disc {
            c: [0.0, 0.0],
            r: 1.0,
        };
        assert!(crosses(&disc, [-2.0, 0.0], [2.0, 0.0]));
        assert!(!crosses(&disc, [-2.0, 1.0], [2.0, 1.0]), "tangent");
        assert!(!crosses(&disc, [-2.0, 0.0], [-1.5, 0.0]), "stops short");
        let rect = Shape::Rect {
            c: [0.0, 0.0],
            half: [1.0, 0.5],
            yaw: std::f64::consts::FRAC_PI_2,
        };
        assert!(crosses(&rect, [-2.0, 0.0], [2.0, 0.0]));
        assert!(crosses(&rect, [-2.0, 0.6], [2.0, 0.6]), "it reaches y = 1");
        assert!(!crosses(&rect, [-2.0, 1.1], [2.0, 1.1]), "past its end");
        assert!(crosses(&rect, [0.0, -2.0], [0.0, 2.0]));
        assert!(!crosses(&rect, [0.5, -2.0], [0.5, 2.0]), "along its side");
        assert!(
            !crosses(&rect, [0.2, 1.0], [0.2, 3.0]),
            "from its end outwards"
        );
    }
}
