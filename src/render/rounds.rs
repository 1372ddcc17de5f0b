//! Far people's rectangles, and which far people may take the early depth test.
//!
//! A far person's parts are ray-cast ([`Round`], the shader's `vs_round`): each is drawn as a
//! screen-aligned rectangle round the image of its bounding box, and each fragment casts its
//! pixel's ray against the true shape. Writing the hit's own depth from the shader makes the
//! rasteriser test depth after shading, so every pixel of every rectangle is shaded, hidden or
//! not; in a crowd most of them are hidden (behind nearer people, obstacles, each other) and
//! their shading was most of a frame's cost on llvmpipe (issue 16).
//!
//! So a person is drawn with the early depth test where that gives the same image: the
//! rectangle is drawn at a constant depth, a hair nearer than the person's box, and the depth
//! test runs before the shader. Against anything whose image shares a pixel with the person's
//! and lies wholly nearer or wholly farther in depth, the constant depth orders the two as the
//! true depths would. Where the depths overlap, what stands on the floor is ordered by its
//! floor plan: a vertical plane separates two disjoint outlines (a person's disc, anything
//! else's box), and a ray from the eye that meets both meets first the one on the eye's side.
//! The one in front may take the early test (its constant depth is no farther than any point
//! of it, so it passes wherever it is hit); the one behind may only if the one in front is a
//! far person drawn early with constant depths all nearer than its own (behind anything
//! drawn with its true depth, or where no plane separates the two, it writes its depth). The
//! floor needs no test: the people stand on it, and a ray that meets a part meets the floor,
//! if at all, farther on (the shader leaves the last millimetre above the floor to the floor,
//! where the two depths differ by rounding only). Within one person the three parts (legs, shirt, head) are stacked in
//! height without overlapping, and a ray that meets two of them meets first the one whose
//! heights are nearer the eye's: their constant depths are ranked so. Everyone else is drawn
//! exactly, as before; `tests/people.rs` compares the two ways' frames to the bit.

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::scene::Rgb;

/// A rectangle's margin beyond its box's image, in normalised device coordinates (a tenth of a
/// pixel at 640 px across): pixel centres on the image's edge are shaded, never lost.
pub const ROUND_MARGIN: f32 = 3e-4;

/// How far beyond a rectangle two images count as sharing a pixel, in pixels: more than the
/// rasteriser's sub-pixel snapping and the rounding of the images' corners.
const SHARED_PX: f32 = 0.05;

/// One of a person's round parts, an upright cylinder or a sphere, drawn exactly: the shader's
/// `vs_round` draws a screen-aligned rectangle round the image of its bounding box
/// ([`FarPeople::arrange`] sets it) and each fragment ray-casts the shape.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Round {
    /// Centre (world frame, m) and radius (m).
    pub center: [f32; 4],
    /// Half height (m; a sphere's is its radius), 1 for a sphere or 0 for a cylinder, 1 for a
    /// cylinder drawn without its top cap ([`Round::under`]), unused.
    pub params: [f32; 4],
    /// Linear RGB, and 1 (unused).
    pub color: [f32; 4],
    /// The rectangle drawn: least x, least y, greatest x, greatest y, normalised device
    /// coordinates.
    pub rect: [f32; 4],
    /// The rectangle's depth (0 at the near plane, 1 at the far); the depth of the plane on
    /// which its rays' world points are taken (the box's nearest); unused, unused.
    pub depth: [f32; 4],
}

impl Round {
    /// An upright cylinder on (x, y) from z0 to z1 (m) of radius `r` (m).
    pub fn cylinder(x: f32, y: f32, (z0, z1): (f64, f64), r: f64, color: Rgb) -> Round {
        let (z0, z1) = (z0 as f32, z1 as f32);
        Round {
            center: [x, y, (z0 + z1) / 2.0, r as f32],
            params: [(z1 - z0) / 2.0, 0.0, 0.0, 0.0],
            color: [color[0], color[1], color[2], 1.0],
            rect: [0.0; 4],
            depth: [0.0; 4],
        }
    }

    /// The same cylinder without its top cap: for one whose top lies on the bottom of a wider
    /// cylinder (the legs under the shirt), whose cap a ray always meets first (at the same
    /// point, where the two would tie).
    pub fn under(mut self) -> Round {
        self.params[2] = 1.0;
        self
    }

    /// A sphere of radius `r` (m) centred on `c`.
    pub fn sphere(c: Vec3, r: f32, color: Rgb) -> Round {
        Round {
            center: [c.x, c.y, c.z, r],
            params: [r, 1.0, 0.0, 0.0],
            color: [color[0], color[1], color[2], 1.0],
            rect: [0.0; 4],
            depth: [0.0; 4],
        }
    }
}

/// The part of a box in front of the near plane as the view sees it: its extent in
/// normalised device coordinates (x and y, -1 to 1 across the view) and in depth (z, 0 at the
/// near plane, 1 at the far).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxImage {
    /// Least x, y and depth.
    pub lo: Vec3,
    /// Greatest x, y and depth.
    pub hi: Vec3,
}

impl BoxImage {
    /// The image under `m` (projection times view, wgpu clip space) of the axis-aligned box
    /// from `min` to `max`: the extent of its corners in front of the near plane and of the
    /// points where its edges cross that plane. `None` when no part of it is in front.
    pub fn of(m: &Mat4, min: Vec3, max: Vec3) -> Option<BoxImage> {
        let corner = |i: usize| {
            let pick = |bit: usize, a: f32, b: f32| if i & bit == 0 { a } else { b };
            *m * Vec4::new(
                pick(1, min.x, max.x),
                pick(2, min.y, max.y),
                pick(4, min.z, max.z),
                1.0,
            )
        };
        let clip: [Vec4; 8] = std::array::from_fn(corner);
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut take = |c: Vec4| {
            let ndc = c.truncate() / c.w;
            lo = lo.min(ndc);
            hi = hi.max(ndc);
        };
        for (i, &a) in clip.iter().enumerate() {
            if a.z >= 0.0 {
                take(a);
            }
            // Each edge once, from its corner with the bit clear.
            for bit in [1, 2, 4] {
                let b = clip[i | bit];
                if i & bit == 0 && (a.z >= 0.0) != (b.z >= 0.0) {
                    take(a + (b - a) * (a.z / (a.z - b.z)));
                }
            }
        }
        (lo.x <= hi.x).then_some(BoxImage { lo, hi })
    }

    /// The pixels whose centres lie within the image grown by `grow` pixels, as inclusive
    /// column and row ranges (rows from the top) of a `width` x `height` view; ranges may run
    /// past the view's edges.
    fn pixels(&self, width: f32, height: f32, grow: f32) -> Pixels {
        let (gx, gy) = (2.0 * grow / width, 2.0 * grow / height);
        let col = |x: f32| (x + 1.0) * 0.5 * width - 0.5;
        let row = |y: f32| (1.0 - y) * 0.5 * height - 0.5;
        let clamp = |v: f32| v.clamp(-1e9, 1e9) as i64;
        Pixels {
            u0: clamp(col(self.lo.x - gx).ceil()),
            u1: clamp(col(self.hi.x + gx).floor()),
            v0: clamp(row(self.hi.y + gy).ceil()),
            v1: clamp(row(self.lo.y - gy).floor()),
        }
    }

    fn union(self, o: BoxImage) -> BoxImage {
        BoxImage {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
}

/// Inclusive pixel ranges: columns `u0..=u1`, rows `v0..=v1`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pixels {
    u0: i64,
    u1: i64,
    v0: i64,
    v1: i64,
}

impl Pixels {
    fn share(&self, o: &Pixels) -> bool {
        self.u0 <= o.u1 && o.u0 <= self.u1 && self.v0 <= o.v1 && o.v0 <= self.v1
    }
}

/// Something drawn, for the test of who shares pixels at what depth.
#[derive(Debug, Clone, Copy)]
struct Item {
    /// Depth range (a far person's reaches a little nearer: see `arrange`).
    lo: f32,
    hi: f32,
    pixels: Pixels,
    /// The far person's index, or `None` for anything else.
    person: Option<u32>,
    /// Where it stands on the floor plan: everything drawn stands within the upright prism
    /// over it.
    plan: Plan,
}

/// The least gap between two floor-plan outlines for them to be ordered, m.
const PLAN_GAP: f32 = 1e-3;

/// A floor-plan outline (world frame, m).
#[derive(Debug, Clone, Copy)]
enum Plan {
    /// A disc: a person.
    Disc { c: Vec2, r: f32 },
    /// An axis-aligned rectangle: anything else's box.
    Rect { min: Vec2, max: Vec2 },
}

/// Which of two things standing on the floor a ray from the eye meets first, wherever it
/// meets both.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Order {
    /// The first named.
    First,
    /// The second named.
    Second,
    /// No ray meets both (the eye stands between them).
    Neither,
    /// Their outlines meet: no order holds for every ray.
    Unknown,
}

impl Plan {
    /// The order from the eye at `e` (floor plan) of `self` and `other`: a vertical plane
    /// separates two disjoint convex outlines, a ray crosses it once, and the one on the
    /// eye's side is met first.
    fn order(&self, other: &Plan, e: Vec2) -> Order {
        // A separating direction n, with self's extent along n ending at `a` and other's
        // starting at `b` (a < b): self is met first from an eye before a, other from one
        // past b; between, the eye stands in the gap and no ray meets both.
        let (n, a, b) = match (*self, *other) {
            (Plan::Disc { c, r }, Plan::Disc { c: d, r: q }) => {
                let Some(n) = (d - c).try_normalize() else {
                    return Order::Unknown;
                };
                (n, c.dot(n) + r, d.dot(n) - q)
            }
            (Plan::Disc { c, r }, Plan::Rect { min, max }) => {
                let Some(n) = (c.clamp(min, max) - c).try_normalize() else {
                    return Order::Unknown;
                };
                (n, c.dot(n) + r, c.clamp(min, max).dot(n))
            }
            (Plan::Rect { .. }, Plan::Disc { .. }) => {
                return match other.order(self, e) {
                    Order::First => Order::Second,
                    Order::Second => Order::First,
                    o => o,
                };
            }
            (Plan::Rect { .. }, Plan::Rect { .. }) => return Order::Unknown,
        };
        let at = e.dot(n);
        // Outlines closer than a millimetre: their hits along a ray could round either way.
        if a + PLAN_GAP >= b {
            Order::Unknown
        } else if at < a {
            Order::First
        } else if at > b {
            Order::Second
        } else {
            Order::Neither
        }
    }
}

/// A frame's far people, what else is drawn round them, and their parts arranged for the two
/// round pipelines: [`FarPeople::exact`] (depth from the shader) and [`FarPeople::early`]
/// (the early depth test at a constant depth). Buffers are kept from frame to frame.
#[derive(Debug, Default)]
pub struct FarPeople {
    /// Every far person's three parts: legs, shirt, head.
    parts: Vec<Round>,
    /// Per far person: left out of the frame (arranged with the others, so that theirs is
    /// the same arrangement, but not drawn).
    hidden: Vec<bool>,
    /// The boxes of everything else drawn (min, max corners, world frame).
    others: Vec<(Vec3, Vec3)>,
    items: Vec<Item>,
    active: Vec<usize>,
    /// Item pairs that share pixels at overlapping depths.
    pairs: Vec<(usize, usize)>,
    /// Each far person's nearest depth (its box's).
    nearest: Vec<f32>,
    /// (front person, back person) pairs where the back one is early only while the front
    /// one is.
    behind: Vec<(usize, usize)>,
    exact_person: Vec<bool>,
    exact: Vec<Round>,
    early: Vec<Round>,
    /// False: every far person drawn exactly (for comparing; the image is the same).
    pub early_allowed: bool,
}

impl FarPeople {
    /// Empty, with the early depth test allowed.
    pub fn new() -> FarPeople {
        FarPeople {
            early_allowed: true,
            ..FarPeople::default()
        }
    }

    /// Forgets the last frame's people and boxes.
    pub fn clear(&mut self) {
        self.parts.clear();
        self.hidden.clear();
        self.others.clear();
        self.exact.clear();
        self.early.clear();
    }

    /// Adds a far person's parts: legs, shirt, head.
    pub fn push_person(&mut self, parts: [Round; 3]) {
        self.parts.extend_from_slice(&parts);
        self.hidden.push(false);
    }

    /// Adds a far person who is arranged with the others but not drawn: the others are then
    /// arranged as with the person drawn ([`super::redcull`] leaves such people out).
    pub fn push_hidden_person(&mut self, parts: [Round; 3]) {
        self.parts.extend_from_slice(&parts);
        self.hidden.push(true);
    }

    /// Adds the box (world frame) of something else drawn: an obstacle, the robot, a meshed
    /// person.
    pub fn push_other(&mut self, min: Vec3, max: Vec3) {
        self.others.push((min, max));
    }

    /// Far people this frame.
    pub fn people(&self) -> usize {
        self.parts.len() / 3
    }

    /// Far people this frame who are drawn (not left out).
    pub fn drawn(&self) -> usize {
        self.hidden.iter().filter(|&&h| !h).count()
    }

    /// The parts to draw with depth from the shader, rectangles set.
    pub fn exact(&self) -> &[Round] {
        &self.exact
    }

    /// The parts to draw with the early depth test, rectangles and constant depths set.
    pub fn early(&self) -> &[Round] {
        &self.early
    }

    /// Sets every part's rectangle and sorts the people into [`FarPeople::exact`] and
    /// [`FarPeople::early`] for the view of `m` (projection times view, wgpu clip space), `w`
    /// x `h` pixels, whose eye is at `eye` (world frame).
    pub fn arrange(&mut self, m: &Mat4, (w, h): (f32, f32), eye: Vec3) {
        self.exact.clear();
        self.early.clear();
        self.items.clear();
        self.nearest.clear();
        let n = self.people();
        for p in 0..n {
            // Far parts lie wholly in front of the eye; one that does not is put off the view.
            let off = BoxImage {
                lo: Vec3::splat(2.0),
                hi: Vec3::splat(2.0),
            };
            let mut union: Option<BoxImage> = None;
            let mut r = 0.0f32;
            for part in &mut self.parts[3 * p..3 * p + 3] {
                let (min, max) = part_box(part);
                let img = BoxImage::of(m, min, max).unwrap_or(off);
                part.rect = [
                    img.lo.x - ROUND_MARGIN,
                    img.lo.y - ROUND_MARGIN,
                    img.hi.x + ROUND_MARGIN,
                    img.hi.y + ROUND_MARGIN,
                ];
                part.depth = [img.lo.z, img.lo.z, 0.0, 0.0];
                union = Some(union.map_or(img, |u| u.union(img)));
                r = r.max(part.center[3]);
            }
            let u = union.unwrap_or(off);
            let grown = BoxImage {
                lo: u.lo - Vec3::new(ROUND_MARGIN, ROUND_MARGIN, 0.0),
                hi: u.hi + Vec3::new(ROUND_MARGIN, ROUND_MARGIN, 0.0),
            };
            let c = &self.parts[3 * p].center;
            self.nearest.push(u.lo.z);
            self.items.push(Item {
                lo: u.lo.z - reach(u.lo.z),
                hi: u.hi.z,
                pixels: grown.pixels(w, h, SHARED_PX),
                person: Some(p as u32),
                plan: Plan::Disc {
                    c: Vec2::new(c[0], c[1]),
                    r,
                },
            });
        }
        for &(min, max) in &self.others {
            if let Some(img) = BoxImage::of(m, min, max) {
                self.items.push(Item {
                    lo: img.lo.z,
                    hi: img.hi.z,
                    pixels: img.pixels(w, h, SHARED_PX),
                    person: None,
                    plan: Plan::Rect {
                        min: min.truncate(),
                        max: max.truncate(),
                    },
                });
            }
        }
        self.exact_person.clear();
        self.exact_person.resize(n, !self.early_allowed);
        if self.early_allowed {
            self.pair_shared_depths();
            self.order_pairs(eye.truncate());
        }
        for p in 0..n {
            if self.hidden[p] {
                continue;
            }
            let parts = &self.parts[3 * p..3 * p + 3];
            if self.exact_person[p] {
                self.exact.extend_from_slice(parts);
                continue;
            }
            // Nearest the eye's height first: that part wins the pixels it shares.
            let gap = |r: &Round| {
                let (min, max) = part_box(r);
                (min.z - eye.z).max(eye.z - max.z).max(0.0)
            };
            let mut rank = [0usize, 1, 2];
            rank.sort_by(|&a, &b| gap(&parts[a]).total_cmp(&gap(&parts[b])));
            let lo = self.nearest[p];
            let step = reach(lo) / 4.0;
            for (k, &i) in rank.iter().enumerate() {
                let mut r = parts[i];
                r.depth[0] = lo - (2 - k) as f32 * step;
                self.early.push(r);
            }
        }
    }

    /// Finds the pairs of items whose pixels meet at overlapping depths.
    fn pair_shared_depths(&mut self) {
        self.items.sort_by(|a, b| a.lo.total_cmp(&b.lo));
        self.active.clear();
        self.pairs.clear();
        for i in 0..self.items.len() {
            let it = self.items[i];
            // The items still open at this depth: sorted by where they start, an item ends
            // the overlap once this one starts past its end.
            self.active.retain(|&a| self.items[a].hi >= it.lo);
            for &a in &self.active {
                let other = &self.items[a];
                if other.pixels.share(&it.pixels) && (other.person.is_some() || it.person.is_some())
                {
                    self.pairs.push((a, i));
                }
            }
            self.active.push(i);
        }
    }

    /// Marks the far people who must write their depth from the shader, from the pairs that
    /// share pixels at overlapping depths. Of two, the one a ray meets first (on the eye's side
    /// of a vertical plane between them) is drawn right at its constant depth whatever the
    /// other (its depths are no farther than its nearest point, so it passes the test where it
    /// is hit). The one behind may be too only if the one in front is a far person drawn early
    /// whose constant depths all lie nearer than its own; behind anything else (an obstacle,
    /// the robot, a near person, all with their true depths), or where no order holds, it
    /// writes its depth. A pair that no ray meets both of needs nothing.
    fn order_pairs(&mut self, eye: Vec2) {
        let behind = &mut self.behind;
        behind.clear();
        for &(a, b) in &self.pairs {
            let (x, y) = (&self.items[a], &self.items[b]);
            let order = x.plan.order(&y.plan, eye);
            let (front, back) = match order {
                Order::Neither => continue,
                Order::First => (x, y),
                Order::Second => (y, x),
                Order::Unknown => {
                    for p in [x.person, y.person].into_iter().flatten() {
                        self.exact_person[p as usize] = true;
                    }
                    continue;
                }
            };
            let Some(k) = back.person else { continue };
            let k = k as usize;
            match front.person {
                None => self.exact_person[k] = true,
                Some(f) => {
                    let f = f as usize;
                    let (fz, kz) = (self.nearest[f], self.nearest[k]);
                    if fz < kz - reach(kz) / 2.0 {
                        behind.push((f, k));
                    } else {
                        self.exact_person[k] = true;
                    }
                }
            }
        }
        // A person behind one who writes their depth writes theirs: until nothing changes.
        let mut changed = true;
        while changed {
            changed = false;
            for &(f, k) in behind.iter() {
                if self.exact_person[f] && !self.exact_person[k] {
                    self.exact_person[k] = true;
                    changed = true;
                }
            }
        }
    }
}

/// How far nearer than its box a far person's constant depths may lie (and so how far its
/// depth range reaches for the test of overlapping depths): eight units in the last place of
/// the depth, room for three distinct depths below it.
fn reach(z: f32) -> f32 {
    8.0 * (f32::from_bits(z.abs().to_bits() + 1) - z.abs())
}

/// The bounding box of a round part (world frame).
fn part_box(r: &Round) -> (Vec3, Vec3) {
    let c = Vec3::new(r.center[0], r.center[1], r.center[2]);
    let half = Vec3::new(r.center[3], r.center[3], r.params[0]);
    (c - half, c + half)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Projection times view of a camera at height 1 m at the origin looking along +x, 45
    /// degrees high, a 200 x 100 view ([`SIZE`]), near 0.1 m, far 100 m.
    fn view() -> Mat4 {
        let view = glam::camera::rh::view::look_at_mat4(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::Z,
        );
        let proj = glam::camera::rh::proj::directx::perspective(
            std::f32::consts::FRAC_PI_4,
            2.0,
            0.1,
            100.0,
        );
        proj * view
    }

    const SIZE: (f32, f32) = (200.0, 100.0);

    fn person(x: f32, y: f32) -> [Round; 3] {
        [
            Round::cylinder(x, y, (0.0, 0.85), 0.2, [0.2; 3]),
            Round::cylinder(x, y, (0.85, 1.5), 0.25, [0.8, 0.0, 0.0]),
            Round::sphere(Vec3::new(x, y, 1.65), 0.12, [0.9; 3]),
        ]
    }

    #[test]
    fn a_box_image_holds_every_visible_point_and_clips_at_the_near_plane() {
        let v = view();
        let (min, max) = (Vec3::new(3.0, -0.5, 0.0), Vec3::new(4.0, 0.5, 2.0));
        let img = BoxImage::of(&v, min, max).expect("in front");
        for i in 0..1000 {
            let t = Vec3::new(
                (i % 10) as f32 / 9.0,
                (i / 10 % 10) as f32 / 9.0,
                (i / 100) as f32 / 9.0,
            );
            let p = v.project_point3(min + (max - min) * t);
            assert!(p.cmpge(img.lo - 1e-6).all() && p.cmple(img.hi + 1e-6).all());
        }
        // A box reaching behind the eye: its image starts at the near plane.
        let img = BoxImage::of(&v, Vec3::new(-2.0, -0.5, 0.0), max).expect("part");
        assert!(img.lo.z.abs() < 1e-6, "{img:?}");
        assert!(img.hi.z > 0.9 && img.hi.z < 1.0);
        // Wholly behind: no image.
        assert!(BoxImage::of(&v, Vec3::splat(-3.0), Vec3::splat(-2.0)).is_none());
    }

    #[test]
    fn lone_far_people_take_the_early_test_and_touching_ones_do_not() {
        let v = view();
        let eye = Vec3::new(0.0, 0.0, 1.0);
        let mut far = FarPeople::new();
        // Two people side by side far apart in the image, and a third right behind the
        // second (same line of sight, 30 cm farther: their boxes overlap in depth and their
        // discs touch, so no plane orders them).
        far.push_person(person(12.0, 3.0));
        far.push_person(person(12.0, -3.0));
        far.push_person(person(12.3, -3.0));
        far.arrange(&v, SIZE, eye);
        assert_eq!(far.early().len(), 3, "the lone person");
        assert_eq!(far.exact().len(), 6, "the pair in line");
        // A box wholly nearer in front of the lone one leaves it early; one at its depth not.
        for (x, early) in [(6.0, 3), (12.0, 0)] {
            far.clear();
            far.push_person(person(12.0, 3.0));
            far.push_other(Vec3::new(x - 0.2, 2.5, 0.0), Vec3::new(x + 0.2, 3.5, 1.0));
            far.arrange(&v, SIZE, eye);
            assert_eq!(far.early().len(), early, "box at {x} m");
        }
        // With the early test not allowed, everyone is exact.
        far.clear();
        far.push_person(person(12.0, 3.0));
        far.early_allowed = false;
        far.arrange(&v, SIZE, eye);
        assert_eq!((far.early().len(), far.exact().len()), (0, 3));
    }

    #[test]
    fn the_outline_on_the_eyes_side_of_a_separating_plane_is_met_first() {
        let disc = |x: f32, y: f32| Plan::Disc {
            c: Vec2::new(x, y),
            r: 0.25,
        };
        let (a, b) = (disc(0.0, 0.0), disc(1.0, 0.0));
        assert_eq!(a.order(&b, Vec2::new(-5.0, 0.3)), Order::First);
        assert_eq!(a.order(&b, Vec2::new(6.0, -2.0)), Order::Second);
        assert_eq!(b.order(&a, Vec2::new(6.0, -2.0)), Order::First);
        // Standing in the gap: no ray meets both.
        assert_eq!(a.order(&b, Vec2::new(0.5, 3.0)), Order::Neither);
        // Touching or overlapping outlines have no order.
        assert_eq!(
            a.order(&disc(0.4, 0.0), Vec2::new(-5.0, 0.0)),
            Order::Unknown
        );
        let rect = Plan::Rect {
            min: Vec2::new(2.0, -1.0),
            max: Vec2::new(3.0, 1.0),
        };
        assert_eq!(a.order(&rect, Vec2::new(-4.0, 0.0)), Order::First);
        assert_eq!(rect.order(&a, Vec2::new(-4.0, 0.0)), Order::Second);
        assert_eq!(a.order(&rect, Vec2::new(9.0, 0.5)), Order::Second);
        assert_eq!(
            disc(2.5, 0.0).order(&rect, Vec2::new(-4.0, 0.0)),
            Order::Unknown
        );
        assert_eq!(rect.order(&rect, Vec2::ZERO), Order::Unknown);
    }

    #[test]
    fn behind_a_person_drawn_early_a_person_is_too_and_behind_one_drawn_exactly_not() {
        let v = view();
        let eye = Vec3::new(0.0, 0.0, 1.0);
        let mut far = FarPeople::new();
        // B stands behind A, half a body to the side: their images share pixels and their
        // boxes' depths overlap, but their discs are apart, so a plane orders them (A first).
        let (a, b) = (person(12.0, -3.0), person(12.4, -3.35));
        far.push_person(a);
        far.push_person(b);
        far.arrange(&v, SIZE, eye);
        assert_eq!((far.early().len(), far.exact().len()), (6, 0));
        // A box touching A (no plane between them): A is exact, and so B behind A.
        far.push_other(Vec3::new(11.9, -2.8, 0.0), Vec3::new(12.1, -2.5, 1.0));
        far.arrange(&v, SIZE, eye);
        assert_eq!((far.early().len(), far.exact().len()), (0, 6));
        // B alone with the box: B does not touch it, and B's image does not meet the box's
        // at an overlapping depth.
        far.clear();
        far.push_person(b);
        far.push_other(Vec3::new(11.9, -2.8, 0.0), Vec3::new(12.1, -2.5, 1.0));
        far.arrange(&v, SIZE, eye);
        assert_eq!((far.early().len(), far.exact().len()), (3, 0));
    }

    #[test]
    fn the_part_nearest_the_eyes_height_gets_the_nearest_constant_depth() {
        let v = view();
        let mut far = FarPeople::new();
        // Eye at 1 m: inside the shirt's heights (0.85 to 1.5), so the shirt wins both seams.
        // Eye at 0.5 m: the legs first, then the shirt, then the head. At 1.7 m: the head.
        for (eye_z, order) in [(1.0, [1, 0, 2]), (0.5, [0, 1, 2]), (1.7, [2, 1, 0])] {
            far.clear();
            let parts = person(15.0, 0.0);
            far.push_person(parts);
            far.arrange(&v, SIZE, Vec3::new(0.0, 0.0, eye_z));
            let early = far.early();
            assert_eq!(early.len(), 3);
            for w in early.windows(2) {
                assert!(w[0].depth[0] < w[1].depth[0], "distinct, nearest first");
            }
            let lo = early
                .iter()
                .map(|r| r.depth[0])
                .fold(f32::INFINITY, f32::min);
            let box_lo = far
                .parts
                .iter()
                .map(|r| r.depth[0])
                .fold(f32::INFINITY, f32::min);
            assert!(lo < box_lo && box_lo - lo <= reach(box_lo));
            for (k, &i) in order.iter().enumerate() {
                assert_eq!(early[k].center, parts[i].center, "eye at {eye_z} m");
            }
        }
    }
}
