//! The safety layer under every avoidance strategy (issue 17): whatever the strategy asks, the
//! chassis does not drive into what the laser sees.
//!
//! - **Swept footprint.** The robot's rectangle (chassis and wheels) is moved along the commanded arc, (v, w) held, for the horizon or the stopping time if
//!   longer; the first instant a scan point comes nearer the rectangle than the margin gives
//!   the free length ahead. When something is already nearer than the margin (a wall
//!   alongside), the bound is the clearance it has now: the robot may drive on along it, but
//!   not turn into it. Driving forward, the walkers' future places (`walker_lead`, issue 16;
//!   [`Situation::walkers`]) bound the free length too.
//! - **Stopping distance.** The forward speed is cut to the largest v with
//!   `v * latency + v^2 / (2 decel)` within the free length, and in proportion to the free
//!   length under `slow_distance` (slowing near obstacles). A turn in place whose swept
//!   rectangle comes within the margin of a point in the next fraction of a second is made
//!   while creeping forward if that arc is clear, or while reversing slowly if that arc is
//!   clear and the ground behind known clear, else not at all.
//! - **Yielding.** A tracked person within `yield_distance` ahead who walks toward the robot
//!   faster than `yield_speed` (their own velocity, estimated from the target's positions in
//!   the odometry frame) is not driven at: the robot stands and turns to face them.
//! - **Backing off.** When the tracked person is nearer than `back_off_distance` and ahead,
//!   or anything ahead nearer than that has been walking at the robot (a bystander closing
//!   in: the nearest thing in the sector ahead came nearer faster than `yield_speed` over the
//!   last two scans, in the odometry frame), the robot reverses, but only as far as the way
//!   behind is known to be clear.
//!   The URG-04LX sees 240 degrees: the 120 degrees behind it are blind, and the ground right
//!   behind the chassis is never in view. "Known clear" is therefore the length of the
//!   robot's own recent track straight behind it (ground its body has just covered, see
//!   [`track_behind`]), cut by any scan point the backward sweep would touch. A robot that has
//!   not driven forward does not back off; it stands. Something that moved into the blind
//!   sector since the robot passed is not seen by the laser; with the rear sonar ring
//!   (`sonar: (rear: true)`) its echoes are among the points, and cut the way back.
//!
//! Every function is pure: scan points and the target in the robot frame, odometry poses.

use std::f64::consts::FRAC_PI_2;

use super::WheelCommand;
use crate::geom::{Pose2, wrap_angle};
use crate::scene::{RobotDef, SafetyDef};

/// The robot's footprint in its own frame (x forward from the axle, y left), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Rear edge, m (negative).
    pub back: f64,
    /// Front edge, m.
    pub front: f64,
    /// Half the width, m.
    pub half_width: f64,
}

impl Footprint {
    /// The rectangle that holds the chassis (centred `CHASSIS_OFFSET_X` from the axle) and
    /// both wheels of `robot`; the P3-DX's 0.455 x 0.381 m body when a size is not positive.
    pub fn of(robot: &RobotDef) -> Footprint {
        let (back, front, half_width) = crate::scene::p3dx::outline(robot);
        Footprint {
            back,
            front,
            half_width,
        }
    }

    /// The rectangle grown by `m` on every side.
    pub fn grown(&self, m: f64) -> Footprint {
        let m = m.max(0.0);
        Footprint {
            back: self.back - m,
            front: self.front + m,
            half_width: self.half_width + m,
        }
    }

    /// Whether the point (robot frame) is inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.back && x <= self.front && y.abs() <= self.half_width
    }

    /// Distance from the axle to the farthest corner, m.
    pub fn reach(&self) -> f64 {
        self.back.abs().max(self.front.abs()).hypot(self.half_width)
    }
}

/// The pose after `t` s of (v, w) from the origin (exact arc).
pub fn arc_pose(v: f64, w: f64, t: f64) -> Pose2 {
    let th = w * t;
    if w.abs() < 1e-9 {
        return Pose2::new(v * t, 0.0, 0.0);
    }
    let r = v / w;
    Pose2::new(r * th.sin(), r * (1.0 - th.cos()), th)
}

/// Distance from (x, y) to the rectangle `fp`, m (0 inside).
pub fn clearance_to(fp: &Footprint, x: f64, y: f64) -> f64 {
    clearance_squared(fp, x, y).sqrt()
}

/// How much faster than a walker closing in the robot backs off from them, m/s.
const WALKER_SPEED_MARGIN: f64 = 0.05;
/// A walker closing in is backed off from this many seconds of their pace before they come
/// within `back_off_distance`, s: the robot needs about that long to reverse up to their
/// pace (its ramp), and a back-off that ends as soon as the gap is back over the distance
/// hands the robot back to a strategy that may turn into their way.
pub const WALKER_LEAD: f64 = 1.0;

/// The square of [`clearance_to`], m² (the guard compares squares: no root per point).
fn clearance_squared(fp: &Footprint, x: f64, y: f64) -> f64 {
    let dx = (fp.back - x).max(x - fp.front).max(0.0);
    let dy = (y.abs() - fp.half_width).max(0.0);
    dx * dx + dy * dy
}

/// What a sweep tries: the scan points within its reach as (distance from the axle, x, y), in
/// the scan's order; the clearance under which a point touches; the number of samples.
struct Sweep {
    near: Vec<(f64, f64, f64)>,
    limit: f64,
    steps: usize,
}

/// The [`Sweep`] of the arc (v, w) driven for `t_max` s (finite, positive): the limit is `margin`,
/// or less than the clearance now when something is already nearer; a sample every
/// centimetre and every degree, 1 to 400 of them.
fn sweep_of(
    points: &[(f64, f64)],
    (v, w, t_max): (f64, f64, f64),
    fp: &Footprint,
    margin: f64,
) -> Sweep {
    let margin = margin.max(0.0);
    let travel = v.abs() * t_max;
    let reach = fp.reach() + margin + travel;
    // (distance from the axle, x, y); the distance only bounds when a point can be touched,
    // with slack far above a rounding's difference, so the square root does
    let near: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .filter_map(|p| {
            let d2 = p.0 * p.0 + p.1 * p.1;
            (d2 <= reach * reach).then(|| (d2.sqrt(), p.0, p.1))
        })
        .collect();
    let now = near
        .iter()
        .map(|p| clearance_squared(fp, p.1, p.2))
        .fold(f64::INFINITY, f64::min)
        .sqrt();
    // a millimetre of slack, so that sampling a wall alongside does not read as closing in
    let limit = (margin.min(now) - 1e-3).max(0.0);
    let steps = ((travel / 0.01)
        .max((w * t_max).abs() / 1f64.to_radians())
        .ceil() as usize)
        .clamp(1, 400);
    Sweep { near, limit, steps }
}

/// `x.floor()`, by the CPU's truncation to an integer where that is the same (x non-negative
/// and below 2^52): without SSE4.1 the sweep's floors are calls into the runtime. Through a
/// signed integer, which x86-64 converts in one instruction each way (an unsigned one takes
/// several).
fn floor(x: f64) -> f64 {
    if (0.0..4.5e15).contains(&x) {
        (x as i64) as f64
    } else {
        x.floor()
    }
}

/// The first time in (0, `t_max`] at which the footprint, driven at (v, w), comes nearer one
/// of `points` (robot frame) than `margin`, or, when something is already nearer than that
/// (a wall alongside), nearer than it is now: a robot may drive along a wall a few
/// centimetres off, not into it. A point inside the footprint is always a contact. `None`:
/// clear all the way. The arc is sampled every centimetre and every degree.
pub fn first_contact(
    points: &[(f64, f64)],
    v: f64,
    w: f64,
    fp: &Footprint,
    margin: f64,
    t_max: f64,
) -> Option<f64> {
    if !(v.is_finite() && w.is_finite() && t_max.is_finite()) || t_max <= 0.0 {
        return None;
    }
    let Sweep { near, limit, steps } = sweep_of(points, (v, w, t_max), fp, margin);
    let limit2 = limit * limit;
    // Each point is tried at the samples in order, but a point found `c` clear of the
    // footprint cannot come within the limit sooner than (c - limit) / `speed` later: no
    // point of the rectangle moves faster than `speed`. Those samples are skipped; the
    // first sample at which any point touches is the same as trying every point at every
    // sample, for a fraction of the cost when the points stand well off the arc.
    // (the footprint's reach once: it is a hypot)
    let reach = fp.reach();
    let speed = v.abs() + w.abs() * reach;
    let per_second = steps as f64 / t_max;
    // the first sample at which a point touches, over the points tried so far
    let mut first = steps + 1;
    let mut poses: Vec<Option<(f64, f64, f64, f64)>> = vec![None; steps + 1];
    // the time of sample k, and how far from the axle a point may be and still be touched then
    let time_of = |k: usize| t_max * k as f64 / steps as f64;
    let bound_at = |k: usize| v.abs() * time_of(k) + reach + limit + 1e-9;
    // The first contact is the earliest over the points, whatever their order: a point out
    // of range at every sample before the first contact found so far cannot make it sooner.
    for p in &near {
        if p.0 > bound_at(first - 1) {
            continue;
        }
        // A point beyond the footprint's reach is first in range at about this sample (a
        // sample early, so that rounding never starts it late).
        let mut k = if v != 0.0 {
            let ahead = (p.0 - reach - limit) / v.abs();
            // (at least 1; through a signed integer, which only a sample past every other
            // could tell apart, and the loop stops before those)
            (floor(ahead * per_second) - 1.0).max(1.0) as i64 as usize
        } else {
            1
        };
        while k < first {
            // The arc pose lies within its arc length of the axle, and the footprint within
            // its reach of the pose: points farther than both and the limit cannot be
            // touched yet.
            if p.0 > bound_at(k) {
                if v == 0.0 {
                    break;
                }
                k += 1;
                continue;
            }
            // The sample's pose and the sine and cosine of its heading, each worked out
            // once however many points are tried there (the same arithmetic as
            // `Pose2::inverse_transform_point`, so the same bits).
            let (qx, qy, sin, cos) = *poses[k].get_or_insert_with(|| {
                let q = arc_pose(v, w, time_of(k));
                let (s, c) = q.yaw.sin_cos();
                (q.x, q.y, s, c)
            });
            let (dx, dy) = (p.1 - qx, p.2 - qy);
            let (x, y) = (cos * dx + sin * dy, -sin * dx + cos * dy);
            let c2 = clearance_squared(fp, x, y);
            if c2 <= 0.0 || c2 < limit2 {
                first = k;
                break;
            }
            if speed <= 0.0 {
                // standing still: what is clear now stays clear
                break;
            }
            // A nanometre under the bound covers the rounding of the clearance; the floor
            // may land on a sample that is still safe, never past one that is not.
            let lead = (c2.sqrt() - limit - 1e-9) / speed;
            let next = floor(k as f64 + lead * per_second);
            k = if next > k as f64 {
                // non-negative and whole, at most `first`: exact through a signed integer
                next.min(first as f64) as i64 as usize
            } else {
                k + 1
            };
        }
    }
    (first <= steps).then(|| time_of(first))
}

/// The free length ahead along (v, w) for up to `t_max` s, m: `v * t` at the first contact,
/// or the whole travel when there is none.
pub fn free_length(
    points: &[(f64, f64)],
    v: f64,
    w: f64,
    fp: &Footprint,
    margin: f64,
    t_max: f64,
) -> f64 {
    let t = first_contact(points, v, w, fp, margin, t_max).unwrap_or(t_max);
    v.abs() * t
}

/// How far the robot can reverse straight over ground it has just covered, m: walking its
/// odometry `track` (oldest first) back from the newest pose, the farthest pose that lies
/// behind the current one within `lateral` of its centre line and within 20 degrees of its
/// heading, every pose on the way included. 0 when it has not driven forward.
pub fn track_behind(track: &[Pose2], now: Pose2, lateral: f64) -> f64 {
    let mut best: f64 = 0.0;
    for p in track.iter().rev() {
        let (x, y) = now.inverse_transform_point(p.x, p.y);
        let turned = wrap_angle(p.yaw - now.yaw).abs();
        if y.abs() > lateral || turned > 20f64.to_radians() {
            break;
        }
        // Poses ahead (the way just reversed over) are passed, not the end of the track.
        best = best.max(-x);
    }
    best
}

/// What the safety layer did to a command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Passed unchanged.
    Clear,
    /// Forward speed cut (stopping distance or slowing near an obstacle).
    Slowed {
        /// The strategy's speed, m/s.
        from: f64,
        /// The speed let through, m/s.
        to: f64,
        /// Free length along the arc, m.
        free: f64,
    },
    /// A turn in place withheld: the swept rectangle would touch a point.
    TurnWithheld,
    /// A turn in place that would touch, made while creeping forward instead.
    Creep,
    /// A turn in place that would touch, made while reversing over known ground instead.
    Reverse,
    /// Not driving at a person who walks toward the robot.
    Yield {
        /// Their closing speed, m/s.
        closing: f64,
    },
    /// Reversing away from the person.
    BackOff {
        /// The person's distance D, m.
        person: f64,
        /// How far back is known clear, m.
        room: f64,
    },
}

/// What the guard knows besides the command.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    /// Every scan point (robot frame), the person's included: the person is not to be touched;
    /// the follower adds what it remembers out of view and the rear sonar ring's echoes.
    pub points: &'a [(f64, f64)],
    /// The tracked person (robot frame, the shirt's surface) while in view.
    pub person: Option<(f64, f64)>,
    /// Known clear ground straight behind, m ([`track_behind`]).
    pub behind: f64,
    /// The top forward speed, m/s.
    pub max_speed: f64,
    /// How fast the person walks toward the robot, m/s (their own motion, not the robot's;
    /// 0 when unknown).
    pub closing: f64,
    /// The nearest scan point ahead (robot frame) of something that walks at the robot, and
    /// how fast it closes in (m/s): a bystander closing in (issue 16). It is backed off from
    /// once nearer than `back_off_distance` plus [`WALKER_LEAD`] of its pace.
    pub approaching: Option<((f64, f64), f64)>,
    /// Walkers' points where they will be (robot frame, `walker_lead` on at their pace): the
    /// sweep ahead keeps off them as off `points`; turns and backing off do not look at them.
    pub walkers: &'a [(f64, f64)],
}

/// The command let through, and what was done to it.
pub fn guard(
    def: &SafetyDef,
    fp: &Footprint,
    cmd: WheelCommand,
    s: &Situation,
) -> (WheelCommand, Action) {
    if !def.enabled {
        return (cmd, Action::Clear);
    }
    // the tracked person too near, or anyone walking at the robot: room, if the way back is
    // known clear
    let person = s.person.map(|p| (p, None));
    let walker = s.approaching.map(|(p, closing)| (p, Some(closing)));
    for (p, closing) in [person, walker].into_iter().flatten() {
        if let Some(out) = back_off(def, fp, cmd, p, closing, s) {
            return out;
        }
    }
    let (mut v, w) = (cmd.v, cmd.w);
    if let Some(p) = s
        .person
        .filter(|p| p.0 > 0.0 && p.0.hypot(p.1) < def.yield_distance)
    {
        // a person walking at the robot: driving at them only closes the gap faster
        if v > 0.0 && s.closing > def.yield_speed && p.1.atan2(p.0).abs() < FRAC_PI_2 {
            let w2 = turn(def, fp, 0.0, w, s);
            return (
                WheelCommand { v: 0.0, w: w2 },
                Action::Yield { closing: s.closing },
            );
        }
    }
    if v > 0.0 {
        let a = def.decel.max(1e-3);
        let from = v;
        let mut free = f64::INFINITY;
        // the arc tightens as v falls with w held: check again at the new speed
        for _ in 0..3 {
            let stop_time = v / a + def.latency;
            let t_max = def
                .horizon
                .max(stop_time)
                .max(def.slow_distance / v.max(0.05));
            free = free_length(s.points, v, w, fp, def.margin, t_max);
            if !s.walkers.is_empty() {
                free = free.min(free_length(s.walkers, v, w, fp, def.margin, t_max));
            }
            let l = def.latency;
            let v_stop = a * (-l + (l * l + 2.0 * free / a).sqrt());
            let v_slow = if def.slow_distance > 0.0 {
                s.max_speed * free / def.slow_distance
            } else {
                f64::INFINITY
            };
            let allowed = v_stop.min(v_slow);
            if allowed >= v - 1e-9 {
                break;
            }
            v = if allowed < 0.02 { 0.0 } else { allowed };
            if v == 0.0 {
                break;
            }
        }
        if v < from {
            let cmd = WheelCommand {
                v,
                w: turn(def, fp, v, w, s),
            };
            return (cmd, Action::Slowed { from, to: v, free });
        }
        return (cmd, Action::Clear);
    }
    let w2 = turn(def, fp, v.max(0.0), w, s);
    if w2 != w {
        // a turn in place that would touch: turn while creeping forward if that arc is
        // clear, or while reversing if the arc back is clear and on ground the robot has
        // just covered
        let creep = 0.5 * def.back_speed;
        let t = (0.25 * def.horizon).max(0.1);
        let clear = |v: f64| first_contact(s.points, v, w, fp, def.margin, 4.0 * t).is_none();
        if creep > 0.0 && clear(creep) {
            return (WheelCommand { v: creep, w }, Action::Creep);
        }
        if creep > 0.0 && s.behind > def.margin + creep * t && clear(-creep) {
            return (WheelCommand { v: -creep, w }, Action::Reverse);
        }
        let cmd = WheelCommand {
            v: v.max(0.0),
            w: w2,
        };
        return (cmd, Action::TurnWithheld);
    }
    (cmd, Action::Clear)
}

/// The share of the horizon a turn in place is swept for ([`turn`]). A quarter (0.25 s) was
/// too short: among moving people a robot nearly standing went on turning toward a contact
/// that each tick found 0.28 s ahead, and brought its rear corner onto a bystander as the
/// turn ran down (issue 16; VFH+ with the camera, 20 people, seed 4).
const TURN_HORIZON_SHARE: f64 = 0.5;

/// The turn rate let through at forward speed `v`: with the robot (nearly) standing, a turn
/// whose swept rectangle comes within the margin of a point within [`TURN_HORIZON_SHARE`] of
/// the horizon is withheld (a turn in place does not follow the arc exactly: the caster
/// drags the axle).
fn turn(def: &SafetyDef, fp: &Footprint, v: f64, w: f64, s: &Situation) -> f64 {
    if v > 0.05 || w == 0.0 {
        return w;
    }
    let t = (TURN_HORIZON_SHARE * def.horizon).max(0.1);
    match first_contact(s.points, v, w, fp, def.margin, t) {
        Some(_) => 0.0,
        None => w,
    }
}

/// Reversing from a person at `p` (robot frame) who closes in, when the way behind is known
/// clear. From the tracked person (`closing` None): when the strategy does not drive
/// forward, at `back_speed`, turning as the strategy asks (within 0.5 rad/s). From a walker
/// closing in at `closing` m/s (a bystander, whom no strategy faces): whatever the strategy
/// asks (driving on would meet them), straight back along the track that is known clear, at
/// `back_speed` or, when the walker comes faster, a little faster than they close in (up to
/// the top speed), so that the gap holds while the known way behind lasts.
fn back_off(
    def: &SafetyDef,
    fp: &Footprint,
    cmd: WheelCommand,
    p: (f64, f64),
    closing: Option<f64>,
    s: &Situation,
) -> Option<(WheelCommand, Action)> {
    let turn = closing.is_none();
    let d = p.0.hypot(p.1);
    let within = def.back_off_distance + closing.map_or(0.0, |c| WALKER_LEAD * c.max(0.0));
    if d.is_nan()
        || d >= within
        || p.0 <= 0.0
        || p.1.atan2(p.0).abs() > if turn { 60f64 } else { 90f64 }.to_radians()
    {
        return None;
    }
    if def.back_speed <= 0.0 || (turn && cmd.v > 0.0) {
        return None;
    }
    let speed = match closing {
        Some(c) if c.is_finite() => def
            .back_speed
            .max((c + WALKER_SPEED_MARGIN).min(s.max_speed)),
        _ => def.back_speed,
    };
    let v = -speed;
    let w = if turn { cmd.w.clamp(-0.5, 0.5) } else { 0.0 };
    // the way behind: the track, and whatever the laser does see there
    let want = (within - d) + 0.1;
    let t_max = want / speed;
    let seen = free_length(s.points, v, w, fp, def.margin, t_max);
    let room = s.behind.min(seen) - def.margin;
    if room < 0.03 {
        return None;
    }
    Some((WheelCommand { v, w }, Action::BackOff { person: d, room }))
}

#[cfg(test)]
#[path = "safety_tests.rs"]
mod tests;
