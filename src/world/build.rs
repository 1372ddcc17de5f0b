//! SceneDef to rapier bodies and colliders.

use rapier3d::prelude::*;

use super::{GROUP_FLOOR, GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, Human, Robot, World};
use crate::scene::solid::Footprint;
use crate::scene::{ObstacleDef, SceneDef};

/// Collider user data of the floor.
pub const UD_FLOOR: u128 = 1;
/// Collider user data of the robot's parts.
pub const UD_ROBOT: u128 = 2;
/// Collider user data of the person of id 0; person `id` has `UD_PERSON0 + id` (above every
/// obstacle's).
pub const UD_PERSON0: u128 = 1 << 64;
/// Collider user data of obstacle 0; obstacle i has `UD_OBSTACLE0 + i`.
pub const UD_OBSTACLE0: u128 = 16;

/// Rapier solver iterations per step.
pub const SOLVER_ITERATIONS: usize = 1;
/// Rapier's inner projected Gauss-Seidel iterations per solver iteration.
pub const PGS_ITERATIONS: usize = 8;

/// Thickness of the floor slab, m (its top is at z = 0).
pub const FLOOR_THICKNESS: f64 = 0.1;

/// The collider of an obstacle's solid ([`crate::scene::solid`]), placed in the world.
pub fn obstacle_collider(o: &ObstacleDef) -> ColliderBuilder {
    let s = o.solid();
    let (x, y, z) = (
        s.center[0] as Real,
        s.center[1] as Real,
        s.half_height() as Real,
    );
    match s.footprint {
        // Sides over tiles::PIECE become a compound of pieces (issue 14: f32 contacts).
        Footprint::Rect { half } => {
            super::tiles::cuboid(2.0 * half[0], 2.0 * half[1], 2.0 * s.half_height()).position(
                Pose::from_parts(
                    Vector::new(x, y, z),
                    Rotation::from_rotation_z(s.yaw as Real),
                ),
            )
        }
        // parry's cylinders stand along y: tip them up onto z.
        Footprint::Disc { radius } => {
            ColliderBuilder::cylinder(s.half_height() as Real, radius as Real).position(
                Pose::from_parts(
                    Vector::new(x, y, z),
                    Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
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
    let (target, bystanders) = crate::scene::people::resolve_checked(scene)?;
    let floor_size = scene.world.floor.size;
    let mut people = Vec::with_capacity(bystanders.len() + 1);
    people.extend(
        target
            .iter()
            .chain(&bystanders)
            .map(|h| Human::build(&mut physics, h, floor_size, scene.sim.seed)),
    );

    let leaves = vec![None; people.len()];
    let person_colliders: Vec<ColliderHandle> = people.iter().map(|h| h.collider).collect();
    let space = super::space::QuerySpace::build(
        &physics.colliders,
        &person_colliders,
        &robot.colliders,
        super::PERSON_LEAF_MARGIN,
    )?;
    let in_rapier = vec![Some(0); people.len()];
    let mut world = World {
        physics,
        robot,
        target: target.as_ref().map(|_| 0),
        people,
        pedestrians: scene.pedestrians.clone(),
        crowd: Default::default(),
        floor,
        obstacles,
        time: 0.0,
        steps: 0,
        contacts: Default::default(),
        new_contacts: Vec::new(),
        touching: Vec::new(),
        scratch: Vec::new(),
        moves: Vec::new(),
        ahead: None,
        leaves,
        leaf_margin: Some(super::PERSON_LEAF_MARGIN),
        chassis_before: (Vector::ZERO, Vector::ZERO, Vector::ZERO),
        space,
        in_rapier,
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
