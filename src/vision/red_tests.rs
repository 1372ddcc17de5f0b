use super::*;

const RED: [u8; 3] = [200, 20, 20];
const GREY: [u8; 3] = [120, 120, 120];

fn rule() -> PixelRule {
    PixelRule {
        r_min: 100,
        g_max: 60,
        b_max: 60,
    }
}

/// An RGB8 image, red where `f(u, v)`, grey elsewhere.
fn image(w: usize, h: usize, f: impl Fn(usize, usize) -> bool) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(w * h * 3);
    for v in 0..h {
        for u in 0..w {
            rgb.extend_from_slice(if f(u, v) { &RED } else { &GREY });
        }
    }
    rgb
}

fn label(rgb: &[u8], w: usize, h: usize, conn: Connectivity, min: u32) -> Vec<Blob> {
    let mut l = Labeler::new(rule(), min);
    l.connectivity = conn;
    l.label(rgb, w, h).to_vec()
}

/// Reference: flood fill over a bool grid, statistics summed pixel by pixel.
fn reference(mask: &[bool], w: usize, h: usize, conn: Connectivity, min: u32) -> Vec<Blob> {
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    for start in 0..w * h {
        if !mask[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut px = Vec::new();
        while let Some(i) = stack.pop() {
            px.push(i);
            let (u, v) = ((i % w) as i64, (i / w) as i64);
            for dv in -1i64..=1 {
                for du in -1i64..=1 {
                    if (du, dv) == (0, 0) || (conn == Connectivity::Four && du != 0 && dv != 0) {
                        continue;
                    }
                    let (nu, nv) = (u + du, v + dv);
                    if nu < 0 || nv < 0 || nu >= w as i64 || nv >= h as i64 {
                        continue;
                    }
                    let j = nv as usize * w + nu as usize;
                    if mask[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        if px.len() < min as usize {
            continue;
        }
        let n = px.len() as f64;
        let cu = px.iter().map(|i| (i % w) as f64 + 0.5).sum::<f64>() / n;
        let cv = px.iter().map(|i| (i / w) as f64 + 0.5).sum::<f64>() / n;
        let m = |f: &dyn Fn(f64, f64) -> f64| {
            px.iter()
                .map(|i| f((i % w) as f64 + 0.5 - cu, (i / w) as f64 + 0.5 - cv))
                .sum::<f64>()
                / n
        };
        let (mu20, mu02, mu11) = (m(&|a, _| a * a), m(&|_, b| b * b), m(&|a, b| a * b));
        let x0 = px.iter().map(|i| i % w).min().unwrap() as u32;
        let x1 = px.iter().map(|i| i % w).max().unwrap() as u32;
        let y0 = px.iter().map(|i| i / w).min().unwrap() as u32;
        let y1 = px.iter().map(|i| i / w).max().unwrap() as u32;
        out.push(Blob {
            pixels: px.len() as u32,
            bbox: [x0, y0, x1, y1],
            w: x1 - x0 + 1,
            h: y1 - y0 + 1,
            cx: cu,
            cy: cv,
            rel_size: n / (w * h) as f64,
            orientation: orientation(mu20 - mu02, -2.0 * mu11),
            moments: [mu20, mu02, mu11],
        });
    }
    out
}

fn assert_same(a: &[Blob], b: &[Blob]) {
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!((x.pixels, x.bbox, x.w, x.h), (y.pixels, y.bbox, y.w, y.h));
        for (p, q) in [
            (x.cx, y.cx),
            (x.cy, y.cy),
            (x.rel_size, y.rel_size),
            (x.moments[0], y.moments[0]),
            (x.moments[1], y.moments[1]),
            (x.moments[2], y.moments[2]),
        ] {
            assert!((p - q).abs() < 1e-9, "{x:?}\n{y:?}");
        }
        // Orientation is ill-conditioned for nearly isotropic blobs: compare the others.
        let [m20, m02, m11] = y.moments;
        if (m20 - m02).abs() + (2.0 * m11).abs() > 1e-6 {
            assert!((x.orientation - y.orientation).abs() < 1e-6, "{x:?}\n{y:?}");
        }
    }
}

#[test]
fn rectangle_exact() {
    let rgb = image(64, 48, |u, v| {
        (10..=29).contains(&u) && (5..=14).contains(&v)
    });
    let b = label(&rgb, 64, 48, Connectivity::Eight, 12);
    assert_eq!(b.len(), 1);
    let b = b[0];
    assert_eq!(b.pixels, 200);
    assert_eq!(b.bbox, [10, 5, 29, 14]);
    assert_eq!((b.w, b.h), (20, 10));
    assert_eq!((b.cx, b.cy), (20.0, 10.0));
    assert_eq!(b.rel_size, 200.0 / (64.0 * 48.0));
    assert_eq!(b.orientation, 0.0); // wider than tall
    // Variance of 20 consecutive integers: (20² - 1) / 12.
    assert!((b.moments[0] - 399.0 / 12.0).abs() < 1e-12);
    assert!(b.moments[2].abs() < 1e-12);
}

#[test]
fn disc_centroid_is_its_centre() {
    let inside = |u: usize, v: usize| {
        let (du, dv) = (u as f64 + 0.5 - 30.5, v as f64 + 0.5 - 20.5);
        du * du + dv * dv <= 64.0
    };
    let rgb = image(64, 48, inside);
    let count = (0..64 * 48).filter(|i| inside(i % 64, i / 64)).count() as u32;
    let b = label(&rgb, 64, 48, Connectivity::Eight, 12)[0];
    assert_eq!(b.pixels, count);
    assert_eq!((b.cx, b.cy), (30.5, 20.5));
    assert_eq!(b.bbox, [22, 12, 38, 28]);
    assert_eq!(b.orientation, 0.0); // isotropic
}

#[test]
fn l_shape_matches_pixel_sums() {
    let f = |u: usize, v: usize| {
        ((5..=7).contains(&u) && (10..=29).contains(&v))
            || ((8..=19).contains(&u) && (27..=29).contains(&v))
    };
    let rgb = image(40, 32, f);
    let b = label(&rgb, 40, 32, Connectivity::Eight, 12)[0];
    assert_eq!(b.pixels, 60 + 36);
    assert_eq!(b.bbox, [5, 10, 19, 29]);
    // Centroid of the two bars, weighted by area: (6.5, 20.0) x 60 and (14.0, 28.5) x 36.
    assert!((b.cx - (6.5 * 60.0 + 14.0 * 36.0) / 96.0).abs() < 1e-12);
    assert!((b.cy - (20.0 * 60.0 + 28.5 * 36.0) / 96.0).abs() < 1e-12);
    let mask: Vec<bool> = (0..40 * 32).map(|i| f(i % 40, i / 40)).collect();
    assert_same(&[b], &reference(&mask, 40, 32, Connectivity::Eight, 12));
}

#[test]
fn min_size_filters() {
    // 11 px and 12 px bars.
    let rgb = image(40, 10, |u, v| {
        (v == 2 && u < 11) || (v == 6 && (20..32).contains(&u))
    });
    let b = label(&rgb, 40, 10, Connectivity::Eight, 12);
    assert_eq!(b.len(), 1);
    assert_eq!(b[0].pixels, 12);
    assert_eq!(label(&rgb, 40, 10, Connectivity::Eight, 1).len(), 2);
}

#[test]
fn diagonal_contact_joins_only_when_8_connected() {
    // Two 4x4 squares meeting at one corner: (0..4, 0..4) and (4..8, 4..8).
    let rgb = image(16, 16, |u, v| {
        (u < 4 && v < 4) || ((4..8).contains(&u) && (4..8).contains(&v))
    });
    let eight = label(&rgb, 16, 16, Connectivity::Eight, 1);
    assert_eq!(eight.len(), 1);
    assert_eq!(eight[0].pixels, 32);
    let four = label(&rgb, 16, 16, Connectivity::Four, 1);
    assert_eq!(four.len(), 2);
    assert_eq!((four[0].bbox, four[1].bbox), ([0, 0, 3, 3], [4, 4, 7, 7]));
}

#[test]
fn blobs_on_borders_and_across_mask_words() {
    // Width 70: columns 60..=68 cross the 64-bit word boundary; corners on all sides.
    let (w, h) = (70, 20);
    let f = |u: usize, v: usize| {
        (u < 3 && v < 3)
            || (u >= 67 && v >= 17)
            || ((60..=68).contains(&u) && (8..=9).contains(&v))
            || (u == 0 && v == h - 1)
    };
    let rgb = image(w, h, f);
    let b = label(&rgb, w, h, Connectivity::Eight, 1);
    let mask: Vec<bool> = (0..w * h).map(|i| f(i % w, i / w)).collect();
    assert_same(&b, &reference(&mask, w, h, Connectivity::Eight, 1));
    assert_eq!(b.len(), 4);
    assert_eq!(b[0].bbox, [0, 0, 2, 2]);
    assert_eq!(b[1].bbox, [60, 8, 68, 9]);
    assert_eq!(b[2].bbox, [67, 17, 69, 19]);
    assert_eq!(b[3].bbox, [0, 19, 0, 19]);
    // The whole image red: one blob, the image.
    let all = label(&image(w, h, |_, _| true), w, h, Connectivity::Four, 1);
    assert_eq!(all.len(), 1);
    assert_eq!(
        (all[0].pixels, all[0].bbox),
        ((w * h) as u32, [0, 0, 69, 19])
    );
    assert_eq!(all[0].rel_size, 1.0);
}

#[test]
fn empty_and_short_images_give_nothing() {
    assert!(label(&image(32, 24, |_, _| false), 32, 24, Connectivity::Eight, 1).is_empty());
    assert!(label(&[], 0, 0, Connectivity::Eight, 1).is_empty());
    // Buffer shorter than its size says: no blobs, no panic.
    let rgb = image(32, 24, |_, _| true);
    assert!(label(&rgb[..100], 32, 24, Connectivity::Eight, 1).is_empty());
}

#[test]
fn random_images_match_flood_fill() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for (w, h, density) in [
        (13usize, 7usize, 50u64),
        (64, 9, 40),
        (100, 30, 55),
        (130, 17, 65),
    ] {
        for _ in 0..10 {
            let mask: Vec<bool> = (0..w * h).map(|_| next() % 100 < density).collect();
            let rgb = image(w, h, |u, v| mask[v * w + u]);
            for conn in [Connectivity::Four, Connectivity::Eight] {
                for min in [1, 3] {
                    assert_same(
                        &label(&rgb, w, h, conn, min),
                        &reference(&mask, w, h, conn, min),
                    );
                }
            }
        }
    }
}

#[test]
fn rule_boundaries_are_inclusive() {
    let r = rule();
    assert!(r.is_red(100, 60, 60));
    assert!(r.is_red(255, 0, 0));
    assert!(!r.is_red(99, 0, 0));
    assert!(!r.is_red(255, 61, 0));
    assert!(!r.is_red(255, 0, 61));
    // Pixels with g or b over the bound are not part of any blob.
    let mut rgb = image(8, 8, |u, _| u < 4);
    for v in 0..8 {
        rgb[(v * 8 + 1) * 3 + 1] = 61; // column 1: green too high
        rgb[(v * 8 + 2) * 3 + 2] = 61; // column 2: blue too high
    }
    let b = label(&rgb, 8, 8, Connectivity::Eight, 1);
    assert_eq!(b.len(), 2);
    assert_eq!((b[0].bbox, b[1].bbox), ([0, 0, 0, 7], [3, 0, 3, 7]));
}

#[test]
fn orientation_follows_the_major_axis() {
    let diag = image(32, 32, |u, v| u + v == 31 || u + v == 30); // rising to the right
    let b = label(&diag, 32, 32, Connectivity::Eight, 1)[0];
    assert!(
        (b.orientation - std::f64::consts::FRAC_PI_4).abs() < 1e-9,
        "{b:?}"
    );
    let falling = image(32, 32, |u, v| u == v);
    let b = label(&falling, 32, 32, Connectivity::Eight, 1)[0];
    assert!(
        (b.orientation + std::f64::consts::FRAC_PI_4).abs() < 1e-9,
        "{b:?}"
    );
    let tall = image(32, 32, |u, v| u == 5 && v < 20);
    let b = label(&tall, 32, 32, Connectivity::Eight, 1)[0];
    assert_eq!(b.orientation, std::f64::consts::FRAC_PI_2);
}

fn blob_at(cx: f64, pixels: u32) -> Blob {
    Blob {
        pixels,
        bbox: [0; 4],
        w: 1,
        h: 1,
        cx,
        cy: 50.0,
        rel_size: 0.0,
        orientation: 0.0,
        moments: [0.0; 3],
    }
}

#[test]
fn target_is_largest_without_track_nearest_comparable_with_one() {
    let rule = TargetRule::default();
    let blobs = [blob_at(10.0, 60), blob_at(100.0, 100)];
    assert_eq!(choose_target(&blobs, None, &rule), Some(1));
    // Tracked near the 60-px blob, which is comparable (>= 50 % of 100): it stays.
    assert_eq!(choose_target(&blobs, Some((12.0, 50.0)), &rule), Some(0));
    // A 40-px blob is not comparable: the largest wins though the track is on the small one.
    let blobs = [blob_at(10.0, 40), blob_at(100.0, 100)];
    assert_eq!(choose_target(&blobs, Some((10.0, 50.0)), &rule), Some(1));
    // Exactly half counts as comparable; equal sizes without track: the first.
    let blobs = [blob_at(10.0, 50), blob_at(100.0, 100)];
    assert_eq!(choose_target(&blobs, Some((10.0, 50.0)), &rule), Some(0));
    let blobs = [blob_at(10.0, 80), blob_at(100.0, 80)];
    assert_eq!(choose_target(&blobs, None, &rule), Some(0));
    assert_eq!(choose_target(&[], Some((0.0, 0.0)), &rule), None);
}
