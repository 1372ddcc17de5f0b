//! The wgpu camera on whatever adapter this machine has (llvmpipe in CI). These tests never
//! skip: with no adapter they fail with the adapter error.
//!
//! Golden images: `FOLLOWBOT_BLESS=1 cargo test --release --test render golden` rewrites
//! `tests/golden/*.png` from the current adapter (blessed on llvmpipe, Vulkan/lavapipe). They
//! are compared by region, tightly inside the bodies' boxes: tests/common/golden.rs.

use std::path::Path;
use std::sync::OnceLock;

use followbot::Error;
use followbot::app::at_pose::{self, Which};
use followbot::geom::Pose2;
use followbot::output::frames::{self, FrameWriter, Stream};
use followbot::render::{Backend, Camera, Frame, Gpu, GpuOptions, Overview};
use followbot::scene::{self, SceneDef};
use followbot::world::{BodyParts, World};

#[path = "common/golden.rs"]
mod golden_check;
use golden_check::{body_regions, camera_map, golden, overview_map};

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new(Backend::Auto).map_err(|e| e.to_string())) {
        Ok(g) => {
            eprintln!("adapter: {} ({})", g.adapter_name(), g.backend_name());
            g
        }
        Err(e) => panic!("no GPU adapter for the render tests: {e}"),
    }
}

fn scene(text: &str) -> SceneDef {
    scene::load_str(text, Path::new("test.ron")).expect("scene")
}

fn default_scene() -> SceneDef {
    scene::load_str(scene::DEFAULT_SCENE, Path::new("default.ron")).expect("default scene")
}

/// The default red rule: r >= 100, g <= 60, b <= 60.
fn red(p: &[u8]) -> bool {
    p[0] >= 100 && p[1] <= 60 && p[2] <= 60
}

fn px(f: &Frame, u: usize, v: usize) -> &[u8] {
    let i = (v * f.width() as usize + u) * 3;
    &f.rgb[i..i + 3]
}

#[test]
fn projection_matches_the_pinhole_model() {
    let s = scene(
        r#"(name: "proj", obstacles: [Box(center: (3.0, 1.0), size: (0.3, 0.3, 1.2), color: (0.9, 0.02, 0.02))])"#,
    );
    let g = gpu();
    let mut world = World::build(&s).unwrap();
    let robot = Pose2::new(0.5, -0.3, 15f64.to_radians());
    world.place_robot(robot);
    let mut cam = Camera::new(g, &s).unwrap();
    let f = cam.render(g, &world).unwrap();
    let k = f.intrinsics;
    // The camera sits 0.2 m ahead of the base, 0.5 m up, level: a corner's camera-frame point.
    let to_cam = |x: f64, y: f64| {
        let (bx, by) = robot.inverse_transform_point(x, y);
        (bx - 0.2, by)
    };
    let us: Vec<f64> = [(2.85, 0.85), (3.15, 0.85), (2.85, 1.15), (3.15, 1.15)]
        .iter()
        .map(|&(x, y)| {
            let (cx, cy) = to_cam(x, y);
            k.cx - k.fx * cy / cx
        })
        .collect();
    let (umin, umax) = us
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &u| (a.min(u), b.max(u)));
    // Vertical edges stay vertical in a level pinhole camera: the rows near the centre are
    // red exactly between the extreme corners.
    let (mut sum, mut n) = (0.0, 0.0);
    for v in (k.cy as usize - 5)..(k.cy as usize + 5) {
        for u in 0..k.width as usize {
            if red(px(&f, u, v)) {
                sum += u as f64 + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(n > 50.0, "box not seen: {n} red pixels");
    let centroid = sum / n;
    let expect = (umin + umax) / 2.0;
    assert!(
        (centroid - expect).abs() <= 1.0,
        "red centroid column {centroid:.2}, pinhole {expect:.2}"
    );

    // Depth along the optical axis at a point of the face nearest the camera, 0.1 m above
    // the lens: the face x = 2.85 in world, seen obliquely.
    let (xc, yc) = to_cam(2.85, 1.0);
    // The near face is the one facing the camera: the box's -x face (camera is at x < 2.85).
    let u = k.cx - k.fx * yc / xc;
    let v = k.cy - k.fy * 0.1 / xc;
    let d = f.depth[v as usize * k.width as usize + u as usize] as f64;
    // The face is a plane, not at constant optical depth once the robot turns: take the
    // depth at that pixel's own ray.
    let (uc, vc) = (u.floor() + 0.5, v.floor() + 0.5);
    let ray_y = -(uc - k.cx) / k.fx; // y/x of the pixel's ray, camera frame
    // Intersect the ray with the world plane x = 2.85: camera-frame points (t, t * ray_y).
    let (s, c) = robot.yaw.sin_cos();
    let cam_world = robot.transform_point(0.2, 0.0);
    let t = (2.85 - cam_world.0) / (c - s * ray_y);
    assert!(
        (d - t).abs() < 0.01,
        "depth {d:.4} m, optical-axis distance {t:.4} m (row {vc})"
    );
    assert!(f.depth[0].is_infinite(), "sky has no depth: {}", f.depth[0]);
}

type Path2 = Vec<(f32, f32)>;

fn overview_paths() -> (Path2, Path2) {
    let human = vec![
        (1.8, 0.0),
        (4.5, 0.0),
        (7.0, 1.0),
        (7.0, 3.2),
        (1.0, 3.2),
        (0.0, 1.0),
    ];
    let robot = vec![(0.0, 0.0), (3.5, 0.0), (6.0, 0.8), (6.2, 2.8), (2.0, 2.9)];
    (human, robot)
}

#[test]
fn golden_default_scene() {
    let s = default_scene();
    let g = gpu();
    let world = World::build(&s).unwrap();
    let mut cam = Camera::new(g, &s).unwrap();
    let to_cam = camera_map(world.mount_pose(&s.camera.mount));
    let regions = body_regions(&world, &cam.intrinsics(), &to_cam);
    assert_eq!(
        regions.len(),
        1,
        "the camera sees the person, not the robot: {regions:?}"
    );
    golden(
        "default_camera.png",
        &cam.render(g, &world).unwrap(),
        &regions,
    );

    let mut s2 = s.clone();
    s2.overview.width = 320;
    s2.overview.height = 240;
    let mut ov = Overview::new(g, &s2).unwrap();
    let (h, r) = overview_paths();
    let regions = body_regions(&world, &ov.intrinsics(), &overview_map(ov.eye(&world)));
    assert_eq!(regions.len(), 2, "the overview sees both: {regions:?}");
    golden(
        "default_overview.png",
        &ov.render(g, &world, &h, &r).unwrap(),
        &regions,
    );
}

#[test]
fn same_scene_same_bytes() {
    let s = default_scene();
    let g = gpu();
    let world = World::build(&s).unwrap();
    let mut a = Camera::new(g, &s).unwrap();
    let mut b = Camera::new(g, &s).unwrap();
    let f1 = a.render(g, &world).unwrap();
    let f2 = a.render(g, &world).unwrap();
    let f3 = b.render(g, &world).unwrap();
    assert!(
        f1.rgb == f2.rgb && f1.rgb == f3.rgb,
        "RGB differs between renders"
    );
    assert!(
        f1.depth
            .iter()
            .zip(&f3.depth)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    let p = Path::new("x.png");
    let png = |f: &Frame| frames::encode_rgb(&f.rgb, f.width(), f.height(), p).unwrap();
    assert_eq!(png(&f1), png(&f3), "PNG bytes differ");
}

#[test]
fn double_buffered_frames_come_out_in_order() {
    let s = default_scene();
    let g = gpu();
    let mut world = World::build(&s).unwrap();
    let mut cam = Camera::new(g, &s).unwrap();
    let single: Vec<Frame> = [0.0, 0.5]
        .iter()
        .map(|&x| {
            world.place_robot(Pose2::new(x, 0.0, 0.0));
            cam.render(g, &world).unwrap()
        })
        .collect();
    world.place_robot(Pose2::new(0.0, 0.0, 0.0));
    cam.submit(g, &world).unwrap();
    world.place_robot(Pose2::new(0.5, 0.0, 0.0));
    cam.submit(g, &world).unwrap();
    assert!(
        cam.submit(g, &world).is_err(),
        "a third frame in flight must be refused"
    );
    assert!(
        cam.render(g, &world).is_err(),
        "render() with frames in flight must be refused"
    );
    assert_eq!(cam.in_flight(), 2);
    let a = cam.read(g).unwrap();
    let b = cam.read(g).unwrap();
    assert!(a.rgb == single[0].rgb && b.rgb == single[1].rgb && a.rgb != b.rgb);
    // RGB only: no depth comes back, the colours are the same.
    cam.read_depth = false;
    let c = cam.render(g, &world).unwrap();
    assert!(c.depth.is_empty() && c.rgb == b.rgb);
}

#[test]
fn frame_writer_names_and_errors() {
    let s = default_scene();
    let g = gpu();
    let world = World::build(&s).unwrap();
    let mut cam = Camera::new(g, &s).unwrap();
    let mut ov = Overview::new(g, &s).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("frames");
    let mut w = FrameWriter::new(&dir, 2).unwrap();
    for _ in 0..3 {
        w.push(Stream::Camera, &cam.render(g, &world).unwrap())
            .unwrap();
    }
    for _ in 0..2 {
        w.push(Stream::Overview, &ov.render(g, &world, &[], &[]).unwrap())
            .unwrap();
    }
    let n = w.finish().unwrap();
    assert_eq!((n.camera, n.overview), (3, 2));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let want = [
        "camera_000000.png",
        "camera_000001.png",
        "camera_000002.png",
        "overview_000000.png",
        "overview_000001.png",
    ];
    assert_eq!(names, want);
    let img = image::open(dir.join("overview_000001.png")).unwrap();
    assert_eq!((img.width(), img.height()), (640, 480));

    // The folder vanishes under the writer: the error comes back, naming the file.
    let gone = tmp.path().join("gone");
    let mut w = FrameWriter::new(&gone, 2).unwrap();
    std::fs::remove_dir(&gone).unwrap();
    let f = cam.render(g, &world).unwrap();
    let mut first = None;
    for _ in 0..4 {
        if let Err(e) = w.push(Stream::Camera, &f) {
            first = Some(e);
            break;
        }
    }
    let e = match first {
        Some(e) => e,
        None => w
            .finish()
            .expect_err("writing into a removed folder must fail"),
    };
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("camera_000000"), "{e}");
}

#[test]
fn missing_backend_is_a_clear_error() {
    // Metal and DX12 cannot exist on Linux: no adapter, and the error says what to do.
    let e = Gpu::with_options(&GpuOptions {
        backends: wgpu::Backends::METAL | wgpu::Backends::DX12,
        adapter_name: None,
        prefer: None,
    })
    .expect_err("no Metal or DX12 adapter on this OS");
    let msg = e.to_string();
    assert!(matches!(e, Error::Gpu(_)));
    assert!(
        msg.contains("metal,dx12")
            && msg.contains("mesa-vulkan-drivers")
            && msg.contains("WGPU_BACKEND"),
        "{msg}"
    );
    let e = Gpu::with_options(&GpuOptions {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::GL,
        adapter_name: Some("no-such-adapter-xyz".into()),
        prefer: None,
    })
    .expect_err("no adapter has that name");
    assert!(e.to_string().contains("no-such-adapter-xyz"), "{e}");
}

#[test]
fn shirt_is_the_only_red() {
    let s = default_scene();
    let g = gpu();
    let mut world = World::build(&s).unwrap();
    let parts = BodyParts::of(s.human.as_ref().unwrap());
    let (hx, hy) = world.human_position().unwrap();
    let mut cam = Camera::new(g, &s).unwrap();
    let light = glam::Vec3::from(followbot::render::light::LIGHT_DIR).normalize();
    let (mut lit, mut shade): (Vec<[u8; 3]>, Vec<[u8; 3]>) = (Vec::new(), Vec::new());
    // Eight views round the person, 1.6 m away, facing them.
    for i in 0..8 {
        let a = i as f64 * std::f64::consts::FRAC_PI_4;
        let pose = Pose2::new(
            hx + 1.6 * a.cos(),
            hy + 1.6 * a.sin(),
            a + std::f64::consts::PI,
        );
        world.place_robot(pose);
        let f = cam.render(g, &world).unwrap();
        let k = f.intrinsics;
        let cam_pose = world.mount_pose(&s.camera.mount);
        let (mut shirt_px, mut wrong) = (0, Vec::new());
        for v in 0..k.height as usize {
            for u in 0..k.width as usize {
                let d = f.depth[v * k.width as usize + u];
                let p = px(&f, u, v);
                if !d.is_finite() {
                    assert!(!red(p), "sky is red at {u},{v}");
                    continue;
                }
                let local = glam::Vec3::new(
                    d,
                    -((u as f64 + 0.5 - k.cx) / k.fx) as f32 * d,
                    -((v as f64 + 0.5 - k.cy) / k.fy) as f32 * d,
                );
                let w = cam_pose.transform_point(local);
                let (dx, dy) = (w.x as f64 - hx, w.y as f64 - hy);
                let r = dx.hypot(dy);
                let z = w.z as f64;
                let on_shirt = (r - parts.shirt_radius).abs() < 0.03
                    && z > parts.shirt.0 + 0.02
                    && z < parts.shirt.1 - 0.02;
                let off_shirt = r > parts.shirt_radius + 0.05
                    || z < parts.shirt.0 - 0.03
                    || z > parts.shirt.1 + 0.03;
                if on_shirt {
                    shirt_px += 1;
                    assert!(
                        red(p),
                        "view {i}: shirt pixel {u},{v} = {p:?} fails the red rule"
                    );
                    let n = glam::Vec3::new((dx / r) as f32, (dy / r) as f32, 0.0);
                    let c = [p[0], p[1], p[2]];
                    let cos = n.dot(light);
                    if cos > 0.5 {
                        lit.push(c);
                    } else if cos <= 0.0 {
                        shade.push(c);
                    }
                } else if off_shirt && red(p) {
                    wrong.push((u, v, z, r));
                }
            }
        }
        assert!(shirt_px > 200, "view {i}: only {shirt_px} shirt pixels");
        assert!(
            wrong.is_empty(),
            "view {i}: red off the shirt: {:?}",
            &wrong[..wrong.len().min(5)]
        );
    }
    assert!(
        !lit.is_empty() && !shade.is_empty(),
        "lit {} shadow {}",
        lit.len(),
        shade.len()
    );
    let range = |v: &[[u8; 3]]| {
        let mut lo = [255u8; 3];
        let mut hi = [0u8; 3];
        for c in v {
            for j in 0..3 {
                lo[j] = lo[j].min(c[j]);
                hi[j] = hi[j].max(c[j]);
            }
        }
        (lo, hi)
    };
    eprintln!(
        "shirt, lit side (cos > 0.5): {} px, min {:?} max {:?}",
        lit.len(),
        range(&lit).0,
        range(&lit).1
    );
    eprintln!(
        "shirt, shadow side (cos <= 0): {} px, min {:?} max {:?}",
        shade.len(),
        range(&shade).0,
        range(&shade).1
    );
}

#[test]
fn robot_obstacles_and_floor_are_not_red() {
    // No person: nothing may pass the red rule, seen from the robot or from behind it.
    let mut s = scene(
        r#"(name: "green", obstacles: [
            Box(center: (2.0, 0.5), size: (0.6, 0.6, 1.0)),
            Cylinder(center: (2.5, -0.8), radius: 0.3, height: 1.0),
            Wall(from: (4.0, -3.0), to: (4.0, 3.0)),
        ], overview: (mode: Chase(distance: 2.0, height: 1.5)))"#,
    );
    let g = gpu();
    let world = World::build(&s).unwrap();
    let mut cam = Camera::new(g, &s).unwrap();
    let f = cam.render(g, &world).unwrap();
    assert_eq!(
        f.rgb.chunks(3).filter(|p| red(p)).count(),
        0,
        "red in the robot's view"
    );
    for mode in ["Chase(distance: 2.0, height: 1.5)", "Top"] {
        s.overview = scene(&format!("(name: \"o\", overview: (mode: {mode}))")).overview;
        let mut ov = Overview::new(g, &s).unwrap();
        let f = ov.render(g, &world, &[], &[]).unwrap();
        assert_eq!(
            f.rgb.chunks(3).filter(|p| red(p)).count(),
            0,
            "red in the {mode} overview"
        );
        // The robot is in view: its blue-grey chassis lies below the image centre, chase-wise.
        let robotish = f
            .rgb
            .chunks(3)
            .filter(|p| p[2] > p[0] && p[2] > p[1] && p[0] < 140 && p[1] < 150)
            .count();
        assert!(robotish > 20, "{mode}: robot not seen ({robotish} px)");
    }
    // The pink robot path is not red either; the person's path is.
    let mut ov = Overview::new(g, &s).unwrap();
    let f = ov
        .render(
            g,
            &world,
            &[(0.0, 1.0), (3.0, 1.0)],
            &[(0.0, -1.0), (3.0, -1.0)],
        )
        .unwrap();
    assert!(
        f.rgb.chunks(3).filter(|p| red(p)).count() > 20,
        "the person's red path is missing"
    );
    let pink = f
        .rgb
        .chunks(3)
        .filter(|p| p[0] > 200 && (80..140).contains(&p[1]) && p[2] > 150)
        .count();
    assert!(pink > 20, "the robot's pink path is missing");
}

#[test]
fn one_frame_at_a_pose_writes_three_files() {
    let s = default_scene();
    let tmp = tempfile::tempdir().unwrap();
    let view = at_pose::render_at_pose(&s, Pose2::new(0.0, 0.0, 0.0), Which::Robot, gpu()).unwrap();
    let mut extra = serde_json::Map::new();
    extra.insert("detection".into(), serde_json::Value::Null);
    let out = tmp.path().join("sub/F.png");
    let paths = at_pose::write_outputs(&view, &out, extra).unwrap();
    assert!(
        paths.rgb.exists()
            && paths.depth.ends_with("F_depth.png")
            && paths.json.ends_with("F.json")
    );
    let depth = image::open(&paths.depth).unwrap();
    assert_eq!(depth.color(), image::ColorType::L16);
    let dm = depth.to_luma16();
    // The person stands 1.8 m ahead of the base, 1.6 m ahead of the lens; the shirt's front
    // is a radius nearer: 1.35 m at the image centre.
    let centre = dm.get_pixel(160, 85)[0];
    assert!((1340..=1360).contains(&centre), "centre depth {centre} mm");
    assert_eq!(dm.get_pixel(160, 0)[0], 0, "sky has no depth");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&paths.json).unwrap()).unwrap();
    for key in [
        "fx",
        "fy",
        "cx",
        "cy",
        "width",
        "height",
        "x",
        "y",
        "z",
        "yaw",
        "pitch",
        "detection",
    ] {
        assert!(j.get(key).is_some(), "F.json lacks {key}: {j}");
    }
    assert!(
        (j["x"].as_f64().unwrap() - 0.2).abs() < 1e-6
            && (j["z"].as_f64().unwrap() - 0.5).abs() < 1e-6
    );
}

/// The camera draws obstacles nearest first (hidden ones then fail the early depth test
/// unshaded); the order must not show in the image. Four boxes in a row ahead of the robot,
/// each farther one taller and wider so that it shows above and beside the nearer ones, in
/// scene order and reversed: the same bytes, and every box's colour in view.
#[test]
fn obstacle_order_does_not_change_the_image() {
    let boxes: Vec<String> = (0..4)
        .map(|i| {
            let k = i as f64;
            format!(
                "Box(center: ({}, 0.0), size: (0.3, {}, {}), color: ({}, 0.3, {})),",
                1.5 + k,
                0.4 + 0.4 * k,
                0.3 + 0.25 * k,
                0.1 + 0.2 * k,
                0.9 - 0.2 * k
            )
        })
        .collect();
    let text = |list: &[String]| {
        format!(
            "(name: \"row\", obstacles: [{}], human: None)",
            list.concat()
        )
    };
    let reversed: Vec<String> = boxes.iter().rev().cloned().collect();
    let g = gpu();
    let mut frames = Vec::new();
    for t in [text(&boxes), text(&reversed)] {
        let s = scene(&t);
        let world = World::build(&s).unwrap();
        let mut cam = Camera::new(g, &s).unwrap();
        frames.push(cam.render(g, &world).unwrap());
    }
    assert!(
        frames[0].rgb == frames[1].rgb,
        "RGB differs with the obstacle order"
    );
    assert!(
        frames[0]
            .depth
            .iter()
            .zip(&frames[1].depth)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "depth differs with the obstacle order"
    );
    // Each box shows: coloured pixels (green below red or blue; the floor and the sky are not)
    // in each box's one-metre band of depth.
    let f = &frames[0];
    let mut seen = [false; 4];
    for v in 0..f.height() as usize {
        for u in 0..f.width() as usize {
            let p = px(f, u, v);
            let d = f.depth[v * f.width() as usize + u];
            if !d.is_finite() {
                continue;
            }
            // The boxes' fronts stand 1.35, 2.35, 3.35 and 4.35 m ahead of the robot's centre.
            let i = ((d as f64 - 1.1) / 1.0).floor();
            if (0.0..4.0).contains(&i) && p[1] < p[0].max(p[2]) {
                seen[i as usize] = true;
            }
        }
    }
    assert_eq!(seen, [true; 4], "every box in view");
}
