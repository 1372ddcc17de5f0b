//! The target tracker's tunables (issue 16): plain data with documented defaults, built into
//! `vision::track::Tracker`. In a scene: `vision: (tracker: (coast: 1.5))`, or
//! `vision: (tracker: (enabled: false))` for the old rule (the blob nearest the previous
//! target's centroid in the image).

use serde::{Deserialize, Serialize};

/// How the detector keeps the target's identity among red blobs: a single-target track in the
/// odometry frame with a constant-velocity (alpha-beta) motion model, gated association and
/// coasting through short occlusions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerDef {
    /// Track the target; `false` keeps the old image-space rule. Default true.
    pub enabled: bool,
    /// Position gate right after a match, m: a blob farther than this from the prediction is
    /// not the target. Default 0.3: above the jump of the position when the shirt is partly
    /// hidden (its centroid moves sideways by up to half a body radius, its median depth by
    /// about as much, together some 0.2 m), and under the 0.5 m by which a look-alike passes
    /// the target at its closest, so that it is refused while the gate grows.
    pub gate: f64,
    /// Growth of the gate with the time since the last match, m/s. Default 0.5: a walker
    /// who changes speed by half a normal walking pace while hidden is still found, while the
    /// gate of a 1 s occlusion (0.8 m) stays well under the 1.5 m or more between a person
    /// walking past behind an obstacle and that obstacle.
    pub gate_speed: f64,
    /// Widening of the gate across the line of sight, m per m of range (rad). Default 0.1:
    /// wheel odometry's yaw wanders from the body's by up to 0.06 rad from one camera frame
    /// to the next while the robot turns (the shipped scenes, 1/15 s apart) and by some 0.1
    /// rad over a few frames, which moves a target 4 m away sideways by 0.4 m in the odometry
    /// frame. A look-alike crossing between the robot and the target is apart from it along
    /// the line of sight, where the gate stays `gate`.
    pub gate_bearing: f64,
    /// Longest coast, s: a track without an admissible blob for longer is lost, and the next
    /// frame with a blob starts a new one on the largest blob. Default 1.5: a person walking
    /// 1 m/s behind a 0.5 m occluder 2 m from the camera is hidden for well under a second.
    pub coast: f64,
    /// Weight of a new position in the track, 0 < alpha <= 1. Default 0.5: a person's
    /// position moves by centimetres a frame, the range's noise by about as much.
    pub alpha: f64,
    /// Weight of the residual in the velocity, 0 <= beta <= alpha (a residual r over a frame
    /// interval dt adds beta r / dt). Default 0.1: the velocity settles over about ten frames
    /// (0.7 s at 15 Hz), long enough to smooth the range's noise.
    pub beta: f64,
    /// The speed the track's velocity is clamped to, m/s. Default 2.5: above the paper's
    /// fastest person (2 m/s), so that a noisy step cannot throw the prediction far.
    pub max_speed: f64,
    /// Largest ratio of a blob's physical width to the track's (> 1); a narrower blob is
    /// admissible (a target partly hidden looks narrower), at a cost. Default 2.0: the width
    /// of one person moves by some 10 % (range noise), while a blob merged with a look-alike
    /// beside it is at least twice as wide.
    pub size_ratio: f64,
    /// Largest distance between a blob's mean colour and the track's, sRGB units (0 to 255 a
    /// channel, Euclidean over R, G, B). Default 60: the same shirt under the scene's light
    /// moves by a few tens (shading as the person turns); a red of another shade is refused.
    pub color_tolerance: f64,
    /// Weight, in the association cost, of the size term `|ln(width ratio)| / ln(size_ratio)`
    /// (at most 1),
    /// beside the position term `error / gate` (1 at the gate's edge). Default 0.2: look-
    /// alikes have the same size and colour, so position must decide.
    pub size_weight: f64,
    /// Weight of the colour term `colour distance / color_tolerance`. Default 0.2 (as
    /// `size_weight`).
    pub color_weight: f64,
}

impl Default for TrackerDef {
    fn default() -> Self {
        Self {
            enabled: true,
            gate: 0.3,
            gate_speed: 0.5,
            gate_bearing: 0.1,
            coast: 1.5,
            alpha: 0.5,
            beta: 0.1,
            max_speed: 2.5,
            size_ratio: 2.0,
            color_tolerance: 60.0,
            size_weight: 0.2,
            color_weight: 0.2,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    fn err(text: &str) -> String {
        crate::scene::load_str(text, Path::new("t.ron"))
            .expect_err(text)
            .to_string()
    }

    #[test]
    fn defaults_are_on_and_a_field_can_be_set_alone() {
        let s = crate::scene::load_str(
            "(name: \"d\", vision: (tracker: (coast: 2.0)))",
            Path::new("t.ron"),
        )
        .expect("scene");
        let t = &s.vision.tracker;
        assert!(t.enabled);
        assert_eq!(t.coast, 2.0);
        assert_eq!(t.gate, super::TrackerDef::default().gate);
    }

    #[test]
    fn ranges_are_checked_with_the_field_path_and_place() {
        let e = err("(name: \"d\", vision: (tracker: (gate: -0.1)))");
        assert!(
            e.contains("t.ron:1:") && e.contains("vision.tracker.gate must be > 0, got -0.1"),
            "{e}"
        );
        let e = err("(name: \"d\", vision: (tracker: (alpha: 0.2, beta: 0.5)))");
        assert!(
            e.contains("vision.tracker.beta must be <= vision.tracker.alpha = 0.2"),
            "{e}"
        );
        let e = err("(name: \"d\", vision: (tracker: (size_ratio: 1.0)))");
        assert!(e.contains("vision.tracker.size_ratio must be > 1"), "{e}");
        let e = err("(name: \"d\", vision: (tracker: (coast: NaN)))");
        assert!(
            e.contains("vision.tracker.coast must be a finite number"),
            "{e}"
        );
        let e = err("(name: \"d\", vision: (tracker: (gait: 1.0)))");
        assert!(e.contains("gait"), "{e}");
    }
}
