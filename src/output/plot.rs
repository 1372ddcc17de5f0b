//! The `trajectory.png` plot of a run: a top-down view like the paper's Fig. 11, drawn in pure
//! Rust into an RGB image with the embedded bitmap font (`output::font`), so no system fonts.
//!
//! What it shows: the obstacles filled in their scene colour; the person's path in red and the
//! robot's in pink, 2 px wide, each starting at a circle and ending at a square; dummy points as
//! blue crosses; follower state changes as coloured dots with the state's letter (S, F, A, R);
//! light grid lines, axes in metres with ticks every 0.5/1/2/5 x 10^k m, the floor's edge as a
//! thin grey line where it is in view; a legend to the right (inside the plot when the image is
//! too narrow) and the title above. Both axes have the same scale.
//!
//! The view is the bounding box of the paths, dummy points and state marks, with the obstacles
//! near them (within half the paths' span, at least 2 m); with no paths, all obstacles; with
//! nothing at all, the floor. It is grown by a margin and to the plot area's aspect ratio.

mod layout;
mod raster;

use std::path::Path;

use image::{Rgb, RgbImage};

use super::font::{self, CAP_H, Dir, GLYPH_H};
use crate::scene::{ObstacleDef, SceneDef};
use layout::{Layout, Marker, Sample, Shape, shape};
use raster::{Mask, Rect};

/// Everything a trajectory plot shows. Points are world coordinates, m (x east, y north).
/// Non-finite points are skipped.
#[derive(Debug, Clone, Copy)]
pub struct PlotData<'a> {
    /// The scene: obstacles and floor.
    pub scene: &'a SceneDef,
    /// The person's path, in time order.
    pub human: &'a [(f64, f64)],
    /// The robot's path, in time order.
    pub robot: &'a [(f64, f64)],
    /// Dummy points the follower made to go round obstacles.
    pub dummy_points: &'a [(f64, f64)],
    /// Follower state changes: where the robot was (x, y, m) and the state entered
    /// (`Search`, `Follow`, `Avoid`, `Reacquire`; any other name is drawn in grey).
    pub state_changes: &'a [(f64, f64, &'a str)],
    /// The title line; empty, the scene's name.
    pub title: &'a str,
}

/// Colour of the person's path.
pub const PERSON_COLOUR: Rgb<u8> = Rgb([220, 0, 0]);
/// Colour of the robot's path.
pub const ROBOT_COLOUR: Rgb<u8> = Rgb([255, 105, 180]);
/// Colour of the dummy-point crosses.
pub const DUMMY_COLOUR: Rgb<u8> = Rgb([20, 60, 230]);

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([25, 25, 25]);
const GRID: Rgb<u8> = Rgb([230, 230, 230]);
const FLOOR_EDGE: Rgb<u8> = Rgb([170, 170, 170]);

/// The letter and colour of a follower state's marks.
pub fn state_style(name: &str) -> (char, Rgb<u8>) {
    match name.to_ascii_lowercase().as_str() {
        "search" => ('S', Rgb([235, 135, 0])),
        "follow" => ('F', Rgb([0, 130, 130])),
        "avoid" => ('A', Rgb([140, 40, 200])),
        "reacquire" => ('R', Rgb([140, 80, 20])),
        _ => (
            name.chars().next().map_or('?', |c| c.to_ascii_uppercase()),
            Rgb([110, 110, 110]),
        ),
    }
}

/// A scene colour (linear RGB, 0..1) as 8-bit sRGB, as the camera shows it.
pub fn srgb8(c: [f32; 3]) -> Rgb<u8> {
    Rgb(c.map(|v| {
        let v = if v.is_finite() {
            f64::from(v).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    }))
}

/// Draws the plot of `data` into a `width` x `height` image (800 x 600 reads well; text and
/// markers scale with the smaller side). Images under 8 px a side come back blank.
pub fn plot_trajectory(data: &PlotData, width: u32, height: u32) -> RgbImage {
    let mut img = RgbImage::from_pixel(width, height, WHITE);
    if width < 8 || height < 8 {
        return img;
    }
    let lay = Layout::new(data, width, height);
    draw_grid(&mut img, &lay);
    draw_floor_edge(&mut img, &lay, data.scene);
    for o in &data.scene.obstacles {
        draw_obstacle(&mut img, &lay, o);
    }
    let mut mask = Mask::new(lay.plot);
    for (path, colour) in [(data.human, PERSON_COLOUR), (data.robot, ROBOT_COLOUR)] {
        draw_path(&mut img, &lay, &mut mask, path, colour);
    }
    for &(x, y) in finite(data.dummy_points) {
        let (px, py) = lay.view.px(x, y);
        cross(
            &mut img,
            lay.plot,
            px,
            py,
            1.5 + 2.0 * lay.s as f64,
            DUMMY_COLOUR,
        );
    }
    for &(x, y, name) in data
        .state_changes
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
    {
        let (px, py) = lay.view.px(x, y);
        state_mark(&mut img, lay.plot, px, py, lay.s, name);
    }
    for (path, colour) in [(data.human, PERSON_COLOUR), (data.robot, ROBOT_COLOUR)] {
        let mut pts = finite(path);
        let r = 2.5 + 1.5 * lay.s as f64;
        if let Some(&(x, y)) = pts.next() {
            let (px, py) = lay.view.px(x, y);
            marker(&mut img, lay.plot, px, py, r, colour, Marker::Circle);
        }
        if let Some(&(x, y)) = finite(path).last() {
            let (px, py) = lay.view.px(x, y);
            marker(&mut img, lay.plot, px, py, r, colour, Marker::Square);
        }
    }
    draw_axes(&mut img, &lay);
    let title = if data.title.is_empty() {
        data.scene.name.as_str()
    } else {
        data.title
    };
    // The title at one step above the text scale, smaller when it would not fit.
    let room = i64::from(width) - 4;
    let ts = (1..=lay.s + 1)
        .rev()
        .find(|ts| i64::from(font::text_width(title, *ts)) <= room)
        .unwrap_or(1);
    let tw = i64::from(font::text_width(title, ts));
    let tx = ((lay.plot.x0 + lay.plot.x1 - tw) / 2).clamp(2, (room - tw).max(2));
    font::draw_text(&mut img, tx, lay.title_y, title, ts, INK, Dir::Right);
    draw_legend(&mut img, &lay);
    img
}

/// Writes `img` as a PNG at `path`, atomically: into a temporary file in the same folder,
/// then renamed over `path`, so a reader never sees half a file.
pub fn save_png(img: &RgbImage, path: &Path) -> crate::Result<()> {
    let png = crate::output::frames::encode_rgb(img.as_raw(), img.width(), img.height(), path)?;
    crate::output::write_atomic(path, &png)
}

fn finite(pts: &[(f64, f64)]) -> impl Iterator<Item = &(f64, f64)> {
    pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite())
}

fn draw_grid(img: &mut RgbImage, lay: &Layout) {
    let p = lay.plot;
    for (x, _) in &lay.x_ticks {
        let px = lay.view.px(*x, 0.0).0.floor() as i64;
        raster::fill_rect(img, Rect::new(px, p.y0, 1, p.h()).intersect(&p), GRID);
    }
    for (y, _) in &lay.y_ticks {
        let py = lay.view.px(0.0, *y).1.floor() as i64;
        raster::fill_rect(img, Rect::new(p.x0, py, p.w(), 1).intersect(&p), GRID);
    }
}

fn draw_floor_edge(img: &mut RgbImage, lay: &Layout, scene: &SceneDef) {
    let [sx, sy] = scene.world.floor.size;
    let (x0, y0) = lay.view.px(-sx / 2.0, sy / 2.0);
    let (x1, y1) = lay.view.px(sx / 2.0, -sy / 2.0);
    if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
        return;
    }
    let clamp = |v: f64| v.clamp(-1e9, 1e9).floor() as i64;
    let r = Rect {
        x0: clamp(x0),
        y0: clamp(y0),
        x1: clamp(x1) + 1,
        y1: clamp(y1) + 1,
    };
    for edge in [
        Rect::new(r.x0, r.y0, r.w(), 1),
        Rect::new(r.x0, r.y1 - 1, r.w(), 1),
        Rect::new(r.x0, r.y0, 1, r.h()),
        Rect::new(r.x1 - 1, r.y0, 1, r.h()),
    ] {
        raster::fill_rect(img, edge.intersect(&lay.plot), FLOOR_EDGE);
    }
}

fn draw_obstacle(img: &mut RgbImage, lay: &Layout, o: &ObstacleDef) {
    let Some((sh, colour)) = shape(o) else { return };
    let c = srgb8(colour);
    match sh {
        Shape::Polygon(p) => {
            let q = p.map(|(x, y)| lay.view.px(x, y));
            let xs = q.iter().map(|v| v.0);
            let ys = q.iter().map(|v| v.1);
            let (x0, x1) = (
                xs.clone().fold(f64::INFINITY, f64::min),
                xs.fold(f64::NEG_INFINITY, f64::max),
            );
            let (y0, y1) = (
                ys.clone().fold(f64::INFINITY, f64::min),
                ys.fold(f64::NEG_INFINITY, f64::max),
            );
            let area = lay.plot.clip_box(x0, y0, x1, y1, 1.0);
            raster::fill_sdf(img, area, c, |x, y| raster::convex_sd(x, y, &q));
        }
        Shape::Circle((x, y), r) => {
            let (px, py) = lay.view.px(x, y);
            let rp = r * lay.view.k;
            let area = lay.plot.clip_box(px - rp, py - rp, px + rp, py + rp, 1.0);
            raster::fill_sdf(img, area, c, |x, y| (x - px).hypot(y - py) - rp);
        }
    }
}

fn draw_path(
    img: &mut RgbImage,
    lay: &Layout,
    mask: &mut Mask,
    path: &[(f64, f64)],
    colour: Rgb<u8>,
) {
    let mut last: Option<(f64, f64)> = None;
    let pts: Vec<(f64, f64)> = finite(path).map(|&(x, y)| lay.view.px(x, y)).collect();
    for (i, &p) in pts.iter().enumerate() {
        match last {
            None => {
                mask.segment(p, p, 1.0);
                last = Some(p);
            }
            // Drop points closer than half a pixel to the last one kept: a run logs every step.
            Some(q) if crate::geom::hypot_under(p.0 - q.0, p.1 - q.1, 0.5) && i + 1 < pts.len() => {
            }
            Some(q) => {
                mask.segment(q, p, 1.0);
                last = Some(p);
            }
        }
    }
    mask.composite(img, colour);
}

fn marker(img: &mut RgbImage, clip: Rect, px: f64, py: f64, r: f64, fill: Rgb<u8>, kind: Marker) {
    let area = clip.clip_box(px - r, py - r, px + r, py + r, 2.0);
    let sd = move |x: f64, y: f64| match kind {
        Marker::Circle => (x - px).hypot(y - py) - r,
        Marker::Square => ((x - px).abs() - r * 0.85).max((y - py).abs() - r * 0.85),
    };
    raster::fill_sdf(img, area, fill, sd);
    raster::stroke_sdf(img, area, INK, 1.2, sd);
}

fn cross(img: &mut RgbImage, clip: Rect, px: f64, py: f64, r: f64, colour: Rgb<u8>) {
    let area = clip.clip_box(px - r, py - r, px + r, py + r, 2.0);
    let (a, b, c, d) = (
        (px - r, py - r),
        (px + r, py + r),
        (px - r, py + r),
        (px + r, py - r),
    );
    raster::fill_sdf(img, area, colour, |x, y| {
        raster::seg_dist(x, y, a, b).min(raster::seg_dist(x, y, c, d)) - 1.1
    });
}

fn state_mark(img: &mut RgbImage, clip: Rect, px: f64, py: f64, s: u32, name: &str) {
    let (letter, colour) = state_style(name);
    let r = 1.5 + 1.2 * f64::from(s);
    marker_dot(img, clip, px, py, r, colour);
    let (x, y) = (
        (px + r + 1.0) as i64,
        (py - r - 1.0) as i64 - i64::from(CAP_H * s),
    );
    if clip.contains(x, y) {
        font::draw_text_halo(img, x, y, &letter.to_string(), s, colour, WHITE);
    }
}

fn marker_dot(img: &mut RgbImage, clip: Rect, px: f64, py: f64, r: f64, colour: Rgb<u8>) {
    let area = clip.clip_box(px - r, py - r, px + r, py + r, 2.0);
    raster::fill_sdf(img, area, WHITE, |x, y| (x - px).hypot(y - py) - r - 1.0);
    raster::fill_sdf(img, area, colour, |x, y| (x - px).hypot(y - py) - r);
}

fn draw_axes(img: &mut RgbImage, lay: &Layout) {
    let (p, s) = (lay.plot, lay.s);
    let si = i64::from(s);
    let (tick, lh) = (3 * si + 1, i64::from(GLYPH_H) * si);
    raster::outline_rect(
        img,
        Rect::new(p.x0 - 1, p.y0 - 1, p.w() + 2, p.h() + 2),
        INK,
    );
    for (x, label) in &lay.x_ticks {
        let px = lay.view.px(*x, 0.0).0.floor() as i64;
        raster::fill_rect(img, Rect::new(px, p.y1 + 1, 1, tick), INK);
        let tw = i64::from(font::text_width(label, s));
        font::draw_text(
            img,
            px - tw / 2,
            p.y1 + 1 + tick + 3 * si,
            label,
            s,
            INK,
            Dir::Right,
        );
    }
    let mut widest = 0;
    for (y, label) in &lay.y_ticks {
        let py = lay.view.px(0.0, *y).1.floor() as i64;
        raster::fill_rect(img, Rect::new(p.x0 - 1 - tick, py, tick, 1), INK);
        let tw = i64::from(font::text_width(label, s));
        widest = widest.max(tw);
        let cap = i64::from(CAP_H) * si;
        font::draw_text(
            img,
            p.x0 - 1 - tick - 3 * si - tw,
            py - cap / 2,
            label,
            s,
            INK,
            Dir::Right,
        );
    }
    let xt = "x (m)";
    let xw = i64::from(font::text_width(xt, s));
    font::draw_text(
        img,
        (p.x0 + p.x1 - xw) / 2,
        p.y1 + 1 + tick + 3 * si + lh + 3 * si,
        xt,
        s,
        INK,
        Dir::Right,
    );
    let yt = "y (m)";
    let yw = i64::from(font::text_width(yt, s));
    let yx = (p.x0 - 1 - tick - 3 * si - widest - 4 * si - lh).max(0);
    font::draw_text(img, yx, (p.y0 + p.y1 + yw) / 2, yt, s, INK, Dir::Up);
}

fn draw_legend(img: &mut RgbImage, lay: &Layout) {
    let (r, s) = (lay.legend, lay.s);
    let si = i64::from(s);
    let (pad, lh) = (6 * si, i64::from(GLYPH_H) * si);
    raster::fill_rect(img, r, WHITE);
    raster::outline_rect(img, r, Rgb([120, 120, 120]));
    let clip = Rect::new(0, 0, i64::from(img.width()), i64::from(img.height()));
    let sw = 14 * si;
    for (i, (sample, label)) in lay.rows.iter().enumerate() {
        let y = r.y0 + pad + i as i64 * (lh + 3 * si);
        let (cx, cy) = (
            (r.x0 + pad) as f64 + sw as f64 / 2.0,
            y as f64 + f64::from(CAP_H * s) / 2.0,
        );
        let mr = 2.5 + 1.5 * f64::from(s);
        match *sample {
            Sample::Line(c) => {
                let mut m = Mask::new(clip.intersect(&Rect::new(r.x0, y, sw + 2 * pad, lh)));
                m.segment(
                    ((r.x0 + pad) as f64, cy),
                    ((r.x0 + pad + sw) as f64, cy),
                    1.0,
                );
                m.composite(img, c);
            }
            Sample::Marker(kind) => marker(img, clip, cx, cy, mr, Rgb([170, 170, 170]), kind),
            Sample::Cross => cross(img, clip, cx, cy, 1.5 + 2.0 * f64::from(s), DUMMY_COLOUR),
            Sample::State => {
                // The dot, then its letter beside it (on the plot the letter sits above right).
                let (letter, colour) = state_style(label);
                let dr = 1.5 + 1.2 * f64::from(s);
                let x0 = (r.x0 + pad) as f64;
                marker_dot(img, clip, x0 + dr + 1.0, cy, dr, colour);
                let lx = (x0 + 2.0 * dr + 3.0) as i64;
                font::draw_text(img, lx, y, &letter.to_string(), s, colour, Dir::Right);
            }
        }
        font::draw_text(img, r.x0 + pad + sw + pad, y, label, s, INK, Dir::Right);
    }
}

#[cfg(test)]
mod tests;
