//! Obstacle handling for the follower: laser returns in the robot frame, clustering, the
//! blocking test, the hard stop and the dummy point of the paper's Fig. 4.
//!
//! Everything here is pure geometry on [`LaserScan`] data in the robot's base frame (x forward,
//! y left, REP 103). Bearings are counter-clockwise positive, measured from the robot's heading
//! at the robot's origin; ranges used against thresholds are measured from the laser.

use crate::geom::{Pose2, hypot_at_most, hypot_exceeds, wrap_angle};
use crate::types::LaserScan;

/// One usable laser return, moved into the robot's current base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Return {
    /// Index of the ray in the scan.
    pub index: usize,
    /// Position in the robot frame, m (forward).
    pub x: f64,
    /// Position in the robot frame, m (left).
    pub y: f64,
    /// The offset from the laser's current position, m (robot frame): its length is the
    /// range.
    pub from_laser: (f64, f64),
}

impl Return {
    /// A return at robot-frame (x, y) seen by a laser at robot-frame `laser`.
    pub fn new(index: usize, x: f64, y: f64, laser: (f64, f64)) -> Self {
        Return {
            index,
            x,
            y,
            from_laser: (x - laser.0, y - laser.1),
        }
    }

    /// Distance from the laser's current position, m: worked out when asked for (most
    /// returns are only compared with a distance: [`Return::within`]).
    pub fn range(&self) -> f64 {
        self.from_laser.0.hypot(self.from_laser.1)
    }

    /// Whether the range is at most `limit` (`range() <= limit`, mostly without its square
    /// root).
    pub fn within(&self, limit: f64) -> bool {
        hypot_at_most(self.from_laser.0, self.from_laser.1, limit)
    }

    /// Bearing from the robot's heading, rad, counter-clockwise positive: worked out when
    /// asked for (most returns are never asked, and re-placing a scan each tick would
    /// otherwise take an arctangent per point).
    pub fn bearing(&self) -> f64 {
        self.y.atan2(self.x)
    }

    /// Distance from the robot's origin, m.
    pub fn norm(&self) -> f64 {
        self.x.hypot(self.y)
    }

    /// Distance to a robot-frame point, m.
    pub fn distance_to(&self, p: (f64, f64)) -> f64 {
        (self.x - p.0).hypot(self.y - p.1)
    }
}

/// The usable returns of `scan`, with `laser` the laser's pose in the robot's *current* frame
/// (the scan's mount pose, moved through odometry when the robot has driven since the scan).
///
/// `+inf` (no return), NaN and ranges past `range_max` are dropped. `-inf` means "closer than
/// `range_min`" (REP 117): something is right at the laser, so it is kept as a return at
/// `range_min`; finite ranges under `range_min` are treated the same way.
pub fn returns(scan: &LaserScan, laser: Pose2) -> Vec<Return> {
    let mut local = Vec::new();
    laser_points(scan, &mut RayTrig::default(), &mut local);
    place(&local, laser)
}

/// The cosine and sine of every ray's angle in a scan's layout, kept from scan to scan: a
/// laser's scans share their angles, so the follower works them out once, not per point per
/// scan.
#[derive(Debug, Clone, Default)]
pub struct RayTrig {
    /// The layout the table is for: first angle's and increment's bits, rays.
    layout: (u32, u32, usize),
    table: Vec<(f64, f64)>,
}

impl RayTrig {
    /// (cos, sin) of each ray's angle of `scan` (NaN for a non-finite angle).
    fn of(&mut self, scan: &LaserScan) -> &[(f64, f64)] {
        let n = scan.ranges.len();
        let layout = (scan.angle_min.to_bits(), scan.angle_increment.to_bits(), n);
        if layout != self.layout || self.table.len() != n {
            self.layout = layout;
            self.table.clear();
            self.table.extend((0..n).map(|i| {
                let a = f64::from(scan.angle(i));
                (a.cos(), a.sin())
            }));
        }
        &self.table
    }
}

/// A usable return in the laser's own frame: (ray index, x, y), m. A scan's are the same at
/// every control tick until the next scan, so the follower works them out once a scan.
pub type LaserPoint = (usize, f64, f64);

/// The first half of [`returns`]: the usable rays of `scan` as points in the laser's frame,
/// into `out` (cleared first); `trig` keeps the rays' directions between calls.
pub fn laser_points(scan: &LaserScan, trig: &mut RayTrig, out: &mut Vec<LaserPoint>) {
    out.clear();
    let range_min = if scan.range_min.is_finite() {
        f64::from(scan.range_min).max(0.0)
    } else {
        0.0
    };
    let range_max = if scan.range_max.is_nan() {
        f64::INFINITY
    } else {
        f64::from(scan.range_max)
    };
    out.reserve(scan.ranges.len());
    let trig = trig.of(scan);
    for (i, (&r, &(cos, sin))) in scan.ranges.iter().zip(trig).enumerate() {
        let r = f64::from(r);
        let r = if r.is_nan() || r == f64::INFINITY || r > range_max {
            continue;
        } else if r < range_min {
            // -inf and finite values under range_min: an object at the window
            range_min
        } else {
            r
        };
        // A finite angle's cosine is finite; a non-finite angle's is NaN.
        if !cos.is_finite() {
            continue;
        }
        out.push((i, r * cos, r * sin));
    }
}

/// The second half of [`returns`]: laser-frame points placed with `laser`, the laser's pose
/// in the robot's current frame.
pub fn place(points: &[LaserPoint], laser: Pose2) -> Vec<Return> {
    let mut out = Vec::with_capacity(points.len());
    for &(index, lx, ly) in points {
        let (x, y) = laser.transform_point(lx, ly);
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        out.push(Return::new(index, x, y, (laser.x, laser.y)));
    }
    out
}

/// The returns not within `radius` of `person` (robot frame), if a person is tracked: the
/// tracked person's own returns are never obstacles.
pub fn without_person(returns: &[Return], person: Option<(f64, f64)>, radius: f64) -> Vec<Return> {
    match person {
        Some(p) => returns
            .iter()
            .filter(|r| hypot_exceeds(r.x - p.0, r.y - p.1, radius))
            .copied()
            .collect(),
        None => returns.to_vec(),
    }
}

/// The nearest return within `range` of the laser and within `sector` rad of the heading: the
/// obstacle in the way of a robot driving forward. Its index into `returns`.
pub fn blocking(returns: &[Return], range: f64, sector: f64) -> Option<usize> {
    nearest(returns, |r| r.within(range) && r.bearing().abs() <= sector)
}

/// The nearest return within `range` of the laser that lies within `half_width` of the
/// straight path from the robot to `to` (robot frame): something new in the way of a robot
/// going to a dummy point. Its index into `returns`.
pub fn path_blocked(
    returns: &[Return],
    to: (f64, f64),
    range: f64,
    half_width: f64,
) -> Option<usize> {
    nearest(returns, on_path(to, range, half_width)?)
}

/// Whether a return lies on the straight path to `to` as [`path_blocked`] reads it: within
/// `range` of the laser, ahead, no farther along than `to` and `half_width`, and within
/// `half_width` of the line. `None` when `to` is (nearly) the robot's own position.
pub fn on_path(to: (f64, f64), range: f64, half_width: f64) -> Option<impl Fn(&Return) -> bool> {
    let len = to.0.hypot(to.1);
    if len.is_nan() || len <= 1e-9 {
        return None;
    }
    let (ux, uy) = (to.0 / len, to.1 / len);
    Some(move |r: &Return| {
        let along = r.x * ux + r.y * uy;
        let across = (-r.x * uy + r.y * ux).abs();
        r.within(range) && along > 0.0 && along <= len + half_width && across < half_width
    })
}

/// Whether driving forward would hit a return now: one within `stop_distance` of the laser
/// and ahead of the robot's origin within `half_width` of its centre line.
pub fn hard_stop(returns: &[Return], stop_distance: f64, half_width: f64) -> bool {
    returns
        .iter()
        .any(|r| r.within(stop_distance) && r.x > 0.0 && r.y.abs() <= half_width)
}

fn nearest(returns: &[Return], pred: impl Fn(&Return) -> bool) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, r) in returns.iter().enumerate() {
        if pred(r) {
            let range = r.range();
            if best.is_none_or(|(_, d)| range < d) {
                best = Some((i, range));
            }
        }
    }
    best.map(|b| b.0)
}

/// The returns of one obstacle: the cluster around a seed return.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// The obstacle's returns in scan order.
    pub points: Vec<Return>,
    /// The return that triggered avoidance (the nearest in the way).
    pub seed: Return,
}

impl Obstacle {
    /// The cluster around `returns[seed]`: neighbours in scan order join while consecutive
    /// points are less than `gap` apart (Euclidean, so rays without a return in between, e.g.
    /// dropouts, do not split an obstacle).
    pub fn around(returns: &[Return], seed: usize, gap: f64) -> Option<Obstacle> {
        let s = *returns.get(seed)?;
        let joined = |a: &Return, b: &Return| (a.x - b.x).hypot(a.y - b.y) < gap;
        let mut lo = seed;
        while lo > 0 && joined(&returns[lo - 1], &returns[lo]) {
            lo -= 1;
        }
        let mut hi = seed;
        while hi + 1 < returns.len() && joined(&returns[hi], &returns[hi + 1]) {
            hi += 1;
        }
        Some(Obstacle {
            points: returns[lo..=hi].to_vec(),
            seed: s,
        })
    }

    /// Bearing of a point, unwrapped around the seed's bearing so that an obstacle never
    /// straddles the +-pi seam.
    fn unwrapped(&self, r: &Return) -> f64 {
        self.seed.bearing() + wrap_angle(r.bearing() - self.seed.bearing())
    }

    /// The edge points: the returns of smallest (rightmost) and largest (leftmost) bearing
    /// relative to the robot's heading.
    pub fn edges(&self) -> (Return, Return) {
        let mut right = self.seed;
        let mut left = self.seed;
        for p in &self.points {
            if self.unwrapped(p) < self.unwrapped(&right) {
                right = *p;
            }
            if self.unwrapped(p) > self.unwrapped(&left) {
                left = *p;
            }
        }
        (right, left)
    }
}

/// Which way round an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Past the obstacle's left edge (its largest bearing).
    Left,
    /// Past the obstacle's right edge (its smallest bearing).
    Right,
}

impl Side {
    /// The opposite side.
    pub fn other(&self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// The side's name, for logs.
    pub fn name(&self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// The side to pass on: the edge angularly nearer the goal's bearing (the target, or the
/// last-seen position); with no goal, the side with more free space in `all` (the farthest
/// nearest return in the 45 degrees beyond each edge).
pub fn choose_side(obstacle: &Obstacle, goal: Option<(f64, f64)>, all: &[Return]) -> Side {
    let (right, left) = obstacle.edges();
    let (rb, lb) = (obstacle.unwrapped(&right), obstacle.unwrapped(&left));
    if let Some(g) = goal.filter(|g| g.0.is_finite() && g.1.is_finite()) {
        let gb = g.1.atan2(g.0);
        let dl = wrap_angle(lb - gb).abs();
        let dr = wrap_angle(rb - gb).abs();
        return if dl <= dr { Side::Left } else { Side::Right };
    }
    let window = std::f64::consts::FRAC_PI_4;
    let free = |from: f64, sign: f64| {
        all.iter()
            .filter(|r| {
                let d = sign * wrap_angle(r.bearing() - from);
                d > 0.0 && d <= window
            })
            .map(Return::norm)
            .fold(f64::INFINITY, f64::min)
    };
    if free(lb, 1.0) >= free(rb, -1.0) {
        Side::Left
    } else {
        Side::Right
    }
}

/// The dummy point (robot frame) past `side` of `obstacle` (Fig. 4).
///
/// Its bearing is past every return of the obstacle by the angle whose straight path from the
/// robot passes that return `clearance` away (asin(clearance / distance)); the extreme return
/// fixes it. Its distance is the foot of that path beside the extreme return, or wherever the
/// path leaves every return's `clearance` disc if later, plus `forward` so that the body gets
/// past the edge; and never short of abreast of the edge point itself. So the point, and the
/// whole straight path to it, clear every return of the obstacle by at least `clearance`
/// (half the robot's width plus the margin).
pub fn dummy_point(obstacle: &Obstacle, side: Side, clearance: f64, forward: f64) -> (f64, f64) {
    let sign = match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    };
    let c = clearance.max(0.0);
    let offset = |r: &Return| {
        let n = r.norm();
        if n > c {
            (c / n).asin()
        } else {
            std::f64::consts::FRAC_PI_2
        }
    };
    // The extreme bearing over all returns, and the return that fixes it.
    let mut best = obstacle.seed;
    let mut bearing = obstacle.unwrapped(&best) + sign * offset(&best);
    for p in &obstacle.points {
        let b = obstacle.unwrapped(p) + sign * offset(p);
        if sign * (b - bearing) > 0.0 {
            bearing = b;
            best = *p;
        }
    }
    let (ux, uy) = (bearing.cos(), bearing.sin());
    let mut dist = (best.norm() * offset(&best).cos()).max(0.0);
    for p in &obstacle.points {
        let along = p.x * ux + p.y * uy;
        let across = (-p.x * uy + p.y * ux).abs();
        if across < c {
            dist = dist.max(along + (c * c - across * across).sqrt());
        }
    }
    // issue 17: at least abreast of the edge being passed (Fig. 4 puts the point beside the
    // edge): with the trigger on the swept path, the robot can be beside a long wall when it
    // plans, and the returns alongside alone would put the point short of the wall's end
    let (right, left) = obstacle.edges();
    let edge = if sign > 0.0 { left } else { right };
    let dist = dist.max(edge.x * ux + edge.y * uy);
    let dist = dist + forward.max(0.0);
    (dist * ux, dist * uy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scan from -90 to +90 degrees in 1 degree steps, laser at the robot's origin.
    fn scan(ranges: Vec<f32>) -> LaserScan {
        LaserScan {
            stamp: 0.0,
            frame: Pose2::default(),
            angle_min: -std::f32::consts::FRAC_PI_2,
            angle_max: std::f32::consts::FRAC_PI_2,
            angle_increment: std::f32::consts::PI / 180.0,
            time_increment: 0.0,
            scan_time: 0.1,
            range_min: 0.02,
            range_max: 5.0,
            ranges,
        }
    }

    fn empty() -> Vec<f32> {
        vec![f32::INFINITY; 181]
    }

    #[test]
    fn odd_ranges_are_dropped_or_kept_at_range_min() {
        let mut r = empty();
        r[10] = f32::NAN;
        r[20] = f32::NEG_INFINITY;
        r[30] = 9.0; // past range_max
        r[40] = 1.0;
        let got = returns(&scan(r), Pose2::default());
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].index, 20);
        assert!((got[0].range() - 0.02).abs() < 1e-6);
        assert_eq!(got[1].index, 40);
        assert!(got.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
    }

    #[test]
    fn returns_move_with_the_laser_mount() {
        let mut r = empty();
        r[90] = 1.0; // straight ahead of the laser
        let got = returns(&scan(r), Pose2::new(0.17, 0.0, 0.0));
        assert!((got[0].x - 1.17).abs() < 1e-6 && got[0].y.abs() < 1e-6);
        assert!((got[0].range() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn clusters_split_at_range_jumps_and_survive_dropouts() {
        let mut r = empty();
        r[80..=100].fill(0.4);
        r[90] = f32::INFINITY; // a dropout inside the box
        r[101..=110].fill(2.0); // something far behind, next in scan order
        let all = returns(&scan(r), Pose2::default());
        let seed = blocking(&all, 0.5, 0.8).expect("the box blocks");
        let ob = Obstacle::around(&all, seed, 0.15).expect("seed exists");
        let idx: Vec<usize> = ob.points.iter().map(|p| p.index).collect();
        assert_eq!(idx.first(), Some(&80));
        assert_eq!(idx.last(), Some(&100));
        let (right, left) = ob.edges();
        assert_eq!((right.index, left.index), (80, 100));
    }

    #[test]
    fn dummy_point_clears_every_return_of_the_obstacle() {
        // an oblique face: nearer on the right
        let mut r = empty();
        for (k, v) in r[70..=105].iter_mut().enumerate() {
            *v = 0.5 + 0.01 * k as f32;
        }
        let all = returns(&scan(r), Pose2::default());
        let seed = blocking(&all, 0.6, 0.8).expect("blocks");
        let ob = Obstacle::around(&all, seed, 0.15).expect("seed");
        for side in [Side::Left, Side::Right] {
            let d = dummy_point(&ob, side, 0.44, 0.2);
            let min = ob
                .points
                .iter()
                .map(|p| p.distance_to(d))
                .fold(f64::INFINITY, f64::min);
            assert!(
                min >= 0.44 - 1e-9,
                "{side:?}: {d:?} only {min} from the obstacle"
            );
            // and the straight path there is clear too
            assert_eq!(
                path_blocked(&ob.points, d, 10.0, 0.44 - 1e-6),
                None,
                "{side:?}"
            );
            let (right, left) = ob.edges();
            let b = d.1.atan2(d.0);
            match side {
                Side::Left => assert!(b > left.bearing()),
                Side::Right => assert!(b < right.bearing()),
            }
        }
    }

    #[test]
    fn with_no_goal_the_freer_side_wins() {
        let mut r = empty();
        r[85..=95].fill(0.4);
        r[100..=130].fill(0.8); // a wall on the left beyond the obstacle's edge
        let all = returns(&scan(r), Pose2::default());
        let seed = blocking(&all, 0.5, 0.8).expect("blocks");
        let ob = Obstacle::around(&all, seed, 0.15).expect("seed");
        assert_eq!(choose_side(&ob, None, &all), Side::Right);
    }

    #[test]
    fn person_returns_are_removed() {
        let mut r = empty();
        r[85..=95].fill(0.45);
        let all = returns(&scan(r), Pose2::default());
        assert!(blocking(&all, 0.5, 0.8).is_some());
        let rest = without_person(&all, Some((0.45, 0.0)), 0.5);
        assert!(rest.is_empty());
        assert_eq!(blocking(&rest, 0.5, 0.8), None);
    }

    #[test]
    fn hard_stop_only_for_returns_in_the_swath() {
        let mut r = empty();
        r[180] = 0.2; // straight left, beside the robot
        let all = returns(&scan(r), Pose2::default());
        assert!(!hard_stop(&all, 0.25, 0.2));
        let mut r = empty();
        r[90] = 0.2;
        let all = returns(&scan(r), Pose2::default());
        assert!(hard_stop(&all, 0.25, 0.2));
    }
}
