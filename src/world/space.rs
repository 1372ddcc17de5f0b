//! The world as its queries see it: a copy of every collider, with the same handles, and a
//! bounding-box tree of its own over them.
//!
//! Rapier's step keeps a broad phase over every collider it holds, and a crowd's walkers moved
//! its leaves, refitted its tree and went through its pair search at every step, for people
//! who can only ever touch the robot. So rapier holds the people near the robot only (the
//! others' colliders are disabled there and stand where they were last near it), and the
//! sensors, the ground truth and the walkers' own sweeps ask this copy instead: every person
//! where they stand, the robot's parts where rapier's last step left them, the obstacles and the
//! floor. Its tree is kept by hand: a moved collider gets a new, looser leaf only once it leaves
//! the one it has (the tree's boxes grow to take it in), and the tree is rebuilt from its
//! leaves every [`REBUILD_EVERY`] steps so that grown boxes never pile up.

use rapier3d::parry::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use rapier3d::parry::query::QueryDispatcher;
use rapier3d::prelude::*;

/// How far a robot part's leaf reaches beyond the part's own box, m: the robot needs a new
/// leaf about every tenth of a metre it drives.
pub const ROBOT_LEAF_MARGIN: Real = 0.1;

/// Steps between two rebuilds of the tree from its leaves.
pub const REBUILD_EVERY: u64 = 60;

/// The colliders as queries see them, and their tree.
#[derive(Clone)]
pub struct QuerySpace {
    /// A copy of every collider of rapier's set, under the same handle; none has a parent
    /// (a robot part's pose here is its pose in the world).
    pub colliders: ColliderSet,
    /// The tree over `colliders`: leaf `i` is the collider of index `i`.
    pub tree: Bvh,
    workspace: BvhWorkspace,
    /// Steps ended since the tree was last rebuilt.
    since_rebuild: u64,
}

impl std::fmt::Debug for QuerySpace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QuerySpace")
            .field("colliders", &self.colliders.len())
            .field("leaves", &self.tree.leaf_count())
            .field("since_rebuild", &self.since_rebuild)
            .finish()
    }
}

/// The leaf index of a collider.
fn leaf(h: ColliderHandle) -> u32 {
    h.into_raw_parts().0
}

impl QuerySpace {
    /// Copies every collider of `colliders` (a set nothing was ever removed from, so that
    /// the copies take the same handles), each person's leaf loosened by `person_margin` and
    /// each of `robot`'s by [`ROBOT_LEAF_MARGIN`].
    pub fn build(
        colliders: &ColliderSet,
        people: &[ColliderHandle],
        robot: &[ColliderHandle],
        person_margin: Real,
    ) -> crate::Result<QuerySpace> {
        let mut copy = ColliderSet::new();
        // A copy keeps its world pose: inserting drops the parent, not the pose.
        for (h, co) in colliders.iter() {
            let got = copy.insert(co.clone());
            if got != h {
                return Err(crate::Error::Internal(format!(
                    "the query space's copy of collider {h:?} took handle {got:?}"
                )));
            }
        }
        let margin_of = |h: ColliderHandle| {
            if people.contains(&h) {
                person_margin
            } else if robot.contains(&h) {
                ROBOT_LEAF_MARGIN
            } else {
                0.0
            }
        };
        let tree = Bvh::from_iter(
            BvhBuildStrategy::Binned,
            copy.iter()
                .map(|(h, co)| (leaf(h) as usize, co.compute_aabb().loosened(margin_of(h)))),
        );
        Ok(QuerySpace {
            colliders: copy,
            tree,
            workspace: BvhWorkspace::default(),
            since_rebuild: 0,
        })
    }

    /// Gives collider `h` a leaf `margin` wider than its box once it has left the leaf it has;
    /// the tree's boxes above it grow to take the new one in.
    fn fit(&mut self, h: ColliderHandle, margin: Real) {
        let Some(co) = self.colliders.get(h) else {
            return;
        };
        let aabb = co.compute_aabb();
        if self
            .tree
            .leaf_node(leaf(h))
            .is_some_and(|n| n.aabb().contains(&aabb))
        {
            return;
        }
        let _ = self
            .tree
            .insert_with_change_detection(aabb.loosened(margin), leaf(h), 0.0);
    }

    /// Moves person `h`'s copy to `t`; `margin` is the one its leaf was set with. A person
    /// only ever translates, and a leaf set for a person is the person's box grown by
    /// `margin` all round, so the leaf still holds the person while `t` is within the margin
    /// (less 1 mm for rounding) of the leaf's centre on every axis: no box is worked out then.
    pub fn move_person(&mut self, h: ColliderHandle, t: Vector, margin: Real) {
        if let Some(c) = self.colliders.get_mut(h) {
            c.set_translation(t);
        }
        if self
            .tree
            .leaf_node(leaf(h))
            .is_some_and(|n| (t - n.center()).abs().max_element() <= margin - 1e-3)
        {
            return;
        }
        self.fit(h, margin);
    }

    /// Sets each of `parts`' copies where `physics` has it.
    pub fn follow(&mut self, physics: &ColliderSet, parts: &[ColliderHandle]) {
        for &h in parts {
            let Some(pose) = physics.get(h).map(|c| *c.position()) else {
                continue;
            };
            if let Some(c) = self.colliders.get_mut(h)
                && *c.position() != pose
            {
                c.set_position(pose);
            }
            self.fit(h, ROBOT_LEAF_MARGIN);
        }
    }

    /// Ends a step: every [`REBUILD_EVERY`] steps the tree is built again from its leaves.
    pub fn end_step(&mut self) {
        self.since_rebuild += 1;
        if self.since_rebuild >= REBUILD_EVERY {
            self.rebuild();
        }
    }

    /// Builds the tree again from its leaves (tight boxes above them).
    pub fn rebuild(&mut self) {
        self.since_rebuild = 0;
        self.tree
            .rebuild(&mut self.workspace, BvhBuildStrategy::Binned);
    }

    /// A query pipeline over the copy, with rapier's `dispatcher` and `bodies` (for the
    /// filters; no copy has a parent, so a filter by body finds nothing to exclude).
    pub fn pipeline<'a>(
        &'a self,
        dispatcher: &'a dyn QueryDispatcher,
        bodies: &'a RigidBodySet,
        filter: QueryFilter<'a>,
    ) -> QueryPipeline<'a> {
        QueryPipeline {
            dispatcher,
            bvh: &self.tree,
            bodies,
            colliders: &self.colliders,
            filter,
        }
    }
}
