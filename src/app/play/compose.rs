//! The window's picture, composed on the CPU over the scene view: markers for the dummy point
//! and the last seen position, the robot camera inset with the detection drawn on it (blob
//! box, centroid; the threshold mask on `M`), and the panel's lines of text.

use image::{Rgb, RgbImage};

use crate::output::font::{self, draw_text_halo};
use crate::render::Frame;
use crate::vision::Detection;
use crate::vision::red::PixelRule;

/// The dummy point's marker colour (the plot's blue).
pub const DUMMY: Rgb<u8> = crate::output::plot::DUMMY_COLOUR;
/// The last seen position's marker colour.
pub const LAST_SEEN: Rgb<u8> = Rgb([255, 170, 0]);
/// The detection's box and centroid.
pub const BLOB: Rgb<u8> = Rgb([0, 255, 0]);
const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const BLACK: Rgb<u8> = Rgb([0, 0, 0]);

/// The scene view as an image (its pixels taken, not copied).
pub fn from_frame(f: Frame) -> Option<RgbImage> {
    let (w, h) = (f.width(), f.height());
    RgbImage::from_raw(w, h, f.rgb)
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// A hollow rectangle from `(x0, y0)` to `(x1, y1)` inclusive, `w` px thick.
pub fn rect(img: &mut RgbImage, (x0, y0): (i64, i64), (x1, y1): (i64, i64), w: i64, c: Rgb<u8>) {
    for k in 0..w {
        for x in x0..=x1 {
            put(img, x, y0 + k, c);
            put(img, x, y1 - k, c);
        }
        for y in y0..=y1 {
            put(img, x0 + k, y, c);
            put(img, x1 - k, y, c);
        }
    }
}

/// A marker: a cross with a ring round it, at pixel `(x, y)`.
pub fn marker(img: &mut RgbImage, (x, y): (f64, f64), c: Rgb<u8>) {
    let (x, y) = (x.round() as i64, y.round() as i64);
    for d in -7..=7 {
        for t in -1..=1 {
            put(img, x + d, y + t, c);
            put(img, x + t, y + d, c);
        }
    }
    rect(img, (x - 9, y - 9), (x + 9, y + 9), 1, c);
}

/// Draws the robot's camera frame into `img` with its top-right corner at `(right, top)`,
/// with the detection's box and centroid; with `rule`, the threshold mask instead of the
/// picture (passing pixels white). Returns the inset's bottom edge, px.
pub fn inset(
    img: &mut RgbImage,
    cam: &Frame,
    detection: Option<&Detection>,
    mask: Option<&PixelRule>,
    (right, top): (i64, i64),
) -> i64 {
    let (w, h) = (i64::from(cam.width()), i64::from(cam.height()));
    let x0 = right - w;
    for y in 0..h {
        for x in 0..w {
            let i = ((y * w + x) * 3) as usize;
            let Some(p) = cam.rgb.get(i..i + 3) else {
                continue;
            };
            let c = match mask {
                Some(rule) if rule.is_red(p[0], p[1], p[2]) => WHITE,
                Some(_) => BLACK,
                None => Rgb([p[0], p[1], p[2]]),
            };
            put(img, x0 + x, top + y, c);
        }
    }
    rect(img, (x0 - 2, top - 2), (right + 1, top + h + 1), 2, WHITE);
    if let Some(d) = detection {
        let [bx0, by0, bx1, by1] = d.bbox.map(i64::from);
        rect(img, (x0 + bx0, top + by0), (x0 + bx1, top + by1), 2, BLOB);
        marker(img, (x0 as f64 + d.cx, top as f64 + d.cy), BLOB);
    }
    top + h + 2
}

/// The text scale for a picture: 2 from 1000 px wide, else 1.
pub fn text_scale(img: &RgbImage) -> u32 {
    if img.width() >= 1000 { 2 } else { 1 }
}

/// Lines of text from `(x, y)` down, white on a dark halo; a line too long for the picture
/// is wrapped at its last space that fits.
pub fn panel(img: &mut RgbImage, (x, y): (i64, i64), lines: &[String]) {
    let scale = text_scale(img);
    let step = i64::from((font::GLYPH_H + 3) * scale);
    let fit =
        ((img.width() as i64 - 2 * x).max(1) as u32 / (font::ADVANCE * scale)).max(8) as usize;
    let mut row = 0;
    for l in lines {
        for piece in wrap(l, fit) {
            draw_text_halo(img, x, y + row * step, piece, scale, WHITE, BLACK);
            row += 1;
        }
    }
}

/// One line of text along the bottom edge.
pub fn help(img: &mut RgbImage, text: &str) {
    let scale = text_scale(img);
    let y = img.height() as i64 - i64::from((font::GLYPH_H + 3) * scale);
    draw_text_halo(img, 12, y, text, scale, WHITE, BLACK);
}

/// `text` in pieces of at most `fit` characters, broken at spaces where there are some.
pub fn wrap(text: &str, fit: usize) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = text;
    while rest.chars().count() > fit {
        let cut = rest
            .char_indices()
            .nth(fit)
            .map(|(i, _)| i)
            .unwrap_or(rest.len());
        let at = if rest[cut..].starts_with(' ') {
            cut
        } else {
            rest[..cut].rfind(' ').filter(|&i| i > 0).unwrap_or(cut)
        };
        out.push(&rest[..at]);
        rest = rest[at..].trim_start();
    }
    out.push(rest);
    out
}

/// The picture as RGBA8 for the surface.
pub fn to_rgba(img: &RgbImage, out: &mut Vec<u8>) {
    out.clear();
    out.reserve(img.as_raw().len() / 3 * 4);
    for p in img.as_raw().chunks_exact(3) {
        out.extend_from_slice(&[p[0], p[1], p[2], 255]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Intrinsics;

    fn frame(w: u32, h: u32, rgb: [u8; 3]) -> Frame {
        Frame {
            time: 0.0,
            intrinsics: Intrinsics::from_hfov(w, h, 90.0),
            rgb: rgb.repeat((w * h) as usize),
            depth: Vec::new(),
        }
    }

    #[test]
    fn inset_lands_top_right_with_its_box() {
        let mut img = RgbImage::new(100, 80);
        let cam = frame(20, 10, [200, 0, 0]);
        let d = Detection {
            cx: 10.0,
            cy: 5.0,
            pixels: 200,
            bbox: [2, 2, 17, 7],
            rel_size: 1.0,
            bearing: 0.0,
            range: 1.0,
            x: 1.0,
            y: 0.0,
        };
        let bottom = inset(&mut img, &cam, Some(&d), None, (90, 5));
        assert_eq!(bottom, 17);
        // The frame's pixels inside, away from the box and the centroid's marker.
        assert_eq!(img.get_pixel(70, 14), &Rgb([200, 0, 0]));
        // The box's corner.
        assert_eq!(img.get_pixel(72, 7), &BLOB);
        // The mask shows red as white.
        let rule = PixelRule {
            r_min: 100,
            g_max: 60,
            b_max: 60,
        };
        inset(&mut img, &cam, None, Some(&rule), (90, 5));
        assert_eq!(img.get_pixel(70, 14), &WHITE);
    }

    #[test]
    fn long_lines_wrap_at_spaces() {
        assert_eq!(wrap("ab cd ef", 5), vec!["ab cd", "ef"]);
        assert_eq!(wrap("abcdefgh", 3), vec!["abc", "def", "gh"]);
        assert_eq!(wrap("short", 10), vec!["short"]);
    }

    #[test]
    fn rgba_is_opaque_rgb() {
        let img = RgbImage::from_raw(2, 1, vec![1, 2, 3, 4, 5, 6]).unwrap_or_default();
        let mut out = Vec::new();
        to_rgba(&img, &mut out);
        assert_eq!(out, vec![1, 2, 3, 255, 4, 5, 6, 255]);
    }
}
