//! VFH+ (Ulrich and Borenstein 1998) over one laser scan: a pure function from the scan's
//! points, the goal's direction and the last choice to the direction to steer.
//!
//! 1. Primary polar histogram: every return within the active window `window` adds the
//!    magnitude `1 - (d / window)^2` (the paper's `a - b d^2`, zero at the window's edge) to
//!    every sector whose centre its enlarged disc covers: the return is grown by half the robot's width plus
//!    `safety_distance`, covering `asin(r / d)` either side of its bearing. A sector keeps the
//!    largest magnitude among its returns rather than their sum: the laser gives one return
//!    per ray, so a sum would depend on the ray spacing and not only on the distance.
//! 2. Binary histogram, with hysteresis: blocked above the magnitude of `block_distance`,
//!    free below that of `free_distance`, as before in between. Sectors are kept in the
//!    odometry frame (absolute bearings), so "as before" follows the robot's turning.
//! 3. Masked histogram: with the robot turning at most `max_turn_rate` at speed v, its
//!    tightest circles left and right have radius `v / max_turn_rate`; a return whose enlarged
//!    disc overlaps one blocks every direction past its bearing on that side.
//! 4. Valleys (runs of free sectors) give candidates: a narrow valley its centre; a wide one
//!    (more than `wide_valley` sectors) the sectors `wide_valley / 2` in from either edge and
//!    the target's own sector if inside. The candidate of least cost
//!    `mu1 d(c, target) + mu2 d(c, heading) + mu3 d(c, previous)` is chosen.

use std::f64::consts::{PI, TAU};

use crate::geom::wrap_angle;
use crate::scene::VfhDef;

/// What VFH+ remembers between scans: the binary histogram, by absolute sector.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VfhMemory {
    /// Blocked sectors of the last binary histogram (sector k: absolute bearings from
    /// k * alpha to (k + 1) * alpha); empty before the first.
    pub blocked: Vec<bool>,
    /// The last chosen direction, absolute (odometry frame), rad.
    pub previous: Option<f64>,
}

/// What VFH+ is given besides the points.
#[derive(Debug, Clone, Copy)]
pub struct VfhInput {
    /// The goal's bearing in the robot frame, rad.
    pub target: f64,
    /// The robot's heading in the odometry frame, rad (sectors are absolute).
    pub yaw: f64,
    /// Half the robot's width, m.
    pub half_width: f64,
    /// The forward speed now, m/s (for the turning-radius mask).
    pub speed: f64,
    /// The top turn rate, rad/s.
    pub max_turn_rate: f64,
}

/// The chosen direction in the robot frame, rad, or `None` when every direction is blocked.
/// `points` are the obstacles' returns in the robot frame (the person's taken out).
pub fn choose(
    points: &[(f64, f64)],
    input: &VfhInput,
    def: &VfhDef,
    memory: &mut VfhMemory,
) -> Option<f64> {
    let alpha = def.sector_deg.to_radians();
    if !(alpha.is_finite() && alpha > 0.0 && input.yaw.is_finite()) {
        return None;
    }
    let n = ((TAU / alpha).round() as usize).clamp(4, 3600);
    let alpha = TAU / n as f64;
    let sector = |abs: f64| ((abs.rem_euclid(TAU) / alpha).floor() as usize).min(n - 1);
    let mag = |d: f64| 1.0 - (d / def.window).powi(2);
    let r_enl = input.half_width + def.safety_distance;

    // 1. primary histogram (absolute sectors)
    let mut h = vec![0.0f64; n];
    for &(x, y) in points {
        let d = x.hypot(y);
        if !d.is_finite() || d >= def.window || d <= 1e-6 {
            continue;
        }
        let b = input.yaw + y.atan2(x);
        let g = (r_enl / d).min(1.0).asin();
        let m = mag(d);
        let (lo, hi) = (b - g, b + g);
        // the sectors whose centre the enlarged disc covers
        let k0 = (lo / alpha - 0.5).ceil() as i64;
        let k1 = (hi / alpha - 0.5).floor() as i64;
        for k in k0..=k1 {
            let i = k.rem_euclid(n as i64) as usize;
            h[i] = h[i].max(m);
        }
    }
    // 2. binary histogram with hysteresis
    let (hi_t, lo_t) = (mag(def.block_distance), mag(def.free_distance));
    if memory.blocked.len() != n {
        memory.blocked = vec![false; n];
    }
    for (k, &v) in h.iter().enumerate() {
        if v > hi_t {
            memory.blocked[k] = true;
        } else if v < lo_t {
            memory.blocked[k] = false;
        }
    }
    // 3. the turning-radius mask, as limits on the relative bearing
    let r_turn = if input.max_turn_rate > 0.0 {
        (input.speed.max(0.0) / input.max_turn_rate).min(10.0)
    } else {
        0.0
    };
    let (mut left, mut right) = (PI, -PI);
    if r_turn > 1e-3 {
        for &(x, y) in points {
            let b = y.atan2(x);
            let reach = r_turn + r_enl;
            if b >= 0.0 && x.hypot(y - r_turn) < reach {
                left = left.min(b);
            } else if b < 0.0 && x.hypot(y + r_turn) < reach {
                right = right.max(b);
            }
        }
    }
    let rel = |k: usize| wrap_angle((k as f64 + 0.5) * alpha - input.yaw);
    let free: Vec<bool> = (0..n)
        .map(|k| {
            let b = rel(k);
            !memory.blocked[k] && b <= left && b >= right
        })
        .collect();
    // 4. valleys and candidates
    let Some(start) = (0..n).find(|&k| !free[k]) else {
        // nothing blocked at all: straight at the target
        memory.previous = Some(input.yaw + input.target);
        return Some(input.target);
    };
    let target_abs = input.yaw + input.target;
    let k_target = sector(target_abs);
    let mut candidates: Vec<f64> = Vec::new();
    let mut k = 0;
    while k < n {
        let i = (start + k) % n;
        if !free[i] {
            k += 1;
            continue;
        }
        let first = k;
        while k < n && free[(start + k) % n] {
            k += 1;
        }
        let len = k - first;
        let (kr, kl) = (start + first, start + k - 1); // unwrapped sector numbers
        let centre = |s: f64| (s + 0.5) * alpha;
        let s_max = def.wide_valley.max(1) as usize;
        if len <= s_max {
            candidates.push(centre((kr + kl) as f64 / 2.0));
        } else {
            candidates.push(centre((kr + s_max / 2) as f64));
            candidates.push(centre((kl - s_max / 2) as f64));
            let inside = (kr..=kl).any(|s| s % n == k_target);
            if inside {
                candidates.push(target_abs);
            }
        }
    }
    let prev = memory.previous.unwrap_or(target_abs);
    let cost = |c: f64| {
        def.target_weight * wrap_angle(c - target_abs).abs()
            + def.heading_weight * wrap_angle(c - input.yaw).abs()
            + def.previous_weight * wrap_angle(c - prev).abs()
    };
    let best = candidates
        .into_iter()
        .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))?;
    memory.previous = Some(best);
    Some(wrap_angle(best - input.yaw))
}

#[cfg(test)]
#[path = "vfh_tests.rs"]
mod tests;
