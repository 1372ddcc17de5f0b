//! The red-target detector: the paper's vision sensor path, from camera pixels to the angle
//! theta (eq. 1) and distance D (eq. 2) that drive the follower. Pure code, no GPU.
//!
//! A [`Detector`] runs, per [`Frame`]:
//! 1. the pixel rule ([`red::PixelRule`]: `r >= r_min && g <= g_max && b <= b_max`, bounds
//!    inclusive, from the scene's `vision` section) into a bit mask, row by row
//!    ([`mask`], AVX2 where the CPU has it);
//! 2. run-based connected components, 8-connected by default ([`red::Labeler`]); blobs under
//!    `min_blob_pixels` are dropped;
//! 3. the choice of the target blob ([`red::choose_target`]);
//! 4. bearing, range and robot-frame position ([`target`]).
//!
//! # Several red objects
//! The paper assumed one red object in view. When there are more, every blob of at least
//! `min_blob_pixels` is reported by [`Detector::blobs`], and the target is:
//! * with no track: the largest blob;
//! * with a track (the previous target's centroid, kept for [`TRACK_MEMORY_FRAMES`] frames
//!   without a target, cleared by [`Detector::reset_track`]): among the blobs with at least
//!   half the largest's pixels ([`red::TargetRule::comparable_fraction`]), the one whose
//!   centroid is nearest the track's, in px. A person walking past a red box of similar size
//!   stays the target; a much larger red object wins over a small one even when tracked.
//!
//! With the tracker on (`vision.tracker.enabled`, the default) a run detects through
//! [`Detector::detect_view_at`], which is given the odometry pose and time of capture: every
//! blob is measured (`measure.rs`: range, odometry-frame position, physical width, mean
//! colour) and [`track::Tracker`] picks the target by gated association in the odometry frame,
//! coasting through short occlusions; its [`TrackEvent`]s are taken with
//! [`Detector::take_track_events`]. [`Detector::detect`] and [`Detector::detect_view`] (one
//! frame, no pose: `followbot render`, the frame tests, the benchmarks) keep the image-space
//! rule above, which is also what `detect_view_at` does with the tracker off.
//!
//! # When there is no detection
//! `detect` returns `None` when no blob qualifies, when the frame's buffers do not match its
//! size, and when the target blob has no pixel with finite depth (no range can be given: a
//! depthless `Frame` yields blobs but no `Detection`). The track still follows a blob chosen on
//! a depthless frame.
//!
//! # Thresholds and lighting
//! The default rule (r >= 100, g <= 60, b <= 60) is the paper's RGB (100, 0, 0) with slack:
//! the shirt's linear colour (0.8, 0.03, 0.03) under Lambert shading keeps r >= 100 down to
//! about 0.5 of full light if frames are linear (0.16 if they are sRGB-encoded), while green
//! and blue stay near zero (sRGB: 48 at full light, 60 at 1.5x). Skin (0.85, 0.65, 0.5) has
//! g > 60 wherever its r >= 100, the trousers and the robot have r < 100, the floor and the
//! green obstacles fail on g.

pub mod eval;
pub mod mask;
mod measure;
pub mod red;
pub mod target;
pub mod track;

use crate::geom::Pose2;
use crate::scene::{CameraDef, VisionDef};
pub use crate::types::Detection;
use crate::types::{Frame, FrameView, TrackEvent};
pub use mask::Kernel;
pub use red::{Blob, Connectivity, PixelRule, TargetRule};

/// Frames without a target after which the track is forgotten (1 s at the default 15 Hz).
pub const TRACK_MEMORY_FRAMES: u32 = 15;

/// The detector: configuration, reused buffers and the track. Built once from the scene.
#[derive(Debug, Clone)]
pub struct Detector {
    labeler: red::Labeler,
    /// How the target is chosen among blobs.
    pub target_rule: TargetRule,
    mount: target::Mount,
    rays: target::RayTables,
    distances: Vec<u32>,
    target: Option<usize>,
    track: Option<(f64, f64)>,
    misses: u32,
    /// The target tracker (issue 16), when the scene has it on.
    tracker: Option<track::Tracker>,
    measure: measure::Measure,
}

impl Detector {
    /// A detector with the scene's pixel rule and minimum blob size, the camera's mount,
    /// 8-connectivity and the fastest threshold kernel of this CPU. Intrinsics come from each
    /// frame.
    pub fn new(vision: &VisionDef, camera: &CameraDef) -> Detector {
        Detector {
            labeler: red::Labeler::new(PixelRule::from_def(vision), vision.min_blob_pixels),
            target_rule: TargetRule::default(),
            mount: camera.mount.mount(),
            rays: target::RayTables::default(),
            distances: Vec::new(),
            target: None,
            track: None,
            misses: 0,
            tracker: vision
                .tracker
                .enabled
                .then(|| track::Tracker::new(&vision.tracker)),
            measure: measure::Measure::default(),
        }
    }

    /// The same, with 4- or 8-connectivity.
    pub fn with_connectivity(mut self, connectivity: Connectivity) -> Detector {
        self.labeler.connectivity = connectivity;
        self
    }

    /// The same, thresholding with `kernel` (the portable one if this CPU lacks it).
    pub fn with_kernel(mut self, kernel: Kernel) -> Detector {
        self.labeler.set_kernel(kernel);
        self
    }

    /// The threshold kernel in use.
    pub fn kernel(&self) -> Kernel {
        self.labeler.kernel()
    }

    /// The camera mount in use.
    pub fn mount(&self) -> &target::Mount {
        &self.mount
    }

    /// Finds the target in a frame: see the module docs for the rule and for when it is `None`.
    pub fn detect(&mut self, frame: &Frame) -> Option<Detection> {
        self.detect_view(&frame.view())
    }

    /// As [`Detector::detect`], on a frame where it lies: an owned frame's view or a camera
    /// readback still mapped (RGBA8, padded rows; see [`crate::render::Camera::read_with`]).
    pub fn detect_view(&mut self, frame: &FrameView<'_>) -> Option<Detection> {
        let intr = frame.intrinsics;
        self.target = None;
        self.labeler.label_view(frame);
        let blobs = self.labeler.blobs();
        self.target = red::choose_target(blobs, self.track, &self.target_rule);
        let Some(index) = self.target else {
            self.misses += 1;
            if self.misses >= TRACK_MEMORY_FRAMES {
                self.track = None;
            }
            return None;
        };
        let blob = blobs[index];
        self.track = Some((blob.cx, blob.cy));
        self.misses = 0;

        if !frame.has_depth() {
            return None;
        }
        self.distances.clear();
        self.rays.ray_distances(
            &intr,
            |y| frame.depth_row(y),
            self.labeler.blob_runs(index),
            &mut self.distances,
        );
        let range = target::median_of_bits(&mut self.distances)?;
        Some(detection_of(&self.mount, frame, &blob, range))
    }

    /// As [`Detector::detect_view`] for a frame taken at time `t` (s) from odometry pose
    /// `odom`: with the tracker on, the target is the tracked blob (see the module docs); a
    /// frame without depth gives `None` and is not fed to the tracker (no blob has a
    /// position). With the tracker off, [`Detector::detect_view`].
    pub fn detect_view_at(
        &mut self,
        frame: &FrameView<'_>,
        odom: Pose2,
        t: f64,
    ) -> Option<Detection> {
        if self.tracker.is_none() {
            return self.detect_view(frame);
        }
        self.target = None;
        self.labeler.label_view(frame);
        if !frame.has_depth() {
            return None;
        }
        let m = &mut self.measure;
        m.run(&self.labeler, &mut self.rays, &self.mount, frame, odom);
        let c = self
            .tracker
            .as_mut()?
            .update(t, (odom.x, odom.y), &m.candidates)?;
        let index = m.blob_of[c];
        self.target = Some(index);
        let blob = self.labeler.blobs()[index];
        let range = m.ranges[index]?;
        Some(detection_of(&self.mount, frame, &blob, range))
    }

    /// The tracker, when the scene has it on.
    pub fn tracker(&self) -> Option<&track::Tracker> {
        self.tracker.as_ref()
    }

    /// The id of the track the target is on (also while it coasts); `None` with the tracker
    /// off, before the first track and once one is lost.
    pub fn track_id(&self) -> Option<u32> {
        self.tracker.as_ref().and_then(|t| t.track_id())
    }

    /// Moves the tracker's events so far onto `out`, oldest first (none with it off).
    pub fn take_track_events(&mut self, out: &mut Vec<TrackEvent>) {
        if let Some(t) = self.tracker.as_mut() {
            t.take_events(out);
        }
    }

    /// Every blob of the last frame with at least `min_blob_pixels` pixels, in raster order of
    /// their first pixel: the target and any distractors.
    pub fn blobs(&self) -> &[Blob] {
        self.labeler.blobs()
    }

    /// Index into [`Detector::blobs`] of the last frame's target blob (set even when no range
    /// could be given).
    pub fn target_index(&self) -> Option<usize> {
        self.target
    }

    /// The tracked centroid (px), if any.
    pub fn track(&self) -> Option<(f64, f64)> {
        self.track
    }

    /// Forgets the track (the image-space one and the tracker's): the next frame's target is
    /// the largest blob.
    pub fn reset_track(&mut self) {
        self.track = None;
        self.misses = 0;
        if let Some(t) = self.tracker.as_mut() {
            t.reset();
        }
    }
}

/// The detection of `blob` at `range` in `frame`.
fn detection_of(
    mount: &target::Mount,
    frame: &FrameView<'_>,
    blob: &Blob,
    range: f64,
) -> Detection {
    let (x, y) = measure::robot_position(mount, frame, blob, range);
    Detection {
        cx: blob.cx,
        cy: blob.cy,
        pixels: blob.pixels,
        bbox: blob.bbox,
        rel_size: blob.rel_size,
        bearing: frame.intrinsics.bearing_of(blob.cx),
        range,
        x,
        y,
    }
}

#[cfg(test)]
#[path = "detector_tests.rs"]
mod tests;
