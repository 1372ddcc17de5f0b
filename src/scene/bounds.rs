//! Bounds that the physics, the laser and the renderer hold (issue 14), checked after the
//! range checks of [`validate`](mod@super::validate).
//!
//! Measured, not guessed (tests/issue14.rs holds each): rapier and parry run in f32, where a
//! coordinate of 1e300 is infinite (the wall vanishes from the laser and from contacts) and a
//! wall of 1e20 m panics inside parry's EPA. Within these bounds every obstacle stops the
//! person within 5 cm of its face (sides over 20 m are built of pieces, see
//! `world::tiles`), the laser sees it, and f32 rendering keeps about 1 mm of
//! precision at the largest coordinate.

use super::invalid::ValidationError;
use super::*;

/// Longest side of one piece, m: single cuboids up to 30 m held the person within 2.3 cm of
/// the face (measured), and every shipped scene's obstacles stay one shape (the longest wall,
/// 10.1 m, among them), so their runs are unchanged.
pub const PIECE: f64 = 20.0;

/// How many pieces along a side of `len` metres.
pub fn piece_count(len: f64) -> usize {
    (len / PIECE).ceil().max(1.0) as usize
}

/// Pieces of a cuboid of half-extents `hx`, `hy` (planar) built by `world::tiles::cuboid`: 1 when both
/// sides are at most [`PIECE`], else the ring of pieces round its edge.
pub fn pieces_of(sx: f64, sy: f64) -> usize {
    let (nx, ny) = (piece_count(sx), piece_count(sy));
    if nx <= 2 || ny <= 2 {
        nx * ny
    } else {
        2 * nx + 2 * ny - 4
    }
}

/// Largest |x| or |y| of any obstacle point, camera eye or target, m: twice the half-side of
/// the largest floor.
pub const MAX_COORD: f64 = 10_000.0;
/// Longest planar side of a box or wall (and its thickness), m: the largest floor's side.
pub const MAX_SIDE: f64 = 10_000.0;
/// Largest cylinder radius, m (a cylinder is one shape: 1 km holds the person within 2 cm,
/// 10 km let it 8 cm in).
pub const MAX_RADIUS: f64 = 1_000.0;
/// Tallest obstacle, m.
pub const MAX_HEIGHT: f64 = 1_000.0;
/// Most collision pieces in all the obstacles together ([`pieces_of`]):
/// about 100 bytes each.
pub const MAX_PIECES: usize = 1_000_000;
/// Largest |yaw| or |pitch| of any pose or mount, degrees (ten turns): past it f32 angles
/// lose their meaning, and at 1e300 they overflow.
pub const MAX_ANGLE_DEG: f64 = 3_600.0;
/// Largest sensor mount offset from the robot's base, m.
pub const MAX_MOUNT: f64 = 10.0;
/// Largest robot part (body side, wheel radius, track), m, and the person's radius.
pub const MAX_BODY: f64 = 10.0;
/// Tallest person, m.
pub const MAX_PERSON_HEIGHT: f64 = 10.0;

type VResult = std::result::Result<(), ValidationError>;

fn err(field: impl Into<String>, message: String, limit: bool) -> VResult {
    Err(ValidationError {
        field: field.into(),
        message,
        limit,
    })
}

/// `|v| <= max`, else a range error on `field`.
fn within(field: &str, v: f64, max: f64, unit: &str) -> VResult {
    if v.abs() <= max {
        Ok(())
    } else {
        err(
            field,
            format!("must be within ±{max} {unit}, got {v}"),
            false,
        )
    }
}

fn xy(field: &str, p: &[f64]) -> VResult {
    for (i, &v) in p.iter().enumerate() {
        within(&format!("{field}[{i}]"), v, MAX_COORD, "m")?;
    }
    Ok(())
}

fn at_most(field: &str, v: f64, max: f64) -> VResult {
    if v <= max {
        Ok(())
    } else {
        err(field, format!("must be <= {max} m, got {v}"), false)
    }
}

/// Checks a pose's numbers: coordinates within ±[`MAX_COORD`], yaw within
/// ±[`MAX_ANGLE_DEG`]. Shared by scene poses and the `--pose` argument.
pub fn pose(field: &str, x: f64, y: f64, yaw_deg: f64) -> VResult {
    within(&format!("{field}.x"), x, MAX_COORD, "m")?;
    within(&format!("{field}.y"), y, MAX_COORD, "m")?;
    within(
        &format!("{field}.yaw_deg"),
        yaw_deg,
        MAX_ANGLE_DEG,
        "degrees",
    )
}

fn mount(field: &str, m: &MountDef) -> VResult {
    within(&format!("{field}.x"), m.x, MAX_MOUNT, "m")?;
    within(&format!("{field}.y"), m.y, MAX_MOUNT, "m")?;
    within(&format!("{field}.z"), m.z, MAX_MOUNT, "m")?;
    within(
        &format!("{field}.yaw_deg"),
        m.yaw_deg,
        MAX_ANGLE_DEG,
        "degrees",
    )
}

/// Checks the bounds of this module. Runs after the range checks, so every number is finite.
pub fn check(s: &SceneDef) -> VResult {
    let mut pieces = 0usize;
    for (i, o) in s.obstacles.iter().enumerate() {
        let f = format!("obstacles[{i}]");
        match o {
            ObstacleDef::Box(b) => {
                xy(&format!("{f}.center"), &b.center)?;
                at_most(&format!("{f}.size[0]"), b.size[0], MAX_SIDE)?;
                at_most(&format!("{f}.size[1]"), b.size[1], MAX_SIDE)?;
                at_most(&format!("{f}.size[2]"), b.size[2], MAX_HEIGHT)?;
                within(&format!("{f}.yaw_deg"), b.yaw_deg, MAX_ANGLE_DEG, "degrees")?;
                pieces += pieces_of(b.size[0], b.size[1]);
            }
            ObstacleDef::Cylinder(c) => {
                xy(&format!("{f}.center"), &c.center)?;
                at_most(&format!("{f}.radius"), c.radius, MAX_RADIUS)?;
                at_most(&format!("{f}.height"), c.height, MAX_HEIGHT)?;
                pieces += 1;
            }
            ObstacleDef::Wall(w) => {
                xy(&format!("{f}.from"), &w.from)?;
                xy(&format!("{f}.to"), &w.to)?;
                let len = (w.to[0] - w.from[0]).hypot(w.to[1] - w.from[1]);
                if len + w.thickness > MAX_SIDE {
                    return err(
                        format!("{f}.to"),
                        format!(
                            "makes the wall {len} m long (plus thickness {}): must be <= {MAX_SIDE} m",
                            w.thickness
                        ),
                        false,
                    );
                }
                at_most(&format!("{f}.thickness"), w.thickness, MAX_SIDE)?;
                at_most(&format!("{f}.height"), w.height, MAX_HEIGHT)?;
                pieces += pieces_of(len + w.thickness, w.thickness);
            }
        }
    }
    if pieces > MAX_PIECES {
        return err(
            "obstacles",
            format!(
                "{pieces} collision pieces of at most {} m a side, at most {MAX_PIECES} (fewer or smaller obstacles)",
                PIECE
            ),
            true,
        );
    }
    let r = &s.robot;
    pose("robot.start", r.start.x, r.start.y, r.start.yaw_deg)?;
    at_most("robot.wheel_radius", r.wheel_radius, MAX_BODY)?;
    at_most("robot.track", r.track, MAX_BODY)?;
    for (k, v) in r.body_size.iter().enumerate() {
        at_most(&format!("robot.body_size[{k}]"), *v, MAX_BODY)?;
    }
    if let Some(h) = &s.human {
        pose("human.start", h.start.x, h.start.y, h.start.yaw_deg)?;
        at_most("human.radius", h.radius, MAX_BODY)?;
        at_most("human.height", h.height, MAX_PERSON_HEIGHT)?;
        super::path_check::check(h, &s.obstacles)?;
    }
    for (i, h) in s.people.iter().enumerate() {
        let field = format!("people[{i}]");
        pose(
            &format!("{field}.start"),
            h.start.x,
            h.start.y,
            h.start.yaw_deg,
        )?;
        at_most(&format!("{field}.radius"), h.radius, MAX_BODY)?;
        at_most(&format!("{field}.height"), h.height, MAX_PERSON_HEIGHT)?;
        super::path_check::check_at(&field, h, &s.obstacles)?;
    }
    mount("laser.mount", &s.laser.mount)?;
    mount("camera.mount", &s.camera.mount)?;
    match &s.overview.mode {
        OverviewMode::Top => {}
        OverviewMode::Fixed(v) => {
            xy("overview.mode.eye", &v.eye)?;
            xy("overview.mode.target", &v.target)?;
        }
        OverviewMode::Chase(c) => {
            at_most("overview.mode.distance", c.distance, MAX_COORD)?;
            at_most("overview.mode.height", c.height, MAX_COORD)?;
        }
    }
    Ok(())
}

/// A scene check that failed after the run's overrides were applied: the override is to
/// blame (`--duration` for `sim.duration`), an [`Error::Arg`](crate::Error::Arg) naming it.
pub fn override_error(v: ValidationError) -> crate::Error {
    let arg = if v.field.starts_with("sim.duration") {
        "--duration"
    } else {
        "scene (with the run's options)"
    };
    let kind = if v.limit { "exceeds the limit:" } else { "" };
    crate::Error::Arg {
        arg,
        message: format!("{} {kind} {}", v.field, v.message).replace("  ", " "),
    }
}
