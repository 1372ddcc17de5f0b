//! The walkers' shape casts worked out on the floor plan where that is exact.
//!
//! A person is an upright capsule that walks level: its sweep against another upright capsule
//! or an upright box (an obstacle yawed about z only) whose height its axis overlaps is a disc
//! moving in a plane against a disc or a rectangle. The nearest points of two such bodies can
//! always be taken at one height, so the planar answer is the three-dimensional one: a circle
//! or a rounded rectangle met by a ray, solved in closed form. parry's general cast (GJK, and
//! its contact query where the time of impact is under 1e-4) answers the same pairs to its own
//! tolerance in f32 at some thousands of instructions a pair; a crowd pressed against boxes
//! spent about a tenth of its run there. Every other pair, and every other query, goes to
//! rapier's dispatcher as before.

use rapier3d::parry::query::{
    ClosestPoints, Contact, NonlinearRigidMotion, QueryDispatcher, ShapeCastHit, ShapeCastOptions,
    ShapeCastStatus, ShapeDistance, ShapeIntersection, Unsupported,
};
use rapier3d::prelude::*;

/// Rapier's own queries, with the walkers' casts against upright capsules and boxes answered
/// on the floor plan: a pair whose footprints cannot meet in the cast (their distance on the
/// plan, a lower bound of the true one, over the move and the cast's target distance with a
/// millimetre to spare) is answered "no hit" at once, and a pair that may meet by the planar
/// sweep ([`planar_cast`]); every other pair and query goes to rapier's dispatcher. A crowd's
/// sweeps spent most of their time in such pairs, which the bounding-box tree passes on (a box
/// round a circle reaches past it at the corners).
pub(crate) struct UprightCasts<'a>(pub &'a dyn QueryDispatcher);

/// The gap a walker's moving body keeps to what it meets (its casts' target distance), m.
pub(crate) const SKIN: Real = 0.01;

/// The margin of the cull in [`UprightCasts`], m: far above the casts' own tolerances.
const CULL_MARGIN: Real = 1e-3;

/// Under this time of impact parry takes the hit's normal from the contact at the start and
/// answers "no hit" to a cast that leaves it (the cast's own normal is unreliable there); the
/// planar sweep keeps the rule, so both answer a grazing start alike.
const SMALL_TOI: f64 = 1e-4;

/// What a walker's capsule meets on the plan: the other body's core, which the walker's disc
/// (its radius, and the other's where that is a capsule, and the target distance) must not
/// come within.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Core {
    /// An upright capsule's axis: a point.
    Point,
    /// An upright box: the rectangle of these half sides, centred on the origin.
    Rect { hx: f64, hy: f64 },
}

impl Core {
    /// The point of the core nearest `c`.
    fn nearest(self, c: (f64, f64)) -> (f64, f64) {
        match self {
            Core::Point => (0.0, 0.0),
            Core::Rect { hx, hy } => (c.0.clamp(-hx, hx), c.1.clamp(-hy, hy)),
        }
    }
}

/// The first time in `[0, max_toi]` at which a disc of radius `reach`, centred on `c` and
/// moving by `v` a unit of time, touches `core`, with the unit normal of the core's rounded
/// outline there (pointing out, toward the disc). `c` lies outside the rounded outline.
fn sweep(
    core: Core,
    c: (f64, f64),
    v: (f64, f64),
    reach: f64,
    max_toi: f64,
) -> Option<(f64, (f64, f64))> {
    let mut best: Option<(f64, (f64, f64))> = None;
    let mut take = |t: f64, n: (f64, f64)| {
        if (0.0..=max_toi).contains(&t) && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    // A circle of radius `reach` round `o`: the entering root.
    let circle = |o: (f64, f64)| -> Option<(f64, (f64, f64))> {
        let (dx, dy) = (c.0 - o.0, c.1 - o.1);
        let a = v.0 * v.0 + v.1 * v.1;
        let b = dx * v.0 + dy * v.1;
        if a == 0.0 || b >= 0.0 {
            return None;
        }
        let disc = b * b - a * (dx * dx + dy * dy - reach * reach);
        if disc < 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / a;
        let t = t.max(0.0);
        let (px, py) = (dx + v.0 * t, dy + v.1 * t);
        let len = px.hypot(py);
        (len > 0.0).then(|| (t, (px / len, py / len)))
    };
    match core {
        Core::Point => {
            if let Some((t, n)) = circle((0.0, 0.0)) {
                take(t, n);
            }
        }
        Core::Rect { hx, hy } => {
            // The four sides pushed out by the reach, met from outside ...
            for (axis, sign) in [(0usize, 1.0f64), (0, -1.0), (1, 1.0), (1, -1.0)] {
                let (along, across, half_along, half_across) = if axis == 0 {
                    (v.0, v.1, hx, hy)
                } else {
                    (v.1, v.0, hy, hx)
                };
                let (c_along, c_across) = if axis == 0 { (c.0, c.1) } else { (c.1, c.0) };
                if along * sign >= 0.0 {
                    continue;
                }
                let t = (sign * (half_along + reach) - c_along) / along;
                let at = c_across + across * t;
                if at.abs() <= half_across {
                    let n = if axis == 0 { (sign, 0.0) } else { (0.0, sign) };
                    take(t, n);
                }
            }
            // ... and the four corners' circles.
            for o in [(hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)] {
                if let Some((t, n)) = circle(o) {
                    take(t, n);
                }
            }
        }
    }
    best
}

/// A walker's cast answered on the plan: `Some(answer)` where the pair is one the plan
/// answers exactly (the walker `g2` an upright capsule moving level, `g1` an upright capsule
/// or box whose height the walker's axis overlaps, the walker's axis outside `g1`'s core, the
/// options [`crate::world::human`]'s slide casts with), else `None` (the full cast then).
/// Times, normals and witnesses are parry's: `normal1` and `witness1` in `g1`'s frame,
/// `normal2` and `witness2` in `g2`'s.
pub(crate) fn planar_cast(
    pos12: &Pose,
    vel12: Vector,
    g1: &dyn Shape,
    g2: &dyn Shape,
    options: ShapeCastOptions,
) -> Option<Option<ShapeCastHit>> {
    if options.stop_at_penetration || !options.compute_impact_geometry_on_penetration {
        return None;
    }
    let c2 = g2.as_capsule()?;
    let a = pos12.transform_point(c2.segment.a);
    let b = pos12.transform_point(c2.segment.b);
    if a.x != b.x || a.y != b.y || vel12.z != 0.0 {
        return None;
    }
    let (lo2, hi2) = (a.z.min(b.z), a.z.max(b.z));
    let (core, r1, lo1, hi1) = if let Some(c1) = g1.as_capsule() {
        let (p, q) = (c1.segment.a, c1.segment.b);
        if p.x != q.x || p.y != q.y || p.x != 0.0 || p.y != 0.0 {
            return None;
        }
        (Core::Point, c1.radius as f64, p.z.min(q.z), p.z.max(q.z))
    } else if let Some(cube) = g1.as_cuboid() {
        let h = cube.half_extents;
        let core = Core::Rect {
            hx: h.x as f64,
            hy: h.y as f64,
        };
        (core, 0.0, -h.z, h.z)
    } else {
        return None;
    };
    // The heights must overlap for the nearest points to lie at one height.
    let (lo, hi) = (lo1.max(lo2), hi1.min(hi2));
    if lo > hi {
        return None;
    }
    let target = options.target_distance as f64;
    let reach = r1 + c2.radius as f64 + target;
    let c = (a.x as f64, a.y as f64);
    let v = (vel12.x as f64, vel12.y as f64);
    let near = core.nearest(c);
    let (ox, oy) = (c.0 - near.0, c.1 - near.1);
    let start_gap = ox.hypot(oy);
    let plannable = start_gap > 0.0 && reach.is_finite() && v.0.is_finite() && v.1.is_finite();
    if !plannable {
        // On (or inside) the core, or numbers the plan cannot take: the full cast decides.
        return None;
    }
    let n_start = (ox / start_gap, oy / start_gap);
    let hit = if start_gap <= reach {
        Some((0.0, n_start))
    } else {
        sweep(core, c, v, reach, options.max_time_of_impact as f64)
    };
    let Some((toi, mut n)) = hit else {
        return Some(None);
    };
    if toi < SMALL_TOI {
        // parry's rule: the normal of the contact at the start, and no hit when leaving it.
        n = n_start;
        if n.0 * v.0 + n.1 * v.1 >= 0.0 {
            return Some(None);
        }
    }
    let z = 0.5 * (lo + hi);
    let normal1 = Vector::new(n.0 as Real, n.1 as Real, 0.0);
    // The walker's axis at the impact, and the points of both bodies facing each other.
    let (cx, cy) = (c.0 + v.0 * toi, c.1 + v.1 * toi);
    let on1 = core.nearest((cx, cy));
    let witness1 = Vector::new((on1.0 + n.0 * r1) as Real, (on1.1 + n.1 * r1) as Real, z);
    let r2 = c2.radius as f64;
    let on2 = Vector::new((cx - n.0 * r2) as Real, (cy - n.1 * r2) as Real, z);
    let moved = Pose::from_translation(vel12 * toi as Real) * *pos12;
    let status = if start_gap - r1 - r2 < target {
        ShapeCastStatus::PenetratingOrWithinTargetDist
    } else {
        ShapeCastStatus::Converged
    };
    Some(Some(ShapeCastHit {
        time_of_impact: toi as Real,
        normal1,
        normal2: pos12.rotation.inverse() * -normal1,
        witness1,
        witness2: moved.inverse_transform_point(on2),
        status,
        subshape1: 0,
        subshape2: 0,
    }))
}

impl UprightCasts<'_> {
    /// True when a cast of `g2` (at `pos12` in `g1`'s frame, moving by `vel12` for up to
    /// `max_toi`) can be seen on the floor plan to come nowhere near `target` of `g1`.
    fn misses(
        &self,
        pos12: &Pose,
        vel12: Vector,
        g1: &dyn Shape,
        g2: &dyn Shape,
        target: Real,
        max_toi: Real,
    ) -> bool {
        let Some(c2) = g2.as_capsule() else {
            return false;
        };
        let a = pos12.transform_point(c2.segment.a);
        let b = pos12.transform_point(c2.segment.b);
        // Upright in g1's frame: its axis is one point on the plan.
        if a.x != b.x || a.y != b.y {
            return false;
        }
        let plan_gap = if let Some(c1) = g1.as_capsule() {
            let (p, q) = (c1.segment.a, c1.segment.b);
            if p.x != q.x || p.y != q.y {
                return false;
            }
            (a.x - p.x).hypot(a.y - p.y) - c1.radius
        } else if let Some(cube) = g1.as_cuboid() {
            let h = cube.half_extents;
            let dx = (a.x.abs() - h.x).max(0.0);
            let dy = (a.y.abs() - h.y).max(0.0);
            dx.hypot(dy)
        } else {
            return false;
        };
        let reach = vel12.length() * max_toi;
        let gap = plan_gap - c2.radius;
        gap.is_finite() && reach.is_finite() && gap > reach + target + CULL_MARGIN
    }
}

impl QueryDispatcher for UprightCasts<'_> {
    fn intersection_test(
        &self,
        pos12: &Pose,
        g1: &dyn Shape,
        g2: &dyn Shape,
    ) -> Result<ShapeIntersection, Unsupported> {
        self.0.intersection_test(pos12, g1, g2)
    }

    fn distance(
        &self,
        pos12: &Pose,
        g1: &dyn Shape,
        g2: &dyn Shape,
    ) -> Result<ShapeDistance, Unsupported> {
        self.0.distance(pos12, g1, g2)
    }

    fn contact(
        &self,
        pos12: &Pose,
        g1: &dyn Shape,
        g2: &dyn Shape,
        prediction: Real,
    ) -> Result<Option<Contact>, Unsupported> {
        self.0.contact(pos12, g1, g2, prediction)
    }

    fn closest_points(
        &self,
        pos12: &Pose,
        g1: &dyn Shape,
        g2: &dyn Shape,
        max_dist: Real,
    ) -> Result<ClosestPoints, Unsupported> {
        self.0.closest_points(pos12, g1, g2, max_dist)
    }

    fn cast_shapes(
        &self,
        pos12: &Pose,
        local_vel12: Vector,
        g1: &dyn Shape,
        g2: &dyn Shape,
        options: ShapeCastOptions,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        // The cull first, though the plan would answer its pairs too: in f32, with no set-up,
        // it is the cheaper of the two on the far pairs that are most of them (the plan first,
        // with a far-pair exit of its own, cost 56 million more instructions in a 60 s run of
        // 200 people).
        if self.misses(
            pos12,
            local_vel12,
            g1,
            g2,
            options.target_distance,
            options.max_time_of_impact,
        ) {
            return Ok(None);
        }
        if let Some(answer) = planar_cast(pos12, local_vel12, g1, g2, options) {
            return Ok(answer);
        }
        self.0.cast_shapes(pos12, local_vel12, g1, g2, options)
    }

    fn cast_shapes_nonlinear(
        &self,
        motion1: &NonlinearRigidMotion,
        g1: &dyn Shape,
        motion2: &NonlinearRigidMotion,
        g2: &dyn Shape,
        start_time: Real,
        end_time: Real,
        stop_at_penetration: bool,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        self.0.cast_shapes_nonlinear(
            motion1,
            g1,
            motion2,
            g2,
            start_time,
            end_time,
            stop_at_penetration,
        )
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rapier3d::parry::query::{DefaultQueryDispatcher, QueryDispatcher, ShapeCastOptions};
    use rapier3d::parry::shape::Capsule;
    use rapier3d::prelude::*;

    use super::{SKIN, UprightCasts, planar_cast};

    /// A random pair as a crowd's sweeps meet them: the walker's capsule (0.25 m, 1.7 m tall)
    /// beside an upright capsule or a yawed box, on the floor, mostly within reach of a short
    /// move, moving level.
    struct Trial {
        other: SharedShape,
        pose1: Pose,
        pos12: Pose,
        vel12: Vector,
        options: ShapeCastOptions,
    }

    fn trial(rng: &mut ChaCha8Rng, k: usize) -> Trial {
        let other: SharedShape = if k.is_multiple_of(2) {
            SharedShape::capsule_z(rng.random_range(0.3..0.8), rng.random_range(0.15..0.35))
        } else {
            SharedShape::cuboid(
                rng.random_range(0.05..1.0),
                rng.random_range(0.05..1.0),
                rng.random_range(0.3..1.0),
            )
        };
        let yaw: Real = rng.random_range(-3.2..3.2);
        let pose1 = Pose::from_parts(
            Vector::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                0.8,
            ),
            Rotation::from_rotation_z(yaw),
        );
        // Half the walkers start near the other's surface (within a few centimetres of the
        // target distance, either side), the rest anywhere within 2 m.
        let offset = if k % 4 < 2 {
            let dir: Real = rng.random_range(-3.2..3.2);
            let out = Vector::new(dir.cos(), dir.sin(), 0.0);
            // Out from the other's centre to where the gap is the one drawn (bisection: the
            // gap grows along any ray out of a convex body).
            let want: Real = SKIN + rng.random_range(-0.005..0.02);
            let (mut lo, mut hi): (Real, Real) = (0.0, 3.0);
            for _ in 0..40 {
                let d = 0.5 * (lo + hi);
                let axis = pose1.inverse_transform_point(pose1.translation + out * d);
                if axis_gap(other.as_ref(), axis, 0.25) < want {
                    lo = d;
                } else {
                    hi = d;
                }
            }
            out * hi
        } else {
            // Anywhere but inside the other (no walker starts there).
            loop {
                let off = Vector::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    0.0,
                );
                let axis = pose1.inverse_transform_point(pose1.translation + off);
                if !other.project_local_point(axis, true).is_inside {
                    break off;
                }
            }
        };
        let pose2 = Pose::from_translation(pose1.translation + offset + Vector::Z * 0.07);
        let heading: Real = rng.random_range(-3.2..3.2);
        let dir = Vector::new(heading.cos(), heading.sin(), 0.0);
        Trial {
            other,
            pose1,
            pos12: pose1.inv_mul(&pose2),
            vel12: pose1.rotation.inverse() * dir,
            options: ShapeCastOptions {
                target_distance: SKIN,
                stop_at_penetration: false,
                max_time_of_impact: rng.random_range(0.0..0.4),
                compute_impact_geometry_on_penetration: true,
            },
        }
    }

    /// The exact gap between the walker, moved by `t` of the trial's velocity, and the other.
    /// The gap between a body and a walker of radius `r` whose axis passes upright through
    /// `axis` (the other's frame), at the walker's waist: the exact distance on the plan.
    fn axis_gap(other: &dyn Shape, axis: Vector, r: Real) -> Real {
        let on = other.project_local_point(axis, true);
        if on.is_inside {
            -r
        } else {
            (axis - on.point).length() - r
        }
    }

    /// Worked out in three dimensions, independently of the plan: the least distance from 81
    /// points along the walker's axis to the other (parry's point projections, exact for
    /// capsules and boxes) less the walker's radius.
    fn gap_at(t: &Trial, walker: &Capsule, toi: Real) -> Real {
        let moved = Pose::from_translation(t.vel12 * toi) * t.pos12;
        let (a, b) = (
            moved.transform_point(walker.segment.a),
            moved.transform_point(walker.segment.b),
        );
        (0..=80)
            .map(|i| {
                let p = a + (b - a) * (i as Real / 80.0);
                let on = t.other.project_local_point(p, true);
                if on.is_inside {
                    -1.0
                } else {
                    (p - on.point).length()
                }
            })
            .fold(Real::MAX, Real::min)
            - walker.radius
    }

    /// Every answer of the planar sweep is where the walker first comes within the target
    /// distance of the other (parry's own distance query, at the time of impact and at 50
    /// times before it), or "no hit" when it never does in the move (the same 50 samples over
    /// the whole move) or leaves a start within it; its normal is the other's outward one at
    /// the impact. Checked on 4000 random pairs, upright capsules and yawed boxes alike.
    #[test]
    fn the_planar_sweep_meets_what_the_distance_query_says_it_meets() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let walker = Capsule::new_z(0.6, 0.25);
        let (mut answered, mut hits, mut starts_within) = (0, 0, 0);
        let trials = 4000;
        // f32 rounding of positions some metres from the origin.
        let tol: Real = 1e-5;
        for k in 0..trials {
            let t = trial(&mut rng, k);
            let Some(answer) = planar_cast(&t.pos12, t.vel12, t.other.as_ref(), &walker, t.options)
            else {
                continue;
            };
            answered += 1;
            let target = t.options.target_distance;
            let max_toi = t.options.max_time_of_impact;
            let start = gap_at(&t, &walker, 0.0);
            match answer {
                Some(hit) => {
                    hits += 1;
                    let toi = hit.time_of_impact;
                    assert!((0.0..=max_toi).contains(&toi), "trial {k}: toi {toi}");
                    if toi == 0.0 {
                        starts_within += 1;
                        assert!(start <= target + tol, "trial {k}: starts {start} away");
                    } else {
                        let at = gap_at(&t, &walker, toi);
                        assert!((at - target).abs() <= tol, "trial {k}: gap {at} at {hit:?}");
                        for i in 0..50 {
                            let before = toi * i as Real / 50.0;
                            let g = gap_at(&t, &walker, before);
                            assert!(g >= target - tol, "trial {k}: gap {g} at {before} < {toi}");
                        }
                    }
                    // Moving into the other, along the normal out of it.
                    assert!(hit.normal1.dot(t.vel12) < 0.0, "trial {k}");
                    assert!((hit.normal1.length() - 1.0).abs() < 1e-5, "trial {k}");
                    assert_eq!(hit.normal1.z, 0.0, "trial {k}");
                    // The normal points from the other's nearest point toward the walker's.
                    let moved = Pose::from_translation(t.vel12 * toi) * t.pos12;
                    let axis = moved.transform_point(Vector::ZERO);
                    let on = t.other.project_local_point(axis, true);
                    let out = (axis - on.point) * Vector::new(1.0, 1.0, 0.0);
                    if out.length() > 1e-3 {
                        let cos = out.normalize().dot(hit.normal1);
                        assert!(cos > 0.999, "trial {k}: normal off by acos {cos}");
                    }
                }
                None => {
                    if start <= target + tol {
                        // A start within the target distance answered "no hit": only when
                        // the move leaves it.
                        assert!(gap_at(&t, &walker, 1e-3) >= start - 1e-5, "trial {k}");
                        continue;
                    }
                    for i in 0..=50 {
                        let at = max_toi * i as Real / 50.0;
                        let g = gap_at(&t, &walker, at);
                        assert!(
                            g >= target - tol,
                            "trial {k}: gap {g} at {at}, no hit answered"
                        );
                    }
                }
            }
        }
        // Every pair drawn is one the plan answers, a fair share of them hits, and a fair
        // share of those start touching (what a walker pressed against a box meets).
        assert_eq!(
            answered, trials,
            "only {answered} of {trials} answered on the plan"
        );
        assert!(hits * 5 > trials, "only {hits} of {trials} hit");
        assert!(
            starts_within * 10 > hits,
            "only {starts_within} of {hits} start within"
        );
    }

    /// Hand cases of the plan's sweep: head-on at a point, past it, into a box's face, round
    /// its corner, and moving away.
    #[test]
    fn the_plan_sweep_meets_circles_and_rounded_rectangles_where_geometry_says() {
        use super::{Core, sweep};
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // A disc 1 m out on x, moving straight in: it touches at reach 0.5, after 0.5.
        let (t, n) = sweep(Core::Point, (1.0, 0.0), (-1.0, 0.0), 0.5, 2.0).expect("hit");
        assert!(
            close(t, 0.5) && close(n.0, 1.0) && close(n.1, 0.0),
            "{t} {n:?}"
        );
        // Passing 0.6 m to the side of the point, with reach 0.5: no hit; too short a move: none.
        assert!(sweep(Core::Point, (1.0, 0.6), (-1.0, 0.0), 0.5, 2.0).is_none());
        assert!(sweep(Core::Point, (1.0, 0.0), (-1.0, 0.0), 0.5, 0.4).is_none());
        // Moving away: none.
        assert!(sweep(Core::Point, (1.0, 0.0), (1.0, 0.0), 0.5, 2.0).is_none());
        let rect = Core::Rect { hx: 1.0, hy: 0.5 };
        // Into the +x face from 2 m: the face pushed out by 0.25 is met after 0.75.
        let (t, n) = sweep(rect, (2.0, 0.2), (-1.0, 0.0), 0.25, 5.0).expect("face");
        assert!(close(t, 0.75) && n == (1.0, 0.0), "{t} {n:?}");
        // Down onto the top face: after 1.5 - 0.5 - 0.25.
        let (t, n) = sweep(rect, (-0.3, 1.5), (0.0, -1.0), 0.25, 5.0).expect("top");
        assert!(close(t, 0.75) && n == (0.0, 1.0), "{t} {n:?}");
        // Along the diagonal at the corner (1, 0.5): met where its circle is, normal along it.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let (t, n) = sweep(rect, (2.0, 1.5), (-s, -s), 0.25, 5.0).expect("corner");
        assert!(
            close(t, 2f64.sqrt() - 0.25) && close(n.0, s) && close(n.1, s),
            "{t} {n:?}"
        );
        // Across the corner's square but 0.297 m from the corner at the closest: no hit,
        // though the rectangle grown by 0.25 as a box is crossed.
        assert!(sweep(rect, (0.7, 1.22), (s, -s), 0.25, 5.0).is_none());
        // The same line 0.06 m nearer the corner meets its circle.
        let (_, n) =
            sweep(rect, (0.7 - 0.06 * s, 1.22 - 0.06 * s), (s, -s), 0.25, 5.0).expect("rim");
        assert!(n.0 > 0.0 && n.1 > 0.0, "{n:?}");
    }

    /// The cull's "no hit" is the full cast's, and the planar sweep's answers are the full
    /// cast's to its tolerance: the same hit or miss but for grazing moves (where the closest
    /// approach is within a millimetre of the target distance), times of impact within 5 mm
    /// (parry's, along a grazing move, stop up to about 1.4 mm early: the gap where they stop
    /// is checked to 0.5 mm), normals within 2.6 degrees.
    #[test]
    fn the_upright_casts_answer_as_the_full_cast_does() {
        let full = DefaultQueryDispatcher;
        let casts = UprightCasts(&full);
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        let walker = Capsule::new_z(0.6, 0.25);
        let (mut culled, mut both_hit, mut grazing) = (0, 0, 0);
        let trials = 4000;
        for k in 0..trials {
            let t = trial(&mut rng, k);
            let g1 = t.other.as_ref();
            let o = t.options;
            let target = o.target_distance;
            let want = full.cast_shapes(&t.pos12, t.vel12, g1, &walker, o);
            let got = casts.cast_shapes(&t.pos12, t.vel12, g1, &walker, o);
            let (Ok(want), Ok(got)) = (want, got) else {
                panic!("a cast was unsupported (trial {k})");
            };
            if casts.misses(&t.pos12, t.vel12, g1, &walker, target, o.max_time_of_impact) {
                culled += 1;
                assert!(
                    want.is_none() && got.is_none(),
                    "trial {k}: culled, {want:?}"
                );
                continue;
            }
            match (want, got) {
                (Some(w), Some(g)) => {
                    both_hit += 1;
                    let dt = (w.time_of_impact - g.time_of_impact).abs();
                    // parry's own cast is good to some tenths of a millimetre in the gap it
                    // stops at (about a millimetre along a grazing move); the plan's to f32.
                    let at = gap_at(&t, &walker, w.time_of_impact);
                    if w.time_of_impact > 0.0 {
                        assert!(
                            (at - target).abs() < 5e-4,
                            "trial {k}: parry stops {at} away"
                        );
                    }
                    let (tw, tg) = (w.time_of_impact, g.time_of_impact);
                    assert!(dt <= 5e-3, "trial {k}: toi {tg} against {tw}");
                    let n1 = t.pose1.rotation * w.normal1;
                    let n2 = t.pose1.rotation * g.normal1;
                    assert!(n1.dot(n2) > 0.999, "trial {k}: normals {n1:?} {n2:?}");
                }
                (None, None) => {}
                (w, g) => {
                    // A grazing move: its closest approach over the move is at the target
                    // distance, give or take a millimetre.
                    let closest = (0..=200)
                        .map(|i| gap_at(&t, &walker, o.max_time_of_impact * i as Real / 200.0))
                        .fold(Real::MAX, Real::min);
                    assert!(
                        (closest - target).abs() < 1e-3,
                        "trial {k}: full {w:?}, planar {g:?}, closest {closest}"
                    );
                    grazing += 1;
                }
            }
        }
        assert!(culled * 5 > trials, "only {culled} of {trials} culled");
        assert!(
            both_hit * 5 > trials,
            "only {both_hit} of {trials} hit both ways"
        );
        assert!(grazing * 100 < trials, "{grazing} of {trials} disagree");
        // A walker not upright in the other's frame is neither culled nor answered on the plan.
        let tilted = Pose::from_parts(Vector::new(3.0, 0.0, 0.0), Rotation::from_rotation_x(0.1));
        let far = SharedShape::capsule_z(0.5, 0.2);
        assert!(!casts.misses(&tilted, Vector::X, far.as_ref(), &walker, SKIN, 0.1));
        let options = ShapeCastOptions {
            target_distance: SKIN,
            stop_at_penetration: false,
            max_time_of_impact: 0.1,
            compute_impact_geometry_on_penetration: true,
        };
        assert!(planar_cast(&tilted, Vector::X, far.as_ref(), &walker, options).is_none());
        // Nor is one whose height the other's misses (a low box beside a raised walker).
        let low = SharedShape::cuboid(0.5, 0.5, 0.1);
        let above = Pose::from_translation(Vector::new(0.0, 0.0, 2.0));
        assert!(planar_cast(&above, Vector::X, low.as_ref(), &walker, options).is_none());
    }
}
