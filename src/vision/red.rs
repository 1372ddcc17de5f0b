//! Red pixels, their connected blobs, and the choice of the target blob.
//!
//! A frame is thresholded row by row into a bit mask ([`super::mask`]), each row's bits become
//! runs (maximal horizontal stretches of red pixels), and runs that touch runs of the row above
//! are merged with union-find: run-based connected-component labelling, whose cost follows the
//! number of runs rather than of pixels. Blob statistics (count, box, first and second moments)
//! are summed per run in closed form, in integers, so they are exact.
//!
//! Connectivity is 8 by default (diagonal neighbours join: an anti-aliased silhouette edge
//! stays one blob); 4 is available.

use serde::Serialize;

use super::mask::{self, Kernel};
// The rule is the threshold's; re-exported under its old path.
pub use super::mask::PixelRule;
use crate::types::FrameView;

/// Which neighbours join pixels into one blob.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Connectivity {
    /// Left, right, up, down.
    Four,
    /// The four and the diagonals. The default.
    #[default]
    Eight,
}

/// One connected set of red pixels, with what CoppeliaSim's blob detection reports (there
/// relSize, cx, cy, w, h and orientation are relative to the image; here cx, cy, w, h are px).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Blob {
    /// Pixels in the blob.
    pub pixels: u32,
    /// Bounding box (x0, y0, x1, y1), px, inclusive.
    pub bbox: [u32; 4],
    /// Box width, px (`x1 - x0 + 1`).
    pub w: u32,
    /// Box height, px (`y1 - y0 + 1`).
    pub h: u32,
    /// Centroid column, px, continuous: pixel u's centre is u + 0.5.
    pub cx: f64,
    /// Centroid row, px, continuous (row 0 at the top).
    pub cy: f64,
    /// Pixels over image pixels (CoppeliaSim's relSize), 0..1.
    pub rel_size: f64,
    /// Angle of the major axis from the image's +u axis, rad, in (-pi/2, pi/2], counter-
    /// clockwise as the image is viewed (towards row 0): `0.5 atan2(-2 mu11, mu20 - mu02)`.
    /// 0 for a blob with no preferred axis (a disc or a square).
    pub orientation: f64,
    /// Central second moments (mu20, mu02, mu11), px², per pixel (variances and covariance
    /// of column and row).
    pub moments: [f64; 3],
}

/// A run: columns `x0 .. x1` (end exclusive) of row `y`, all red.
#[derive(Debug, Clone, Copy)]
struct Run {
    y: u32,
    x0: u32,
    x1: u32,
}

/// Sums over a provisional blob's pixels (column u and row v as integers).
#[derive(Debug, Clone, Copy)]
struct Acc {
    n: u64,
    su: u64,
    sv: u64,
    suu: u64,
    svv: u64,
    suv: u64,
    bbox: [u32; 4],
}

/// Sum of k for k in 0..=n, and of k².
fn s1(n: u64) -> u64 {
    n * (n + 1) / 2
}
fn s2(n: u64) -> u64 {
    n * (n + 1) * (2 * n + 1) / 6
}

impl Acc {
    fn new(r: &Run) -> Self {
        let mut a = Acc {
            n: 0,
            su: 0,
            sv: 0,
            suu: 0,
            svv: 0,
            suv: 0,
            bbox: [r.x0, r.y, r.x1 - 1, r.y],
        };
        a.add(r);
        a
    }

    fn add(&mut self, r: &Run) {
        let (x0, x1, y) = (r.x0 as u64, r.x1 as u64, r.y as u64);
        let n = x1 - x0;
        // Columns x0 ..= x1 - 1: closed-form sums of u and u².
        let su = s1(x1 - 1) - if x0 > 0 { s1(x0 - 1) } else { 0 };
        let suu = s2(x1 - 1) - if x0 > 0 { s2(x0 - 1) } else { 0 };
        self.n += n;
        self.su += su;
        self.suu += suu;
        self.sv += n * y;
        self.svv += n * y * y;
        self.suv += su * y;
        self.bbox[0] = self.bbox[0].min(r.x0);
        self.bbox[1] = self.bbox[1].min(r.y);
        self.bbox[2] = self.bbox[2].max(r.x1 - 1);
        self.bbox[3] = self.bbox[3].max(r.y);
    }

    fn blob(&self, image_pixels: f64) -> Blob {
        let n = self.n as f64;
        // Central moments from exact integer numerators: n² mu20 = n suu - su², and so on
        // (i128: no overflow for any image), so symmetric blobs give exact zeros.
        let (ni, su, sv) = (self.n as i128, self.su as i128, self.sv as i128);
        let n20 = ni * self.suu as i128 - su * su;
        let n02 = ni * self.svv as i128 - sv * sv;
        let n11 = ni * self.suv as i128 - su * sv;
        let nn = n * n;
        let [x0, y0, x1, y1] = self.bbox;
        Blob {
            pixels: self.n as u32,
            bbox: self.bbox,
            w: x1 - x0 + 1,
            h: y1 - y0 + 1,
            cx: self.su as f64 / n + 0.5,
            cy: self.sv as f64 / n + 0.5,
            rel_size: n / image_pixels,
            orientation: orientation((n20 - n02) as f64, -2.0 * n11 as f64),
            moments: [n20 as f64 / nn, n02 as f64 / nn, n11 as f64 / nn],
        }
    }
}

/// Major-axis angle, (-pi/2, pi/2], from `dx = mu20 - mu02` and `dy = -2 mu11` (any common
/// positive scale): v grows downwards, so mu11's sign flips to make the angle counter-
/// clockwise as viewed. 0 when both are zero (no preferred axis).
fn orientation(dx: f64, dy: f64) -> f64 {
    if dx == 0.0 && dy == 0.0 {
        return 0.0;
    }
    // atan2 is in (-pi, pi]; -pi only for dy = -0.0, which `+ 0.0` turns into +0.0.
    0.5 * (dy + 0.0).atan2(dx)
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let gp = parent[parent[x as usize] as usize];
        parent[x as usize] = gp;
        x = gp;
    }
    x
}

/// Joins two sets; the smaller run index becomes the root, so a set's root is its first run in
/// raster order and labels come out in the order of each blob's first pixel.
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

const NONE: u32 = u32::MAX;

/// Finds the blobs of a frame. Holds every buffer it needs between frames: after the first
/// frames of a size, labelling allocates nothing.
#[derive(Debug, Clone)]
pub struct Labeler {
    /// The colour rule.
    pub rule: PixelRule,
    /// Which neighbours join.
    pub connectivity: Connectivity,
    /// Blobs with fewer pixels are dropped.
    pub min_blob_pixels: u32,
    kernel: Kernel,
    thresholds: mask::Thresholds,
    row_bits: Vec<u64>,
    runs: Vec<Run>,
    parent: Vec<u32>,
    /// Per run: index into `accs` while summing, then into `blobs` (or NONE when dropped).
    run_label: Vec<u32>,
    accs: Vec<Acc>,
    acc_blob: Vec<u32>,
    blobs: Vec<Blob>,
}

impl Labeler {
    /// A labeller with the given rule, 8-connectivity and the fastest kernel of this CPU.
    pub fn new(rule: PixelRule, min_blob_pixels: u32) -> Self {
        Self {
            rule,
            connectivity: Connectivity::Eight,
            min_blob_pixels,
            kernel: Kernel::best(),
            thresholds: mask::Thresholds::new(rule),
            row_bits: Vec::new(),
            runs: Vec::new(),
            parent: Vec::new(),
            run_label: Vec::new(),
            accs: Vec::new(),
            acc_blob: Vec::new(),
            blobs: Vec::new(),
        }
    }

    /// Uses `kernel` for thresholding, or the portable one if this CPU lacks it.
    pub fn set_kernel(&mut self, kernel: Kernel) {
        self.kernel = if kernel.is_available() {
            kernel
        } else {
            Kernel::Portable
        };
    }

    /// The threshold kernel in use.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The blobs of the last labelled image with at least `min_blob_pixels` pixels, in raster
    /// order of their first pixel.
    pub fn blobs(&self) -> &[Blob] {
        &self.blobs
    }

    /// Finds the blobs of an RGB8 image, `width * height * 3` bytes, row 0 at the top. An image
    /// whose buffer is shorter than that gives no blobs.
    pub fn label(&mut self, rgb: &[u8], width: usize, height: usize) -> &[Blob] {
        let stride = width * 3;
        self.label_rows(width, height, 3, |y| rgb.get(y * stride..)?.get(..stride))
    }

    /// Finds the blobs of a frame's colour, RGB8 or RGBA8, padded rows or not. A view whose
    /// buffer does not hold every row gives no blobs.
    pub fn label_view(&mut self, v: &FrameView<'_>) -> &[Blob] {
        self.label_rows(v.width(), v.height(), v.channels, |y| v.color_row(y))
    }

    /// The labelling: `row(y)` gives row y's `width * channels` bytes.
    fn label_rows<'a>(
        &mut self,
        width: usize,
        height: usize,
        channels: usize,
        row: impl Fn(usize) -> Option<&'a [u8]>,
    ) -> &[Blob] {
        self.runs.clear();
        self.parent.clear();
        self.blobs.clear();
        if width == 0 || height == 0 || !matches!(channels, 3 | 4) {
            return &self.blobs;
        }
        if self.thresholds.rule != self.rule {
            self.thresholds = mask::Thresholds::new(self.rule);
        }
        let words = mask::words_per_row(width);
        self.row_bits.resize(words, 0);
        let eight = (self.connectivity == Connectivity::Eight) as u32;
        let mut prev = 0..0;
        for y in 0..height {
            // A buffer that ends before the last row gives no blobs.
            let Some(px) = row(y).filter(|r| r.len() == width * channels) else {
                self.runs.clear();
                self.parent.clear();
                return &self.blobs;
            };
            if channels == 4 {
                mask::threshold_row_rgba(self.kernel, &self.thresholds, px, &mut self.row_bits);
            } else {
                mask::threshold_row(self.kernel, &self.thresholds, px, &mut self.row_bits);
            }
            let start = self.runs.len();
            push_runs(&self.row_bits, y as u32, width as u32, &mut self.runs);
            let cur = start..self.runs.len();
            self.parent.extend(cur.start as u32..cur.end as u32);
            // Two-pointer sweep over the rows' runs, both sorted by column: runs touch when
            // their column spans overlap, or (8-connected) meet at a corner.
            let (mut i, mut j) = (prev.start, cur.start);
            while i < prev.end && j < cur.end {
                let (p, c) = (self.runs[i], self.runs[j]);
                if p.x0 < c.x1 + eight && c.x0 < p.x1 + eight {
                    union(&mut self.parent, i as u32, j as u32);
                }
                if p.x1 < c.x1 {
                    i += 1;
                } else {
                    j += 1;
                }
            }
            prev = cur;
        }
        self.collect(width * height);
        &self.blobs
    }

    /// Sums runs into blobs (roots come first in raster order), then keeps the big ones.
    fn collect(&mut self, image_pixels: usize) {
        self.accs.clear();
        self.run_label.clear();
        for i in 0..self.runs.len() {
            let root = find(&mut self.parent, i as u32) as usize;
            let run = self.runs[i];
            let label = if root == i {
                self.accs.push(Acc::new(&run));
                (self.accs.len() - 1) as u32
            } else {
                // The root is an earlier run, already labelled.
                let l = self.run_label[root];
                self.accs[l as usize].add(&run);
                l
            };
            self.run_label.push(label);
        }
        self.acc_blob.clear();
        for acc in &self.accs {
            if acc.n >= self.min_blob_pixels as u64 {
                self.acc_blob.push(self.blobs.len() as u32);
                self.blobs.push(acc.blob(image_pixels as f64));
            } else {
                self.acc_blob.push(NONE);
            }
        }
        for l in &mut self.run_label {
            *l = self.acc_blob[*l as usize];
        }
    }

    /// The pixels of blob `index` of the last image, as runs `(row, x0, x1)`, columns
    /// `x0 .. x1` (end exclusive).
    pub fn blob_runs(&self, index: usize) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        self.runs
            .iter()
            .zip(&self.run_label)
            .filter(move |(_, l)| **l as usize == index)
            .map(|(r, _)| (r.y, r.x0, r.x1))
    }
}

impl Labeler {
    /// Every run of the last image that lies in a kept blob, as `(blob, row, x0, x1)`
    /// (columns `x0 .. x1`, end exclusive), in raster order: one pass over all blobs' pixels.
    pub fn labelled_runs(&self) -> impl Iterator<Item = (usize, u32, u32, u32)> + '_ {
        self.runs
            .iter()
            .zip(&self.run_label)
            .filter(|(_, l)| **l != NONE)
            .map(|(r, l)| (*l as usize, r.y, r.x0, r.x1))
    }
}

/// Appends row `y`'s runs, found from its mask words by counting trailing zeros and ones.
fn push_runs(words: &[u64], y: u32, width: u32, runs: &mut Vec<Run>) {
    let mut open: Option<u32> = None;
    for (wi, &w) in words.iter().enumerate() {
        let base = 64 * wi as u32;
        let mut bit = 0u32;
        while bit < 64 {
            match open {
                None => {
                    let ones = w >> bit;
                    if ones == 0 {
                        break;
                    }
                    bit += ones.trailing_zeros();
                    open = Some(base + bit);
                }
                Some(x0) => {
                    let zeros = !w >> bit;
                    if zeros == 0 {
                        break; // the run goes on into the next word
                    }
                    bit += zeros.trailing_zeros();
                    runs.push(Run {
                        y,
                        x0,
                        x1: base + bit,
                    });
                    open = None;
                }
            }
        }
    }
    if let Some(x0) = open {
        runs.push(Run { y, x0, x1: width });
    }
}

/// How the target is picked among blobs; see [`choose_target`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetRule {
    /// Blobs of at least this fraction of the largest blob's pixels are "comparable": when a
    /// track exists, the comparable blob nearest the track wins. Default 0.5.
    pub comparable_fraction: f64,
}

impl Default for TargetRule {
    fn default() -> Self {
        Self {
            comparable_fraction: 0.5,
        }
    }
}

/// Picks the target among `blobs`: without a track, the largest (ties: the first in raster
/// order). With a track (the centroid, px, of the previous target), the blob nearest it by
/// centroid distance among those with at least `comparable_fraction` of the largest's pixels
/// (ties: the larger, then the first). A blob much smaller than the largest never wins: a
/// shrinking, half-hidden person loses to a distractor twice its size.
pub fn choose_target(
    blobs: &[Blob],
    track: Option<(f64, f64)>,
    rule: &TargetRule,
) -> Option<usize> {
    let mut largest: Option<usize> = None;
    for (i, b) in blobs.iter().enumerate() {
        if largest.is_none_or(|l| b.pixels > blobs[l].pixels) {
            largest = Some(i);
        }
    }
    let largest = largest?;
    let Some((tx, ty)) = track else {
        return Some(largest);
    };
    let floor = rule.comparable_fraction * blobs[largest].pixels as f64;
    let mut best = largest;
    let mut best_d = f64::INFINITY;
    for (i, b) in blobs.iter().enumerate() {
        if (b.pixels as f64) < floor {
            continue;
        }
        let d = (b.cx - tx).hypot(b.cy - ty);
        if d < best_d || (d == best_d && b.pixels > blobs[best].pixels) {
            best = i;
            best_d = d;
        }
    }
    Some(best)
}

#[cfg(test)]
#[path = "red_tests.rs"]
mod tests;
