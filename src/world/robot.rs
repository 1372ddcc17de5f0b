//! The Pioneer 3-DX: a chassis on two motorized revolute wheel joints and a rear caster.

use rapier3d::prelude::*;

use super::{GROUP_FLOOR, GROUP_HUMAN, GROUP_OBSTACLE, GROUP_ROBOT, build::UD_ROBOT};
use crate::geom::Pose2;
use crate::scene::RobotDef;
use crate::types::WheelCommand;

pub use crate::scene::p3dx::{
    CASTER_RADIUS, CHASSIS_CLEARANCE, CHASSIS_OFFSET_X, WHEEL_MASS, WHEEL_WIDTH,
};

/// Converts a body twist to (left, right) wheel speeds, rad/s, for a differential drive of
/// wheel radius `r` and track `track`. When a wheel would exceed `max_wheel_speed`, both are
/// scaled down together, which keeps the path's curvature.
pub fn wheel_speeds(cmd: WheelCommand, r: f64, track: f64, max_wheel_speed: f64) -> (f64, f64) {
    let v = if cmd.v.is_finite() { cmd.v } else { 0.0 };
    let w = if cmd.w.is_finite() { cmd.w } else { 0.0 };
    let left = (v - w * track / 2.0) / r;
    let right = (v + w * track / 2.0) / r;
    let top = left.abs().max(right.abs());
    if top > max_wheel_speed {
        let k = max_wheel_speed / top;
        (left * k, right * k)
    } else {
        (left, right)
    }
}

/// The robot's rapier handles and drive parameters.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The chassis body (origin at axle height, between the wheels).
    pub chassis: RigidBodyHandle,
    /// The left drive wheel.
    pub left_wheel: RigidBodyHandle,
    /// The right drive wheel.
    pub right_wheel: RigidBodyHandle,
    /// The left wheel's joint.
    pub left_joint: ImpulseJointHandle,
    /// The right wheel's joint.
    pub right_joint: ImpulseJointHandle,
    /// Every collider of the robot: chassis, caster, wheels.
    pub colliders: Vec<ColliderHandle>,
    /// The chassis box collider.
    pub chassis_collider: ColliderHandle,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Track, m.
    pub track: f64,
    /// Wheel speed limit, rad/s.
    pub max_wheel_speed: f64,
    /// Motor gain.
    pub motor_gain: f64,
    /// Chassis extents, m.
    pub body_size: [f64; 3],
}

fn groups() -> InteractionGroups {
    // The robot's parts collide with everything but each other.
    InteractionGroups::new(
        GROUP_ROBOT,
        GROUP_OBSTACLE | GROUP_FLOOR | GROUP_HUMAN,
        InteractionTestMode::And,
    )
}

impl Robot {
    /// Adds the robot to `physics` at its start pose.
    pub fn build(physics: &mut PhysicsWorld, def: &RobotDef) -> Robot {
        let r = def.wheel_radius;
        let [len, width, height] = def.body_size;
        let start = Pose2::new(def.start.x, def.start.y, def.start.yaw_deg.to_radians());
        let chassis_mass = (def.mass - 2.0 * WHEEL_MASS).max(def.mass * 0.5);

        let chassis = physics.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Self::chassis_pose(start, r))
                .can_sleep(false),
        );
        let mut colliders = Vec::new();
        // Chassis box: its underside clears the floor by CHASSIS_CLEARANCE.
        let box_z = CHASSIS_CLEARANCE + height / 2.0 - r;
        // The body sits a little behind the axle, as the P3-DX's does, so that its weight
        // rests on the rear caster instead of rocking on the axle.
        let chassis_collider = physics.insert_collider(
            ColliderBuilder::cuboid(
                (len / 2.0) as Real,
                (width / 2.0) as Real,
                (height / 2.0) as Real,
            )
            .translation(Vector::new(CHASSIS_OFFSET_X as Real, 0.0, box_z as Real))
            .mass(chassis_mass as Real)
            .friction(0.5)
            .collision_groups(groups())
            .user_data(UD_ROBOT),
            Some(chassis),
        );
        colliders.push(chassis_collider);
        // Rear caster: a frictionless ball touching the floor.
        let caster = physics.insert_collider(
            ColliderBuilder::ball(CASTER_RADIUS as Real)
                .translation(Vector::new(
                    (CHASSIS_OFFSET_X - len / 2.0 + CASTER_RADIUS + 0.02) as Real,
                    0.0,
                    (CASTER_RADIUS - r) as Real,
                ))
                .mass(0.1)
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups())
                .user_data(UD_ROBOT),
            Some(chassis),
        );
        colliders.push(caster);

        let mut wheel = |side: f64| {
            let offset = Vector::new(0.0, (side * def.track / 2.0) as Real, 0.0);
            let pose = Self::chassis_pose(start, r) * Pose::from_translation(offset);
            let body = physics.insert_body(RigidBodyBuilder::dynamic().pose(pose).can_sleep(false));
            // Two colliders per wheel. The floor sees a ball of the wheel's radius: one contact
            // point, as a real tyre's patch, so turning in place does not scrub across the
            // tread. Obstacles and the person see the true cylinder (parry's cylinders lie
            // along their local y, the axle: no rotation needed).
            let col = physics.insert_collider(
                ColliderBuilder::ball(r as Real)
                    .mass(WHEEL_MASS as Real)
                    .friction(1.0)
                    .collision_groups(InteractionGroups::new(
                        GROUP_ROBOT,
                        GROUP_FLOOR,
                        InteractionTestMode::And,
                    ))
                    .user_data(UD_ROBOT),
                Some(body),
            );
            let rim = physics.insert_collider(
                ColliderBuilder::cylinder((WHEEL_WIDTH / 2.0) as Real, r as Real)
                    .mass(0.0)
                    .friction(0.5)
                    .collision_groups(InteractionGroups::new(
                        GROUP_ROBOT,
                        GROUP_OBSTACLE | GROUP_HUMAN,
                        InteractionTestMode::And,
                    ))
                    .user_data(UD_ROBOT),
                Some(body),
            );
            let joint = RevoluteJointBuilder::new(Vector::Y)
                .local_anchor1(offset)
                .local_anchor2(Vector::ZERO)
                .motor_velocity(0.0, def.motor_gain as Real)
                .contacts_enabled(false);
            let jh = physics.impulse_joints.insert(chassis, body, joint, true);
            (body, [col, rim], jh)
        };
        let (left_wheel, lc, left_joint) = wheel(1.0);
        let (right_wheel, rc, right_joint) = wheel(-1.0);
        colliders.extend(lc);
        colliders.extend(rc);

        Robot {
            chassis,
            left_wheel,
            right_wheel,
            left_joint,
            right_joint,
            colliders,
            chassis_collider,
            wheel_radius: r,
            track: def.track,
            max_wheel_speed: def.max_wheel_speed,
            motor_gain: def.motor_gain,
            body_size: def.body_size,
        }
    }

    fn chassis_pose(base: Pose2, r: f64) -> Pose {
        Pose::from_parts(
            Vector::new(base.x as Real, base.y as Real, r as Real),
            Rotation::from_rotation_z(base.yaw as Real),
        )
    }

    /// Sets the wheel motors' target speeds from a body twist.
    pub fn apply(&self, physics: &mut PhysicsWorld, cmd: WheelCommand) {
        let (l, r) = wheel_speeds(cmd, self.wheel_radius, self.track, self.max_wheel_speed);
        for (jh, speed) in [(self.left_joint, l), (self.right_joint, r)] {
            if let Some(j) = physics.impulse_joints.get_mut(jh, true) {
                j.data
                    .set_motor_velocity(JointAxis::AngX, speed as Real, self.motor_gain as Real);
            }
        }
    }

    /// Wheel rotation angles (left, right) relative to the chassis, rad, in (-pi, pi]:
    /// positive rolls the robot forward.
    pub fn wheel_angles(&self, physics: &PhysicsWorld) -> (f64, f64) {
        let c = physics.bodies[self.chassis].rotation();
        let angle = |w: RigidBodyHandle| {
            let rel = c.inverse() * *physics.bodies[w].rotation();
            // Twist about the axle (local y) of the relative rotation.
            2.0 * (rel.y as f64).atan2(rel.w as f64)
        };
        (
            crate::geom::wrap_angle(angle(self.left_wheel)),
            crate::geom::wrap_angle(angle(self.right_wheel)),
        )
    }

    /// Ground-truth 3-D pose of the base frame (on the floor, between the wheels).
    pub fn base_pose(&self, physics: &PhysicsWorld) -> Pose {
        let p = physics.bodies[self.chassis].position();
        let down = p.rotation * Vector::new(0.0, 0.0, -self.wheel_radius as Real);
        Pose::from_parts(p.translation + down, p.rotation)
    }

    /// Ground-truth planar pose of the base.
    pub fn pose(&self, physics: &PhysicsWorld) -> Pose2 {
        let p = self.base_pose(physics);
        let fwd = p.rotation * Vector::X;
        Pose2::new(
            p.translation.x as f64,
            p.translation.y as f64,
            (fwd.y as f64).atan2(fwd.x as f64),
        )
    }

    /// Puts the robot at `pose`, at rest (wheels keep their targets).
    pub fn place(&self, physics: &mut PhysicsWorld, pose: Pose2) {
        let cp = Self::chassis_pose(pose, self.wheel_radius);
        let set = |physics: &mut PhysicsWorld, h: RigidBodyHandle, p: Pose| {
            if let Some(b) = physics.bodies.get_mut(h) {
                b.set_position(p, true);
                b.set_linvel(Vector::ZERO, true);
                b.set_angvel(Vector::ZERO, true);
            }
        };
        set(physics, self.chassis, cp);
        for (h, side) in [(self.left_wheel, 1.0), (self.right_wheel, -1.0)] {
            let off = Vector::new(0.0, (side * self.track / 2.0) as Real, 0.0);
            set(physics, h, cp * Pose::from_translation(off));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twist_to_wheels() {
        let (l, r) = wheel_speeds(WheelCommand { v: 0.5, w: 0.0 }, 0.0975, 0.33, 12.3);
        assert!((l - 0.5 / 0.0975).abs() < 1e-9 && (r - l).abs() < 1e-12);
        let (l, r) = wheel_speeds(WheelCommand { v: 0.0, w: 1.0 }, 0.0975, 0.33, 12.3);
        assert!((r - 0.165 / 0.0975).abs() < 1e-9 && (l + r).abs() < 1e-12);
    }

    #[test]
    fn clamping_keeps_curvature() {
        let cmd = WheelCommand { v: 2.0, w: 2.0 };
        let (l0, r0) = wheel_speeds(cmd, 0.1, 0.3, 1e9);
        let (l, r) = wheel_speeds(cmd, 0.1, 0.3, 12.3);
        assert!((r.abs().max(l.abs()) - 12.3).abs() < 1e-9);
        assert!((l / r - l0 / r0).abs() < 1e-12);
        let (l, r) = wheel_speeds(
            WheelCommand {
                v: f64::NAN,
                w: 0.0,
            },
            0.1,
            0.3,
            12.3,
        );
        assert_eq!((l, r), (0.0, 0.0));
    }
}
