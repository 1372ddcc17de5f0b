//! Ray casts on the world's colliders as the camera's ground truth and the label images make
//! them, with cylinders cast exactly: parry casts rays on cylinders by GJK, iteratively (slow)
//! and, near a cylinder's rim, some millimetres off (a hit 5.9 mm above a post's top was seen;
//! `world::truth`'s tests show it). The laser casts cylinders by [`cast_cylinder`] too.

use rapier3d::prelude::*;

/// A ray made ready for many box tests ([`SlabRay::may_hit`]): the ray and the inverse of its
/// direction.
#[derive(Debug, Clone, Copy)]
pub struct SlabRay {
    inv: Vector,
    /// Every component of the direction is non-zero (else each test goes to parry's).
    plain: bool,
    ray: Ray,
}

impl SlabRay {
    /// `ray` ready for box tests.
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        SlabRay {
            inv: Vector::ONE / d,
            plain: d.x != 0.0 && d.y != 0.0 && d.z != 0.0,
            ray: *ray,
        }
    }

    /// Whether the ray may meet `aabb` within `max`: the slab test with the inverse direction
    /// worked out once, a few vector operations against parry's general cast. It answers as
    /// parry's `cast_local_ray` does but at the boxes' very edges, where rounding may tip
    /// either way, so it serves as a filter in front of an exact cast on boxes a little wider
    /// than their shapes. A direction with a zero component goes to parry's test.
    pub fn may_hit(&self, aabb: &Aabb, max: Real) -> bool {
        if !self.plain {
            return aabb.cast_local_ray(&self.ray, max, true).is_some();
        }
        let t1 = (aabb.mins - self.ray.origin) * self.inv;
        let t2 = (aabb.maxs - self.ray.origin) * self.inv;
        let near = t1.min(t2).max_element().max(0.0);
        let far = t1.max(t2).min_element().min(max);
        near <= far
    }
}

/// The first time a ray (in the cylinder's local frame, where its axis is y) meets the solid
/// cylinder, within `max`: 0 when the ray starts inside, else the nearer of the side and the
/// cap it enters through. Exact, in place of parry's iterative (GJK) cast.
pub fn cast_cylinder(cyl: &Cylinder, ray: &Ray, max: Real) -> Option<Real> {
    let (o, d) = (ray.origin, ray.dir);
    let (h, r) = (cyl.half_height, cyl.radius);
    let c = o.x * o.x + o.z * o.z - r * r;
    if c <= 0.0 && o.y.abs() <= h {
        return Some(0.0);
    }
    let mut best: Option<Real> = None;
    // The side: |(o + t d)_xz| = r, the nearer root, where the point lies between the caps.
    let a = d.x * d.x + d.z * d.z;
    if a > 0.0 && c > 0.0 {
        let b = o.x * d.x + o.z * d.z;
        let disc = b * b - a * c;
        if b < 0.0 && disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            if t <= max && (o.y + t * d.y).abs() <= h {
                best = Some(t);
            }
        }
    }
    // The cap facing the origin, when the origin is beyond it.
    if o.y.abs() > h && d.y != 0.0 && d.y * o.y < 0.0 {
        let t = (h.copysign(o.y) - o.y) / d.y;
        let (px, pz) = (o.x + t * d.x, o.z + t * d.z);
        if t <= max && px * px + pz * pz <= r * r && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best
}

/// The first time `ray` (world frame) meets the solid collider `co` within `max`, as
/// `co.shape().cast_ray(co.position(), ray, max, true)` finds it, but cylinders by
/// [`cast_cylinder`].
pub fn cast_collider(co: &Collider, ray: &Ray, max: Real) -> Option<Real> {
    let pose = co.position();
    match co.shape().as_cylinder() {
        Some(cyl) => {
            let local = Ray::new(
                pose.inverse_transform_point(ray.origin),
                pose.rotation.inverse() * ray.dir,
            );
            cast_cylinder(cyl, &local, max)
        }
        None => co.shape().cast_ray(pose, ray, max, true),
    }
}

/// The nearest collider of `qp` that `ray` meets within `max` (solid), and the distance: the
/// pipeline's own `cast_ray` (its tree walked nearest box first, its filter), each collider
/// tried by [`cast_collider`].
pub fn cast_nearest(
    qp: &QueryPipeline<'_>,
    ray: &Ray,
    max: Real,
) -> Option<(ColliderHandle, Real)> {
    let (leaf, t) = qp.bvh.cast_ray(ray, max, |leaf, best| {
        let (co, handle) = qp.colliders.get_unknown_gen(leaf)?;
        if !qp.filter.test(qp.bodies, handle, co) {
            return None;
        }
        cast_collider(co, ray, best)
    })?;
    // As the pipeline: a hit at the limit is no hit.
    if t >= max {
        return None;
    }
    qp.colliders.get_unknown_gen(leaf).map(|(_, h)| (h, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load_str;
    use crate::world::World;
    use std::path::Path;

    /// The slab test answers as parry's box cast does, on 20,000 random rays (a tenth with a
    /// zero component, which go to parry's) and boxes, but where the ray passes within 1e-4 m
    /// of the box's edge or ends within 1e-4 m of reaching it (rounding may tip either way
    /// there: the truth's boxes are 1 mm wider than their shapes).
    #[test]
    fn the_slab_test_answers_as_parrys_box_cast() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut hits, mut misses, mut edges) = (0, 0, 0);
        for k in 0..20_000 {
            let c = Vector::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(0.0..2.0),
            );
            let h = Vector::new(
                rng.random_range(0.05..1.0),
                rng.random_range(0.05..1.0),
                rng.random_range(0.05..1.0),
            );
            let aabb = Aabb::new(c - h, c + h);
            let o = Vector::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                0.5,
            );
            // Aimed at a point round the box: about half the rays meet it.
            let aim = c + h * Vector::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            );
            let mut d = aim - o;
            if k % 10 == 0 {
                d.z = 0.0;
            }
            let ray = Ray::new(o, d.normalize());
            let max: Real = rng.random_range(0.5..8.0);
            let want = aabb.cast_local_ray(&ray, max, true).is_some();
            let got = SlabRay::new(&ray).may_hit(&aabb, max);
            if got == want {
                hits += usize::from(want);
                misses += usize::from(!want);
                continue;
            }
            // A disagreement: only at the edges, where a box 1e-4 m wider hits and one 1e-4 m
            // narrower misses, or within 1e-4 m of the end.
            let wide = aabb
                .loosened(1e-4)
                .cast_local_ray(&ray, max + 1e-4, true)
                .is_some();
            let narrow = Aabb::new(
                aabb.mins + Vector::splat(1e-4),
                aabb.maxs - Vector::splat(1e-4),
            )
            .cast_local_ray(&ray, max - 1e-4, true)
            .is_some();
            assert!(wide && !narrow, "ray {k}: parry {want}, slab {got}");
            edges += 1;
        }
        assert!(hits > 3000 && misses > 3000, "{hits} hits, {misses} misses");
        assert!(edges * 1000 < 20_000, "{edges} disagreements");
    }

    #[test]
    fn the_exact_casts_find_what_the_pipeline_finds_bar_parrys_cylinder_error() {
        // Posts, boxes and people; rays from the camera's height every way.
        let text = "(name: \"t\", obstacles: [Cylinder(center: (2.0, 0.5), radius: 0.125, height: 1.0), \
             Cylinder(center: (-1.5, -2.0), radius: 0.3, height: 1.8), \
             Box(center: (0.0, 3.0), size: (1.0, 0.4, 1.2), yaw_deg: 20.0)], \
             human: (start: (x: 3.0, y: -1.0)), controller: Script([]), \
             crowd: (count: 12, area: ((-5.0, -5.0), (5.0, 5.0)), seed: 4))";
        let scene = load_str(text, Path::new("t.ron")).expect("scene");
        let w = World::build(&scene).expect("world");
        let qp = w.query_pipeline(QueryFilter::default());
        let (mut same, mut cylinders) = (0, 0);
        for i in 0..20_000 {
            let a = i as Real * 0.000_314_159_27 * 10.0;
            let up = ((i % 97) as Real / 97.0 - 0.5) * 0.8;
            let ray = Ray::new(
                Vector::new(0.2, 0.0, 0.5),
                Vector::new(a.cos(), a.sin(), up).normalize(),
            );
            let exact = cast_nearest(&qp, &ray, 30.0);
            let parry = qp.cast_ray(&ray, 30.0, true);
            let cylinder = |h: Option<(ColliderHandle, Real)>| {
                h.and_then(|(h, _)| w.physics.colliders.get(h))
                    .is_some_and(|c| c.shape().as_cylinder().is_some())
            };
            if cylinder(exact) || cylinder(parry) {
                // Off by parry's GJK error at most, and the same post away from its rim.
                cylinders += 1;
                if let (Some((a, ta)), Some((b, tb))) = (exact, parry)
                    && a == b
                {
                    assert!((ta - tb).abs() < 1e-2, "{ray:?}: {ta} against {tb}");
                }
            } else {
                assert_eq!(exact, parry, "{ray:?}");
                same += usize::from(exact.is_some());
            }
        }
        assert!(same > 5000 && cylinders > 100, "{same} {cylinders}");
    }
}
