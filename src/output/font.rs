//! A 5 x 7 bitmap font (with two descender rows) embedded as data, and a text renderer with
//! integer scaling, so that plots need no system fonts.
//!
//! Each glyph is nine rows of five bits; bit 4 (`0b10000`) is the leftmost column. Rows 0-6
//! hold capitals and digits (row 6 is the baseline row), rows 2-6 the x-height of lower-case
//! letters, rows 7-8 the descenders of `g j p q y , _`. A character without a glyph is drawn
//! as a hollow box, never a panic.

use image::{Rgb, RgbImage};

/// Glyph width, font pixels.
pub const GLYPH_W: u32 = 5;
/// Glyph cell height including the descender rows, font pixels.
pub const GLYPH_H: u32 = 9;
/// Height of capitals and digits, font pixels.
pub const CAP_H: u32 = 7;
/// Horizontal advance from one character to the next, font pixels (one column of spacing).
pub const ADVANCE: u32 = 6;

/// Drawn for a character that has no glyph.
const MISSING: [u8; 9] = [0x1f, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1f, 0, 0];

/// Printable ASCII, space to tilde, plus the degree sign.
#[rustfmt::skip]
const GLYPHS: &[(char, [u8; 9])] = &[
    (' ', [0, 0, 0, 0, 0, 0, 0, 0, 0]),
    ('!', [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00100, 0, 0]),
    ('"', [0b01010, 0b01010, 0b01010, 0, 0, 0, 0, 0, 0]),
    ('#', [0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010, 0, 0]),
    ('$', [0b00100, 0b01111, 0b10100, 0b01110, 0b00101, 0b11110, 0b00100, 0, 0]),
    ('%', [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011, 0, 0]),
    ('&', [0b01100, 0b10010, 0b10100, 0b01000, 0b10101, 0b10010, 0b01101, 0, 0]),
    ('\'', [0b00100, 0b00100, 0b01000, 0, 0, 0, 0, 0, 0]),
    ('(', [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010, 0, 0]),
    (')', [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000, 0, 0]),
    ('*', [0b00000, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0b00000, 0, 0]),
    ('+', [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000, 0, 0]),
    (',', [0, 0, 0, 0, 0, 0b01100, 0b00100, 0b01000, 0]),
    ('-', [0, 0, 0, 0b11111, 0, 0, 0, 0, 0]),
    ('.', [0, 0, 0, 0, 0, 0b01100, 0b01100, 0, 0]),
    ('/', [0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000, 0, 0]),
    ('0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110, 0, 0]),
    ('1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0, 0]),
    ('2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111, 0, 0]),
    ('3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110, 0, 0]),
    ('4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010, 0, 0]),
    ('5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110, 0, 0]),
    ('6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110, 0, 0]),
    ('7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0, 0]),
    ('8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110, 0, 0]),
    ('9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100, 0, 0]),
    (':', [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0, 0, 0]),
    (';', [0, 0b01100, 0b01100, 0, 0b01100, 0b00100, 0b01000, 0, 0]),
    ('<', [0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010, 0, 0]),
    ('=', [0, 0, 0b11111, 0, 0b11111, 0, 0, 0, 0]),
    ('>', [0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000, 0, 0]),
    ('?', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100, 0, 0]),
    ('@', [0b01110, 0b10001, 0b00001, 0b01101, 0b10101, 0b10101, 0b01110, 0, 0]),
    ('A', [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0, 0]),
    ('B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110, 0, 0]),
    ('C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110, 0, 0]),
    ('D', [0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100, 0, 0]),
    ('E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111, 0, 0]),
    ('F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000, 0, 0]),
    ('G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111, 0, 0]),
    ('H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0, 0]),
    ('I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0, 0]),
    ('J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100, 0, 0]),
    ('K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001, 0, 0]),
    ('L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111, 0, 0]),
    ('M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001, 0, 0]),
    ('N', [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001, 0, 0]),
    ('O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0, 0]),
    ('P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000, 0, 0]),
    ('Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101, 0, 0]),
    ('R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001, 0, 0]),
    ('S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110, 0, 0]),
    ('T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0, 0]),
    ('U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0, 0]),
    ('V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0, 0]),
    ('W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010, 0, 0]),
    ('X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001, 0, 0]),
    ('Y', [0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0, 0]),
    ('Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111, 0, 0]),
    ('[', [0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110, 0, 0]),
    ('\\', [0b00000, 0b10000, 0b01000, 0b00100, 0b00010, 0b00001, 0b00000, 0, 0]),
    (']', [0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110, 0, 0]),
    ('^', [0b00100, 0b01010, 0b10001, 0, 0, 0, 0, 0, 0]),
    ('_', [0, 0, 0, 0, 0, 0, 0, 0b11111, 0]),
    ('`', [0b01000, 0b00100, 0b00010, 0, 0, 0, 0, 0, 0]),
    ('a', [0, 0, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111, 0, 0]),
    ('b', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110, 0, 0]),
    ('c', [0, 0, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110, 0, 0]),
    ('d', [0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111, 0, 0]),
    ('e', [0, 0, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110, 0, 0]),
    ('f', [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000, 0, 0]),
    ('g', [0, 0, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('h', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0, 0]),
    ('i', [0b00100, 0, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110, 0, 0]),
    ('j', [0b00010, 0, 0b00110, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('k', [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0, 0]),
    ('l', [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0, 0]),
    ('m', [0, 0, 0b11010, 0b10101, 0b10101, 0b10101, 0b10101, 0, 0]),
    ('n', [0, 0, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0, 0]),
    ('o', [0, 0, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110, 0, 0]),
    ('p', [0, 0, 0b11110, 0b10001, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000]),
    ('q', [0, 0, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001]),
    ('r', [0, 0, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000, 0, 0]),
    ('s', [0, 0, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110, 0, 0]),
    ('t', [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110, 0, 0]),
    ('u', [0, 0, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101, 0, 0]),
    ('v', [0, 0, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0, 0]),
    ('w', [0, 0, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010, 0, 0]),
    ('x', [0, 0, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0, 0]),
    ('y', [0, 0, 0b10001, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('z', [0, 0, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111, 0, 0]),
    ('{', [0b00010, 0b00100, 0b00100, 0b01000, 0b00100, 0b00100, 0b00010, 0, 0]),
    ('|', [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0, 0]),
    ('}', [0b01000, 0b00100, 0b00100, 0b00010, 0b00100, 0b00100, 0b01000, 0, 0]),
    ('~', [0, 0, 0b01000, 0b10101, 0b00010, 0, 0, 0, 0]),
    ('°', [0b01100, 0b10010, 0b10010, 0b01100, 0, 0, 0, 0, 0]),
];

/// The glyph of `c`, or `None` when the font has none.
pub fn glyph(c: char) -> Option<&'static [u8; 9]> {
    GLYPHS.iter().find(|(g, _)| *g == c).map(|(_, rows)| rows)
}

/// Width of `text` drawn at `scale`, px (no trailing spacing column).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (n * ADVANCE).saturating_sub(ADVANCE - GLYPH_W) * scale.max(1)
}

/// Which way text runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// Left to right; `(x, y)` is the top-left corner of the first cell.
    Right,
    /// Bottom to top (turned 90 degrees counter-clockwise); `(x, y)` is the bottom-left corner
    /// of the first cell as the text is read, i.e. the glyph tops face left.
    Up,
}

/// Draws `text` with the top of its cell at `(x, y)`, each font pixel a `scale` x `scale`
/// square, in `colour`. Pixels outside the image are dropped.
pub fn draw_text(
    img: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    colour: Rgb<u8>,
    dir: Dir,
) {
    let s = i64::from(scale.max(1));
    let (w, h) = (i64::from(img.width()), i64::from(img.height()));
    for (i, c) in text.chars().enumerate() {
        let rows = glyph(c).unwrap_or(&MISSING);
        let pen = i as i64 * i64::from(ADVANCE) * s;
        for (gy, bits) in rows.iter().enumerate() {
            for gx in 0..GLYPH_W {
                if bits & (0x10 >> gx) == 0 {
                    continue;
                }
                // Top-left of this font pixel in image coordinates.
                let (px, py) = match dir {
                    Dir::Right => (x + pen + i64::from(gx) * s, y + gy as i64 * s),
                    Dir::Up => (x + gy as i64 * s, y - pen - i64::from(gx + 1) * s),
                };
                for dy in 0..s {
                    for dx in 0..s {
                        let (qx, qy) = (px + dx, py + dy);
                        if (0..w).contains(&qx) && (0..h).contains(&qy) {
                            img.put_pixel(qx as u32, qy as u32, colour);
                        }
                    }
                }
            }
        }
    }
}

/// Draws `text` with a one-font-pixel halo of `halo` round it, so it stays legible over lines.
pub fn draw_text_halo(
    img: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    colour: Rgb<u8>,
    halo: Rgb<u8>,
) {
    let s = i64::from(scale.max(1));
    for (dx, dy) in [
        (-1, -1),
        (0, -1),
        (1, -1),
        (-1, 0),
        (1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
    ] {
        draw_text(img, x + dx * s, y + dy * s, text, scale, halo, Dir::Right);
    }
    draw_text(img, x, y, text, scale, colour, Dir::Right);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_printable_ascii_has_one_glyph() {
        for c in ' '..='~' {
            assert!(glyph(c).is_some(), "no glyph for {c:?}");
            assert_eq!(
                GLYPHS.iter().filter(|(g, _)| *g == c).count(),
                1,
                "{c:?} twice"
            );
        }
        for (c, rows) in GLYPHS {
            assert!(
                rows.iter().all(|r| *r < 0x20),
                "{c:?} is wider than 5 columns"
            );
            if *c != ' ' {
                assert!(rows.iter().any(|r| *r != 0), "{c:?} is blank");
            }
        }
    }

    #[test]
    fn unknown_characters_draw_a_box() {
        let mut img = RgbImage::from_pixel(20, 20, Rgb([255, 255, 255]));
        draw_text(&mut img, 1, 1, "\u{2603}", 1, Rgb([0, 0, 0]), Dir::Right);
        // The box's four corners are set, its middle is not.
        for (x, y) in [(1, 1), (5, 1), (1, 7), (5, 7)] {
            assert_eq!(img.get_pixel(x, y).0, [0, 0, 0], "({x}, {y})");
        }
        assert_eq!(img.get_pixel(3, 4).0, [255, 255, 255]);
    }

    #[test]
    fn scaling_and_width() {
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("a", 1), 5);
        assert_eq!(text_width("ab", 3), 33);
        let mut img = RgbImage::from_pixel(40, 40, Rgb([255, 255, 255]));
        // 'l' row 0 is 0b01100: columns 1 and 2, so at scale 3 pixels 3..9 of row 0..3.
        draw_text(&mut img, 0, 0, "l", 3, Rgb([0, 0, 0]), Dir::Right);
        assert_eq!(img.get_pixel(3, 0).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(8, 2).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(2, 0).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(9, 0).0, [255, 255, 255]);
    }

    /// Draws `text` into an 8 x 8 image at (x, y) and into a large one where all of it fits,
    /// shifted by 400 px: the small image must be the large one's window at (400, 400),
    /// pixel for pixel. Returns how many pixels of the small image were inked.
    fn clipped_matches_unclipped(x: i64, y: i64, text: &str, scale: u32, dir: Dir) -> usize {
        let (white, black) = (Rgb([255, 255, 255]), Rgb([0, 0, 0]));
        let mut small = RgbImage::from_pixel(8, 8, white);
        draw_text(&mut small, x, y, text, scale, black, dir);
        let off = 400;
        let mut big = RgbImage::from_pixel(900, 900, white);
        draw_text(&mut big, x + off, y + off, text, scale, black, dir);
        let mut inked = 0;
        for (px, py, p) in small.enumerate_pixels() {
            let q = big.get_pixel(px + off as u32, py + off as u32);
            assert_eq!(p, q, "{text:?} at ({x}, {y}): pixel ({px}, {py}) differs");
            inked += usize::from(*p == black);
        }
        inked
    }

    #[test]
    fn text_off_the_image_is_clipped() {
        // Starts 100 px left of the image and 3 px above it: 'p' of "clipped" spans x -4..16
        // at scale 4, so part of it lands in the image, and only that part.
        let n = clipped_matches_unclipped(-100, -3, "clipped text", 4, Dir::Right);
        assert!(n > 0 && n < 64, "{n} pixels inked");
        // Upward text from inside the image runs off its top and its right side: 'u' fills
        // font rows 2-6, x 4..14 at scale 2, and climbs from y = 6 to y = -4.
        let n = clipped_matches_unclipped(0, 6, "up", 2, Dir::Up);
        assert!(n > 0 && n < 64, "{n} pixels inked");
        // Text drawn past the end of any image leaves it untouched (and does not overflow).
        let mut img = RgbImage::from_pixel(8, 8, Rgb([255, 255, 255]));
        draw_text(
            &mut img,
            i64::MAX / 4,
            i64::MIN / 4,
            "far",
            1,
            Rgb([0, 0, 0]),
            Dir::Right,
        );
        assert!(img.pixels().all(|p| *p == Rgb([255, 255, 255])));
    }
}
