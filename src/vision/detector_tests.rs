use super::*;
use crate::scene::MountDef;
use crate::types::Intrinsics;
use approx::assert_relative_eq;

const W: usize = 320;
const H: usize = 240;

fn intr() -> Intrinsics {
    Intrinsics::from_hfov(W as u32, H as u32, 130.0)
}

/// A grey frame whose surfaces all lie `dist` m from the camera centre (a sphere), so every
/// pixel's ray distance is `dist`; red where `f(u, v)`.
fn frame(dist: f64, f: impl Fn(usize, usize) -> bool) -> Frame {
    let i = intr();
    let mut rgb = vec![0u8; W * H * 3];
    let mut depth = vec![0f32; W * H];
    for v in 0..H {
        for u in 0..W {
            let k = v * W + u;
            rgb[3 * k..3 * k + 3].copy_from_slice(if f(u, v) {
                &[180, 15, 15]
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

fn detector() -> Detector {
    Detector::new(&VisionDef::default(), &CameraDef::default())
}

#[test]
fn empty_frame_gives_none() {
    let mut d = detector();
    assert_eq!(d.detect(&frame(2.0, |_, _| false)), None);
    assert!(d.blobs().is_empty());
    assert_eq!(d.target_index(), None);
}

#[test]
fn blob_gives_its_centroid_box_and_size() {
    let mut d = detector();
    let det = d.detect(&frame(2.0, rect(100, 50, 139, 129))).unwrap();
    assert_eq!((det.cx, det.cy), (120.0, 90.0));
    assert_eq!(det.pixels, 40 * 80);
    assert_eq!(det.bbox, [100, 50, 139, 129]);
    assert_eq!(det.rel_size, 3200.0 / (W * H) as f64);
}

#[test]
fn bearing_is_left_positive_and_exact() {
    let mut d = detector();
    let i = intr();
    let left = d.detect(&frame(2.0, rect(40, 100, 59, 139))).unwrap();
    assert!(left.bearing > 0.0);
    assert_eq!(left.bearing, ((i.cx - 50.0) / i.fx).atan());
    let right = d.detect(&frame(2.0, rect(260, 100, 279, 139))).unwrap();
    assert!(right.bearing < 0.0);
    assert_eq!(right.bearing, ((i.cx - 270.0) / i.fx).atan());
    // Centred on the principal point: straight ahead.
    let centre = d.detect(&frame(2.0, rect(150, 110, 169, 129))).unwrap();
    assert_eq!(centre.bearing, 0.0);
}

#[test]
fn range_on_a_depth_plane_is_the_median_ray_distance() {
    // A plane z = 1.7 ahead of the camera: ray distance d(u, v) = z sqrt(1 + a² + b²).
    let i = intr();
    let mut f = frame(1.0, rect(200, 30, 229, 89));
    f.depth.iter_mut().for_each(|z| *z = 1.7);
    let mut expect: Vec<f64> = (30..=89u32)
        .flat_map(|v| (200..=229u32).map(move |u| (u, v)))
        .map(|(u, v)| target::ray_distance(&i, u, v, 1.7f32 as f64))
        .collect();
    expect.sort_by(f64::total_cmp);
    let n = expect.len();
    let median = 0.5 * (expect[n / 2 - 1] + expect[n / 2]);
    let det = detector().detect(&f).unwrap();
    assert_relative_eq!(det.range, median, max_relative = 2e-7);
    assert!(det.range > 1.7 * 1.05); // well off axis: farther than the depth
}

#[test]
fn range_median_shrugs_off_outliers_and_bad_depth() {
    let mut f = frame(2.5, rect(140, 100, 149, 109)); // 100 px
    for (k, z) in [
        (100, 40.0f32),
        (101, 0.01),
        (102, 55.0),
        (103, f32::INFINITY),
        (104, f32::NAN),
    ] {
        let (u, v) = (140 + k % 10, 100 + k / 10 - 10);
        f.depth[v * W + u] = z;
    }
    let det = detector().detect(&f).unwrap();
    assert_relative_eq!(det.range, 2.5, max_relative = 1e-6);
}

#[test]
fn no_finite_depth_means_no_detection_but_the_blob_is_reported() {
    let mut f = frame(2.0, rect(10, 10, 29, 29));
    f.depth.iter_mut().for_each(|z| *z = f32::INFINITY);
    let mut d = detector();
    assert_eq!(d.detect(&f), None);
    assert_eq!(d.blobs().len(), 1);
    assert_eq!(d.target_index(), Some(0));
    f.depth.clear(); // depth not read
    assert_eq!(d.detect(&f), None);
    assert_eq!(d.blobs().len(), 1);
}

#[test]
fn malformed_frame_gives_none() {
    let mut f = frame(2.0, rect(10, 10, 29, 29));
    f.rgb.truncate(1000);
    assert_eq!(detector().detect(&f), None);
}

/// Horizontal distance from the camera of a point at `range` along the ray through (cx, cy).
fn horizontal(i: &Intrinsics, cx: f64, cy: f64, range: f64) -> f64 {
    let (a, b) = ((i.cx - cx) / i.fx, (i.cy - cy) / i.fy);
    range * (1.0 + a * a).sqrt() / (1.0 + a * a + b * b).sqrt()
}

#[test]
fn robot_frame_position_through_the_mount() {
    let i = intr();
    let blob = rect(60, 40, 79, 79); // left of centre and above it
    let f = frame(2.0, blob);
    let mut cam = CameraDef {
        mount: MountDef {
            x: 0.2,
            y: 0.0,
            z: 0.5,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
        },
        ..CameraDef::default()
    };
    let det = Detector::new(&VisionDef::default(), &cam)
        .detect(&f)
        .unwrap();
    assert_relative_eq!(det.range, 2.0, max_relative = 1e-6);
    let hd = horizontal(&i, det.cx, det.cy, det.range);
    assert_relative_eq!(det.x, 0.2 + hd * det.bearing.cos(), epsilon = 1e-12);
    assert_relative_eq!(det.y, hd * det.bearing.sin(), epsilon = 1e-12);
    // The paper's eqs. 1-2 from the robot centre: theta = atan(y / x), D = hypot(x, y).
    assert!(det.y.atan2(det.x) > 0.0 && det.y.atan2(det.x) < det.bearing);

    // Camera turned 90 deg left: forward in the camera is left on the robot.
    cam.mount.yaw_deg = 90.0;
    let det = Detector::new(&VisionDef::default(), &cam)
        .detect(&f)
        .unwrap();
    assert_relative_eq!(det.x, 0.2 - hd * det.bearing.sin(), epsilon = 1e-12);
    assert_relative_eq!(det.y, hd * det.bearing.cos(), epsilon = 1e-12);

    // Tilted 10 deg up, target on the optical axis: x = 0.2 + range cos(10 deg).
    cam.mount.yaw_deg = 0.0;
    cam.mount.pitch_deg = 10.0;
    let f = frame(3.0, rect(150, 110, 169, 129));
    let det = Detector::new(&VisionDef::default(), &cam)
        .detect(&f)
        .unwrap();
    assert_relative_eq!(
        det.x,
        0.2 + 3.0 * 10f64.to_radians().cos(),
        max_relative = 1e-6
    );
    assert!(det.y.abs() < 1e-12);
}

#[test]
fn largest_wins_then_the_track_holds_among_comparable_blobs() {
    let mut d = detector();
    // Frame 1: A (left, 400 px) and B (right, 300 px): A, the largest.
    let a1 = rect(40, 100, 59, 119);
    let b1 = rect(240, 100, 254, 119);
    let det = d.detect(&frame(2.0, |u, v| a1(u, v) || b1(u, v))).unwrap();
    assert_eq!(det.pixels, 400);
    assert!(det.cx < 160.0);
    assert_eq!(d.blobs().len(), 2);
    // Frame 2: A shrinks to 300 px, B grows to 400: the track keeps A (comparable, nearer).
    let a2 = rect(42, 100, 56, 119);
    let b2 = rect(240, 100, 259, 119);
    let f2 = frame(2.0, |u, v| a2(u, v) || b2(u, v));
    let det = d.detect(&f2).unwrap();
    assert_eq!(det.pixels, 300);
    assert!(det.cx < 160.0);
    // Without the track the same frame gives B.
    d.reset_track();
    assert_eq!(d.detect(&f2).unwrap().pixels, 400);
    // A distractor much larger than the tracked blob wins even so.
    let small = rect(240, 100, 249, 109);
    let big = rect(20, 20, 109, 119);
    d.detect(&frame(2.0, &small)).unwrap();
    let det = d
        .detect(&frame(2.0, |u, v| big(u, v) || small(u, v)))
        .unwrap();
    assert_eq!(det.pixels, 90 * 100);
    assert_eq!(d.blobs().len(), 2);
}

#[test]
fn track_is_forgotten_after_missed_frames() {
    let mut d = detector();
    d.detect(&frame(2.0, rect(40, 100, 59, 119))).unwrap();
    assert!(d.track().is_some());
    for _ in 0..TRACK_MEMORY_FRAMES - 1 {
        assert_eq!(d.detect(&frame(2.0, |_, _| false)), None);
    }
    assert!(d.track().is_some());
    d.detect(&frame(2.0, |_, _| false));
    assert_eq!(d.track(), None);
}

#[test]
fn connectivity_choice_reaches_the_labeller() {
    let f = frame(2.0, |u, v| {
        (u < 10 && v < 10) || ((10..20).contains(&u) && (10..20).contains(&v))
    });
    let mut eight = detector();
    assert_eq!(eight.detect(&f).unwrap().pixels, 200);
    let mut four = detector().with_connectivity(Connectivity::Four);
    assert_eq!(four.detect(&f).unwrap().pixels, 100);
    assert_eq!(four.blobs().len(), 2);
}

#[test]
fn kernels_give_identical_detections() {
    let mut portable = detector().with_kernel(Kernel::Portable);
    let mut best = detector().with_kernel(Kernel::best());
    let shirt = |u: usize, v: usize| {
        let (du, dv) = (u as f64 - 201.3, (v as f64 - 97.0) * 0.6);
        du * du + dv * dv < 400.0 && !(u * 7 + v * 13).is_multiple_of(23)
    };
    let f = frame(1.8, |u, v| shirt(u, v) || rect(5, 200, 17, 209)(u, v));
    let (a, b) = (portable.detect(&f), best.detect(&f));
    assert!(a.is_some());
    assert_eq!(a, b);
    assert_eq!(portable.blobs(), best.blobs());
}

/// The frame laid out as a camera readback: RGBA8 with a varying alpha byte, colour and depth
/// rows padded to 1536 bytes (320 * 4 rounded up to 256).
fn readback_layout(f: &Frame) -> (Vec<u8>, Vec<u8>) {
    const ROW: usize = 1536;
    let (mut color, mut depth) = (vec![0xA5u8; ROW * H], vec![0x5Au8; ROW * H]);
    for v in 0..H {
        for u in 0..W {
            let k = v * W + u;
            color[v * ROW + 4 * u..][..4].copy_from_slice(&[
                f.rgb[3 * k],
                f.rgb[3 * k + 1],
                f.rgb[3 * k + 2],
                (k % 251) as u8,
            ]);
            depth[v * ROW + 4 * u..][..4].copy_from_slice(&f.depth[k].to_ne_bytes());
        }
    }
    (color, depth)
}

#[test]
fn padded_rgba_readback_detects_as_the_frame() {
    // Two blobs (target and distractor) and a hole of no depth inside the target.
    let mut f = frame(2.0, |u, v| {
        rect(100, 50, 139, 129)(u, v) || rect(250, 180, 262, 190)(u, v)
    });
    f.depth[60 * W + 110] = f32::INFINITY;
    let (color, depth) = readback_layout(&f);
    let view = FrameView {
        time: 0.0,
        intrinsics: intr(),
        color: &color,
        channels: 4,
        color_stride: 1536,
        depth: &depth,
        depth_stride: 1536,
    };
    for kernel in [Kernel::Portable, Kernel::Avx2] {
        let mut a = detector().with_kernel(kernel);
        let mut b = detector().with_kernel(kernel);
        let from_frame = a.detect(&f).unwrap();
        let from_view = b.detect_view(&view).unwrap();
        assert_eq!(from_frame, from_view, "{kernel:?}");
        assert_eq!(a.blobs(), b.blobs(), "{kernel:?}");
        assert_eq!(b.blobs().len(), 2);
    }
    // Without depth rows the target is found but no range given, as for a frame.
    let no_depth = FrameView { depth: &[], ..view };
    let mut d = detector();
    assert_eq!(d.detect_view(&no_depth), None);
    assert!(d.target_index().is_some());
}
