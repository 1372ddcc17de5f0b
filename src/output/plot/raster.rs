//! Anti-aliased drawing on an `RgbImage`: shapes given as signed distance functions in pixel
//! coordinates, thick polylines through a coverage mask, all clipped to a rectangle.
//!
//! Pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5). Coverage of a
//! pixel is `clamp(0.5 - sd, 0, 1)` for a signed distance `sd` (px, negative inside): a
//! one-pixel linear ramp across the edge.

use image::{Rgb, RgbImage};

use crate::geom::hypot_under;

/// An axis-aligned pixel rectangle, `x0..x1` by `y0..y1` (exclusive ends).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// Left column.
    pub x0: i64,
    /// Top row.
    pub y0: i64,
    /// One past the right column.
    pub x1: i64,
    /// One past the bottom row.
    pub y1: i64,
}

impl Rect {
    /// The rectangle from its left, top, width and height.
    pub fn new(x: i64, y: i64, w: i64, h: i64) -> Self {
        Self {
            x0: x,
            y0: y,
            x1: x + w.max(0),
            y1: y + h.max(0),
        }
    }
    /// Width, px.
    pub fn w(&self) -> i64 {
        self.x1 - self.x0
    }
    /// Height, px.
    pub fn h(&self) -> i64 {
        self.y1 - self.y0
    }
    /// True when `(x, y)` is inside.
    pub fn contains(&self, x: i64, y: i64) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }
    /// The part of this rectangle inside `other` (possibly empty).
    pub fn intersect(&self, other: &Rect) -> Rect {
        let x0 = self.x0.max(other.x0);
        let y0 = self.y0.max(other.y0);
        Rect {
            x0,
            y0,
            x1: self.x1.min(other.x1).max(x0),
            y1: self.y1.min(other.y1).max(y0),
        }
    }
    /// The pixels touched by the floating-point box `[x0, x1] x [y0, y1]`, grown by `pad`,
    /// clipped to `self`. Non-finite or huge boxes clip safely.
    pub fn clip_box(&self, x0: f64, y0: f64, x1: f64, y1: f64, pad: f64) -> Rect {
        let lo = |v: f64, min: i64, max: i64| -> i64 {
            if v.is_nan() {
                min
            } else {
                ((v - pad).floor().clamp(min as f64, max as f64)) as i64
            }
        };
        let hi = |v: f64, min: i64, max: i64| -> i64 {
            if v.is_nan() {
                max
            } else {
                ((v + pad).ceil().clamp(min as f64, max as f64)) as i64
            }
        };
        let r = Rect {
            x0: lo(x0, self.x0, self.x1),
            y0: lo(y0, self.y0, self.y1),
            x1: hi(x1, self.x0, self.x1),
            y1: hi(y1, self.y0, self.y1),
        };
        r.intersect(self)
    }
}

/// Distance from `(px, py)` to the segment `a`-`b`, px.
pub fn seg_dist(px: f64, py: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (ex, ey) = seg_offset(px, py, a, b);
    ex.hypot(ey)
}

/// The offset from the nearest point of segment a-b to (px, py): its length is
/// [`seg_dist`].
fn seg_offset(px: f64, py: f64, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (px - a.0 - t * dx, py - a.1 - t * dy)
}

/// Signed distance to a convex polygon (either winding), px: exact near the edges, an
/// underestimate outside the corners, which is all the anti-aliasing needs.
pub fn convex_sd(px: f64, py: f64, poly: &[(f64, f64)]) -> f64 {
    let n = poly.len();
    let area2: f64 = (0..n)
        .map(|i| poly[i].0 * poly[(i + 1) % n].1 - poly[(i + 1) % n].0 * poly[i].1)
        .sum();
    // With a positive area the inside lies left of each edge, where the cross product below is negative.
    let sign = if area2 >= 0.0 { 1.0 } else { -1.0 };
    let mut sd = f64::NEG_INFINITY;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (b.0 - a.0, b.1 - a.1);
        let len = ex.hypot(ey);
        if len > 0.0 {
            sd = sd.max(sign * ((px - a.0) * ey - (py - a.1) * ex) / len);
        }
    }
    sd
}

/// Blends `c` over the pixel at `(x, y)` with weight `a` in 0..1; outside the image, nothing.
pub fn blend(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>, a: f64) {
    if a <= 0.0 || x < 0 || y < 0 || x >= i64::from(img.width()) || y >= i64::from(img.height()) {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    if a >= 1.0 {
        *p = c;
        return;
    }
    for k in 0..3 {
        p.0[k] = (f64::from(p.0[k]) * (1.0 - a) + f64::from(c.0[k]) * a).round() as u8;
    }
}

/// Fills the pixels of `area` where the signed distance `sd(px, py)` is negative, anti-aliased.
pub fn fill_sdf(img: &mut RgbImage, area: Rect, c: Rgb<u8>, sd: impl Fn(f64, f64) -> f64) {
    for y in area.y0..area.y1 {
        for x in area.x0..area.x1 {
            let d = sd(x as f64 + 0.5, y as f64 + 0.5);
            if d.is_finite() {
                blend(img, x, y, c, (0.5 - d).clamp(0.0, 1.0));
            }
        }
    }
}

/// Strokes the zero set of `sd` with a line `width` px wide, anti-aliased.
pub fn stroke_sdf(
    img: &mut RgbImage,
    area: Rect,
    c: Rgb<u8>,
    width: f64,
    sd: impl Fn(f64, f64) -> f64,
) {
    fill_sdf(img, area, c, |x, y| sd(x, y).abs() - width / 2.0);
}

/// Fills a solid rectangle (no anti-aliasing), clipped to the image.
pub fn fill_rect(img: &mut RgbImage, r: Rect, c: Rgb<u8>) {
    let r = r.intersect(&Rect::new(
        0,
        0,
        i64::from(img.width()),
        i64::from(img.height()),
    ));
    for y in r.y0..r.y1 {
        for x in r.x0..r.x1 {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}

/// Draws the one-pixel outline of a rectangle.
pub fn outline_rect(img: &mut RgbImage, r: Rect, c: Rgb<u8>) {
    fill_rect(img, Rect::new(r.x0, r.y0, r.w(), 1), c);
    fill_rect(img, Rect::new(r.x0, r.y1 - 1, r.w(), 1), c);
    fill_rect(img, Rect::new(r.x0, r.y0, 1, r.h()), c);
    fill_rect(img, Rect::new(r.x1 - 1, r.y0, 1, r.h()), c);
}

/// A coverage buffer over a clip rectangle, so that a polyline of many short segments is
/// blended once: blending each segment would darken the anti-aliased fringe at every joint.
pub struct Mask {
    clip: Rect,
    cov: Vec<f32>,
}

impl Mask {
    /// An empty mask over `clip`.
    pub fn new(clip: Rect) -> Self {
        let n = (clip.w().max(0) * clip.h().max(0)) as usize;
        Self {
            clip,
            cov: vec![0.0; n],
        }
    }

    /// Adds a segment of half-width `hw` px: pixels within `hw` are covered fully, then the
    /// coverage falls off over one pixel.
    pub fn segment(&mut self, a: (f64, f64), b: (f64, f64), hw: f64) {
        let reach = hw + 1.0;
        let Some((a, b)) = clip_segment(a, b, &self.clip, reach + 2.0) else {
            return;
        };
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        // Walk the major axis; at each step cover the band across it. The band is at most
        // reach * sqrt(2) tall for slopes up to 1, plus the round caps.
        let band = (1.5 * reach).ceil() as i64 + 1;
        let steep = dy.abs() > dx.abs();
        let (u0, u1) = if steep {
            (a.1.min(b.1), a.1.max(b.1))
        } else {
            (a.0.min(b.0), a.0.max(b.0))
        };
        let (lo, hi) = ((u0 - reach).floor() as i64, (u1 + reach).ceil() as i64);
        for u in lo..=hi {
            let uc = u as f64 + 0.5;
            let t = if steep {
                if dy != 0.0 {
                    ((uc - a.1) / dy).clamp(0.0, 1.0)
                } else {
                    0.0
                }
            } else if dx != 0.0 {
                ((uc - a.0) / dx).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let vc = if steep { a.0 + t * dx } else { a.1 + t * dy };
            let vi = vc.floor() as i64;
            for v in (vi - band)..=(vi + band) {
                let (x, y) = if steep { (v, u) } else { (u, v) };
                if !self.clip.contains(x, y) {
                    continue;
                }
                let i = ((y - self.clip.y0) * self.clip.w() + (x - self.clip.x0)) as usize;
                // Covered already, or at least `reach` off (no coverage): nothing to add, and
                // no square root taken to find it out.
                let (ex, ey) = seg_offset(x as f64 + 0.5, y as f64 + 0.5, a, b);
                if self.cov[i] >= 1.0 || !hypot_under(ex, ey, reach) {
                    continue;
                }
                let c = (reach - ex.hypot(ey)).clamp(0.0, 1.0) as f32;
                if c > self.cov[i] {
                    self.cov[i] = c;
                }
            }
        }
    }

    /// Blends `c` onto `img` by the coverage, and clears the mask.
    pub fn composite(&mut self, img: &mut RgbImage, c: Rgb<u8>) {
        let w = self.clip.w();
        for (i, cov) in self.cov.iter_mut().enumerate() {
            if *cov > 0.0 {
                let (x, y) = (self.clip.x0 + i as i64 % w, self.clip.y0 + i as i64 / w);
                blend(img, x, y, c, f64::from(*cov));
                *cov = 0.0;
            }
        }
    }
}

/// Liang-Barsky: the part of segment `a`-`b` inside `clip` grown by `pad`, or `None`.
/// Keeps huge or far-off coordinates from turning into long pixel loops.
pub fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    clip: &Rect,
    pad: f64,
) -> Option<((f64, f64), (f64, f64))> {
    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
        return None;
    }
    let (xmin, xmax) = (clip.x0 as f64 - pad, clip.x1 as f64 + pad);
    let (ymin, ymax) = (clip.y0 as f64 - pad, clip.y1 as f64 + pad);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if !(dx.is_finite() && dy.is_finite()) {
        return None;
    }
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - xmin),
        (dx, xmax - a.0),
        (-dy, a.1 - ymin),
        (dy, ymax - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    // Far-off ends lose precision in a + t * d: clamp, so that a bad end cannot make a long loop.
    let at = |t: f64| {
        (
            (a.0 + t * dx).clamp(xmin, xmax),
            (a.1 + t * dy).clamp(ymin, ymax),
        )
    };
    (t0 <= t1).then(|| (at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_and_drops_outside() {
        let r = Rect::new(0, 0, 10, 10);
        assert!(clip_segment((-50.0, 5.0), (-40.0, 5.0), &r, 1.0).is_none());
        let (a, b) = clip_segment((-1e12, 5.0), (1e12, 5.0), &r, 1.0).expect("crosses");
        assert!(
            (a.0 + 1.0).abs() < 1e-3 && (b.0 - 11.0).abs() < 1e-3,
            "{a:?} {b:?}"
        );
        // At 1e300 the ends are imprecise, but they stay in the padded rectangle.
        let (a, b) = clip_segment((-1e300, 5.0), (1e300, 7.0), &r, 1.0).expect("crosses");
        for p in [a, b] {
            assert!(
                (-1.0..=11.0).contains(&p.0) && (-1.0..=11.0).contains(&p.1),
                "{p:?}"
            );
        }
        assert!(clip_segment((f64::NAN, 0.0), (1.0, 1.0), &r, 1.0).is_none());
    }

    #[test]
    fn mask_covers_the_segment_core() {
        let clip = Rect::new(0, 0, 20, 20);
        let mut img = RgbImage::from_pixel(20, 20, Rgb([255, 255, 255]));
        let mut m = Mask::new(clip);
        m.segment((2.0, 2.0), (17.0, 13.0), 1.0);
        m.composite(&mut img, Rgb([0, 0, 0]));
        assert_eq!(img.get_pixel(2, 2).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(9, 7).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(2, 15).0, [255, 255, 255]);
    }
}
