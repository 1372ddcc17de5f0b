//! The robot's eyes in a run: the camera (rendered and thresholded) or the oracle (ground
//! truth), behind one interface, with frames in flight.
//!
//! A frame is captured at a camera step: its ground-truth label is computed from the world at
//! that instant and, when the run renders, the frame is submitted to the GPU. It is read back
//! and detected at the next control tick, so the GPU renders while the physics and the laser of
//! the steps between run on (one to two physics steps of latency, as a real camera has; the
//! detection carries the capture time). The detector reads the readback buffers in place, so a
//! frame is copied out of them only to be written as a PNG. The oracle goes through the same
//! queue, so both sources see the same latency.

use std::collections::VecDeque;
use std::time::Instant;

use crate::Result;
use crate::control::ControlEvent;
use crate::geom::Pose2;
use crate::render::{Camera, Frame, Gpu, Intrinsics, Overview};
use crate::scene::{MountDef, SceneDef, VisionSource};
use crate::types::TrackEvent;
use crate::vision::PixelRule;
use crate::vision::{Detection, Detector};
use crate::world::World;
use crate::world::truth::{ShirtTruth, person_on_blob, shirt_truth};
use rapier3d::prelude::Pose;

/// A frame captured and not yet seen by the controller.
#[derive(Debug, Clone, Copy)]
struct Pending {
    /// Physics step of capture.
    step: u64,
    /// Capture time, s.
    t: f64,
    /// Ground truth at capture.
    truth: Option<ShirtTruth>,
    /// The camera's world pose at capture.
    cam: Pose,
    /// The robot's odometry pose at capture (the tracker's frame).
    odom: Pose2,
    /// Submitted to the GPU (read it back).
    rendered: bool,
    /// Write it to the camera PNG sequence.
    save: bool,
}

/// One frame as the controller and the logs get it.
#[derive(Debug, Clone)]
pub struct Seen {
    /// Capture time, s.
    pub t: f64,
    /// What the detector (or the oracle) reported.
    pub detection: Option<Detection>,
    /// Ground truth at capture (`None` when the scene has no person).
    pub truth: Option<ShirtTruth>,
    /// The rendered frame, when it is to be written as a PNG.
    pub frame: Option<Frame>,
    /// The camera's world pose at capture.
    pub cam: Pose,
}

/// The camera path of a run, on a GPU lent by the run's caller.
pub struct Eyes<'g> {
    source: VisionSource,
    intrinsics: Intrinsics,
    mount: MountDef,
    gpu: Option<&'g Gpu>,
    camera: Option<Camera>,
    overview: Option<Overview>,
    detector: Detector,
    /// The detector's pixel rule, for the ground truth of which person a blob lies on.
    red_rule: PixelRule,
    /// The tracker's events, drained after each frame.
    track_events: Vec<TrackEvent>,
    pending: VecDeque<Pending>,
    /// Frames read back so far.
    reads: u64,
    /// Test hook: reading back this frame (0-based) fails as a lost device would.
    pub readback_fails_at: Option<u64>,
}

/// Most frames in flight on the GPU (the camera's readback slots).
const MAX_IN_FLIGHT: usize = 2;

/// True when a run of `scene` renders: its vision source is the camera, or camera or
/// overview frames are wanted. Such a run needs a GPU.
pub fn renders(scene: &SceneDef, camera_frames: bool, overview_frames: bool) -> bool {
    scene.vision.source == VisionSource::Camera || camera_frames || overview_frames
}

impl<'g> Eyes<'g> {
    /// The eyes of `scene`: a camera when the source is the camera or camera frames are
    /// wanted, an overview camera when overview frames are, both on `gpu`, which such a run
    /// must be lent.
    pub fn new(
        scene: &SceneDef,
        gpu: Option<&'g Gpu>,
        camera_frames: bool,
        overview_frames: bool,
    ) -> Result<Eyes<'g>> {
        let render = scene.vision.source == VisionSource::Camera || camera_frames;
        let gpu = if render || overview_frames {
            Some(gpu.ok_or_else(|| {
                crate::Error::Gpu(format!(
                    "scene {:?} renders (vision source {:?}, camera frames {camera_frames}, \
                     overview frames {overview_frames}) but the run was lent no GPU",
                    scene.name, scene.vision.source
                ))
            })?)
        } else {
            None
        };
        let camera = match (&gpu, render) {
            (Some(g), true) => {
                let mut c = Camera::new(g, scene)?;
                // Depth is only needed for the detector's range.
                c.read_depth = scene.vision.source == VisionSource::Camera;
                Some(c)
            }
            _ => None,
        };
        let overview = match (&gpu, overview_frames) {
            (Some(g), true) => Some(Overview::new(g, scene)?),
            _ => None,
        };
        Ok(Eyes {
            source: scene.vision.source,
            intrinsics: scene.camera.intrinsics(),
            mount: scene.camera.mount,
            gpu,
            camera,
            overview,
            detector: Detector::new(&scene.vision, &scene.camera),
            red_rule: PixelRule::from_def(&scene.vision),
            track_events: Vec::new(),
            pending: VecDeque::with_capacity(MAX_IN_FLIGHT + 1),
            reads: 0,
            readback_fails_at: None,
        })
    }

    /// The adapter in use, if the run renders.
    pub fn adapter(&self) -> Option<String> {
        self.gpu
            .map(|g| format!("{} ({})", g.adapter_name(), g.backend_name()))
    }

    /// The ground truth of a frame taken now.
    pub fn label(&self, world: &World) -> Option<ShirtTruth> {
        let pose = world.mount_pose(&self.mount);
        shirt_truth(world, &pose, &self.intrinsics)
    }

    /// Labels the frame captured last with the ground truth of `world`, which must be the
    /// world it was captured from (nothing stepped since).
    pub fn label_last(&mut self, world: &World) {
        let truth = self.label(world);
        if let Some(p) = self.pending.back_mut() {
            p.truth = truth;
        }
    }

    /// True when a new frame must wait for the oldest in flight to be read first.
    pub fn full(&self) -> bool {
        self.pending.iter().filter(|p| p.rendered).count() >= MAX_IN_FLIGHT
    }

    /// Captures a frame at `step`, taken from odometry pose `odom`: submits it when the run
    /// renders. Its label follows with [`Eyes::label_last`], worked out while the GPU draws.
    /// Call [`Eyes::see_one`] first while [`Eyes::full`].
    pub fn capture(&mut self, world: &World, step: u64, save: bool, odom: Pose2) -> Result<()> {
        let rendered = match (self.gpu, self.camera.as_mut()) {
            (Some(gpu), Some(cam)) => {
                // A frame written nowhere is read by the detector alone: it may leave out the
                // people the detector cannot see (`render::redcull`; the same detection).
                cam.set_red_only(!save && self.source == VisionSource::Camera);
                cam.submit(gpu, world)?;
                true
            }
            _ => false,
        };
        self.pending.push_back(Pending {
            step,
            t: world.time,
            truth: None,
            cam: world.mount_pose(&self.mount),
            odom,
            rendered,
            save,
        });
        Ok(())
    }

    /// True when a frame captured before `step` waits to be seen.
    pub fn has_before(&self, step: u64) -> bool {
        self.pending.front().is_some_and(|p| p.step < step)
    }

    /// True when a frame captured before `step` and submitted to the GPU waits to be read
    /// back.
    pub fn renders_before(&self, step: u64) -> bool {
        self.pending
            .front()
            .is_some_and(|p| p.step < step && p.rendered)
    }

    /// Reads back and detects the oldest pending frame. The detector runs on the readback
    /// buffers where the GPU left them; a frame is copied out only to be written as a PNG.
    /// Returns the frame as seen and the instant its pixels were ready: what came before (the
    /// wait for the GPU, the copy of a frame to be written) is readback, what follows detection.
    pub fn see_one(&mut self) -> Result<Option<(Seen, Instant)>> {
        let Some(p) = self.pending.pop_front() else {
            return Ok(None);
        };
        let camera_source = self.source == VisionSource::Camera;
        let (detected, frame, ready) = match (self.gpu, self.camera.as_mut(), p.rendered) {
            (Some(gpu), Some(cam), true) => {
                if self.readback_fails_at == Some(self.reads) {
                    return Err(crate::Error::Gpu(format!(
                        "device lost reading back camera frame {} at t = {:.3} s (simulated \
                         by a test hook)",
                        self.reads, p.t
                    )));
                }
                self.reads += 1;
                let detector = &mut self.detector;
                cam.read_with(gpu, |view| {
                    let frame = p.save.then(|| view.to_frame());
                    let ready = Instant::now();
                    let detected = if camera_source {
                        detector.detect_view_at(view, p.odom, p.t)
                    } else {
                        None
                    };
                    (detected, frame, ready)
                })?
            }
            _ => (None, None, Instant::now()),
        };
        let detection = match self.source {
            VisionSource::Camera => detected,
            VisionSource::Oracle => p
                .truth
                .as_ref()
                .and_then(|t| oracle_detection(t, &self.intrinsics)),
        };
        let seen = Seen {
            t: p.t,
            detection,
            truth: p.truth,
            frame,
            cam: p.cam,
        };
        Ok(Some((seen, ready)))
    }

    /// The id of the person a frame's detection lies on ([`person_on_blob`]): rays through the
    /// detection's box from the camera's pose at capture, cast into `world` (now: the people
    /// have walked on for the one or two steps the frame was in flight, a few cm at most).
    pub fn person_of(&self, world: &World, seen: &Seen) -> Option<u32> {
        let d = seen.detection.as_ref()?;
        let rule = self.red_rule;
        let is_red = |c: &crate::scene::Rgb| {
            let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            rule.is_red(byte(c[0]), byte(c[1]), byte(c[2]))
        };
        person_on_blob(
            world,
            &seen.cam,
            &self.intrinsics,
            d.bbox,
            (d.cx, d.cy),
            is_red,
        )
    }

    /// The id of the track the detector follows (issue 16; `None` with the tracker off, the
    /// oracle, or no track).
    pub fn track_id(&self) -> Option<u32> {
        self.detector.track_id()
    }

    /// Moves the tracker's events since the last call onto `out` as `ControlEvent::Track`.
    pub fn take_track_events(&mut self, out: &mut Vec<ControlEvent>) {
        self.track_events.clear();
        self.detector.take_track_events(&mut self.track_events);
        out.extend(self.track_events.drain(..).map(ControlEvent::Track));
    }

    /// Renders an overview frame now, with the paths so far.
    pub fn overview(
        &mut self,
        world: &World,
        human_path: &[(f32, f32)],
        robot_path: &[(f32, f32)],
    ) -> Result<Option<Frame>> {
        match (self.gpu, self.overview.as_mut()) {
            (Some(gpu), Some(ov)) => ov.render(gpu, world, human_path, robot_path).map(Some),
            _ => Ok(None),
        }
    }
}

/// What the oracle reports for a frame taken with intrinsics `k`: the truth, when the shirt is
/// visible.
pub fn oracle_detection(t: &ShirtTruth, k: &Intrinsics) -> Option<Detection> {
    if !t.visible {
        return None;
    }
    let px = |v: f64| v.max(0.0).round() as u32;
    Some(Detection {
        cx: t.cx,
        cy: t.cy,
        pixels: px(t.area),
        bbox: [px(t.bbox[0]), px(t.bbox[1]), px(t.bbox[2]), px(t.bbox[3])],
        rel_size: t.area / (k.width as f64 * k.height as f64),
        bearing: t.bearing,
        range: t.range,
        x: t.x,
        y: t.y,
    })
}
