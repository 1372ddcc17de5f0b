//! What counts as a touch between the robot and another body (issue 14).
//!
//! rapier keeps contacts out to its prediction distance (a few centimetres) and hands them to
//! its solver: `has_any_active_contact` is true for a robot standing 2 cm from a box. The
//! distances stored in the contact manifolds are no better (rapier recycles manifolds while
//! the bodies move little: they read 6 mm for a chassis pressed against a box), and a pair
//! at zero distance can be inactive for a step. So for each pair of the broad phase the exact
//! distance between the two shapes is computed, and the pair touches when it is at most
//! [`TOUCH_DISTANCE`]; it lasts until the gap passes [`RELEASE_DISTANCE`].

use rapier3d::prelude::*;

/// Largest gap between two surfaces at which a touch begins, m.
pub const TOUCH_DISTANCE: Real = 1e-3;
/// Gap past which a touch ends, m: a robot resting against a box rocks by a millimetre or
/// two as it settles (measured), which is not a new touch.
pub const RELEASE_DISTANCE: Real = 1e-2;

/// True when the two colliders of `pair` (a pair of rapier's broad phase: their bounding
/// boxes, loosened by the prediction distance, overlap) are at most [`TOUCH_DISTANCE`] apart
/// or overlap, or at most [`RELEASE_DISTANCE`] when they were touching (`was`). Pairs with
/// `floor` are never touches (the wheels stand on it).
pub fn touches(
    colliders: &ColliderSet,
    pair: &ContactPair,
    floor: ColliderHandle,
    was: bool,
) -> bool {
    if pair.collider1 == floor || pair.collider2 == floor {
        return false;
    }
    let (Some(a), Some(b)) = (colliders.get(pair.collider1), colliders.get(pair.collider2)) else {
        return false;
    };
    match rapier3d::parry::query::distance(a.position(), a.shape(), b.position(), b.shape()) {
        Ok(d) => {
            d.distance
                <= if was {
                    RELEASE_DISTANCE
                } else {
                    TOUCH_DISTANCE
                }
        }
        // A pair of shapes parry cannot measure: trust rapier.
        Err(_) => pair.has_any_active_contact(),
    }
}

/// The obstacles the robot's parts are within [`TOUCH_DISTANCE`] of, by exact distance,
/// sorted as `World` keeps them: what the robot touches as it is built. Those touches did not
/// begin during the run and are not counted; leaving and touching again is.
pub fn touching_at_start(
    colliders: &ColliderSet,
    robot: &[ColliderHandle],
    obstacles: &[ColliderHandle],
) -> Vec<ColliderHandle> {
    let mut out = Vec::new();
    for &part in robot {
        let Some(a) = colliders.get(part) else {
            continue;
        };
        let box_a = a.compute_aabb().loosened(TOUCH_DISTANCE);
        for &o in obstacles {
            let Some(b) = colliders.get(o) else { continue };
            if !box_a.intersects(&b.compute_aabb()) {
                continue;
            }
            let d =
                rapier3d::parry::query::distance(a.position(), a.shape(), b.position(), b.shape());
            if d.is_ok_and(|d| d.distance <= TOUCH_DISTANCE) {
                out.push(o);
            }
        }
    }
    out.sort_unstable_by_key(|h| h.into_raw_parts());
    out.dedup();
    out
}
