//! Ground truth for the camera: where the person's shirt is in a camera's image, from geometry
//! and ray casts, never from the image. It labels frames, scores the detector and feeds the
//! `oracle` vision source.

use rapier3d::prelude::*;
use serde::Serialize;

use super::rays::{SlabRay, cast_collider, cast_nearest};
use super::{BodyParts, GROUP_HUMAN, GROUP_OBSTACLE, Human, World};
use crate::types::Intrinsics;

/// Samples around the shirt's circumference.
const AROUND: usize = 48;
/// Samples up the shirt's height.
const UP: usize = 12;

/// What a camera should see of the shirt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShirtTruth {
    /// Some part of the shirt is in the image and not hidden behind an obstacle.
    pub visible: bool,
    /// Fraction of the shirt's camera-facing area that is visible (0..1).
    pub visible_fraction: f64,
    /// Centroid of the visible shirt's projection, px (continuous, as the detector reports).
    pub cx: f64,
    /// Centroid row, px.
    pub cy: f64,
    /// Bounding box of the visible projection (x0, y0, x1, y1), px.
    pub bbox: [f64; 4],
    /// Projected area of the visible shirt, px² (about the blob's pixel count).
    pub area: f64,
    /// Bearing of the centroid column, rad, left positive.
    pub bearing: f64,
    /// Camera-to-surface distance over the visible shirt, m: the median weighted by projected
    /// area, i.e. the quantity the detector estimates by its median over the blob's pixels
    /// (an RGB-D camera's range to the target).
    pub range: f64,
    /// Distance from the camera to the shirt's surface along the centroid's ray, m (the
    /// nearest part of the shirt in that direction: a little under `range` on a round body).
    pub surface_range: f64,
    /// That surface point in the robot's base frame, m (x forward, y left).
    pub x: f64,
    /// y of that point, m.
    pub y: f64,
}

impl ShirtTruth {
    fn hidden() -> Self {
        Self {
            visible: false,
            visible_fraction: 0.0,
            cx: f64::NAN,
            cy: f64::NAN,
            bbox: [f64::NAN; 4],
            area: 0.0,
            bearing: f64::NAN,
            range: f64::NAN,
            surface_range: f64::NAN,
            x: f64::NAN,
            y: f64::NAN,
        }
    }
}

/// The target's shirt as the camera at `cam` (world pose, looking along its +x) with
/// intrinsics `k` sees it. `None` when the scene has no person to follow.
pub fn shirt_truth(world: &World, cam: &Pose, k: &Intrinsics) -> Option<ShirtTruth> {
    Some(shirt_truth_of(world, world.human()?, cam, k))
}

/// Slack round the region of [`shirt_truth_of`]'s rays, m: rounding never leaves out a shape
/// that one of them meets.
const REGION_SLACK: Real = 0.01;

/// How much wider than its shape's box [`shirt_truth_of`] takes an occluder's box when it tries
/// a ray on the box before the shape, m: the casts ([`cast_collider`]) land within rounding of
/// the shape, and the box must never overrule them.
const BOX_SLACK: Real = 1e-3;

/// What blocks the camera's view: obstacles and people (the one looked at excluded).
fn occluders(world: &World, except: Option<ColliderHandle>) -> QueryPipeline<'_> {
    let filter = QueryFilter::default().groups(InteractionGroups::new(
        Group::ALL,
        GROUP_OBSTACLE | GROUP_HUMAN,
        InteractionTestMode::And,
    ));
    world.query_pipeline(match except {
        Some(c) => filter.exclude_collider(c),
        None => filter,
    })
}

/// As [`shirt_truth`], for any person: obstacles and the other people hide it.
pub fn shirt_truth_of(world: &World, human: &Human, cam: &Pose, k: &Intrinsics) -> ShirtTruth {
    let parts = BodyParts::of(&human.def);
    let (hx, hy) = human.position();
    let r = parts.shirt_radius;
    let (z0, z1) = parts.shirt;
    let eye = cam.translation;
    // Every sample's ray runs from the eye to a point of the shirt: only the occluders whose
    // boxes in the pipeline's tree meet the box round the eye and the shirt can block one.
    // They are found once per frame; each ray then tries their shapes as the pipeline's ray
    // cast would (blocked when one is hit short of the shirt), not the whole tree.
    let region = Aabb::new(
        Vector::new(
            eye.x.min((hx - r) as Real),
            eye.y.min((hy - r) as Real),
            eye.z.min(z0 as Real),
        ),
        Vector::new(
            eye.x.max((hx + r) as Real),
            eye.y.max((hy + r) as Real),
            eye.z.max(z1 as Real),
        ),
    )
    .loosened(REGION_SLACK);
    let qp = occluders(world, Some(human.collider));
    // Each with its box a little wider ([`BOX_SLACK`]): a ray that misses that box misses the
    // shape, and the box's slab test costs a fraction of the shape's cast (cylinders cast
    // exactly: `rays`).
    let candidates: Vec<(Aabb, &Collider)> = qp
        .intersect_aabb_conservative(region)
        .map(|(_, c)| (c.compute_aabb().loosened(BOX_SLACK), c))
        .collect();

    let mut last_blocker = usize::MAX;
    let da = std::f64::consts::TAU / AROUND as f64;
    let dz = (z1 - z0) / UP as f64;
    let mut facing_area = 0.0;
    let mut seen_area = 0.0;
    let (mut su, mut sv) = (0.0, 0.0);
    // (distance, projected area) of every visible sample, for the weighted median.
    let mut seen = [(0.0f64, 0.0f64); AROUND * UP];
    let mut n_seen = 0;
    let mut bbox = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for i in 0..AROUND {
        let a = (i as f64 + 0.5) * da;
        let (s, c) = a.sin_cos();
        let normal = Vector::new(c as Real, s as Real, 0.0);
        for j in 0..UP {
            let z = z0 + (j as f64 + 0.5) * dz;
            let p = Vector::new((hx + r * c) as Real, (hy + r * s) as Real, z as Real);
            let to_eye = eye - p;
            let dist = to_eye.length() as f64;
            let cos_n = (normal.dot(to_eye) as f64) / dist;
            if cos_n <= 0.0 {
                continue;
            }
            let pc = cam.inverse_transform_point(p);
            let Some((u, v)) = k.project(pc.x as f64, pc.y as f64, pc.z as f64) else {
                continue;
            };
            // Projected area of the patch: solid angle times image area per solid angle, which
            // grows as 1 / cos^3 of the angle off the optical axis.
            let cos_axis = (pc.x as f64) / dist;
            let w = (r * da * dz) * cos_n / (dist * dist) * k.fx * k.fy / cos_axis.powi(3);
            let in_image = u >= 0.0 && v >= 0.0 && u < k.width as f64 && v < k.height as f64;
            if !in_image {
                continue;
            }
            facing_area += w;
            let ray = Ray::new(eye, (p - eye) / dist as Real);
            let max = (dist - 1e-3) as Real;
            let slab = SlabRay::new(&ray);
            let blocks = |&(b, c): &(Aabb, &Collider)| {
                slab.may_hit(&b, max + BOX_SLACK) && cast_collider(c, &ray, max).is_some()
            };
            // Neighbouring samples are mostly hidden by the same occluder: it is tried first
            // (whether any blocks does not hang on the order).
            let blocked = candidates.get(last_blocker).is_some_and(blocks)
                || match candidates.iter().position(blocks) {
                    Some(i) => {
                        last_blocker = i;
                        true
                    }
                    None => false,
                };
            if blocked {
                continue;
            }
            seen_area += w;
            seen[n_seen] = (dist, w);
            n_seen += 1;
            su += w * u;
            sv += w * v;
            bbox = [
                bbox[0].min(u),
                bbox[1].min(v),
                bbox[2].max(u),
                bbox[3].max(v),
            ];
        }
    }
    if seen_area <= 0.0 {
        return ShirtTruth::hidden();
    }
    let (cx, cy) = (su / seen_area, sv / seen_area);
    // The centroid's ray, back in the world, meets the shirt's cylinder at its near side.
    let (left, up) = k.slopes(cx, cy);
    let dir_cam = Vector::new(1.0, left as Real, up as Real).normalize();
    let dir = cam.rotation * dir_cam;
    let surface_range = ray_cylinder(eye, dir, (hx, hy), r).unwrap_or_else(|| {
        // Grazing the silhouette: fall back to the distance to the axis minus the radius.
        (((hx - eye.x as f64).powi(2) + (hy - eye.y as f64).powi(2)).sqrt() - r).max(0.0)
    });
    let seen = &seen[..n_seen];
    // Nearest first, equal distances in sample order (as a stable sort by distance leaves
    // them, so the weights add up in the same order), by integer keys: the distances' total
    // order as signed integers, then the sample's place.
    let mut order = [(0i64, 0u16); AROUND * UP];
    for (k, (slot, &(d, _))) in order.iter_mut().zip(seen.iter()).enumerate() {
        *slot = (total_key(d), k as u16);
    }
    let order = &mut order[..n_seen];
    order.sort_unstable();
    let mut acc = 0.0;
    let range = order
        .iter()
        .map(|&(_, k)| seen[k as usize])
        .find(|(_, w)| {
            acc += w;
            acc >= seen_area / 2.0
        })
        .map_or(surface_range, |(d, _)| d);
    let hit = eye + dir * surface_range as Real;
    let base = world.robot_base_pose();
    let local = base.inverse_transform_point(hit);
    ShirtTruth {
        visible: true,
        visible_fraction: if facing_area > 0.0 {
            seen_area / facing_area
        } else {
            0.0
        },
        cx,
        cy,
        bbox,
        area: seen_area,
        bearing: k.bearing_of(cx),
        range,
        surface_range,
        x: local.x as f64,
        y: local.y as f64,
    }
}

/// Rays per side of the grid [`person_on_blob`] casts through a blob's bounding box.
const BLOB_GRID: usize = 7;

/// The id of the person a red blob lies on: rays through a grid over its bounding box
/// `bbox` (x0, y0, x1, y1, px, inclusive) and through its centroid (cx, cy) vote for the person
/// whose shirt they meet first, counted only when that shirt `is_red` (the detector's rule on
/// its colour: a blob's pixels come from red shirts, and an occluder in front of part of the
/// shirt must not take the vote). The most votes win (ties: the centroid's, then the lower id);
/// `None` when no ray meets a red shirt.
pub fn person_on_blob(
    world: &World,
    cam: &Pose,
    k: &Intrinsics,
    bbox: [u32; 4],
    centroid: (f64, f64),
    is_red: impl Fn(&crate::scene::Rgb) -> bool,
) -> Option<u32> {
    let qp = occluders(world, None);
    let [x0, y0, x1, y1] = bbox.map(|v| v as f64);
    // Every ray passes through the box's pixels or the centroid: only the shapes whose boxes
    // in the tree meet the pyramid of those rays can be hit, nearest box first.
    let mut us = (x0, x1 + 1.0);
    let mut vs = (y0, y1 + 1.0);
    if centroid.0.is_finite() && centroid.1.is_finite() {
        us = (us.0.min(centroid.0), us.1.max(centroid.0));
        vs = (vs.0.min(centroid.1), vs.1.max(centroid.1));
    }
    let candidates = in_view(&qp, cam, k, us, vs);
    vote_on_blob(world, cam, k, bbox, centroid, is_red, |ray| {
        nearest_of(&candidates, ray)
    })
}

/// The nearest hit within [`BLOB_RAY_MAX`] of a ray among `candidates` (from [`in_view`],
/// nearest box first), as the pipeline's cast finds it; the first found of equals.
fn nearest_of(
    candidates: &[(Real, ColliderHandle, &Collider)],
    ray: &Ray,
) -> Option<(ColliderHandle, Real)> {
    let mut best: Option<(ColliderHandle, Real)> = None;
    for &(nearest, h, c) in candidates {
        let max = best.map_or(BLOB_RAY_MAX, |b| b.1);
        if nearest >= max {
            break;
        }
        if let Some(t) = cast_collider(c, ray, max)
            && t < max
        {
            best = Some((h, t));
        }
    }
    best
}

/// How far [`person_on_blob`]'s rays reach, m.
const BLOB_RAY_MAX: Real = 1.0e4;

/// [`person_on_blob`]'s vote, each ray's nearest hit found by `cast`.
fn vote_on_blob(
    world: &World,
    cam: &Pose,
    k: &Intrinsics,
    bbox: [u32; 4],
    centroid: (f64, f64),
    is_red: impl Fn(&crate::scene::Rgb) -> bool,
    cast: impl Fn(&Ray) -> Option<(ColliderHandle, Real)>,
) -> Option<u32> {
    let [x0, y0, x1, y1] = bbox.map(|v| v as f64);
    let f = |a: f64, b: f64, n: usize| a + (b + 1.0 - a) * (n as f64 + 0.5) / BLOB_GRID as f64;
    let shirt_hit = |u: f64, v: f64| -> Option<u32> {
        if !(u.is_finite() && v.is_finite()) {
            return None;
        }
        let (left, up) = k.slopes(u, v);
        let dir = cam.rotation * Vector::new(1.0, left as Real, up as Real).normalize();
        let (h, t) = cast(&Ray::new(cam.translation, dir))?;
        let id = world.person_of(h)?;
        let p = world.people.iter().find(|p| p.id == id)?;
        let z = (cam.translation.z + dir.z * t) as f64 - super::human::FOOT_CLEARANCE;
        let parts = BodyParts::of(&p.def);
        let on_shirt = z >= parts.shirt.0 - 0.02 && z <= parts.shirt.1 + 0.02;
        (on_shirt && is_red(&p.def.shirt_color)).then_some(id)
    };
    let mut votes: Vec<(u32, u32)> = Vec::new();
    let centre = shirt_hit(centroid.0, centroid.1);
    for i in 0..BLOB_GRID {
        for j in 0..BLOB_GRID {
            if let Some(id) = shirt_hit(f(x0, x1, i), f(y0, y1, j)) {
                match votes.iter_mut().find(|e| e.0 == id) {
                    Some(e) => e.1 += 1,
                    None => votes.push((id, 1)),
                }
            }
        }
    }
    if let Some(id) = centre {
        match votes.iter_mut().find(|e| e.0 == id) {
            Some(e) => e.1 += 1,
            None => votes.push((id, 1)),
        }
    }
    votes.sort_by_key(|&(id, n)| (std::cmp::Reverse(n), Some(id) != centre, id));
    votes.first().map(|e| e.0)
}

/// Slack of [`in_view`]'s planes, m at 1 m from the eye: the rays' directions are rounded to
/// single precision, some parts in ten million.
const VIEW_SLACK: Real = 1e-4;

/// The colliders of `qp` (with their handles) whose boxes in its tree are not wholly outside
/// the pyramid of rays from the camera at `cam` through continuous pixels `u.0..=u.1` by
/// `v.0..=v.1` (the four planes through the eye that bound those rays, a little widened),
/// each with the least distance from the eye to its box, nearest first: a ray through those
/// pixels meets only these, and none nearer than its box.
fn in_view<'a>(
    qp: &QueryPipeline<'a>,
    cam: &Pose,
    k: &Intrinsics,
    u: (f64, f64),
    v: (f64, f64),
) -> Vec<(Real, ColliderHandle, &'a Collider)> {
    // Slopes fall as u and v grow (left and up positive).
    let (left_min, up_min) = k.slopes(u.1, v.1);
    let (left_max, up_max) = k.slopes(u.0, v.0);
    let (l0, l1) = (left_min as Real, left_max as Real);
    let (b0, b1) = (up_min as Real, up_max as Real);
    // Inward normals in the camera frame (x forward): y >= l0 x, y <= l1 x, z >= b0 x,
    // z <= b1 x; then in the world.
    let normals = [
        Vector::new(-l0, 1.0, 0.0),
        Vector::new(l1, -1.0, 0.0),
        Vector::new(-b0, 0.0, 1.0),
        Vector::new(b1, 0.0, -1.0),
    ]
    .map(|n| cam.rotation * n.normalize());
    let eye = cam.translation;
    let meets = |b: &Aabb| {
        normals.iter().all(|n| {
            // The box's corner farthest along the normal.
            let far = Vector::select(n.cmpge(Vector::ZERO), b.maxs, b.mins);
            let reach = (far - eye).length().max(1.0);
            n.dot(far - eye) >= -VIEW_SLACK * reach
        })
    };
    let mut out: Vec<(Real, ColliderHandle, &'a Collider)> = qp
        .bvh
        .leaves(|node| meets(&node.aabb()))
        .filter_map(|leaf| {
            let (co, handle) = qp.colliders.get_unknown_gen(leaf)?;
            if !qp.filter.test(qp.bodies, handle, co) {
                return None;
            }
            let gap = qp
                .bvh
                .leaf_node(leaf)?
                .aabb()
                .distance_to_local_point(eye, true);
            Some(((gap - REGION_SLACK).max(0.0), handle, co))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The id of the person seen at pixel (u, v) (continuous coordinates) of the camera at `cam`:
/// the ray through it meets that person's body before any obstacle or anyone else. `None`
/// when it meets an obstacle, the floor's side or nothing.
pub fn person_at(world: &World, cam: &Pose, k: &Intrinsics, u: f64, v: f64) -> Option<u32> {
    if !(u.is_finite() && v.is_finite()) {
        return None;
    }
    let (left, up) = k.slopes(u, v);
    let dir = cam.rotation * Vector::new(1.0, left as Real, up as Real).normalize();
    let qp = occluders(world, None);
    let (h, _) = cast_nearest(&qp, &Ray::new(cam.translation, dir), 1.0e4)?;
    world.person_of(h)
}

/// An integer whose order is `f64::total_cmp`'s: the bits, the magnitude's flipped for
/// negative numbers.
fn total_key(d: f64) -> i64 {
    let bits = d.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// Distance along a ray (unit `dir`) to its first entry into the infinite vertical cylinder of
/// radius `r` about `axis`.
fn ray_cylinder(o: Vector, dir: Vector, axis: (f64, f64), r: f64) -> Option<f64> {
    let (ox, oy) = (o.x as f64 - axis.0, o.y as f64 - axis.1);
    let (dx, dy) = (dir.x as f64, dir.y as f64);
    let a = dx * dx + dy * dy;
    if a < 1e-12 {
        return None;
    }
    let b = 2.0 * (ox * dx + oy * dy);
    let c = ox * ox + oy * oy - r * r;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load_str;
    use std::path::Path;

    fn world(extra: &str, hx: f64, hy: f64) -> World {
        let text = format!(
            "(name: \"t\", obstacles: [{extra}], human: (start: (x: {hx}, y: {hy})), controller: Script([]))"
        );
        let scene = load_str(&text, Path::new("t.ron")).expect("scene");
        World::build(&scene).expect("world")
    }

    #[test]
    fn person_ahead_is_centred_at_true_range() {
        let w = world("", 3.0, 0.0);
        let def = crate::scene::CameraDef::default();
        let k = def.intrinsics();
        let cam = w.mount_pose(&def.mount);
        let t = shirt_truth(&w, &cam, &k).expect("person");
        assert!(t.visible && t.visible_fraction > 0.99);
        assert!((t.cx - k.cx).abs() < 0.05, "cx {}", t.cx);
        assert!(t.bearing.abs() < 1e-3);
        // Camera at x = 0.2, z = 0.5; the shirt's front at x = 2.75.
        let parts = BodyParts::of(&w.human().expect("h").def);
        let dz = (t.cy - k.cy) / k.fy; // ray slope down per metre forward (negative: up)
        let horizontal = 3.0 - 0.25 - 0.2;
        assert!(
            (t.surface_range - horizontal * (1.0 + dz * dz).sqrt()).abs() < 1e-3,
            "surface range {}",
            t.surface_range
        );
        // The median over the visible half-cylinder lies past its nearest line.
        assert!(
            t.range > t.surface_range && t.range < t.surface_range + 0.1,
            "range {} vs surface {}",
            t.range,
            t.surface_range
        );
        assert!(
            (t.x - 2.75).abs() < 1e-3 && t.y.abs() < 1e-3,
            "({}, {})",
            t.x,
            t.y
        );
        let mid = (parts.shirt.0 + parts.shirt.1) / 2.0;
        assert!(
            t.cy < k.cy,
            "shirt at {mid} m is above the camera: cy {} must be above centre",
            t.cy
        );
    }

    #[test]
    fn issue16_a_blobs_rays_tried_on_the_shapes_in_view_find_what_the_whole_tree_finds() {
        // A crowd, half of it in red, among boxes, seen from the robot turned every way.
        let text = "(name: \"t\", obstacles: [Box(center: (3.0, 1.0), size: (0.6, 0.6, 1.0)), \
             Box(center: (-2.0, -2.5), size: (1.0, 0.4, 2.0), yaw_deg: 30.0)], \
             human: (start: (x: 2.0, y: 0.0)), controller: Script([]), \
             crowd: (count: 60, area: ((-6.0, -6.0), (6.0, 6.0)), seed: 11, look_alike: 0.5))";
        let scene = load_str(text, Path::new("t.ron")).expect("scene");
        let w = World::build(&scene).expect("world");
        let def = crate::scene::CameraDef::default();
        let k = def.intrinsics();
        let eye = w.mount_pose(&def.mount);
        let is_red = |c: &crate::scene::Rgb| c[0] > 0.5 && c[1] < 0.3 && c[2] < 0.3;
        let qp = occluders(&w, None);
        let mut u = crate::geom::test_stream(3);
        let mut next = |n: u32| (u() * n as f64) as u32;
        let (mut found, mut culled, mut all, mut hits) = (0, 0, 0, 0);
        for turn in 0..36 {
            let yaw = Rotation::from_rotation_z((turn as Real * 10.0).to_radians());
            let cam = Pose::from_parts(yaw * eye.translation, yaw * eye.rotation);
            for _ in 0..40 {
                let (x0, y0) = (next(k.width), next(k.height));
                let (x1, y1) = (
                    x0 + next(80).min(k.width - 1 - x0),
                    y0 + next(120).min(k.height - 1 - y0),
                );
                let centroid = (
                    x0 as f64 + (x1 - x0) as f64 * 0.4,
                    y0 as f64 + (y1 - y0) as f64 * 0.6,
                );
                let bbox = [x0, y0, x1, y1];
                let fast = person_on_blob(&w, &cam, &k, bbox, centroid, is_red);
                let whole = vote_on_blob(&w, &cam, &k, bbox, centroid, is_red, |ray| {
                    cast_nearest(&qp, ray, BLOB_RAY_MAX)
                });
                assert_eq!(fast, whole, "turn {turn}, box {bbox:?}");
                found += usize::from(fast.is_some());
                let u = (x0 as f64, x1 as f64 + 1.0);
                let v = (y0 as f64, y1 as f64 + 1.0);
                let candidates = in_view(&qp, &cam, &k, u, v);
                // Ray by ray too: the same shape at the same distance, to the bit.
                for i in 0..=8 {
                    for j in 0..=8 {
                        let uu = u.0 + (u.1 - u.0) * i as f64 / 8.0;
                        let vv = v.0 + (v.1 - v.0) * j as f64 / 8.0;
                        let (left, up) = k.slopes(uu, vv);
                        let dir =
                            cam.rotation * Vector::new(1.0, left as Real, up as Real).normalize();
                        let ray = Ray::new(cam.translation, dir);
                        let expected = cast_nearest(&qp, &ray, BLOB_RAY_MAX);
                        assert_eq!(
                            nearest_of(&candidates, &ray),
                            expected,
                            "turn {turn}, ({uu}, {vv})"
                        );
                        hits += usize::from(expected.is_some());
                    }
                }
                culled += candidates.len();
                all += qp
                    .intersect_aabb_conservative(Aabb::new(Vector::splat(-1e3), Vector::splat(1e3)))
                    .count();
            }
        }
        // Enough boxes lie on red shirts to mean something, and the pyramid leaves most out.
        assert!(found > 100 && hits > 20_000, "{found} {hits}");
        assert!(culled * 4 < all, "{culled} of {all}");
    }

    #[test]
    fn the_exact_casts_stay_in_an_occluders_box_where_parrys_cylinder_casts_do_not() {
        // Rays from the camera's heights at posts' rims and a box's edges from all round.
        // Cylinders stood up on z as the world's are (parry's stand along y).
        let up = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let colliders = [
            ColliderBuilder::cylinder(0.5, 0.125)
                .position(Pose::from_parts(Vector::new(2.0, 0.0, 0.5), up))
                .build(),
            ColliderBuilder::cylinder(0.9, 0.3)
                .position(Pose::from_parts(Vector::new(2.0, 0.0, 0.9), up))
                .build(),
            ColliderBuilder::cuboid(0.3, 0.2, 0.5)
                .translation(Vector::new(2.0, 0.0, 0.5))
                .build(),
        ];
        let mut u = crate::geom::test_stream(9);
        let mut next = || u() as Real;
        let past = |aabb: &Aabb, p: Vector| {
            (aabb.mins - p)
                .max(p - aabb.maxs)
                .max(Vector::ZERO)
                .max_element()
        };
        let (mut hits, mut parry_worst, mut exact_worst): (usize, Real, Real) = (0, 0.0, 0.0);
        for co in &colliders {
            let (pose, at) = (co.position(), co.translation());
            let aabb = co.compute_aabb();
            for _ in 0..20_000 {
                let a = next() * std::f32::consts::TAU;
                let far = 0.5 + 2.5 * next();
                let origin =
                    at + Vector::new(far * a.cos(), far * a.sin(), 0.2 + 0.4 * next() - at.z);
                // Aimed at a point near the top rim or an edge, within a few centimetres.
                let top = aabb.maxs.z + 0.05 * (next() - 0.5);
                let side = aabb.mins.x + (aabb.maxs.x - aabb.mins.x) * next();
                let target = Vector::new(side, at.y + 0.4 * (next() - 0.5), top);
                let ray = Ray::new(origin, (target - origin).normalize());
                let max = (target - origin).length() + 0.3;
                if let Some(t) = co.shape().cast_ray(pose, &ray, max, true) {
                    parry_worst = parry_worst.max(past(&aabb, ray.point_at(t)));
                }
                if let Some(t) = cast_collider(co, &ray, max) {
                    hits += 1;
                    let p = ray.point_at(t);
                    exact_worst = exact_worst.max(past(&aabb, p));
                    let wide = aabb.loosened(BOX_SLACK);
                    assert!(
                        wide.cast_local_ray(&ray, max + BOX_SLACK, true).is_some(),
                        "{ray:?} meets the collider at {p:?} outside {wide:?}"
                    );
                }
            }
        }
        // parry's GJK casts land millimetres past a cylinder's rim (6 mm here, 5 mm above a
        // post in `slalom_posts`); the exact ones within rounding of the box.
        assert!(hits > 10_000, "{hits}");
        assert!(
            parry_worst > 2e-3 && exact_worst < 1e-4,
            "{parry_worst} {exact_worst}"
        );
    }

    #[test]
    fn the_integer_keys_order_distances_as_total_cmp_does() {
        let values = [
            -f64::INFINITY,
            -3.5,
            -1e-300,
            -0.0,
            0.0,
            1e-300,
            0.25,
            0.25,
            1.0,
            7.0,
            f64::INFINITY,
        ];
        for a in values {
            for b in values {
                assert_eq!(total_key(a).cmp(&total_key(b)), a.total_cmp(&b), "{a} {b}");
            }
        }
    }

    #[test]
    fn wall_hides_person() {
        let w = world("Wall(from: (1.5, -2.0), to: (1.5, 2.0))", 3.0, 0.0);
        let def = crate::scene::CameraDef::default();
        let k = def.intrinsics();
        let t = shirt_truth(&w, &w.mount_pose(&def.mount), &k).expect("person");
        assert!(!t.visible);
    }

    #[test]
    fn person_left_has_positive_bearing() {
        let w = world("", 2.0, 1.0);
        let def = crate::scene::CameraDef::default();
        let k = def.intrinsics();
        let t = shirt_truth(&w, &w.mount_pose(&def.mount), &k).expect("person");
        assert!(t.visible && t.bearing > 0.3 && t.cx < k.cx);
        let behind = world("", -2.0, 0.0);
        let t = shirt_truth(&behind, &behind.mount_pose(&def.mount), &k).expect("person");
        assert!(!t.visible, "a person behind the camera is not visible");
    }
}
