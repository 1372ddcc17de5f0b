//! The Hokuyo URG-04LX laser scanner: parry ray casts through rapier's query pipeline.
//!
//! A [`LaserDef`] (plain data from the scene) is built once into a runtime [`Laser`], which
//! holds the ray directions and the noise generator. [`Laser::scan`] casts one ray per step in
//! the sensor's own x-y plane (x forward, counter-clockwise angles, centred ahead) from the
//! sensor's world pose, against the obstacles and the person only: the robot's own parts and
//! the floor are left out by collision groups.
//!
//! # How a scan is cast, and the slow cases it avoids
//!
//! The obvious way, every ray through `QueryPipeline::cast_ray` ([`Laser::scan_reference`],
//! kept as the oracle for tests), walks rapier's BVH once per ray and costs 100 to 140 µs per
//! 683-ray scan among 40 boxes, and 190 to 440 µs among boxes, cylinders and walls, where most
//! of the time goes to parry's cylinder cast, an iterative GJK (benches/laser.rs). A prototype
//! also measured 1.3 ms with the ray origin exactly on a coordinate axis, where ray directions
//! have exactly-zero components that a slab test divides by. With parry 0.31 that case did not
//! reproduce: its BVH slab test clamps such components to `±1/f32::EPSILON` and its box cast
//! treats exact zeros on their own, and the reference costs the same on an axis and 0.1 mm off
//! it. [`Laser::scan`] does not depend on either:
//!
//! 1. one BVH query collects the colliders whose boxes meet the cube of side `2 range_max`
//!    around the sensor, taken nearest box first;
//! 2. for each, the 8 corners of its oriented local box, taken into the sensor frame, give the
//!    span of bearings through which a ray of the scan plane can reach it (none when the box
//!    does not cross the scan plane, all when the sensor stands inside its footprint): bearings
//!    come from `atan2` of the corners, nothing is divided by a direction component;
//! 3. only the rays in that span are cast, against that collider's shape alone, in its local
//!    frame, each bounded by the nearest hit so far, and not cast at all when that hit is no
//!    farther than the collider's box (in a crowd, the people behind people and boxes);
//!    cylinders by an exact test of their own
//!    ([`cast_cylinder`]), everything else by parry's shape casts (boxes exact, with zero
//!    components handled; the person's capsule analytic).
//!
//! It costs 11 to 22 µs per scan at any pose in both scenes, and equals the reference to
//! 1e-5 m on boxes (1 mm on cylinders, where the reference's GJK is the less accurate one):
//! tests/laser.rs checks both against each other and against geometry computed by hand.
//!
//! # Ranges (REP 117)
//!
//! No return within `range_max` (or a dropout) is `+inf`; a return closer than `range_min` is
//! `-inf`. Gaussian noise is added to the true range before that classification, so a noisy
//! reading may cross either bound.
//!
//! # Timing
//!
//! `scan_time = 1 / rate_hz`. The URG-04LX's mirror turns once per scan in 1024 steps of
//! 360/1024 deg, so the time between two rays is the time the mirror takes to turn one
//! `angle_increment`: `time_increment = scan_time * angle_increment / 2π`, which is
//! `scan_time / 1024` (97.7 µs at 10 Hz) for the default 683 rays over 239.77 deg.

use std::io::Write;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier3d::prelude::*;
use serde::Serialize;
use serde::ser::{SerializeSeq, Serializer};

use crate::geom::Pose2;
use crate::scene::LaserDef;
pub use crate::types::LaserScan;
use crate::world::rays::cast_cylinder;
use crate::world::{GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, World};

/// Mixed into the scene seed so that the laser's noise stream differs from every other user of
/// the seed (the person's random walk uses another constant).
const NOISE_SEED_SALT: u64 = 0x4c41_5345_525f_4e53; // "LASER_NS"

/// Taken off the least distance at which a ray can meet a collider's box before a cast is left
/// out for it, m: far above the f32 rounding of the casts' distances (about 1e-6 m here).
const NEAREST_SLACK: Real = 1e-4;

/// Extra bearing, rad, added on each side of a collider's span of bearings: covers the f32
/// rounding of the corners' positions (about 1e-6 rad at these distances) with room to spare.
const SPAN_MARGIN: f64 = 1e-3;

/// The collision groups a laser ray tests against: it acts as a robot part (obstacles and the
/// person accept robot parts) but only accepts obstacles and the person, so the robot's own
/// colliders and the floor are never hit.
pub fn ray_groups() -> InteractionGroups {
    InteractionGroups::new(
        GROUP_ROBOT,
        GROUP_OBSTACLE | GROUP_HUMAN,
        InteractionTestMode::And,
    )
}

/// The runtime laser scanner: ray directions, timing and the noise generator, built once from
/// a [`LaserDef`].
#[derive(Debug, Clone)]
pub struct Laser {
    /// The definition it was built from.
    pub def: LaserDef,
    /// (cos, sin) of each ray's angle, in the sensor frame.
    dirs: Vec<[f32; 2]>,
    angle_min: f64,
    angle_increment: f64,
    scan_time: f64,
    time_increment: f64,
    rng: ChaCha8Rng,
}

impl Laser {
    /// Builds the laser of `def`; `seed` (the scene's) drives the range noise and the dropouts.
    pub fn new(def: &LaserDef, seed: u64) -> Laser {
        let n = def.steps.max(1) as usize;
        let fov = def.fov_deg.to_radians();
        let angle_increment = if n > 1 { fov / (n - 1) as f64 } else { 0.0 };
        let angle_min = -fov / 2.0;
        let dirs = (0..n)
            .map(|i| {
                let (s, c) = (angle_min + angle_increment * i as f64).sin_cos();
                [c as f32, s as f32]
            })
            .collect();
        let scan_time = 1.0 / def.rate_hz;
        Laser {
            def: def.clone(),
            dirs,
            angle_min,
            angle_increment,
            scan_time,
            time_increment: scan_time * angle_increment / std::f64::consts::TAU,
            rng: ChaCha8Rng::seed_from_u64(seed ^ NOISE_SEED_SALT),
        }
    }

    /// Number of rays per scan.
    pub fn steps(&self) -> usize {
        self.dirs.len()
    }

    /// An empty scan with this laser's header fields and room for its ranges.
    pub fn empty_scan(&self) -> LaserScan {
        self.header(Vec::with_capacity(self.dirs.len()))
    }

    /// A scan with this laser's header fields around `ranges`, at time 0.
    fn header(&self, ranges: Vec<f32>) -> LaserScan {
        LaserScan {
            stamp: 0.0,
            frame: Pose2::new(
                self.def.mount.x,
                self.def.mount.y,
                self.def.mount.yaw_deg.to_radians(),
            ),
            angle_min: self.angle_min as f32,
            angle_max: (self.angle_min + self.angle_increment * (self.dirs.len() - 1) as f64)
                as f32,
            angle_increment: self.angle_increment as f32,
            time_increment: self.time_increment as f32,
            scan_time: self.scan_time as f32,
            range_min: self.def.range_min as f32,
            range_max: self.def.range_max as f32,
            ranges,
        }
    }

    /// Takes one scan of `world` at simulated time `stamp` (s).
    pub fn scan(&mut self, world: &World, stamp: f64) -> LaserScan {
        let mut out = self.empty_scan();
        self.scan_into(world, stamp, &mut out);
        out
    }

    /// Takes one scan into `out`, reusing its ranges buffer: no allocation once `out` has held
    /// a scan of this laser. Every header field of `out` is overwritten.
    pub fn scan_into(&mut self, world: &World, stamp: f64, out: &mut LaserScan) {
        self.header_into(stamp, out);
        let sensor = world.mount_pose(&self.def.mount);
        self.cast_all(world, &sensor, &mut out.ranges);
        self.finish(&mut out.ranges);
    }

    /// Takes one scan the slow, obvious way: every ray through rapier's
    /// `QueryPipeline::cast_ray` (one BVH walk per ray). Same ranges as [`Laser::scan`] and the
    /// same noise draws; kept as the oracle for tests and benchmarks.
    pub fn scan_reference(&mut self, world: &World, stamp: f64) -> LaserScan {
        let mut out = self.empty_scan();
        self.header_into(stamp, &mut out);
        let sensor = world.mount_pose(&self.def.mount);
        let qp = world.query_pipeline(QueryFilter::default().groups(ray_groups()));
        let (ex, ey) = (sensor.rotation * Vector::X, sensor.rotation * Vector::Y);
        let rmax = self.def.range_max as Real;
        out.ranges.clear();
        out.ranges.extend(self.dirs.iter().map(|&[c, s]| {
            let ray = Ray::new(sensor.translation, ex * c + ey * s);
            qp.cast_ray(&ray, rmax, true)
                .map_or(f32::INFINITY, |(_, t)| t)
        }));
        self.finish(&mut out.ranges);
        out
    }

    fn header_into(&self, stamp: f64, out: &mut LaserScan) {
        let ranges = std::mem::take(&mut out.ranges);
        *out = self.header(ranges);
        out.stamp = stamp;
    }

    /// Fills `ranges` with the true distance of the nearest hit of each ray within
    /// `range_max`, `+inf` where there is none.
    fn cast_all(&self, world: &World, sensor: &Pose, ranges: &mut Vec<f32>) {
        let n = self.dirs.len();
        ranges.clear();
        ranges.resize(n, f32::INFINITY);
        let rmax = self.def.range_max as Real;
        let origin = sensor.translation;
        let qp = world.query_pipeline(QueryFilter::default().groups(ray_groups()));
        let reach = Aabb::new(origin - Vector::splat(rmax), origin + Vector::splat(rmax));
        // Nearest box first, each with the least distance at which a ray can meet it: once a
        // ray's nearest hit so far is no farther than that, the collider cannot improve on it
        // and its cast is left out (the ranges are the same in any order; nearest first, more
        // casts are left out).
        let mut colliders: Vec<(Real, &Collider)> = qp
            .intersect_aabb_conservative(reach)
            .map(|(_, co)| {
                let b = co.compute_aabb();
                let gap = (b.mins - origin).max(origin - b.maxs).max(Vector::ZERO);
                (gap.length() - NEAREST_SLACK, co)
            })
            .collect();
        colliders.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (nearest, co) in colliders {
            let pose = co.position();
            let shape = co.shape();
            let local_box = shape.compute_local_aabb();
            // The collider in the sensor frame, where the scan plane is z = 0.
            let rel = sensor.inv_mul(pose);
            let mut bearings = [0.0f64; 8];
            let (mut zmin, mut zmax) = (Real::MAX, Real::MIN);
            let mut inside = false;
            for (b, corner) in bearings.iter_mut().zip(local_box.vertices()) {
                let q = rel.transform_point(corner);
                zmin = zmin.min(q.z);
                zmax = zmax.max(q.z);
                inside |= q.x.hypot(q.y) < 1e-6;
                *b = (q.y as f64).atan2(q.x as f64);
            }
            if zmin > 1e-6 || zmax < -1e-6 {
                continue; // the box does not cross the scan plane
            }
            // The rays in the collider's local frame: origin once, direction c ex + s ey.
            let local_origin = pose.inverse_transform_point(origin);
            let ex = pose.rotation.inverse() * (sensor.rotation * Vector::X);
            let ey = pose.rotation.inverse() * (sensor.rotation * Vector::Y);
            // parry casts rays on cylinders by GJK, accurate to about 0.1 mm and slow (several
            // iterations per ray): cylinders get an exact test of their own.
            let cylinder = shape.as_cylinder();
            let mut cast = |i: usize| {
                let [c, s] = self.dirs[i];
                let ray = Ray::new(local_origin, ex * c + ey * s);
                let best = ranges[i];
                if best <= nearest {
                    return;
                }
                let hit = match cylinder {
                    Some(cyl) => cast_cylinder(cyl, &ray, best.min(rmax)),
                    None => shape.cast_local_ray(&ray, best.min(rmax), true),
                };
                if let Some(t) = hit
                    && t < best
                {
                    ranges[i] = t;
                }
            };
            let span = if inside {
                None
            } else {
                bearing_span(&mut bearings)
            };
            match (span, self.angle_increment > 0.0) {
                (Some((lo, len)), true) => {
                    let lo = lo - SPAN_MARGIN;
                    let len = len + 2.0 * SPAN_MARGIN;
                    let rel_lo = (lo - self.angle_min).rem_euclid(std::f64::consts::TAU);
                    for shift in [-std::f64::consts::TAU, 0.0, std::f64::consts::TAU] {
                        let a = rel_lo + shift;
                        let first = (a / self.angle_increment).ceil().max(0.0);
                        let last = ((a + len) / self.angle_increment)
                            .floor()
                            .min((n - 1) as f64);
                        if first <= last {
                            (first as usize..=last as usize).for_each(&mut cast);
                        }
                    }
                }
                _ => (0..n).for_each(&mut cast),
            }
        }
    }

    /// Turns true ranges into readings: noise and dropouts drawn (the same draws for every ray,
    /// hit or not, so that the stream stays aligned scan after scan), then REP 117's bounds.
    fn finish(&mut self, ranges: &mut [f32]) {
        let (rmin, rmax) = (self.def.range_min, self.def.range_max);
        let (std, dropout) = (self.def.noise_std, self.def.dropout);
        for r in ranges.iter_mut() {
            let dropped = dropout > 0.0 && self.rng.random::<f64>() < dropout;
            let noise = if std > 0.0 {
                std * self.rng.sample::<f64, _>(StandardNormal)
            } else {
                0.0
            };
            if !r.is_finite() || dropped {
                *r = f32::INFINITY;
                continue;
            }
            let m = *r as f64 + noise;
            *r = if m < rmin {
                f32::NEG_INFINITY
            } else if m > rmax {
                f32::INFINITY
            } else {
                m as f32
            };
        }
    }
}

/// The arc of bearings (start, length; rad) that holds every bearing in `b`, when they fit in
/// less than half a turn; `None` when they do not (the sensor stands in or on their hull).
/// Sorts `b`.
fn bearing_span(b: &mut [f64; 8]) -> Option<(f64, f64)> {
    b.sort_unstable_by(f64::total_cmp);
    // The largest gap between neighbouring bearings, going round: the span is the rest.
    let mut gap = b[0] + std::f64::consts::TAU - b[7];
    let mut start = b[0];
    for k in 0..7 {
        let g = b[k + 1] - b[k];
        if g > gap {
            gap = g;
            start = b[k + 1];
        }
    }
    (gap > std::f64::consts::PI + 1e-6).then_some((start, std::f64::consts::TAU - gap))
}

/// The world pose of the laser (x, y, z in m; yaw in rad, counter-clockwise from world x), as
/// `followbot scan` prints it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Origin {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Height above the floor, m.
    pub z: f64,
    /// Heading of the sensor's forward axis, rad.
    pub yaw: f64,
}

impl Origin {
    /// The origin of a sensor at world pose `p`.
    pub fn of(p: &Pose) -> Origin {
        let fwd = p.rotation * Vector::X;
        Origin {
            x: p.translation.x as f64,
            y: p.translation.y as f64,
            z: p.translation.z as f64,
            yaw: (fwd.y as f64).atan2(fwd.x as f64),
        }
    }
}

/// Ranges written with `null` for every non-finite value.
struct NullInf<'a>(&'a [f32]);

impl Serialize for NullInf<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for r in self.0 {
            seq.serialize_element(&r.is_finite().then_some(*r))?;
        }
        seq.end()
    }
}

/// Indices of the `-inf` ranges.
struct BelowMin<'a>(&'a [f32]);

impl Serialize for BelowMin<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(
            self.0
                .iter()
                .enumerate()
                .filter(|(_, r)| **r == f32::NEG_INFINITY)
                .map(|(i, _)| i),
        )
    }
}

/// The JSON form of a scan: [`LaserScan`]'s fields, with `ranges` holding `null` for every
/// ray without a valid reading, `below_min` the indices of the rays whose reading was closer
/// than `range_min` (`-inf` in the scan, `null` in `ranges` too), and `origin`, when given, the
/// laser's world pose. Built without copying the ranges.
#[derive(Serialize)]
pub struct ScanJson<'a> {
    stamp: f64,
    frame: Pose2,
    angle_min: f32,
    angle_max: f32,
    angle_increment: f32,
    time_increment: f32,
    scan_time: f32,
    range_min: f32,
    range_max: f32,
    ranges: NullInf<'a>,
    below_min: BelowMin<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    origin: Option<Origin>,
}

impl<'a> ScanJson<'a> {
    /// The JSON form of `scan`, with the laser's world pose `origin` if given.
    pub fn new(scan: &'a LaserScan, origin: Option<&Pose>) -> ScanJson<'a> {
        ScanJson {
            stamp: scan.stamp,
            frame: scan.frame,
            angle_min: scan.angle_min,
            angle_max: scan.angle_max,
            angle_increment: scan.angle_increment,
            time_increment: scan.time_increment,
            scan_time: scan.scan_time,
            range_min: scan.range_min,
            range_max: scan.range_max,
            ranges: NullInf(&scan.ranges),
            below_min: BelowMin(&scan.ranges),
            origin: origin.map(Origin::of),
        }
    }
}

/// The scan as `followbot scan` prints it: see [`ScanJson`] for the fields; `origin` is the
/// laser's world pose `{x, y, z, yaw}` (m, rad).
pub fn scan_report(scan: &LaserScan, origin: &Pose) -> serde_json::Value {
    // Serializing plain numbers, options and structs into a Value cannot fail.
    serde_json::to_value(ScanJson::new(scan, Some(origin))).unwrap_or(serde_json::Value::Null)
}

/// Writes `scan` as one line of JSON (the format of `--log scans`, one scan a line): the
/// fields of [`ScanJson`] without `origin`, compact, ending in `\n`. Writes straight to `w`
/// without building the line first. The caller names the file in its error
/// ([`crate::Error::io`]).
pub fn write_jsonl(scan: &LaserScan, w: &mut impl Write) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, &ScanJson::new(scan, None)).map_err(std::io::Error::from)?;
    w.write_all(b"\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_cylinder_cast() {
        let cyl = Cylinder::new(0.5, 0.3);
        // From the side, along x in the plane y = 0.2: enters at x = -0.3.
        let ray = Ray::new(Vector::new(-2.0, 0.2, 0.0), Vector::X);
        assert!((cast_cylinder(&cyl, &ray, 10.0).unwrap() - 1.7).abs() < 1e-6);
        assert_eq!(cast_cylinder(&cyl, &ray, 1.6), None);
        // Above the top cap, passing over it; then down through the cap.
        assert_eq!(
            cast_cylinder(
                &cyl,
                &Ray::new(Vector::new(-2.0, 0.6, 0.0), Vector::X),
                10.0
            ),
            None
        );
        let down = Ray::new(Vector::new(0.1, 2.0, 0.0), -Vector::Y);
        assert!((cast_cylinder(&cyl, &down, 10.0).unwrap() - 1.5).abs() < 1e-6);
        // Off to the side with an offset in z: misses when |z| > r.
        let ray = Ray::new(Vector::new(-2.0, 0.0, 0.31), Vector::X);
        assert_eq!(cast_cylinder(&cyl, &ray, 10.0), None);
        // Inside, and pointing away.
        assert_eq!(
            cast_cylinder(&cyl, &Ray::new(Vector::ZERO, Vector::X), 10.0),
            Some(0.0)
        );
        assert_eq!(
            cast_cylinder(
                &cyl,
                &Ray::new(Vector::new(-2.0, 0.0, 0.0), -Vector::X),
                10.0
            ),
            None
        );
        // Agrees with parry's own cast on a slanted ray.
        let d = Vector::new(1.0, 0.3, 0.2).normalize();
        let ray = Ray::new(Vector::new(-2.0, -0.2, -0.1), d);
        let ours = cast_cylinder(&cyl, &ray, 10.0).unwrap();
        let parry = cyl.cast_local_ray(&ray, 10.0, true).unwrap();
        assert!((ours - parry).abs() < 1e-3, "{ours} vs {parry}");
    }

    #[test]
    fn span_of_bearings() {
        // A box ahead and to the left: bearings 0.1..0.4.
        let mut b = [0.1, 0.4, 0.2, 0.3, 0.1, 0.4, 0.25, 0.35];
        let (lo, len) = bearing_span(&mut b).unwrap();
        assert!((lo - 0.1).abs() < 1e-12 && (len - 0.3).abs() < 1e-12);
        // Straddling the ±π seam, behind the sensor.
        let mut b = [3.0, -3.0, 3.1, -3.1, 3.0, -3.0, 3.1, -3.1];
        let (lo, len) = bearing_span(&mut b).unwrap();
        assert!((lo - 3.0).abs() < 1e-12 && (len - (std::f64::consts::TAU - 6.0)).abs() < 1e-12);
        // All round: the sensor is inside.
        let mut b = [0.0, 1.6, 3.2, -1.6, 0.0, 1.6, 3.2, -1.6];
        assert!(bearing_span(&mut b).is_none());
    }

    #[test]
    fn header_of_the_default_laser() {
        let laser = Laser::new(&LaserDef::default(), 0);
        let s = laser.empty_scan();
        assert_eq!(laser.steps(), 683);
        let step = (360.0f64 / 1024.0).to_radians();
        assert!((s.angle_increment as f64 - step).abs() < 1e-7);
        assert!((s.angle_min + s.angle_max).abs() < 1e-6);
        assert!((s.time_increment as f64 - 0.1 / 1024.0).abs() < 1e-9);
        assert!((s.scan_time - 0.1).abs() < 1e-7);
    }

    #[test]
    fn json_marks_no_return_and_too_close() {
        let laser = Laser::new(&LaserDef::default(), 0);
        let mut s = laser.empty_scan();
        s.ranges = vec![1.5, f32::INFINITY, f32::NEG_INFINITY];
        let v = scan_report(&s, &Pose::from_translation(Vector::new(1.0, 2.0, 0.3)));
        assert_eq!(v["ranges"], serde_json::json!([1.5, null, null]));
        assert_eq!(v["below_min"], serde_json::json!([2]));
        assert!((v["origin"]["z"].as_f64().unwrap() - 0.3).abs() < 1e-6);
        let mut line = Vec::new();
        write_jsonl(&s, &mut line).unwrap();
        let text = String::from_utf8(line).unwrap();
        assert!(text.ends_with("}\n") && text.matches('\n').count() == 1);
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back["ranges"], v["ranges"]);
        assert!(back.get("origin").is_none());
    }
}
