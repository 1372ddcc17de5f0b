//! `run.mcap`: the run as an MCAP recording that Foxglove opens (`followbot run --mcap`).
//!
//! [`McapSink`] is a [`Sink`]: on the simulation thread it turns each record into Foxglove
//! messages (cheap protobuf or JSON encodings) and sends them, with the camera frames it asked
//! for as the shared `Arc<Frame>` the run hands every sink, over a bounded queue to the writer
//! thread ([`writer`]), which PNG-encodes the frames and writes the file. Log and publish
//! times are simulated time in nanoseconds, and nothing reads the wall clock, so the same
//! scene and seed give the same bytes.
//!
//! | topic | schema | when |
//! |---|---|---|
//! | `/scan` | foxglove.LaserScan, frame `laser` | every scan |
//! | `/camera/image` | foxglove.CompressedImage (PNG), frame `camera_optical` | every N-th camera frame (`--mcap-every N`) |
//! | `/camera/calibration` | foxglove.CameraCalibration | with every image |
//! | `/camera/depth` | foxglove.RawImage 16UC1, mm | with every image, when the run reads depth (vision source camera; none with the oracle) |
//! | `/detections` | foxglove.ImageAnnotations | every camera frame: the blob's box and centroid, the truth's box |
//! | `/truth` | JSON `followbot.Truth` | every camera frame: the ground-truth label |
//! | `/tf` | foxglove.FrameTransforms | every control tick: world → odom → base_link → laser, camera → camera_optical |
//! | `/odom`, `/robot/pose` | foxglove.PoseInFrame | every control tick: the odometry (in `odom`), the truth (in `world`) |
//! | `/people` | foxglove.SceneUpdate | every control tick: the person's body, marked as the target |
//! | `/obstacles` | foxglove.SceneUpdate | once, at t = 0: the floor and the obstacles |
//! | `/paths` | foxglove.SceneUpdate | every [`PATH_EVERY_TICKS`] control ticks: the paths so far |
//! | `/follower` | JSON `followbot.Follower` | every control tick: state, reason, target, D, θ, dummy point, last seen |
//! | `/sonar` | foxglove.SceneUpdate, frame `base_link` | every scan, in runs with the rear sonar ring: a cube at each echo |

pub mod schemas;
pub mod writer;

use std::path::PathBuf;

use crate::control::ControlEvent;
use crate::error::Result;
use crate::geom::Pose2;
use crate::output::metrics::Metrics;
use crate::output::sink::{CameraSeen, Sink, Tick};
use crate::scene::SceneDef;
use crate::sensors::laser::LaserScan;
use schemas::Topic;
use writer::{Job, McapWriter};

/// Jobs the writer thread may have queued before the simulation waits for it.
const QUEUE: usize = 256;

/// `/paths` is published every this many control ticks (1 s at the default 30 Hz).
pub const PATH_EVERY_TICKS: u64 = 30;

/// A path keeps a new point once it is this far from the last one kept, m.
pub const PATH_SPACING: f64 = 0.05;

/// What a recording is asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct McapOptions {
    /// The file to write.
    pub path: PathBuf,
    /// Record every N-th camera frame's image (1: all). Annotations and labels are recorded
    /// for every frame.
    pub image_every: u64,
}

/// The MCAP recording of a run.
pub struct McapSink<'a> {
    scene: &'a SceneDef,
    writer: McapWriter,
    image_every: u64,
    ticks: u64,
    robot_path: Vec<(f64, f64)>,
    human_path: Vec<(f64, f64)>,
    /// The last control tick, waiting for the events logged after it (so that its
    /// `/follower` message carries the reason of a state change made at that tick).
    pending: Option<Tick>,
    reason: Option<String>,
    /// Each bystander's (id, shirt colour, height), for `/people` (issue 16).
    looks: Vec<(u32, crate::scene::Rgb, f64)>,
}

fn keep(path: &mut Vec<(f64, f64)>, p: (f64, f64)) {
    let far = path
        .last()
        .is_none_or(|&(x, y)| (p.0 - x).hypot(p.1 - y) >= PATH_SPACING);
    if far {
        path.push(p);
    }
}

impl<'a> McapSink<'a> {
    /// Opens the recording of a run of `scene` (the file appears, whole, when the run
    /// finishes) and records the obstacles.
    pub fn new(scene: &'a SceneDef, opts: &McapOptions) -> Result<McapSink<'a>> {
        let (_, bystanders) = crate::scene::people::resolve_checked(scene)?;
        let looks = bystanders
            .iter()
            .map(|b| (b.id.unwrap_or(0), b.shirt_color, b.height))
            .collect();
        let writer = McapWriter::create(&opts.path, QUEUE)?;
        let mut sink = McapSink {
            looks,
            scene,
            writer,
            image_every: opts.image_every.max(1),
            ticks: 0,
            robot_path: Vec::new(),
            human_path: Vec::new(),
            pending: None,
            reason: None,
        };
        sink.send(
            Topic::Obstacles,
            0.0,
            schemas::encode(&schemas::obstacles(scene)),
        )?;
        Ok(sink)
    }

    fn send(&mut self, topic: Topic, t: f64, data: Vec<u8>) -> Result<()> {
        self.writer.send(Job::Message {
            topic,
            t: schemas::nanos(t),
            data,
        })
    }

    fn flush_follower(&mut self) -> Result<()> {
        if let Some(tick) = self.pending.take() {
            let data = schemas::follower_json(&tick, self.reason.as_deref());
            self.send(Topic::Follower, tick.t, data)?;
        }
        Ok(())
    }
}

impl Sink for McapSink<'_> {
    fn wants_camera_frame(&self, index: u64) -> bool {
        index.is_multiple_of(self.image_every)
    }

    fn scan(&mut self, scan: &LaserScan) -> Result<()> {
        let data = schemas::encode(&schemas::laser_scan(scan));
        self.send(Topic::Scan, scan.stamp, data)
    }

    fn sonar(&mut self, t: f64, echoes: &[(f64, f64)]) -> Result<()> {
        let data = schemas::encode(&schemas::sonar(t, echoes, self.scene.sonar.height));
        self.send(Topic::Sonar, t, data)
    }

    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        let t = seen.t;
        self.send(
            Topic::Detections,
            t,
            schemas::encode(&schemas::annotations(seen)),
        )?;
        self.send(Topic::Truth, t, schemas::truth_json(seen))?;
        // Another sink may have asked for frames this one does not record.
        if let Some(frame) = &seen.frame
            && self.wants_camera_frame(seen.index)
        {
            self.writer.send(Job::Frame {
                t,
                frame: frame.clone(),
            })?;
        }
        Ok(())
    }

    fn tick(&mut self, tick: &Tick) -> Result<()> {
        self.flush_follower()?;
        let t = tick.t;
        let tf = schemas::transforms(self.scene, tick);
        self.send(Topic::Tf, t, schemas::encode(&tf))?;
        let odom = schemas::pose_in_frame(t, schemas::ODOM, tick.odom);
        self.send(Topic::Odom, t, schemas::encode(&odom))?;
        let truth = schemas::pose_in_frame(t, schemas::WORLD, tick.robot);
        self.send(Topic::RobotPose, t, schemas::encode(&truth))?;
        keep(&mut self.robot_path, (tick.robot.x, tick.robot.y));
        if let Some(h) = tick.human {
            keep(&mut self.human_path, h);
        }
        if self.ticks.is_multiple_of(PATH_EVERY_TICKS) {
            let paths = schemas::paths(t, &self.robot_path, &self.human_path);
            self.send(Topic::Paths, t, schemas::encode(&paths))?;
        }
        self.ticks += 1;
        self.pending = Some(*tick);
        Ok(())
    }

    /// `/people` at each control tick: the target and every bystander (the social tick has
    /// them all, and follows the tick).
    fn social(&mut self, tick: &crate::output::social::SocialTick<'_>) -> Result<()> {
        let t = tick.t;
        let at = tick.target.map(|p| (p.x, p.y));
        let people = schemas::people(self.scene, t, at, tick.bystanders, &self.looks);
        self.send(Topic::People, t, schemas::encode(&people))
    }

    fn event(&mut self, event: &ControlEvent, robot: Pose2) -> Result<()> {
        let _ = robot;
        if let Some(r) = schemas::event_reason(event) {
            self.reason = Some(r);
        }
        Ok(())
    }

    fn finish(&mut self, metrics: &Metrics) -> Result<()> {
        let _ = metrics;
        let last = self.flush_follower();
        let finished = self.writer.finish();
        last.and(finished)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped layout names only topics the recording has.
    #[test]
    fn the_layout_uses_recorded_topics() {
        let text = include_str!("../../../assets/foxglove/followbot-layout.json");
        let v: serde_json::Value = serde_json::from_str(text).expect("the layout is JSON");
        let panels = &v["configById"];
        let mut used: Vec<String> = Vec::new();
        let three_d = panels["3D!followbot"]["topics"]
            .as_object()
            .expect("3D topics");
        used.extend(three_d.keys().cloned());
        let image = &panels["Image!camera"]["imageMode"];
        for k in ["imageTopic", "calibrationTopic"] {
            used.push(image[k].as_str().expect(k).to_string());
        }
        let annotations = image["annotations"].as_object().expect("annotations");
        used.extend(annotations.keys().cloned());
        for p in panels["Plot!follower"]["paths"]
            .as_array()
            .expect("plot paths")
        {
            let path = p["value"].as_str().expect("a path");
            used.push(path.split('.').next().unwrap_or(path).to_string());
        }
        let names: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
        assert!(used.len() > 8);
        for u in &used {
            assert!(
                names.contains(&u.as_str()),
                "the layout uses {u}, not recorded"
            );
        }
    }

    #[test]
    fn paths_keep_points_apart() {
        let mut p = Vec::new();
        for i in 0..100 {
            let x = i as f64 * 0.01;
            keep(&mut p, (x, 0.0));
            // Every point walked is within the spacing of the last one kept.
            let last = p.last().expect("the first point is kept").0;
            assert!(x - last < PATH_SPACING, "{x} vs {last}");
        }
        // 0.99 m in 1 cm steps: a point every 5 or 6 cm (rounding decides at 5).
        assert!((17..=20).contains(&p.len()), "{}", p.len());
        assert!(p.windows(2).all(|w| w[1].0 - w[0].0 >= PATH_SPACING));
    }
}
