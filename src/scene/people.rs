//! Several people in a scene (issue 16): roles, how a person heeds the robot, the pedestrian
//! model's parameters, a seeded crowd generator, and the one place where the scene's people are
//! resolved into the target and the bystanders, with their ids.
//!
//! `human` stays the shorthand for the target. A scene may instead list the target in
//! `people` with `role: Target`; loading moves it into `human` ([`normalize`]), so the rest of
//! the program finds the target in one place. Ids: explicit ids first; then the target, when
//! it has none, takes the smallest free id from 1; then the bystanders without one (the
//! `people` list in order, then the crowd) take the next free ids.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::footprint::Shape;
use super::invalid::ValidationError;
use super::{HumanDef, MotionDef, PoseDef, Rgb, SceneDef, WaypointDef};

/// Most people in a scene: the target, `people` and the crowd together.
pub const MAX_PEOPLE: usize = 1000;

/// Mixed into the scene seed for the crowd's draws when the crowd has no seed of its own.
const CROWD_SEED_SALT: u64 = 0x4352_4f57_445f_5345; // "CROWD_SE"

/// Attempts at a free start (or goal) per generated person before the crowd gives up.
const PLACE_TRIES: usize = 400;

/// Gap kept between a generated person's start and anything else on the floor, m.
const START_GAP: f64 = 0.1;

/// What a person is to the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Role {
    /// The person the robot follows (at most one).
    Target,
    /// Anyone else: an obstacle that walks, and perhaps a look-alike.
    Bystander,
}

/// How much a person heeds the robot (after HuNavSim's behaviours).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Heed {
    /// Keeps away from the robot as from another person.
    #[default]
    Regular,
    /// Takes no notice of the robot: walks on until the body stops it (never through it).
    Impassive,
    /// Keeps well away: three times the push, at twice the range.
    Scared,
    /// Walks up to the robot when it is within 4 m, and stops about 1.2 m from it.
    Curious,
}

impl Heed {
    /// True for the default, which scene files leave out.
    pub fn is_regular(&self) -> bool {
        *self == Heed::Regular
    }
}

/// A crowd of bystanders drawn from a seed: `crowd: (count: 12, area: ((-6.0, -6.0),
/// (6.0, 6.0)), speed: (0.8, 1.4), seed: 3)`. Each walks a cycle of `goals` random points of
/// the area, at a speed drawn in `speed`; starts clear of the obstacles, the robot and
/// everyone else.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdDef {
    /// How many people. Default 10.
    pub count: u32,
    /// The rectangle they start and walk in, ((x0, y0), (x1, y1)), m. Default ((-5, -5), (5, 5)).
    pub area: ((f64, f64), (f64, f64)),
    /// Preferred walking speeds, drawn uniformly in (low, high), m/s. Default (0.8, 1.4).
    pub speed: (f64, f64),
    /// Seed of the draws. Default: from `sim.seed`, so a sweep over seeds varies the crowd.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Goals in each person's cycle. Default 4.
    pub goals: u32,
    /// Fraction of the crowd wearing the target's shirt colour (FollowBench 2.0's look-alikes
    /// are a fifth). Default 0.
    pub look_alike: f64,
    /// Body radius, m. Default 0.25.
    pub radius: f64,
    /// How they heed the robot. Default `Regular`.
    pub heed: Heed,
}

impl Default for CrowdDef {
    fn default() -> Self {
        Self {
            count: 10,
            area: ((-5.0, -5.0), (5.0, 5.0)),
            speed: (0.8, 1.4),
            seed: None,
            goals: 4,
            look_alike: 0.0,
            radius: 0.25,
            heed: Heed::Regular,
        }
    }
}

/// The pedestrian model: a social force model (Helbing and Molnár 1995) with the interaction
/// of Moussaïd et al. 2009 and the group coherence of Moussaïd et al. 2010. Defaults are
/// lightsfm's (the library behind HuNavSim). Forces are accelerations, m/s².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PedestrianDef {
    /// Time to reach the preferred velocity, s. Default 0.5.
    pub relaxation_time: f64,
    /// Weight of the pull toward the preferred velocity. Default 2.0 (lightsfm's).
    pub goal_factor: f64,
    /// Weight of the push between people (and from the robot), m/s². Default 4.5.
    pub social_factor: f64,
    /// Moussaïd's lambda: how much relative velocity counts against relative position. Default 2.0.
    pub lambda: f64,
    /// Moussaïd's gamma: the interaction's range per unit of the interaction vector. Default 0.35.
    pub gamma: f64,
    /// Moussaïd's n: the angular fall-off of the sideways (evasive) push. Default 2.0.
    pub n: f64,
    /// Moussaïd's n': the angular fall-off of the braking push. Default 3.0.
    pub n_prime: f64,
    /// Weight of the push from walls and obstacles. Default 10.0.
    pub obstacle_factor: f64,
    /// Range of the push from obstacles, m (it falls as exp(-gap / sigma)). Default 0.2.
    pub obstacle_sigma: f64,
    /// Weight of the pull toward one's group's centre. Default 2.0.
    pub group_factor: f64,
    /// Fastest walk, as a multiple of the person's preferred speed. Default 1.3.
    pub max_speed_factor: f64,
    /// People farther apart than this do not push each other, m. Default 3.0.
    pub cutoff: f64,
    /// A walker who makes less than a tenth of its speed in progress for this long steps
    /// aside for a while (or, on a cycle, takes its next goal), s. Default 3.0.
    pub stuck_after: f64,
    /// How often the pushes (people, robot, obstacles, group) are worked out, Hz: between
    /// two evaluations each walker keeps its push, while its pull toward its goal, its body's
    /// move and the rule that keeps people apart are applied at every physics step. At or
    /// above the physics rate: every step. Default 20.0.
    pub rate_hz: f64,
}

impl Default for PedestrianDef {
    fn default() -> Self {
        Self {
            relaxation_time: 0.5,
            goal_factor: 2.0,
            social_factor: 4.5,
            lambda: 2.0,
            gamma: 0.35,
            n: 2.0,
            n_prime: 3.0,
            obstacle_factor: 10.0,
            obstacle_sigma: 0.2,
            group_factor: 2.0,
            max_speed_factor: 1.3,
            cutoff: 3.0,
            stuck_after: 3.0,
            rate_hz: 20.0,
        }
    }
}

impl PedestrianDef {
    /// Physics steps between two evaluations of the pushes, for steps of `dt` s (at least 1).
    pub fn steps_per_push(&self, dt: f64) -> u64 {
        let k = (1.0 / (self.rate_hz * dt)).round();
        if k.is_finite() && k >= 1.0 {
            k.min(1e6) as u64
        } else {
            1
        }
    }
}

/// True for the default model, which scene files leave out.
pub fn is_default_model(p: &PedestrianDef) -> bool {
    *p == PedestrianDef::default()
}

/// Moves a `people` entry with `role: Target` into `human` (the target's one place). Call
/// after validation, which refuses two targets.
pub fn normalize(scene: &mut SceneDef) {
    if scene.human.is_some() {
        return;
    }
    if let Some(i) = scene
        .people
        .iter()
        .position(|p| p.role == Some(Role::Target))
    {
        scene.human = Some(scene.people.remove(i));
    }
}

/// The target's definition (from `human`, or a `people` entry with `role: Target`) with its id
/// set, and every bystander (`people`, then the crowd) with theirs.
pub fn resolve(scene: &SceneDef) -> Result<(Option<HumanDef>, Vec<HumanDef>), ValidationError> {
    let mut target = scene.human.clone();
    let mut listed: Vec<HumanDef> = Vec::with_capacity(scene.people.len());
    for p in &scene.people {
        if target.is_none() && p.role == Some(Role::Target) {
            target = Some(p.clone());
        } else {
            listed.push(p.clone());
        }
    }
    let crowd = match &scene.crowd {
        Some(c) => generate(scene, target.as_ref(), &listed, c)?,
        None => Vec::new(),
    };
    let mut taken: std::collections::BTreeSet<u32> =
        target.iter().chain(&listed).filter_map(|p| p.id).collect();
    let next_free = |taken: &mut std::collections::BTreeSet<u32>| {
        let mut id = 1;
        while taken.contains(&id) {
            id += 1;
        }
        taken.insert(id);
        id
    };
    if let Some(t) = target.as_mut() {
        t.role = Some(Role::Target);
        if t.id.is_none() {
            t.id = Some(next_free(&mut taken));
        }
    }
    let mut bystanders = listed;
    bystanders.extend(crowd);
    for b in &mut bystanders {
        b.role = Some(Role::Bystander);
        if b.id.is_none() {
            b.id = Some(next_free(&mut taken));
        }
    }
    Ok((target, bystanders))
}

/// As [`resolve`], for a scene already validated: an error (a crowd that no longer fits
/// after a caller changed the scene) is an [`crate::Error::Invalid`] naming the scene.
pub fn resolve_checked(scene: &SceneDef) -> crate::Result<(Option<HumanDef>, Vec<HumanDef>)> {
    resolve(scene).map_err(|v| crate::Error::Invalid {
        path: std::path::PathBuf::from(format!("scene {:?}", scene.name)),
        loc: None,
        field: v.field,
        message: v.message,
    })
}

/// The target's id (1 unless set otherwise), when the scene has a target.
pub fn target_id(scene: &SceneDef) -> Option<u32> {
    let t = scene
        .human
        .as_ref()
        .or_else(|| scene.people.iter().find(|p| p.role == Some(Role::Target)))?;
    if let Some(id) = t.id {
        return Some(id);
    }
    let taken: std::collections::BTreeSet<u32> = scene.people.iter().filter_map(|p| p.id).collect();
    (1..).find(|id| !taken.contains(id))
}

/// Colours a generated bystander may wear: none passes the red rule (r >= 100, g <= 60,
/// b <= 60 in 8-bit frames).
const SHIRTS: [Rgb; 8] = [
    [0.1, 0.3, 0.7],
    [0.15, 0.5, 0.2],
    [0.8, 0.75, 0.2],
    [0.9, 0.9, 0.9],
    [0.1, 0.1, 0.1],
    [0.5, 0.3, 0.6],
    [0.3, 0.6, 0.7],
    [0.6, 0.45, 0.3],
];
const LEGS: [Rgb; 4] = [
    [0.1, 0.12, 0.3],
    [0.15, 0.15, 0.15],
    [0.35, 0.3, 0.25],
    [0.2, 0.25, 0.2],
];
const HEADS: [Rgb; 4] = [
    [0.85, 0.65, 0.5],
    [0.6, 0.42, 0.3],
    [0.4, 0.27, 0.18],
    [0.9, 0.75, 0.6],
];

/// Draws the crowd: starts clear of the obstacles, the robot and every person placed before
/// (the target, `people`, earlier crowd members), goals clear of the obstacles.
fn generate(
    scene: &SceneDef,
    target: Option<&HumanDef>,
    listed: &[HumanDef],
    c: &CrowdDef,
) -> Result<Vec<HumanDef>, ValidationError> {
    let seed = c.seed.unwrap_or(scene.sim.seed ^ CROWD_SEED_SALT);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ((x0, y0), (x1, y1)) = c.area;
    let (xa, xb) = (x0.min(x1), x0.max(x1));
    let (ya, yb) = (y0.min(y1), y0.max(y1));
    let obstacles: Vec<Shape> = scene.obstacles.iter().map(Shape::obstacle).collect();
    let robot = Shape::robot(&scene.robot);
    let grown = |s: &Shape, by: f64| match *s {
        Shape::Disc { c, r } => Shape::Disc { c, r: r + by },
        Shape::Rect { c, half, yaw } => Shape::Rect {
            c,
            half: [half[0] + by, half[1] + by],
            yaw,
        },
    };
    let robot = grown(&robot, START_GAP);
    let mut placed: Vec<Shape> = target.into_iter().chain(listed).map(Shape::human).collect();
    let target_shirt = target.map_or(HumanDef::default().shirt_color, |t| t.shirt_color);
    let draw_in = |rng: &mut ChaCha8Rng| {
        (
            if xb > xa {
                rng.random_range(xa..=xb)
            } else {
                xa
            },
            if yb > ya {
                rng.random_range(ya..=yb)
            } else {
                ya
            },
        )
    };
    let mut out = Vec::with_capacity(c.count as usize);
    for k in 0..c.count as usize {
        let mut start = None;
        for _ in 0..PLACE_TRIES {
            let (x, y) = draw_in(&mut rng);
            let me = Shape::Disc {
                c: [x, y],
                r: c.radius + START_GAP,
            };
            let clear = !me.overlaps(&robot)
                && !obstacles.iter().any(|o| me.overlaps(o))
                && !placed.iter().any(|p| me.overlaps(p));
            if clear {
                start = Some((x, y));
                break;
            }
        }
        let Some((x, y)) = start else {
            return Err(ValidationError {
                field: "crowd.count".into(),
                message: format!(
                    "could place only {k} of {} people in crowd.area: the area is too full (make it larger or the crowd smaller)",
                    c.count
                ),
                limit: false,
            });
        };
        let mut goals = Vec::with_capacity(c.goals as usize);
        for _ in 0..c.goals {
            let mut goal = None;
            for _ in 0..PLACE_TRIES {
                let (gx, gy) = draw_in(&mut rng);
                let me = Shape::Disc {
                    c: [gx, gy],
                    r: c.radius,
                };
                if !obstacles.iter().any(|o| me.overlaps(o)) {
                    goal = Some(WaypointDef {
                        x: gx,
                        y: gy,
                        pause: 0.0,
                    });
                    break;
                }
            }
            goals.extend(goal);
        }
        let speed = if c.speed.1 > c.speed.0 {
            rng.random_range(c.speed.0..=c.speed.1)
        } else {
            c.speed.0
        };
        let look_alike = rng.random::<f64>() < c.look_alike;
        let shirt = SHIRTS[rng.random_range(0..SHIRTS.len())];
        let legs = LEGS[rng.random_range(0..LEGS.len())];
        let head = HEADS[rng.random_range(0..HEADS.len())];
        let yaw = goals
            .first()
            .map_or(0.0, |g| (g.y - y).atan2(g.x - x).to_degrees());
        placed.push(Shape::Disc {
            c: [x, y],
            r: c.radius,
        });
        out.push(HumanDef {
            start: PoseDef { x, y, yaw_deg: yaw },
            radius: c.radius,
            shirt_color: if look_alike { target_shirt } else { shirt },
            legs_color: legs,
            head_color: head,
            speed,
            motion: if goals.is_empty() {
                MotionDef::Stand
            } else {
                MotionDef::Cycle(goals)
            },
            heed: c.heed,
            ..HumanDef::default()
        });
    }
    Ok(out)
}

#[cfg(test)]
#[path = "people_tests.rs"]
mod tests;
