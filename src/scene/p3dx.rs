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
