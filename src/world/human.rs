//! A person: a capsule collider of no rigid body (rapier's step spends nothing on people's
//! bodies; the robot meets one as it meets a wall) whose moves are swept against walls, the
//! robot and other people (planar shape casts, `slide`), so that it slides along them and
//! passes through none of them. The world sets every person's new position at once, before
//! rapier's step. What the person wants (its [`Intent`]) comes from its motion here; how it walks,
//! pushed by others, from the pedestrian model (`world::crowd`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::parry::shape::Capsule;
use rapier3d::prelude::*;

use super::space::QuerySpace;
use super::upright::{SKIN, UprightCasts};
use super::{GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, build::UD_PERSON0};
use crate::geom::wrap_angle;
use crate::scene::{HumanDef, MotionDef, RandomWalkDef, WaypointDef};

/// Height of the capsule's bottom above the floor, m: a small gap keeps the floor out of the
/// sweeps.
pub const FOOT_CLEARANCE: f64 = 0.02;

/// How the person is drawn: legs, shirt and head, as heights above the floor (m). The shirt
/// is the only red part, so the red the camera sees is the shirt alone. The physics capsule
/// spans the whole height with the shirt's radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyParts {
    /// Legs: an upright cylinder from `legs.0` to `legs.1`, radius `legs_radius`.
    pub legs: (f64, f64),
    /// Radius of the legs' cylinder, m.
    pub legs_radius: f64,
    /// Shirt (torso): an upright cylinder from `shirt.0` to `shirt.1`, radius `shirt_radius`.
    pub shirt: (f64, f64),
    /// Radius of the shirt's cylinder, m (the capsule's radius).
    pub shirt_radius: f64,
    /// Centre height of the head sphere, m.
    pub head_z: f64,
    /// Radius of the head, m.
    pub head_radius: f64,
}

impl BodyParts {
    /// The parts of a person of the given size.
    pub fn of(def: &HumanDef) -> BodyParts {
        let h = def.height;
        let r = def.radius;
        let head_radius = (0.6 * r).min(0.12).min(h / 8.0);
        let head_z = h - head_radius;
        let shirt_top = h - 2.0 * head_radius - 0.03 * h / 1.75;
        let waist = 0.5 * h;
        BodyParts {
            legs: (0.0, waist),
            legs_radius: 0.8 * r,
            shirt: (waist, shirt_top),
            shirt_radius: r,
            head_z,
            head_radius,
        }
    }
}

#[derive(Debug, Clone)]
enum Motion {
    Stand,
    /// Waypoints in order; `cycle` starts again from the first after the last.
    Path {
        waypoints: Vec<WaypointDef>,
        next: usize,
        pause_left: f64,
        cycle: bool,
    },
    Random {
        def: RandomWalkDef,
        next_turn: f64,
        rng: Box<ChaCha8Rng>,
    },
    /// Velocity set from outside ([`Human::drive`]), world frame, m/s.
    Driven(f64, f64),
    /// A recorded session: samples `(t, vx, vy)` and the index of the next one due.
    Replay {
        samples: Vec<(f64, f64, f64)>,
        next: usize,
        v: (f64, f64),
    },
}

/// What a person wants to do in the coming step, before the pedestrian model's pushes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Intent {
    /// Stand still (no motion, a pause, the end of a path).
    Stop,
    /// Walk in direction `dir` (a unit vector) at `speed`, m/s, toward `goal` when there is one.
    Walk {
        /// Unit direction, world frame.
        dir: (f64, f64),
        /// Preferred speed, m/s.
        speed: f64,
        /// The point walked to, when the motion has one.
        goal: Option<(f64, f64)>,
    },
    /// Move at exactly this velocity (world frame, m/s): driven from outside or replayed; the
    /// pedestrian model leaves it alone, the body still stops at what it meets.
    Exact(f64, f64),
}

/// Room beyond a step's length under which a walker's move is swept ([`slide`]), m.
const FREE_MARGIN: f64 = 0.05;

/// How close to a waypoint counts as reached, m: a person pushed aside by others never hits
/// the exact point.
pub const ARRIVE: f64 = 0.15;

/// The person's rapier handles and walking state.
#[derive(Debug, Clone)]
pub struct Human {
    /// The capsule collider: a collider of no rigid body, moved by the model (rapier's step
    /// does no body work for people; the robot meets them as it meets a wall).
    pub collider: ColliderHandle,
    /// The scene's description of the person (its id and role resolved).
    pub def: HumanDef,
    /// The person's id (labels, logs, metrics).
    pub id: u32,
    /// Walking direction, rad, as last set by the motion (a random walk's turns) or at the
    /// start; [`Human::heading`] is the direction walked since, if any.
    heading: f64,
    /// The last velocity walked faster than 1 mm/s, when newer than `heading`: its angle is
    /// worked out only when asked for (most walkers' headings are only drawn).
    facing: Option<(f64, f64)>,
    /// Distance walked so far, m.
    pub walked: f64,
    /// The velocity the pedestrian model gave for the coming step (world frame, m/s).
    pub velocity: (f64, f64),
    /// The velocity actually walked in the last step (after what the body met), m/s.
    pub moved: (f64, f64),
    /// The velocity the model wanted in the last step, before the body met anything, m/s
    /// (who moved into whom at a touch is judged by it: a person pressing on the robot
    /// barely moves).
    pub wanted: (f64, f64),
    /// Half extents of the floor, m: a random walk turns back before the edge.
    floor_half: [f64; 2],
    shape: Capsule,
    motion: Motion,
    clock: f64,
    /// Seconds walked with too little progress (see `PedestrianDef::stuck_after`).
    pub(crate) stuck: f64,
    /// A sidestep under way: the turn from the wanted direction, rad, and the time left, s.
    pub(crate) detour: Option<(f64, f64)>,
    /// Sidesteps taken since the last waypoint reached (they alternate sides).
    pub(crate) detours: u32,
    /// Room to obstacles and the robot found by the pedestrian model this step, m (0:
    /// unknown or none; other people are kept apart by the model itself).
    pub(crate) clear: f64,
    /// Where the capsule stands (its centre), m: the world's to set, with the collider's copies.
    pub(crate) at: Vector,
}

impl Human {
    /// Adds the person to `physics`; `seed` drives the random walk. `def.id` must be resolved
    /// ([`crate::scene::people::resolve`]); a missing id counts as 0 (nobody).
    pub fn build(
        physics: &mut PhysicsWorld,
        def: &HumanDef,
        floor_size: [f64; 2],
        seed: u64,
    ) -> Human {
        let id = def.id.unwrap_or(0);
        let half = (def.height / 2.0 - def.radius) as Real;
        let shape = Capsule::new_z(half, def.radius as Real);
        let z = FOOT_CLEARANCE + def.height / 2.0;
        let collider = physics.insert_collider(
            ColliderBuilder::capsule_z(half, def.radius as Real)
                .translation(Vector::new(
                    def.start.x as Real,
                    def.start.y as Real,
                    z as Real,
                ))
                // Contacts with the robot only: a collider of no body against a fixed
                // obstacle is never resolved by the solver (the sweeps of `slide` keep
                // people off walls), so those pairs would be narrow-phase work for nothing. The
                // sweeps' own queries, the laser and the camera's truth still see people.
                .collision_groups(InteractionGroups::new(
                    GROUP_HUMAN,
                    GROUP_ROBOT,
                    InteractionTestMode::And,
                ))
                .user_data(UD_PERSON0 + id as u128),
            None,
        );
        let path = |w: &Vec<WaypointDef>, cycle| Motion::Path {
            waypoints: w.clone(),
            next: 0,
            pause_left: 0.0,
            cycle,
        };
        let motion = match &def.motion {
            MotionDef::Stand => Motion::Stand,
            MotionDef::Path(w) => path(w, false),
            MotionDef::Cycle(w) => path(w, true),
            MotionDef::Driven => Motion::Driven(0.0, 0.0),
            MotionDef::Replay(samples) => Motion::Replay {
                samples: samples.clone(),
                next: 0,
                v: (0.0, 0.0),
            },
            MotionDef::RandomWalk(r) => {
                // Each person's walk draws from its own stream (the id mixed in).
                let mut rng = ChaCha8Rng::seed_from_u64(
                    seed ^ 0x9e37_79b9_7f4a_7c15 ^ (id as u64).wrapping_mul(0xff51_afd7_ed55_8ccd),
                );
                let next_turn = exp_draw(&mut rng, r.turn_every);
                Motion::Random {
                    def: r.clone(),
                    next_turn,
                    rng: Box::new(rng),
                }
            }
        };
        // A walker starts at its preferred velocity (the scene begins mid-stride, as the
        // paper's person does), not from rest.
        let first = match &def.motion {
            MotionDef::Path(w) | MotionDef::Cycle(w) => w.first().map(|w| (w.x, w.y)),
            _ => None,
        };
        let velocity = match (&def.motion, first) {
            (_, Some((x, y))) => {
                let (dx, dy) = (x - def.start.x, y - def.start.y);
                let d = dx.hypot(dy);
                if d > ARRIVE {
                    (def.speed * dx / d, def.speed * dy / d)
                } else {
                    (0.0, 0.0)
                }
            }
            (MotionDef::RandomWalk(_), None) => {
                let a = def.start.yaw_deg.to_radians();
                (def.speed * a.cos(), def.speed * a.sin())
            }
            _ => (0.0, 0.0),
        };
        Human {
            collider,
            def: def.clone(),
            id,
            heading: def.start.yaw_deg.to_radians(),
            facing: None,
            walked: 0.0,
            velocity,
            moved: (0.0, 0.0),
            wanted: (0.0, 0.0),
            floor_half: [floor_size[0] / 2.0, floor_size[1] / 2.0],
            shape,
            motion,
            clock: 0.0,
            stuck: 0.0,
            detour: None,
            detours: 0,
            clear: 0.0,
            at: Vector::new(def.start.x as Real, def.start.y as Real, z as Real),
        }
    }

    /// Position of the person's axis on the floor, m.
    pub fn position(&self) -> (f64, f64) {
        (self.at.x as f64, self.at.y as f64)
    }

    /// Where the person's capsule stands (its centre), m.
    pub fn translation(&self) -> Vector {
        self.at
    }

    /// True once a path's last waypoint has been reached and its pause served.
    pub fn finished(&self) -> bool {
        match &self.motion {
            Motion::Path {
                waypoints,
                next,
                pause_left,
                cycle,
            } => !cycle && *next >= waypoints.len() && *pause_left <= 0.0,
            Motion::Stand => true,
            Motion::Random { .. } | Motion::Driven(..) => false,
            Motion::Replay { samples, next, v } => *next >= samples.len() && *v == (0.0, 0.0),
        }
    }

    /// True while the person means to walk (not standing or pausing).
    pub fn is_walking(&self) -> bool {
        match &self.motion {
            Motion::Path {
                waypoints,
                next,
                pause_left,
                ..
            } => *next < waypoints.len() && *pause_left <= 0.0,
            Motion::Stand => false,
            Motion::Random { .. } => true,
            Motion::Driven(vx, vy) | Motion::Replay { v: (vx, vy), .. } => *vx != 0.0 || *vy != 0.0,
        }
    }

    /// True when the person is `Driven`: its velocity is set from outside between steps.
    pub fn is_driven(&self) -> bool {
        matches!(self.motion, Motion::Driven(..))
    }

    /// Sets the velocity of a `Driven` person for the coming steps (world frame, m/s); false
    /// (and nothing changes) when the person's motion is not `Driven`.
    pub fn drive(&mut self, vx: f64, vy: f64) -> bool {
        match &mut self.motion {
            Motion::Driven(x, y) => {
                (*x, *y) = (vx, vy);
                true
            }
            _ => false,
        }
    }

    /// Walking direction, rad: that of the last step walked faster than 1 mm/s, else the
    /// motion's own (a random walk's, or the start's yaw).
    pub fn heading(&self) -> f64 {
        match self.facing {
            Some((vx, vy)) => vy.atan2(vx),
            None => self.heading,
        }
    }

    /// True when the person walks a `Path` as written: the scene's author routed it round the
    /// obstacles (validation checks it), so the pedestrian model does not push it off them.
    pub fn on_written_path(&self) -> bool {
        matches!(self.motion, Motion::Path { cycle: false, .. })
    }

    /// Skips to the next waypoint of a cycle (a stuck walker's way out); false for any other
    /// motion.
    pub(crate) fn skip_waypoint(&mut self) -> bool {
        match &mut self.motion {
            Motion::Path {
                waypoints,
                next,
                cycle: true,
                ..
            } => {
                *next = (*next + 1) % waypoints.len().max(1);
                true
            }
            _ => false,
        }
    }

    /// Advances the motion's clock by `dt` and says what the person wants to do in the coming
    /// step: waypoints reached, pauses served, random turns drawn here.
    pub fn intent(&mut self, physics: &PhysicsWorld, dt: f64) -> Intent {
        // A replay's samples are stamped with the time before their step: due when the
        // clock (before this step's dt) has reached them, with half a step for rounding.
        if let Motion::Replay { samples, next, v } = &mut self.motion {
            while let Some(&(t, vx, vy)) = samples.get(*next) {
                if t > self.clock + dt / 2.0 {
                    break;
                }
                *v = (vx, vy);
                *next += 1;
            }
        }
        self.clock += dt;
        let (x, y) = self.position();
        let speed = self.def.speed;
        match &mut self.motion {
            Motion::Stand => Intent::Stop,
            Motion::Driven(vx, vy) | Motion::Replay { v: (vx, vy), .. } => Intent::Exact(*vx, *vy),
            Motion::Path {
                waypoints,
                next,
                pause_left,
                cycle,
            } => {
                if *pause_left > 0.0 {
                    *pause_left -= dt;
                    return Intent::Stop;
                }
                if *cycle && *next >= waypoints.len() {
                    *next = 0;
                }
                let Some(wp) = waypoints.get(*next) else {
                    return Intent::Stop;
                };
                let (dx, dy) = (wp.x - x, wp.y - y);
                let d = dx.hypot(dy);
                if d <= ARRIVE.max(speed * dt) {
                    *next += 1;
                    *pause_left = wp.pause;
                    self.stuck = 0.0;
                    self.detours = 0;
                    self.detour = None;
                    return Intent::Stop;
                }
                Intent::Walk {
                    dir: (dx / d, dy / d),
                    speed,
                    goal: Some((wp.x, wp.y)),
                }
            }
            Motion::Random {
                def,
                next_turn,
                rng,
            } => {
                if let Some((vx, vy)) = self.facing.take() {
                    self.heading = vy.atan2(vx);
                }
                if self.clock >= *next_turn {
                    let max = def.max_turn_deg.to_radians();
                    self.heading = wrap_angle(self.heading + rng.random_range(-max..=max));
                    *next_turn = self.clock + exp_draw(rng, def.turn_every);
                }
                let avoid = def.avoid_distance;
                self.heading = steer_clear(
                    physics,
                    (x, y),
                    self.heading,
                    avoid,
                    self.def.radius,
                    self.floor_half,
                );
                Intent::Walk {
                    dir: (self.heading.cos(), self.heading.sin()),
                    speed,
                    goal: None,
                }
            }
        }
    }

    /// The capsule's move at `self.velocity` for the coming physics step: it slides along
    /// obstacles, the robot and other people, and goes through none of them; `velocity`
    /// becomes the velocity walked. Returns where the capsule goes (`None`: it stands), for the
    /// world to set once every person has walked, so that each walker's sweeps see the others
    /// where the step began.
    pub fn walk(&mut self, physics: &PhysicsWorld, space: &QuerySpace, dt: f64) -> Option<Vector> {
        let (vx, vy) = self.velocity;
        self.wanted = self.velocity;
        if vx == 0.0 && vy == 0.0 {
            self.moved = (0.0, 0.0);
            return None;
        }
        if crate::geom::hypot_exceeds(vx, vy, 1e-3) {
            self.facing = Some((vx, vy));
        }
        // With room all round (nothing within the step and a margin), the body moves as
        // planned: the sweeps below find nothing and cost most of a crowd's step.
        let step = (vx * vx + vy * vy).sqrt() * dt;
        if self.clear > step + FREE_MARGIN {
            let t = Vector::new((vx * dt) as Real, (vy * dt) as Real, 0.0);
            self.walked += step;
            self.moved = (vx, vy);
            return Some(self.at + t);
        }
        let pos = *space.colliders.get(self.collider)?.position();
        let wish = Vector::new((vx * dt) as Real, (vy * dt) as Real, 0.0);
        // Horizontal: the slide never moves the body up or down.
        let casts = UprightCasts(physics.narrow_phase.query_dispatcher());
        let qp = body_queries(physics, space, self.collider, &casts);
        let t = match Nearby::gather(&qp, &self.shape, &pos, wish.length()) {
            Some(nearby) => slide(&nearby, &self.shape, &pos, wish),
            // More within reach than the list holds: the tree's own cast.
            None => slide(&qp, &self.shape, &pos, wish),
        };
        let step = (t.x as f64).hypot(t.y as f64);
        self.walked += step;
        self.moved = (t.x as f64 / dt, t.y as f64 / dt);
        // What the body met slows the walker: the model goes on from the velocity walked.
        self.velocity = self.moved;
        Some(pos.translation + t)
    }
}

/// Casts a move makes at most: along the wish, then along what each surface met leaves of it.
const SLIDE_CASTS: usize = 4;
/// Most colliders [`Nearby`] holds; a walker with more within its move's reach is swept
/// through the tree instead.
const NEARBY_MAX: usize = 24;

/// Where a move's casts go: the first collider a shape cast meets, and the hit (`normal1` and
/// `witness1` in the world frame, as rapier's query pipeline gives them).
trait Caster {
    /// The first hit of `shape` at `at` moving along `dir`, with its collider.
    fn cast(
        &self,
        at: &Pose,
        dir: Vector,
        shape: &dyn Shape,
        options: ShapeCastOptions,
    ) -> Option<(ColliderHandle, ShapeCastHit)>;
}

impl Caster for QueryPipeline<'_> {
    fn cast(
        &self,
        at: &Pose,
        dir: Vector,
        shape: &dyn Shape,
        options: ShapeCastOptions,
    ) -> Option<(ColliderHandle, ShapeCastHit)> {
        self.cast_shape(at, dir, shape, options)
    }
}

/// The colliders a walker's move can meet, found once for all its casts: those of the query
/// pipeline (its filter passed) whose leaves overlap the walker's box grown by the move's
/// length and the skin. A slide never takes the body farther than the move's length from
/// where it starts, and a collider lies inside its leaf, so no other can be met; each cast
/// then tries these few instead of walking the tree again with a swept box.
struct Nearby<'a> {
    qp: &'a QueryPipeline<'a>,
    found: [ColliderHandle; NEARBY_MAX],
    len: usize,
}

impl<'a> Nearby<'a> {
    /// The colliders within `reach` (m) of `shape` at `at`, or `None` when there are more
    /// than [`NEARBY_MAX`].
    fn gather(qp: &'a QueryPipeline<'a>, shape: &Capsule, at: &Pose, reach: Real) -> Option<Self> {
        let bounds = shape.compute_aabb(at).loosened(reach + SKIN + NEARBY_SLACK);
        let mut out = Nearby {
            qp,
            found: [ColliderHandle::invalid(); NEARBY_MAX],
            len: 0,
        };
        for leaf in qp.bvh.intersect_aabb(&bounds) {
            let Some((co, h)) = qp.colliders.get_unknown_gen(leaf) else {
                continue;
            };
            if !qp.filter.test(qp.bodies, h, co) {
                continue;
            }
            *out.found.get_mut(out.len)? = h;
            out.len += 1;
        }
        Some(out)
    }
}

/// Slack on [`Nearby`]'s reach, m: rounding of the boxes never leaves a collider out.
const NEARBY_SLACK: Real = 1e-3;

impl Caster for Nearby<'_> {
    fn cast(
        &self,
        at: &Pose,
        dir: Vector,
        shape: &dyn Shape,
        options: ShapeCastOptions,
    ) -> Option<(ColliderHandle, ShapeCastHit)> {
        let mut best: Option<(ColliderHandle, ShapeCastHit)> = None;
        for &h in &self.found[..self.len] {
            let Some(co) = self.qp.colliders.get(h) else {
                continue;
            };
            let pose = co.position();
            let hit = self.qp.dispatcher.cast_shapes(
                &pose.inv_mul(at),
                pose.rotation.inverse() * dir,
                co.shape(),
                shape,
                options,
            );
            if let Ok(Some(hit)) = hit
                && best.is_none_or(|(_, b)| hit.time_of_impact < b.time_of_impact)
            {
                best = Some((h, hit.transform1_by(pose)));
            }
        }
        best
    }
}

/// Moves shorter than this are not cast, m.
const SLIDE_MIN: Real = 1e-5;

/// How far a body at `start` gets of the horizontal move `wish`: cast along the move, stop
/// [`SKIN`] short of the first surface met, and go on along that surface (the part of the
/// move into it taken away), up to [`SLIDE_CASTS`] casts. Planar: people walk on a flat floor
/// and the obstacles stand upright, so the floor and slopes (rapier's character controller
/// handles both, at several times the cost) never come into it.
fn slide(qp: &impl Caster, shape: &Capsule, start: &Pose, wish: Vector) -> Vector {
    let mut moved = Vector::ZERO;
    let mut left = Vector::new(wish.x, wish.y, 0.0);
    for _ in 0..SLIDE_CASTS {
        let len = left.length();
        if len <= SLIDE_MIN {
            break;
        }
        let dir = left / len;
        let at = Pose::from_translation(moved) * *start;
        let options = ShapeCastOptions {
            target_distance: SKIN,
            stop_at_penetration: false,
            max_time_of_impact: len,
            compute_impact_geometry_on_penetration: true,
        };
        let Some((_, hit)) = qp.cast(&at, dir, shape, options) else {
            moved += left;
            break;
        };
        let go = dir * hit.time_of_impact;
        moved += go;
        left -= go;
        // The surface's normal, out of what was met (world frame), flattened: the part of
        // what is left that runs into it is taken away.
        let n = Vector::new(hit.normal1.x, hit.normal1.y, 0.0);
        let n_len = n.length();
        if n_len <= SLIDE_MIN {
            break;
        }
        let n = n / n_len;
        let into = left.dot(n);
        if into < 0.0 {
            left -= n * into;
        }
    }
    moved
}

/// Shape queries for a walking person: obstacles, the robot and the other people (never the
/// person's own capsule), so the body slides along them rather than through or into them.
fn body_queries<'a>(
    physics: &'a PhysicsWorld,
    space: &'a QuerySpace,
    me: ColliderHandle,
    cull: &'a UprightCasts<'a>,
) -> QueryPipeline<'a> {
    space.pipeline(
        cull,
        &physics.bodies,
        QueryFilter::default()
            // A member of both groups: people accept robot parts, the robot accepts people.
            .groups(InteractionGroups::new(
                GROUP_HUMAN | GROUP_ROBOT,
                GROUP_OBSTACLE | GROUP_ROBOT | GROUP_HUMAN,
                InteractionTestMode::And,
            ))
            .exclude_collider(me),
    )
}

/// Ray and shape queries against the obstacles only, as the person meets them.
pub(crate) fn obstacle_queries(physics: &PhysicsWorld) -> QueryPipeline<'_> {
    queries_of(physics, GROUP_OBSTACLE)
}

/// Queries, as a person makes them, against the colliders of `group` only.
pub(crate) fn queries_of(physics: &PhysicsWorld, group: Group) -> QueryPipeline<'_> {
    physics.broad_phase.as_query_pipeline(
        physics.narrow_phase.query_dispatcher(),
        &physics.bodies,
        &physics.colliders,
        QueryFilter::default().groups(InteractionGroups::new(
            GROUP_HUMAN,
            group,
            InteractionTestMode::And,
        )),
    )
}

fn exp_draw(rng: &mut ChaCha8Rng, mean: f64) -> f64 {
    let u: f64 = rng.random_range(1e-9..1.0);
    -mean * u.ln()
}

/// Distance to the first obstacle along `heading` from `p`, at waist height, up to `max`.
fn free_distance(physics: &PhysicsWorld, p: (f64, f64), heading: f64, max: f64) -> f64 {
    let qp = obstacle_queries(physics);
    let ray = Ray::new(
        Vector::new(p.0 as Real, p.1 as Real, 0.5),
        Vector::new(heading.cos() as Real, heading.sin() as Real, 0.0),
    );
    qp.cast_ray(&ray, max as Real, true)
        .map(|(_, t)| t as f64)
        .unwrap_or(max)
}

/// A random walker's heading, turned away from obstacles and the floor's edge ahead.
fn steer_clear(
    physics: &PhysicsWorld,
    p: (f64, f64),
    heading: f64,
    avoid: f64,
    radius: f64,
    floor_half: [f64; 2],
) -> f64 {
    let reach = avoid + radius;
    let ahead = (p.0 + heading.cos() * reach, p.1 + heading.sin() * reach);
    let off_floor =
        ahead.0.abs() > floor_half[0] - radius || ahead.1.abs() > floor_half[1] - radius;
    if off_floor {
        // Head back toward the floor's centre.
        return (-p.1).atan2(-p.0);
    }
    if free_distance(physics, p, heading, reach) >= reach {
        return heading;
    }
    // Blocked: take the freer of the two sides, in steps of 30 degrees.
    for k in 1..=6 {
        let a = (k as f64) * std::f64::consts::FRAC_PI_6;
        for cand in [heading + a, heading - a] {
            if free_distance(physics, p, cand, reach) >= reach {
                return wrap_angle(cand);
            }
        }
    }
    wrap_angle(heading + std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A world with one wall: the face x = 1, from y = -5 to 5, 2 m tall.
    fn wall() -> PhysicsWorld {
        let mut physics = PhysicsWorld::default();
        physics.insert_collider(
            ColliderBuilder::cuboid(0.5, 5.0, 1.0)
                .translation(Vector::new(1.5, 0.0, 1.0))
                .collision_groups(InteractionGroups::new(
                    GROUP_OBSTACLE,
                    Group::ALL,
                    InteractionTestMode::And,
                )),
            None,
        );
        physics.detect_collisions(&(), &());
        physics
    }

    /// A move's casts tried on the colliders near it give what the tree's own cast gives, to
    /// the bit: every person of a dense crowd round boxes and a driving robot, moved by 1 to
    /// 4 cm in a random direction at every step, slid both ways.
    #[test]
    fn a_slide_among_the_colliders_near_the_move_is_the_slide_through_the_tree() {
        let text = r#"(name: "near", sim: (duration: 10.0, seed: 5),
            vision: (source: Oracle), controller: Script([]),
            world: (floor: (size: (12.0, 12.0))),
            obstacles: [Box(center: (1.0, 1.0), size: (1.0, 3.0, 1.0)),
                        Box(center: (-2.0, -1.5), size: (2.0, 0.6, 1.2), yaw_deg: 30.0)],
            robot: (start: (x: -4.0, y: 0.0, yaw_deg: 0.0)),
            crowd: (count: 120, area: ((-5.0, -5.0), (5.0, 5.0)), seed: 9))"#;
        let scene = crate::scene::load_str(text, std::path::Path::new("near.ron")).expect("scene");
        let mut w = crate::world::World::build(&scene).expect("world");
        let dt = scene.sim.dt;
        let drive = crate::types::WheelCommand { v: 0.5, w: 0.2 };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut slid, mut met, mut crowded) = (0, 0, 0);
        for step in 0..300 {
            w.robot.apply(&mut w.physics, drive);
            w.step(dt);
            let casts = UprightCasts(w.physics.narrow_phase.query_dispatcher());
            for h in &w.people {
                let qp = body_queries(&w.physics, &w.space, h.collider, &casts);
                let pos = *w.space.colliders[h.collider].position();
                let a: Real = rng.random_range(-3.2..3.2);
                let len: Real = rng.random_range(0.01..0.04);
                let wish = Vector::new(a.cos() * len, a.sin() * len, 0.0);
                let want = slide(&qp, &h.shape, &pos, wish);
                let Some(near) = Nearby::gather(&qp, &h.shape, &pos, len) else {
                    crowded += 1;
                    continue;
                };
                let got = slide(&near, &h.shape, &pos, wish);
                assert_eq!(got, want, "person {} at step {step}", h.id);
                slid += 1;
                met += usize::from((got - wish).length() > 1e-6);
            }
        }
        // Most moves were slid both ways, and a fair share of them met someone or something.
        assert!(
            slid > 30_000 && crowded * 100 < slid,
            "{slid} slid, {crowded} crowded"
        );
        assert!(met * 20 > slid, "only {met} of {slid} moves met anything");
    }

    fn slide_from(x: Real, wish: Vector) -> Vector {
        let physics = wall();
        let qp = queries_of(&physics, GROUP_OBSTACLE);
        let shape = Capsule::new_z(0.6, 0.25);
        let start = Pose::from_translation(Vector::new(x, 0.0, 0.87));
        slide(&qp, &shape, &start, wish)
    }

    #[test]
    fn a_move_with_room_is_taken_whole() {
        let wish = Vector::new(0.1, 0.05, 0.0);
        let moved = slide_from(0.0, wish);
        assert!((moved - wish).length() < 1e-6, "{moved:?}");
    }

    #[test]
    fn a_move_into_a_wall_stops_short_of_it_and_goes_on_along_it() {
        // The body's surface 0.05 m from the wall, walking 0.1 m in and 0.1 m along.
        let moved = slide_from(0.70, Vector::new(0.1, 0.1, 0.0));
        let surface = 0.70 + moved.x + 0.25;
        assert!(surface <= 1.0 - SKIN + 1e-4, "surface at {surface}");
        assert!(surface >= 1.0 - SKIN - 1e-3, "stopped early, at {surface}");
        // Along the wall it keeps what the cut leaves: more than the half walked before the
        // wall, never more than the whole.
        assert!(moved.y > 0.05 && moved.y <= 0.1 + 1e-6, "{moved:?}");
        assert_eq!(moved.z, 0.0);
    }

    #[test]
    fn a_move_straight_at_a_wall_touching_it_goes_nowhere() {
        let start = 1.0 - 0.25 - SKIN;
        let moved = slide_from(start, Vector::new(0.05, 0.0, 0.0));
        assert!(moved.length() < 1e-3, "{moved:?}");
    }
}
