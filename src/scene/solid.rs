//! Each obstacle as the solid it stands for, derived once from the scene: the one place where
//! the obstacle kinds are told apart for their geometry. The physics' colliders, the
//! validator's footprints, the meshes, the overview, the trajectory plot and the bench's
//! generated boxes all start from a [`Solid`].
//!
//! A box is its footprint rectangle turned by `yaw_deg`; a cylinder is a disc; a wall is a box
//! along its centre line, half a thickness longer at each end, so that walls meeting at a
//! corner close it. Every solid stands on the floor: from z = 0 up to its height.

use super::{ObstacleDef, Rgb};

/// A solid's footprint on the floor, in its own frame (centred, turned by the solid's yaw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// A rectangle: half extents along the solid's own x and y, m.
    Rect {
        /// Half extents, m.
        half: [f64; 2],
    },
    /// A disc, m.
    Disc {
        /// Radius, m.
        radius: f64,
    },
}

/// An upright solid standing on the floor: a prism over its footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    /// Centre of the footprint on the floor, m (x, y).
    pub center: [f64; 2],
    /// Rotation about z, rad, counter-clockwise (0 for a disc).
    pub yaw: f64,
    /// The footprint.
    pub footprint: Footprint,
    /// Height, m (the solid spans z = 0 to z = height).
    pub height: f64,
    /// Colour.
    pub color: Rgb,
}

impl Solid {
    /// The solid of an obstacle.
    pub fn of(o: &ObstacleDef) -> Solid {
        match o {
            ObstacleDef::Box(b) => Solid {
                center: b.center,
                yaw: b.yaw_deg.to_radians(),
                footprint: Footprint::Rect {
                    half: [b.size[0] / 2.0, b.size[1] / 2.0],
                },
                height: b.size[2],
                color: b.color,
            },
            ObstacleDef::Cylinder(c) => Solid {
                center: c.center,
                yaw: 0.0,
                footprint: Footprint::Disc { radius: c.radius },
                height: c.height,
                color: c.color,
            },
            ObstacleDef::Wall(w) => {
                let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
                Solid {
                    center: [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0],
                    yaw: dy.atan2(dx),
                    // Half a thickness past each end: walls meeting at a corner close it.
                    footprint: Footprint::Rect {
                        half: [(dx.hypot(dy) + w.thickness) / 2.0, w.thickness / 2.0],
                    },
                    height: w.height,
                    color: w.color,
                }
            }
        }
    }

    /// Half the height, m: the z of the solid's centre.
    pub fn half_height(&self) -> f64 {
        self.height / 2.0
    }

    /// The footprint's outline on the floor, world frame, m: a rectangle's four corners
    /// counter-clockwise from its own (-x, -y) corner; `None` for a disc.
    pub fn corners(&self) -> Option<[[f64; 2]; 4]> {
        let Footprint::Rect { half: [hx, hy] } = self.footprint else {
            return None;
        };
        let (s, c) = self.yaw.sin_cos();
        let [x, y] = self.center;
        Some(
            [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                .map(|(u, v)| [x + c * u - s * v, y + s * u + c * v]),
        )
    }
}

impl ObstacleDef {
    /// The solid this obstacle stands for ([`Solid::of`]).
    pub fn solid(&self) -> Solid {
        Solid::of(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{BoxDef, CylinderDef, OBSTACLE_GREEN, WallDef};

    #[test]
    fn wall_is_a_box_half_a_thickness_longer_at_each_end() {
        let w = ObstacleDef::Wall(WallDef {
            from: [0.0, 0.0],
            to: [0.0, 4.0],
            height: 2.0,
            thickness: 0.2,
            color: OBSTACLE_GREEN,
        })
        .solid();
        assert_eq!(w.center, [0.0, 2.0]);
        assert_eq!(w.footprint, Footprint::Rect { half: [2.1, 0.1] });
        assert!((w.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!((w.height, w.half_height()), (2.0, 1.0));
        // Its corners reach 0.1 m past both ends, 0.1 m either side of the line.
        let c = w.corners().expect("a wall is a rectangle");
        let (ys, xs): (Vec<f64>, Vec<f64>) = c.iter().map(|p| (p[1], p[0])).unzip();
        let max = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
        let min = |v: &[f64]| v.iter().copied().fold(f64::MAX, f64::min);
        assert!((min(&ys) + 0.1).abs() < 1e-12 && (max(&ys) - 4.1).abs() < 1e-12);
        assert!((min(&xs) + 0.1).abs() < 1e-12 && (max(&xs) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn box_and_cylinder() {
        let b = ObstacleDef::Box(BoxDef {
            center: [3.0, 1.0],
            size: [0.6, 0.4, 1.0],
            yaw_deg: 90.0,
            color: OBSTACLE_GREEN,
        })
        .solid();
        assert_eq!(b.footprint, Footprint::Rect { half: [0.3, 0.2] });
        assert_eq!(b.height, 1.0);
        // Turned a quarter: the long side lies along y.
        let c = b.corners().expect("rectangle");
        assert!(
            (c[0][0] - 3.2).abs() < 1e-12 && (c[0][1] - 0.7).abs() < 1e-12,
            "{c:?}"
        );
        let cyl = ObstacleDef::Cylinder(CylinderDef {
            center: [5.0, -1.0],
            radius: 0.3,
            height: 1.5,
            color: OBSTACLE_GREEN,
        })
        .solid();
        assert_eq!(cyl.footprint, Footprint::Disc { radius: 0.3 });
        assert_eq!((cyl.center, cyl.yaw, cyl.height), ([5.0, -1.0], 0.0, 1.5));
        assert_eq!(cyl.corners(), None);
    }
}
