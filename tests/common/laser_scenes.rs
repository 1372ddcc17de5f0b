//! Scene generators shared by tests/laser.rs and benches/laser.rs (included with `#[path]`).

#![allow(dead_code)]

/// Uniform numbers in [0, 1) from xorshift64* seeded with `state`: a fixed sequence, no
/// dependency on a crate's generator.
fn uniform(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 40 boxes of assorted sizes on the 20 m x 20 m floor, placed by a fixed generator, with the
/// squares around (0, 0) and (5, 0) kept clear; a few boxes sit exactly on the axes.
pub fn forty_boxes() -> String {
    let mut next = uniform(0x2545_f491_4f6c_dd1d);
    let mut boxes = Vec::new();
    while boxes.len() < 40 {
        let k = boxes.len();
        let (mut x, mut y) = (-9.0 + 18.0 * next(), -9.0 + 18.0 * next());
        // Every fifth box on an axis.
        if k % 5 == 0 {
            if k % 10 == 0 { y = 0.0 } else { x = 0.0 }
        }
        let (sx, sy, sz) = (0.2 + 1.3 * next(), 0.2 + 1.3 * next(), 0.5 + next());
        let yaw = if k % 2 == 0 { 0.0 } else { 180.0 * next() };
        let clear = |cx: f64, cy: f64| (x - cx).abs().max((y - cy).abs()) < 1.5;
        if clear(0.0, 0.0) || clear(5.0, 0.0) {
            continue;
        }
        boxes.push(format!(
            "Box(center: ({x}, {y}), size: ({sx}, {sy}, {sz}), yaw_deg: {yaw})"
        ));
    }
    format!(r#"(name: "forty", obstacles: [{}])"#, boxes.join(", "))
}

/// 40 obstacles of every kind: 20 boxes, 12 cylinders and 8 walls, from the same generator,
/// and a person 1.5 m ahead of the first pose.
pub fn forty_mixed() -> String {
    let mut next = uniform(0x9e37_79b9_7f4a_7c15);
    let mut obs = Vec::new();
    while obs.len() < 40 {
        let k = obs.len();
        let (mut x, mut y) = (-9.0 + 18.0 * next(), -9.0 + 18.0 * next());
        if k % 5 == 0 {
            if k % 10 == 0 { y = 0.0 } else { x = 0.0 }
        }
        let clear = |cx: f64, cy: f64| (x - cx).abs().max((y - cy).abs()) < 2.5;
        if clear(0.0, 0.0) || clear(5.0, 0.0) {
            continue;
        }
        let (a, b) = (next(), next());
        obs.push(match k % 5 {
            0 | 1 => format!(
                "Box(center: ({x}, {y}), size: ({}, {}, 1.0), yaw_deg: {})",
                0.2 + a,
                0.2 + b,
                90.0 * a
            ),
            2 | 3 => format!("Cylinder(center: ({x}, {y}), radius: {})", 0.1 + 0.4 * a),
            _ => format!(
                "Wall(from: ({x}, {y}), to: ({}, {}))",
                x + 3.0 * (a - 0.5),
                y + 3.0 * (b - 0.5)
            ),
        });
    }
    format!(
        r#"(name: "mixed", obstacles: [{}], human: (start: (x: 2.8, y: -0.7)))"#,
        obs.join(", ")
    )
}
