//! What a run reports, as plain data: the [`Metrics`] written to `metrics.json` and the
//! [`Verdict`] against the scene's `expect` section. [`super::metrics`] accumulates the first
//! during a run and [`super::verdict`] judges it into the second; both re-export these under
//! their old paths. Kept apart from both so that neither imports the other.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;
use serde_json::Value;

use super::social::SocialMetrics;
use super::stages::StageReport;
use crate::world::ContactCounts;

/// Robot contacts, as `metrics.json` reports them.
pub type Collisions = ContactCounts;

/// Path lengths, m.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PathLengths {
    /// The robot's base, ground truth.
    pub robot: f64,
    /// The robot's base, by wheel odometry.
    pub robot_odometry: f64,
    /// The person.
    pub human: f64,
}

/// Robot-person distance statistics over control ticks, m.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Following {
    /// Mean distance.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Smallest distance.
    pub min: f64,
    /// Time spent closer than 0.8 m, s.
    pub time_under_0_8: f64,
}

/// Camera-frame statistics: ground-truth visibility of the shirt against what the detector (or
/// the oracle) reported, one count per camera frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Vision {
    /// Camera frames taken.
    pub frames: u64,
    /// Frames in which ground truth says the shirt was visible.
    pub visible: u64,
    /// Frames in which a target was detected.
    pub detected: u64,
    /// Frames in which the shirt was visible and a target was detected.
    pub visible_and_detected: u64,
    /// Frames in which a target was detected while the shirt was not visible.
    pub false_positives: u64,
    /// `visible / frames` (0 without frames).
    pub visible_fraction: f64,
    /// `detected / frames` (0 without frames).
    pub detected_fraction: f64,
    /// `visible_and_detected / frames` (0 without frames).
    pub visible_and_detected_fraction: f64,
    /// The detection rate, `visible_and_detected / visible` (absent when the shirt was never
    /// visible).
    pub detected_when_visible: Option<f64>,
    /// Time of the first frame with a detection, s.
    pub first_detection_t: Option<f64>,
}

/// What the follower did, from its events. See the module docs for when a loss opens and
/// closes.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FollowerStats {
    /// Time of the first entry into `Follow`, s (absent when the follower never followed).
    pub first_follow_t: Option<f64>,
    /// Avoidance manoeuvres: entries into `Avoid` from another state.
    pub avoid_count: u32,
    /// Dummy points placed (a re-plan inside one manoeuvre places another).
    pub dummy_points: u32,
    /// Losses opened (closed and unrecovered).
    pub losses: u32,
    /// Length of each closed loss, from its opening to the next entry into `Follow`, s.
    pub reacquire_seconds: Vec<f64>,
    /// The longest of `reacquire_seconds` (absent when no loss closed).
    pub max_reacquire_seconds: Option<f64>,
    /// Length of the loss still open at the end of the run, s (absent when none is open).
    pub unrecovered_loss_seconds: Option<f64>,
    /// The longest loss, closed or open, s: 0 when the follower followed and never lost the
    /// person, absent when it never followed.
    pub max_lost_seconds: Option<f64>,
    /// Every state the controller was in at a control tick or entered by an event, sorted
    /// (a state entered and left within one tick is counted).
    pub entered: BTreeSet<String>,
}

/// What the target tracker did (issue 16), from its events: counts over the run. All zero
/// with the tracker off or the oracle as the vision source (no tracker runs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct TrackerStats {
    /// Tracks started (the first included).
    pub tracks: u32,
    /// Times a new track replaced a lost one: the identity followed changed.
    pub switches: u32,
    /// Tracks lost (coasted past the limit).
    pub losses: u32,
    /// Times a track began to coast (a frame without an admissible blob).
    pub coasts: u32,
    /// Coasts that ended in a match (the same track recovered).
    pub recoveries: u32,
    /// The longest coast that ended in a recovery, s (absent when none did).
    pub max_recovered_after: Option<f64>,
}

/// Everything `metrics.json` holds.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Scene name.
    pub scene: String,
    /// Seed used.
    pub seed: u64,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// True when the run was stopped early (Ctrl-C, SIGTERM).
    pub interrupted: bool,
    /// An error that ended the run early, if any.
    pub error: Option<String>,
    /// Where detections came from: `camera` or `oracle`.
    pub vision_source: String,
    /// GPU adapter used for rendering, if any.
    pub adapter: Option<String>,
    /// Robot contacts.
    pub collisions: Collisions,
    /// Path lengths.
    pub path_lengths: PathLengths,
    /// Final odometry position error against ground truth, m.
    pub odometry_error: f64,
    /// Robot-person distance statistics (absent without a person).
    pub following: Option<Following>,
    /// Final robot-person distance, m.
    pub final_distance: Option<f64>,
    /// Smallest ground-truth gap between the robot and any obstacle, m (absent without obstacles).
    pub min_clearance: Option<f64>,
    /// Time in each controller state, s.
    pub state_seconds: BTreeMap<String, f64>,
    /// Camera-frame statistics.
    pub vision: Vision,
    /// What the follower did: avoidance manoeuvres, losses and reacquisitions.
    pub follower: FollowerStats,
    /// What the target tracker did: tracks, switches, losses, coasts (issue 16).
    pub tracker: TrackerStats,
    /// Wall-clock time of each stage of the tick, in tick order.
    pub stages: Vec<StageReport>,
    /// The judgement against the scene's `expect` section (absent when the scene has none).
    pub verdict: Option<Verdict>,
    /// The field's social and following metrics (issue 16; [`super::social`]); absent when
    /// no control tick had a person.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub social: Option<SocialMetrics>,
}

/// Whether a run met its criteria.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Every criterion held.
    Pass,
    /// At least one criterion failed.
    Fail,
}

impl Outcome {
    /// `pass` or `fail`, as `metrics.json` spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Pass => "pass",
            Outcome::Fail => "fail",
        }
    }
}

/// One failed criterion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// The criterion's name: the `expect` field (`max_collisions`, `min_clearance`,
    /// `final_distance`, `must_enter`, `max_lost_seconds`, `reacquire_within`), or `run_error`
    /// or `interrupted` for a run that did not finish.
    pub criterion: String,
    /// The measured value (`null` when it could not be measured).
    pub value: Value,
    /// The bound, as text: `<= 0`, `>= 0.1`, `[0.7, 1.3]`, the state that must be entered.
    pub bound: String,
    /// Why it failed, in words.
    pub reason: String,
}

/// The judgement of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// `pass` when `failed` is empty.
    pub outcome: Outcome,
    /// The criteria checked, in the order of [`ExpectDef`](crate::scene::ExpectDef)'s fields.
    pub checked: Vec<String>,
    /// The criteria that failed, each with its value and bound.
    pub failed: Vec<Failure>,
}

impl Verdict {
    /// True when the run passed.
    pub fn passed(&self) -> bool {
        self.outcome == Outcome::Pass
    }

    /// The names of the failed criteria, in order, repeated names (one per missing state of
    /// `must_enter`) kept.
    pub fn failed_names(&self) -> Vec<&str> {
        self.failed.iter().map(|f| f.criterion.as_str()).collect()
    }
}
