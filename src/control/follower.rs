//! The paper's follower state machine (section III, Figs. 3 and 5).
//!
//! - `Search`: no target yet: turn in place until the camera sees it.
//! - `Follow`: turn toward theta = atan2(y_t, x_t) (eq. 1); drive while |theta| is under the
//!   heading tolerance and D = hypot(x_t, y_t) (eq. 2) is over the follow distance, faster the
//!   farther; at or under it, stand and keep facing the person.
//! - `Avoid`: an obstacle in the way: go to a dummy point past its edge nearer the target
//!   (Fig. 4, [`super::avoid`]), then look for the target again.
//! - `Reacquire`: the target is lost: go to where it was last seen, (x_l, y_l), with the same
//!   path logic, `Avoid` included; follow again the moment it is seen; search on arrival.
//!
//! Signs: the paper's "theta > 0: turn right" uses a mirrored frame. Here everything is REP 103
//! (x forward, y left, counter-clockwise positive), so a target on the left has theta > 0 and
//! gets w > 0 (a left turn): same behaviour, mirrored sign convention.
//!
//! Camera frames arrive slower than control ticks. The last detection is kept as a point in
//! the odometry frame and re-expressed through odometry at every tick, so "no new frame" is
//! never "lost"; only `lost_after` seconds without a frame that shows the target is.

use super::avoid::{self, Return, Side};
use super::cause::{AfterAvoid, AvoidEnd, Cause};
use super::{ControlEvent, Controller, Observation, State, Status, WheelCommand};
use super::{potential, safety, vfh};
use crate::geom::{Pose2, wrap_angle};
use crate::scene::{FollowerDef, RobotDef};

/// Margin added to half the robot's width for the hard-stop swath, m.
const STOP_SWATH_MARGIN: f64 = 0.05;
/// Most state changes (and re-plans) inside one control tick; the tick stands still past it.
const MAX_STEPS_PER_TICK: usize = 4;

/// The follower.
#[derive(Debug, Clone)]
pub struct Follower {
    def: FollowerDef,
    /// Half the robot's width, m.
    half_width: f64,
    /// Half the robot's length, m: how far past an edge a dummy point goes.
    half_length: f64,
    /// min(def.max_speed, the robot's top speed), m/s.
    max_speed: f64,
    state: State,
    events: Vec<ControlEvent>,
    /// Time of the latest camera frame taken into account, s.
    last_frame: Option<f64>,
    /// Time of the latest frame that showed the target, s.
    seen_at: Option<f64>,
    /// The target's last seen position in the odometry frame, (x_l, y_l).
    target: Option<(f64, f64)>,
    /// Which way to search: +1 counter-clockwise, -1 clockwise (the side last seen on).
    search_dir: f64,
    /// Stamp of the latest scan and the odometry pose when it was first seen.
    scan_ref: Option<(f64, Pose2)>,
    /// That scan's usable rays in the laser frame, worked out when it is first seen.
    scan_points: Vec<avoid::LaserPoint>,
    /// The scan layout's ray directions, for `scan_points`.
    ray_trig: avoid::RayTrig,
    /// The dummy point being driven to (odometry frame) and the side it passes on.
    dummy: Option<((f64, f64), Side)>,
    /// The side of the last plan given up on and when: the next plans within
    /// `avoid_timeout` take the other side, so that a give-up never replays the same plan.
    gave_up: Option<(Side, f64)>,
    /// When `Avoid` was entered, s.
    avoid_since: f64,
    /// When the dummy point being driven to was planned, s: nothing new in the way replaces
    /// it for `replan_hold` seconds.
    planned_at: f64,
    /// Time of the latest tick, s.
    now: f64,
    /// The command of the latest tick and its time, s: the ramp starts from it.
    last_cmd: (WheelCommand, Option<f64>),
    // issue 17 (follower_steer.rs): footprint, strategy memories, scan spacing, the track
    fp: safety::Footprint,
    vfh: vfh::VfhMemory,
    pf: potential::PfMemory,
    scan_spacing: f64,
    track: std::collections::VecDeque<Pose2>,
    person_vel: Option<steer::PersonTrack>,
    steer_blind: bool,
    // issue 16: the last scans' points near the robot, to tell what walks at it
    front: steer::FrontWatch,
    // issue 16: what the laser saw beside the robot and no longer sees (turning in place)
    unseen: steer::Unseen,
    // issue 16: the rear sonar ring's echoes at the latest scan, in the odometry frame
    sonar: Vec<(f64, f64)>,
}

impl Follower {
    /// A follower with the scene's parameters for a robot of the scene's size.
    pub fn new(def: &FollowerDef, robot: &RobotDef) -> Self {
        let pos = |v: f64, fallback: f64| {
            if v.is_finite() && v > 0.0 {
                v
            } else {
                fallback
            }
        };
        let top = pos(robot.max_wheel_speed * robot.wheel_radius, f64::INFINITY);
        Self {
            def: def.clone(),
            half_width: pos(robot.body_size[1], 0.381) / 2.0,
            half_length: pos(robot.body_size[0], 0.455) / 2.0,
            max_speed: pos(def.max_speed, 0.0).min(top),
            state: State::Search,
            events: Vec::new(),
            last_frame: None,
            seen_at: None,
            target: None,
            search_dir: 1.0,
            scan_ref: None,
            scan_points: Vec::new(),
            ray_trig: avoid::RayTrig::default(),
            dummy: None,
            gave_up: None,
            avoid_since: 0.0,
            planned_at: 0.0,
            now: 0.0,
            last_cmd: (WheelCommand::STOP, None),
            fp: safety::Footprint::of(robot),
            vfh: vfh::VfhMemory::default(),
            pf: potential::PfMemory::default(),
            scan_spacing: 0.0,
            track: std::collections::VecDeque::new(),
            person_vel: None,
            steer_blind: false,
            front: steer::FrontWatch::default(),
            unseen: steer::Unseen::default(),
            sonar: Vec::new(),
        }
    }

    /// The parameters.
    pub fn def(&self) -> &FollowerDef {
        &self.def
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The target's last seen position (x_l, y_l) in the odometry frame, m, once it was seen.
    pub fn last_seen(&self) -> Option<(f64, f64)> {
        self.target
    }

    /// The dummy point being driven to in `Avoid` (odometry frame), m.
    pub fn dummy_point(&self) -> Option<(f64, f64)> {
        self.dummy.map(|d| d.0)
    }

    /// Takes the events logged since the last call.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, ControlEvent> {
        self.events.drain(..)
    }

    /// One control tick: never NaN, 0 <= v <= max_speed, |w| <= max_turn_rate.
    pub fn update(&mut self, obs: &Observation) -> WheelCommand {
        let odom = obs.odom;
        if !(odom.x.is_finite() && odom.y.is_finite() && odom.yaw.is_finite()) {
            return WheelCommand::STOP;
        }
        let t = if obs.time.is_finite() {
            obs.time
        } else {
            self.now
        };
        self.now = t;
        let fresh = self.observe(obs, t, odom);
        let all = self.scan_returns(obs, odom);
        for _ in 0..MAX_STEPS_PER_TICK {
            let step = match self.state {
                State::Search => self.search(t, odom, fresh),
                State::Follow => self.follow(t, odom, &all),
                State::Avoid if self.steers() => self.steer_avoid(t, odom, &all),
                State::Avoid => self.avoid(t, odom, &all),
                State::Reacquire => self.reacquire(t, odom, fresh, &all),
            };
            if let Some(cmd) = step {
                let cmd = self.limit(cmd, t, &all);
                let cmd = self.guarded(cmd, t, odom, &all);
                self.last_cmd = (cmd, Some(t));
                return cmd;
            }
        }
        self.last_cmd = (WheelCommand::STOP, Some(t));
        WheelCommand::STOP
    }

    /// Takes in the camera: true when a new frame shows the target.
    fn observe(&mut self, obs: &Observation, t: f64, odom: Pose2) -> bool {
        // a detection without a frame time is taken as a frame taken now
        let stamp = match obs.frame_time.filter(|f| f.is_finite()) {
            Some(f) => f,
            None if obs.detection.is_some() => t,
            None => return false,
        };
        if self.last_frame == Some(stamp) {
            return false; // between frames: keep the estimate, do not refresh it
        }
        self.last_frame = Some(stamp);
        let Some(d) = obs.detection.filter(|d| d.x.is_finite() && d.y.is_finite()) else {
            return false;
        };
        self.target = Some(odom.transform_point(d.x, d.y));
        self.person_moved(stamp); // issue 17: the person's velocity, for the safety layer
        self.seen_at = Some(stamp);
        let bearing = d.y.atan2(d.x);
        if bearing.abs() > 1f64.to_radians() {
            self.search_dir = bearing.signum();
        }
        true
    }

    /// The latest scan's returns in the robot's current frame: a scan taken before the robot
    /// moved is carried through odometry from the pose at which it was first seen.
    fn scan_returns(&mut self, obs: &Observation, odom: Pose2) -> Vec<Return> {
        let Some(scan) = obs.scan else {
            return Vec::new();
        };
        self.scan_spacing = f64::from(scan.angle_increment).abs();
        let (at, new_scan) = match self.scan_ref {
            Some((stamp, pose)) if stamp == scan.stamp => (pose, false),
            _ => {
                self.scan_ref = Some((scan.stamp, odom));
                (odom, true)
            }
        };
        // then-robot frame expressed in the now-robot frame, composed with the mount
        let (x, y) = odom.inverse_transform_point(at.x, at.y);
        let moved = Pose2::new(x, y, wrap_angle(at.yaw - odom.yaw));
        if new_scan {
            avoid::laser_points(scan, &mut self.ray_trig, &mut self.scan_points);
        }
        let returns = avoid::place(&self.scan_points, moved.compose(&scan.frame));
        if new_scan {
            let walkers = self.def.safety.walker_lead > 0.0;
            self.front
                .push(scan.stamp, odom, &returns, self.watch_reach(), walkers);
            let view = (
                f64::from(scan.angle_min),
                f64::from(scan.angle_max),
                f64::from(scan.range_max),
            );
            self.unseen
                .push(scan.stamp, odom, scan.frame, view, &returns);
            self.sonar.clear();
            self.sonar
                .extend(obs.sonar.iter().map(|p| odom.transform_point(p.0, p.1)));
        }
        returns
    }

    fn enter(&mut self, t: f64, to: State, cause: Cause) {
        self.events.push(ControlEvent::State {
            t,
            from: self.state,
            to,
            cause,
        });
        if to == State::Avoid && self.state != State::Avoid {
            self.avoid_since = t;
        }
        if to != State::Avoid {
            self.dummy = None;
        }
        self.state = to;
    }

    /// The target estimate in the robot frame.
    fn target_here(&self, odom: Pose2) -> Option<(f64, f64)> {
        self.target.map(|(x, y)| odom.inverse_transform_point(x, y))
    }

    fn visible(&self, t: f64) -> bool {
        self.seen_at.is_some_and(|s| t - s <= self.def.lost_after)
    }

    fn search(&mut self, t: f64, odom: Pose2, fresh: bool) -> Option<WheelCommand> {
        if fresh {
            let (d, theta) = self.target_here(odom).map_or((f64::NAN, f64::NAN), polar);
            self.enter(t, State::Follow, Cause::TargetSeen { d, theta });
            return None;
        }
        Some(WheelCommand {
            v: 0.0,
            w: self.search_dir * self.def.search_turn_rate,
        })
    }

    fn follow(&mut self, t: f64, odom: Pose2, all: &[Return]) -> Option<WheelCommand> {
        let Some(p) = self.target_here(odom) else {
            self.enter(t, State::Search, Cause::NoTargetEstimate);
            return None;
        };
        if !self.visible(t) {
            let unseen = self.seen_at.map_or(f64::INFINITY, |s| t - s);
            let cause = Cause::TargetUnseen {
                unseen,
                lost_after: self.def.lost_after,
                last: self.target.unwrap_or_default(),
            };
            self.enter(t, State::Reacquire, cause);
            return None;
        }
        let (d, theta) = polar(p);
        let tol = self.def.heading_tolerance_deg.to_radians();
        let v = if theta.abs() < tol && d > self.def.follow_distance {
            self.def.speed_gain * (d - self.def.follow_distance)
        } else {
            0.0 // the stop band: stand, keep facing the person
        };
        let cmd = WheelCommand {
            v,
            w: self.def.turn_gain * theta,
        };
        if cmd.v > 0.0 {
            let obstacles = avoid::without_person(all, Some(p), self.def.person_radius);
            // issue 17: the trigger is the swept path ahead, not the sector
            if let Some(i) = self.in_the_way(&obstacles, self.def.obstacle_range) {
                if self.steers() {
                    self.start_steer(t, &obstacles[i]);
                } else {
                    self.start_avoid(t, odom, &obstacles, i, Some(p));
                }
                return None;
            }
        }
        Some(cmd)
    }

    fn reacquire(
        &mut self,
        t: f64,
        odom: Pose2,
        fresh: bool,
        all: &[Return],
    ) -> Option<WheelCommand> {
        let Some(goal) = self.target_here(odom) else {
            self.enter(t, State::Search, Cause::NoLastSeen);
            return None;
        };
        if fresh {
            let (d, theta) = polar(goal);
            self.enter(t, State::Follow, Cause::TargetSeenAgain { d, theta });
            return None;
        }
        let last = self.target.unwrap_or_default();
        if polar(goal).0 <= self.def.arrive_radius {
            self.enter(t, State::Search, Cause::ReachedLastSeen { last });
            return None;
        }
        let cmd = self.goto(goal);
        if cmd.v > 0.0 {
            // No person exclusion here: the estimate is stale, whatever is there is in the way.
            if let Some(i) = self.in_the_way(all, self.def.obstacle_range) {
                // Something person-sized at the last-seen position: it touches the position
                // and no part of it is farther than a body's width past it. A wall that only
                // passes near the position (the corner the person went round) is not it.
                let r = self.def.person_radius;
                let occupied =
                    avoid::Obstacle::around(all, i, self.def.cluster_gap).is_some_and(|ob| {
                        ob.points.iter().any(|q| q.distance_to(goal) <= r)
                            && ob.points.iter().all(|q| q.distance_to(goal) <= 2.0 * r)
                    });
                if occupied {
                    self.enter(t, State::Search, Cause::SomethingAtLastSeen { last });
                } else if self.steers() {
                    self.start_steer(t, &all[i]);
                } else {
                    self.start_avoid(t, odom, all, i, Some(goal));
                }
                return None;
            }
        }
        Some(cmd)
    }

    fn avoid(&mut self, t: f64, odom: Pose2, all: &[Return]) -> Option<WheelCommand> {
        let Some(((dx, dy), side)) = self.dummy else {
            self.leave_avoid(t, AvoidEnd::NoDummyPoint);
            return None;
        };
        let here = odom.inverse_transform_point(dx, dy);
        if polar(here).0 <= self.def.arrive_radius {
            self.leave_avoid(t, AvoidEnd::Reached { at: (dx, dy) });
            return None;
        }
        // A dummy point placed near the target would take the robot into their personal
        // space: once the target (in view) is within the follow distance, follow again
        // (which stands), as the steering strategies do.
        if self.visible(t)
            && self
                .target_here(odom)
                .is_some_and(|p| polar(p).0 <= self.def.follow_distance)
        {
            self.leave_avoid(t, AvoidEnd::NearTarget);
            return None;
        }
        if t - self.avoid_since > self.def.avoid_timeout {
            let end = AvoidEnd::GaveUp {
                at: (dx, dy),
                after: t - self.avoid_since,
            };
            self.gave_up = Some((side, t));
            self.leave_avoid(t, end);
            return None;
        }
        let cmd = self.goto(here);
        if cmd.v > 0.0 {
            // Re-plan when something new lies on the way (unless a walker crossing it holds
            // the plan: then wait for them); the obstacle being passed clears the path by half
            // the width plus the margin, the corridor is narrower.
            let person = self.target_here(odom).filter(|_| self.visible(t));
            let obstacles = avoid::without_person(all, person, self.def.person_radius);
            let corridor = self.half_width + 0.5 * self.def.dummy_margin;
            let range = self.def.obstacle_range;
            if let Some(i) = avoid::path_blocked(&obstacles, here, range, corridor) {
                if self.holds_plan(t, odom, &obstacles, here, corridor) {
                    // stand, facing the point, until the walker is past
                    return Some(WheelCommand { v: 0.0, ..cmd });
                }
                let goal = self.target_here(odom);
                self.start_avoid(t, odom, &obstacles, i, goal);
                return None;
            }
        }
        Some(cmd)
    }

    /// Whether the plan to go to `here` (robot frame at `odom`) is kept although something
    /// lies on the way there: planned less than `replan_hold` ago, and something on the way
    /// has moved over the last two scan periods (a walker crossing it, usually past before
    /// the time is up; the robot stands meanwhile). What stood there before, a wall, is
    /// planned round at once.
    fn holds_plan(
        &self,
        t: f64,
        odom: Pose2,
        obstacles: &[Return],
        here: (f64, f64),
        corridor: f64,
    ) -> bool {
        if t - self.planned_at >= self.def.replan_hold {
            return false;
        }
        let Some(on_path) = avoid::on_path(here, self.def.obstacle_range, corridor) else {
            return false;
        };
        let points = obstacles.iter().filter(|r| on_path(r)).map(|r| (r.x, r.y));
        self.front.moved(odom, points)
    }

    /// Plans a dummy point round the obstacle at `obstacles[seed]`, enters (or stays in)
    /// `Avoid` and logs the point.
    fn start_avoid(
        &mut self,
        t: f64,
        odom: Pose2,
        obstacles: &[Return],
        seed: usize,
        goal: Option<(f64, f64)>,
    ) {
        let Some(ob) = avoid::Obstacle::around(obstacles, seed, self.def.cluster_gap) else {
            return;
        };
        let mut side = avoid::choose_side(&ob, goal, obstacles);
        if self
            .gave_up
            .is_some_and(|(s, at)| s == side && t - at <= self.def.avoid_timeout)
        {
            side = side.other();
        }
        let clearance = self.half_width + self.def.dummy_margin;
        let (px, py) = avoid::dummy_point(&ob, side, clearance, self.half_length);
        let (x, y) = odom.transform_point(px, py);
        if self.state != State::Avoid {
            let cause = Cause::Obstacle {
                range: ob.seed.range(),
                bearing: ob.seed.bearing(),
                side,
                dummy: (x, y),
            };
            self.enter(t, State::Avoid, cause);
        }
        self.dummy = Some(((x, y), side));
        self.planned_at = t;
        self.events.push(ControlEvent::DummyPoint { t, x, y });
    }

    /// Leaves `Avoid`: follow if the target is in view, else go to where it was last seen,
    /// else search.
    fn leave_avoid(&mut self, t: f64, end: AvoidEnd) {
        let (to, next) = if self.visible(t) {
            (State::Follow, AfterAvoid::TargetInView)
        } else if let Some(last) = self.target {
            (State::Reacquire, AfterAvoid::GoingToLastSeen { last })
        } else {
            (State::Search, AfterAvoid::NoTargetYet)
        };
        self.enter(t, to, Cause::AvoidEnded { end, next });
    }

    /// The path logic shared by `Avoid` and `Reacquire`: turn to face the point, then drive
    /// at the fast speed.
    fn goto(&self, p: (f64, f64)) -> WheelCommand {
        let (_, theta) = polar(p);
        let tol = self.def.heading_tolerance_deg.to_radians();
        WheelCommand {
            v: if theta.abs() < tol {
                self.def.fast_speed
            } else {
                0.0
            },
            w: self.def.turn_gain * theta,
        }
    }

    /// Clamps a command to the limits, replaces NaN with standing still, ramps it from the
    /// last tick's at `max_accel` and `max_turn_accel`, and applies the hard stop (unramped).
    fn limit(&self, cmd: WheelCommand, t: f64, all: &[Return]) -> WheelCommand {
        let wmax = if self.def.max_turn_rate.is_finite() {
            self.def.max_turn_rate.max(0.0)
        } else {
            0.0
        };
        let v = if cmd.v.is_finite() {
            cmd.v.max(0.0).min(self.max_speed)
        } else {
            0.0
        };
        let w = if cmd.w.is_finite() {
            cmd.w.max(-wmax).min(wmax)
        } else {
            0.0
        };
        // the ramp: a step in speed makes the wheels slip and the odometry drift
        let (last, at) = self.last_cmd;
        let dt = at.map_or(0.0, |a| t - a);
        let dt = if dt.is_finite() {
            dt.clamp(0.0, 0.5)
        } else {
            0.0
        };
        let ramp = |to: f64, from: f64, rate: f64| {
            if rate.is_finite() && rate >= 0.0 {
                let step = rate * dt;
                to.clamp(from - step, from + step)
            } else {
                to
            }
        };
        let mut v = ramp(v, last.v, self.def.max_accel).max(0.0);
        let w = ramp(w, last.w, self.def.max_turn_accel);
        if v > 0.0
            && avoid::hard_stop(
                all,
                self.def.stop_distance,
                self.half_width + STOP_SWATH_MARGIN,
            )
        {
            v = 0.0; // never drive into a return this near: turn only
        }
        WheelCommand { v, w }
    }
}

/// (D, theta) of a robot-frame point: eqs. 2 and 1 (atan2, so a target behind is handled).
fn polar(p: (f64, f64)) -> (f64, f64) {
    (p.0.hypot(p.1), p.1.atan2(p.0))
}

#[path = "follower_steer.rs"]
mod steer;

#[cfg(test)]
#[path = "follower_tests.rs"]
mod tests;

impl Controller for Follower {
    fn update(&mut self, obs: &Observation) -> WheelCommand {
        Follower::update(self, obs)
    }

    fn take_events(&mut self, out: &mut Vec<ControlEvent>) {
        out.extend(self.drain_events());
    }

    fn state_name(&self) -> &'static str {
        self.state.name()
    }

    fn status(&self) -> Status {
        Status {
            state: Some(self.state),
            target: self.target.filter(|_| self.visible(self.now)),
            last_seen: self.target,
            dummy_point: self.dummy_point(),
        }
    }
}
