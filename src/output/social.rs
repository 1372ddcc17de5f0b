//! The field's human-following and social-navigation metrics (issue 16), accumulated from plain
//! ground-truth data fed once per control tick ([`SocialTick`]) and reported as
//! [`SocialMetrics`] under `"social"` in `metrics.json`.
//!
//! Pure: no world, no sensors. The simulation loop builds a [`SocialTick`] at every control
//! tick; [`SocialAccumulator::push`] takes it and [`SocialAccumulator::finish`] closes the
//! statistics (absent when no tick had a person).
//!
//! ## Conventions every metric follows
//! - *Time* is the sum of the control period `dt` over the ticks where a condition holds: each
//!   tick stands for one control period. A *stretch* is a run of consecutive such ticks.
//! - *Centre distance* is between the robot's base (the ground-truth pose, between the wheels)
//!   and a person's axis. *Surface distance* is the centre distance less the robot's radius
//!   ([`robot_radius`]: the circle round the base that holds the chassis and the wheels) and
//!   the person's radius; it is negative when those circles overlap.
//! - Bands are half-open, closed below: intimate `[.., 0.45)`, personal `[0.45, 1.2)`, social
//!   `[1.2, 3.6)`, public `[3.6, ..)` m of surface distance; Habitat's following band is
//!   `[1, 2]` m of centre distance, both ends in.
//! - "More than X s" compares with a margin of [`TIME_EPS`], so that 300 ticks of 1/30 s add
//!   up to exactly 10 s and not to 10 s and a rounding error.
//! - Fields that need a target are `None` (absent from `metrics.json`) when no tick had one.

use serde::Serialize;

use crate::geom::{Pose2, wrap_angle};
use crate::scene::RobotDef;
use crate::scene::p3dx::{CHASSIS_OFFSET_X, WHEEL_WIDTH};

/// The ground-truth id the simulation gives the scene's `human` (the target) until people
/// carry ids of their own.
pub const TARGET_ID: u32 = 1;
/// Upper end of the intimate band (a bystander's private zone), m of surface distance
/// (HuNavSim; FollowBench 2.0).
pub const INTIMATE_M: f64 = 0.45;
/// Upper end of the personal band, m of surface distance (HuNavSim; FollowBench 2.0).
pub const PERSONAL_M: f64 = 1.2;
/// Upper end of the social band, m of surface distance (HuNavSim).
pub const SOCIAL_M: f64 = 3.6;
/// Centre distance past which the target counts as lost, m (FollowBench 2.0).
pub const LOSS_M: f64 = 3.0;
/// A loss stretch longer than this is a long-term loss, s (FollowBench 2.0).
pub const LONG_LOSS_S: f64 = 10.0;
/// Largest final centre distance of a successful task, m (FollowBench 2.0).
pub const FINAL_M: f64 = 3.0;
/// Longest time unseen after the first detection for a successful search, s (FollowBench).
pub const SEARCH_UNSEEN_S: f64 = 5.0;
/// Habitat 3.0's following band, m of centre distance (both ends in).
pub const FOLLOW_BAND_M: (f64, f64) = (1.0, 2.0);
/// Margin of the "more than X s" comparisons, s.
pub const TIME_EPS: f64 = 1e-9;

/// A person at one control tick, ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonSample {
    /// Ground-truth person id.
    pub id: u32,
    /// Position of the person's axis on the floor, m (world frame).
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// Body radius, m.
    pub radius: f64,
}

/// What the social metrics read at one control tick: ground truth, plain data.
#[derive(Debug, Clone, Copy)]
pub struct SocialTick<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// The control period, s: the time this tick stands for.
    pub dt: f64,
    /// The robot's ground-truth pose (base between the wheels; yaw rad).
    pub robot: Pose2,
    /// Radius of the circle round the robot's base used for surface distances, m.
    pub robot_radius: f64,
    /// The target person, when the scene has one.
    pub target: Option<PersonSample>,
    /// Every other person.
    pub bystanders: &'a [PersonSample],
    /// Ground truth: the target's shirt was visible in the latest camera frame (`None`: no
    /// frame yet).
    pub target_visible: Option<bool>,
    /// The robot's detection in the latest camera frame lies on the target (`None`: no frame
    /// yet).
    pub target_detected: Option<bool>,
    /// Ground-truth id of the person the robot's detection lies on, if any.
    pub followed: Option<u32>,
    /// The robot touches anything at this tick.
    pub in_contact: bool,
}

/// The radius of the circle round the robot's base (the point between the wheels) that holds
/// its chassis box (centred `CHASSIS_OFFSET_X` behind the axle) and both wheels, m: the far
/// corner of the footprint rectangle `scene::footprint` checks start poses with. For the
/// P3-DX's defaults, hypot(0.2675, 0.1905) = 0.328 m.
pub fn robot_radius(r: &RobotDef) -> f64 {
    let [len, width, _] = r.body_size;
    let back = (CHASSIS_OFFSET_X - len / 2.0).min(-r.wheel_radius);
    let front = (CHASSIS_OFFSET_X + len / 2.0).max(r.wheel_radius);
    let half_y = (width / 2.0).max(r.track / 2.0 + WHEEL_WIDTH / 2.0);
    back.abs().max(front.abs()).hypot(half_y)
}

/// Centre distance from the robot's base to a person, m.
pub fn centre_distance(robot: &Pose2, p: &PersonSample) -> f64 {
    robot.distance_to(p.x, p.y)
}

/// Surface distance from the robot's circle to a person's, m (negative when they overlap).
pub fn surface_distance(robot: &Pose2, robot_radius: f64, p: &PersonSample) -> f64 {
    centre_distance(robot, p) - robot_radius - p.radius
}

/// HuNavSim's proxemic fractions: the share of the time with any person in the scene during
/// which the nearest person (target or bystander, by surface distance) was in each band. They
/// add up to 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Proxemics {
    /// Nearest person closer than 0.45 m (surface), fraction of time.
    pub intimate: f64,
    /// Nearest person at 0.45 m to under 1.2 m (surface), fraction of time.
    pub personal: f64,
    /// Nearest person at 1.2 m to under 3.6 m (surface), fraction of time.
    pub social: f64,
    /// Nearest person at 3.6 m or more (surface), fraction of time.
    pub public: f64,
}

/// The field's metrics of a run with people, under `"social"` in `metrics.json`. Every field
/// says its unit and source; `metrics.schema.json` lists the same definitions.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SocialMetrics {
    /// Identity switches, count (FollowBench 2.0): changes of the followed person between two
    /// different ids; ticks following no one are skipped (A, none, A is no switch; A, none, B
    /// is one).
    pub identity_switches: u32,
    /// Time following a wrong person, s (FollowBench 2.0): ticks whose followed id is not the
    /// target's. Absent without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wrong_person_seconds: Option<f64>,
    /// Smallest surface distance to any bystander, m (FollowBench 2.0; may be negative: the
    /// circles overlap). Absent without bystanders.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_bystander_distance: Option<f64>,
    /// Time with some bystander in their private zone (surface distance < 0.45 m), s
    /// (FollowBench 2.0).
    pub bystander_private_seconds: f64,
    /// Time with the target in their personal zone (surface distance in [0.45, 1.2) m), s
    /// (FollowBench 2.0). Absent without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_personal_seconds: Option<f64>,
    /// HuNavSim's proxemic fractions of the nearest person.
    pub proxemics: Proxemics,
    /// Time with the target lost (centre distance > 3 m), s (FollowBench 2.0). Absent without
    /// a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_loss_seconds: Option<f64>,
    /// The longest stretch of target loss, s (FollowBench 2.0). Absent without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub longest_target_loss_seconds: Option<f64>,
    /// A long-term loss happened: a stretch of target loss longer than 10 s (FollowBench
    /// 2.0). Absent without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub long_term_loss: Option<bool>,
    /// Task success (Follow-Bench; FollowBench 2.0): no contact at any tick, no long-term
    /// loss, and a final centre distance (at the last tick with the target) of at most 3 m.
    /// Absent without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task_success: Option<bool>,
    /// Target visibility ratio, fraction (FollowBench 2.0): ticks whose latest camera frame
    /// showed the target's shirt (ground truth) over ticks with a frame. Each frame is the
    /// latest for the same number of ticks (the camera's period is a whole number of control
    /// periods), so this is visible frames over frames. Absent without a target or a frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub visibility_ratio: Option<f64>,
    /// The longest stretch without the robot's detection on the target after its first
    /// detection, s (FollowBench). Absent without a target or a detection.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_unseen_seconds: Option<f64>,
    /// Search success (FollowBench): the target was detected at some tick and never went
    /// undetected for more than 5 s after that. False when it was never detected. Absent
    /// without a target.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search_success: Option<bool>,
    /// Time of the first tick whose latest frame showed the target's shirt (ground truth), s:
    /// Habitat's "first sight". Absent when it never was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_sight_t: Option<f64>,
    /// Habitat 3.0's following ratio, fraction: ticks from first sight on with the target at
    /// 1 to 2 m (centre distance, both ends in) over ticks from first sight on (the first
    /// sight's tick included). Absent without a first sight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub following_ratio: Option<f64>,
    /// The robot's jerk, m/s^3 (followbot; the smoothness measure of the social-navigation
    /// benchmarks): the root mean square of |j_k| over every four consecutive ticks, where
    /// j_k = (p_{k+3} - 3 p_{k+2} + 3 p_{k+1} - p_k) / dt^3 is the third backward difference
    /// of the ground-truth position p (x, y) at the control period dt. Absent with fewer than
    /// four ticks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk_rms: Option<f64>,
    /// Path irregularity, rad/m (SocNavBench): over each pair of consecutive ticks that both
    /// have the target, the robot's absolute heading change |wrap(yaw_{k+1} - yaw_k)| summed,
    /// less the absolute change of the direction of the line from the robot to the target
    /// |wrap(b_{k+1} - b_k)| summed (the turning a robot facing the target along the direct
    /// line must do), clamped at 0, over the robot's path length over those pairs. Absent
    /// without a target or without a path (length 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_irregularity: Option<f64>,
}

/// Accumulates [`SocialMetrics`] tick by tick.
#[derive(Debug, Clone, Default)]
pub struct SocialAccumulator {
    any_person: bool,
    any_target: bool,
    last_followed: Option<u32>,
    switches: u32,
    wrong_s: f64,
    min_bystander: Option<f64>,
    private_s: f64,
    personal_s: f64,
    /// Time of the nearest person in each band: intimate, personal, social, public.
    bands_s: [f64; 4],
    loss_s: f64,
    loss_run_s: f64,
    longest_loss_s: f64,
    final_target_d: Option<f64>,
    contact: bool,
    frame_ticks: u64,
    visible_ticks: u64,
    detected_once: bool,
    unseen_run_s: f64,
    max_unseen_s: f64,
    first_sight_t: Option<f64>,
    sight_ticks: u64,
    band_ticks: u64,
    /// The last three positions, oldest first.
    positions: Vec<(f64, f64)>,
    jerk_sq: f64,
    jerk_n: u64,
    /// The previous tick's robot pose and target position.
    last: Option<(Pose2, Option<(f64, f64)>)>,
    turned: f64,
    needed: f64,
    length: f64,
}

/// The proxemic band of a surface distance: 0 intimate, 1 personal, 2 social, 3 public.
fn band(s: f64) -> usize {
    if s < INTIMATE_M {
        0
    } else if s < PERSONAL_M {
        1
    } else if s < SOCIAL_M {
        2
    } else {
        3
    }
}

impl SocialAccumulator {
    /// An accumulator with no ticks.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes one control tick.
    pub fn push(&mut self, k: &SocialTick<'_>) {
        let dt = k.dt;
        let r = &k.robot;
        // identity: switches between two different ids, None skipped; time on a wrong person
        if let Some(id) = k.followed {
            if self.last_followed.is_some_and(|l| l != id) {
                self.switches += 1;
            }
            self.last_followed = Some(id);
            if k.target.is_none_or(|t| t.id != id) {
                self.wrong_s += dt;
            }
        }
        // bystanders: the nearest by surface distance, the private zone
        let mut nearest: Option<f64> = None;
        for b in k.bystanders {
            let s = surface_distance(r, k.robot_radius, b);
            nearest = Some(nearest.map_or(s, |n| n.min(s)));
        }
        if let Some(s) = nearest {
            self.min_bystander = Some(self.min_bystander.map_or(s, |m| m.min(s)));
            if s < INTIMATE_M {
                self.private_s += dt;
            }
        }
        if let Some(tg) = &k.target {
            self.any_target = true;
            let s = surface_distance(r, k.robot_radius, tg);
            let d = centre_distance(r, tg);
            nearest = Some(nearest.map_or(s, |n| n.min(s)));
            // the target's personal zone
            if band(s) == 1 {
                self.personal_s += dt;
            }
            // FollowBench's loss: centre distance > 3 m, stretches
            if d > LOSS_M {
                self.loss_s += dt;
                self.loss_run_s += dt;
                self.longest_loss_s = self.longest_loss_s.max(self.loss_run_s);
            } else {
                self.loss_run_s = 0.0;
            }
            self.final_target_d = Some(d);
            // visibility of the latest frame
            if let Some(v) = k.target_visible {
                self.frame_ticks += 1;
                self.visible_ticks += u64::from(v);
                if v && self.first_sight_t.is_none() {
                    self.first_sight_t = Some(k.t);
                }
            }
            // search: unseen stretches after the first detection
            if k.target_detected == Some(true) {
                self.detected_once = true;
                self.unseen_run_s = 0.0;
            } else if self.detected_once {
                self.unseen_run_s += dt;
                self.max_unseen_s = self.max_unseen_s.max(self.unseen_run_s);
            }
            // Habitat's following ratio, from first sight on
            if self.first_sight_t.is_some() {
                self.sight_ticks += 1;
                if (FOLLOW_BAND_M.0..=FOLLOW_BAND_M.1).contains(&d) {
                    self.band_ticks += 1;
                }
            }
        }
        // proxemics: the nearest person of all
        if let Some(s) = nearest {
            self.any_person = true;
            self.bands_s[band(s)] += dt;
        }
        self.contact |= k.in_contact;
        self.push_jerk(r, dt);
        self.push_turning(r, k.target.map(|t| (t.x, t.y)));
    }

    /// The third backward difference of the position, when four ticks are known.
    fn push_jerk(&mut self, r: &Pose2, dt: f64) {
        let p = (r.x, r.y);
        if self.positions.len() == 3 && dt > 0.0 {
            let [p0, p1, p2] = [self.positions[0], self.positions[1], self.positions[2]];
            let d3 = dt * dt * dt;
            let jx = (p.0 - 3.0 * p2.0 + 3.0 * p1.0 - p0.0) / d3;
            let jy = (p.1 - 3.0 * p2.1 + 3.0 * p1.1 - p0.1) / d3;
            self.jerk_sq += jx * jx + jy * jy;
            self.jerk_n += 1;
        }
        if self.positions.len() == 3 {
            self.positions.remove(0);
        }
        self.positions.push(p);
    }

    /// The robot's turning, the turning needed to face the target, and the path, over
    /// consecutive ticks that both have the target.
    fn push_turning(&mut self, r: &Pose2, target: Option<(f64, f64)>) {
        if let Some((prev, Some(pt))) = self.last
            && let Some(t) = target
        {
            self.turned += wrap_angle(r.yaw - prev.yaw).abs();
            let b0 = (pt.1 - prev.y).atan2(pt.0 - prev.x);
            let b1 = (t.1 - r.y).atan2(t.0 - r.x);
            self.needed += wrap_angle(b1 - b0).abs();
            self.length += prev.distance_to(r.x, r.y);
        }
        self.last = Some((*r, target));
    }

    /// The metrics, or `None` when no tick had a person.
    pub fn finish(self) -> Option<SocialMetrics> {
        if !self.any_person {
            return None;
        }
        let total: f64 = self.bands_s.iter().sum();
        let frac = |i: usize| {
            if total > 0.0 {
                self.bands_s[i] / total
            } else {
                0.0
            }
        };
        let target = self.any_target;
        let long_term = self.longest_loss_s > LONG_LOSS_S + TIME_EPS;
        let on = |v| target.then_some(v);
        Some(SocialMetrics {
            identity_switches: self.switches,
            wrong_person_seconds: on(self.wrong_s),
            min_bystander_distance: self.min_bystander,
            bystander_private_seconds: self.private_s,
            target_personal_seconds: on(self.personal_s),
            proxemics: Proxemics {
                intimate: frac(0),
                personal: frac(1),
                social: frac(2),
                public: frac(3),
            },
            target_loss_seconds: on(self.loss_s),
            longest_target_loss_seconds: on(self.longest_loss_s),
            long_term_loss: target.then_some(long_term),
            task_success: target.then(|| {
                !self.contact && !long_term && self.final_target_d.is_some_and(|d| d <= FINAL_M)
            }),
            visibility_ratio: (target && self.frame_ticks > 0)
                .then(|| self.visible_ticks as f64 / self.frame_ticks as f64),
            max_unseen_seconds: (target && self.detected_once).then_some(self.max_unseen_s),
            search_success: target
                .then_some(self.detected_once && self.max_unseen_s <= SEARCH_UNSEEN_S + TIME_EPS),
            first_sight_t: self.first_sight_t,
            following_ratio: (self.sight_ticks > 0)
                .then(|| self.band_ticks as f64 / self.sight_ticks as f64),
            jerk_rms: (self.jerk_n > 0).then(|| (self.jerk_sq / self.jerk_n as f64).sqrt()),
            path_irregularity: (self.length > 0.0)
                .then(|| (self.turned - self.needed).max(0.0) / self.length),
        })
    }
}

#[cfg(test)]
#[path = "social_tests.rs"]
mod tests;
