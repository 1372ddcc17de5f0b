//! The pass/fail verdict of a run against its scene's `expect` section.
//!
//! [`judge`] checks every criterion the scene sets and lists each one that fails with the
//! measured value and the bound, as `metrics.json` and the suite summary report them:
//! `{"criterion": "final_distance", "value": 1.42, "bound": "[0.7, 1.3]", "reason": ...}`.
//! A criterion that cannot be measured in the run (a final distance without a person, a
//! clearance without obstacles, a lost time when the follower never followed) fails, and its
//! reason says why. A run that ended in an error, or was interrupted, fails whatever the
//! criteria say: its figures are those of a partial run.

use serde_json::{Value, json};

use super::report::Metrics;
use crate::scene::ExpectDef;

pub use super::report::{Failure, Outcome, Verdict};

/// Collects checks and failures.
struct Judge {
    checked: Vec<String>,
    failed: Vec<Failure>,
}

impl Judge {
    fn check(&mut self, criterion: &str) {
        if !self.checked.iter().any(|c| c == criterion) {
            self.checked.push(criterion.to_string());
        }
    }

    fn fail(&mut self, criterion: &str, value: Value, bound: String, reason: String) {
        self.failed.push(Failure {
            criterion: criterion.to_string(),
            value,
            bound,
            reason,
        });
    }

    /// Fails `criterion` unless `value <= bound`; a missing value fails with `missing`.
    fn at_most(&mut self, criterion: &str, value: Option<f64>, bound: f64, missing: &str) {
        self.check(criterion);
        match value {
            None => self.fail(
                criterion,
                Value::Null,
                format!("<= {bound}"),
                missing.into(),
            ),
            // NaN fails: it is not <= anything
            Some(v) if v.is_nan() || v > bound => self.fail(
                criterion,
                json!(v),
                format!("<= {bound}"),
                format!("{v:.3} is over {bound}"),
            ),
            Some(_) => {}
        }
    }
}

/// Judges the metrics of a finished run against the scene's criteria. Reads `error`,
/// `interrupted`, `collisions`, `min_clearance`, `final_distance`, `state_seconds` and
/// `follower` from `m`; see [`crate::output::metrics`] for how lost and reacquisition times
/// are measured.
pub fn judge(expect: &ExpectDef, m: &Metrics) -> Verdict {
    let mut j = Judge {
        checked: Vec::new(),
        failed: Vec::new(),
    };
    if let Some(e) = &m.error {
        j.check("run_error");
        j.fail(
            "run_error",
            json!(e),
            "no error".into(),
            format!("the run ended in an error: {e}"),
        );
    }
    if m.interrupted {
        j.check("interrupted");
        j.fail(
            "interrupted",
            json!(m.sim_seconds),
            "runs to the end".into(),
            format!("the run was stopped at {:.2} s", m.sim_seconds),
        );
    }
    if let Some(max) = expect.max_collisions {
        j.check("max_collisions");
        let c = &m.collisions;
        let total = u64::from(c.obstacles) + u64::from(c.human) + u64::from(c.bystanders);
        if total > u64::from(max) {
            j.fail(
                "max_collisions",
                json!(total),
                format!("<= {max}"),
                format!(
                    "{total} contacts ({} with obstacles, {} with the person, {} with bystanders), at most {max} allowed",
                    c.obstacles, c.human, c.bystanders
                ),
            );
        }
    }
    if let Some(min) = expect.min_clearance {
        j.check("min_clearance");
        match m.min_clearance {
            None => j.fail(
                "min_clearance",
                Value::Null,
                format!(">= {min}"),
                "no clearance was measured: the scene has no obstacles".into(),
            ),
            Some(v) if v.is_nan() || v < min => j.fail(
                "min_clearance",
                json!(v),
                format!(">= {min}"),
                format!("the robot came within {v:.3} m of an obstacle, {min} m required"),
            ),
            Some(_) => {}
        }
    }
    if let Some([lo, hi]) = expect.final_distance {
        j.check("final_distance");
        let bound = format!("[{lo}, {hi}]");
        match m.final_distance {
            None => j.fail(
                "final_distance",
                Value::Null,
                bound,
                "no robot-person distance was measured: the scene has no person".into(),
            ),
            Some(d) if !(lo..=hi).contains(&d) => j.fail(
                "final_distance",
                json!(d),
                bound,
                format!("the run ended {d:.3} m from the person, outside [{lo}, {hi}] m"),
            ),
            Some(_) => {}
        }
    }
    if !expect.must_enter.is_empty() {
        j.check("must_enter");
        let entered = &m.follower.entered;
        for s in &expect.must_enter {
            if !entered.contains(s) && !m.state_seconds.contains_key(s) {
                j.fail(
                    "must_enter",
                    json!(entered),
                    s.clone(),
                    format!("the controller never entered {s}"),
                );
            }
        }
    }
    let never = "the follower never entered Follow: it never found the person";
    if let Some(max) = expect.max_lost_seconds {
        j.at_most("max_lost_seconds", m.follower.max_lost_seconds, max, never);
    }
    if let Some(max) = expect.reacquire_within {
        // Every loss must close within the bound: a loss still open at the end was never
        // reacquired and fails however short it is (max_lost_seconds is the criterion that
        // counts an open loss by its length so far).
        let f = &m.follower;
        if let Some(open) = f.unrecovered_loss_seconds {
            j.check("reacquire_within");
            j.fail(
                "reacquire_within",
                json!(open),
                format!("<= {max}"),
                format!("the target lost {open:.3} s before the end was never reacquired"),
            );
        } else {
            let worst = f
                .first_follow_t
                .map(|_| f.max_reacquire_seconds.unwrap_or(0.0));
            j.at_most("reacquire_within", worst, max, never);
        }
    }
    // Issue 16: whom the robot followed (the social metrics' identity, from ground truth).
    let social = m.social.as_ref();
    if let Some(max) = expect.max_identity_switches {
        j.check("max_identity_switches");
        let n = social.map_or(0, |s| s.identity_switches);
        if n > max {
            j.fail(
                "max_identity_switches",
                json!(n),
                format!("<= {max}"),
                format!("the detection moved from one person to another {n} times, at most {max} allowed"),
            );
        }
    }
    if let Some(max) = expect.max_wrong_person_seconds {
        j.check("max_wrong_person_seconds");
        let s = social.and_then(|s| s.wrong_person_seconds).unwrap_or(0.0);
        if s > max {
            j.fail(
                "max_wrong_person_seconds",
                json!(s),
                format!("<= {max}"),
                format!("the robot's detection lay on someone else for {s:.2} s, at most {max} s allowed"),
            );
        }
    }
    let outcome = if j.failed.is_empty() {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    Verdict {
        outcome,
        checked: j.checked,
        failed: j.failed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::report::{FollowerStats, Metrics};

    /// A run that met everything: no contacts, 0.3 m clearance, ended 1.0 m away, followed,
    /// avoided, lost the person once for 2 s and found them again.
    fn good() -> Metrics {
        Metrics {
            sim_seconds: 30.0,
            min_clearance: Some(0.3),
            final_distance: Some(1.0),
            state_seconds: [("Search", 1.0), ("Follow", 25.0), ("Avoid", 2.0)]
                .map(|(k, v)| (k.to_string(), v))
                .into(),
            follower: FollowerStats {
                first_follow_t: Some(1.0),
                reacquire_seconds: vec![2.0],
                max_reacquire_seconds: Some(2.0),
                max_lost_seconds: Some(2.0),
                losses: 1,
                entered: ["Search", "Follow", "Avoid", "Reacquire"]
                    .map(String::from)
                    .into(),
                ..FollowerStats::default()
            },
            ..Metrics::default()
        }
    }

    fn all() -> ExpectDef {
        ExpectDef {
            max_collisions: Some(0),
            min_clearance: Some(0.1),
            final_distance: Some([0.7, 1.3]),
            must_enter: vec!["Follow".into(), "Avoid".into(), "Reacquire".into()],
            max_lost_seconds: Some(5.0),
            reacquire_within: Some(5.0),
            max_identity_switches: None,
            max_wrong_person_seconds: None,
        }
    }

    #[test]
    fn issue16_identity_criteria_and_bystander_contacts() {
        let mut m = good();
        let mut social = crate::output::social::SocialAccumulator::new();
        let tick = |followed: Option<u32>| crate::output::social::SocialTick {
            t: 0.0,
            dt: 0.5,
            robot: crate::geom::Pose2::new(0.0, 0.0, 0.0),
            robot_radius: 0.3,
            target: Some(crate::output::social::PersonSample {
                id: 1,
                x: 1.5,
                y: 0.0,
                radius: 0.25,
            }),
            bystanders: &[],
            target_visible: Some(true),
            target_detected: Some(followed == Some(1)),
            followed,
            in_contact: false,
        };
        // On the target, on person 2 for two ticks (1 s), back on the target: two switches.
        for f in [Some(1), Some(2), Some(2), Some(1)] {
            social.push(&tick(f));
        }
        m.social = social.finish();
        let e = ExpectDef {
            max_identity_switches: Some(1),
            ..ExpectDef::default()
        };
        assert_eq!(only_failure(&e, &m).criterion, "max_identity_switches");
        let e = ExpectDef {
            max_wrong_person_seconds: Some(0.5),
            ..ExpectDef::default()
        };
        assert_eq!(only_failure(&e, &m).criterion, "max_wrong_person_seconds");
        let e = ExpectDef {
            max_identity_switches: Some(2),
            max_wrong_person_seconds: Some(1.0),
            ..ExpectDef::default()
        };
        assert!(judge(&e, &m).passed());
        // A bystander contact counts against max_collisions.
        let mut m = good();
        m.collisions.bystanders = 1;
        let e = ExpectDef {
            max_collisions: Some(0),
            ..ExpectDef::default()
        };
        assert_eq!(only_failure(&e, &m).criterion, "max_collisions");
    }

    /// The single failure of `judge(e, m)`, which must have failed on it alone.
    fn only_failure(e: &ExpectDef, m: &Metrics) -> Failure {
        let v = judge(e, m);
        assert_eq!(v.outcome, Outcome::Fail);
        assert_eq!(v.failed.len(), 1, "{:?}", v.failed);
        v.failed[0].clone()
    }

    #[test]
    fn every_criterion_passes_on_a_good_run() {
        let v = judge(&all(), &good());
        assert_eq!(v.outcome, Outcome::Pass, "{:?}", v.failed);
        assert!(v.passed());
        assert_eq!(
            v.checked,
            [
                "max_collisions",
                "min_clearance",
                "final_distance",
                "must_enter",
                "max_lost_seconds",
                "reacquire_within"
            ]
        );
        let j = serde_json::to_value(&v).unwrap();
        assert_eq!(j["outcome"], "pass");
    }

    #[test]
    fn no_criteria_pass_and_check_nothing() {
        let v = judge(&ExpectDef::default(), &Metrics::default());
        assert!(v.passed());
        assert!(v.checked.is_empty());
    }

    #[test]
    fn max_collisions_counts_obstacles_and_person() {
        let mut m = good();
        m.collisions.obstacles = 1;
        m.collisions.human = 1;
        let e = ExpectDef {
            max_collisions: Some(1),
            ..all()
        };
        let f = only_failure(&e, &m);
        assert_eq!(f.criterion, "max_collisions");
        assert_eq!(f.value, json!(2));
        assert_eq!(f.bound, "<= 1");
        m.collisions.human = 0;
        assert!(judge(&e, &m).passed());
    }

    #[test]
    fn min_clearance_fails_below_the_bound_and_without_obstacles() {
        let mut m = good();
        m.min_clearance = Some(0.05);
        let f = only_failure(&all(), &m);
        assert_eq!(f.criterion, "min_clearance");
        assert_eq!(f.value, json!(0.05));
        assert_eq!(f.bound, ">= 0.1");
        m.min_clearance = None;
        let f = only_failure(&all(), &m);
        assert_eq!(f.value, Value::Null);
        assert!(f.reason.contains("no obstacles"), "{}", f.reason);
    }

    #[test]
    fn final_distance_is_a_closed_range() {
        let mut m = good();
        for (d, ok) in [(0.7, true), (1.3, true), (0.69, false), (1.42, false)] {
            m.final_distance = Some(d);
            let v = judge(&all(), &m);
            assert_eq!(v.passed(), ok, "d = {d}");
            if !ok {
                let j = serde_json::to_value(&v.failed[0]).unwrap();
                assert_eq!(j["criterion"], "final_distance");
                assert_eq!(j["value"], json!(d));
                assert_eq!(j["bound"], "[0.7, 1.3]");
            }
        }
        m.final_distance = Some(f64::NAN);
        assert_eq!(only_failure(&all(), &m).criterion, "final_distance");
        m.final_distance = None;
        let f = only_failure(&all(), &m);
        assert!(f.reason.contains("no person"), "{}", f.reason);
    }

    #[test]
    fn must_enter_fails_once_per_missing_state() {
        let mut m = good();
        m.follower.entered = ["Search", "Follow"].map(String::from).into();
        m.state_seconds.remove("Avoid");
        let v = judge(&all(), &m);
        let missing: Vec<&str> = v.failed.iter().map(|f| f.bound.as_str()).collect();
        assert_eq!(v.failed_names(), ["must_enter", "must_enter"]);
        assert_eq!(missing, ["Avoid", "Reacquire"]);
        assert_eq!(v.failed[0].value, json!(["Follow", "Search"]));
        // a state with time in state_seconds counts as entered
        m.state_seconds.insert("Reacquire".into(), 0.0);
        m.state_seconds.insert("Avoid".into(), 1.0);
        assert!(judge(&all(), &m).passed());
    }

    #[test]
    fn max_lost_seconds_counts_an_open_loss() {
        let mut m = good();
        m.follower.max_lost_seconds = Some(6.0);
        m.follower.unrecovered_loss_seconds = Some(6.0);
        let e = ExpectDef {
            reacquire_within: None,
            ..all()
        };
        let f = only_failure(&e, &m);
        assert_eq!(f.criterion, "max_lost_seconds");
        assert_eq!(f.value, json!(6.0));
        assert_eq!(f.bound, "<= 5");
        // an open loss shorter than the bound passes it
        m.follower.max_lost_seconds = Some(3.0);
        m.follower.unrecovered_loss_seconds = Some(3.0);
        assert!(judge(&e, &m).passed());
    }

    #[test]
    fn reacquire_within_fails_on_a_slow_or_unrecovered_loss() {
        let e = ExpectDef {
            max_lost_seconds: None,
            ..all()
        };
        let mut m = good();
        m.follower.reacquire_seconds = vec![2.0, 7.5];
        m.follower.max_reacquire_seconds = Some(7.5);
        let f = only_failure(&e, &m);
        assert_eq!(f.criterion, "reacquire_within");
        assert_eq!(f.value, json!(7.5));
        // never reacquired, however short
        let mut m = good();
        m.follower.unrecovered_loss_seconds = Some(0.5);
        let f = only_failure(&e, &m);
        assert_eq!(f.criterion, "reacquire_within");
        assert!(f.reason.contains("never reacquired"), "{}", f.reason);
        // followed, never lost: nothing to reacquire
        let mut m = good();
        m.follower.reacquire_seconds.clear();
        m.follower.max_reacquire_seconds = None;
        assert!(judge(&e, &m).passed());
    }

    #[test]
    fn lost_criteria_fail_when_the_follower_never_followed() {
        let mut m = good();
        m.follower.first_follow_t = None;
        m.follower.max_lost_seconds = None;
        let e = ExpectDef {
            max_lost_seconds: Some(5.0),
            reacquire_within: Some(5.0),
            ..ExpectDef::default()
        };
        let v = judge(&e, &m);
        assert_eq!(v.failed_names(), ["max_lost_seconds", "reacquire_within"]);
        assert!(v.failed.iter().all(|f| f.value.is_null()));
        assert!(v.failed[0].reason.contains("never entered Follow"));
    }

    #[test]
    fn an_errored_or_interrupted_run_fails() {
        let mut m = good();
        m.error = Some("physics: NaN".into());
        let f = only_failure(&all(), &m);
        assert_eq!(f.criterion, "run_error");
        assert!(f.reason.contains("NaN"));
        let mut m = good();
        m.interrupted = true;
        assert_eq!(only_failure(&all(), &m).criterion, "interrupted");
    }
}
