//! From a blob to a target estimate: bearing, range and the position in the robot frame.
//!
//! The camera convention (frames, the pixel's ray, the mount's transform) is
//! [`crate::types::camera`]'s, the only place it is written; this module uses it.
//!
//! * Bearing of a column: `atan((cx - u) / fx)`, left positive ([`Intrinsics::bearing_of`]).
//! * Ray distance from optical-axis depth: a pixel whose centre is (u + 0.5, v + 0.5) and whose
//!   depth is z lies at `z * sqrt(1 + ((u + 0.5 - cx) / fx)² + ((v + 0.5 - cy) / fy)²)` from the
//!   camera centre ([`ray_distance`]).
//! * Range of a blob: the median of its pixels' ray distances, non-finite depths skipped; for
//!   an even count the mean of the two middle values. Distances are f32 (relative error
//!   ~1e-7) and selected by their bit patterns, which order like the values. Robust to a few
//!   outliers (a background pixel at a silhouette edge counts once, whatever its depth).
//! * Target position: the point at that range along the ray through the blob's centroid,
//!   mapped through the mount into the robot frame; its planar (x_t, y_t) feed the paper's
//!   eq. 1 (theta = atan(y_t / x_t)) and eq. 2 (D = sqrt(x_t² + y_t²)).

use crate::types::Intrinsics;
pub use crate::types::camera::Mount;

/// Distance from the camera centre to the surface seen at pixel (u, v) (integer indices; the
/// ray goes through the pixel's centre) whose optical-axis depth is `z`, m.
pub fn ray_distance(intr: &Intrinsics, u: u32, v: u32, z: f64) -> f64 {
    let (a, b) = intr.slopes(u as f64 + 0.5, v as f64 + 0.5);
    z * (1.0 + a * a + b * b).sqrt()
}

/// Median of `values`, reordering them: the middle value, or for an even count the mean of the
/// two middle ones. `None` when empty. Values must not be NaN (they compare by `total_cmp`).
pub fn median_in_place(values: &mut [f64]) -> Option<f64> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let (lower, mid, _) = values.select_nth_unstable_by(n / 2, f64::total_cmp);
    let mid = *mid;
    if n % 2 == 1 {
        return Some(mid);
    }
    // The lower middle is the largest of the values below the selected one.
    let below = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(0.5 * (below + mid))
}

/// Median of positive `f32` values given by their bits (for non-negative floats, the bit
/// patterns order as the values, so integer selection works: cheaper than comparing floats).
/// The middle value, or for an even count the mean of the two middle ones; `None` when empty.
pub(crate) fn median_of_bits(bits: &mut [u32]) -> Option<f64> {
    let n = bits.len();
    if n == 0 {
        return None;
    }
    let (lower, mid, _) = bits.select_nth_unstable(n / 2);
    let mid = f32::from_bits(*mid) as f64;
    if n % 2 == 1 {
        return Some(mid);
    }
    let below = lower
        .iter()
        .copied()
        .max()
        .map_or(mid, |b| f32::from_bits(b) as f64);
    Some(0.5 * (below + mid))
}

/// Per-intrinsics tables for ray distances: `1 + tan²` of each row's pixel-centre ray and
/// `tan²` of each column's, in f32 (relative error ~1e-7: 3 µm at 30 m), rebuilt only when the
/// intrinsics change.
#[derive(Debug, Clone, Default)]
pub(crate) struct RayTables {
    intr: Option<Intrinsics>,
    col: Vec<f32>,
    row: Vec<f32>,
}

impl RayTables {
    fn update(&mut self, intr: &Intrinsics) {
        if self.intr.as_ref() == Some(intr) {
            return;
        }
        self.col.clear();
        // Pixel centres' rays; the sign of a slope does not matter once squared.
        self.col.extend((0..intr.width).map(|u| {
            let a = intr.slopes(u as f64 + 0.5, intr.cy).0;
            (a * a) as f32
        }));
        self.row.clear();
        self.row.extend((0..intr.height).map(|v| {
            let b = intr.slopes(intr.cx, v as f64 + 0.5).1;
            (1.0 + b * b) as f32
        }));
        self.intr = Some(*intr);
    }

    /// Pushes onto `out` the ray distance (as `f32` bits) of every pixel in `runs` (row, x0,
    /// x1 exclusive) with finite, positive depth. `depth_row(y)` gives row y's depth as
    /// native-endian `f32` bytes, `width * 4` of them; a missing row adds nothing.
    pub(crate) fn ray_distances<'a>(
        &mut self,
        intr: &Intrinsics,
        depth_row: impl Fn(usize) -> Option<&'a [u8]>,
        runs: impl Iterator<Item = (u32, u32, u32)>,
        out: &mut Vec<u32>,
    ) {
        self.update(intr);
        for (y, x0, x1) in runs {
            let rk = self.row[y as usize];
            let Some(line) =
                depth_row(y as usize).and_then(|r| r.get(4 * x0 as usize..4 * x1 as usize))
            else {
                continue;
            };
            for (z, &ck) in line
                .chunks_exact(4)
                .zip(&self.col[x0 as usize..x1 as usize])
            {
                let z = f32::from_ne_bytes([z[0], z[1], z[2], z[3]]);
                if z.is_finite() && z > 0.0 {
                    out.push((z * (rk + ck).sqrt()).to_bits());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn intr() -> Intrinsics {
        Intrinsics::from_hfov(320, 240, 130.0)
    }

    #[test]
    fn ray_distance_is_depth_on_the_axis_and_grows_off_it() {
        let i = Intrinsics {
            fx: 100.0,
            fy: 100.0,
            cx: 10.5,
            cy: 5.5,
            width: 21,
            height: 11,
        };
        assert_relative_eq!(ray_distance(&i, 10, 5, 2.0), 2.0);
        // Column 13's centre is 3 px right, row 1's 4 px up: tangents 0.03, 0.04.
        let expect = 2.0 * (1.0f64 + 0.03 * 0.03 + 0.04 * 0.04).sqrt();
        assert_relative_eq!(ray_distance(&i, 13, 1, 2.0), expect, max_relative = 1e-15);
    }

    #[test]
    fn median_odd_even_and_outliers() {
        assert_eq!(median_in_place(&mut []), None);
        assert_eq!(median_in_place(&mut [3.0]), Some(3.0));
        assert_eq!(median_in_place(&mut [5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(median_in_place(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
        let mut v = vec![2.0; 97];
        v.extend([0.01, 100.0, 1e9]);
        assert_eq!(median_in_place(&mut v), Some(2.0));
    }

    #[test]
    fn median_of_bits_orders_like_the_values() {
        let mut b: Vec<u32> = [3.0f32, 0.5, 2.0, 1e6, 1.5]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(median_of_bits(&mut b), Some(2.0));
        let mut b: Vec<u32> = [3.0f32, 0.5, 2.0, 1e6]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(median_of_bits(&mut b), Some(2.5)); // 0.5 2 3 1e6 -> (2 + 3) / 2
        assert_eq!(median_of_bits(&mut []), None);
    }

    #[test]
    fn tables_match_the_formula_and_skip_bad_depth() {
        let i = intr();
        let mut depth = vec![1.5f32; 320 * 240];
        depth[7 * 320 + 11] = f32::INFINITY;
        depth[7 * 320 + 12] = f32::NAN;
        let mut t = RayTables::default();
        let mut out = Vec::new();
        let bytes: &[u8] = bytemuck::cast_slice(&depth);
        let row = |y: usize| bytes.get(y * 320 * 4..)?.get(..320 * 4);
        t.ray_distances(&i, row, [(7u32, 10u32, 14u32)].into_iter(), &mut out);
        let out: Vec<f64> = out.iter().map(|b| f32::from_bits(*b) as f64).collect();
        assert_eq!(out.len(), 2);
        assert_relative_eq!(out[0], ray_distance(&i, 10, 7, 1.5), max_relative = 2e-7);
        assert_relative_eq!(out[1], ray_distance(&i, 13, 7, 1.5), max_relative = 2e-7);
    }
}
