//! People a robot-camera frame may leave out when only the red detector will see it
//! (issue 16).
//!
//! The detector ([`crate::vision`]) keeps the pixels that pass its rule (red at least
//! `r_min`, green and blue at most `g_max` and `b_max`, 8-bit sRGB as stored) and measures
//! each blob over its own pixels only: their colour, their depth, their columns. A part whose
//! colour cannot pass the rule under any of the frame's lighting ([`RedCull::never_red`]) and
//! whose image shares pixels with nothing that can unless it lies wholly behind it
//! ([`RedCull::clear_of`]) changes none of those. Left out, a pixel it covered shows what lay
//! behind it there: the sky, something that cannot pass, or something that can, whose image
//! then shares that pixel and which therefore lies wholly in front of it, so it was not there
//! to be covered. A pixel that passes shows something that can, in front of it wherever both
//! are. So a frame
//! read by the detector alone, written nowhere (no PNG, no recording, no window), leaves out
//! every person all of whose parts are so, and the detection is the same to the bit. In a
//! crowd in no red most bystanders are such people; the frame then costs the rasteriser only
//! what lies round the red shirts.
//!
//! Both tests are conservative. Colours: the three bounds a lit colour's channels keep
//! (Gouraud colours between a face's corners, ray-cast ones per pixel, all within what the
//! light's least and greatest factor give, the sRGB encoding rising with both) must miss the
//! rule by [`LEVEL_MARGIN`] levels, for the GPU's arithmetic. Images: the rectangles round
//! the projected bounding boxes, grown by [`PIXEL_MARGIN`] pixels. Depths: along the optical
//! axis, a box's nearest and farthest corners (every drawn point of a part lies in its box;
//! a far part drawn at a constant depth is drawn nearer, never farther), apart by
//! [`DEPTH_MARGIN`] and [`DEPTH_MARGIN_PER_M`].

use glam::{Mat4, Vec3};

use super::light::{AMBIENT, DIFFUSE, srgb};
use super::rounds::BoxImage;
use crate::scene::VisionDef;

/// Levels of 255 by which a colour's bounds must miss the rule.
pub const LEVEL_MARGIN: f64 = 2.0;

/// Pixels by which every rectangle is grown before the overlap test.
pub const PIXEL_MARGIN: f32 = 2.0;

/// A box lies wholly behind another when its nearest corner is farther than the other's
/// farthest by this, m, plus [`DEPTH_MARGIN_PER_M`] of that depth (far beyond the depth
/// buffer's resolution at any distance the camera draws).
pub const DEPTH_MARGIN: f32 = 0.02;

/// See [`DEPTH_MARGIN`]: per metre of depth.
pub const DEPTH_MARGIN_PER_M: f32 = 0.02;

/// The detector's rule and this frame's rectangles round what can pass it.
#[derive(Debug, Clone)]
pub struct RedCull {
    r_min: f64,
    g_max: f64,
    b_max: f64,
    /// Rectangles (least x, least y, greatest x, greatest y; normalised device coordinates,
    /// grown by the margin) round everything drawn that can pass the rule, each with its
    /// farthest depth along the optical axis, m.
    rects: Vec<([f32; 4], f32)>,
    /// The margin in normalised device coordinates, x and y.
    margin: [f32; 2],
    /// People left out of the last frame.
    pub left_out: u32,
    /// Per person (world order), their colours and whether none of them can pass.
    memo: Vec<Option<([[u32; 3]; 3], bool)>>,
}

impl RedCull {
    /// The rule of `vision`, for frames of `width` x `height` pixels.
    pub fn new(vision: &VisionDef, width: u32, height: u32) -> RedCull {
        RedCull {
            r_min: f64::from(vision.r_min),
            g_max: f64::from(vision.g_max),
            b_max: f64::from(vision.b_max),
            rects: Vec::new(),
            margin: [
                2.0 * PIXEL_MARGIN / width.max(1) as f32,
                2.0 * PIXEL_MARGIN / height.max(1) as f32,
            ],
            left_out: 0,
            memo: Vec::new(),
        }
    }

    /// True when no pixel of a surface of linear colour `c` can pass the rule: lit by a
    /// factor from [`AMBIENT`] to `AMBIENT + DIFFUSE`, encoded to sRGB and stored in 8 bits,
    /// its red stays [`LEVEL_MARGIN`] levels below `r_min`, or its green or blue that far
    /// above `g_max` or `b_max`.
    pub fn never_red(&self, c: [f32; 3]) -> bool {
        let at = |v: f32, k: f32| f64::from(v) * f64::from(k);
        let (lo, hi) = (AMBIENT, AMBIENT + DIFFUSE);
        self.misses(at(c[0], hi), at(c[1], lo), at(c[2], lo))
    }

    /// True when an unlit colour (linear `c`, as the sky is cleared to) cannot pass the rule,
    /// by [`LEVEL_MARGIN`] levels.
    pub fn never_red_unlit(&self, c: [f64; 3]) -> bool {
        self.misses(c[0], c[1], c[2])
    }

    /// True when a linear red of at most `r` or a green or blue of at least `g` or `b`,
    /// encoded and stored in 8 bits, misses the rule by [`LEVEL_MARGIN`] levels.
    fn misses(&self, r: f64, g: f64, b: f64) -> bool {
        let level = |v: f64| 255.0 * srgb(v.clamp(0.0, 1.0));
        level(r) < self.r_min - LEVEL_MARGIN
            || level(g) > self.g_max + LEVEL_MARGIN
            || level(b) > self.b_max + LEVEL_MARGIN
    }

    /// [`RedCull::never_red`] of all three of person `i`'s colours (legs, shirt, head),
    /// remembered while they stay the same.
    pub fn person_never_red(&mut self, i: usize, colors: [[f32; 3]; 3]) -> bool {
        let key = colors.map(|c| c.map(f32::to_bits));
        if self.memo.len() <= i {
            self.memo.resize(i + 1, None);
        }
        if let Some((k, v)) = self.memo[i]
            && k == key
        {
            return v;
        }
        let v = colors.iter().all(|&c| self.never_red(c));
        self.memo[i] = Some((key, v));
        v
    }

    /// Forgets the last frame's rectangles.
    pub fn clear(&mut self) {
        self.rects.clear();
        self.left_out = 0;
    }

    /// Adds the image under `m` (projection times view; `view` is the view alone) of the box
    /// from `min` to `max` as something that can pass the rule; a box with no part in front
    /// of the eye adds nothing.
    pub fn push_box(&mut self, m: &Mat4, view: &Mat4, min: Vec3, max: Vec3) {
        if let Some(img) = BoxImage::of(m, min, max) {
            let r = self.grown(&img);
            let (_, far) = depths(view, min, max);
            self.rects.push((r, far));
        }
    }

    /// Adds the whole view, at every depth, as something that can pass the rule.
    pub fn push_everywhere(&mut self) {
        self.rects.push((
            [
                f32::NEG_INFINITY,
                f32::NEG_INFINITY,
                f32::INFINITY,
                f32::INFINITY,
            ],
            f32::INFINITY,
        ));
    }

    /// True when the image under `m` (projection times view; `view` the view alone) of the
    /// box from `min` to `max` shares pixels (with the margins) only with things added this
    /// frame that lie wholly in front of it. A box with no part in front of the eye has no
    /// image and is clear.
    pub fn clear_of(&self, m: &Mat4, view: &Mat4, min: Vec3, max: Vec3) -> bool {
        let Some(img) = BoxImage::of(m, min, max) else {
            return true;
        };
        let a = self.grown(&img);
        let (near, _) = depths(view, min, max);
        // NaN corners or depths fail every comparison below and so count as in the way.
        self.rects.iter().all(|(b, far)| {
            let apart = a[2] < b[0] || b[2] < a[0] || a[3] < b[1] || b[3] < a[1];
            apart || near > far + DEPTH_MARGIN + DEPTH_MARGIN_PER_M * far.abs()
        })
    }

    fn grown(&self, img: &BoxImage) -> [f32; 4] {
        [
            img.lo.x - self.margin[0],
            img.lo.y - self.margin[1],
            img.hi.x + self.margin[0],
            img.hi.y + self.margin[1],
        ]
    }
}

/// The nearest and farthest depths along the optical axis (view z pointing backward) of the
/// corners of the box from `min` to `max`, m.
fn depths(view: &Mat4, min: Vec3, max: Vec3) -> (f32, f32) {
    let (mut near, mut far) = (f32::INFINITY, f32::NEG_INFINITY);
    for i in 0..8 {
        let pick = |bit: usize, a: f32, b: f32| if i & bit == 0 { a } else { b };
        let c = Vec3::new(
            pick(1, min.x, max.x),
            pick(2, min.y, max.y),
            pick(4, min.z, max.z),
        );
        let d = -view.transform_point3(c).z;
        near = near.min(d);
        far = far.max(d);
    }
    (near, far)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> RedCull {
        RedCull::new(&VisionDef::default(), 320, 240)
    }

    #[test]
    fn red_shirts_can_pass_and_the_crowds_colours_cannot() {
        let r = rule();
        // The default target's shirt and a red look-alike's.
        assert!(!r.never_red([0.8, 0.05, 0.05]));
        assert!(!r.never_red([0.9, 0.1, 0.1]));
        // Blue, green, grey, white: the rule's green or blue bound is passed at the least
        // light; black never gets red enough.
        assert!(r.never_red([0.1, 0.2, 0.8]));
        assert!(r.never_red([0.1, 0.7, 0.2]));
        assert!(r.never_red([0.5, 0.5, 0.5]));
        assert!(r.never_red([1.0, 1.0, 1.0]));
        assert!(r.never_red([0.02, 0.02, 0.02]));
        // The sky the frames are cleared to; a red one would pass.
        assert!(r.never_red_unlit(crate::render::light::SKY));
        assert!(!r.never_red_unlit([0.8, 0.02, 0.02]));
    }

    #[test]
    fn never_red_colours_fail_the_rule_at_every_light_and_between() {
        // Against the rule itself: colours on a grid, each lit at 200 factors across the
        // light's span and at every mix of two of them (as Gouraud shading mixes a face's
        // corners), encoded and rounded as an 8-bit target stores them. A colour said never
        // to pass must fail everywhere; some of the grid must pass somewhere, or the check
        // would prove nothing.
        let r = rule();
        let def = VisionDef::default();
        let store = |v: f64| (255.0 * srgb(v.clamp(0.0, 1.0))).round();
        let passes = |c: [f32; 3], k: f64| {
            store(f64::from(c[0]) * k) >= f64::from(def.r_min)
                && store(f64::from(c[1]) * k) <= f64::from(def.g_max)
                && store(f64::from(c[2]) * k) <= f64::from(def.b_max)
        };
        let (lo, hi) = (f64::from(AMBIENT), f64::from(AMBIENT + DIFFUSE));
        let lights: Vec<f64> = (0..200)
            .map(|i| lo + (hi - lo) * i as f64 / 199.0)
            .collect();
        let (mut never, mut can) = (0, 0);
        let steps = 24;
        for ri in 0..=steps {
            for gi in 0..=steps {
                for bi in 0..=steps {
                    let c = [ri, gi, bi].map(|v| v as f32 / steps as f32);
                    if r.never_red(c) {
                        never += 1;
                        for &k in &lights {
                            assert!(!passes(c, k), "{c:?} passes at light {k}");
                        }
                        // Mixes of the stored colours at two lights.
                        for (i, &k0) in lights.iter().enumerate().step_by(9) {
                            for &k1 in lights[i..].iter().step_by(9) {
                                for t in [0.25, 0.5, 0.75] {
                                    let mix = |ch: usize| {
                                        let a = store(f64::from(c[ch]) * k0);
                                        let b = store(f64::from(c[ch]) * k1);
                                        (a + (b - a) * t).round()
                                    };
                                    assert!(
                                        !(mix(0) >= f64::from(def.r_min)
                                            && mix(1) <= f64::from(def.g_max)
                                            && mix(2) <= f64::from(def.b_max)),
                                        "{c:?} passes mixed between {k0} and {k1}"
                                    );
                                }
                            }
                        }
                    } else if lights.iter().any(|&k| passes(c, k)) {
                        can += 1;
                    }
                }
            }
        }
        assert!(never > 10_000, "{never} colours never red");
        assert!(can > 100, "{can} colours pass somewhere");
    }

    #[test]
    fn rectangles_overlap_with_their_margins_unless_wholly_behind() {
        let mut r = rule();
        // Under this projection a box's image is its own x and y, its depth -z (in front for
        // z in -1..0); under this view depth is -z too.
        let m = Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0));
        let view = Mat4::IDENTITY;
        let b = |x0: f32, y0: f32, x1: f32, y1: f32, z0: f32, z1: f32| {
            (Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1))
        };
        // Depths 0.4 to 0.5 m.
        let (lo, hi) = b(-0.5, -0.5, 0.0, 0.0, -0.5, -0.4);
        r.push_box(&m, &view, lo, hi);
        // Overlapping and nearer, at the same depths, or only a little farther: in the way.
        for (z0, z1) in [(-0.3, -0.2), (-0.5, -0.4), (-0.53, -0.52)] {
            let (lo, hi) = b(-0.1, -0.1, 0.3, 0.3, z0, z1);
            assert!(!r.clear_of(&m, &view, lo, hi), "{z0} {z1}");
        }
        // Wholly behind by more than the margins (0.5 + 0.02 + 0.01): clear.
        let (lo, hi) = b(-0.1, -0.1, 0.3, 0.3, -0.6, -0.54);
        assert!(r.clear_of(&m, &view, lo, hi));
        // 2 px of 320 is 0.0125 in x: clear beyond both margins, not within them.
        let (lo, hi) = b(0.03, -0.5, 0.3, 0.0, -0.3, -0.2);
        assert!(r.clear_of(&m, &view, lo, hi));
        let (lo, hi) = b(0.02, -0.5, 0.3, 0.0, -0.3, -0.2);
        assert!(!r.clear_of(&m, &view, lo, hi));
        // The whole view at every depth is in the way of everything.
        r.push_everywhere();
        let (lo, hi) = b(0.5, 0.5, 0.6, 0.6, -0.9, -0.8);
        assert!(!r.clear_of(&m, &view, lo, hi));
        r.clear();
        let (lo, hi) = b(-0.1, -0.1, 0.3, 0.3, -0.3, -0.2);
        assert!(r.clear_of(&m, &view, lo, hi));
    }
}
