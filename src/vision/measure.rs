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
                let sum = match ch {
                    4 => sum_rgb::<4>(px),
                    _ => sum_rgb::<3>(px),
                };
                for (a, v) in s.iter_mut().zip(sum) {
                    *a += v as u64;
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

/// Sums of R, G, B over pixels of `N` bytes (one run: at most 4096 pixels of 255, so u32
/// holds it); `N` a constant so that the loop is unrolled.
fn sum_rgb<const N: usize>(px: &[u8]) -> [u32; 3] {
    let mut s = [0u32; 3];
    for p in px.chunks_exact(N) {
        s[0] += p[0] as u32;
        s[1] += p[1] as u32;
        s[2] += p[2] as u32;
    }
    s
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{CameraDef, TrackerDef, VisionDef};
    use crate::types::{Frame, Intrinsics, TrackEventKind};
    use crate::vision::Detector;
    use approx::assert_relative_eq;

    const W: usize = 320;
    const H: usize = 240;
    const RED: [u8; 3] = [180, 15, 15];

    /// A grey frame whose surfaces all lie `dist` m from the camera centre; red where `f`.
    fn frame(dist: f64, f: impl Fn(usize, usize) -> bool) -> Frame {
        let i = Intrinsics::from_hfov(W as u32, H as u32, 130.0);
        let mut rgb = vec![0u8; W * H * 3];
        let mut depth = vec![0f32; W * H];
        for v in 0..H {
            for u in 0..W {
                let k = v * W + u;
                // A red of two shades, so that the mean is not any one pixel's.
                let red = [RED[0] + 20 * (u % 2) as u8, RED[1], RED[2]];
                rgb[3 * k..3 * k + 3].copy_from_slice(if f(u, v) {
                    &red
                } else {
                    &[110, 130, 110]
                });
                let a = (u as f64 + 0.5 - i.cx) / i.fx;
                let b = (v as f64 + 0.5 - i.cy) / i.fy;
                depth[k] = (dist / (1.0 + a * a + b * b).sqrt()) as f32;
            }
        }
        Frame {
            time: 0.0,
            intrinsics: i,
            rgb,
            depth,
        }
    }

    fn rect(x0: usize, y0: usize, x1: usize, y1: usize) -> impl Fn(usize, usize) -> bool {
        move |u, v| (x0..=x1).contains(&u) && (y0..=y1).contains(&v)
    }

    /// The frame as a camera readback: RGBA8, rows padded to 1536 bytes.
    fn padded(f: &Frame) -> (Vec<u8>, Vec<u8>) {
        const ROW: usize = 1536;
        let (mut color, mut depth) = (vec![0xA5u8; ROW * H], vec![0x5Au8; ROW * H]);
        for v in 0..H {
            for u in 0..W {
                let k = v * W + u;
                color[v * ROW + 4 * u..][..3].copy_from_slice(&f.rgb[3 * k..3 * k + 3]);
                color[v * ROW + 4 * u + 3] = 7;
                depth[v * ROW + 4 * u..][..4].copy_from_slice(&f.depth[k].to_ne_bytes());
            }
        }
        (color, depth)
    }

    fn labelled(view: &FrameView<'_>) -> Labeler {
        let rule = crate::vision::PixelRule::from_def(&VisionDef::default());
        let mut labeler = Labeler::new(rule, 12);
        labeler.label_view(view);
        labeler
    }

    fn measured(view: &FrameView<'_>, odom: Pose2) -> Measure {
        let mut m = Measure::default();
        let mut rays = RayTables::default();
        let mount = CameraDef::default().mount.mount();
        m.run(&labelled(view), &mut rays, &mount, view, odom);
        m
    }

    #[test]
    fn every_blob_is_measured_on_tight_and_padded_rows() {
        let f = frame(2.0, |u, v| {
            rect(100, 60, 139, 129)(u, v) || rect(0, 150, 9, 170)(u, v)
        });
        let (color, depth) = padded(&f);
        let view = FrameView {
            color: &color,
            channels: 4,
            color_stride: 1536,
            depth: &depth,
            depth_stride: 1536,
            ..f.view()
        };
        let odom = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let a = measured(&f.view(), odom);
        let b = measured(&view, odom);
        assert_eq!(a.candidates, b.candidates);
        assert_eq!(a.candidates.len(), 2);
        let (c, i) = (a.candidates[0], f.intrinsics);
        assert_eq!(c.pixels, 40 * 70);
        // Half the columns are 20 redder.
        assert_relative_eq!(c.color[0], RED[0] as f64 + 10.0, max_relative = 1e-12);
        assert_eq!((c.color[1], c.color[2]), (RED[1] as f64, RED[2] as f64));
        let range = a.ranges[a.blob_of[0]].expect("a range");
        assert_relative_eq!(range, 2.0, max_relative = 1e-6);
        let w = c.width.expect("whole in the image");
        let angle = (i.cx - 100.0).atan2(i.fx) - (i.cx - 140.0).atan2(i.fx);
        assert_relative_eq!(w, angle * range, max_relative = 1e-12);
        // The odometry pose maps the robot-frame point: turned a quarter, (x, y) -> (-y, x).
        let blob = labelled(&f.view()).blobs()[0];
        let (rx, ry) = robot_position(&CameraDef::default().mount.mount(), &f.view(), &blob, range);
        assert_relative_eq!(c.x, 1.0 - ry, epsilon = 1e-9);
        assert_relative_eq!(c.y, 2.0 + rx, epsilon = 1e-9);
        // The blob on the image's left edge has no width.
        assert_eq!(a.candidates[1].width, None);
    }

    #[test]
    fn the_detector_tracks_through_detect_view_at() {
        let cam = CameraDef::default();
        let mut d = Detector::new(&VisionDef::default(), &cam);
        assert_eq!(d.track_id(), None);
        let f = frame(2.0, |u, v| {
            rect(100, 60, 139, 129)(u, v) || rect(250, 60, 269, 99)(u, v)
        });
        let at = |t| {
            let mut f = f.clone();
            f.time = t;
            f
        };
        let odom = Pose2::new(0.0, 0.0, 0.0);
        let first = d
            .detect_view_at(&at(0.0).view(), odom, 0.0)
            .expect("a target");
        assert_eq!(
            first.pixels,
            40 * 70,
            "the track starts on the largest blob"
        );
        assert_eq!(d.track_id(), Some(1));
        // A frame later, the same blob.
        let second = d.detect_view_at(&at(1.0 / 15.0).view(), odom, 1.0 / 15.0);
        assert_eq!(second, Some(first));
        let mut ev = Vec::new();
        d.take_track_events(&mut ev);
        assert!(matches!(
            ev.as_slice(),
            [e] if matches!(e.kind, TrackEventKind::Started { id: 1, .. })
        ));
        d.take_track_events(&mut ev);
        assert_eq!(ev.len(), 1, "taken once");
        // Without depth no blob has a position: no target, the track is not fed.
        let no_depth = FrameView {
            depth: &[],
            ..f.view()
        };
        assert_eq!(d.detect_view_at(&no_depth, odom, 0.2), None);
        assert_eq!(d.track_id(), Some(1));
        assert!(d.tracker().is_some_and(|t| t.events().is_empty()));
        // Off, it is the image-space rule.
        let off = VisionDef {
            tracker: TrackerDef {
                enabled: false,
                ..TrackerDef::default()
            },
            ..VisionDef::default()
        };
        let mut a = Detector::new(&off, &cam);
        let mut b = Detector::new(&off, &cam);
        assert_eq!(
            a.detect_view_at(&f.view(), odom, 0.0),
            b.detect_view(&f.view())
        );
        assert_eq!(a.track_id(), None);
        assert!(a.tracker().is_none());
    }
}
