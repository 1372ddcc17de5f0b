//! Golden images compared by region (included with `#[path]` by tests/render.rs and
//! tests/golden.rs): a tight bound inside the boxes that hold the person and the robot in the
//! image, the loose one elsewhere.
//!
//! Where the tolerances come from. The goldens were blessed on Mesa llvmpipe (Vulkan/lavapipe);
//! GL and Vulkan there give byte-identical images (the same rasteriser), so on CI, which runs
//! the same Mesa, every pixel matches (0 differ, measured). What may differ on another driver or
//! Mesa version without changing the look is sRGB-encode rounding (a few counts a channel:
//! [`TOL`]) and rasterisation tie-breaks along silhouette edges (about 600 edge pixels in a
//! 320x240 image).
//! - Elsewhere: at most [`OUTSIDE_FRACTION`] = 0.5% of the pixels outside the boxes (384 of
//!   76,800 if there are no boxes), a third of the edge pixels: the bound these tests had
//!   before regions, which catches any change of the scenery's geometry, colour or lighting.
//! - Inside a body's box: at most [`INSIDE_FRACTION`] = 0.2% of the box's pixels, and never
//!   fewer than [`INSIDE_MIN`] = 2: room for a few edge tie-breaks, a tenth of the smallest
//!   change measured (tests/golden.rs, Mesa llvmpipe): a person 4 cm shorter changes 65 of
//!   the 2,400 pixels of the person's box in the robot's camera (2.7%, limit 4), a chassis
//!   1 cm lower 342 of the 10,287 of the robot's box in the side view (3.3%, limit 20). Both
//!   pass the whole-image bound (384 pixels); the regions fail them.

#![allow(dead_code)]

use std::path::PathBuf;

use followbot::output::frames;
use followbot::render::{Frame, Intrinsics};
use followbot::world::World;
use glam::Vec3;

/// Per-channel difference, 0..255, under which a pixel counts as the same.
pub const TOL: u8 = 3;
/// Largest fraction of the pixels outside every box that may differ by more than [`TOL`].
pub const OUTSIDE_FRACTION: f64 = 0.005;
/// Largest fraction of a body's box that may differ by more than [`TOL`].
pub const INSIDE_FRACTION: f64 = 0.002;
/// Differing pixels a body's box may hold whatever its size.
pub const INSIDE_MIN: usize = 2;

/// A rectangle of the image, px, `x1` and `y1` exclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// What it holds (`person`, `robot`).
    pub name: &'static str,
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// Right column, exclusive.
    pub x1: u32,
    /// Bottom row, exclusive.
    pub y1: u32,
}

impl Region {
    fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    fn area(&self) -> usize {
        (self.x1 - self.x0) as usize * (self.y1 - self.y0) as usize
    }
}

/// A view's world-to-camera map: world point to the camera's body frame (x forward, y left,
/// z up), m.
pub type ToCamera<'a> = &'a dyn Fn(Vec3) -> Vec3;

/// The robot camera's map, from its world pose.
pub fn camera_map(pose: rapier3d::prelude::Pose) -> impl Fn(Vec3) -> Vec3 {
    move |p| pose.inverse_transform_point(p)
}

/// An overview's map, from its eye, the point it looks at and the image's up.
pub fn overview_map((eye, target, up): (Vec3, Vec3, Vec3)) -> impl Fn(Vec3) -> Vec3 {
    let fwd = (target - eye).normalize();
    let left = up.cross(fwd).normalize();
    let top = fwd.cross(left);
    move |p| {
        let d = p - eye;
        Vec3::new(d.dot(fwd), d.dot(left), d.dot(top))
    }
}

/// The image boxes of the person (the upright box round their body) and the robot (the box
/// round its colliders: chassis, wheels, caster), each grown by 3 px for the edges; a body
/// behind the camera has none. Boxes reaching behind the camera are cut at 5 cm ahead of it.
pub fn body_regions(world: &World, k: &Intrinsics, to_cam: ToCamera) -> Vec<Region> {
    let mut boxes: Vec<(&'static str, Vec3, Vec3)> = Vec::new();
    if let Some(h) = world.human() {
        let (x, y) = h.position();
        let r = h.def.radius as f32;
        let c = Vec3::new(x as f32, y as f32, 0.0);
        boxes.push((
            "person",
            c - Vec3::new(r, r, 0.0),
            c + Vec3::new(r, r, h.def.height as f32),
        ));
    }
    let mut lo = Vec3::splat(f32::MAX);
    let mut hi = Vec3::splat(f32::MIN);
    for &c in &world.robot.colliders {
        if let Some(co) = world.physics.colliders.get(c) {
            let a = co.compute_aabb();
            lo = lo.min(a.mins);
            hi = hi.max(a.maxs);
        }
    }
    if lo.x <= hi.x {
        boxes.push(("robot", lo, hi));
    }
    boxes
        .into_iter()
        .filter_map(|(name, lo, hi)| project_box(name, lo, hi, k, to_cam))
        .collect()
}

fn project_box(
    name: &'static str,
    lo: Vec3,
    hi: Vec3,
    k: &Intrinsics,
    to_cam: ToCamera,
) -> Option<Region> {
    const NEAR: f32 = 0.05;
    const GROW: f64 = 3.0;
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            to_cam(Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            ))
        })
        .collect();
    // The corners ahead of the near plane, and where the box's edges cross it.
    let mut pts: Vec<Vec3> = corners.iter().copied().filter(|c| c.x >= NEAR).collect();
    for a in 0..8usize {
        for bit in [1usize, 2, 4] {
            let b = a | bit;
            if b == a {
                continue;
            }
            let (p, q) = (corners[a], corners[b]);
            if (p.x < NEAR) != (q.x < NEAR) {
                pts.push(p + (q - p) * ((NEAR - p.x) / (q.x - p.x)));
            }
        }
    }
    if pts.is_empty() {
        return None;
    }
    let (mut u0, mut v0, mut u1, mut v1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in pts {
        let (u, v) = k.project(p.x as f64, p.y as f64, p.z as f64)?;
        (u0, v0, u1, v1) = (u0.min(u), v0.min(v), u1.max(u), v1.max(v));
    }
    let clamp = |x: f64, n: u32| x.clamp(0.0, n as f64) as u32;
    let r = Region {
        name,
        x0: clamp((u0 - GROW).floor(), k.width),
        y0: clamp((v0 - GROW).floor(), k.height),
        x1: clamp((u1 + GROW).ceil(), k.width),
        y1: clamp((v1 + GROW).ceil(), k.height),
    };
    (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
}

/// How a frame compares with its golden image.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Differing pixels (by more than [`TOL`]) outside every box, and the pixels there.
    pub outside: (usize, usize),
    /// Per box: its name, differing pixels in it, its pixels.
    pub inside: Vec<(&'static str, usize, usize)>,
    /// Differing pixels in the whole image.
    pub total: usize,
}

impl Comparison {
    /// Each bound that fails, in words; empty when the frame matches.
    pub fn failures(&self) -> Vec<String> {
        let mut out = Vec::new();
        let (n, of) = self.outside;
        if n as f64 > OUTSIDE_FRACTION * of as f64 {
            out.push(format!(
                "{n} of {of} pixels outside the bodies' boxes differ (limit {:.1}%)",
                OUTSIDE_FRACTION * 100.0
            ));
        }
        for &(name, n, of) in &self.inside {
            let limit = ((INSIDE_FRACTION * of as f64) as usize).max(INSIDE_MIN);
            if n > limit {
                out.push(format!(
                    "{n} of {of} pixels in the {name}'s box differ (limit {limit})"
                ));
            }
        }
        out
    }

    /// Whether the whole-image bound alone (0.5% of all pixels, what these tests used
    /// before regions) would pass the frame.
    pub fn passes_whole_image_bound(&self) -> bool {
        let all = self.outside.1 + self.inside.iter().map(|r| r.2).sum::<usize>();
        self.total as f64 <= OUTSIDE_FRACTION * all as f64
    }
}

/// Compares RGB8 images of `w` x `h` (boxes may overlap; a pixel counts in each box that holds
/// it). Pixels in no box are "outside".
pub fn compare(golden: &[u8], got: &[u8], w: u32, regions: &[Region]) -> Comparison {
    let mut c = Comparison {
        outside: (0, 0),
        inside: regions.iter().map(|r| (r.name, 0, r.area())).collect(),
        total: 0,
    };
    for (i, (p, q)) in golden.chunks(3).zip(got.chunks(3)).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let differs = p.iter().zip(q).any(|(a, b)| a.abs_diff(*b) > TOL);
        c.total += usize::from(differs);
        let mut in_any = false;
        for (r, slot) in regions.iter().zip(c.inside.iter_mut()) {
            if r.contains(x, y) {
                in_any = true;
                slot.1 += usize::from(differs);
            }
        }
        if !in_any {
            c.outside.0 += usize::from(differs);
            c.outside.1 += 1;
        }
    }
    c
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// Compares `f` with `tests/golden/<name>` (or writes it there with `FOLLOWBOT_BLESS=1`).
pub fn compare_with_golden(name: &str, f: &Frame, regions: &[Region]) -> Comparison {
    let path = golden_path(name);
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with FOLLOWBOT_BLESS=1)", path.display()))
        .to_rgb8();
    assert_eq!((img.width(), img.height()), (f.width(), f.height()));
    compare(img.as_raw(), &f.rgb, f.width(), regions)
}

/// Checks `f` against its golden image by region, or blesses it with `FOLLOWBOT_BLESS=1`.
pub fn golden(name: &str, f: &Frame, regions: &[Region]) {
    let path = golden_path(name);
    if std::env::var("FOLLOWBOT_BLESS").is_ok_and(|v| v == "1") {
        let png = frames::encode_rgb(&f.rgb, f.width(), f.height(), &path).unwrap();
        std::fs::write(&path, png).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let c = compare_with_golden(name, f, regions);
    eprintln!("{name}: {c:?} (regions {regions:?})");
    let failures = c.failures();
    if !failures.is_empty() {
        let bad = std::env::temp_dir().join(format!("followbot-{name}"));
        let _ = std::fs::write(
            &bad,
            frames::encode_rgb(&f.rgb, f.width(), f.height(), &bad).unwrap(),
        );
        panic!("{name}: {}; got {}", failures.join("; "), bad.display());
    }
}
