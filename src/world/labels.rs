//! Per-pixel person ids for a camera image (issue 16, `render --labels`): which person each
//! pixel shows, from geometry, never from the image. Each person is the shapes the renderer
//! draws (legs and shirt as upright cylinders, the head a sphere: [`BodyParts`]); obstacles
//! and the floor hide what lies behind them. 0 is nobody.

use rapier3d::prelude::*;

use super::{BodyParts, GROUP_OBSTACLE, World};
use crate::types::Intrinsics;

/// A person's drawn shapes in world coordinates.
struct Drawn {
    id: u16,
    x: f64,
    y: f64,
    parts: BodyParts,
}

/// The label image of the camera at `cam` (world pose, looking along +x) with intrinsics `k`:
/// `width * height` ids, row 0 at the top; ids above 65535 are clipped to 65535.
pub fn label_image(world: &World, cam: &Pose, k: &Intrinsics) -> Vec<u16> {
    let (w, h) = (k.width as usize, k.height as usize);
    let mut out = vec![0u16; w * h];
    let people: Vec<Drawn> = world
        .people
        .iter()
        .map(|p| {
            let (x, y) = p.position();
            Drawn {
                id: p.id.min(u16::MAX as u32) as u16,
                x,
                y,
                parts: BodyParts::of(&p.def),
            }
        })
        .collect();
    if people.is_empty() {
        return out;
    }
    let qp = world.query_pipeline(QueryFilter::default().groups(InteractionGroups::new(
        Group::ALL,
        GROUP_OBSTACLE,
        InteractionTestMode::And,
    )));
    let eye = cam.translation;
    let o = (eye.x as f64, eye.y as f64, eye.z as f64);
    for v in 0..h {
        for u in 0..w {
            let (left, up) = k.slopes(u as f64 + 0.5, v as f64 + 0.5);
            let d = cam.rotation * Vector::new(1.0, left as Real, up as Real).normalize();
            let dir = (d.x as f64, d.y as f64, d.z as f64);
            let mut best = if dir.2 < -1e-9 {
                -o.2 / dir.2
            } else {
                f64::INFINITY
            };
            let mut id = 0u16;
            for p in &people {
                if let Some(t) = hit_person(o, dir, p)
                    && t < best
                {
                    best = t;
                    id = p.id;
                }
            }
            if id != 0 {
                let ray = Ray::new(eye, d);
                if super::rays::cast_nearest(&qp, &ray, best as Real).is_some() {
                    id = 0;
                }
            }
            out[v * w + u] = id;
        }
    }
    out
}

/// The nearest entry of the ray `o + t dir` into a person's legs, shirt or head.
fn hit_person(o: (f64, f64, f64), dir: (f64, f64, f64), p: &Drawn) -> Option<f64> {
    let b = &p.parts;
    let legs = upright(o, dir, (p.x, p.y), b.legs_radius, b.legs);
    let shirt = upright(o, dir, (p.x, p.y), b.shirt_radius, b.shirt);
    let head = sphere(o, dir, (p.x, p.y, b.head_z), b.head_radius);
    [legs, shirt, head].into_iter().flatten().reduce(f64::min)
}

/// Entry of a ray into an upright closed cylinder of radius `r` about (cx, cy) spanning `z`.
fn upright(
    o: (f64, f64, f64),
    d: (f64, f64, f64),
    c: (f64, f64),
    r: f64,
    (z0, z1): (f64, f64),
) -> Option<f64> {
    let (ox, oy) = (o.0 - c.0, o.1 - c.1);
    let a = d.0 * d.0 + d.1 * d.1;
    let mut best: Option<f64> = None;
    if a > 1e-12 {
        let bq = ox * d.0 + oy * d.1;
        let cq = ox * ox + oy * oy - r * r;
        let disc = bq * bq - a * cq;
        if disc >= 0.0 {
            let t = (-bq - disc.sqrt()) / a;
            let z = o.2 + t * d.2;
            if t > 0.0 && (z0..=z1).contains(&z) {
                best = Some(t);
            }
        }
    }
    // The caps.
    if d.2.abs() > 1e-12 {
        for zc in [z0, z1] {
            let t = (zc - o.2) / d.2;
            if t > 0.0 {
                let (x, y) = (ox + t * d.0, oy + t * d.1);
                if x * x + y * y <= r * r && best.is_none_or(|b| t < b) {
                    best = Some(t);
                }
            }
        }
    }
    best
}

/// Entry of a ray (unit direction) into a sphere.
fn sphere(o: (f64, f64, f64), d: (f64, f64, f64), c: (f64, f64, f64), r: f64) -> Option<f64> {
    let (ox, oy, oz) = (o.0 - c.0, o.1 - c.1, o.2 - c.2);
    let b = ox * d.0 + oy * d.1 + oz * d.2;
    let cq = ox * ox + oy * oy + oz * oz - r * r;
    let disc = b * b - cq;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then_some(t)
}
