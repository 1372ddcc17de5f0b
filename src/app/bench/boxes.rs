//! The 80-obstacle variant's extra boxes: generated on free floor, away from the person's path
//! and from the obstacles already there.

use crate::scene::{BoxDef, MotionDef, OBSTACLE_GREEN, ObstacleDef, SceneDef};

/// Clearance of a generated box from the person's path and the start poses, m.
pub const PATH_CLEARANCE: f64 = 1.5;
/// Clearance of a generated box from every other obstacle's centre, m.
pub const OBSTACLE_CLEARANCE: f64 = 1.0;
/// Side of a generated box, m.
const BOX_SIDE: f64 = 0.5;

/// Adds `n` boxes (0.5 m, 1 m high) on free floor, deterministically: candidates on a 0.5 m
/// grid, in a fixed scrambled order, kept when they stand at least [`PATH_CLEARANCE`] from the
/// person's path and both start poses and [`OBSTACLE_CLEARANCE`] from every obstacle centre.
/// Fewer than `n` are added when the floor has no more room.
pub fn add_free_boxes(scene: &mut SceneDef, n: usize) {
    let mut path: Vec<[f64; 2]> = vec![[scene.robot.start.x, scene.robot.start.y]];
    if let Some(h) = &scene.human {
        path.push([h.start.x, h.start.y]);
        if let MotionDef::Path(wps) = &h.motion {
            path.extend(wps.iter().map(|w| [w.x, w.y]));
        }
    }
    let mut taken: Vec<[f64; 2]> = scene.obstacles.iter().map(obstacle_center).collect();
    let [fx, fy] = scene.world.floor.size;
    let step = 0.5;
    let (nx, ny) = (
        ((fx - 1.0) / step).floor() as i64,
        ((fy - 1.0) / step).floor() as i64,
    );
    let total = (nx.max(0) * ny.max(0)) as u64;
    // A stride coprime with the count visits every cell once, spread over the floor.
    let stride = (0..)
        .map(|k| total * 7 / 13 + k)
        .find(|s| gcd(*s, total.max(1)) == 1)
        .unwrap_or(1);
    let mut added = 0;
    for i in 0..total {
        if added >= n {
            break;
        }
        let cell = (i * stride) % total;
        let (cx, cy) = ((cell % nx as u64) as f64, (cell / nx as u64) as f64);
        let p = [-fx / 2.0 + 0.5 + cx * step, -fy / 2.0 + 0.5 + cy * step];
        let near_path = if path.len() == 1 {
            dist(p, path[0]) < PATH_CLEARANCE
        } else {
            path.windows(2)
                .any(|s| segment_distance(p, s[0], s[1]) < PATH_CLEARANCE)
                || dist(p, path[0]) < PATH_CLEARANCE
        };
        if near_path || taken.iter().any(|&q| dist(p, q) < OBSTACLE_CLEARANCE) {
            continue;
        }
        taken.push(p);
        scene.obstacles.push(ObstacleDef::Box(BoxDef {
            center: p,
            size: [BOX_SIDE, BOX_SIDE, 1.0],
            yaw_deg: (added as f64 * 23.0) % 90.0,
            color: OBSTACLE_GREEN,
        }));
        added += 1;
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

pub(super) fn obstacle_center(o: &ObstacleDef) -> [f64; 2] {
    o.solid().center
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

pub(super) fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, [a[0] + t * dx, a[1] + t * dy])
}
