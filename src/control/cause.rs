//! Why a controller changed state: a structured cause, with the log's reason text made from it.
//!
//! Tests and metrics match on the [`Cause`]; `events.jsonl` carries both its text (`reason`)
//! and its kind (`cause`, [`Cause::kind`]), so a reader never has to parse the wording.

use std::fmt;

use super::avoid::Side;

/// Why a controller moved from one state to another.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    /// The target came into view while searching, at distance `d` (m) and bearing `theta`
    /// (rad, counter-clockwise positive).
    TargetSeen {
        /// Distance to the target, m.
        d: f64,
        /// Bearing of the target, rad.
        theta: f64,
    },
    /// The target came into view again while going to its last-seen position.
    TargetSeenAgain {
        /// Distance to the target, m.
        d: f64,
        /// Bearing of the target, rad.
        theta: f64,
    },
    /// Following without any estimate of where the target is.
    NoTargetEstimate,
    /// No frame showed the target for longer than `lost_after`: the robot goes to where it
    /// was last seen.
    TargetUnseen {
        /// Time since the target was last seen, s.
        unseen: f64,
        /// The follower's `lost_after`, s.
        lost_after: f64,
        /// The last-seen position, odometry frame, m.
        last: (f64, f64),
    },
    /// Reacquiring with no last-seen position to go to.
    NoLastSeen,
    /// The robot reached the last-seen position and did not see the target there.
    ReachedLastSeen {
        /// The last-seen position, odometry frame, m.
        last: (f64, f64),
    },
    /// Something person-sized stands at the last-seen position but the camera does not see it
    /// as the target.
    SomethingAtLastSeen {
        /// The last-seen position, odometry frame, m.
        last: (f64, f64),
    },
    /// An obstacle in the path: the robot goes round it through a dummy point.
    Obstacle {
        /// Range of the nearest return of the obstacle, m.
        range: f64,
        /// Bearing of that return, rad.
        bearing: f64,
        /// The side the robot passes it on.
        side: Side,
        /// The dummy point, odometry frame, m.
        dummy: (f64, f64),
    },
    /// An obstacle in the swept path: the robot steers round it by a strategy (VFH+ or the
    /// potential field).
    Steer {
        /// Range of the return that triggered it, m.
        range: f64,
        /// Bearing of that return, rad.
        bearing: f64,
        /// The strategy's name as logged (`VFH+`, `the potential field`).
        by: &'static str,
    },
    /// An avoidance manoeuvre ended (`end`), and what the robot does next (`next`).
    AvoidEnded {
        /// How the manoeuvre ended.
        end: AvoidEnd,
        /// Where the robot goes next.
        next: AfterAvoid,
    },
}

/// How an avoidance manoeuvre ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AvoidEnd {
    /// In `Avoid` without a dummy point.
    NoDummyPoint,
    /// The dummy point was reached.
    Reached {
        /// The dummy point, odometry frame, m.
        at: (f64, f64),
    },
    /// Going round by a dummy point, the target came within the follow distance (in view):
    /// nothing is left to drive for.
    NearTarget,
    /// The dummy point was given up on after `after` seconds (`avoid_timeout`).
    GaveUp {
        /// The dummy point, odometry frame, m.
        at: (f64, f64),
        /// Time spent in `Avoid`, s.
        after: f64,
    },
    /// Steering: no goal to steer for.
    NoSteerGoal,
    /// Steering: the target came within the follow distance.
    WithinFollowDistance,
    /// Steering: the last-seen position was reached.
    SteeredToLastSeen,
    /// Steering was given up after `after` seconds (`avoid_timeout`).
    SteerGaveUp {
        /// Time spent in `Avoid`, s.
        after: f64,
    },
    /// Steering for the last-seen position, the target was seen again with the way free.
    SteerSeenAgain,
    /// Steering: the straight way to the goal is free and faced.
    WayFree,
}

/// Where the robot goes when an avoidance manoeuvre ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AfterAvoid {
    /// The target is in view: follow it.
    TargetInView,
    /// The target is not in view: go to its last-seen position (odometry frame, m).
    GoingToLastSeen {
        /// The last-seen position, odometry frame, m.
        last: (f64, f64),
    },
    /// The target was never seen: search.
    NoTargetYet,
}

impl Cause {
    /// The cause's kind as `events.jsonl` spells it (`"cause"`), stable across wording changes.
    pub fn kind(&self) -> &'static str {
        match self {
            Cause::TargetSeen { .. } => "target_seen",
            Cause::TargetSeenAgain { .. } => "target_seen_again",
            Cause::NoTargetEstimate => "no_target_estimate",
            Cause::TargetUnseen { .. } => "target_unseen",
            Cause::NoLastSeen => "no_last_seen",
            Cause::ReachedLastSeen { .. } => "reached_last_seen",
            Cause::SomethingAtLastSeen { .. } => "something_at_last_seen",
            Cause::Obstacle { .. } => "obstacle",
            Cause::Steer { .. } => "obstacle_steer",
            Cause::AvoidEnded { end, .. } => match end {
                AvoidEnd::NoDummyPoint => "avoid_no_dummy_point",
                AvoidEnd::Reached { .. } => "avoid_reached_dummy_point",
                AvoidEnd::NearTarget => "avoid_within_follow_distance",
                AvoidEnd::GaveUp { .. } => "avoid_gave_up",
                AvoidEnd::NoSteerGoal => "steer_no_goal",
                AvoidEnd::WithinFollowDistance => "steer_within_follow_distance",
                AvoidEnd::SteeredToLastSeen => "steer_reached_last_seen",
                AvoidEnd::SteerGaveUp { .. } => "steer_gave_up",
                AvoidEnd::SteerSeenAgain => "steer_target_seen_again",
                AvoidEnd::WayFree => "steer_way_free",
            },
        }
    }
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Cause::TargetSeen { d, theta } => write!(
                f,
                "target seen at D = {d:.2} m, theta = {:.1} deg",
                theta.to_degrees()
            ),
            Cause::TargetSeenAgain { d, theta } => write!(
                f,
                "target seen again at D = {d:.2} m, theta = {:.1} deg",
                theta.to_degrees()
            ),
            Cause::NoTargetEstimate => f.write_str("no target estimate"),
            Cause::TargetUnseen {
                unseen,
                lost_after,
                last: (xl, yl),
            } => write!(
                f,
                "target unseen for {unseen:.2} s (lost_after {lost_after:.2} s); going to its \
                 last-seen position ({xl:.2}, {yl:.2})"
            ),
            Cause::NoLastSeen => f.write_str("no last-seen position"),
            Cause::ReachedLastSeen { last: (xl, yl) } => write!(
                f,
                "reached the last-seen position ({xl:.2}, {yl:.2}) without seeing the target"
            ),
            Cause::SomethingAtLastSeen { last: (xl, yl) } => write!(
                f,
                "something stands at the last-seen position ({xl:.2}, {yl:.2}) but is not \
                 seen as the target"
            ),
            Cause::Obstacle {
                range,
                bearing,
                side,
                dummy: (x, y),
            } => write!(
                f,
                "obstacle {range:.2} m away at {:.1} deg in the path; passing it on the {} via \
                 a dummy point at ({x:.2}, {y:.2})",
                bearing.to_degrees(),
                side.name()
            ),
            Cause::Steer { range, bearing, by } => write!(
                f,
                "obstacle {range:.2} m away at {:.1} deg in the swept path; steering round it \
                 by {by}",
                bearing.to_degrees()
            ),
            Cause::AvoidEnded { end, next } => {
                match end {
                    AvoidEnd::NoDummyPoint => f.write_str("no dummy point")?,
                    AvoidEnd::Reached { at: (x, y) } => {
                        write!(f, "reached the dummy point ({x:.2}, {y:.2})")?
                    }
                    AvoidEnd::GaveUp { at: (x, y), after } => write!(
                        f,
                        "gave up on the dummy point ({x:.2}, {y:.2}) after {after:.1} s"
                    )?,
                    AvoidEnd::NoSteerGoal => f.write_str("no goal to steer for")?,
                    AvoidEnd::WithinFollowDistance | AvoidEnd::NearTarget => {
                        f.write_str("the target is within the follow distance")?
                    }
                    AvoidEnd::SteeredToLastSeen => f.write_str("reached the last-seen position")?,
                    AvoidEnd::SteerGaveUp { after } => {
                        write!(f, "gave up steering after {after:.1} s")?
                    }
                    AvoidEnd::SteerSeenAgain => f.write_str("the target is seen again")?,
                    AvoidEnd::WayFree => f.write_str("the way to the goal is free")?,
                }
                match next {
                    AfterAvoid::TargetInView => f.write_str("; target in view"),
                    AfterAvoid::GoingToLastSeen { last: (xl, yl) } => write!(
                        f,
                        "; target not in view, going to its last-seen position ({xl:.2}, {yl:.2})"
                    ),
                    AfterAvoid::NoTargetYet => f.write_str("; no target seen yet"),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_the_logged_reason() {
        let c = Cause::TargetSeen {
            d: 2.345,
            theta: 0.1,
        };
        assert_eq!(c.to_string(), "target seen at D = 2.35 m, theta = 5.7 deg");
        let c = Cause::AvoidEnded {
            end: AvoidEnd::GaveUp {
                at: (1.0, -2.0),
                after: 6.04,
            },
            next: AfterAvoid::GoingToLastSeen { last: (3.0, 4.0) },
        };
        assert_eq!(
            c.to_string(),
            "gave up on the dummy point (1.00, -2.00) after 6.0 s; target not in view, going \
             to its last-seen position (3.00, 4.00)"
        );
        assert_eq!(c.kind(), "avoid_gave_up");
    }
}
