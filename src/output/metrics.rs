//! Run metrics: accumulated from ground truth at every control tick, from every camera frame
//! and from the follower's events, written as `metrics.json` at the end of a run.
//!
//! The sim loop feeds a [`MetricsAccumulator`]:
//! - [`MetricsAccumulator::tick`] at every control tick (ground-truth poses, state, clearance);
//! - [`MetricsAccumulator::camera_frame`] for every camera frame (ground-truth visibility of the
//!   shirt, and whether the detector, or the oracle, found a target);
//! - [`MetricsAccumulator::event`] for every [`ControlEvent`] drained from the controller;
//! - [`Sink::social`] at every control tick: the ground truth of the field's social metrics,
//!   accumulated by [`super::social`] into `Metrics::social` (issue 16);
//!
//! then sets the run totals on [`MetricsAccumulator::m`] (`sim_seconds`, `collisions`, ...) and
//! calls [`MetricsAccumulator::finish`], which closes the statistics and, when the scene has an
//! `expect` section (given by [`MetricsAccumulator::with_expect`]), judges the run.
//!
//! ## When the robot counts as having lost the person
//!
//! The paper's notion is "the robot does not know where the person is", read off the
//! controller's own state, not off ground truth:
//! - a *loss* opens at the first entry into `Reacquire` or `Search` after the follower has
//!   entered `Follow` at least once (the `Search` at the start of a run, before the person was
//!   ever found, is not a loss: see `first_follow_t`);
//! - it closes at the next entry into `Follow`; its length is a *reacquisition time*;
//! - an `Avoid` entered while a loss is open (going round an obstacle on the way to the
//!   last-seen position) is part of the loss; an `Avoid` entered from `Follow` is not a loss
//!   (the follower still has a fresh estimate; if the target is gone when it leaves `Avoid`, it
//!   enters `Reacquire` and the loss opens then);
//! - a loss still open at the end of the run is *unrecovered*: its length so far is
//!   `unrecovered_loss_seconds`, and it is not in `reacquire_seconds`;
//! - `max_lost_seconds` is the longest loss, closed or open; 0 when the follower followed and
//!   never lost the person, absent when it never followed.
//!
//! The scene criteria read these: `expect.max_lost_seconds` bounds `max_lost_seconds` (an open
//! loss counts with its length so far); `expect.reacquire_within` bounds every reacquisition
//! time and fails on an unrecovered loss, however short (it was never reacquired).

use super::sink::{CameraSeen, Sink, Tick};
use super::social::{SocialAccumulator, SocialTick};
use super::verdict;
use crate::control::{ControlEvent, State};
use crate::error::Result;
use crate::geom::Pose2;
use crate::scene::ExpectDef;
use crate::types::TrackEventKind;

pub use super::report::{
    Collisions, FollowerStats, Following, Metrics, PathLengths, TrackerStats, Vision,
};

/// Accumulates [`Metrics`] tick by tick.
#[derive(Debug, Clone, Default)]
pub struct MetricsAccumulator {
    /// The metrics so far.
    pub m: Metrics,
    n: u64,
    sum: f64,
    sum_sq: f64,
    last_robot: Option<(f64, f64)>,
    last_t: Option<f64>,
    /// When the open loss began, s.
    loss_since: Option<f64>,
    expect: Option<ExpectDef>,
    /// The social metrics, from the first [`Sink::social`] tick on (issue 16).
    social: Option<SocialAccumulator>,
}

impl MetricsAccumulator {
    /// Starts metrics for a scene.
    pub fn new(scene: &str, seed: u64, vision_source: &str) -> Self {
        Self {
            m: Metrics {
                scene: scene.to_string(),
                seed,
                vision_source: vision_source.to_string(),
                ..Metrics::default()
            },
            ..Self::default()
        }
    }

    /// Sets the pass criteria that [`finish`](Self::finish) judges the run against (the
    /// scene's `expect`; `None` leaves `verdict` absent).
    pub fn with_expect(mut self, expect: Option<ExpectDef>) -> Self {
        self.expect = expect;
        self
    }

    /// Records one control tick of ground truth: time `t` (s), the robot's and the person's
    /// positions (m, world frame; the person `None` when the scene has none), the controller's
    /// state name, and the robot's gap to the nearest obstacle (m; `None` without obstacles).
    pub fn tick(
        &mut self,
        t: f64,
        robot: (f64, f64),
        human: Option<(f64, f64)>,
        state: &str,
        clearance: Option<f64>,
    ) {
        let dt = self.last_t.map(|l| t - l).unwrap_or(0.0);
        self.last_t = Some(t);
        if let Some(l) = self.last_robot.replace(robot) {
            self.m.path_lengths.robot += (robot.0 - l.0).hypot(robot.1 - l.1);
        }
        // Looked up by &str first: no String is made per tick once the state is known.
        match self.m.state_seconds.get_mut(state) {
            Some(s) => *s += dt,
            None => {
                self.m.state_seconds.insert(state.to_string(), dt);
            }
        }
        if !self.m.follower.entered.contains(state) {
            self.m.follower.entered.insert(state.to_string());
        }
        if let Some(h) = human {
            let d = (h.0 - robot.0).hypot(h.1 - robot.1);
            self.n += 1;
            self.sum += d;
            self.sum_sq += d * d;
            let f = self.m.following.get_or_insert(Following {
                min: f64::INFINITY,
                ..Following::default()
            });
            f.min = f.min.min(d);
            if d < 0.8 {
                f.time_under_0_8 += dt;
            }
            self.m.final_distance = Some(d);
        }
        if let Some(c) = clearance {
            self.m.min_clearance = Some(self.m.min_clearance.map_or(c, |m| m.min(c)));
        }
    }

    /// Records one camera frame at time `t` (s): `visible` is ground truth (the shirt is in
    /// view and not hidden), `detected` is whether the detector, or the oracle, reported a
    /// target in this frame.
    pub fn camera_frame(&mut self, t: f64, visible: bool, detected: bool) {
        let v = &mut self.m.vision;
        v.frames += 1;
        v.visible += u64::from(visible);
        v.detected += u64::from(detected);
        v.visible_and_detected += u64::from(visible && detected);
        v.false_positives += u64::from(detected && !visible);
        if detected && v.first_detection_t.is_none() {
            v.first_detection_t = Some(t);
        }
    }

    /// Records one follower event: entries into `Avoid` count as manoeuvres, `DummyPoint`s
    /// are counted, and state changes open and close losses (see the module docs); the
    /// tracker's events are counted in `tracker`.
    pub fn event(&mut self, ev: &ControlEvent) {
        let f = &mut self.m.follower;
        match ev {
            ControlEvent::Track(e) => {
                let k = &mut self.m.tracker;
                match e.kind {
                    TrackEventKind::Started { .. } => k.tracks += 1,
                    TrackEventKind::Switched { .. } => k.switches += 1,
                    TrackEventKind::Lost { .. } => k.losses += 1,
                    TrackEventKind::Coasting { .. } => k.coasts += 1,
                    TrackEventKind::Recovered { after, .. } => {
                        k.recoveries += 1;
                        k.max_recovered_after =
                            Some(k.max_recovered_after.map_or(after, |m| m.max(after)));
                    }
                }
            }
            ControlEvent::DummyPoint { .. } => f.dummy_points += 1,
            ControlEvent::State { t, from, to, .. } => {
                if !f.entered.contains(to.name()) {
                    f.entered.insert(to.name().to_string());
                }
                match to {
                    State::Avoid if *from != State::Avoid => f.avoid_count += 1,
                    State::Follow => {
                        f.first_follow_t.get_or_insert(*t);
                        if let Some(since) = self.loss_since.take() {
                            f.reacquire_seconds.push(t - since);
                        }
                    }
                    State::Reacquire | State::Search
                        if f.first_follow_t.is_some() && self.loss_since.is_none() =>
                    {
                        f.losses += 1;
                        self.loss_since = Some(*t);
                    }
                    _ => {}
                }
            }
        }
    }

    /// Finishes the statistics and judges the run when criteria were set. Call it after
    /// setting the run totals on [`m`](Self::m) (`sim_seconds`, `collisions`, `error`, ...):
    /// the verdict reads them.
    pub fn finish(mut self) -> Metrics {
        if let Some(f) = self.m.following.as_mut() {
            let n = self.n.max(1) as f64;
            f.mean = self.sum / n;
            f.std = (self.sum_sq / n - f.mean * f.mean).max(0.0).sqrt();
        }
        let v = &mut self.m.vision;
        let frames = v.frames.max(1) as f64;
        v.visible_fraction = v.visible as f64 / frames;
        v.detected_fraction = v.detected as f64 / frames;
        v.visible_and_detected_fraction = v.visible_and_detected as f64 / frames;
        v.detected_when_visible =
            (v.visible > 0).then(|| v.visible_and_detected as f64 / v.visible as f64);
        let end = self.last_t.unwrap_or(0.0).max(self.m.sim_seconds);
        let f = &mut self.m.follower;
        f.max_reacquire_seconds = f.reacquire_seconds.iter().copied().reduce(f64::max);
        f.unrecovered_loss_seconds = self.loss_since.map(|since| (end - since).max(0.0));
        f.max_lost_seconds = f.first_follow_t.map(|_| {
            f.reacquire_seconds
                .iter()
                .copied()
                .chain(f.unrecovered_loss_seconds)
                .fold(0.0, f64::max)
        });
        self.m.social = self.social.take().and_then(SocialAccumulator::finish);
        if let Some(e) = &self.expect {
            self.m.verdict = Some(verdict::judge(e, &self.m));
        }
        self.m
    }
}

/// The metrics fed as a sink: ticks, camera frames and controller events.
impl Sink for MetricsAccumulator {
    fn tick(&mut self, tick: &Tick) -> Result<()> {
        let r = tick.robot;
        MetricsAccumulator::tick(
            self,
            tick.t,
            (r.x, r.y),
            tick.human,
            tick.state,
            tick.clearance,
        );
        Ok(())
    }

    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        let visible = seen.truth.is_some_and(|t| t.visible);
        self.camera_frame(seen.t, visible, seen.detection.is_some());
        Ok(())
    }

    fn social(&mut self, tick: &SocialTick<'_>) -> Result<()> {
        self.social.get_or_insert_default().push(tick);
        Ok(())
    }

    fn event(&mut self, ev: &ControlEvent, _robot: Pose2) -> Result<()> {
        MetricsAccumulator::event(self, ev);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(t: f64, from: State, to: State) -> ControlEvent {
        ControlEvent::State {
            t,
            from,
            to,
            cause: crate::control::Cause::NoTargetEstimate,
        }
    }

    /// Feeds events and finishes at `end` s.
    fn run(events: &[ControlEvent], end: f64) -> Metrics {
        let mut a = MetricsAccumulator::new("t", 1, "oracle");
        a.tick(0.0, (0.0, 0.0), None, "Search", None);
        for e in events {
            a.event(e);
        }
        a.tick(end, (0.0, 0.0), None, "Search", None);
        a.m.sim_seconds = end;
        a.finish()
    }

    #[test]
    fn reacquisition_times_from_events() {
        use State::*;
        let m = run(
            &[
                st(1.0, Search, Follow),
                // avoiding from Follow is not a loss
                st(3.0, Follow, Avoid),
                ControlEvent::DummyPoint {
                    t: 3.0,
                    x: 1.0,
                    y: 0.5,
                },
                ControlEvent::DummyPoint {
                    t: 3.5,
                    x: 1.2,
                    y: 0.6,
                },
                st(4.0, Avoid, Follow),
                // a loss with an avoidance inside it: 5.0 .. 8.5
                st(5.0, Follow, Reacquire),
                st(6.0, Reacquire, Avoid),
                st(7.0, Avoid, Reacquire),
                st(8.5, Reacquire, Follow),
                // an open loss: Reacquire then Search, never found again by 12.0
                st(10.0, Follow, Reacquire),
                st(11.0, Reacquire, Search),
            ],
            12.0,
        );
        let f = &m.follower;
        assert_eq!(f.first_follow_t, Some(1.0));
        assert_eq!(f.avoid_count, 2);
        assert_eq!(f.dummy_points, 2);
        assert_eq!(f.losses, 2);
        assert_eq!(f.reacquire_seconds, vec![3.5]);
        assert_eq!(f.max_reacquire_seconds, Some(3.5));
        assert_eq!(f.unrecovered_loss_seconds, Some(2.0));
        assert_eq!(f.max_lost_seconds, Some(3.5));
        let entered: Vec<&str> = f.entered.iter().map(String::as_str).collect();
        assert_eq!(entered, ["Avoid", "Follow", "Reacquire", "Search"]);
    }

    #[test]
    fn an_open_loss_longer_than_any_closed_one_is_the_max() {
        use State::*;
        let m = run(
            &[
                st(1.0, Search, Follow),
                st(2.0, Follow, Reacquire),
                st(2.5, Reacquire, Follow),
                st(3.0, Follow, Reacquire),
            ],
            10.0,
        );
        assert_eq!(m.follower.reacquire_seconds, vec![0.5]);
        assert_eq!(m.follower.unrecovered_loss_seconds, Some(7.0));
        assert_eq!(m.follower.max_lost_seconds, Some(7.0));
    }

    #[test]
    fn the_first_search_is_not_a_loss() {
        use State::*;
        // never followed: no loss, no lost time
        let m = run(&[], 5.0);
        assert_eq!(m.follower.first_follow_t, None);
        assert_eq!(m.follower.losses, 0);
        assert_eq!(m.follower.max_lost_seconds, None);
        // found at 4 s after searching from the start: followed, never lost
        let m = run(&[st(4.0, Search, Follow)], 5.0);
        assert_eq!(m.follower.first_follow_t, Some(4.0));
        assert_eq!(m.follower.losses, 0);
        assert_eq!(m.follower.unrecovered_loss_seconds, None);
        assert_eq!(m.follower.max_lost_seconds, Some(0.0));
    }

    #[test]
    fn a_state_entered_for_no_time_counts_as_entered() {
        let mut a = MetricsAccumulator::new("t", 1, "oracle");
        a.tick(0.0, (0.0, 0.0), None, "Search", None);
        a.event(&st(0.1, State::Search, State::Follow));
        a.event(&st(0.1, State::Follow, State::Avoid));
        a.event(&st(0.1, State::Avoid, State::Follow));
        a.tick(0.2, (0.0, 0.0), None, "Follow", None);
        let m = a.finish();
        assert!(m.follower.entered.contains("Avoid"));
        assert!(!m.state_seconds.contains_key("Avoid"));
        assert_eq!(m.follower.avoid_count, 1);
    }

    #[test]
    fn vision_fractions() {
        let mut a = MetricsAccumulator::new("t", 1, "camera");
        // 10 frames: visible in 6, detected in 5 of those, 1 false positive, 3 empty
        let frames = [
            (true, true),
            (true, true),
            (true, false),
            (true, true),
            (true, true),
            (true, true),
            (false, true),
            (false, false),
            (false, false),
            (false, false),
        ];
        for (i, (vis, det)) in frames.into_iter().enumerate() {
            a.camera_frame(i as f64 / 15.0, vis, det);
        }
        let v = a.finish().vision;
        assert_eq!(
            (v.frames, v.visible, v.detected, v.visible_and_detected),
            (10, 6, 6, 5)
        );
        assert_eq!(v.false_positives, 1);
        assert!((v.visible_fraction - 0.6).abs() < 1e-12);
        assert!((v.detected_fraction - 0.6).abs() < 1e-12);
        assert!((v.visible_and_detected_fraction - 0.5).abs() < 1e-12);
        assert!((v.detected_when_visible.unwrap() - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(v.first_detection_t, Some(0.0));
    }

    #[test]
    fn vision_without_frames_or_visibility() {
        let v = MetricsAccumulator::new("t", 1, "camera").finish().vision;
        assert_eq!(v.frames, 0);
        assert_eq!(v.visible_fraction, 0.0);
        assert_eq!(v.detected_when_visible, None);
        let mut a = MetricsAccumulator::new("t", 1, "camera");
        a.camera_frame(0.0, false, false);
        a.camera_frame(0.1, false, true);
        let v = a.finish().vision;
        assert_eq!(v.detected_when_visible, None);
        assert_eq!(v.false_positives, 1);
        assert_eq!(v.first_detection_t, Some(0.1));
    }

    #[test]
    fn finish_judges_only_with_expect() {
        let a = MetricsAccumulator::new("t", 1, "oracle");
        assert_eq!(a.clone().finish().verdict, None);
        let expect = ExpectDef {
            max_collisions: Some(0),
            ..ExpectDef::default()
        };
        let mut a = a.with_expect(Some(expect));
        a.m.collisions.obstacles = 2;
        let v = a.finish().verdict.expect("judged");
        assert_eq!(v.failed_names(), ["max_collisions"]);
    }

    #[test]
    fn metrics_json_has_the_reported_fields() {
        let m = serde_json::to_value(run(&[], 1.0)).unwrap();
        for key in [
            "sim_seconds",
            "wall_seconds",
            "real_time_factor",
            "collisions",
            "path_lengths",
            "following",
            "final_distance",
            "min_clearance",
            "state_seconds",
            "vision",
            "follower",
            "stages",
            "verdict",
        ] {
            assert!(m.get(key).is_some(), "metrics.json lacks {key}");
        }
        for key in ["avoid_count", "reacquire_seconds", "max_lost_seconds"] {
            assert!(m["follower"].get(key).is_some(), "follower lacks {key}");
        }
        assert!(m["vision"].get("detected_when_visible").is_some());
    }

    #[test]
    fn tracker_events_are_counted() {
        use crate::types::{TrackEvent, TrackEventKind::*};
        let tr = |t: f64, kind| ControlEvent::Track(TrackEvent { t, kind });
        let m = run(
            &[
                tr(
                    0.5,
                    Started {
                        id: 1,
                        x: 1.0,
                        y: 0.0,
                    },
                ),
                tr(1.0, Coasting { id: 1 }),
                tr(1.4, Recovered { id: 1, after: 0.4 }),
                tr(2.0, Coasting { id: 1 }),
                tr(2.9, Recovered { id: 1, after: 0.9 }),
                tr(3.0, Coasting { id: 1 }),
                tr(
                    4.6,
                    Lost {
                        id: 1,
                        coasted: 1.6,
                    },
                ),
                tr(
                    5.0,
                    Started {
                        id: 2,
                        x: 3.0,
                        y: 1.0,
                    },
                ),
                tr(5.0, Switched { from: 1, to: 2 }),
            ],
            6.0,
        );
        let k = m.tracker;
        assert_eq!((k.tracks, k.switches, k.losses), (2, 1, 1));
        assert_eq!((k.coasts, k.recoveries), (3, 2));
        assert_eq!(k.max_recovered_after, Some(0.9));
        // Tracker events are not the follower's.
        assert_eq!(m.follower.losses, 0);
        assert!(m.follower.entered.iter().all(|s| s == "Search"));
    }
}
