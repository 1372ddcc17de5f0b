//! Red-target detection on frames that look like the camera's: a shaded grey floor, a green
//! wall with a horizon, a person (red shirt, skin head, dark trousers) and a small red
//! distractor, with the depth a renderer would give.
//!
//! Detection is timed on an RGB8 frame and on the camera's readback layout (RGBA8, rows padded
//! to 256 bytes), which is what a run detects on.
//!
//! `cargo bench --bench vision -- --warm-up-time 1 --measurement-time 3`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use followbot::render::{Frame, FrameView, Intrinsics};
use followbot::scene::{CameraDef, VisionDef};
use followbot::vision::red::Labeler;
use followbot::vision::{Detector, Kernel, PixelRule};
use std::hint::black_box;

/// A synthetic camera frame, `w` x `h`, person about 2 m ahead and a little left.
fn scene_frame(w: usize, h: usize) -> Frame {
    let intr = Intrinsics::from_hfov(w as u32, h as u32, 130.0);
    let s = w as f64 / 320.0; // the scene scales with the resolution
    let horizon = h as f64 * 0.45;
    let mut rgb = vec![0u8; w * h * 3];
    let mut depth = vec![f32::INFINITY; w * h];
    for v in 0..h {
        for u in 0..w {
            let (x, y) = (u as f64 + 0.5, v as f64 + 0.5);
            let k = v * w + u;
            let (mut c, mut z) = if y < horizon {
                // Wall: green, shaded left to right.
                let t = 0.7 + 0.3 * x / w as f64;
                ([(20.0 * t) as u8, (170.0 * t) as u8, (30.0 * t) as u8], 6.0)
            } else {
                // Floor: grey, darker towards the horizon; depth from the camera height 0.5 m.
                let t = 0.6 + 0.4 * (y - horizon) / (h as f64 - horizon);
                let g = (190.0 * t) as u8;
                let z = 0.5 * intr.fy / (y - intr.cy).max(0.5);
                ([g, g, g], z.min(30.0))
            };
            // The person: torso ellipse (shirt), head disc above, legs below.
            let (px, tw) = (130.0 * s, 18.0 * s);
            let (top, bottom) = (80.0 * s, 140.0 * s);
            let torso = ((x - px) / tw).powi(2) + ((y - (top + bottom) / 2.0) / 30.0 / s).powi(2);
            if torso <= 1.0 {
                let shade = 0.75 + 0.25 * (1.0 - ((x - px) / tw).abs());
                c = [
                    (215.0 * shade) as u8,
                    (12.0 * shade) as u8,
                    (14.0 * shade) as u8,
                ];
                z = 2.0;
            } else if (x - px).hypot(y - (top - 12.0 * s)) <= 11.0 * s {
                c = [225, 180, 150];
                z = 2.05;
            } else if (x - px).abs() < 14.0 * s && y > bottom - 4.0 * s && y < 200.0 * s {
                c = [30, 35, 80];
                z = 2.0;
            }
            // A small red box on the floor to the right.
            if (250.0 * s..262.0 * s).contains(&x) && (170.0 * s..180.0 * s).contains(&y) {
                c = [160, 20, 25];
                z = 3.0;
            }
            rgb[3 * k..3 * k + 3].copy_from_slice(&c);
            depth[k] = z as f32;
        }
    }
    Frame {
        time: 0.0,
        intrinsics: intr,
        rgb,
        depth,
    }
}

/// The frame as the camera's readback holds it: RGBA8 (alpha 255) and f32 depth, both with
/// rows padded to a multiple of 256 bytes. Returns colour, depth and the row length in bytes.
fn readback_layout(f: &Frame) -> (Vec<u8>, Vec<u8>, usize) {
    let (w, h) = (f.width() as usize, f.height() as usize);
    let row = (w * 4).div_ceil(256) * 256;
    let (mut color, mut depth) = (vec![0u8; row * h], vec![0u8; row * h]);
    for v in 0..h {
        for u in 0..w {
            let k = v * w + u;
            let p = &f.rgb[3 * k..3 * k + 3];
            color[v * row + 4 * u..][..4].copy_from_slice(&[p[0], p[1], p[2], 255]);
            depth[v * row + 4 * u..][..4].copy_from_slice(&f.depth[k].to_ne_bytes());
        }
    }
    (color, depth, row)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("detect");
    for (w, h) in [(320usize, 240usize), (640, 480)] {
        let frame = scene_frame(w, h);
        let camera = CameraDef {
            width: w as u32,
            height: h as u32,
            ..CameraDef::default()
        };
        for kernel in [Kernel::Portable, Kernel::Avx2] {
            if !kernel.is_available() {
                continue;
            }
            let mut d = Detector::new(&VisionDef::default(), &camera).with_kernel(kernel);
            let det = d.detect(&frame);
            assert!(det.is_some(), "the person must be found");
            assert_eq!(d.blobs().len(), 2, "person and distractor");
            let id = BenchmarkId::new(format!("{kernel:?}"), format!("{w}x{h}"));
            group.bench_with_input(id, &frame, |b, f| b.iter(|| d.detect(black_box(f))));
        }
        // As a run detects: on the camera's readback layout, RGBA8 and rows padded to 256 bytes.
        let (color, depth, row) = readback_layout(&frame);
        let view = FrameView {
            color: &color,
            channels: 4,
            color_stride: row,
            depth: &depth,
            depth_stride: row,
            ..frame.view()
        };
        for kernel in [Kernel::Portable, Kernel::Avx2] {
            if !kernel.is_available() {
                continue;
            }
            let mut d = Detector::new(&VisionDef::default(), &camera).with_kernel(kernel);
            assert_eq!(
                d.detect_view(&view),
                Detector::new(&VisionDef::default(), &camera).detect(&frame)
            );
            let id = BenchmarkId::new(format!("{kernel:?}_rgba_padded"), format!("{w}x{h}"));
            group.bench_with_input(id, &view, |b, v| b.iter(|| d.detect_view(black_box(v))));
            // As a run detects with the tracker (issue 16): every blob measured (range, width,
            // mean colour), the track updated a frame later each time.
            let mut d = Detector::new(&VisionDef::default(), &camera).with_kernel(kernel);
            let odom = followbot::geom::Pose2::new(0.0, 0.0, 0.0);
            let mut t = 0.0;
            assert!(d.detect_view_at(&view, odom, t).is_some());
            let id = BenchmarkId::new(
                format!("{kernel:?}_rgba_padded_tracked"),
                format!("{w}x{h}"),
            );
            group.bench_with_input(id, &view, |b, v| {
                b.iter(|| {
                    t += 1.0 / 15.0;
                    d.detect_view_at(black_box(v), odom, t)
                })
            });
        }
        // Blobs only: the same frame without depth (no range, so no Detection).
        let mut d = Detector::new(&VisionDef::default(), &camera);
        let no_depth = Frame {
            depth: Vec::new(),
            ..frame.clone()
        };
        let id = BenchmarkId::new(format!("{:?}_blobs_only", d.kernel()), format!("{w}x{h}"));
        group.bench_with_input(id, &no_depth, |b, f| b.iter(|| d.detect(black_box(f))));
        // The threshold alone: a frame with no red pixel at all.
        for kernel in [Kernel::Portable, Kernel::Avx2] {
            if !kernel.is_available() {
                continue;
            }
            let mut l = Labeler::new(PixelRule::from_def(&VisionDef::default()), 12);
            l.set_kernel(kernel);
            let grey = vec![128u8; w * h * 3];
            let id = BenchmarkId::new(format!("{kernel:?}_threshold_only"), format!("{w}x{h}"));
            group.bench_with_input(id, &grey, |b, g| {
                b.iter(|| l.label(black_box(g), w, h).len())
            });
        }
        // For scale: copying the frame's pixels once.
        let id = BenchmarkId::new("memcpy_rgb", format!("{w}x{h}"));
        let mut dst = vec![0u8; frame.rgb.len()];
        group.bench_with_input(id, &frame, |b, f| {
            b.iter(|| dst.copy_from_slice(black_box(&f.rgb)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
