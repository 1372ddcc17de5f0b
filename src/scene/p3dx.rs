//! The Pioneer 3-DX's fixed dimensions: the parts of the robot a scene does not set (its
//! `RobotDef` sets wheel radius, track, body size and mass). Plain numbers, here below the
//! world so that the validator's footprints and the world's bodies read the same values;
//! re-exported from `world::robot`.

/// Wheel width, m (the P3-DX's tyres are about 5 cm wide).
pub const WHEEL_WIDTH: f64 = 0.05;
/// Mass of one drive wheel, kg (taken out of the chassis mass).
pub const WHEEL_MASS: f64 = 0.5;
/// Radius of the rear caster ball, m.
pub const CASTER_RADIUS: f64 = 0.04;
/// Forward offset of the chassis box's centre from the axle, m (negative: behind).
pub const CHASSIS_OFFSET_X: f64 = -0.04;
/// Height of the chassis' underside above the floor, m.
pub const CHASSIS_CLEARANCE: f64 = 0.06;

/// The rectangle that holds the chassis and both wheels of `robot`, in its base frame (x
/// forward from the axle, y left): (back edge, front edge, half the width), m. The P3-DX's
/// 0.455 x 0.381 m body, 0.0975 m wheels and 0.33 m track where a size is not positive.
pub fn outline(robot: &super::RobotDef) -> (f64, f64, f64) {
    let pos = |v: f64, d: f64| if v.is_finite() && v > 0.0 { v } else { d };
    let len = pos(robot.body_size[0], 0.455);
    let width = pos(robot.body_size[1], 0.381);
    let r = pos(robot.wheel_radius, 0.0975);
    let track = pos(robot.track, 0.33);
    (
        (CHASSIS_OFFSET_X - len / 2.0).min(-r),
        (CHASSIS_OFFSET_X + len / 2.0).max(r),
        (width / 2.0).max(track / 2.0 + WHEEL_WIDTH / 2.0),
    )
}
