//! The detector's hot loop: one row of RGB8 (or RGBA8) pixels thresholded into a bit mask, one
//! bit a pixel (bit `u % 64` of word `u / 64` is column `u`). Two kernels give identical bits:
//! a portable one and, on x86-64 CPUs that have it (checked at run time), an AVX2 one that
//! deinterleaves 32 RGB pixels at a time with byte shuffles (RGBA needs none: 8 pixels fill a
//! register) and tests them with saturating subtractions.

use serde::Serialize;

use crate::scene::VisionDef;

/// The per-pixel colour rule: a pixel is red when `r >= r_min && g <= g_max && b <= b_max`
/// (all bounds inclusive, channels 0..255).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PixelRule {
    /// Least red value that passes.
    pub r_min: u8,
    /// Greatest green value that passes.
    pub g_max: u8,
    /// Greatest blue value that passes.
    pub b_max: u8,
}

impl PixelRule {
    /// The rule of a scene's `vision` section.
    pub fn from_def(def: &VisionDef) -> Self {
        Self {
            r_min: def.r_min,
            g_max: def.g_max,
            b_max: def.b_max,
        }
    }

    /// Whether one pixel is red. Branchless.
    #[inline(always)]
    pub fn is_red(&self, r: u8, g: u8, b: u8) -> bool {
        (r >= self.r_min) & (g <= self.g_max) & (b <= self.b_max)
    }
}

/// Which threshold kernel a [`Detector`](super::Detector) runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// Plain Rust, any CPU.
    Portable,
    /// x86-64 AVX2, 32 pixels a step; only where the CPU reports AVX2.
    Avx2,
}

impl Kernel {
    /// The fastest kernel this CPU runs.
    pub fn best() -> Kernel {
        if Kernel::Avx2.is_available() {
            Kernel::Avx2
        } else {
            Kernel::Portable
        }
    }

    /// Whether this CPU can run the kernel.
    pub fn is_available(self) -> bool {
        match self {
            Kernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2 => false,
        }
    }
}

/// Words of 64 bits that hold one mask row of `width` pixels.
pub(crate) fn words_per_row(width: usize) -> usize {
    width.div_ceil(64)
}

/// A pixel rule laid out for the portable kernels: per byte of a 64-pixel chunk (192 bytes of
/// RGB, 256 of RGBA), the least and greatest value that passes (r: r_min..=255; g: 0..=g_max;
/// b: 0..=b_max; alpha: anything).
#[derive(Debug, Clone)]
pub(crate) struct Thresholds {
    pub(crate) rule: PixelRule,
    lo: [u8; 192],
    hi: [u8; 192],
    rgba_lo: [u8; 256],
    rgba_hi: [u8; 256],
}

impl Thresholds {
    pub(crate) fn new(rule: PixelRule) -> Self {
        let (mut lo, mut hi) = ([0u8; 192], [0u8; 192]);
        for j in 0..192 {
            (lo[j], hi[j]) = match j % 3 {
                0 => (rule.r_min, 255),
                1 => (0, rule.g_max),
                _ => (0, rule.b_max),
            };
        }
        let (mut rgba_lo, mut rgba_hi) = ([0u8; 256], [255u8; 256]);
        for j in 0..256 {
            match j % 4 {
                0 => rgba_lo[j] = rule.r_min,
                1 => rgba_hi[j] = rule.g_max,
                2 => rgba_hi[j] = rule.b_max,
                _ => {}
            }
        }
        Self {
            rule,
            lo,
            hi,
            rgba_lo,
            rgba_hi,
        }
    }
}

/// Thresholds one row: `rgb` holds `width * 3` bytes, `out` `words_per_row(width)` words.
/// Bits past the row's end are zero. An unavailable `kernel` (see [`Kernel::is_available`])
/// falls back to the portable one.
pub(crate) fn threshold_row(kernel: Kernel, th: &Thresholds, rgb: &[u8], out: &mut [u64]) {
    debug_assert_eq!(out.len(), words_per_row(rgb.len() / 3));
    match kernel {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 if Kernel::Avx2.is_available() => {
            // SAFETY: the CPU reports AVX2 (checked just above; the check is a cached load).
            unsafe { avx2::row(&th.rule, rgb, out) }
        }
        _ => row_portable(th, rgb, out),
    }
}

/// Thresholds one row of RGBA8 pixels (the alpha byte ignored): `rgba` holds `width * 4`
/// bytes, `out` `words_per_row(width)` words. The same bits as [`threshold_row`] on the row's
/// RGB bytes.
pub(crate) fn threshold_row_rgba(kernel: Kernel, th: &Thresholds, rgba: &[u8], out: &mut [u64]) {
    debug_assert_eq!(out.len(), words_per_row(rgba.len() / 4));
    match kernel {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 if Kernel::Avx2.is_available() => {
            // SAFETY: the CPU reports AVX2 (checked just above; the check is a cached load).
            unsafe { avx2::row_rgba(&th.rule, rgba, out) }
        }
        _ => row_rgba_portable(th, rgba, out),
    }
}

/// The portable RGBA kernel, 64 pixels (256 bytes) a step, in loops the compiler vectorises:
/// every byte against its channel's bounds (the alpha byte always passes), a pixel passing when
/// its four bytes all do, then eight verdict bytes at a time packed to bits by a multiplication.
fn row_rgba_portable(th: &Thresholds, rgba: &[u8], out: &mut [u64]) {
    out.fill(0);
    for (w, chunk) in out.iter_mut().zip(rgba.chunks(256)) {
        let mut pass = [0u8; 256];
        for (p, (&x, (&lo, &hi))) in pass
            .iter_mut()
            .zip(chunk.iter().zip(th.rgba_lo.iter().zip(&th.rgba_hi)))
        {
            *p = ((x >= lo) & (x <= hi)) as u8;
        }
        let mut verdict = [0u8; 64];
        for (v, q) in verdict.iter_mut().zip(pass.chunks_exact(4)) {
            *v = (u32::from_le_bytes([q[0], q[1], q[2], q[3]]) == 0x0101_0101) as u8;
        }
        let mut bits = 0u64;
        for (g, group) in verdict.chunks_exact(8).enumerate() {
            bits |= pack8(le64(group)) << (8 * g);
        }
        // Pixels past a short last chunk compared zero bytes: clear their bits.
        let n = chunk.len() / 4;
        *w = if n < 64 {
            bits & ((1u64 << n) - 1)
        } else {
            bits
        };
    }
}

/// Pixel of each byte of the packed group word in [`row_portable`]: byte k holds pixel
/// `GROUP_ORDER[k]` of its 8.
const GROUP_ORDER: [u32; 8] = [0, 3, 6, 1, 4, 7, 2, 5];

/// Reorders the 8 bits packed from a group word into pixel order.
const UNSCRAMBLE: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut v = 0;
    while v < 256 {
        let mut k = 0;
        while k < 8 {
            if v & (1 << k) != 0 {
                t[v] |= 1 << GROUP_ORDER[k];
            }
            k += 1;
        }
        v += 1;
    }
    t
};

/// Gathers eight 0/1 bytes into eight bits: byte i (at bit 8i) moves to bit 56 + i. The
/// multiplier's terms 2^(56 - 7i) put every other product at a distinct lower bit: no carries.
#[inline(always)]
fn pack8(x: u64) -> u64 {
    x.wrapping_mul(0x0102_0408_1020_4080) >> 56
}

fn le64(b: &[u8]) -> u64 {
    let mut le = [0u8; 8];
    le.copy_from_slice(&b[..8]);
    u64::from_le_bytes(le)
}

/// The portable kernel, 64 pixels (192 bytes) a step, in loops the compiler vectorises:
/// 1. every byte against its channel's bounds (contiguous, no deinterleaving);
/// 2. each byte ANDed with the next two, so byte 3p holds pixel p's verdict;
/// 3. per 8 pixels, bytes 0, 3, .., 21 picked by masks from three words into one word (in a
///    scrambled but fixed order), packed to bits by a multiplication, unscrambled by a table.
fn row_portable(th: &Thresholds, rgb: &[u8], out: &mut [u64]) {
    const M: [u64; 3] = [
        0x0001_0000_0100_0001,
        0x0100_0001_0000_0100,
        0x0000_0100_0001_0000,
    ];
    let width = rgb.len() / 3;
    let full = width / 64;
    let mut pass = [0u8; 194]; // two bytes of zero padding for step 2
    let mut verdict = [0u8; 192];
    for (k, chunk) in rgb.chunks_exact(192).take(full).enumerate() {
        for (p, (&x, (&lo, &hi))) in pass
            .iter_mut()
            .zip(chunk.iter().zip(th.lo.iter().zip(&th.hi)))
        {
            *p = ((x >= lo) & (x <= hi)) as u8;
        }
        for (j, v) in verdict.iter_mut().enumerate() {
            *v = pass[j] & pass[j + 1] & pass[j + 2];
        }
        let mut w = 0u64;
        for (g, group) in verdict.chunks_exact(24).enumerate() {
            let c = (le64(&group[0..]) & M[0])
                | (le64(&group[8..]) & M[1])
                | (le64(&group[16..]) & M[2]);
            w |= (UNSCRAMBLE[pack8(c) as usize] as u64) << (8 * g);
        }
        out[k] = w;
    }
    if full < out.len() {
        let mut w = 0u64;
        for (i, p) in rgb[192 * full..].chunks_exact(3).enumerate() {
            w |= (th.rule.is_red(p[0], p[1], p[2]) as u64) << i;
        }
        out[full] = w;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::PixelRule;
    use std::arch::x86_64::*;

    /// pshufb masks that gather one channel of 16 RGB pixels (48 bytes in three 16-byte
    /// registers a, b, c) into one register; -1 zeroes a byte. Channel k of pixel p is byte
    /// 3p + k of the 48.
    const fn gather(channel: usize, reg: usize) -> [i8; 16] {
        let mut m = [-1i8; 16];
        let mut p = 0;
        while p < 16 {
            let byte = 3 * p + channel;
            if byte / 16 == reg {
                m[p] = (byte % 16) as i8;
            }
            p += 1;
        }
        m
    }
    const MASKS: [[[i8; 16]; 3]; 3] = [
        [gather(0, 0), gather(0, 1), gather(0, 2)],
        [gather(1, 0), gather(1, 1), gather(1, 2)],
        [gather(2, 0), gather(2, 1), gather(2, 2)],
    ];

    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn lanes(m: &[i8; 16]) -> __m256i {
        // SAFETY: reads 16 bytes from a 16-byte array.
        unsafe { _mm256_broadcastsi128_si256(_mm_loadu_si128(m.as_ptr() as *const __m128i)) }
    }

    /// Two 16-byte loads, at `p` (low lane) and `p + 48` (high lane).
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn load2(p: *const u8) -> __m256i {
        // SAFETY: the caller guarantees p .. p + 64 is in bounds.
        unsafe {
            let lo = _mm_loadu_si128(p as *const __m128i);
            let hi = _mm_loadu_si128(p.add(48) as *const __m128i);
            _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(lo), hi)
        }
    }

    /// One channel of the 32 pixels in a, b, c.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn plane(a: __m256i, b: __m256i, c: __m256i, m: &[__m256i; 3]) -> __m256i {
        let x = _mm256_or_si256(_mm256_shuffle_epi8(a, m[0]), _mm256_shuffle_epi8(b, m[1]));
        _mm256_or_si256(x, _mm256_shuffle_epi8(c, m[2]))
    }

    /// The AVX2 kernel. Each 256-bit step holds 32 pixels: pixels 0..16 in the low 128-bit
    /// lanes, 16..32 in the high ones, so the in-lane byte shuffles deinterleave both halves.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn row(rule: &PixelRule, rgb: &[u8], out: &mut [u64]) {
        let width = rgb.len() / 3;
        out.fill(0);
        let m: [[__m256i; 3]; 3] = unsafe {
            [
                [
                    lanes(&MASKS[0][0]),
                    lanes(&MASKS[0][1]),
                    lanes(&MASKS[0][2]),
                ],
                [
                    lanes(&MASKS[1][0]),
                    lanes(&MASKS[1][1]),
                    lanes(&MASKS[1][2]),
                ],
                [
                    lanes(&MASKS[2][0]),
                    lanes(&MASKS[2][1]),
                    lanes(&MASKS[2][2]),
                ],
            ]
        };
        let r_min = _mm256_set1_epi8(rule.r_min as i8);
        let g_max = _mm256_set1_epi8(rule.g_max as i8);
        let b_max = _mm256_set1_epi8(rule.b_max as i8);
        let zero = _mm256_setzero_si256();
        let blocks = width / 32;
        for k in 0..blocks {
            // SAFETY: block k reads bytes 96k .. 96k + 96, inside rgb since k < width / 32.
            let (a, b, c) = unsafe {
                let p = rgb.as_ptr().add(96 * k);
                (load2(p), load2(p.add(16)), load2(p.add(32)))
            };
            let (r, g, b) = (
                plane(a, b, c, &m[0]),
                plane(a, b, c, &m[1]),
                plane(a, b, c, &m[2]),
            );
            // Saturating u8 subtraction is zero exactly where the test passes:
            // r_min - r == 0 <=> r >= r_min; g - g_max == 0 <=> g <= g_max.
            let bad = _mm256_or_si256(
                _mm256_or_si256(_mm256_subs_epu8(r_min, r), _mm256_subs_epu8(g, g_max)),
                _mm256_subs_epu8(b, b_max),
            );
            let bits = _mm256_movemask_epi8(_mm256_cmpeq_epi8(bad, zero)) as u32 as u64;
            let u = 32 * k;
            out[u / 64] |= bits << (u % 64);
        }
        for u in 32 * blocks..width {
            let p = &rgb[3 * u..3 * u + 3];
            out[u / 64] |= (rule.is_red(p[0], p[1], p[2]) as u64) << (u % 64);
        }
    }

    /// The AVX2 RGBA kernel: 8 pixels a 256-bit load. Per 32-bit lane (one pixel, R in its low
    /// byte) the bounds are (r_min, 0, 0, 0) and (255, g_max, b_max, 255): the saturating
    /// differences are all zero exactly where the pixel passes, whatever its alpha.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn row_rgba(rule: &PixelRule, rgba: &[u8], out: &mut [u64]) {
        let width = rgba.len() / 4;
        out.fill(0);
        let lo = _mm256_set1_epi32(i32::from_le_bytes([rule.r_min, 0, 0, 0]));
        let hi = _mm256_set1_epi32(i32::from_le_bytes([255, rule.g_max, rule.b_max, 255]));
        let zero = _mm256_setzero_si256();
        let blocks = width / 8;
        for k in 0..blocks {
            // SAFETY: block k reads bytes 32k .. 32k + 32, inside rgba since k < width / 8.
            let v = unsafe { _mm256_loadu_si256(rgba.as_ptr().add(32 * k) as *const __m256i) };
            let bad = _mm256_or_si256(_mm256_subs_epu8(lo, v), _mm256_subs_epu8(v, hi));
            let pass = _mm256_cmpeq_epi32(bad, zero);
            let bits = _mm256_movemask_ps(_mm256_castsi256_ps(pass)) as u32 as u64;
            let u = 8 * k;
            out[u / 64] |= bits << (u % 64);
        }
        for u in 8 * blocks..width {
            let p = &rgba[4 * u..4 * u + 3];
            out[u / 64] |= (rule.is_red(p[0], p[1], p[2]) as u64) << (u % 64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RGB rows' pixels with a fourth byte that changes from pixel to pixel.
    fn with_alpha(rgb: &[u8]) -> Vec<u8> {
        rgb.chunks_exact(3)
            .enumerate()
            .flat_map(|(i, p)| [p[0], p[1], p[2], (i * 37) as u8])
            .collect()
    }

    fn rule() -> PixelRule {
        PixelRule {
            r_min: 100,
            g_max: 60,
            b_max: 60,
        }
    }

    #[test]
    fn portable_marks_exactly_the_red_pixels() {
        // 70 pixels: one word and a partial one; red at 0, 63, 64, 69.
        let mut rgb = vec![0u8; 70 * 3];
        for u in [0usize, 63, 64, 69] {
            rgb[3 * u] = 200;
        }
        let mut out = vec![0u64; 2];
        threshold_row(Kernel::Portable, &Thresholds::new(rule()), &rgb, &mut out);
        assert_eq!(out[0], 1 | (1 << 63));
        assert_eq!(out[1], 1 | (1 << 5));
    }

    #[test]
    fn kernels_agree_on_every_byte_pattern() {
        // Without AVX2 the second kernel falls back to the portable one: still checked
        // against the pixel rule.
        // Pseudo-random rows of odd widths, values clustered around the thresholds, so every
        // lane of every shuffle meets both outcomes.
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let near = [0u8, 59, 60, 61, 99, 100, 101, 255];
        for rule in [
            rule(),
            PixelRule {
                r_min: 0,
                g_max: 255,
                b_max: 0,
            },
            PixelRule {
                r_min: 255,
                g_max: 0,
                b_max: 255,
            },
        ] {
            for width in [1usize, 31, 32, 33, 64, 95, 96, 100, 320, 641] {
                for _ in 0..20 {
                    let rgb: Vec<u8> = (0..width * 3)
                        .map(|_| {
                            let x = next();
                            if x & 1 == 0 {
                                near[(x >> 8) as usize % near.len()]
                            } else {
                                (x >> 16) as u8
                            }
                        })
                        .collect();
                    let n = words_per_row(width);
                    let th = Thresholds::new(rule);
                    let (mut a, mut b) = (vec![!0u64; n], vec![!0u64; n]);
                    threshold_row(Kernel::Portable, &th, &rgb, &mut a);
                    threshold_row(Kernel::Avx2, &th, &rgb, &mut b);
                    assert_eq!(a, b, "width {width}");
                    // RGBA, both kernels: the same bits whatever the alpha byte holds.
                    let rgba = with_alpha(&rgb);
                    for kernel in [Kernel::Portable, Kernel::Avx2] {
                        let mut c = vec![!0u64; n];
                        threshold_row_rgba(kernel, &th, &rgba, &mut c);
                        assert_eq!(a, c, "width {width} rgba {kernel:?}");
                    }
                    // And both agree with the rule applied pixel by pixel.
                    for (u, p) in rgb.chunks_exact(3).enumerate() {
                        let bit = (a[u / 64] >> (u % 64)) & 1 == 1;
                        assert_eq!(bit, rule.is_red(p[0], p[1], p[2]), "width {width} u {u}");
                    }
                }
            }
        }
    }
}
