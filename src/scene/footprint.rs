//! Floor footprints of a scene's bodies, for the validator's "starts inside an obstacle"
//! checks: discs and rotated rectangles on the floor plane, and whether two overlap.
//!
//! The shapes are those `world::build` and `world::robot` give the colliders: an obstacle's
//! is its [`Solid`](super::solid::Solid)'s footprint; the robot is the rectangle that holds its chassis (centred `CHASSIS_OFFSET_X` behind the axle)
//! and both wheels.

use super::p3dx::{CHASSIS_OFFSET_X, WHEEL_WIDTH};
use super::solid::Footprint;
use super::{HumanDef, ObstacleDef, RobotDef};

/// How deep two footprints must overlap to count, m: shapes that only touch are apart.
const TOUCH: f64 = 1e-6;

/// A footprint on the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Shape {
    /// A disc: centre (x, y) and radius, m.
    Disc { c: [f64; 2], r: f64 },
    /// A rectangle: centre, half extents along its own axes, m; rotation about z, rad.
    Rect {
        c: [f64; 2],
        half: [f64; 2],
        yaw: f64,
    },
}

impl Shape {
    /// The footprint of an obstacle: its solid's ([`super::solid`]).
    pub(crate) fn obstacle(o: &ObstacleDef) -> Shape {
        let s = o.solid();
        match s.footprint {
            Footprint::Rect { half } => Shape::Rect {
                c: s.center,
                half,
                yaw: s.yaw,
            },
            Footprint::Disc { radius } => Shape::Disc {
                c: s.center,
                r: radius,
            },
        }
    }

    /// The robot's footprint at its start pose: the rectangle holding chassis and wheels.
    pub(crate) fn robot(r: &RobotDef) -> Shape {
        let [len, width, _] = r.body_size;
        let back = (CHASSIS_OFFSET_X - len / 2.0).min(-r.wheel_radius);
        let front = (CHASSIS_OFFSET_X + len / 2.0).max(r.wheel_radius);
        let half_y = (width / 2.0).max(r.track / 2.0 + WHEEL_WIDTH / 2.0);
        let yaw = r.start.yaw_deg.to_radians();
        // The rectangle's centre, offset from the axle along the robot's heading.
        let mid = (back + front) / 2.0;
        Shape::Rect {
            c: [r.start.x + mid * yaw.cos(), r.start.y + mid * yaw.sin()],
            half: [(front - back) / 2.0, half_y],
            yaw,
        }
    }

    /// The person's footprint at the start pose.
    pub(crate) fn human(h: &HumanDef) -> Shape {
        Shape::Disc {
            c: [h.start.x, h.start.y],
            r: h.radius,
        }
    }

    /// True when the two footprints overlap by more than [`TOUCH`]. Non-finite geometry
    /// (overflowing coordinates) counts as apart: the range checks speak for it.
    pub(crate) fn overlaps(&self, other: &Shape) -> bool {
        // Bounding discs farther apart than their radii (with room for rounding, far more
        // than the exact tests' own and far less than [`TOUCH`]) cannot overlap: most pairs a
        // crowd's placing tries end here, without a square root or a turn. (A pre-filter
        // with the exact test behind it, so plain squares: `geom::hypot_cmp`'s checks cost
        // more here than they save.)
        let ((ca, ba), (cb, bb)) = (self.bound(), other.bound());
        let (dx, dy) = (ca[0] - cb[0], ca[1] - cb[1]);
        let reach = ba + bb;
        if dx * dx + dy * dy > reach * reach * (1.0 + 1e-9) && reach >= 0.0 {
            return false;
        }
        self.overlaps_exactly(other)
    }

    /// A disc holding the shape: its centre and a radius no smaller than its farthest point's
    /// distance (a rectangle's half extents summed).
    fn bound(&self) -> ([f64; 2], f64) {
        match *self {
            Shape::Disc { c, r } => (c, r),
            Shape::Rect { c, half, .. } => (c, half[0].abs() + half[1].abs()),
        }
    }

    /// [`Shape::overlaps`] without the bounding discs' shortcut.
    fn overlaps_exactly(&self, other: &Shape) -> bool {
        match (*self, *other) {
            (Shape::Disc { c: a, r: ra }, Shape::Disc { c: b, r: rb }) => {
                (a[0] - b[0]).hypot(a[1] - b[1]) < ra + rb - TOUCH
            }
            (Shape::Disc { c, r }, Shape::Rect { c: rc, half, yaw })
            | (Shape::Rect { c: rc, half, yaw }, Shape::Disc { c, r }) => {
                // The disc's centre in the rectangle's frame, then the nearest point of it.
                let (s, co) = yaw.sin_cos();
                let (dx, dy) = (c[0] - rc[0], c[1] - rc[1]);
                let (lx, ly) = (co * dx + s * dy, -s * dx + co * dy);
                let qx = lx - lx.clamp(-half[0], half[0]);
                let qy = ly - ly.clamp(-half[1], half[1]);
                qx.hypot(qy) < r - TOUCH
            }
            (
                Shape::Rect {
                    c: ca,
                    half: ha,
                    yaw: ya,
                },
                Shape::Rect {
                    c: cb,
                    half: hb,
                    yaw: yb,
                },
            ) => {
                // Separating axes: the two axes of each rectangle.
                let axes_a = axes(ya);
                let axes_b = axes(yb);
                let d = [cb[0] - ca[0], cb[1] - ca[1]];
                axes_a.iter().chain(axes_b.iter()).all(|n| {
                    let dist = dot(d, *n).abs();
                    let ra = ha[0] * dot(axes_a[0], *n).abs() + ha[1] * dot(axes_a[1], *n).abs();
                    let rb = hb[0] * dot(axes_b[0], *n).abs() + hb[1] * dot(axes_b[1], *n).abs();
                    dist < ra + rb - TOUCH
                })
            }
        }
    }
}

fn axes(yaw: f64) -> [[f64; 2]; 2] {
    let (s, c) = yaw.sin_cos();
    [[c, s], [-s, c]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, y: f64, hx: f64, hy: f64, yaw_deg: f64) -> Shape {
        Shape::Rect {
            c: [x, y],
            half: [hx, hy],
            yaw: yaw_deg.to_radians(),
        }
    }

    fn disc(x: f64, y: f64, r: f64) -> Shape {
        Shape::Disc { c: [x, y], r }
    }

    #[test]
    fn the_bounding_discs_shortcut_agrees_with_the_exact_tests() {
        // Shapes a little apart, touching, and a little into each other, at every turn.
        let mut next = crate::geom::test_stream(7);
        let mut shortcuts = 0;
        for _ in 0..20_000 {
            let shape = |next: &mut dyn FnMut() -> f64| {
                let c = [4.0 * next() - 2.0, 4.0 * next() - 2.0];
                if next() < 0.5 {
                    disc(c[0], c[1], 0.05 + next())
                } else {
                    rect(c[0], c[1], 0.05 + next(), 0.05 + next(), 360.0 * next())
                }
            };
            let (a, b) = (shape(&mut next), shape(&mut next));
            assert_eq!(a.overlaps(&b), a.overlaps_exactly(&b), "{a:?} {b:?}");
            assert_eq!(b.overlaps(&a), b.overlaps_exactly(&a), "{b:?} {a:?}");
            let ((ca, ra), (cb, rb)) = (a.bound(), b.bound());
            shortcuts += usize::from((ca[0] - cb[0]).hypot(ca[1] - cb[1]) > ra + rb);
        }
        // The shortcut is taken often enough for the comparison to mean something.
        assert!(shortcuts > 2000, "{shortcuts}");
        // Discs exactly touching and a hair apart.
        assert!(!disc(0.0, 0.0, 1.0).overlaps(&disc(2.0 + 1e-12, 0.0, 1.0)));
        assert!(disc(0.0, 0.0, 1.0).overlaps(&disc(2.0 - 1e-5, 0.0, 1.0)));
    }

    #[test]
    fn discs() {
        assert!(disc(0.0, 0.0, 1.0).overlaps(&disc(1.5, 0.0, 1.0)));
        // Touching is not overlapping.
        assert!(!disc(0.0, 0.0, 1.0).overlaps(&disc(2.0, 0.0, 1.0)));
    }

    #[test]
    fn disc_and_rotated_rectangle() {
        // A 2 x 0.2 slab rotated 45 degrees: its corner region along x is empty.
        let slab = rect(0.0, 0.0, 1.0, 0.1, 45.0);
        assert!(slab.overlaps(&disc(0.5, 0.5, 0.05)));
        assert!(!slab.overlaps(&disc(0.9, 0.0, 0.3)));
        assert!(disc(0.9, 0.0, 0.3).overlaps(&rect(0.0, 0.0, 1.0, 0.1, 0.0)));
        // A centre inside the rectangle overlaps whatever the radius.
        assert!(disc(0.1, 0.0, 1e-3).overlaps(&rect(0.0, 0.0, 1.0, 0.1, 0.0)));
    }

    #[test]
    fn rectangles_by_separating_axes() {
        let a = rect(0.0, 0.0, 1.0, 1.0, 0.0);
        assert!(a.overlaps(&rect(1.5, 0.0, 1.0, 1.0, 0.0)));
        assert!(!a.overlaps(&rect(2.0, 0.0, 1.0, 1.0, 0.0)));
        // Off the square's diagonal, only the diamond's own axes separate the two.
        assert!(!a.overlaps(&rect(2.3, 2.3, 1.0, 1.0, 45.0)));
        // The diamond's tip reaches into the square; unrotated, the same square does not.
        assert!(a.overlaps(&rect(2.2, 0.0, 1.0, 1.0, 45.0)));
        assert!(!a.overlaps(&rect(2.2, 0.0, 1.0, 1.0, 0.0)));
    }

    #[test]
    fn non_finite_geometry_is_apart() {
        let a = rect(0.0, 0.0, 1.0, 1.0, 0.0);
        assert!(!a.overlaps(&rect(f64::INFINITY, 0.0, 1.0, 1.0, 0.0)));
        assert!(!a.overlaps(&disc(f64::NAN, 0.0, 1.0)));
    }

    #[test]
    fn robot_footprint_holds_chassis_and_wheels() {
        let r = RobotDef::default();
        let Shape::Rect { c, half, .. } = Shape::robot(&r) else {
            panic!("the robot is a rectangle")
        };
        // Chassis from -0.04 - 0.2275 to -0.04 + 0.2275 along x; wheels reach y = 0.19.
        assert!((c[0] - -0.04).abs() < 1e-12 && c[1] == 0.0, "{c:?}");
        assert!((half[0] - 0.2275).abs() < 1e-12, "{half:?}");
        assert!((half[1] - 0.1905).abs() < 1e-12, "{half:?}");
    }
}
