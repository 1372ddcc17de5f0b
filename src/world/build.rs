//! SceneDef to rapier bodies and colliders.

use rapier3d::prelude::*;

use super::{GROUP_FLOOR, GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, Human, Robot, World};
use crate::scene::{ObstacleDef, SceneDef};

/// Collider user data of the floor.
pub const UD_FLOOR: u128 = 1;
/// Collider user data of the robot's parts.
pub const UD_ROBOT: u128 = 2;
/// Collider user data of the person.
pub const UD_HUMAN: u128 = 3;
/// Collider user data of obstacle 0; obstacle i has `UD_OBSTACLE0 + i`.
pub const UD_OBSTACLE0: u128 = 16;

/// Rapier solver iterations per step.
pub const SOLVER_ITERATIONS: usize = 1;
/// Rapier's inner projected Gauss-Seidel iterations per solver iteration.
pub const PGS_ITERATIONS: usize = 8;

/// Thickness of the floor slab, m (its top is at z = 0).
pub const FLOOR_THICKNESS: f64 = 0.1;

/// The planar footprint of an obstacle as a rapier collider builder, placed in the world.
pub fn obstacle_collider(o: &ObstacleDef) -> ColliderBuilder {
    match o {
        // Sides over tiles::PIECE become a compound of pieces (issue 14: f32 contacts).
        ObstacleDef::Box(b) => {
            super::tiles::cuboid(b.size[0], b.size[1], b.size[2]).position(Pose::from_parts(
                Vector::new(
                    b.center[0] as Real,
                    b.center[1] as Real,
                    (b.size[2] / 2.0) as Real,
                ),
                Rotation::from_rotation_z(b.yaw_deg.to_radians() as Real),
            ))
        }
        ObstacleDef::Cylinder(c) => {
            // parry's cylinders stand along y: tip them up onto z.
            ColliderBuilder::cylinder((c.height / 2.0) as Real, c.radius as Real).position(
                Pose::from_parts(
                    Vector::new(
                        c.center[0] as Real,
                        c.center[1] as Real,
                        (c.height / 2.0) as Real,
                    ),
                    Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
                ),
            )
        }
        ObstacleDef::Wall(w) => {
            let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
            let len = dx.hypot(dy);
            // The slab runs half a thickness past each end so that walls meeting at a corner close it.
            super::tiles::cuboid(len + w.thickness, w.thickness, w.height).position(
                Pose::from_parts(
                    Vector::new(
                        ((w.from[0] + w.to[0]) / 2.0) as Real,
                        ((w.from[1] + w.to[1]) / 2.0) as Real,
                        (w.height / 2.0) as Real,
                    ),
                    Rotation::from_rotation_z(dy.atan2(dx) as Real),
                ),
            )
        }
    }
}

/// Builds the world of a scene.
pub fn build(scene: &SceneDef) -> crate::Result<World> {
    // Z is up (REP 103); rapier's default gravity points down its y.
    let mut physics = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.81),
        ..PhysicsWorld::default()
    };
    physics.integration_parameters.dt = scene.sim.dt as Real;
    // With rapier's defaults (4 solver iterations, 1 inner PGS iteration) a stopped P3-DX
    // creeps, about 5 mm/s and 0.01 rad/s (measured), as its wheel motors and contacts fight.
    // One solver iteration of 8 inner PGS iterations holds it still (under 1e-4 rad/s) and is
    // also the cheapest setting measured (benches/physics.rs).
    physics.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
    physics.integration_parameters.num_internal_pgs_iterations = PGS_ITERATIONS;

    let [sx, sy] = scene.world.floor.size;
    let floor = physics.insert_collider(
        ColliderBuilder::cuboid(
            (sx / 2.0) as Real,
            (sy / 2.0) as Real,
            (FLOOR_THICKNESS / 2.0) as Real,
        )
        .translation(Vector::new(0.0, 0.0, (-FLOOR_THICKNESS / 2.0) as Real))
        .friction(1.0)
        .collision_groups(InteractionGroups::new(
            GROUP_FLOOR,
            GROUP_ROBOT,
            InteractionTestMode::And,
        ))
        .user_data(UD_FLOOR),
        None,
    );
    let obstacles = scene
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            physics.insert_collider(
                obstacle_collider(o)
                    .friction(0.5)
                    .collision_groups(InteractionGroups::new(
                        GROUP_OBSTACLE,
                        GROUP_ROBOT | GROUP_HUMAN,
                        InteractionTestMode::And,
                    ))
                    .user_data(UD_OBSTACLE0 + i as u128),
                None,
            )
        })
        .collect();
    let robot = Robot::build(&mut physics, &scene.robot);
    let human = scene
        .human
        .as_ref()
        .map(|h| Human::build(&mut physics, h, scene.world.floor.size, scene.sim.seed));

    let mut world = World {
        physics,
        robot,
        human,
        floor,
        obstacles,
        time: 0.0,
        steps: 0,
        contacts: Default::default(),
        new_contacts: Vec::new(),
        touching: Vec::new(),
        scratch: Vec::new(),
    };
    // Rapier's query structures are empty until updated: without this, a scan taken before
    // the first step would see nothing.
    world.refresh_queries();
    // Issue 14: a start pose touching an obstacle (validation allows it) is not a contact the
    // robot began: what it touches at the start is "touching" before the first step.
    world.touching = super::touch::touching_at_start(
        &world.physics.colliders,
        &world.robot.colliders,
        &world.obstacles,
    );
    Ok(world)
}
