//! The sensors at a pose, for testing the camera and laser pipelines: the robot placed by hand,
//! one laser scan taken (`followbot scan SCENE --pose ...`) or one view rendered, written as
//! F.png, F_depth.png and F.json (`followbot render SCENE --pose ...`).

use std::path::{Path, PathBuf};

use serde::Serialize;

use rapier3d::prelude::Pose;

use crate::geom::Pose2;
use crate::output::frames::{depth_to_mm, encode_gray16, encode_rgb};
use crate::output::write_atomic;
use crate::render::{Camera, Frame, Gpu, Intrinsics, Overview, ViewPose};
use crate::scene::SceneDef;
use crate::sensors::laser::{Laser, LaserScan};
use crate::world::World;
use crate::world::truth::{ShirtTruth, shirt_truth};
use crate::{Error, Result};

/// Which camera renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Which {
    /// The robot's camera.
    #[default]
    Robot,
    /// The overview camera (no paths: there is no history at a single pose).
    Overview,
}

/// A rendered view and what is needed to describe it.
#[derive(Debug, Clone)]
pub struct RenderedView {
    /// Which camera rendered it.
    pub which: Which,
    /// The frame, with depth.
    pub frame: Frame,
    /// The camera's world pose.
    pub pose: ViewPose,
    /// The adapter that rendered it.
    pub adapter: String,
    /// The backend it ran on (`vulkan`, `gl`).
    pub backend: String,
    /// Ground truth of the person's shirt in the robot camera's frame (`None` for the
    /// overview and in scenes without a person).
    pub truth: Option<ShirtTruth>,
    /// Per-pixel person ids (0: nobody), when asked for (robot camera only; see
    /// [`crate::world::labels`]).
    pub labels: Option<Vec<u16>>,
}

/// Builds the world of `scene`, places the robot's base at `pose` (m, m, yaw in rad) and takes
/// one scan at time 0, before any physics step. Returns the scan and the laser's world pose
/// (`followbot scan`; `sensors::laser::scan_report` turns both into its JSON).
pub fn scan_at_pose(scene: &SceneDef, pose: Pose2) -> Result<(LaserScan, Pose)> {
    let mut world = World::build(scene)?;
    world.place_robot(pose);
    let mut laser = Laser::new(&scene.laser, scene.sim.seed);
    let scan = laser.scan(&world, world.time);
    Ok((scan, world.mount_pose(&scene.laser.mount)))
}

/// Renders one frame of `scene` on `gpu` with the robot placed at `pose` (the person at its
/// start).
pub fn render_at_pose(
    scene: &SceneDef,
    pose: Pose2,
    which: Which,
    gpu: &Gpu,
) -> Result<RenderedView> {
    render_at_pose_with(scene, pose, which, gpu, false)
}

/// As [`render_at_pose`]; with `labels`, the robot camera's per-pixel person ids as well (an
/// [`Error::Arg`] for the overview, which has none).
pub fn render_at_pose_with(
    scene: &SceneDef,
    pose: Pose2,
    which: Which,
    gpu: &Gpu,
    labels: bool,
) -> Result<RenderedView> {
    if labels && which == Which::Overview {
        return Err(Error::Arg {
            arg: "--labels",
            message: "person labels are made for the robot camera only (--camera robot)".into(),
        });
    }
    let mut world = World::build(scene)?;
    world.place_robot(pose);
    let ids = labels.then(|| {
        crate::world::labels::label_image(
            &world,
            &world.mount_pose(&scene.camera.mount),
            &scene.camera.intrinsics(),
        )
    });
    let (frame, view_pose, truth) = match which {
        Which::Robot => {
            let mut cam = Camera::new(gpu, scene)?;
            cam.read_depth = true;
            let truth = shirt_truth(
                &world,
                &world.mount_pose(&scene.camera.mount),
                &cam.intrinsics(),
            );
            (cam.render(gpu, &world)?, cam.pose(&world), truth)
        }
        Which::Overview => {
            let mut ov = Overview::new(gpu, scene)?;
            ov.read_depth = true;
            (ov.render(gpu, &world, &[], &[])?, ov.pose(&world), None)
        }
    };
    Ok(RenderedView {
        which,
        frame,
        pose: view_pose,
        adapter: gpu.adapter_name().to_string(),
        backend: gpu.backend_name(),
        truth,
        labels: ids,
    })
}

/// The contents of F.json: intrinsics and pose at the top level, then whatever the caller adds
/// (`detection`, `ground_truth`, ...) in `extra`.
#[derive(Debug, Clone, Serialize)]
pub struct ViewJson {
    /// Which camera.
    pub camera: Which,
    /// Focal lengths and principal point, px; width and height, px.
    #[serde(flatten)]
    pub intrinsics: Intrinsics,
    /// World pose: x, y, z (m), yaw, pitch (rad).
    #[serde(flatten)]
    pub pose: ViewPose,
    /// Simulated time of the frame, s.
    pub time: f64,
    /// Adapter name.
    pub adapter: String,
    /// Backend name.
    pub backend: String,
    /// The F.png and F_depth.png file names.
    pub rgb_file: String,
    /// Depth image: 16-bit grey, millimetres along the optical axis, 0 = no depth.
    pub depth_file: String,
    /// Person-id image (16-bit grey, the person's id, 0 = nobody), when written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub labels_file: Option<String>,
    /// Extra keys from the caller.
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// The three files `write_outputs` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputPaths {
    /// F.png.
    pub rgb: PathBuf,
    /// F_depth.png.
    pub depth: PathBuf,
    /// F.json.
    pub json: PathBuf,
    /// F_labels.png (16-bit person ids), written when the view has labels.
    pub labels: PathBuf,
}

/// The depth and JSON paths beside an image path `F.png`: `F_depth.png`, `F.json`.
pub fn sibling_paths(out: &Path) -> OutputPaths {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "frame".into());
    OutputPaths {
        rgb: out.to_path_buf(),
        depth: out.with_file_name(format!("{stem}_depth.png")),
        json: out.with_file_name(format!("{stem}.json")),
        labels: out.with_file_name(format!("{stem}_labels.png")),
    }
}

/// Writes `view` as `out` (RGB PNG), `F_depth.png` (16-bit millimetres, 0 = no depth,
/// saturated at 65.535 m) and `F.json` (intrinsics, pose, and `extra`'s keys, which must not
/// reuse the fixed ones). Creates `out`'s folder.
pub fn write_outputs(
    view: &RenderedView,
    out: &Path,
    extra: serde_json::Map<String, serde_json::Value>,
) -> Result<OutputPaths> {
    let paths = sibling_paths(out);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io("creating folder", dir, e))?;
    }
    // Issue 14: temporary files that killed renders left beside the outputs.
    let here = out.parent().filter(|d| !d.as_os_str().is_empty());
    crate::output::rundir::clean_stale_temps(here.unwrap_or(Path::new(".")), false);
    let f = &view.frame;
    let (w, h) = (f.width(), f.height());
    write_atomic(&paths.rgb, &encode_rgb(&f.rgb, w, h, &paths.rgb)?)?;
    let mm = if f.depth.is_empty() {
        vec![0u16; (w * h) as usize]
    } else {
        depth_to_mm(&f.depth)
    };
    write_atomic(&paths.depth, &encode_gray16(&mm, w, h, &paths.depth)?)?;
    if let Some(ids) = &view.labels {
        write_atomic(&paths.labels, &encode_gray16(ids, w, h, &paths.labels)?)?;
    }
    let name = |p: &Path| {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let json = ViewJson {
        camera: view.which,
        intrinsics: f.intrinsics,
        pose: view.pose,
        time: f.time,
        adapter: view.adapter.clone(),
        backend: view.backend.clone(),
        rgb_file: name(&paths.rgb),
        depth_file: name(&paths.depth),
        labels_file: view.labels.as_ref().map(|_| name(&paths.labels)),
        extra,
    };
    let mut text = serde_json::to_string_pretty(&json)
        .map_err(|e| Error::io("encoding JSON for", &paths.json, std::io::Error::other(e)))?;
    text.push('\n');
    write_atomic(&paths.json, text.as_bytes())?;
    Ok(paths)
}
