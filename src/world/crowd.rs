//! The pedestrian model: how every person walks in a physics step, before their bodies move.
//!
//! A social force model (Helbing and Molnár 1995): each walker's velocity relaxes toward its
//! preferred one (its [`Intent`]) and is pushed by the people near it and by the robot, with
//! the interaction of Moussaïd et al. 2009 (a braking push along the interaction direction and
//! an evasive one to its side, both falling with the angle off it), by the nearest obstacle
//! (exponential in the gap, lightsfm's form; not for a `Path` as written, which its author
//! routed round them), and pulled toward its group's centre (Moussaïd
//! et al. 2010's coherence). The parameters are the scene's [`PedestrianDef`] (lightsfm's
//! defaults). Neighbours are found through a uniform grid of `cutoff`-sized cells, so a step
//! costs about n times the few people near each, not n²; each pair's push is worked out once
//! (the other's is its negation, to the bit).
//!
//! The model only chooses velocities: the bodies then move by swept shape casts
//! ([`Human::walk`]), which stop them at walls, the robot and one another whatever the forces
//! say. A walker that makes no progress for `stuck_after` seconds takes its next goal (on a
//! cycle) or steps aside for a while, alternating sides, and never stands frozen for good.

use rapier3d::prelude::*;

#[path = "crowd_lanes.rs"]
mod lanes;

use super::GROUP_ROBOT;
use super::human::{Human, Intent, queries_of};
use super::statics::ObstacleGrid;
use crate::scene::PedestrianDef;
use crate::scene::people::Heed;

/// Height at which a person meets obstacles, m (the pedestrian model is planar).
const WAIST: f64 = 0.5;
/// Clearances are looked for up to this far, m: a walker with this much room all round moves
/// without the sweeps (nothing is near enough to meet in a step).
pub const CLEAR_CAP: f64 = 1.2;
/// People closer than this (surface to surface, m) hold back their approach to each other.
const TOUCH_GAP: f64 = 0.03;
/// People nearer than this many (within a step's reach) are kept apart by the model; past it
/// a walker's move is swept.
const NEAR_KEPT: usize = 8;
/// Margin on the reach within which two people may meet in a step, m.
const NEAR_MARGIN: f64 = 0.05;
/// What a walker leaves of its half of a gap, m (rounding never closes it).
const HALF_GAP_SLACK: f64 = 1e-3;
/// The interaction is skipped past this many of its ranges (exp(-14) < 1e-6).
const NEGLIGIBLE_RANGES: f64 = 14.0;
/// Height at which a person meets the robot's body, m (the P3-DX's chassis is under 0.3 m).
const ROBOT_WAIST: f64 = 0.2;
/// Time constant of a walker coming to a stop, s (at most: a faster relaxation wins).
const STOP_SECONDS: f64 = 0.2;
/// How long a sidestep lasts, s.
const DETOUR_SECONDS: f64 = 1.5;
/// How far a sidestep turns from the wanted direction, rad (60 degrees).
const DETOUR_TURN: f64 = std::f64::consts::FRAC_PI_3;
/// A curious person walks up to the robot from this far, m ...
const CURIOUS_FROM: f64 = 4.0;
/// ... and stops this far from it (centre to centre), m.
const CURIOUS_STOP: f64 = 1.2;

/// The robot as the pedestrian model sees it: a moving disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDisc {
    /// Centre, m.
    pub x: f64,
    /// Centre, m.
    pub y: f64,
    /// Velocity, m/s.
    pub vx: f64,
    /// Velocity, m/s.
    pub vy: f64,
    /// Radius of the disc round the chassis, m.
    pub radius: f64,
}

/// What a full evaluation found for one person, kept for the steps until the next one.
#[derive(Debug, Clone, Copy, Default)]
struct Pushed {
    /// The pushes of people, the robot, obstacles and the group, m/s².
    force: (f64, f64),
    /// Room to obstacles and the robot at the evaluation, m (each step takes off what the
    /// walker and the robot may have closed since).
    clear: f64,
    /// People near enough to meet in the block (indices into `people`).
    near: [u32; NEAR_KEPT],
    /// How many of `near` are set.
    n_near: u8,
    /// More people near than `near` keeps.
    crowded: bool,
}

/// A person as the neighbour scan reads them, in cell order.
#[derive(Debug, Clone, Copy, Default)]
struct Member {
    p: (f64, f64),
    v: (f64, f64),
    r: f64,
    /// Index into `people`.
    j: u32,
}

/// Reused buffers of the model (the grid and the forces), so a step allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Crowd {
    cells: Vec<(i64, u32)>,
    /// The people in `cells`' order.
    members: Vec<Member>,
    /// What the people's pushes found for each of `members`, in their order.
    found: Vec<Pushed>,
    positions: Vec<(f64, f64)>,
    velocities: Vec<(f64, f64)>,
    radii: Vec<f64>,
    groups: Vec<(u32, f64, f64, u32)>,
    pushed: Vec<Pushed>,
    /// Steps since the last full evaluation.
    since: u64,
    /// The obstacles by cell, built at the first step (they never move).
    grid: Option<ObstacleGrid>,
}

/// A cell's key: keys rise with the column, then the row (the order in which the neighbour
/// scan visits a walker's nine cells). Cells are `cutoff` wide (at least 1 mm) on floors at
/// most 10 km a side, so a finite position's cell is within 2^30 of the origin either way.
fn cell_key(cx: i64, cy: i64) -> i64 {
    const LIMIT: i64 = 1 << 30;
    (cx.clamp(-LIMIT, LIMIT) << 32) + (cy.clamp(-LIMIT, LIMIT) + (1 << 31))
}

impl Crowd {
    /// Sets every walker's `velocity` for the coming step of `dt` seconds. The pushes are
    /// worked out every [`PedestrianDef::steps_per_push`] steps and kept in between; the
    /// pull toward the goal and the rule that keeps people apart apply at every step.
    pub fn plan(
        &mut self,
        people: &mut [Human],
        physics: &PhysicsWorld,
        obstacles: &[ColliderHandle],
        robot: &RobotDisc,
        def: &PedestrianDef,
        dt: f64,
    ) {
        let n = people.len();
        self.positions.clear();
        self.positions.extend(people.iter().map(|h| h.position()));
        // Everyone's velocity before this step (each person's push uses the others' as they
        // were), and radii: reused buffers, nothing allocated per step.
        self.velocities.clear();
        self.velocities.extend(people.iter().map(|h| h.velocity));
        self.radii.clear();
        self.radii.extend(people.iter().map(|h| h.def.radius));
        let k = def.steps_per_push(dt);
        if self.since.is_multiple_of(k) || self.pushed.len() != n {
            self.since = 0;
            self.push(people, physics, obstacles, robot, def, k as f64 * dt);
        }
        let elapsed = self.since as f64;
        self.since += 1;
        let robot_speed = robot.vx.hypot(robot.vy);
        for (i, h) in people.iter_mut().enumerate() {
            let intent = h.intent(physics, dt);
            let p = self.positions[i];
            let v = self.velocities[i];
            let (dir, speed) = match intent {
                Intent::Exact(vx, vy) => {
                    h.velocity = (vx, vy);
                    h.clear = 0.0;
                    continue;
                }
                Intent::Stop => {
                    // Standing people stay where they stand: they stop within a few tenths of
                    // a second and nothing pushes them.
                    let rate = (def.goal_factor / def.relaxation_time).max(1.0 / STOP_SECONDS);
                    let k = (1.0 - rate * dt).max(0.0);
                    h.velocity = (v.0 * k, v.1 * k);
                    h.clear = 0.0;
                    continue;
                }
                Intent::Walk { dir, speed, .. } => (dir, speed),
            };
            let (dir, speed) = heed_robot(h.def.heed, p, dir, speed, robot);
            let dir = detoured(h, dir, dt);
            let pushed = &self.pushed[i];
            // The pull toward the preferred velocity, and the pushes.
            let f = (
                def.goal_factor * (speed * dir.0 - v.0) / def.relaxation_time + pushed.force.0,
                def.goal_factor * (speed * dir.1 - v.1) / def.relaxation_time + pushed.force.1,
            );
            let mut nv = (v.0 + f.0 * dt, v.1 + f.1 * dt);
            let top = def.max_speed_factor * speed;
            let s = (nv.0 * nv.0 + nv.1 * nv.1).sqrt();
            if s > top {
                nv = if top > 0.0 {
                    (nv.0 * top / s, nv.1 * top / s)
                } else {
                    (0.0, 0.0)
                };
            }
            // No walking into someone already touched, and toward anyone near at most half
            // the gap in this step: each of two neighbours holds back its own approach, so
            // together they never overlap whatever order they move in.
            let mut near = [((0.0f64, 0.0f64), 0.0f64); NEAR_KEPT];
            for (slot, &j) in near.iter_mut().zip(&pushed.near[..pushed.n_near as usize]) {
                let q = self.positions[j as usize];
                let (ex, ey) = (q.0 - p.0, q.1 - p.1);
                let d = (ex * ex + ey * ey).sqrt().max(1e-9);
                *slot = ((ex / d, ey / d), d - h.def.radius - self.radii[j as usize]);
            }
            let near = &near[..pushed.n_near as usize];
            for &((ex, ey), gap) in near {
                let toward = nv.0 * ex + nv.1 * ey;
                let allowed = if gap < TOUCH_GAP {
                    0.0
                } else {
                    (0.5 * gap - HALF_GAP_SLACK).max(0.0) / dt
                };
                if toward > allowed {
                    let cut = toward - allowed;
                    nv = (nv.0 - cut * ex, nv.1 - cut * ey);
                }
            }
            // One side's cut can add to the approach on another: then slow down as a whole.
            let mut scale = 1.0f64;
            for &((ex, ey), gap) in near {
                let toward = nv.0 * ex + nv.1 * ey;
                let allowed = (0.5 * gap - HALF_GAP_SLACK).max(0.0) / dt;
                if toward > allowed + 1e-12 {
                    scale = scale.min(allowed / toward);
                }
            }
            nv = (nv.0 * scale, nv.1 * scale);
            h.velocity = nv;
            // The room found at the evaluation, less what this walker and the robot may have
            // closed since.
            h.clear = pushed.clear - elapsed * (top + robot_speed) * dt;
            watch_progress(h, def, dir, speed, dt);
        }
    }

    /// The full evaluation, for a block of `span` seconds: each person's pushes, room and
    /// near neighbours, into `self.pushed`.
    fn push(
        &mut self,
        people: &[Human],
        physics: &PhysicsWorld,
        obstacles: &[ColliderHandle],
        robot: &RobotDisc,
        def: &PedestrianDef,
        span: f64,
    ) {
        let n = people.len();
        // The grid: (cell key, person index), sorted by key.
        let size = def.cutoff.max(1e-3);
        let cell_of = |p: (f64, f64)| ((p.0 / size).floor() as i64, (p.1 / size).floor() as i64);
        self.cells.clear();
        if n > 1 {
            self.cells
                .extend(self.positions.iter().enumerate().map(|(i, &p)| {
                    let (cx, cy) = cell_of(p);
                    (cell_key(cx, cy), i as u32)
                }));
            self.cells.sort_unstable();
        }
        // Group centres: (group, sum x, sum y, members).
        self.groups.clear();
        for (h, &(x, y)) in people.iter().zip(&self.positions) {
            if let Some(g) = h.def.group {
                match self.groups.iter_mut().find(|e| e.0 == g) {
                    Some(e) => {
                        e.1 += x;
                        e.2 += y;
                        e.3 += 1;
                    }
                    None => self.groups.push((g, x, y, 1)),
                }
            }
        }
        let reach_of = |h: &Human| h.def.radius + 6.0 * def.obstacle_sigma.max(CLEAR_CAP / 6.0);
        let reach_all = people.iter().map(reach_of).fold(0.0f64, f64::max);
        if self.grid.as_ref().is_none_or(|g| g.reach() < reach_all) {
            self.grid = Some(ObstacleGrid::build(physics, obstacles, reach_all));
        }
        let robot_body = queries_of(physics, GROUP_ROBOT);
        let (velocities, radii) = (&self.velocities, &self.radii);
        // Two people can meet within the block only if their gap is under both walks' length:
        // the fastest anyone walks or may walk, twice, and a margin.
        let top = people
            .iter()
            .zip(velocities)
            .map(|(h, v)| (def.max_speed_factor * h.def.speed).max(v.0.hypot(v.1)))
            .fold(0.0f64, f64::max);
        let near_gap = 2.0 * top * span + NEAR_MARGIN;
        // The people's pushes, cell by cell, each pair once. The members are read in cell
        // order from one contiguous copy, and the cells' keys rise with their columns, then
        // rows, as the person-by-person scan visits a walker's nine cells: so each walker
        // meets its neighbours in the order of their place in `members`, and the ones before
        // it first. A pair's push on the one is the push on the other negated, to the bit
        // (every operation of `lanes::pushes` is odd in the pair's offset and relative
        // velocity, or even where both enter), so each walker works out the pushes of the
        // neighbours after it (its own cell's later members, then the four cells after its
        // own) and hands each its negation: a neighbour's sum then takes its pushes from the
        // walkers before it as they come, in their order, then its own, in theirs, and every
        // sum and its bits are those of the full scan.
        self.members.clear();
        self.members.extend(self.cells.iter().map(|&(_, j)| {
            let j = j as usize;
            Member {
                p: self.positions[j],
                v: velocities[j],
                r: radii[j],
                j: j as u32,
            }
        }));
        self.found.clear();
        self.found.resize(self.members.len(), Pushed::default());
        let cutoff2 = def.cutoff * def.cutoff;
        let mut a = 0;
        while a < self.cells.len() {
            let key = self.cells[a].0;
            let b = a + self.cells[a..].partition_point(|e| e.0 == key);
            let (cx, cy) = cell_of(self.members[a].p);
            // The four of the nine cells after this one, in the scan's order.
            let mut runs = [(0usize, 0usize); 4];
            let after = [
                (cx, cy + 1),
                (cx + 1, cy - 1),
                (cx + 1, cy),
                (cx + 1, cy + 1),
            ];
            for (run, (gx, gy)) in runs.iter_mut().zip(after) {
                let key = cell_key(gx, gy);
                let from = self.cells.partition_point(|e| e.0 < key);
                *run = (
                    from,
                    from + self.cells[from..].partition_point(|e| e.0 == key),
                );
            }
            for m in a..b {
                let Member { p, v, r, j: i } = self.members[m];
                // What the walkers before this one handed it.
                let mut f = self.found[m].force;
                let mut batch = lanes::Batch::default();
                let mut lane_of = [0usize; lanes::LANES];
                // This cell's later members, then the four cells after it.
                let later = [(m + 1, b), runs[0], runs[1], runs[2], runs[3]];
                for &(from, to) in &later {
                    for o in from..to {
                        let other = self.members[o];
                        let q = other.p;
                        let (ex, ey) = (q.0 - p.0, q.1 - p.1);
                        let d2 = ex * ex + ey * ey;
                        if d2 > cutoff2 {
                            continue;
                        }
                        let d = d2.sqrt();
                        // Each side's gap as its own scan works it out (the radii in its order).
                        near_one(&mut self.found[m], other.j, d - r - other.r < near_gap);
                        near_one(&mut self.found[o], i, d - other.r - r < near_gap);
                        lane_of[batch.len] = o;
                        if batch.push(q, other.v) {
                            hand_out(def, p, v, &mut batch, &lane_of, &mut f, &mut self.found);
                        }
                    }
                }
                hand_out(def, p, v, &mut batch, &lane_of, &mut f, &mut self.found);
                self.found[m].force = f;
            }
            a = b;
        }
        self.pushed.clear();
        self.pushed.resize(n, Pushed::default());
        for (member, found) in self.members.iter().zip(&self.found) {
            self.pushed[member.j as usize] = *found;
        }
        for (i, h) in people.iter().enumerate() {
            let p = self.positions[i];
            let v = velocities[i];
            // The people's pushes, then the rest in turn.
            let mut out = self.pushed[i];
            let mut f = out.force;
            let crowded = out.crowded;
            // `clear` is the room to obstacles and the robot only: people are kept apart by
            // the model, not by the sweeps.
            let mut clear = CLEAR_CAP;
            // The robot, as a person would be, scaled by how much this person heeds it.
            let (scale, reach) = match h.def.heed {
                Heed::Regular | Heed::Curious => (1.0, 1.0),
                Heed::Scared => (3.0, 2.0),
                Heed::Impassive => (0.0, 1.0),
            };
            if scale > 0.0 {
                // The robot is wider than a person: seen from its edge, as if a person's
                // radius away (the model's distances are between centres of people).
                let bulk = (robot.radius - h.def.radius).max(0.0);
                let (dx, dy) = (robot.x - p.0, robot.y - p.1);
                let d = (dx * dx + dy * dy).sqrt();
                if d <= def.cutoff * reach + bulk && d > 1e-9 {
                    let k = ((d - bulk).max(0.05)) / d;
                    let q = (p.0 + dx * k, p.1 + dy * k);
                    let g = social(def, p, v, q, (robot.vx, robot.vy), reach);
                    f.0 += scale * g.0;
                    f.1 += scale * g.1;
                }
            }
            // The robot's body, pushing as a wall does (the pedestrian model's centre
            // distances let people graze a body wider than theirs). Impassive people are
            // not pushed, but their clearance counts it.
            let near_robot = {
                let (dx, dy) = (robot.x - p.0, robot.y - p.1);
                (dx * dx + dy * dy).sqrt() - robot.radius - h.def.radius
            };
            clear = clear.min(near_robot.max(0.0));
            let body_reach = h.def.radius + 6.0 * def.obstacle_sigma * reach;
            // The body lies inside the disc: a walker that far from the disc needs no probe.
            if scale > 0.0 && near_robot < body_reach + 0.05 {
                let at = Vector::new(p.0 as Real, p.1 as Real, ROBOT_WAIST as Real);
                if let Some((_, proj)) = robot_body.project_point(at, body_reach as Real, true)
                    && !proj.is_inside
                {
                    let (dx, dy) = (p.0 - proj.point.x as f64, p.1 - proj.point.y as f64);
                    let d = (dx * dx + dy * dy).sqrt();
                    if d > 1e-9 {
                        let gap = (d - h.def.radius).max(0.0);
                        clear = clear.min(gap);
                        let k = scale
                            * def.obstacle_factor
                            * (-gap / (def.obstacle_sigma * body_reach)).exp()
                            / d;
                        f.0 += k * dx;
                        f.1 += k * dy;
                    }
                }
            }
            // The nearest obstacle (its push not on a path as written: its author routed it).
            let reach = reach_of(h);
            let at = Vector::new(p.0 as Real, p.1 as Real, WAIST as Real);
            let nearest = self
                .grid
                .as_ref()
                .and_then(|g| g.nearest(physics, at, reach as Real));
            match nearest {
                Some(proj) if !proj.is_inside => {
                    let (dx, dy) = (p.0 - proj.point.x as f64, p.1 - proj.point.y as f64);
                    let d = (dx * dx + dy * dy).sqrt();
                    let gap = (d - h.def.radius).max(0.0);
                    clear = clear.min(gap);
                    if d > 1e-9 && !h.on_written_path() {
                        let k = def.obstacle_factor * (-gap / def.obstacle_sigma).exp() / d;
                        f.0 += k * dx;
                        f.1 += k * dy;
                    }
                }
                Some(_) => clear = 0.0,
                None => {}
            }
            // The group's centre, when the person is far from it.
            if let Some(g) = h.def.group
                && let Some(&(_, sx, sy, m)) = self.groups.iter().find(|e| e.0 == g)
                && m > 1
            {
                let c = (sx / m as f64, sy / m as f64);
                let (dx, dy) = (c.0 - p.0, c.1 - p.1);
                let d = (dx * dx + dy * dy).sqrt();
                // Members keep within about half a metre per companion of the centre.
                let threshold = 0.5 * (m - 1) as f64;
                if d > threshold {
                    let k = def.group_factor * ((d - threshold).min(1.0)) / d;
                    f.0 += k * dx;
                    f.1 += k * dy;
                }
            }
            out.force = f;
            // More people near than kept: the moves are swept.
            out.clear = if crowded { 0.0 } else { clear };
            self.pushed[i] = out;
        }
    }
}

/// Keeps person `j` among `out`'s near neighbours if `near`, or marks `out` crowded when it
/// keeps [`NEAR_KEPT`] already.
fn near_one(out: &mut Pushed, j: u32, near: bool) {
    if !near {
        return;
    }
    if (out.n_near as usize) < NEAR_KEPT {
        out.near[out.n_near as usize] = j;
        out.n_near += 1;
    } else {
        out.crowded = true;
    }
}

/// Adds the pushes of the batch's neighbours on the walker at `p` with velocity `v` to `f`,
/// in the batch's order, and each one's negation (its push from the walker) to the running
/// sum of the member it came from (`lane_of`, into `found`); empties the batch.
fn hand_out(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    batch: &mut lanes::Batch,
    lane_of: &[usize; lanes::LANES],
    f: &mut (f64, f64),
    found: &mut [Pushed],
) {
    let (gx, gy, live) = lanes::pushes(def, p, v, batch, 1.0);
    for k in 0..batch.len {
        if live[k] {
            f.0 += gx[k];
            f.1 += gy[k];
            // x - g is x + (-g) to the bit: the other's push, added in its turn.
            let other = &mut found[lane_of[k]].force;
            other.0 -= gx[k];
            other.1 -= gy[k];
        }
    }
    batch.len = 0;
}

/// What the robot does to a person's wish: a curious person walks up to it.
fn heed_robot(
    heed: Heed,
    p: (f64, f64),
    dir: (f64, f64),
    speed: f64,
    robot: &RobotDisc,
) -> ((f64, f64), f64) {
    if heed != Heed::Curious {
        return (dir, speed);
    }
    let (dx, dy) = (robot.x - p.0, robot.y - p.1);
    let d = (dx * dx + dy * dy).sqrt();
    if !(1e-9..=CURIOUS_FROM).contains(&d) {
        return (dir, speed);
    }
    let k = ((d - CURIOUS_STOP) / 1.0).clamp(0.0, 1.0);
    ((dx / d, dy / d), speed * k)
}

/// The wanted direction, turned while a sidestep is under way.
fn detoured(h: &mut Human, dir: (f64, f64), dt: f64) -> (f64, f64) {
    let Some((turn, left)) = h.detour else {
        return dir;
    };
    if left <= dt {
        h.detour = None;
    } else {
        h.detour = Some((turn, left - dt));
    }
    let (s, c) = turn.sin_cos();
    (dir.0 * c - dir.1 * s, dir.0 * s + dir.1 * c)
}

/// Counts the time a walker makes too little progress along `dir`; past `stuck_after` it takes
/// its next goal (a cycle) or starts a sidestep, alternating sides.
fn watch_progress(h: &mut Human, def: &PedestrianDef, dir: (f64, f64), speed: f64, dt: f64) {
    if speed <= 0.0 || h.detour.is_some() {
        return;
    }
    let progress = h.moved.0 * dir.0 + h.moved.1 * dir.1;
    if progress < 0.1 * speed {
        h.stuck += dt;
    } else {
        h.stuck = (h.stuck - dt).max(0.0);
    }
    if h.stuck < def.stuck_after {
        return;
    }
    h.stuck = 0.0;
    if h.detours >= 2 && h.skip_waypoint() {
        h.detours = 0;
        return;
    }
    let side = if h.detours.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    h.detours += 1;
    h.detour = Some((side * DETOUR_TURN, DETOUR_SECONDS));
}

/// The push on a walker at `p` with velocity `v` from one at `q` with velocity `w`
/// (Moussaïd et al. 2009), m/s². `reach` stretches its range (a scared person's robot). One
/// lane of `crowd_lanes::pushes`, which the model uses four neighbours at a time.
pub fn social(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    q: (f64, f64),
    w: (f64, f64),
    reach: f64,
) -> (f64, f64) {
    let mut b = lanes::Batch::default();
    b.push(q, w);
    let (gx, gy, live) = lanes::pushes(def, p, v, &mut b, reach);
    if live[0] { (gx[0], gy[0]) } else { (0.0, 0.0) }
}

/// atan2(y, x) within 5e-8 rad (Abramowitz and Stegun 4.4.49's polynomial for atan on
/// [0, 1], folded to the four quadrants): a third of the libm call's cost, in the model's
/// innermost loop. Signed zeros give what `f64::atan2` gives. Branch-free (selects), so that
/// the model's lanes (`crowd_lanes`) keep it in vector registers.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    const A: [f64; 8] = [
        0.999_999_332_9,
        -0.333_298_560_5,
        0.199_465_359_9,
        -0.139_085_335_1,
        0.096_420_044_1,
        -0.055_909_886_1,
        0.021_861_228_8,
        -0.004_054_058_0,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // Both zero: on the axis, as libm has it.
    let zero = den == 0.0;
    let z = num / if zero { 1.0 } else { den };
    let z2 = z * z;
    let mut p = A[7];
    for &a in A[..7].iter().rev() {
        p = p * z2 + a;
    }
    let mut r = p * z;
    r = if swap {
        std::f64::consts::FRAC_PI_2 - r
    } else {
        r
    };
    r = if x < 0.0 { std::f64::consts::PI - r } else { r };
    // The sign of y, a negative zero's included, as libm has it (atan2(-0, -1) = -pi).
    r = if y.is_sign_negative() { -r } else { r };
    let on_axis = if x.is_sign_negative() {
        std::f64::consts::PI.copysign(y)
    } else {
        0.0f64.copysign(y)
    };
    if zero { on_axis } else { r }
}

#[cfg(test)]
#[path = "crowd_tests.rs"]
mod tests;
