//! A camera frame: owned ([`Frame`]) or borrowed where its pixels lie ([`FrameView`]). Plain
//! data, no GPU needed.

use super::camera::Intrinsics;

/// One camera image: RGB8 (row 0 at the top) and depth along the optical axis, m
/// (`f32::INFINITY` where nothing was hit).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulated time the frame was taken, s.
    pub time: f64,
    /// The camera's intrinsics.
    pub intrinsics: Intrinsics,
    /// RGB8 pixels, `width * height * 3` bytes, row-major from the top-left.
    pub rgb: Vec<u8>,
    /// Depth along the optical axis, m, `width * height` values; empty when depth was not read.
    pub depth: Vec<f32>,
}

impl Frame {
    /// Image width, px.
    pub fn width(&self) -> u32 {
        self.intrinsics.width
    }
    /// Image height, px.
    pub fn height(&self) -> u32 {
        self.intrinsics.height
    }
}

impl Frame {
    /// The frame as a [`FrameView`]: tight RGB8 rows, depth rows when depth was read.
    pub fn view(&self) -> FrameView<'_> {
        let w = self.intrinsics.width as usize;
        FrameView {
            time: self.time,
            intrinsics: self.intrinsics,
            color: &self.rgb,
            channels: 3,
            color_stride: w * 3,
            depth: bytemuck::cast_slice(&self.depth),
            depth_stride: w * 4,
        }
    }
}

/// A frame's pixels borrowed where they lie: an owned [`Frame`], or a GPU readback buffer
/// still mapped (rows padded to the copy alignment, a fourth byte a pixel). The detector reads
/// either, so a run detects on the readback itself and copies a frame out only to write it.
#[derive(Debug, Clone, Copy)]
pub struct FrameView<'a> {
    /// Simulated time the frame was taken, s.
    pub time: f64,
    /// The camera's intrinsics (width and height of the image).
    pub intrinsics: Intrinsics,
    /// Colour rows from the top, `color_stride` bytes apart; `channels` bytes a pixel, the
    /// first three R, G, B (8 bits, sRGB).
    pub color: &'a [u8],
    /// Bytes a colour pixel: 3 (RGB8) or 4 (RGBA8, the alpha ignored).
    pub channels: usize,
    /// Bytes from one colour row to the next.
    pub color_stride: usize,
    /// Depth rows, `depth_stride` bytes apart: native-endian `f32` along the optical axis, m;
    /// empty when the frame has no depth.
    pub depth: &'a [u8],
    /// Bytes from one depth row to the next.
    pub depth_stride: usize,
}

impl<'a> FrameView<'a> {
    /// Image width, px.
    pub fn width(&self) -> usize {
        self.intrinsics.width as usize
    }

    /// Image height, px.
    pub fn height(&self) -> usize {
        self.intrinsics.height as usize
    }

    /// The colour bytes of row `y` (`width * channels`), or `None` past the buffer's end.
    pub fn color_row(&self, y: usize) -> Option<&'a [u8]> {
        let n = self.width() * self.channels;
        self.color
            .get(y.checked_mul(self.color_stride)?..)?
            .get(..n)
    }

    /// The depth bytes of row `y` (`width * 4`), or `None` without depth or past its end.
    pub fn depth_row(&self, y: usize) -> Option<&'a [u8]> {
        let n = self.width() * 4;
        self.depth
            .get(y.checked_mul(self.depth_stride)?..)?
            .get(..n)
    }

    /// Whether every colour row lies in the buffer (3 or 4 channels).
    pub fn has_color(&self) -> bool {
        matches!(self.channels, 3 | 4)
            && self.height() > 0
            && self.color_row(self.height() - 1).is_some()
    }

    /// Whether every depth row lies in the buffer.
    pub fn has_depth(&self) -> bool {
        self.height() > 0 && self.depth_row(self.height() - 1).is_some()
    }

    /// Copies the view into `frame`, reusing its buffers: RGB8 without padding, depth when the
    /// view has it (else `frame.depth` is left empty). A view without whole colour rows gives
    /// an empty `frame.rgb`.
    pub fn copy_into(&self, frame: &mut Frame) {
        let (w, h) = (self.width(), self.height());
        frame.time = self.time;
        frame.intrinsics = self.intrinsics;
        frame.rgb.clear();
        if self.has_color() {
            frame.rgb.resize(w * h * 3, 0);
            for (y, out) in frame.rgb.chunks_exact_mut(w * 3).enumerate() {
                if let Some(src) = self.color_row(y) {
                    match self.channels {
                        4 => strip_alpha(src, out),
                        _ => out.copy_from_slice(src),
                    }
                }
            }
        }
        frame.depth.clear();
        if self.has_depth() {
            frame.depth.resize(w * h, 0.0);
            // Native-endian f32 bits: a byte copy a row, no per-pixel conversion.
            let out: &mut [u8] = bytemuck::cast_slice_mut(&mut frame.depth);
            for (y, o) in out.chunks_exact_mut(w * 4).enumerate() {
                if let Some(src) = self.depth_row(y) {
                    o.copy_from_slice(src);
                }
            }
        }
    }

    /// The view copied into a new [`Frame`].
    pub fn to_frame(&self) -> Frame {
        let mut f = Frame {
            time: self.time,
            intrinsics: self.intrinsics,
            rgb: Vec::new(),
            depth: Vec::new(),
        };
        self.copy_into(&mut f);
        f
    }
}

/// Copies RGBA8 pixels to RGB8, dropping alpha: `src` is `4 n` bytes, `out` is `3 n`. With
/// SSSE3 (detected at run time) 16 bytes in and 12 out a shuffle; this copy is on the
/// simulation thread for every frame a run writes or records.
fn strip_alpha(src: &[u8], out: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("ssse3") {
        // SAFETY: SSSE3 is present (checked above).
        let done = unsafe { strip_alpha_ssse3(src, out) };
        strip_alpha_portable(&src[4 * done..], &mut out[3 * done..]);
        return;
    }
    strip_alpha_portable(src, out);
}

/// [`strip_alpha`] without SIMD.
fn strip_alpha_portable(src: &[u8], out: &mut [u8]) {
    // Four pixels at a time (16 bytes in, 12 out) lets the compiler keep to whole words.
    let mut o = out.chunks_exact_mut(12);
    let mut i = src.chunks_exact(16);
    for (o, i) in (&mut o).zip(&mut i) {
        o[0..3].copy_from_slice(&i[0..3]);
        o[3..6].copy_from_slice(&i[4..7]);
        o[6..9].copy_from_slice(&i[8..11]);
        o[9..12].copy_from_slice(&i[12..15]);
    }
    for (o, i) in o
        .into_remainder()
        .chunks_exact_mut(3)
        .zip(i.remainder().chunks_exact(4))
    {
        o.copy_from_slice(&i[..3]);
    }
}

/// Four pixels a shuffle while a whole 16-byte store still fits in `out` (each store writes
/// four bytes past its twelve, which the next one overwrites); returns the pixels done.
///
/// # Safety
/// The CPU must have SSSE3.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3")]
unsafe fn strip_alpha_ssse3(src: &[u8], out: &mut [u8]) -> usize {
    use std::arch::x86_64::{
        __m128i, _mm_loadu_si128, _mm_setr_epi8, _mm_shuffle_epi8, _mm_storeu_si128,
    };
    let n = (src.len() / 4).min(out.len() / 3);
    // Bytes 0-2, 4-6, 8-10, 12-14 to 0-11; the last four lanes are don't-cares (zeroed).
    let pick = _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
    let mut k = 0;
    // Pixel k's block reads src[4k..4k + 16] and writes out[3k..3k + 16].
    while k + 4 <= n && 3 * k + 16 <= out.len() {
        // SAFETY: 4k + 16 <= 4n <= src.len() and 3k + 16 <= out.len(), checked above; the
        // loads and stores are unaligned.
        unsafe {
            let v = _mm_loadu_si128(src.as_ptr().add(4 * k) as *const __m128i);
            _mm_storeu_si128(
                out.as_mut_ptr().add(3 * k) as *mut __m128i,
                _mm_shuffle_epi8(v, pick),
            );
        }
        k += 4;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_alpha_equals_the_portable_copy_at_every_length() {
        for n in 0..40usize {
            let src: Vec<u8> = (0..4 * n).map(|i| (i * 7 + 3) as u8).collect();
            let mut fast = vec![0xAAu8; 3 * n];
            let mut slow = vec![0x55u8; 3 * n];
            strip_alpha(&src, &mut fast);
            strip_alpha_portable(&src, &mut slow);
            assert_eq!(fast, slow, "{n} pixels");
            for (p, o) in src.chunks(4).zip(fast.chunks(3)) {
                assert_eq!(&p[..3], o);
            }
        }
    }

    fn k(w: u32, h: u32) -> Intrinsics {
        Intrinsics::from_hfov(w, h, 90.0)
    }

    #[test]
    fn padded_rgba_view_copies_to_the_tight_frame() {
        // 5x2 RGBA rows padded to 32 bytes, depth rows padded to 24.
        let (w, h) = (5usize, 2usize);
        let mut color = vec![0xEEu8; 32 * h];
        let mut depth = vec![0xEEu8; 24 * h];
        for y in 0..h {
            for x in 0..w {
                let i = 32 * y + 4 * x;
                color[i..i + 4].copy_from_slice(&[(10 * y + x) as u8, 1, 2, 255]);
                let d = (y * w + x) as f32 * 0.5;
                depth[24 * y + 4 * x..][..4].copy_from_slice(&d.to_ne_bytes());
            }
        }
        let v = FrameView {
            time: 1.5,
            intrinsics: k(w as u32, h as u32),
            color: &color,
            channels: 4,
            color_stride: 32,
            depth: &depth,
            depth_stride: 24,
        };
        assert!(v.has_color() && v.has_depth());
        let f = v.to_frame();
        assert_eq!(f.time, 1.5);
        assert_eq!(f.rgb.len(), w * h * 3);
        for y in 0..h {
            for x in 0..w {
                let p = &f.rgb[3 * (y * w + x)..][..3];
                assert_eq!(p, &[(10 * y + x) as u8, 1, 2]);
                assert_eq!(f.depth[y * w + x], (y * w + x) as f32 * 0.5);
            }
        }
        // And a frame's own view gives the same frame back.
        assert_eq!(f.view().to_frame(), f);
    }

    #[test]
    fn short_buffers_give_no_rows() {
        let color = [0u8; 5 * 4 + 31];
        let v = FrameView {
            time: 0.0,
            intrinsics: k(5, 2),
            color: &color,
            channels: 4,
            color_stride: 32,
            depth: &[],
            depth_stride: 20,
        };
        assert!(v.color_row(0).is_some());
        assert!(v.color_row(1).is_none());
        assert!(!v.has_color() && !v.has_depth());
        let f = v.to_frame();
        assert!(f.rgb.is_empty() && f.depth.is_empty());
    }
}
