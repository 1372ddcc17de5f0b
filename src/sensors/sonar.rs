//! The P3-DX's optional rear sonar ring (issue 16): eight beams that see the 120 degrees
//! behind the chassis the URG-04LX cannot.
//!
//! Each beam starts on the chassis' rear outline and is read by three rays (its axis and half
//! the cone to either side) against obstacles and people, at the ring's height; a beam's echo
//! is the nearest of its rays' hits, as a point in the robot's base frame (origin between the
//! wheels, x forward). The echoes are exact: no specular misses, no crosstalk, no noise (a real
//! ring misses smooth walls met at a slant; people's clothes echo well).

use rapier3d::prelude::*;

use crate::scene::{RobotDef, SonarDef};
use crate::sensors::laser::ray_groups;
use crate::world::World;
use crate::world::rays::cast_nearest;

/// The ring: where each beam starts (robot base frame, m) and the unit directions of its
/// three rays in that frame (its axis and half the cone to either side), worked out once
/// from the chassis' outline.
#[derive(Debug, Clone)]
pub struct Sonar {
    beams: Vec<Beam>,
    range_max: f64,
    height: f64,
}

/// A beam: where it starts and its three rays' unit directions (robot base frame).
type Beam = ((f64, f64), [(f64, f64); 3]);

/// The ring's beam directions, degrees from ahead on the left side (mirrored on the right),
/// with each beam's place along the footprint: 90 on the side near the back, 130 at the back
/// corner, 150 and 170 on the back edge.
const REAR_RING: [(f64, Place); 4] = [
    (90.0, Place::Side(0.07)),
    (130.0, Place::Corner),
    (150.0, Place::Back(0.1)),
    (170.0, Place::Back(0.035)),
];

/// Where on the footprint's outline a beam starts.
#[derive(Debug, Clone, Copy)]
enum Place {
    /// On the side, this far ahead of the back edge, m.
    Side(f64),
    /// At the back corner.
    Corner,
    /// On the back edge, this far from the centre line, m.
    Back(f64),
}

impl Sonar {
    /// The ring of `def` on `robot`, or `None` when the scene has no rear ring.
    pub fn new(def: &SonarDef, robot: &RobotDef) -> Option<Sonar> {
        if !def.rear {
            return None;
        }
        let (back, _, half_width) = crate::scene::p3dx::outline(robot);
        let mut beams = Vec::with_capacity(2 * REAR_RING.len());
        for side in [1.0, -1.0] {
            for (deg, place) in REAR_RING {
                let (x, y) = match place {
                    Place::Side(ahead) => (back + ahead, half_width),
                    Place::Corner => (back, half_width),
                    Place::Back(y) => (back, y.min(half_width)),
                };
                let (axis, h) = (side * deg.to_radians(), def.half_cone_deg.to_radians());
                let ray = |a: f64| (a.cos(), a.sin());
                beams.push(((x, side * y), [ray(axis), ray(axis + h), ray(axis - h)]));
            }
        }
        Some(Sonar {
            beams,
            range_max: def.range_max,
            height: def.height,
        })
    }

    /// How many beams the ring has.
    pub fn beams(&self) -> usize {
        self.beams.len()
    }

    /// Reads every beam in `world` now: the echoes (robot base frame, m), one per beam that
    /// found something within range, into `out` (cleared first).
    pub fn read_into(&self, world: &World, out: &mut Vec<(f64, f64)>) {
        out.clear();
        let base = world.robot_pose();
        let qp = world.query_pipeline(QueryFilter::default().groups(ray_groups()));
        let z = self.height as Real;
        let (cy, sy) = (base.yaw.cos(), base.yaw.sin());
        for &((x, y), rays) in &self.beams {
            let (wx, wy) = base.transform_point(x, y);
            let origin = Vector::new(wx as Real, wy as Real, z);
            let mut nearest: Option<(f64, (f64, f64))> = None;
            for (dx, dy) in rays {
                // the ray's direction turned from the robot's frame into the world's
                let dir = Vector::new(
                    (cy * dx - sy * dy) as Real,
                    (sy * dx + cy * dy) as Real,
                    0.0,
                );
                let Some((_, t)) =
                    cast_nearest(&qp, &Ray::new(origin, dir), self.range_max as Real)
                else {
                    continue;
                };
                let t = f64::from(t);
                if nearest.is_none_or(|(best, _)| t < best) {
                    nearest = Some((t, (x + dx * t, y + dy * t)));
                }
            }
            if let Some((_, p)) = nearest {
                out.push(p);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneDef;

    /// A scene with the robot at the origin facing +x, 0.2 m boxes at `boxes`, no person.
    fn scene(boxes: &[(f64, f64)], rear: bool) -> SceneDef {
        let obstacles: Vec<String> = boxes
            .iter()
            .map(|(x, y)| format!("Box(center: ({x}, {y}), size: (0.2, 0.2, 1.0))"))
            .collect();
        let text = format!(
            "(name: \"sonar\", obstacles: [{}], sonar: (rear: {rear}))",
            obstacles.join(", ")
        );
        let mut s = crate::scene::load::load_str(&text, std::path::Path::new("sonar.ron"))
            .expect("the test scene parses");
        s.human = None;
        s
    }

    fn echoes(s: &SceneDef) -> Vec<(f64, f64)> {
        let world = World::build(s).expect("the scene builds");
        let sonar = Sonar::new(&s.sonar, &s.robot).expect("the ring is on");
        let mut out = vec![(9.0, 9.0)];
        sonar.read_into(&world, &mut out);
        out
    }

    #[test]
    fn issue16_the_rear_ring_sees_what_stands_behind_and_beside_and_nothing_ahead() {
        let s = scene(&[], true);
        let sonar = Sonar::new(&s.sonar, &s.robot).expect("on");
        assert_eq!(sonar.beams(), 8);
        // Nothing anywhere: no echo (the robot's own body and the floor are not hit).
        assert_eq!(echoes(&s), Vec::<(f64, f64)>::new());
        // Nothing behind but a box ahead: the laser's business, no echo.
        assert!(echoes(&scene(&[(1.0, 0.0)], true)).is_empty());
        // A box 0.8 m straight behind the axle: the two beams at 170 degrees meet its face
        // (0.7 m behind the axle) within their cones, and the nearest echo lies on that face.
        let e = echoes(&scene(&[(-0.8, 0.0)], true));
        assert!(!e.is_empty() && e.len() <= 4, "{e:?}");
        for p in &e {
            assert!((p.0 + 0.7).abs() < 1e-3, "{e:?}");
            assert!(p.1.abs() <= 0.1 + 1e-3, "{e:?}");
        }
        // A box beside the back on the right: seen on that side only.
        let e = echoes(&scene(&[(-0.2, -0.8)], true));
        assert!(!e.is_empty(), "{e:?}");
        assert!(e.iter().all(|p| (p.1 + 0.7).abs() < 1e-3), "{e:?}");
        // Out of range: nothing.
        let mut far = scene(&[(-0.8, 0.0)], true);
        far.sonar.range_max = 0.3;
        assert!(echoes(&far).is_empty());
        // Off: no ring at all.
        let off = scene(&[], false);
        assert!(Sonar::new(&off.sonar, &off.robot).is_none());
    }
}
