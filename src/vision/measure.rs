//! What the tracker needs of every blob of a frame (issue 16): its range, its position in the
//! odometry frame, its physical width and its mean colour, measured in one pass over the
//! blobs' runs on the frame where it lies ([`FrameView`]: RGB8 or padded RGBA8 rows).
//!
//! * Range: the median ray distance over the blob's pixels with finite depth, as for the
//!   target ([`super::target`]); a blob without one is no candidate.
//! * Position: the point at that range along the ray through the centroid, through the mount
//!   into the robot frame, then through the odometry pose at capture.
//! * Width: the angular width of the blob's box (from the left edge of its first column to the
//!   right edge of its last) times the range: the arc at its range, a fair measure of a
//!   body's width whatever its bearing (130 degrees of view: a pixel at the image's edge
//!   subtends a fifth of one at the centre). `None` for a blob that touches the image's left
//!   or right edge: its width is cut.
//! * Colour: the mean of the frame's 8-bit R, G, B (sRGB, as stored) over the blob's pixels.

use super::red::{Blob, Labeler};
use super::target::{self, Mount, RayTables};
use super::track::Candidate;
use crate::geom::Pose2;
use crate::types::FrameView;

/// Reused buffers for measuring a frame's blobs.
#[derive(Debug, Clone, Default)]
pub(crate) struct Measure {
    /// Per blob: ray distances as f32 bits.
    distances: Vec<Vec<u32>>,
    /// Per blob: sums of R, G, B.
    rgb: Vec<[u64; 3]>,
    /// Per blob: its range, when it has one.
    pub(crate) ranges: Vec<Option<f64>>,
    /// The candidates, and the blob index of each.
    pub(crate) candidates: Vec<Candidate>,
    pub(crate) blob_of: Vec<usize>,
}

impl Measure {
    /// Measures every blob the labeller kept in `frame`, seen from odometry pose `odom`: fills
    /// `ranges` (one per blob) and `candidates` with `blob_of` (the blobs with a range).
    pub(crate) fn run(
        &mut self,
        labeler: &Labeler,
        rays: &mut RayTables,
        mount: &Mount,
        frame: &FrameView<'_>,
        odom: Pose2,
    ) {
        let blobs = labeler.blobs();
        let n = blobs.len();
        if self.distances.len() < n {
            self.distances.resize_with(n, Vec::new);
        }
        for d in &mut self.distances[..n] {
            d.clear();
        }
        self.rgb.clear();
        self.rgb.resize(n, [0; 3]);
        let intr = frame.intrinsics;
        let ch = frame.channels;
        for (b, y, x0, x1) in labeler.labelled_runs() {
            rays.ray_distances(
                &intr,
                |y| frame.depth_row(y),
                std::iter::once((y, x0, x1)),
                &mut self.distances[b],
            );
            if let Some(px) = frame
                .color_row(y as usize)
                .and_then(|r| r.get(ch * x0 as usize..ch * x1 as usize))
            {
                let s = &mut self.rgb[b];
                for p in px.chunks_exact(ch) {
                    s[0] += p[0] as u64;
                    s[1] += p[1] as u64;
                    s[2] += p[2] as u64;
                }
            }
        }
        self.ranges.clear();
        self.candidates.clear();
        self.blob_of.clear();
        for (i, blob) in blobs.iter().enumerate() {
            let range = target::median_of_bits(&mut self.distances[i]);
            self.ranges.push(range);
            let Some(range) = range else {
                continue;
            };
            let (x, y) = robot_position(mount, frame, blob, range);
            let (x, y) = odom.transform_point(x, y);
            let k = 1.0 / blob.pixels.max(1) as f64;
            let s = self.rgb[i];
            self.candidates.push(Candidate {
                x,
                y,
                width: width_of(frame, blob, range),
                color: [s[0] as f64 * k, s[1] as f64 * k, s[2] as f64 * k],
                pixels: blob.pixels,
            });
            self.blob_of.push(i);
        }
    }
}

/// The physical width of `blob` at `range`, m; `None` when the image's side cuts it.
pub(crate) fn width_of(frame: &FrameView<'_>, blob: &Blob, range: f64) -> Option<f64> {
    let intr = &frame.intrinsics;
    let [x0, _, x1, _] = blob.bbox;
    if x0 == 0 || x1 + 1 >= intr.width {
        return None;
    }
    let angle = intr.bearing_of(x0 as f64) - intr.bearing_of(x1 as f64 + 1.0);
    Some(angle.abs() * range)
}

/// The blob's point at `range` along its centroid's ray, in the robot frame (x, y), m.
pub(crate) fn robot_position(
    mount: &Mount,
    frame: &FrameView<'_>,
    blob: &Blob,
    range: f64,
) -> (f64, f64) {
    let p = mount.to_robot(frame.intrinsics.pixel_ray(blob.cx, blob.cy) * range);
    (p.x, p.y)
}
