//! `metrics.schema.json`: every metric of `metrics.json`, each defined once, in [`METRICS`]
//! (the one table: the run folder writes it beside `metrics.json`, the README points at it).
//!
//! A metric's `name` is its dotted path in `metrics.json`: `a.b` is member `b` of object `a`;
//! `a[].b` is member `b` of every element of the array of objects `a`; `a.*` is every member
//! of the map `a` (its keys vary: the controller's state names); an array of numbers or
//! strings is one metric, named by its own path. `optional` metrics may be `null` or absent
//! in a run (their definition says when); the others are in every run.

use serde::Serialize;

/// The file's name, beside `metrics.json`.
pub const SCHEMA_FILE: &str = "metrics.schema.json";

/// The file's format version.
pub const SCHEMA_VERSION: u32 = 1;

/// One metric of `metrics.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct MetricDef {
    /// Its dotted path in `metrics.json` (see the module docs).
    pub name: &'static str,
    /// The JSON type: `number`, `integer`, `bool`, `string`, `numbers` (an array of
    /// numbers), `strings` (an array of strings) or `any`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// The unit (`s`, `m`, `count`, `fraction` for 0..1, `-` for none).
    pub unit: &'static str,
    /// May be `null` or absent in a run.
    pub optional: bool,
    /// What it measures, and how.
    pub definition: &'static str,
    /// Where the definition comes from: a paper or benchmark, or `followbot`.
    pub source: &'static str,
}

const fn m(
    name: &'static str,
    kind: &'static str,
    unit: &'static str,
    optional: bool,
    definition: &'static str,
    source: &'static str,
) -> MetricDef {
    MetricDef {
        name,
        kind,
        unit,
        optional,
        definition,
        source,
    }
}

const FB: &str = "followbot";
const FB2: &str = "FollowBench 2.0 (Follow-Bench, Ye et al. 2025)";
const HUNAV: &str = "HuNavSim (Perez-Higueras et al. 2023)";

/// Every metric of `metrics.json`, in the file's order.
#[rustfmt::skip]
pub const METRICS: &[MetricDef] = &[
    m("scene", "string", "-", false, "The scene's name.", FB),
    m("seed", "integer", "-", false, "The seed the run used (sim.seed or --seed).", FB),
    m("sim_seconds", "number", "s", false, "Simulated time at the end of the run.", FB),
    m("wall_seconds", "number", "s", false, "Wall-clock time of the run (a timing: differs from run to run).", FB),
    m("real_time_factor", "number", "-", false, "Simulated seconds per wall-clock second (a timing).", FB),
    m("steps", "integer", "count", false, "Physics steps taken.", FB),
    m("interrupted", "bool", "-", false, "The run was stopped early by Ctrl-C or SIGTERM.", FB),
    m("error", "string", "-", true, "The error that ended the run early, or a file that failed to close; null when none.", FB),
    m("vision_source", "string", "-", false, "Where detections came from: camera or oracle.", FB),
    m("adapter", "string", "-", true, "The GPU adapter that rendered; null when the run rendered nothing.", FB),
    m("collisions.obstacles", "integer", "count", false, "Touches begun between the robot and an obstacle (a gap of at most 1 mm begins one; it ends past 1 cm).", FB),
    m("collisions.human", "integer", "count", false, "Touches begun between the robot and the person.", FB),
    m("collisions.bystanders", "integer", "count", true, "Touches begun between the robot and bystanders; absent when none.", FB),
    m("collisions.robot_on_person", "integer", "count", true, "Touches with any person where the robot's speed toward the person was the larger as the touch began, along the contact normal (the chassis' motion before the step, at the contact point: a corner swept round by a turn counts); the robot moved into them; absent when none.", "SEAN (Tsoi et al.): robot-on-person collisions"),
    m("collisions.person_on_robot", "integer", "count", true, "Touches with any person where the person's wanted speed toward the robot, along the contact normal, was the larger as the touch began (they walked into it); absent when none.", "SEAN (Tsoi et al.): person-on-robot collisions"),
    m("tracker.tracks", "integer", "count", false, "Target tracks started (the first included); 0 when no tracker ran (oracle, or the tracker off).", FB),
    m("tracker.switches", "integer", "count", false, "Times a new track replaced a lost one: the identity the detector follows changed.", FB),
    m("tracker.losses", "integer", "count", false, "Tracks lost: coasted past vision.tracker's limit.", FB),
    m("tracker.coasts", "integer", "count", false, "Times the track began to coast (a frame without an admissible blob).", FB),
    m("tracker.recoveries", "integer", "count", false, "Coasts that ended in a match with the same track.", FB),
    m("tracker.max_recovered_after", "number", "s", true, "The longest coast that ended in a recovery; null when none did.", FB),
    m("path_lengths.robot", "number", "m", false, "Length of the robot's ground-truth path, summed over control ticks.", FB),
    m("path_lengths.robot_odometry", "number", "m", false, "Distance the wheel odometry travelled.", FB),
    m("path_lengths.human", "number", "m", false, "Distance the person walked.", FB),
    m("odometry_error", "number", "m", false, "Distance between the odometry's final position (in the world) and the ground truth.", FB),
    m("following.mean", "number", "m", true, "Mean robot-person centre distance over control ticks; following is null without a person.", FB),
    m("following.std", "number", "m", true, "Standard deviation of that distance.", FB),
    m("following.min", "number", "m", true, "Smallest robot-person centre distance.", FB),
    m("following.time_under_0_8", "number", "s", true, "Time with the person closer than 0.8 m (centre distance).", FB),
    m("final_distance", "number", "m", true, "Robot-person centre distance at the last control tick; null without a person.", FB),
    m("min_clearance", "number", "m", true, "Smallest ground-truth gap between the chassis and any obstacle; null without obstacles.", FB),
    m("state_seconds.*", "number", "s", false, "Time the controller spent in each state (keys: its state names), summed over control ticks.", FB),
    m("vision.frames", "integer", "count", false, "Camera frames taken.", FB),
    m("vision.visible", "integer", "count", false, "Frames in which ground truth has the shirt visible (in view, not hidden).", FB),
    m("vision.detected", "integer", "count", false, "Frames with a detection (the detector's, or the oracle's).", FB),
    m("vision.visible_and_detected", "integer", "count", false, "Frames with the shirt visible and a detection.", FB),
    m("vision.false_positives", "integer", "count", false, "Frames with a detection while the shirt was not visible.", FB),
    m("vision.visible_fraction", "number", "fraction", false, "visible / frames (0 without frames).", FB),
    m("vision.detected_fraction", "number", "fraction", false, "detected / frames (0 without frames).", FB),
    m("vision.visible_and_detected_fraction", "number", "fraction", false, "visible_and_detected / frames (0 without frames).", FB),
    m("vision.detected_when_visible", "number", "fraction", true, "The detection rate, visible_and_detected / visible; null when the shirt was never visible.", FB),
    m("vision.first_detection_t", "number", "s", true, "Capture time of the first frame with a detection; null without one.", FB),
    m("follower.first_follow_t", "number", "s", true, "Time of the first entry into Follow; null when the follower never followed.", FB),
    m("follower.avoid_count", "integer", "count", false, "Avoidance manoeuvres: entries into Avoid from another state.", FB),
    m("follower.dummy_points", "integer", "count", false, "Dummy points placed (a re-plan within one manoeuvre places another).", "the paper; followbot"),
    m("follower.losses", "integer", "count", false, "Losses opened: entries into Reacquire or Search after the first Follow, while no loss was open.", FB),
    m("follower.reacquire_seconds", "numbers", "s", false, "Length of each closed loss, from its opening to the next entry into Follow.", FB),
    m("follower.max_reacquire_seconds", "number", "s", true, "The longest closed loss; null when none closed.", FB),
    m("follower.unrecovered_loss_seconds", "number", "s", true, "Length of the loss still open at the end of the run; null when none is open.", FB),
    m("follower.max_lost_seconds", "number", "s", true, "The longest loss, closed or open: 0 when the follower followed and never lost the person, null when it never followed.", FB),
    m("follower.entered", "strings", "-", false, "Every state the controller was in at a control tick or entered by an event, sorted.", FB),
    m("stages[].stage", "string", "-", false, "A stage of the tick (physics, laser, render, readback, detect, control, record), in tick order (a timing).", FB),
    m("stages[].calls", "integer", "count", false, "Times the stage ran.", FB),
    m("stages[].median_us", "number", "us", true, "Median wall-clock time per call, within 0.9 % (log-spaced bins); null when it never ran.", FB),
    m("stages[].mean_us", "number", "us", true, "Mean wall-clock time per call; null when it never ran.", FB),
    m("stages[].total_s", "number", "s", false, "Total wall-clock time of the stage.", FB),
    m("verdict.outcome", "string", "-", true, "pass or fail against the scene's expect section; verdict is null when the scene has none.", FB),
    m("verdict.checked", "strings", "-", true, "The criteria checked, in the order of the expect section's fields.", FB),
    m("verdict.failed[].criterion", "string", "-", true, "A failed criterion: an expect field, run_error or interrupted.", FB),
    m("verdict.failed[].value", "any", "-", true, "The measured value of that criterion (null when it could not be measured).", FB),
    m("verdict.failed[].bound", "string", "-", true, "The bound, as text (<= 0, >= 0.1, [0.7, 1.3], a state name).", FB),
    m("verdict.failed[].reason", "string", "-", true, "Why it failed, in words.", FB),
    // issue 16: the field's metrics (output::social); social is absent without a person
    m("social.identity_switches", "integer", "count", true, "Changes of the followed person (the ground-truth id the robot's detection lies on) between two different ids; ticks following no one are skipped (A, none, B is one switch; A, none, A is none).", FB2),
    m("social.wrong_person_seconds", "number", "s", true, "Time following a person other than the target: ticks whose followed id is not the target's, times the control period. Absent without a target.", FB2),
    m("social.min_bystander_distance", "number", "m", true, "Smallest surface distance to any bystander: centre distance less the robot's radius (the circle round its base holding chassis and wheels) less the person's radius; negative when the circles overlap. Absent without bystanders.", FB2),
    m("social.bystander_private_seconds", "number", "s", true, "Time with some bystander in their private zone: surface distance under 0.45 m.", FB2),
    m("social.target_personal_seconds", "number", "s", true, "Time with the target in their personal zone: surface distance in [0.45, 1.2) m. Absent without a target.", FB2),
    m("social.proxemics.intimate", "number", "fraction", true, "Share of the time with a person in the scene during which the nearest person (target or bystander, by surface distance) was under 0.45 m.", HUNAV),
    m("social.proxemics.personal", "number", "fraction", true, "The same share with the nearest person at 0.45 to under 1.2 m.", HUNAV),
    m("social.proxemics.social", "number", "fraction", true, "The same share with the nearest person at 1.2 to under 3.6 m.", HUNAV),
    m("social.proxemics.public", "number", "fraction", true, "The same share with the nearest person at 3.6 m or more (the four add up to 1).", HUNAV),
    m("social.target_loss_seconds", "number", "s", true, "Time with the target lost: centre distance over 3.0 m. Absent without a target.", FB2),
    m("social.longest_target_loss_seconds", "number", "s", true, "The longest stretch of consecutive ticks with the target lost. Absent without a target.", FB2),
    m("social.long_term_loss", "bool", "-", true, "A stretch of target loss longer than 10 s (by more than 1 ns: 300 ticks of 1/30 s are not). Absent without a target.", FB2),
    m("social.task_success", "bool", "-", true, "No contact at any control tick (a touch begun since the previous tick), no long-term loss, and a final centre distance (at the last tick with the target) of at most 3 m. Absent without a target.", FB2),
    m("social.visibility_ratio", "number", "fraction", true, "Target visibility ratio: ticks whose latest camera frame had the target's shirt visible (ground truth) over ticks with a frame; each frame is the latest for the same number of ticks, so this is visible frames over frames. Absent without a target or a frame.", FB2),
    m("social.max_unseen_seconds", "number", "s", true, "The longest stretch of ticks without the robot's detection on the target, after its first detection. Absent without a target or a detection.", FB2),
    m("social.search_success", "bool", "-", true, "The target was detected at some tick and never went undetected for more than 5 s after that; false when it was never detected. Absent without a target.", FB2),
    m("social.first_sight_t", "number", "s", true, "Time of the first tick whose latest frame had the target's shirt visible (ground truth): Habitat's first sight. Absent when it never was.", "Habitat 3.0 (Puig et al. 2023)"),
    m("social.following_ratio", "number", "fraction", true, "Ticks from first sight on with the target at 1 to 2 m (centre distance, both ends in) over ticks from first sight on, its own tick included. Absent without a first sight.", "Habitat 3.0 (Puig et al. 2023)"),
    m("social.jerk_rms", "number", "m/s^3", true, "Root mean square of |j| over every four consecutive control ticks, j = (p3 - 3 p2 + 3 p1 - p0) / dt^3, the third difference of the robot's ground-truth position p (x, y) at the control period dt. Absent with fewer than four ticks.", "followbot (the smoothness measure of social-navigation benchmarks)"),
    m("social.path_irregularity", "number", "rad/m", true, "Over consecutive ticks that both have the target: the robot's summed absolute heading change, less the summed absolute change of the direction of the robot-to-target line (the turning that facing the target along the direct line needs), clamped at 0, over the robot's path length over those ticks. Absent without a target or a path.", "SocNavBench (Biswas et al. 2022)"),
];

/// The file's contents.
#[derive(Serialize)]
struct SchemaFile {
    title: &'static str,
    version: u32,
    naming: &'static str,
    metrics: &'static [MetricDef],
}

/// The bytes of `metrics.schema.json`: pretty JSON and a newline, the same every run.
pub fn schema_json() -> Vec<u8> {
    let file = SchemaFile {
        title: "followbot metrics.json",
        version: SCHEMA_VERSION,
        naming: "name is the dotted path in metrics.json: a.b member b of object a; a[].b member \
                 b of each element of array a; a.* every member of map a; optional: may be \
                 null or absent",
        metrics: METRICS,
    };
    // Serializing plain strings, numbers and bools cannot fail.
    let mut out = serde_json::to_vec_pretty(&file).unwrap_or_default();
    out.push(b'\n');
    out
}

/// The table's entry for a leaf path of `metrics.json` (`a.b`, `a[].b`, map keys matched by
/// `*`), if any.
pub fn lookup(path: &str) -> Option<&'static MetricDef> {
    METRICS.iter().find(|d| matches(d.name, path))
}

/// True when `path` is `name`, segment by segment, a `*` segment of `name` matching any one.
pub fn matches(name: &str, path: &str) -> bool {
    let (mut a, mut b) = (name.split('.'), path.split('.'));
    loop {
        match (a.next(), b.next()) {
            (None, None) => return true,
            (Some(x), Some(y)) if x == "*" || x == y => {}
            _ => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_metric_is_defined_once_and_completely() {
        let mut names: Vec<&str> = METRICS.iter().map(|d| d.name).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n, "a name defined twice");
        for d in METRICS {
            assert!(!d.unit.is_empty() && !d.source.is_empty(), "{}", d.name);
            assert!(d.definition.ends_with('.'), "{}: a sentence", d.name);
            assert!(
                [
                    "number", "integer", "bool", "string", "numbers", "strings", "any"
                ]
                .contains(&d.kind),
                "{}: {}",
                d.name,
                d.kind
            );
        }
    }

    #[test]
    fn paths_match_by_segment_and_wildcard() {
        assert!(matches("state_seconds.*", "state_seconds.Follow"));
        assert!(!matches("state_seconds.*", "state_seconds"));
        assert!(!matches("state_seconds.*", "state_seconds.a.b"));
        assert!(matches("stages[].calls", "stages[].calls"));
        assert!(!matches("following.mean", "following.min"));
        assert_eq!(lookup("vision.frames").map(|d| d.unit), Some("count"));
        assert_eq!(lookup("nothing"), None);
    }

    #[test]
    fn the_file_is_json_with_every_metric() {
        let v: serde_json::Value = serde_json::from_slice(&schema_json()).expect("JSON");
        let list = v["metrics"].as_array().expect("a list");
        assert_eq!(list.len(), METRICS.len());
        assert_eq!(list[0]["name"], "scene");
        assert_eq!(list[0]["type"], "string");
        assert_eq!(schema_json(), schema_json());
    }
}
