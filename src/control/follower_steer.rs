//! The follower's side of issue 17: the swept-path trigger, `Avoid` steered by VFH+ or the
//! potential field, and the safety layer applied to every command.
//!
//! A child module of `follower`, so that the state machine there changes only by a few calls.

use super::{Follower, STOP_SWATH_MARGIN, State, polar};
use crate::control::avoid::{self, Return};
use crate::control::cause::{AvoidEnd, Cause};
use crate::control::safety::{self, Action, Situation};
use crate::control::{WheelCommand, potential, vfh};
use crate::geom::Pose2;
use crate::scene::AvoidanceDef;

/// The person's last position (odometry frame), velocity (m/s) and frame time (s).
pub(super) type PersonTrack = ((f64, f64), (f64, f64), f64);

/// Odometry poses kept for the known-clear way behind: 5 s at 30 Hz.
const TRACK_LEN: usize = 150;
impl Follower {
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
            if r.y.abs() <= fp.half_width
                && r.x > fp.back
                && ahead <= range
                && best.is_none_or(|(_, d)| r.range < d)
            {
                best = Some((i, r.range));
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
            range: seed.range,
            bearing: seed.bearing,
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
        if self.track.len() == TRACK_LEN {
            self.track.pop_front();
        }
        self.track.push_back(odom);
        let points: Vec<(f64, f64)> = all.iter().map(|r| (r.x, r.y)).collect();
        let person = self.target_here(odom).filter(|_| self.visible(t));
        let track: Vec<Pose2> = self.track.iter().copied().collect();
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
