//! A potential field (Khatib 1985) over one laser scan: the goal attracts, the scan's returns
//! repel; a pure function from the points, the goal and a little memory to a direction.
//!
//! - Attraction: the unit vector toward the goal.
//! - Repulsion: each return at clearance rho from the robot's footprint (the distance to its
//!   rectangle, not to its centre), closer than the influence distance rho_0, pushes along the
//!   footprint's outward normal at the point nearest it with `((rho_0 - rho) / rho_0)^2`
//!   (0 at rho_0, 1 at contact), times `repulsion` and the ray's angular spacing (so that the
//!   sum is an integral over bearing and does not depend on how many rays the laser has).
//!   This is a bounded profile, not Khatib's `(1 / rho - 1 / rho_0) / rho^2`, which diverges
//!   at contact: a diverging push from a wall alongside makes the robot weave in a corridor,
//!   and contact is the safety layer's to prevent.
//! - Local minima (the usual guard): a net force weaker than `minimum_force`, pointing more
//!   than 120 degrees from the goal, or (with the straight way to the goal blocked) a
//!   repulsion within 45 degrees of straight against the goal means the field has trapped the
//!   robot or soon will (a wall square across the way, a post on the goal line, a concave
//!   corner). The robot then follows the obstacle's edge: the
//!   repulsion turned 90 degrees toward the goal's side, the side kept until the straight way
//!   to the goal is free again.

use super::safety::Footprint;
use crate::scene::PfDef;

/// What the field remembers: the side it follows an edge on while escaping a minimum.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PfMemory {
    /// The sign of the 90-degree turn from the repulsion to the edge followed (+1: counter-
    /// clockwise), kept while escaping.
    pub escape: Option<f64>,
}

/// The field's verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PfSteer {
    /// Direction to steer, robot frame, rad.
    pub heading: f64,
    /// The net force (attraction 1), robot frame.
    pub force: (f64, f64),
    /// Following an edge out of a local minimum.
    pub escaping: bool,
}

/// The outward normal of `fp` at its point nearest (x, y), and the distance to it (0 inside).
fn clearance(fp: &Footprint, x: f64, y: f64) -> (f64, (f64, f64)) {
    let cx = x.clamp(fp.back, fp.front);
    let cy = y.clamp(-fp.half_width, fp.half_width);
    let (dx, dy) = (x - cx, y - cy);
    let d = dx.hypot(dy);
    if d > 1e-9 {
        (d, (dx / d, dy / d))
    } else {
        let n = x.hypot(y).max(1e-9);
        (0.0, (x / n, y / n))
    }
}

/// The direction the field gives. `points` are the obstacles' returns (robot frame, the
/// person's taken out), `spacing` the scan's angular spacing (rad), `goal` the goal (robot
/// frame), `goal_free`: whether the straight way to the goal is free (ends an escape).
pub fn steer(
    points: &[(f64, f64)],
    spacing: f64,
    goal: (f64, f64),
    goal_free: bool,
    fp: &Footprint,
    def: &PfDef,
    memory: &mut PfMemory,
) -> PfSteer {
    let gd = goal.0.hypot(goal.1);
    let att = if gd > 1e-9 {
        (goal.0 / gd, goal.1 / gd)
    } else {
        (1.0, 0.0)
    };
    let rho0 = def.influence.max(1e-3);
    let spacing = if spacing.is_finite() && spacing > 0.0 {
        spacing
    } else {
        1f64.to_radians()
    };
    let (mut rx, mut ry) = (0.0, 0.0);
    for &(x, y) in points {
        let (rho, n) = clearance(fp, x, y);
        if rho.is_nan() || rho >= rho0 {
            continue;
        }
        let g = ((rho0 - rho) / rho0).powi(2) * def.repulsion * spacing;
        // the point pushes the robot away: against the outward normal toward it
        rx -= g * n.0;
        ry -= g * n.1;
    }
    let (fx, fy) = (att.0 + rx, att.1 + ry);
    let f = fx.hypot(fy);
    let off = if f > 1e-9 {
        ((fx * att.0 + fy * att.1) / f).clamp(-1.0, 1.0).acos()
    } else {
        std::f64::consts::PI
    };
    // trapped: a weak net force, one turned far from the goal, or, with the way to the goal
    // blocked, a repulsion straight against it (an obstacle on the goal line pushes the robot
    // back along the line and never aside)
    let r = rx.hypot(ry);
    let against = r > 1e-9 && (rx * att.0 + ry * att.1) / r < -45f64.to_radians().cos();
    let trapped = f < def.minimum_force || off > 120f64.to_radians() || (!goal_free && against);
    if goal_free {
        memory.escape = None;
    } else if trapped && memory.escape.is_none() && (rx, ry) != (0.0, 0.0) {
        // keep the obstacle on the side away from the goal: turn toward the goal's side
        let cross = rx * att.1 - ry * att.0;
        memory.escape = Some(if cross >= 0.0 { 1.0 } else { -1.0 });
    }
    if let Some(side) = memory.escape {
        if r > 1e-9 {
            // the repulsion turned 90 degrees: along the obstacle's edge
            let (ex, ey) = (-side * ry / r, side * rx / r);
            // with a little attraction, so that the robot leaves the edge once past it
            let (hx, hy) = (ex + 0.3 * att.0, ey + 0.3 * att.1);
            return PfSteer {
                heading: hy.atan2(hx),
                force: (fx, fy),
                escaping: true,
            };
        }
        memory.escape = None;
    }
    PfSteer {
        heading: fy.atan2(fx),
        force: (fx, fy),
        escaping: false,
    }
}

#[cfg(test)]
#[path = "potential_tests.rs"]
mod tests;
