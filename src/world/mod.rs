//! The physics world: rapier's sets and pipeline, the robot, the person and the obstacles.
//!
//! [`World::build`] turns a [`SceneDef`] into bodies and colliders; [`World::step`] advances
//! it by one physics step. Ground truth (poses, contacts, clearances) is read from here by the
//! recorder and the metrics; the controller never sees it.

pub mod build;
pub mod crowd;
pub mod human;
pub mod labels;
pub mod rays;
pub mod robot;
pub mod space;
pub mod statics;
pub mod tiles;
pub mod touch;
pub mod truth;
mod upright;

use rapier3d::prelude::*;

use crate::geom::Pose2;
use crate::scene::SceneDef;

pub use human::{BodyParts, Human};
pub use robot::Robot;

/// Collision group of static obstacles (walls, boxes, cylinders).
pub const GROUP_OBSTACLE: Group = Group::GROUP_1;
/// Collision group of the floor.
pub const GROUP_FLOOR: Group = Group::GROUP_2;
/// Collision group of the robot's parts (they never collide with each other).
pub const GROUP_ROBOT: Group = Group::GROUP_3;
/// Collision group of the person.
pub const GROUP_HUMAN: Group = Group::GROUP_4;

/// How far a person's leaf box in rapier's broad phase reaches beyond the person's own box, m.
///
/// Rapier fattens a moved collider's leaf by 4 cm and, when the leaf has to move, updates the
/// tree; once more than a sixteenth of the leaves move in a step, it also refits the whole tree
/// and runs its optimiser. Every walking person leaves a 4 cm skin every two or three steps, so
/// a crowd kept rapier in that regime on every step. With this margin a person walking at 1 m/s
/// needs a new leaf every quarter of a second: a few leaves a step, each re-inserted where it
/// belongs. Queries are exact whatever the leaves' size (a leaf only names a candidate).
pub const PERSON_LEAF_MARGIN: Real = 0.25;

/// How near the robot (surface to surface, m) a person joins rapier's pipeline, the only part
/// of the world a person can touch there; farther off, the person is left to the
/// [`space::QuerySpace`] (rapier holds the collider disabled, where it last stood). A robot and
/// a person close by a few centimetres a step at most, so rapier has the pair long before a
/// contact.
pub const RAPIER_REACH: f64 = 1.0;
/// A person in rapier's pipeline leaves it only this far from the robot (surface to surface,
/// m), so that someone walking along the edge of [`RAPIER_REACH`] does not come and go.
pub const RAPIER_LEAVE: f64 = 1.5;

/// What a collider is, for sensors, logs and contact counting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColliderKind {
    /// The floor.
    Floor,
    /// Obstacle number `i` of the scene's `obstacles` list.
    Obstacle(usize),
    /// A part of the robot.
    Robot,
    /// The person to follow.
    Human,
    /// Another person, by id.
    Bystander(u32),
}

/// Contacts of the robot counted so far: each new touch (a contact that was not there the step
/// before) counts once.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct ContactCounts {
    /// Touches between the robot and an obstacle.
    pub obstacles: u32,
    /// Touches between the robot and the person.
    pub human: u32,
    /// Touches between the robot and bystanders (issue 16).
    #[serde(skip_serializing_if = "is_zero")]
    pub bystanders: u32,
    /// Touches (with any person) where the robot moved into the person: its speed toward the
    /// person was the larger at the touch (SEAN's robot-on-person).
    #[serde(skip_serializing_if = "is_zero")]
    pub robot_on_person: u32,
    /// Touches where the person moved into the robot (SEAN's person-on-robot).
    #[serde(skip_serializing_if = "is_zero")]
    pub person_on_robot: u32,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

/// The world pose of a sensor mounted at `m` on a robot whose base frame is at `base`.
/// The convention (yaw, then pitch positive looking up) is [`crate::types::camera::Mount`]'s.
pub fn mount_pose(base: &Pose, m: &crate::scene::MountDef) -> Pose {
    let (t, r) = m.mount().local_f32();
    *base * Pose::from_parts(t, r)
}

/// The simulated world.
pub struct World {
    /// Rapier's state (bodies, colliders, joints, broad and narrow phases).
    pub physics: PhysicsWorld,
    /// The robot's bodies and joints.
    pub robot: Robot,
    /// Everyone in the scene: the target first (when the scene has one), then the bystanders.
    pub people: Vec<Human>,
    /// Index of the target in `people` (0), when the scene has one.
    pub target: Option<usize>,
    /// The pedestrian model's parameters.
    pub pedestrians: crate::scene::PedestrianDef,
    /// The pedestrian model's buffers.
    pub crowd: crowd::Crowd,
    /// The floor's collider.
    pub floor: ColliderHandle,
    /// Obstacle colliders, in the scene's order.
    pub obstacles: Vec<ColliderHandle>,
    /// Simulated time, s.
    pub time: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Contacts counted so far.
    pub contacts: ContactCounts,
    /// What the robot began touching in the last step (obstacles and the person).
    pub new_contacts: Vec<ColliderKind>,
    touching: Vec<ColliderHandle>,
    scratch: Vec<ColliderHandle>,
    /// This step's people's moves (index in `people`, new position), set once all have walked.
    moves: Vec<(usize, Vector)>,
    /// The `dt` for which [`World::plan_ahead`] worked out the next step's plan and walks (in
    /// `moves`), for [`World::step`] to take; `None` when it did not.
    ahead: Option<f64>,
    /// Where each person stood when this world last set the person's leaf box in rapier's
    /// broad phase (see [`PERSON_LEAF_MARGIN`]); `None` before the first step.
    leaves: Vec<Option<Vector>>,
    /// [`PERSON_LEAF_MARGIN`], or `None` to leave the people's leaves to rapier (the tests
    /// compare the two).
    leaf_margin: Option<Real>,
    /// The chassis' velocity (linear, angular) and centre of mass before the last rapier
    /// step: a touch's closing speed is the robot's before the contact slowed it.
    chassis_before: (Vector, Vector, Vector),
    /// The world as the sensors, the ground truth and the walkers' sweeps see it.
    pub space: space::QuerySpace,
    /// For each person, the step at which the person last joined rapier's pipeline (see
    /// [`RAPIER_REACH`]), or `None` while out of it.
    in_rapier: Vec<Option<u64>>,
}

impl World {
    /// Builds the world of a scene, with rapier's query structures already up to date so that
    /// sensors read correctly before the first step.
    pub fn build(scene: &SceneDef) -> crate::Result<World> {
        build::build(scene)
    }

    /// What a collider is.
    pub fn kind_of(&self, h: ColliderHandle) -> Option<ColliderKind> {
        let c = self.physics.colliders.get(h)?;
        Some(match c.user_data {
            u if u == build::UD_FLOOR => ColliderKind::Floor,
            u if u == build::UD_ROBOT => ColliderKind::Robot,
            u if u >= build::UD_PERSON0 => {
                let id = (u - build::UD_PERSON0) as u32;
                if self.human().is_some_and(|t| t.id == id) {
                    ColliderKind::Human
                } else {
                    ColliderKind::Bystander(id)
                }
            }
            u => ColliderKind::Obstacle((u - build::UD_OBSTACLE0) as usize),
        })
    }

    /// The person id a collider belongs to, if it is a person's.
    pub fn person_of(&self, h: ColliderHandle) -> Option<u32> {
        let c = self.physics.colliders.get(h)?;
        (c.user_data >= build::UD_PERSON0).then(|| (c.user_data - build::UD_PERSON0) as u32)
    }

    /// The person to follow, if the scene has one.
    pub fn human(&self) -> Option<&Human> {
        self.target.and_then(|i| self.people.get(i))
    }

    /// The person to follow, to drive it.
    pub fn human_mut(&mut self) -> Option<&mut Human> {
        self.target.and_then(|i| self.people.get_mut(i))
    }

    /// Everyone but the target.
    pub fn bystanders(&self) -> impl Iterator<Item = &Human> {
        let skip = self.target;
        self.people
            .iter()
            .enumerate()
            .filter(move |(i, _)| Some(*i) != skip)
            .map(|(_, h)| h)
    }

    /// The robot as the pedestrian model sees it: a disc round the chassis, with its velocity.
    pub fn robot_disc(&self) -> crowd::RobotDisc {
        let b = &self.physics.bodies[self.robot.chassis];
        let (t, v) = (b.translation(), b.linvel());
        let [len, width, _] = self.robot.body_size;
        crowd::RobotDisc {
            x: t.x as f64,
            y: t.y as f64,
            vx: v.x as f64,
            vy: v.y as f64,
            radius: 0.5 * len.hypot(width),
        }
    }

    /// Advances the world by one physics step of `dt` seconds: the person walks, the wheels'
    /// motors take their targets, rapier steps, and new robot contacts are counted.
    pub fn step(&mut self, dt: f64) {
        // crowd.plan(dt) and human.walk(dt), unless worked out ahead for this step
        match self.ahead.take() {
            Some(ahead_dt) => debug_assert_eq!(
                ahead_dt.to_bits(),
                dt.to_bits(),
                "a step of another dt than its plan ahead"
            ),
            None => self.plan_and_walk(dt),
        }
        for &(i, t) in &self.moves {
            let Some(h) = self.people.get_mut(i) else {
                continue;
            };
            h.at = t;
            self.space.move_person(h.collider, t, PERSON_LEAF_MARGIN);
            if self.in_rapier.get(i).is_some_and(|r| r.is_some())
                && let Some(c) = self.physics.colliders.get_mut(h.collider)
            {
                c.set_translation(t);
            }
        }
        self.update_rapier_members();
        self.refresh_person_leaves();
        // world.step(dt): rapier
        let b = &self.physics.bodies[self.robot.chassis];
        self.chassis_before = (b.linvel(), b.angvel(), b.center_of_mass());
        self.physics.integration_parameters.dt = dt as Real;
        self.physics.step();
        self.space
            .follow(&self.physics.colliders, &self.robot.colliders);
        self.space.end_step();
        self.time += dt;
        self.steps += 1;
        self.count_contacts();
    }

    /// Works out the people's part of the next step of `dt` now, for [`World::step`] to take
    /// (an exact copy of what it would work out then): the pedestrian model's plan and each
    /// person's walk, the moves held back until the step. Their inputs are the world as it
    /// stands between steps (the people, the obstacles, the robot's pose and velocity), which
    /// the robot's next command does not change: it turns the wheels' motors and moves nothing
    /// before rapier steps. So the caller may work them out while it waits (a run does, for
    /// the camera's frame, `crate::sim`), provided it changes nothing in the world before the
    /// step: the people's own state has moved on (their velocities, clocks and paths), their
    /// bodies stand where they were. Once per step; a second call before the step does nothing.
    /// The step that follows must be of the same `dt`.
    pub fn plan_ahead(&mut self, dt: f64) {
        if self.ahead.is_none() {
            self.plan_and_walk(dt);
            self.ahead = Some(dt);
        }
    }

    /// The people's plan for a step of `dt` and their walks, into `moves`.
    fn plan_and_walk(&mut self, dt: f64) {
        // crowd.plan(dt): every person's velocity from the pedestrian model
        if !self.people.is_empty() {
            let robot = self.robot_disc();
            self.crowd.plan(
                &mut self.people,
                &self.physics,
                &self.obstacles,
                &robot,
                &self.pedestrians,
                dt,
            );
        }
        // human.walk(dt): the capsules' moves for the next step, applied all at once
        self.moves.clear();
        for (i, h) in self.people.iter_mut().enumerate() {
            if let Some(t) = h.walk(&self.physics, &self.space, dt) {
                self.moves.push((i, t));
            }
        }
    }

    /// Gives rapier's broad phase a box of [`PERSON_LEAF_MARGIN`] round each person who moved
    /// out of the box it had: until the person leaves it again, rapier's own update finds the
    /// person inside the leaf and leaves the tree alone. A person only ever translates, so the
    /// box still holds the person while the person is within the margin (less 1 mm for
    /// rounding) of where the box was set, on every axis.
    fn refresh_person_leaves(&mut self) {
        let Some(margin) = self.leaf_margin else {
            return;
        };
        let physics = &mut self.physics;
        let params = &physics.integration_parameters;
        for &(i, t) in &self.moves {
            let (Some(h), Some(leaf)) = (self.people.get(i), self.leaves.get_mut(i)) else {
                continue;
            };
            // Only for people rapier held before this step: one who joins it now gets a
            // leaf from rapier's own update (and one who is out of it must get none).
            if self
                .in_rapier
                .get(i)
                .is_none_or(|r| r.is_none_or(|at| at == self.steps))
            {
                continue;
            }
            if leaf.is_some_and(|at| (t - at).abs().max_element() <= margin - 1e-3) {
                continue;
            }
            let Some(c) = physics.colliders.get(h.collider) else {
                continue;
            };
            let aabb = c.compute_broad_phase_aabb(params, &physics.bodies);
            physics
                .broad_phase
                .set_aabb(params, h.collider, aabb.loosened(margin));
            *leaf = Some(t);
        }
    }

    /// Lets the people near the robot into rapier's pipeline and the others out of it (see
    /// [`RAPIER_REACH`]): one who joins is set where they stand and enabled, one who leaves is
    /// disabled where they stand.
    fn update_rapier_members(&mut self) {
        let r = self.robot_disc();
        let members = self.in_rapier.iter_mut().zip(self.leaves.iter_mut());
        for (h, (member, leaf)) in self.people.iter().zip(members) {
            let (x, y) = h.position();
            let (dx, dy) = (x - r.x, y - r.y);
            // Centre to centre, squared, against the reach between centres, squared.
            let reach = r.radius
                + h.def.radius
                + if member.is_some() {
                    RAPIER_LEAVE
                } else {
                    RAPIER_REACH
                };
            let near = dx * dx + dy * dy < reach * reach;
            if near == member.is_some() {
                continue;
            }
            if let Some(c) = self.physics.colliders.get_mut(h.collider) {
                if near {
                    c.set_translation(h.at);
                }
                c.set_enabled(near);
            }
            *member = near.then_some(self.steps);
            // The leaf rapier had for the person went with them: one who joins gets a new one.
            *leaf = None;
        }
    }

    /// Checks that every moving body's pose and velocity are finite: a body that is not (a
    /// solver blow-up, a NaN command) is named in the error, with the time.
    pub fn check_finite(&self) -> crate::Result<()> {
        // Named only when one is found wanting: no string is made per body per step.
        let robot = [
            (Err("robot chassis"), self.robot.chassis),
            (Err("robot left wheel"), self.robot.left_wheel),
            (Err("robot right wheel"), self.robot.right_wheel),
        ];
        let bodies = robot.into_iter().filter_map(|(name, h)| {
            let b = self.physics.bodies.get(h)?;
            let p = b.position();
            let finite = p.translation.is_finite()
                && p.rotation.is_finite()
                && b.linvel().is_finite()
                && b.angvel().is_finite();
            Some((name, finite, p.translation, b.linvel()))
        });
        // People are colliders of no body: their position and the velocity they walked.
        let people = self.people.iter().map(|h| {
            let t = h.at;
            let v = Vector::new(h.velocity.0 as Real, h.velocity.1 as Real, 0.0);
            let finite = t.is_finite() && h.velocity.0.is_finite() && h.velocity.1.is_finite();
            (Ok(h.id), finite, t, v)
        });
        for (name, finite, at, v) in bodies.chain(people) {
            if !finite {
                let name = match name {
                    Ok(id) => format!("person {id}"),
                    Err(part) => part.to_string(),
                };
                return Err(crate::Error::Physics(format!(
                    "{name} has a non-finite state at t = {:.3} s (step {}): position {:?}, \
                     velocity {:?}; the run is stopped",
                    self.time, self.steps, at, v
                )));
            }
        }
        Ok(())
    }

    /// Refreshes rapier's broad phase and contacts without advancing time: needed after bodies
    /// are placed by hand, before ray casts can see them.
    pub fn refresh_queries(&mut self) {
        self.update_rapier_members();
        self.physics.detect_collisions(&(), &());
        self.space
            .follow(&self.physics.colliders, &self.robot.colliders);
        self.space.rebuild();
        // The collision-only pass leaves the robot's bodies out of the active set: without a
        // wake-up they stay frozen where they stand on the first physics steps.
        for h in [
            self.robot.chassis,
            self.robot.left_wheel,
            self.robot.right_wheel,
        ] {
            if let Some(b) = self.physics.bodies.get_mut(h) {
                b.wake_up(true);
            }
        }
    }

    /// A query pipeline over the whole world with `filter`.
    pub fn query_pipeline<'a>(&'a self, filter: QueryFilter<'a>) -> QueryPipeline<'a> {
        self.space.pipeline(
            self.physics.narrow_phase.query_dispatcher(),
            &self.physics.bodies,
            filter,
        )
    }

    /// Ground-truth planar pose of the robot's base (the point between the wheels, on the floor).
    pub fn robot_pose(&self) -> Pose2 {
        self.robot.pose(&self.physics)
    }

    /// Ground-truth 3-D pose of the robot's base frame (origin on the floor between the wheels).
    pub fn robot_base_pose(&self) -> Pose {
        self.robot.base_pose(&self.physics)
    }

    /// Ground-truth position of the person's axis on the floor, m.
    pub fn human_position(&self) -> Option<(f64, f64)> {
        self.human().map(|h| h.position())
    }

    /// Ground-truth world pose of a sensor mounted on the robot (x forward, y left, z up in the
    /// sensor's own frame: a camera looks along its +x).
    pub fn mount_pose(&self, m: &crate::scene::MountDef) -> Pose {
        mount_pose(&self.robot_base_pose(), m)
    }

    /// Ground-truth gap between the robot's chassis and the nearest obstacle, m, or `None` when
    /// the scene has no obstacles. Zero when touching.
    pub fn robot_clearance(&self) -> Option<f64> {
        let chassis = self.physics.colliders.get(self.robot.chassis_collider)?;
        let (p1, s1) = (chassis.position(), chassis.shape());
        let a1 = chassis.compute_aabb();
        let mut best = f64::INFINITY;
        for &h in &self.obstacles {
            let Some(o) = self.physics.colliders.get(h) else {
                continue;
            };
            // The gap between bounding boxes is a lower bound: skip obstacles that cannot win.
            let a2 = o.compute_aabb();
            let gap = (a2.mins - a1.maxs).max(a1.mins - a2.maxs).max(Vector::ZERO);
            if (gap.length() as f64) >= best {
                continue;
            }
            if let Ok(d) = rapier3d::parry::query::distance(p1, s1, o.position(), o.shape()) {
                best = best.min(d.distance as f64);
            }
        }
        best.is_finite().then_some(best)
    }

    /// Places the robot at `pose` (at rest) and refreshes the query structures.
    pub fn place_robot(&mut self, pose: Pose2) {
        self.robot.place(&mut self.physics, pose);
        self.refresh_queries();
    }

    /// Who moved into whom at a touch between the robot and person `id` (their collider
    /// `other`): true when the robot's speed toward the person is at least the person's
    /// (wanted) speed toward the robot, both along the contact's normal. The robot's is the
    /// chassis' rigid motion before the step (the contact has slowed it since) at the contact
    /// point, so that a chassis turning in place sweeps its corner into a person at the
    /// corner's speed, not at its centre's (about none).
    fn robot_moved_into(&self, id: u32, other: ColliderHandle) -> bool {
        let Some(h) = self.people.iter().find(|h| h.id == id) else {
            return true;
        };
        let colliders = &self.physics.colliders;
        // The robot part nearest the person, the contact point on it and the normal.
        let mut best: Option<(Real, Vector, Vector)> = None;
        if let Some(b) = colliders.get(other) {
            for &part in &self.robot.colliders {
                let Some(a) = colliders.get(part) else {
                    continue;
                };
                let found = rapier3d::parry::query::contact(
                    a.position(),
                    a.shape(),
                    b.position(),
                    b.shape(),
                    touch::RELEASE_DISTANCE,
                );
                if let Ok(Some(c)) = found
                    && best.is_none_or(|(d, ..)| c.dist < d)
                {
                    best = Some((c.dist, c.point1, c.normal1));
                }
            }
        }
        let (robot_v, e) = match best {
            Some((_, point, n)) if n.x.hypot(n.y) > 1e-6 => {
                let k = 1.0 / n.x.hypot(n.y);
                let (lin, ang, com) = self.chassis_before;
                let v = lin + ang.cross(point - com);
                (
                    (v.x as f64, v.y as f64),
                    ((n.x * k) as f64, (n.y * k) as f64),
                )
            }
            // No contact found (or a normal straight up): the centres' line, and the
            // chassis' speed before the step.
            _ => {
                let r = self.robot_disc();
                let (px, py) = h.position();
                let (dx, dy) = (px - r.x, py - r.y);
                let d = dx.hypot(dy).max(1e-9);
                let lin = self.chassis_before.0;
                ((lin.x as f64, lin.y as f64), (dx / d, dy / d))
            }
        };
        let robot_toward = robot_v.0 * e.0 + robot_v.1 * e.1;
        let person_toward = -(h.wanted.0 * e.0 + h.wanted.1 * e.1);
        robot_toward >= person_toward
    }

    fn count_contacts(&mut self) {
        // Colliders touching any robot part this step, each once.
        self.scratch.clear();
        for &part in &self.robot.colliders {
            for pair in self.physics.narrow_phase.contact_pairs_with(part) {
                let other = if pair.collider1 == part {
                    pair.collider2
                } else {
                    pair.collider1
                };
                // Issue 14: real touches only, with hysteresis (see world::touch).
                let was = self
                    .touching
                    .binary_search_by_key(&other.into_raw_parts(), |h| h.into_raw_parts())
                    .is_ok();
                if touch::touches(&self.physics.colliders, pair, self.floor, was) {
                    self.scratch.push(other);
                }
            }
        }
        self.scratch.sort_unstable_by_key(|h| h.into_raw_parts());
        self.scratch.dedup();
        // A touch counts when it begins: the collider was not touching the step before.
        self.new_contacts.clear();
        for i in 0..self.scratch.len() {
            let other = self.scratch[i];
            if self
                .touching
                .binary_search_by_key(&other.into_raw_parts(), |h| h.into_raw_parts())
                .is_ok()
            {
                continue;
            }
            let kind = self.kind_of(other);
            match kind {
                Some(ColliderKind::Obstacle(_)) => self.contacts.obstacles += 1,
                Some(ColliderKind::Human) => self.contacts.human += 1,
                Some(ColliderKind::Bystander(_)) => self.contacts.bystanders += 1,
                _ => continue,
            }
            if let Some(id) = self.person_of(other) {
                if self.robot_moved_into(id, other) {
                    self.contacts.robot_on_person += 1;
                } else {
                    self.contacts.person_on_robot += 1;
                }
            }
            self.new_contacts.extend(kind);
        }
        std::mem::swap(&mut self.touching, &mut self.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::WheelCommand;

    /// A crowd of 60 round a robot that drives into it, for both kinds of people's leaves.
    fn crowd_world(margin: Option<Real>) -> (World, f64) {
        let text = r#"(name: "leaves", sim: (duration: 10.0, seed: 5),
            vision: (source: Oracle), controller: Script([]),
            world: (floor: (size: (14.0, 14.0))),
            obstacles: [Box(center: (2.0, 2.0), size: (1.0, 3.0, 1.0))],
            robot: (start: (x: -5.0, y: 0.0, yaw_deg: 0.0)),
            crowd: (count: 60, area: ((-6.0, -6.0), (6.0, 6.0)), seed: 4))"#;
        let scene =
            crate::scene::load_str(text, std::path::Path::new("leaves.ron")).expect("scene");
        let mut world = World::build(&scene).expect("world");
        world.leaf_margin = margin;
        (world, scene.sim.dt)
    }

    /// The robots of two worlds stand at the same pose to the bit and have touched the same.
    fn assert_same_robot(a: &World, b: &World, step: u32) {
        let (ra, rb) = (a.robot_pose(), b.robot_pose());
        assert_eq!(
            [ra.x, ra.y, ra.yaw].map(f64::to_bits),
            [rb.x, rb.y, rb.yaw].map(f64::to_bits),
            "step {step}"
        );
        assert_eq!(a.contacts, b.contacts, "step {step}");
    }

    #[test]
    fn the_peoples_wide_leaves_change_nothing_that_happens_where_no_one_touches_the_robot() {
        let (mut wide, dt) = crowd_world(Some(PERSON_LEAF_MARGIN));
        let (mut tight, _) = crowd_world(None);
        let drive = WheelCommand { v: 0.6, w: 0.15 };
        // How often each world's tree got a new leaf box for someone, and the last boxes.
        let mut moved = [0usize; 2];
        let n = wide.people.len();
        let mut last: [Vec<Option<Aabb>>; 2] = [vec![None; n], vec![None; n]];
        let mut nearest = f64::INFINITY;
        for step in 0..900 {
            for (k, w) in [&mut wide, &mut tight].into_iter().enumerate() {
                w.robot.apply(&mut w.physics, drive);
                w.step(dt);
                let rapier = w.physics.broad_phase.as_query_pipeline(
                    w.physics.narrow_phase.query_dispatcher(),
                    &w.physics.bodies,
                    &w.physics.colliders,
                    QueryFilter::default(),
                );
                for ((h, seen), member) in w.people.iter().zip(last[k].iter_mut()).zip(&w.in_rapier)
                {
                    let index = h.collider.into_raw_parts().0;
                    // The query space's leaf holds every person, so that queries find them.
                    let leaf = w.space.tree.leaf_node(index);
                    let leaf = leaf.map(|n| n.aabb()).expect("every person has a leaf");
                    let own = w.space.colliders[h.collider].compute_aabb();
                    assert!(leaf.contains(&own), "person {} at step {step}", h.id);
                    assert_eq!(w.space.colliders[h.collider].translation(), h.translation());
                    // Rapier has a leaf for the people it holds, holding them, and for no one
                    // else.
                    match (member, rapier.bvh.leaf_node(index)) {
                        (Some(_), Some(n)) => {
                            let c = &w.physics.colliders[h.collider];
                            assert!(c.is_enabled() && c.translation() == h.translation());
                            assert!(n.aabb().contains(&c.compute_aabb()), "person {}", h.id);
                            moved[k] += usize::from(seen.is_some_and(|b| b != n.aabb()));
                            *seen = Some(n.aabb());
                        }
                        (None, None) => *seen = None,
                        (m, n) => panic!("person {} at step {step}: {m:?} {:?}", h.id, n.is_some()),
                    }
                }
            }
            for (a, b) in wide.people.iter().zip(&tight.people) {
                let (pa, pb) = (a.translation(), b.translation());
                assert_eq!(
                    pa.to_array().map(f32::to_bits),
                    pb.to_array().map(f32::to_bits)
                );
            }
            assert_same_robot(&wide, &tight, step);
            let robot = wide.robot_disc();
            for h in &wide.people {
                let (x, y) = h.position();
                nearest = nearest.min((x - robot.x).hypot(y - robot.y) - robot.radius);
            }
        }
        // People came within a person's leaf of the robot's body: the wide leaves met the
        // robot's where the tight ones did not, and rapier paired them.
        assert!(nearest < 0.4, "{nearest}");
        // The point of the wide leaves: far fewer new boxes for rapier to fit into its tree.
        assert!(
            moved[0] * 4 < moved[1],
            "new leaf boxes, wide and tight: {moved:?}"
        );
    }

    /// The query space holds everyone where they stand and the robot's parts where rapier has
    /// them, and finds what a cast against every collider one by one finds; rapier holds the
    /// people near the robot, enabled where they stand, and no one far from it.
    #[test]
    fn the_query_space_sees_everyone_and_rapier_holds_only_the_people_near_the_robot() {
        let (mut w, dt) = crowd_world(Some(PERSON_LEAF_MARGIN));
        let drive = WheelCommand { v: 0.6, w: 0.15 };
        let (mut held, mut left_out, mut far_hits, mut rays) = (0, 0, 0, 0);
        for step in 0..900 {
            w.robot.apply(&mut w.physics, drive);
            w.step(dt);
            for &h in &w.robot.colliders {
                assert_eq!(
                    w.space.colliders[h].position(),
                    w.physics.colliders[h].position(),
                    "step {step}"
                );
            }
            let r = w.robot_disc();
            for (h, member) in w.people.iter().zip(&w.in_rapier) {
                let (x, y) = h.position();
                let gap = (x - r.x).hypot(y - r.y) - r.radius - h.def.radius;
                // Members are chosen before rapier's step: the robot and the person have
                // moved a few centimetres at most since.
                if gap < RAPIER_REACH - 0.1 {
                    assert!(member.is_some(), "person {} at step {step}: {gap}", h.id);
                }
                if gap > RAPIER_LEAVE + 0.1 {
                    assert!(member.is_none(), "person {} at step {step}: {gap}", h.id);
                }
                let c = &w.physics.colliders[h.collider];
                assert_eq!(c.is_enabled(), member.is_some(), "person {}", h.id);
                if member.is_some() {
                    assert_eq!(c.translation(), h.translation(), "person {}", h.id);
                }
                held += usize::from(member.is_some());
                left_out += usize::from(member.is_none());
            }
            if step % 30 != 0 {
                continue;
            }
            // Rays every way from the laser's height: the nearest hit through the space's tree
            // is the nearest of every collider's own cast.
            let robot = w.robot.colliders.clone();
            let not_robot = |h: ColliderHandle, _: &Collider| !robot.contains(&h);
            let qp = w.query_pipeline(QueryFilter::default().predicate(&not_robot));
            for k in 0..360 {
                let a = k as Real * std::f32::consts::TAU / 360.0;
                let ray = Ray::new(
                    Vector::new(r.x as Real, r.y as Real, 0.3),
                    Vector::new(a.cos(), a.sin(), 0.0),
                );
                let got = rays::cast_nearest(&qp, &ray, 30.0);
                let want = (w.space.colliders.iter())
                    .filter(|&(h, co)| not_robot(h, co))
                    .filter_map(|(h, co)| rays::cast_collider(co, &ray, 30.0).map(|t| (h, t)))
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                assert_eq!(got.map(|g| g.1), want.map(|w| w.1), "step {step}, ray {k}");
                rays += 1;
                if let Some((h, _)) = got
                    && let Some(i) = w.people.iter().position(|p| p.collider == h)
                {
                    far_hits += usize::from(w.in_rapier[i].is_none());
                }
            }
        }
        assert!(
            held > 100 && left_out > 10_000,
            "{held} held, {left_out} left out"
        );
        assert!(
            rays > 5000 && far_hits > 500,
            "{rays} rays, {far_hits} on people out of rapier"
        );
    }

    /// The people's part of a step worked out ahead, before the robot's command for that step
    /// is set (as a run does while it waits for a camera frame), is the step's own: the same
    /// bodies, velocities, robot and contacts to the bit as a world stepped the plain way,
    /// with a command that changes every step; until the step, no one's body moves; a second
    /// call before the step changes nothing.
    #[test]
    fn the_peoples_step_worked_out_ahead_is_the_steps_own_and_moves_no_one_before_it() {
        let (mut ahead, dt) = crowd_world(Some(PERSON_LEAF_MARGIN));
        let (mut plain, _) = crowd_world(Some(PERSON_LEAF_MARGIN));
        let bodies = |w: &World| -> Vec<[u32; 3]> {
            (w.people.iter())
                .map(|h| h.translation().to_array())
                .map(|t| t.map(f32::to_bits))
                .collect()
        };
        let velocities = |w: &World| -> Vec<[u64; 2]> {
            (w.people.iter())
                .map(|h| [h.velocity.0.to_bits(), h.velocity.1.to_bits()])
                .collect()
        };
        let mut moved_ahead = 0;
        for step in 0..600u32 {
            let cmd = WheelCommand {
                v: 0.4 + 0.3 * f64::from(step % 7) / 7.0,
                w: if step % 20 < 10 { 0.3 } else { -0.25 },
            };
            let before = bodies(&ahead);
            let v_before = velocities(&ahead);
            ahead.plan_ahead(dt);
            assert_eq!(bodies(&ahead), before, "a body moved before step {step}");
            if step % 3 == 0 {
                // A second call before the step: nothing more is worked out.
                let v = velocities(&ahead);
                ahead.plan_ahead(dt);
                assert_eq!(velocities(&ahead), v, "step {step}");
            }
            moved_ahead += usize::from(velocities(&ahead) != v_before);
            ahead.robot.apply(&mut ahead.physics, cmd);
            ahead.step(dt);
            plain.robot.apply(&mut plain.physics, cmd);
            plain.step(dt);
            assert_eq!(bodies(&ahead), bodies(&plain), "step {step}");
            assert_eq!(velocities(&ahead), velocities(&plain), "step {step}");
            assert_same_robot(&ahead, &plain, step);
        }
        // The plans ahead did the work: the people's velocities changed in them, not after.
        assert!(
            moved_ahead > 500,
            "{moved_ahead} of 600 plans changed a velocity"
        );
    }
}
