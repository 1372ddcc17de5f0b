//! The follower's avoidance strategy and the safety layer under it (issue 17): plain data with
//! documented defaults, built into `control::vfh`, `control::potential` and `control::safety`.

use serde::{Deserialize, Serialize};

/// How the follower goes round an obstacle in its way. Default: the paper's dummy point.
///
/// In a scene: `avoidance: DummyPoint`, `avoidance: Vfh()` (VFH+ with its defaults) or
/// `avoidance: PotentialField(influence: 0.8)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum AvoidanceDef {
    /// The paper's dummy point (Fig. 4): a point past the obstacle's edge nearer the target,
    /// driven to in a straight line; the reference.
    #[default]
    DummyPoint,
    /// VFH+ (Ulrich and Borenstein 1998): a polar histogram of the scan, obstacles enlarged by
    /// the robot's half-width and a safety distance, masked by the turning radius; the free
    /// valley nearest the target, the current heading and the previous choice is steered for.
    Vfh(VfhDef),
    /// A potential field (Khatib 1985): the goal attracts, every laser return within the
    /// influence distance repels; a wall-following escape guards against local minima.
    PotentialField(PfDef),
}

impl AvoidanceDef {
    /// The short name `followbot compare` uses: `dummy`, `vfh` or `pf`.
    pub fn short_name(&self) -> &'static str {
        match self {
            AvoidanceDef::DummyPoint => "dummy",
            AvoidanceDef::Vfh(_) => "vfh",
            AvoidanceDef::PotentialField(_) => "pf",
        }
    }

    /// The strategy a short name means, with its default parameters.
    pub fn from_short_name(name: &str) -> Option<AvoidanceDef> {
        match name {
            "dummy" => Some(AvoidanceDef::DummyPoint),
            "vfh" => Some(AvoidanceDef::Vfh(VfhDef::default())),
            "pf" => Some(AvoidanceDef::PotentialField(PfDef::default())),
            _ => None,
        }
    }
}

/// VFH+ parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VfhDef {
    /// Width of one histogram sector, degrees. Default 5 (the paper's alpha).
    pub sector_deg: f64,
    /// Returns farther than this from the robot are not in the histogram, m (the active
    /// window). Default 2.0.
    pub window: f64,
    /// Added to half the robot's width when obstacles are enlarged, m. Default 0.05 (the
    /// safety layer's margin).
    pub safety_distance: f64,
    /// A sector is blocked when an enlarged return in it is nearer than this, m (the high
    /// threshold, as a distance: the magnitude a - b d^2 falls with distance). Default 0.9.
    pub block_distance: f64,
    /// A blocked sector frees only when no enlarged return in it is nearer than this, m (the
    /// low threshold; between the two the previous binary histogram holds); at least
    /// `block_distance`. Default 1.0.
    pub free_distance: f64,
    /// Valleys wider than this many sectors are wide: candidates at their edges (this many
    /// sectors in, halved) and at the target if inside. Default 8 (40 degrees).
    pub wide_valley: u32,
    /// Cost weight of the angle to the target direction (mu1). Default 5.
    pub target_weight: f64,
    /// Cost weight of the angle to the current heading (mu2). Default 2.
    pub heading_weight: f64,
    /// Cost weight of the angle to the previous choice (mu3). Default 2.
    pub previous_weight: f64,
}

impl Default for VfhDef {
    fn default() -> Self {
        Self {
            sector_deg: 5.0,
            window: 2.0,
            safety_distance: 0.05,
            block_distance: 0.9,
            free_distance: 1.0,
            wide_valley: 8,
            target_weight: 5.0,
            heading_weight: 2.0,
            previous_weight: 2.0,
        }
    }
}

/// Potential-field parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PfDef {
    /// Returns repel within this clearance from the robot's side (distance minus half its
    /// width), m (Khatib's rho_0). Default 0.6.
    pub influence: f64,
    /// Strength of the repulsion relative to the attraction (a unit vector toward the goal):
    /// the push of an obstacle at contact filling one radian of the view. Default 0.6.
    pub repulsion: f64,
    /// A net force under this fraction of the attraction, or pointing more than 120 degrees
    /// from the goal, is a local minimum: the robot follows the obstacle's edge (the
    /// repulsion turned 90 degrees, toward the goal's side) until the way to the goal is
    /// free. Default 0.2.
    pub minimum_force: f64,
}

impl Default for PfDef {
    fn default() -> Self {
        Self {
            influence: 0.6,
            repulsion: 0.6,
            minimum_force: 0.2,
        }
    }
}

/// The safety layer under every strategy: the chassis never touches what the laser sees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyDef {
    /// Off: only the strategy's own checks and the hard stop. Default true.
    pub enabled: bool,
    /// Braking deceleration assumed for the stopping distance, m/s^2. Default 1.0 (the
    /// follower's `max_accel`).
    pub decel: f64,
    /// Time from a command to braking (a control tick and the ramp), s. Default 0.1.
    pub latency: f64,
    /// The footprint is swept along the commanded arc for this long (and at least the
    /// stopping distance), s. Default 1.0.
    pub horizon: f64,
    /// The footprint is grown by this on every side for the sweep, m. Default 0.05.
    pub margin: f64,
    /// Speed falls in proportion to the free length along the arc under this, m. Default 0.8.
    pub slow_distance: f64,
    /// When the tracked person is nearer than this (the follower's distance D, laser to the
    /// shirt's surface), the robot backs off if the way behind is known to be clear, m.
    /// Default 0.55.
    pub back_off_distance: f64,
    /// Speed of backing off, m/s. Default 0.3.
    pub back_speed: f64,
    /// A person nearer than this (D, m) who walks toward the robot faster than
    /// `yield_speed` is not driven at: the robot stands. Default 5.0 (the laser's range).
    pub yield_distance: f64,
    /// Closing speed of the person's own walk above which the robot yields, m/s. Default 0.3.
    pub yield_speed: f64,
    /// Walkers the laser sees are swept against where they will be this far ahead as well as
    /// where they are, s (their pace read from the last scans; 0: where they are only).
    /// Default 0.
    pub walker_lead: f64,
}

impl Default for SafetyDef {
    fn default() -> Self {
        Self {
            enabled: true,
            decel: 1.0,
            latency: 0.1,
            horizon: 1.0,
            margin: 0.05,
            slow_distance: 0.8,
            back_off_distance: 0.55,
            back_speed: 0.3,
            yield_distance: 5.0,
            yield_speed: 0.3,
            walker_lead: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load_str;
    use std::path::Path;

    fn follower(text: &str) -> crate::Result<crate::scene::FollowerDef> {
        let scene = format!("(name: \"a\", follower: ({text}))");
        load_str(&scene, Path::new("a.ron")).map(|s| s.follower)
    }

    #[test]
    fn strategies_parse_with_defaults_and_the_dummy_point_stays_the_default() {
        let f = follower("").expect("empty follower");
        assert_eq!(f.avoidance, AvoidanceDef::DummyPoint);
        assert_eq!(f.safety, SafetyDef::default());
        let f = follower("avoidance: Vfh()").expect("VFH+ defaults");
        assert_eq!(f.avoidance, AvoidanceDef::Vfh(VfhDef::default()));
        let f = follower("avoidance: PotentialField(influence: 0.5)").expect("one field set");
        let AvoidanceDef::PotentialField(p) = f.avoidance else {
            panic!("{:?}", f.avoidance)
        };
        assert_eq!(
            (p.influence, p.repulsion),
            (0.5, PfDef::default().repulsion)
        );
        let f = follower("safety: (enabled: false)").expect("safety off");
        assert!(!f.safety.enabled);
    }

    #[test]
    fn bad_values_name_the_field_and_the_place() {
        let e = follower("avoidance: Vfh(block_distance: 1.2, free_distance: 1.0)")
            .expect_err("free under block");
        let msg = e.to_string();
        assert!(
            msg.contains("follower.avoidance.free_distance must be >= follower.avoidance.block_distance = 1.2, got 1"),
            "{msg}"
        );
        assert!(msg.starts_with("a.ron:1:"), "{msg}");
        let e = follower("safety: (decel: -1.0)").expect_err("negative braking");
        assert!(
            e.to_string().contains("follower.safety.decel must be > 0"),
            "{e}"
        );
        let e = follower("avoidance: Vfh(sectors: 3)").expect_err("unknown field");
        assert!(e.to_string().contains("sectors"), "{e}");
    }
}
