//! The person: a kinematic capsule moved by rapier's kinematic character controller, so that it
//! slides along walls and never passes through an obstacle.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::control::{CharacterLength, KinematicCharacterController};
use rapier3d::parry::shape::Capsule;
use rapier3d::prelude::*;

use super::{GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, build::UD_HUMAN};
use crate::geom::wrap_angle;
use crate::scene::{HumanDef, MotionDef, RandomWalkDef, WaypointDef};

/// Height of the capsule's bottom above the floor, m: a small gap keeps the floor out of the
/// character controller's sweeps.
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
    Path {
        waypoints: Vec<WaypointDef>,
        next: usize,
        pause_left: f64,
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

/// The person's rapier handles and walking state.
#[derive(Debug, Clone)]
pub struct Human {
    /// The kinematic body.
    pub body: RigidBodyHandle,
    /// The capsule collider.
    pub collider: ColliderHandle,
    /// The scene's description of the person.
    pub def: HumanDef,
    /// Walking direction, rad.
    pub heading: f64,
    /// Distance walked so far, m.
    pub walked: f64,
    /// Half extents of the floor, m: a random walk turns back before the edge.
    floor_half: [f64; 2],
    shape: Capsule,
    controller: KinematicCharacterController,
    motion: Motion,
    clock: f64,
}

impl Human {
    /// Adds the person to `physics`; `seed` drives the random walk.
    pub fn build(
        physics: &mut PhysicsWorld,
        def: &HumanDef,
        floor_size: [f64; 2],
        seed: u64,
    ) -> Human {
        let half = (def.height / 2.0 - def.radius) as Real;
        let shape = Capsule::new_z(half, def.radius as Real);
        let z = FOOT_CLEARANCE + def.height / 2.0;
        let body = physics.insert_body(RigidBodyBuilder::kinematic_position_based().translation(
            Vector::new(def.start.x as Real, def.start.y as Real, z as Real),
        ));
        let collider = physics.insert_collider(
            ColliderBuilder::capsule_z(half, def.radius as Real)
                .collision_groups(InteractionGroups::new(
                    GROUP_HUMAN,
                    GROUP_ROBOT | GROUP_OBSTACLE,
                    InteractionTestMode::And,
                ))
                .user_data(UD_HUMAN),
            Some(body),
        );
        let controller = KinematicCharacterController {
            up: Vector::Z,
            offset: CharacterLength::Absolute(0.01),
            slide: true,
            snap_to_ground: None,
            autostep: None,
            ..KinematicCharacterController::default()
        };
        let motion = match &def.motion {
            MotionDef::Stand => Motion::Stand,
            MotionDef::Path(w) => Motion::Path {
                waypoints: w.clone(),
                next: 0,
                pause_left: 0.0,
            },
            MotionDef::Driven => Motion::Driven(0.0, 0.0),
            MotionDef::Replay(samples) => Motion::Replay {
                samples: samples.clone(),
                next: 0,
                v: (0.0, 0.0),
            },
            MotionDef::RandomWalk(r) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
                let next_turn = exp_draw(&mut rng, r.turn_every);
                Motion::Random {
                    def: r.clone(),
                    next_turn,
                    rng: Box::new(rng),
                }
            }
        };
        Human {
            body,
            collider,
            def: def.clone(),
            heading: def.start.yaw_deg.to_radians(),
            walked: 0.0,
            floor_half: [floor_size[0] / 2.0, floor_size[1] / 2.0],
            shape,
            controller,
            motion,
            clock: 0.0,
        }
    }

    /// Position of the person's axis on the floor, m.
    pub fn position(&self, physics: &PhysicsWorld) -> (f64, f64) {
        let t = physics.bodies[self.body].translation();
        (t.x as f64, t.y as f64)
    }

    /// True once a path's last waypoint has been reached and its pause served.
    pub fn finished(&self) -> bool {
        match &self.motion {
            Motion::Path {
                waypoints,
                next,
                pause_left,
            } => *next >= waypoints.len() && *pause_left <= 0.0,
            Motion::Stand => true,
            Motion::Random { .. } | Motion::Driven(..) => false,
            Motion::Replay { samples, next, v } => *next >= samples.len() && *v == (0.0, 0.0),
        }
    }

    /// True while the person is walking (not standing or pausing).
    pub fn is_walking(&self) -> bool {
        match &self.motion {
            Motion::Path {
                waypoints,
                next,
                pause_left,
            } => *next < waypoints.len() && *pause_left <= 0.0,
            Motion::Stand => false,
            Motion::Random { .. } => true,
            Motion::Driven(vx, vy) | Motion::Replay { v: (vx, vy), .. } => *vx != 0.0 || *vy != 0.0,
        }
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

    /// Moves the capsule for the coming physics step.
    pub fn walk(&mut self, physics: &mut PhysicsWorld, dt: f64) {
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
        let (x, y) = self.position(physics);
        let step = self.def.speed * dt;
        let desired = match &mut self.motion {
            Motion::Stand => return,
            Motion::Driven(vx, vy) | Motion::Replay { v: (vx, vy), .. } => {
                if *vx == 0.0 && *vy == 0.0 {
                    return;
                }
                self.heading = vy.atan2(*vx);
                (*vx * dt, *vy * dt)
            }
            Motion::Path {
                waypoints,
                next,
                pause_left,
            } => {
                if *pause_left > 0.0 {
                    *pause_left -= dt;
                    return;
                }
                let Some(wp) = waypoints.get(*next) else {
                    return;
                };
                let (dx, dy) = (wp.x - x, wp.y - y);
                let d = dx.hypot(dy);
                if d <= step.max(1e-9) {
                    *next += 1;
                    *pause_left = wp.pause;
                    (dx, dy)
                } else {
                    self.heading = dy.atan2(dx);
                    (dx / d * step, dy / d * step)
                }
            }
            Motion::Random {
                def,
                next_turn,
                rng,
            } => {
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
                (self.heading.cos() * step, self.heading.sin() * step)
            }
        };
        let qp = obstacle_queries(physics);
        let pos = *physics.bodies[self.body].position();
        let moved = self.controller.move_shape(
            dt as Real,
            &qp,
            &self.shape,
            &pos,
            Vector::new(desired.0 as Real, desired.1 as Real, 0.0),
            |_| {},
        );
        let mut t = moved.translation;
        t.z = 0.0;
        self.walked += (t.x as f64).hypot(t.y as f64);
        if let Some(b) = physics.bodies.get_mut(self.body) {
            b.set_next_kinematic_translation(pos.translation + t);
        }
    }
}

/// Ray and shape queries against the obstacles only, as the person meets them.
fn obstacle_queries(physics: &PhysicsWorld) -> QueryPipeline<'_> {
    physics.broad_phase.as_query_pipeline(
        physics.narrow_phase.query_dispatcher(),
        &physics.bodies,
        &physics.colliders,
        QueryFilter::default().groups(InteractionGroups::new(
            GROUP_HUMAN,
            GROUP_OBSTACLE,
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
