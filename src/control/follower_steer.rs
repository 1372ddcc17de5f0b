//! The follower's side of issue 17: the swept-path trigger, `Avoid` steered by VFH+ or the
//! potential field, and the safety layer applied to every command.
//!
//! A child module of `follower`, so that the state machine there changes only by a few calls.

use super::{Follower, STOP_SWATH_MARGIN, State, polar};
use crate::control::avoid::{self, Return};
use crate::control::cause::{AvoidEnd, Cause};
use crate::control::safety::{self, Action, Situation};
use crate::control::{WheelCommand, potential, vfh};
use crate::geom::{Pose2, hypot_at_most, hypot_exceeds, wrap_angle};
use crate::scene::AvoidanceDef;

/// The person's last position (odometry frame), velocity (m/s) and frame time (s).
pub(super) type PersonTrack = ((f64, f64), (f64, f64), f64);

/// Odometry poses kept for the known-clear way behind: 3 m of the way at TRACK_SPACING.
const TRACK_LEN: usize = 150;
/// A pose is kept once the robot has moved this far from the last kept one, m (or turned
/// TRACK_TURN): a robot that stands keeps the way it came by, a waiting follower included.
const TRACK_SPACING: f64 = 0.02;
/// ... or turned this far, rad (2 degrees).
const TRACK_TURN: f64 = 0.035;

/// Scan points are kept this far beyond the back-off distance, m.
const WATCH_BEYOND: f64 = 1.0;
/// Scan points this near the tracked person's shirt (robot frame, m) are theirs: the watch
/// for walkers leaves them to the rule for the person (their legs and body lie within a
/// body's width of the shirt's surface).
const PERSON_APART: f64 = 0.6;
/// The watch for walkers runs while the last command drove forward no faster than this, m/s.
const WALKER_WATCH_SPEED: f64 = 0.15;
/// ... and turned no faster than this, rad/s.
const WALKER_WATCH_TURN: f64 = 0.3;
/// The fastest pace read as someone walking at the robot, m/s: a nearest point that jumps
/// nearer faster than a run (the nearest thing ahead changing from one object to another)
/// is not a walker.
const MAX_WALKING_PACE: f64 = 3.0;
/// Half the sector ahead watched for something walking at the robot, rad (90 degrees: the
/// front half, front corners included, where a walker meets a standing robot).
const WATCH_HALF_ANGLE: f64 = std::f64::consts::FRAC_PI_2;
// `FrontWatch::approaching` takes everything ahead as within the half angle.
const _: () = assert!(WATCH_HALF_ANGLE >= std::f64::consts::FRAC_PI_2);

/// How long points that went out of the laser's view are remembered, s.
const UNSEEN_SECONDS: f64 = 1.0;
/// Points are remembered this near the robot's centre, m: past the corners (0.3 m from the
/// centre) by more than the margin, as far as a turn in place reaches. 0.8 m gave the same
/// crowd sweeps and raised the control stage's median at 50 people by 15 to 20 % (0.5 m: 5
/// to 7 %, one sitting).
const UNSEEN_REACH: f64 = 0.5;

/// Scan points near the robot that have gone out of the laser's view since (issue 16). The
/// URG-04LX sees 240 degrees: a robot turning in place turns its flank and then its rear
/// toward what it saw beside it a moment ago, and a bystander beside it then stands in the
/// blind sector, where the sweep of the chassis' rear corners would find nothing. Each scan's
/// points (odometry frame) are kept until a later scan has the place in its field of view
/// (that scan then shows whatever is still there) or for [`UNSEEN_SECONDS`]; so every place
/// is remembered from the last scan that saw it, once.
#[derive(Debug, Clone, Default)]
pub(super) struct Unseen {
    scans: std::collections::VecDeque<(f64, Vec<(f64, f64)>)>,
}

impl Unseen {
    /// Takes scan `stamp` (its `returns` in the robot frame at `odom`, the laser at `mount`
    /// on the robot, seeing from `angle_min` to `angle_max` rad out to `range_max` m): drops
    /// what this scan sees from the older scans, and the scans older than
    /// [`UNSEEN_SECONDS`].
    pub(super) fn push(
        &mut self,
        stamp: f64,
        odom: Pose2,
        mount: Pose2,
        (angle_min, angle_max, range_max): (f64, f64, f64),
        returns: &[Return],
    ) {
        let laser = odom.compose(&mount);
        // In front of the laser (x > 0) the arctangent lies within +-FRAC_PI_2 (rounded): a
        // view at least that wide holds it without working it out.
        let wide =
            angle_min <= -std::f64::consts::FRAC_PI_2 && angle_max >= std::f64::consts::FRAC_PI_2;
        let in_view = |p: &(f64, f64)| {
            let (x, y) = laser.inverse_transform_point(p.0, p.1);
            hypot_at_most(x, y, range_max) && {
                (wide && x > 0.0 && !y.is_nan()) || {
                    let a = y.atan2(x);
                    a >= angle_min && a <= angle_max
                }
            }
        };
        // the expired scans go first (the last one's buffer is reused), then what this scan
        // sees goes from the rest
        let mut points = Vec::new();
        while self
            .scans
            .front()
            .is_some_and(|(t, _)| *t < stamp - UNSEEN_SECONDS)
        {
            points = self.scans.pop_front().map(|s| s.1).unwrap_or_default();
        }
        for (_, kept) in &mut self.scans {
            kept.retain(|p| !in_view(p));
        }
        points.clear();
        points.extend(
            returns
                .iter()
                .filter(|r| hypot_at_most(r.x, r.y, UNSEEN_REACH))
                .map(|r| odom.transform_point(r.x, r.y)),
        );
        self.scans.push_back((stamp, points));
    }

    /// The remembered points that the latest scan did not see, in the robot frame at `odom`,
    /// appended to `out`.
    pub(super) fn extend_into(&self, odom: Pose2, out: &mut Vec<(f64, f64)>) {
        let older = self.scans.len().saturating_sub(1);
        for (_, points) in self.scans.iter().take(older) {
            out.extend(
                points
                    .iter()
                    .map(|p| odom.inverse_transform_point(p.0, p.1)),
            );
        }
    }
}

/// The last three scans' points near the robot, in the odometry frame (so that the robot's
/// own motion cancels out when they are compared): what came nearer in front over two scan
/// periods, faster than a walking pace, walks at the robot (issue 16: a bystander closing in
/// gets room). Two periods and a pace of `yield_speed` keep the laser's noise (1 cm) from
/// reading as motion: 0.3 m/s over 0.2 s is 6 cm.
#[derive(Debug, Clone, Default)]
pub(super) struct FrontWatch {
    scans: std::collections::VecDeque<(f64, Vec<(f64, f64)>)>,
    /// The walkers of the latest scan: each one's points (a range of the latest scan's) and
    /// velocity, odometry frame, m/s ([`FrontWatch::walkers_into`]).
    walkers: Vec<(std::ops::Range<usize>, (f64, f64))>,
}

/// Consecutive scan points nearer than this belong to one thing, m.
const CLUSTER_GAP: f64 = 0.15;
/// A thing wider than this (first to last point) is not a walker, m: a wall, a box's face.
const WALKER_WIDTH: f64 = 0.8;
/// A walker's centroid two scan periods back lies within this of where it is, m (2 m/s).
const WALKER_MATCH: f64 = 0.45;
/// The slowest pace read as walking, m/s: slower, the centroid's drift is the laser's
/// sampling of a standing body.
const WALKER_MIN_PACE: f64 = 0.3;

impl FrontWatch {
    /// Keeps scan `stamp`'s returns (robot frame at `odom`) within `reach`, and finds its
    /// walkers when `walkers` is set (the safety layer has a `walker_lead`).
    pub(super) fn push(
        &mut self,
        stamp: f64,
        odom: Pose2,
        returns: &[Return],
        reach: f64,
        walkers: bool,
    ) {
        let mut points = if self.scans.len() == 3 {
            self.scans.pop_front().map(|s| s.1).unwrap_or_default()
        } else {
            Vec::new()
        };
        points.clear();
        points.extend(
            returns
                .iter()
                .filter(|r| r.within(reach))
                .map(|r| odom.transform_point(r.x, r.y)),
        );
        self.scans.push_back((stamp, points));
        self.walkers.clear();
        if walkers {
            self.find_walkers();
        }
    }

    /// Finds the walkers of the latest scan: runs of consecutive points (in scan order, each
    /// within [`CLUSTER_GAP`] of the last) no wider than [`WALKER_WIDTH`], whose centroid has
    /// moved at a walking pace since the scan two periods back (the nearest centroid there,
    /// within [`WALKER_MATCH`]) and most of whose points lie farther than [`MOVED_APART`] from
    /// every point of that scan: a surface the robot has just come to see (a box's side as it
    /// drives by) shifts the centroid but its other points stay where they were seen.
    fn find_walkers(&mut self) {
        let (Some((t0, first)), Some((t2, last)), 3) =
            (self.scans.front(), self.scans.back(), self.scans.len())
        else {
            return;
        };
        let dt = t2 - t0;
        if dt <= 0.0 {
            return;
        }
        let old: Vec<(std::ops::Range<usize>, (f64, f64))> = clusters(first)
            .map(|r| {
                let c = centroid(&first[r.clone()]);
                (r, c)
            })
            .collect();
        for r in clusters(last) {
            let pts = &last[r.clone()];
            let (a, b) = (pts[0], pts[pts.len() - 1]);
            if (a.0 - b.0).hypot(a.1 - b.1) > WALKER_WIDTH {
                continue;
            }
            let c = centroid(pts);
            let Some((_, c0)) = old
                .iter()
                .map(|(_, q)| ((q.0 - c.0).hypot(q.1 - c.1), *q))
                .filter(|(d, _)| *d <= WALKER_MATCH)
                .min_by(|x, y| x.0.total_cmp(&y.0))
            else {
                continue;
            };
            let v = ((c.0 - c0.0) / dt, (c.1 - c0.1) / dt);
            let pace = v.0.hypot(v.1);
            if !(WALKER_MIN_PACE..=MAX_WALKING_PACE).contains(&pace) {
                continue;
            }
            let moved = pts.iter().filter(|&&p| apart_from(first, p)).count();
            if 2 * moved > pts.len() {
                self.walkers.push((r, v));
            }
        }
    }

    /// The latest scan's walkers' points carried `lead` seconds on at their pace, and half
    /// that, in the robot frame at `odom`, appended to `out` (nothing when `lead` is 0).
    pub(super) fn walkers_into(&self, odom: Pose2, lead: f64, out: &mut Vec<(f64, f64)>) {
        let Some((_, last)) = self.scans.back() else {
            return;
        };
        if lead <= 0.0 {
            return;
        }
        for (r, v) in &self.walkers {
            for k in [0.5 * lead, lead] {
                out.extend(
                    last[r.clone()]
                        .iter()
                        .map(|p| odom.inverse_transform_point(p.0 + v.0 * k, p.1 + v.1 * k)),
                );
            }
        }
    }

    /// The nearest point ahead (robot frame at `odom`) nearer than `within` m, and how fast
    /// it came nearer (m/s, over the last two scan periods), when the nearest thing in the
    /// sector ahead has come nearer at more than `speed` m/s over those periods and nearer in
    /// the last one.
    ///
    /// Points within `apart` m of `person` (robot frame: the tracked person, who has a rule
    /// of their own) are left out.
    pub(super) fn approaching(
        &self,
        odom: Pose2,
        within: f64,
        speed: f64,
        person: Option<((f64, f64), f64)>,
    ) -> Option<((f64, f64), f64)> {
        if self.scans.len() < 3 {
            return None;
        }
        let not_person = |q: &(f64, f64)| {
            person.is_none_or(|((x, y), apart)| hypot_exceeds(q.0 - x, q.1 - y, apart))
        };
        // In the sector: ahead, and within the half angle. Ahead (x > 0) an arctangent lies
        // within (-pi/2, pi/2) and rounds to no more than FRAC_PI_2, and the half angle is
        // that wide (checked where it is defined): only a NaN is outside.
        let in_sector = |q: &(f64, f64)| q.0 > 0.0 && !q.1.is_nan();
        let nearest = |pts: &[(f64, f64)]| {
            let seen = || {
                pts.iter()
                    .map(|p| odom.inverse_transform_point(p.0, p.1))
                    .filter(in_sector)
                    .filter(not_person)
            };
            // The least square first; then the distances (square roots) of only those whose
            // squares are within a part in a billion of it, in scan order, the first of
            // equals kept: the same nearest as taking every distance (the squares' rounding
            // is some parts in 10^16).
            let least = seen()
                .map(|q| q.0 * q.0 + q.1 * q.1)
                .fold(f64::INFINITY, f64::min);
            let near = least * (1.0 + 1e-9) + 1e-300;
            seen()
                .filter(|q| {
                    (q.0 * q.0 + q.1 * q.1).partial_cmp(&near) != Some(std::cmp::Ordering::Greater)
                })
                .map(|q| (q.0.hypot(q.1), q))
                .fold(None, |best: Option<(f64, (f64, f64))>, c| {
                    if best.is_none_or(|b| c.0 < b.0) {
                        Some(c)
                    } else {
                        best
                    }
                })
        };
        let (t0, first) = &self.scans[0];
        let (_, middle) = &self.scans[1];
        let (t2, last) = &self.scans[2];
        let (d2, q) = nearest(last)?;
        if d2 >= within || t2 <= t0 {
            return None;
        }
        // Something that was not there two scans ago entered the watch (or came round a
        // corner), it did not walk in: it has no pace to read.
        let (d0, _) = nearest(first)?;
        let (d1, _) = nearest(middle)?;
        let closing = (d0 - d2) / (t2 - t0);
        (closing > speed && closing <= MAX_WALKING_PACE && d1 > d2).then_some((q, closing))
    }

    /// Whether any of `points` (robot frame at `odom`) lies farther than [`MOVED_APART`] from
    /// every point of the oldest kept scan (two scan periods back), in the odometry frame:
    /// something there has moved (or come into the watch) since. A wall, re-sampled as the
    /// robot drives, stays within a few millimetres of where it was. `false` while fewer than
    /// three scans are kept: there is nothing to compare with.
    pub(super) fn moved(&self, odom: Pose2, mut points: impl Iterator<Item = (f64, f64)>) -> bool {
        let (Some((_, first)), 3) = (self.scans.front(), self.scans.len()) else {
            return false;
        };
        points.any(|(x, y)| apart_from(first, odom.transform_point(x, y)))
    }
}

/// Runs of consecutive points each within [`CLUSTER_GAP`] of the one before, as index ranges.
fn clusters(pts: &[(f64, f64)]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    let mut start = 0;
    (1..=pts.len()).filter_map(move |i| {
        let split = i == pts.len() || {
            let (a, b) = (pts[i - 1], pts[i]);
            (a.0 - b.0).hypot(a.1 - b.1) > CLUSTER_GAP
        };
        split.then(|| {
            let r = start..i;
            start = i;
            r
        })
    })
}

/// Whether `p` lies farther than [`MOVED_APART`] from every point of `scan` (both in the
/// odometry frame): it has moved, or come into view, since that scan.
fn apart_from(scan: &[(f64, f64)], p: (f64, f64)) -> bool {
    let apart2 = MOVED_APART * MOVED_APART;
    scan.iter()
        .all(|q| (q.0 - p.0) * (q.0 - p.0) + (q.1 - p.1) * (q.1 - p.1) > apart2)
}

/// The mean of `pts` (not empty).
fn centroid(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len().max(1) as f64;
    let (x, y) = pts.iter().fold((0.0, 0.0), |(x, y), p| (x + p.0, y + p.1));
    (x / n, y / n)
}

/// A scan point farther than this from every point of the scan two periods back has moved,
/// m ([`FrontWatch::moved`]): a walker at 0.5 m/s moves 0.1 m in those 0.2 s; the laser's
/// noise is 1 cm and its rays lie under 1 cm apart on what is within 1 m.
const MOVED_APART: f64 = 0.05;
impl Follower {
    /// How far from the laser the front watch keeps scan points, m: `back_off_distance` and
    /// [`WATCH_BEYOND`] more, so that a walker is seen while still a second or two away.
    pub(super) fn watch_reach(&self) -> f64 {
        self.def.safety.back_off_distance + WATCH_BEYOND
    }

    /// The return that blocks the robot's footprint swept straight ahead for `range` m past
    /// its front (the bare rectangle grown by the hard stop's margin): the paper's obstacle
    /// trigger, measured along the way the robot is going rather than all round a sector, so
    /// that walls alongside (a corridor, a doorway's posts) do not trigger it. The nearest such
    /// return's index into `returns`.
    pub(super) fn in_the_way(&self, returns: &[Return], range: f64) -> Option<usize> {
        let fp = self.fp.grown(STOP_SWATH_MARGIN);
        let mut best: Option<(usize, f64)> = None;
        for (i, r) in returns.iter().enumerate() {
            let ahead = r.x - fp.front;
            if r.y.abs() <= fp.half_width && r.x > fp.back && ahead <= range {
                let range = r.range();
                if best.is_none_or(|(_, d)| range < d) {
                    best = Some((i, range));
                }
            }
        }
        best.map(|b| b.0)
    }

    /// Whether `Avoid` is steered by a strategy (VFH+, potential field) rather than a dummy
    /// point.
    pub(super) fn steers(&self) -> bool {
        !matches!(self.def.avoidance, AvoidanceDef::DummyPoint)
    }

    /// Enters `Avoid`, steered by the strategy, for the obstacle return `seed`.
    pub(super) fn start_steer(&mut self, t: f64, seed: &Return) {
        let name = match self.def.avoidance {
            AvoidanceDef::Vfh(_) => "VFH+",
            _ => "the potential field",
        };
        let cause = Cause::Steer {
            range: seed.range(),
            bearing: seed.bearing(),
            by: name,
        };
        self.vfh = vfh::VfhMemory::default();
        self.pf = potential::PfMemory::default();
        self.steer_blind = !self.visible(t);
        self.enter(t, State::Avoid, cause);
    }

    /// `Avoid` steered by VFH+ or the potential field toward the target while in view, else
    /// toward its last-seen position; left when the straight way there is free and faced.
    pub(super) fn steer_avoid(
        &mut self,
        t: f64,
        odom: Pose2,
        all: &[Return],
    ) -> Option<WheelCommand> {
        let visible = self.visible(t);
        let Some(goal) = self.target_here(odom) else {
            self.leave_avoid(t, AvoidEnd::NoSteerGoal);
            return None;
        };
        let (d, bearing) = polar(goal);
        if visible && d <= self.def.follow_distance {
            self.leave_avoid(t, AvoidEnd::WithinFollowDistance);
            return None;
        }
        if !visible && d <= self.def.arrive_radius {
            self.leave_avoid(t, AvoidEnd::SteeredToLastSeen);
            return None;
        }
        if t - self.avoid_since > self.def.avoid_timeout {
            let end = AvoidEnd::SteerGaveUp {
                after: t - self.avoid_since,
            };
            self.leave_avoid(t, end);
            return None;
        }
        let person = Some(goal).filter(|_| visible);
        let obstacles = avoid::without_person(all, person, self.def.person_radius);
        let corridor = self.half_width + STOP_SWATH_MARGIN;
        let way = 2.0 * self.def.obstacle_range;
        // free: nothing on the straight way to the goal, and (so that Follow does not turn
        // straight back to Avoid) nothing in the swept path straight ahead either
        let free = avoid::path_blocked(&obstacles, goal, way, corridor).is_none()
            && self
                .in_the_way(&obstacles, self.def.obstacle_range)
                .is_none();
        if self.steer_blind && visible && free {
            // steering for the last-seen position and the target shows up with the way to it
            // free: follow it
            self.steer_blind = false;
            self.leave_avoid(t, AvoidEnd::SteerSeenAgain);
            return None;
        }
        if free && bearing.abs() < self.def.heading_tolerance_deg.to_radians() {
            self.leave_avoid(t, AvoidEnd::WayFree);
            return None;
        }
        let pts: Vec<(f64, f64)> = obstacles.iter().map(|r| (r.x, r.y)).collect();
        let heading = match &self.def.avoidance {
            AvoidanceDef::Vfh(def) => {
                let input = vfh::VfhInput {
                    target: bearing,
                    yaw: odom.yaw,
                    half_width: self.fp.half_width,
                    speed: self.last_cmd.0.v,
                    max_turn_rate: self.def.max_turn_rate,
                };
                vfh::choose(&pts, &input, def, &mut self.vfh)
            }
            AvoidanceDef::PotentialField(def) => {
                let s = potential::steer(
                    &pts,
                    self.scan_spacing,
                    goal,
                    free,
                    &self.fp,
                    def,
                    &mut self.pf,
                );
                Some(s.heading)
            }
            AvoidanceDef::DummyPoint => Some(bearing),
        };
        let Some(h) = heading else {
            // every direction blocked: turn toward the goal in place (the safety layer
            // withholds a turn that would touch)
            return Some(WheelCommand {
                v: 0.0,
                w: self.def.turn_gain * bearing,
            });
        };
        let gate = (1.0 - h.abs() / 45f64.to_radians()).max(0.0);
        Some(WheelCommand {
            v: self.def.fast_speed * gate,
            w: self.def.turn_gain * h,
        })
    }

    /// Updates the person's velocity estimate (odometry frame) from the target position just
    /// taken at frame time `stamp`: the change since the last sighting over the time between,
    /// smoothed over about two frames; reset after a gap of more than half a second.
    pub(super) fn person_moved(&mut self, stamp: f64) {
        let Some(p) = self.target else { return };
        self.person_vel = match self.person_vel {
            Some((q, v, at)) if stamp > at && stamp - at <= 0.5 => {
                let dt = stamp - at;
                let m = ((p.0 - q.0) / dt, (p.1 - q.1) / dt);
                Some((p, (0.5 * (v.0 + m.0), 0.5 * (v.1 + m.1)), stamp))
            }
            Some((_, _, at)) if stamp == at => self.person_vel,
            _ => Some((p, (0.0, 0.0), stamp)),
        };
    }

    /// How fast the person walks toward the robot (odometry frame), m/s; 0 without an
    /// estimate.
    fn person_closing(&self, odom: Pose2) -> f64 {
        let Some((p, v, _)) = self.person_vel else {
            return 0.0;
        };
        let (dx, dy) = (odom.x - p.0, odom.y - p.1);
        let d = dx.hypot(dy);
        if d < 1e-6 {
            return 0.0;
        }
        (v.0 * dx + v.1 * dy) / d
    }

    /// The safety layer over the command of this tick (see [`safety`]); also keeps the
    /// odometry track the way behind is judged by.
    pub(super) fn guarded(
        &mut self,
        cmd: WheelCommand,
        t: f64,
        odom: Pose2,
        all: &[Return],
    ) -> WheelCommand {
        let moved = self.track.back().is_none_or(|p| {
            (p.x - odom.x).hypot(p.y - odom.y) >= TRACK_SPACING
                || wrap_angle(p.yaw - odom.yaw).abs() >= TRACK_TURN
        });
        if moved {
            if self.track.len() == TRACK_LEN {
                self.track.pop_front();
            }
            self.track.push_back(odom);
        }
        let mut points: Vec<(f64, f64)> = all.iter().map(|r| (r.x, r.y)).collect();
        // and what the laser saw near the robot that is out of its view now, and what the
        // rear sonar ring hears behind it (the laser's blind sector)
        self.unseen.extend_into(odom, &mut points);
        points.extend(
            self.sonar
                .iter()
                .map(|p| odom.inverse_transform_point(p.0, p.1)),
        );
        // where the walkers in view are going, for the sweep ahead
        let mut walkers = Vec::new();
        self.front
            .walkers_into(odom, self.def.safety.walker_lead, &mut walkers);
        let person = self.target_here(odom).filter(|_| self.visible(t));
        let track: Vec<Pose2> = self.track.iter().copied().collect();
        // As far as the watch keeps points: how near a walker may come depends on their pace.
        // Only while the robot (nearly) stands or backs off straight: driving past a post or
        // turning by it, the rays reach parts of it the earlier scans did not, and it reads as
        // coming nearer.
        let last = self.last_cmd.0;
        let approaching = (last.v <= WALKER_WATCH_SPEED && last.w.abs() <= WALKER_WATCH_TURN)
            .then(|| {
                self.front.approaching(
                    odom,
                    self.watch_reach(),
                    self.def.safety.yield_speed,
                    person.map(|p| (p, PERSON_APART)),
                )
            })
            .flatten();
        let situation = Situation {
            points: &points,
            person,
            behind: safety::track_behind(&track, odom, 0.05),
            max_speed: self.max_speed,
            closing: if person.is_some() {
                self.person_closing(odom)
            } else {
                0.0
            },
            approaching,
            walkers: &walkers,
        };
        let (mut out, action) = safety::guard(&self.def.safety, &self.fp, cmd, &situation);
        if let Action::BackOff { .. } | Action::Reverse = action {
            // ramp into reverse as forward speed is ramped
            let (last, at) = self.last_cmd;
            let dt = at.map_or(0.0, |a| (t - a).clamp(0.0, 0.5));
            if self.def.max_accel.is_finite() {
                out.v = out.v.max(last.v - self.def.max_accel * dt);
            }
        }
        out
    }
}
