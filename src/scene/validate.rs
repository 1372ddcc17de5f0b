//! Range checks on a parsed scene. Each failure names the full field path, the value and the
//! bound; [`ValidationError::locate`] adds the file and the place in it.

use super::footprint::Shape;
use super::*;

/// Largest image side of any camera, px.
pub const MAX_IMAGE_SIDE: u32 = 4096;
/// Most obstacles in a scene.
pub const MAX_OBSTACLES: usize = 10_000;
/// Most waypoints in a path, or steps in a script.
pub const MAX_LIST: usize = 100_000;
/// Longest run, simulated seconds (one week).
pub const MAX_DURATION: f64 = 7.0 * 24.0 * 3600.0;
/// Most physics steps in a run.
pub const MAX_STEPS: u64 = 100_000_000;
/// Most laser rays per scan.
pub const MAX_LASER_STEPS: u32 = 100_000;
/// Largest floor side, m.
pub const MAX_FLOOR_SIDE: f64 = 10_000.0;
/// Longest scene name, bytes: the name is the output folder's, and most file systems take
/// at most 255 bytes in one.
pub const MAX_NAME_BYTES: usize = 255;
/// Names of the follower's states, as `expect.must_enter` takes them.
pub const STATE_NAMES: [&str; 4] = ["Search", "Follow", "Avoid", "Reacquire"];

pub use super::invalid::ValidationError;

type VResult = std::result::Result<(), ValidationError>;

fn fail(field: impl Into<String>, message: String) -> VResult {
    Err(ValidationError {
        field: field.into(),
        message,
        limit: false,
    })
}

fn limit(field: impl Into<String>, message: String) -> VResult {
    Err(ValidationError {
        field: field.into(),
        message,
        limit: true,
    })
}

fn finite(field: &str, v: f64) -> VResult {
    if v.is_finite() {
        Ok(())
    } else {
        fail(field, format!("must be a finite number, got {v}"))
    }
}

fn positive(field: &str, v: f64) -> VResult {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be > 0, got {v}"))
    }
}

fn non_negative(field: &str, v: f64) -> VResult {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be >= 0, got {v}"))
    }
}

fn at_most(field: &str, v: f64, max: f64) -> VResult {
    if v <= max {
        Ok(())
    } else {
        fail(field, format!("must be <= {max}, got {v}"))
    }
}

fn color(field: &str, c: &Rgb) -> VResult {
    for (i, &v) in c.iter().enumerate() {
        let f = format!("{field}[{i}]");
        finite(&f, v as f64)?;
        if !(0.0..=1.0).contains(&v) {
            return fail(f, format!("must be in 0..1, got {v}"));
        }
    }
    Ok(())
}

fn point(field: &str, p: &[f64]) -> VResult {
    for (i, &v) in p.iter().enumerate() {
        finite(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

fn pose(field: &str, p: &PoseDef) -> VResult {
    finite(&format!("{field}.x"), p.x)?;
    finite(&format!("{field}.y"), p.y)?;
    finite(&format!("{field}.yaw_deg"), p.yaw_deg)
}

/// The tracker's ranges (`vision.tracker.*`).
fn tracker(t: &TrackerDef) -> VResult {
    let f = |n: &str| format!("vision.tracker.{n}");
    positive(&f("gate"), t.gate)?;
    non_negative(&f("gate_speed"), t.gate_speed)?;
    non_negative(&f("gate_bearing"), t.gate_bearing)?;
    non_negative(&f("coast"), t.coast)?;
    positive(&f("alpha"), t.alpha)?;
    at_most(&f("alpha"), t.alpha, 1.0)?;
    non_negative(&f("beta"), t.beta)?;
    if t.beta > t.alpha {
        return fail(
            f("beta"),
            format!(
                "must be <= vision.tracker.alpha = {} (or the velocity overshoots), got {}",
                t.alpha, t.beta
            ),
        );
    }
    positive(&f("max_speed"), t.max_speed)?;
    finite(&f("size_ratio"), t.size_ratio)?;
    if t.size_ratio <= 1.0 {
        return fail(
            f("size_ratio"),
            format!("must be > 1, got {}", t.size_ratio),
        );
    }
    positive(&f("color_tolerance"), t.color_tolerance)?;
    non_negative(&f("size_weight"), t.size_weight)?;
    non_negative(&f("color_weight"), t.color_weight)
}

fn mount(field: &str, m: &MountDef) -> VResult {
    finite(&format!("{field}.x"), m.x)?;
    finite(&format!("{field}.y"), m.y)?;
    non_negative(&format!("{field}.z"), m.z)?;
    finite(&format!("{field}.yaw_deg"), m.yaw_deg)?;
    let p = format!("{field}.pitch_deg");
    finite(&p, m.pitch_deg)?;
    if m.pitch_deg.abs() >= 90.0 {
        return fail(p, format!("must be within -90..90, got {}", m.pitch_deg));
    }
    Ok(())
}

/// Checks that a sensor rate is a whole number of physics steps, and not above the physics rate.
fn rate(field: &str, hz: f64, dt: f64) -> VResult {
    positive(field, hz)?;
    let steps = 1.0 / (hz * dt);
    if steps < 1.0 - 1e-6 {
        return limit(
            field,
            format!(
                "{hz} Hz is above the physics rate of {:.6} Hz (1 / sim.dt)",
                1.0 / dt
            ),
        );
    }
    if (steps - steps.round()).abs() > 1e-3 * steps.max(1.0) {
        return fail(
            field,
            format!(
                "must be a whole number of physics steps: {hz} Hz is {steps:.4} steps of {dt} s"
            ),
        );
    }
    Ok(())
}

fn image(field: &str, w: u32, h: u32) -> VResult {
    for (name, v) in [("width", w), ("height", h)] {
        let f = format!("{field}.{name}");
        if v == 0 {
            return fail(f, "must be > 0, got 0".into());
        }
        if v > MAX_IMAGE_SIDE {
            return limit(f, format!("{v} px, at most {MAX_IMAGE_SIDE}"));
        }
    }
    Ok(())
}

fn fov(field: &str, deg: f64, max: f64) -> VResult {
    positive(field, deg)?;
    if deg >= max {
        return fail(field, format!("must be < {max}, got {deg}"));
    }
    Ok(())
}

/// The people a scene file lists, with their field paths: `human`, then `people[i]`.
fn listed(s: &SceneDef) -> impl Iterator<Item = (String, &HumanDef)> {
    s.human.iter().map(|h| ("human".to_string(), h)).chain(
        s.people
            .iter()
            .enumerate()
            .map(|(i, h)| (format!("people[{i}]"), h)),
    )
}

/// Checks that neither the robot nor any listed person starts inside an obstacle, the robot
/// or another person: rapier would push them out at the first step, or wedge them in.
/// Footprints as in [`footprint`](super::footprint); touching is allowed.
fn starts_clear(s: &SceneDef) -> VResult {
    let robot = Shape::robot(&s.robot);
    for (i, o) in s.obstacles.iter().enumerate() {
        let shape = Shape::obstacle(o);
        if robot.overlaps(&shape) {
            return fail(
                "robot.start",
                format!(
                    "puts the robot inside obstacles[{i}] ({}): the robot's {:.3} x {:.3} m footprint at ({}, {}) overlaps it",
                    describe(o),
                    s.robot.body_size[0],
                    s.robot.body_size[1],
                    s.robot.start.x,
                    s.robot.start.y
                ),
            );
        }
    }
    let people: Vec<(String, &HumanDef, Shape)> = listed(s)
        .map(|(field, h)| (field, h, Shape::human(h)))
        .collect();
    for (k, (field, h, hs)) in people.iter().enumerate() {
        for (i, o) in s.obstacles.iter().enumerate() {
            if hs.overlaps(&Shape::obstacle(o)) {
                return fail(
                    format!("{field}.start"),
                    format!(
                        "puts the person inside obstacles[{i}] ({}): a disc of {field}.radius = {} at ({}, {}) overlaps it",
                        describe(o),
                        h.radius,
                        h.start.x,
                        h.start.y
                    ),
                );
            }
        }
        if hs.overlaps(&robot) {
            return fail(
                format!("{field}.start"),
                format!(
                    "puts the person on the robot: a disc of {field}.radius = {} at ({}, {}) overlaps the robot's footprint at ({}, {})",
                    h.radius, h.start.x, h.start.y, s.robot.start.x, s.robot.start.y
                ),
            );
        }
        for (other, _, os) in &people[..k] {
            if hs.overlaps(os) {
                return fail(
                    format!("{field}.start"),
                    format!(
                        "puts the person on {other}: their discs at ({}, {}) overlap",
                        h.start.x, h.start.y
                    ),
                );
            }
        }
    }
    Ok(())
}

/// Checks that the robot starts, and every listed person starts and walks, on the floor
/// (centred on the origin): off it the robot falls and the person walks on air.
fn on_floor(s: &SceneDef) -> VResult {
    let [sx, sy] = s.world.floor.size;
    let inside = |x: f64, y: f64| x.abs() <= sx / 2.0 && y.abs() <= sy / 2.0;
    let off = |what: &str, x: f64, y: f64| {
        format!(
            "puts {what} at ({x}, {y}), off the {sx} x {sy} m floor (x within ±{}, y within ±{}); make world.floor.size larger",
            sx / 2.0,
            sy / 2.0
        )
    };
    let r = &s.robot.start;
    if !inside(r.x, r.y) {
        return fail("robot.start", off("the robot", r.x, r.y));
    }
    for (field, h) in listed(s) {
        if !inside(h.start.x, h.start.y) {
            return fail(
                format!("{field}.start"),
                off("the person", h.start.x, h.start.y),
            );
        }
        if let MotionDef::Path(wps) | MotionDef::Cycle(wps) = &h.motion {
            for (i, w) in wps.iter().enumerate() {
                if !inside(w.x, w.y) {
                    return fail(format!("{field}.motion[{i}]"), off("a waypoint", w.x, w.y));
                }
            }
        }
    }
    if let Some(c) = &s.crowd {
        let ((x0, y0), (x1, y1)) = c.area;
        if !inside(x0, y0) || !inside(x1, y1) {
            return fail(
                "crowd.area",
                off(
                    "a corner of the crowd's area",
                    if inside(x0, y0) { x1 } else { x0 },
                    if inside(x0, y0) { y1 } else { y0 },
                ),
            );
        }
    }
    Ok(())
}

/// Checks `people`, `crowd` and `pedestrians`: one target at most, unique ids, a bounded
/// number of people, ranges; then draws the crowd (it may not fit its area).
fn people_checks(s: &SceneDef) -> VResult {
    let mut targets = 0usize;
    if s.human.is_some() {
        targets += 1;
    }
    for (i, h) in s.people.iter().enumerate() {
        let field = format!("people[{i}]");
        person(&field, h)?;
        if h.role == Some(people::Role::Target) {
            targets += 1;
            if targets > 1 {
                return fail(
                    format!("{field}.role"),
                    "a second target: the scene has one already (`human` or an earlier people entry with role: Target)".into(),
                );
            }
        }
    }
    let crowd = s.crowd.as_ref().map_or(0, |c| c.count as usize);
    let total = s.people.len() + crowd + usize::from(s.human.is_some());
    if total > people::MAX_PEOPLE {
        return limit(
            if crowd > 0 { "crowd.count" } else { "people" },
            format!("{total} people, at most {}", people::MAX_PEOPLE),
        );
    }
    let mut ids = std::collections::BTreeMap::new();
    for (field, h) in listed(s) {
        if let Some(id) = h.id {
            if id == 0 {
                return fail(
                    format!("{field}.id"),
                    "must be >= 1, got 0 (0 means nobody in labels)".into(),
                );
            }
            if let Some(first) = ids.insert(id, field.clone()) {
                return fail(
                    format!("{field}.id"),
                    format!("{id} is {first}'s id already"),
                );
            }
        }
    }
    if let Some(c) = &s.crowd {
        let ((x0, y0), (x1, y1)) = c.area;
        for (k, v) in [
            ("area[0][0]", x0),
            ("area[0][1]", y0),
            ("area[1][0]", x1),
            ("area[1][1]", y1),
        ] {
            finite(&format!("crowd.{k}"), v)?;
        }
        non_negative("crowd.speed[0]", c.speed.0)?;
        non_negative("crowd.speed[1]", c.speed.1)?;
        at_most("crowd.speed[1]", c.speed.1, 10.0)?;
        if c.speed.1 < c.speed.0 {
            return fail(
                "crowd.speed",
                format!(
                    "must be (low, high) with low <= high, got ({}, {})",
                    c.speed.0, c.speed.1
                ),
            );
        }
        positive("crowd.radius", c.radius)?;
        at_most("crowd.radius", c.radius, 1.0)?;
        finite("crowd.look_alike", c.look_alike)?;
        if !(0.0..=1.0).contains(&c.look_alike) {
            return fail(
                "crowd.look_alike",
                format!("must be in 0..1, got {}", c.look_alike),
            );
        }
        if c.goals > 1000 {
            return limit("crowd.goals", format!("{} goals, at most 1000", c.goals));
        }
    }
    let m = &s.pedestrians;
    positive("pedestrians.relaxation_time", m.relaxation_time)?;
    for (k, v) in [
        ("goal_factor", m.goal_factor),
        ("social_factor", m.social_factor),
        ("lambda", m.lambda),
        ("n", m.n),
        ("n_prime", m.n_prime),
        ("obstacle_factor", m.obstacle_factor),
        ("group_factor", m.group_factor),
    ] {
        non_negative(&format!("pedestrians.{k}"), v)?;
        at_most(&format!("pedestrians.{k}"), v, 1000.0)?;
    }
    positive("pedestrians.gamma", m.gamma)?;
    positive("pedestrians.obstacle_sigma", m.obstacle_sigma)?;
    at_most("pedestrians.obstacle_sigma", m.obstacle_sigma, 10.0)?;
    positive("pedestrians.max_speed_factor", m.max_speed_factor)?;
    at_most("pedestrians.max_speed_factor", m.max_speed_factor, 10.0)?;
    positive("pedestrians.cutoff", m.cutoff)?;
    at_most("pedestrians.cutoff", m.cutoff, 100.0)?;
    positive("pedestrians.stuck_after", m.stuck_after)?;
    positive("pedestrians.rate_hz", m.rate_hz)?;
    at_most("pedestrians.rate_hz", m.rate_hz, 10_000.0)?;
    // The crowd is drawn here so that a crowd that does not fit is an error at load time.
    people::resolve(s)?;
    Ok(())
}

fn describe(o: &ObstacleDef) -> String {
    match o {
        ObstacleDef::Box(b) => format!("Box at ({}, {})", b.center[0], b.center[1]),
        ObstacleDef::Cylinder(c) => format!("Cylinder at ({}, {})", c.center[0], c.center[1]),
        ObstacleDef::Wall(w) => format!(
            "Wall from ({}, {}) to ({}, {})",
            w.from[0], w.from[1], w.to[0], w.to[1]
        ),
    }
}

/// Checks one person's fields; `p` is the field path (`human`, `people[3]`).
fn person(p: &str, h: &HumanDef) -> VResult {
    let f = |name: &str| format!("{p}.{name}");
    pose(&f("start"), &h.start)?;
    positive(&f("radius"), h.radius)?;
    positive(&f("height"), h.height)?;
    if h.height <= 2.0 * h.radius {
        return fail(
            f("height"),
            format!(
                "must be > 2 * {p}.radius = {}, got {}",
                2.0 * h.radius,
                h.height
            ),
        );
    }
    color(&f("shirt_color"), &h.shirt_color)?;
    color(&f("legs_color"), &h.legs_color)?;
    color(&f("head_color"), &h.head_color)?;
    non_negative(&f("speed"), h.speed)?;
    at_most(&f("speed"), h.speed, 10.0)?;
    match &h.motion {
        MotionDef::Stand => {}
        MotionDef::Path(wps) | MotionDef::Cycle(wps) => {
            if wps.is_empty() {
                let kind = if matches!(h.motion, MotionDef::Cycle(_)) {
                    "Cycle"
                } else {
                    "Path"
                };
                return fail(f("motion"), format!("a {kind} needs at least one waypoint"));
            }
            if wps.len() > MAX_LIST {
                return limit(
                    f("motion"),
                    format!("{} waypoints, at most {MAX_LIST}", wps.len()),
                );
            }
            let mut length = 0.0;
            let (mut px, mut py) = (h.start.x, h.start.y);
            for (i, w) in wps.iter().enumerate() {
                finite(&format!("{p}.motion[{i}].x"), w.x)?;
                finite(&format!("{p}.motion[{i}].y"), w.y)?;
                non_negative(&format!("{p}.motion[{i}].pause"), w.pause)?;
                length += (w.x - px).hypot(w.y - py);
                (px, py) = (w.x, w.y);
            }
            let pauses: f64 = wps.iter().map(|w| w.pause).sum();
            if length < 1e-6 && pauses == 0.0 {
                return fail(
                    f("motion"),
                    "the path has no length and no pause: nothing would move".into(),
                );
            }
            if length > 0.0 && h.speed == 0.0 {
                return fail(
                    f("speed"),
                    "must be > 0 for a Path of non-zero length, got 0".into(),
                );
            }
        }
        MotionDef::RandomWalk(rw) => {
            positive(&f("motion.turn_every"), rw.turn_every)?;
            non_negative(&f("motion.max_turn_deg"), rw.max_turn_deg)?;
            at_most(&f("motion.max_turn_deg"), rw.max_turn_deg, 180.0)?;
            positive(&f("motion.avoid_distance"), rw.avoid_distance)?;
        }
        MotionDef::Driven => {}
        MotionDef::Replay(samples) => replay_samples(p, samples)?,
    }
    Ok(())
}

/// Checks every field of a scene.
pub fn validate(s: &SceneDef) -> VResult {
    if s.name.trim().is_empty() {
        return fail("name", "must not be empty".into());
    }
    if s.name.len() > MAX_NAME_BYTES {
        return limit(
            "name",
            format!("{} bytes, at most {MAX_NAME_BYTES}", s.name.len()),
        );
    }
    if let Some(c) = s.name.chars().find(|c| c.is_control()) {
        return fail(
            "name",
            format!(
                "names the output folder and must not hold control characters, got {c:?} in {:?}",
                s.name
            ),
        );
    }
    if s.name.contains(['/', '\\']) || s.name == "." || s.name == ".." {
        return fail(
            "name",
            format!(
                "names the output folder and must not be a path, got {:?}",
                s.name
            ),
        );
    }
    let dt = s.sim.dt;
    positive("sim.dt", dt)?;
    at_most("sim.dt", dt, 0.1)?;
    positive("sim.duration", s.sim.duration)?;
    if s.sim.duration > MAX_DURATION {
        return limit(
            "sim.duration",
            format!("{} s, at most {MAX_DURATION} s", s.sim.duration),
        );
    }
    let steps = s.sim.duration / dt;
    if steps > MAX_STEPS as f64 {
        return limit(
            "sim.duration",
            format!("{steps:.0} physics steps of {dt} s, at most {MAX_STEPS}"),
        );
    }

    rate("sim.control_hz", s.sim.control_hz, dt)?;

    for (i, v) in s.world.floor.size.iter().enumerate() {
        let f = format!("world.floor.size[{i}]");
        positive(&f, *v)?;
        if *v > MAX_FLOOR_SIDE {
            return limit(f, format!("{v} m, at most {MAX_FLOOR_SIDE} m"));
        }
    }
    color("world.floor.color", &s.world.floor.color)?;

    if s.obstacles.len() > MAX_OBSTACLES {
        return limit(
            "obstacles",
            format!("{} obstacles, at most {MAX_OBSTACLES}", s.obstacles.len()),
        );
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        let f = format!("obstacles[{i}]");
        match o {
            ObstacleDef::Box(b) => {
                point(&format!("{f}.center"), &b.center)?;
                for (k, v) in b.size.iter().enumerate() {
                    positive(&format!("{f}.size[{k}]"), *v)?;
                }
                finite(&format!("{f}.yaw_deg"), b.yaw_deg)?;
                color(&format!("{f}.color"), &b.color)?;
            }
            ObstacleDef::Cylinder(c) => {
                point(&format!("{f}.center"), &c.center)?;
                positive(&format!("{f}.radius"), c.radius)?;
                positive(&format!("{f}.height"), c.height)?;
                color(&format!("{f}.color"), &c.color)?;
            }
            ObstacleDef::Wall(w) => {
                point(&format!("{f}.from"), &w.from)?;
                point(&format!("{f}.to"), &w.to)?;
                let len = (w.to[0] - w.from[0]).hypot(w.to[1] - w.from[1]);
                if len <= 1e-6 {
                    return fail(
                        format!("{f}.to"),
                        "must differ from `from`: the wall has no length".into(),
                    );
                }
                positive(&format!("{f}.height"), w.height)?;
                positive(&format!("{f}.thickness"), w.thickness)?;
                color(&format!("{f}.color"), &w.color)?;
            }
        }
    }

    let r = &s.robot;
    pose("robot.start", &r.start)?;
    positive("robot.wheel_radius", r.wheel_radius)?;
    positive("robot.track", r.track)?;
    for (k, v) in r.body_size.iter().enumerate() {
        positive(&format!("robot.body_size[{k}]"), *v)?;
    }
    if r.track > r.body_size[1] + 0.2 {
        return fail(
            "robot.track",
            format!(
                "must be at most robot.body_size[1] + 0.2 = {}, got {}",
                r.body_size[1] + 0.2,
                r.track
            ),
        );
    }
    positive("robot.mass", r.mass)?;
    positive("robot.max_wheel_speed", r.max_wheel_speed)?;
    positive("robot.motor_gain", r.motor_gain)?;
    color("robot.color", &r.color)?;

    if let Some(h) = &s.human {
        person("human", h)?;
        if h.role == Some(people::Role::Bystander) {
            return fail(
                "human.role",
                "the `human` is the target: leave role out, or list a bystander in `people`".into(),
            );
        }
    }
    people_checks(s)?;

    on_floor(s)?;
    starts_clear(s)?;

    if let ControllerDef::Script(steps) = &s.controller {
        if steps.len() > MAX_LIST {
            return limit(
                "controller",
                format!("{} steps, at most {MAX_LIST}", steps.len()),
            );
        }
        for (i, st) in steps.iter().enumerate() {
            positive(&format!("controller[{i}].duration"), st.duration)?;
            finite(&format!("controller[{i}].v"), st.v)?;
            finite(&format!("controller[{i}].w"), st.w)?;
        }
    }

    let so = &s.sonar;
    positive("sonar.range_max", so.range_max)?;
    at_most("sonar.range_max", so.range_max, 1000.0)?;
    non_negative("sonar.half_cone_deg", so.half_cone_deg)?;
    at_most("sonar.half_cone_deg", so.half_cone_deg, 45.0)?;
    non_negative("sonar.height", so.height)?;
    at_most("sonar.height", so.height, 10.0)?;

    let l = &s.laser;
    mount("laser.mount", &l.mount)?;
    positive("laser.fov_deg", l.fov_deg)?;
    at_most("laser.fov_deg", l.fov_deg, 360.0)?;
    if l.steps < 2 {
        return fail("laser.steps", format!("must be >= 2, got {}", l.steps));
    }
    if l.steps > MAX_LASER_STEPS {
        return limit(
            "laser.steps",
            format!("{} rays, at most {MAX_LASER_STEPS}", l.steps),
        );
    }
    non_negative("laser.range_min", l.range_min)?;
    positive("laser.range_max", l.range_max)?;
    at_most("laser.range_max", l.range_max, 1000.0)?;
    if l.range_min >= l.range_max {
        return fail(
            "laser.range_min",
            format!(
                "must be < laser.range_max = {}, got {}",
                l.range_max, l.range_min
            ),
        );
    }
    rate("laser.rate_hz", l.rate_hz, dt)?;
    non_negative("laser.noise_std", l.noise_std)?;
    finite("laser.dropout", l.dropout)?;
    if !(0.0..=1.0).contains(&l.dropout) {
        return fail(
            "laser.dropout",
            format!("must be in 0..1, got {}", l.dropout),
        );
    }

    let c = &s.camera;
    mount("camera.mount", &c.mount)?;
    image("camera", c.width, c.height)?;
    fov("camera.hfov_deg", c.hfov_deg, 180.0)?;
    positive("camera.near", c.near)?;
    positive("camera.far", c.far)?;
    if c.far <= c.near {
        return fail(
            "camera.far",
            format!("must be > camera.near = {}, got {}", c.near, c.far),
        );
    }
    rate("camera.rate_hz", c.rate_hz, dt)?;

    let o = &s.overview;
    image("overview", o.width, o.height)?;
    fov("overview.hfov_deg", o.hfov_deg, 180.0)?;
    match &o.mode {
        OverviewMode::Top => {}
        OverviewMode::Fixed(f) => {
            point("overview.mode.eye", &f.eye)?;
            point("overview.mode.target", &f.target)?;
            let d: f64 = (0..3).map(|i| (f.eye[i] - f.target[i]).powi(2)).sum();
            if d < 1e-12 {
                return fail("overview.mode.target", "must differ from `eye`".into());
            }
        }
        OverviewMode::Chase(c) => {
            positive("overview.mode.distance", c.distance)?;
            positive("overview.mode.height", c.height)?;
        }
    }

    if s.vision.min_blob_pixels == 0 {
        return fail("vision.min_blob_pixels", "must be >= 1, got 0".into());
    }
    // issue 16: the target tracker
    tracker(&s.vision.tracker)?;

    let f = &s.follower;
    positive("follower.follow_distance", f.follow_distance)?;
    positive("follower.obstacle_range", f.obstacle_range)?;
    if f.obstacle_range >= f.follow_distance {
        return fail(
            "follower.obstacle_range",
            format!(
                "must be < follower.follow_distance = {} (or the person is taken for an obstacle), got {}",
                f.follow_distance, f.obstacle_range
            ),
        );
    }
    positive("follower.obstacle_sector_deg", f.obstacle_sector_deg)?;
    at_most("follower.obstacle_sector_deg", f.obstacle_sector_deg, 180.0)?;
    positive("follower.heading_tolerance_deg", f.heading_tolerance_deg)?;
    at_most(
        "follower.heading_tolerance_deg",
        f.heading_tolerance_deg,
        90.0,
    )?;
    positive("follower.speed_gain", f.speed_gain)?;
    positive("follower.turn_gain", f.turn_gain)?;
    positive("follower.max_speed", f.max_speed)?;
    positive("follower.max_turn_rate", f.max_turn_rate)?;
    positive("follower.fast_speed", f.fast_speed)?;
    non_negative("follower.dummy_margin", f.dummy_margin)?;
    positive("follower.arrive_radius", f.arrive_radius)?;
    non_negative("follower.lost_after", f.lost_after)?;
    positive("follower.search_turn_rate", f.search_turn_rate)?;
    non_negative("follower.person_radius", f.person_radius)?;
    positive("follower.stop_distance", f.stop_distance)?;
    if f.stop_distance >= f.obstacle_range {
        return fail(
            "follower.stop_distance",
            format!(
                "must be < follower.obstacle_range = {} (or the robot stops before it plans a way round), got {}",
                f.obstacle_range, f.stop_distance
            ),
        );
    }
    positive("follower.cluster_gap", f.cluster_gap)?;
    positive("follower.avoid_timeout", f.avoid_timeout)?;
    non_negative("follower.replan_hold", f.replan_hold)?;
    positive("follower.max_accel", f.max_accel)?;
    positive("follower.max_turn_accel", f.max_turn_accel)?;
    // issue 17: the avoidance strategy and the safety layer
    match &f.avoidance {
        AvoidanceDef::DummyPoint => {}
        AvoidanceDef::Vfh(v) => {
            positive("follower.avoidance.sector_deg", v.sector_deg)?;
            at_most("follower.avoidance.sector_deg", v.sector_deg, 90.0)?;
            positive("follower.avoidance.window", v.window)?;
            non_negative("follower.avoidance.safety_distance", v.safety_distance)?;
            positive("follower.avoidance.block_distance", v.block_distance)?;
            positive("follower.avoidance.free_distance", v.free_distance)?;
            if v.free_distance < v.block_distance {
                return fail(
                    "follower.avoidance.free_distance",
                    format!(
                        "must be >= follower.avoidance.block_distance = {}, got {}",
                        v.block_distance, v.free_distance
                    ),
                );
            }
            for (n, w) in [
                ("target_weight", v.target_weight),
                ("heading_weight", v.heading_weight),
                ("previous_weight", v.previous_weight),
            ] {
                non_negative(&format!("follower.avoidance.{n}"), w)?;
            }
        }
        AvoidanceDef::PotentialField(p) => {
            positive("follower.avoidance.influence", p.influence)?;
            non_negative("follower.avoidance.repulsion", p.repulsion)?;
            non_negative("follower.avoidance.minimum_force", p.minimum_force)?;
        }
    }
    let g = &f.safety;
    positive("follower.safety.decel", g.decel)?;
    non_negative("follower.safety.latency", g.latency)?;
    non_negative("follower.safety.horizon", g.horizon)?;
    at_most("follower.safety.horizon", g.horizon, 10.0)?;
    non_negative("follower.safety.margin", g.margin)?;
    non_negative("follower.safety.slow_distance", g.slow_distance)?;
    non_negative("follower.safety.back_off_distance", g.back_off_distance)?;
    non_negative("follower.safety.back_speed", g.back_speed)?;
    non_negative("follower.safety.yield_distance", g.yield_distance)?;
    non_negative("follower.safety.yield_speed", g.yield_speed)?;
    non_negative("follower.safety.walker_lead", g.walker_lead)?;
    at_most("follower.safety.walker_lead", g.walker_lead, 10.0)?;

    if let Some(e) = &s.expect {
        if let Some(v) = e.min_clearance {
            finite("expect.min_clearance", v)?;
        }
        if let Some([lo, hi]) = e.final_distance {
            non_negative("expect.final_distance[0]", lo)?;
            finite("expect.final_distance[1]", hi)?;
            if hi < lo {
                return fail(
                    "expect.final_distance[1]",
                    format!("must be >= expect.final_distance[0] = {lo}, got {hi}"),
                );
            }
        }
        for (i, st) in e.must_enter.iter().enumerate() {
            if !STATE_NAMES.contains(&st.as_str()) {
                return fail(
                    format!("expect.must_enter[{i}]"),
                    format!("must be one of {}, got {st:?}", STATE_NAMES.join(", ")),
                );
            }
        }
        if let Some(v) = e.max_lost_seconds {
            non_negative("expect.max_lost_seconds", v)?;
        }
        if let Some(v) = e.max_wrong_person_seconds {
            non_negative("expect.max_wrong_person_seconds", v)?;
        }
        if let Some(v) = e.reacquire_within {
            non_negative("expect.reacquire_within", v)?;
        }
    }
    // Bounds the physics, laser and renderer hold (issue 14).
    super::bounds::check(s)
}

/// Most samples in a `Replay` motion: an hour of a gamepad changing every physics step.
pub const MAX_REPLAY_SAMPLES: usize = 216_000;

/// A `Replay` motion's samples: finite, times from 0 in order, speeds at most 10 m/s.
fn replay_samples(p: &str, samples: &[(f64, f64, f64)]) -> VResult {
    if samples.len() > MAX_REPLAY_SAMPLES {
        return limit(
            format!("{p}.motion"),
            format!("{} samples, at most {MAX_REPLAY_SAMPLES}", samples.len()),
        );
    }
    let mut last = 0.0;
    for (i, &(t, vx, vy)) in samples.iter().enumerate() {
        non_negative(&format!("{p}.motion[{i}].t"), t)?;
        finite(&format!("{p}.motion[{i}].vx"), vx)?;
        finite(&format!("{p}.motion[{i}].vy"), vy)?;
        if t < last {
            return fail(
                format!("{p}.motion[{i}].t"),
                format!("times must not decrease, got {t} after {last}"),
            );
        }
        at_most(&format!("{p}.motion[{i}] speed"), vx.hypot(vy), 10.0)?;
        last = t;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    fn err(text: &str) -> String {
        crate::scene::load_str(text, Path::new("t.ron"))
            .expect_err(text)
            .to_string()
    }

    #[test]
    fn defaults_are_valid() {
        let s = crate::scene::load_str("(name: \"d\")", Path::new("t.ron")).expect("minimal scene");
        assert_eq!(s.robot.wheel_radius, 0.0975);
        assert_eq!(s.follower.follow_distance, 1.0);
        assert_eq!(s.laser.steps, 683);
        assert!(s.human.is_none());
    }

    #[test]
    fn a_crowd_area_error_is_located_at_its_element() {
        let e = err("(name: \"d\", crowd: (count: 0, area: ((-6.0, -6.0), (12.0, NaN))))");
        assert!(
            e.starts_with("t.ron:1:59: crowd.area[1][1] must be a finite number, got NaN"),
            "{e}"
        );
        let e = err("(name: \"d\", crowd: (count: 0, speed: (-1.0, 1.0)))");
        assert!(
            e.starts_with("t.ron:1:39: crowd.speed[0] must be >= 0"),
            "{e}"
        );
    }

    #[test]
    fn the_pushes_rate_is_positive_and_gives_whole_steps() {
        assert!(
            err("(name: \"d\", pedestrians: (rate_hz: 0.0))")
                .contains("pedestrians.rate_hz must be > 0, got 0")
        );
        let p = crate::scene::PedestrianDef::default();
        assert_eq!(p.steps_per_push(1.0 / 60.0), 3);
        let every = crate::scene::PedestrianDef {
            rate_hz: 240.0,
            ..p
        };
        assert_eq!(every.steps_per_push(1.0 / 60.0), 1);
    }

    #[test]
    fn the_rear_sonar_ring_is_off_by_default_and_checked() {
        let s = crate::scene::load_str("(name: \"d\")", Path::new("t.ron")).expect("minimal");
        assert!(!s.sonar.rear);
        let e = err("(name: \"d\", sonar: (rear: true, half_cone_deg: 60.0))");
        assert!(
            e.contains("sonar.half_cone_deg must be <= 45, got 60"),
            "{e}"
        );
        let e = err("(name: \"d\", sonar: (range_max: 0.0))");
        assert!(e.contains("sonar.range_max must be > 0, got 0"), "{e}");
        let e = err("(name: \"d\", sonar: (height: -0.1))");
        assert!(e.contains("sonar.height must be >= 0"), "{e}");
        let e = err("(name: \"d\", follower: (safety: (walker_lead: -0.25)))");
        assert!(
            e.contains("follower.safety.walker_lead must be >= 0"),
            "{e}"
        );
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        assert!(
            err("(name: \"d\", sim: (dt: NaN))")
                .contains("sim.dt must be a finite number, got NaN")
        );
        assert!(
            err("(name: \"d\", robot: (track: inf))")
                .contains("robot.track must be a finite number, got inf")
        );
    }

    #[test]
    fn obstacle_range_must_stay_under_follow_distance() {
        let e = err("(name: \"d\", follower: (follow_distance: 0.2, obstacle_range: 0.5))");
        assert!(
            e.contains("follower.obstacle_range must be < follower.follow_distance = 0.2"),
            "{e}"
        );
        let e = err("(name: \"d\", follower: (stop_distance: 0.5))");
        assert!(
            e.contains("follower.stop_distance must be < follower.obstacle_range = 0.5"),
            "{e}"
        );
    }

    #[test]
    fn rates_must_be_whole_steps_and_under_physics_rate() {
        let e = err("(name: \"d\", sim: (dt: 0.01, control_hz: 20.0), camera: (rate_hz: 15.0))");
        assert!(
            e.contains("camera.rate_hz must be a whole number of physics steps"),
            "{e}"
        );
        let e = err("(name: \"d\", laser: (rate_hz: 120.0))");
        assert!(e.contains("laser.rate_hz exceeds the limit"), "{e}");
    }

    #[test]
    fn limits_are_named() {
        let e = err("(name: \"d\", camera: (width: 100000))");
        assert!(
            e.contains("camera.width exceeds the limit: 100000 px, at most 4096"),
            "{e}"
        );
        let e = err("(name: \"d\", sim: (duration: 1e12))");
        assert!(e.contains("sim.duration exceeds the limit"), "{e}");
    }

    #[test]
    fn indexed_fields_are_named() {
        let e = err(
            "(name: \"d\", obstacles: [Box(center: (1.0, 1.0)), Cylinder(center: (2.0, 2.0), radius: -1.0)])",
        );
        assert!(e.contains("obstacles[1].radius must be > 0, got -1"), "{e}");
        let e = err("(name: \"d\", expect: (must_enter: [\"Follow\", \"Dance\"]))");
        assert!(e.contains("expect.must_enter[1] must be one of"), "{e}");
    }
}
