//! The target tracker (issue 16): one target kept through look-alikes and short occlusions,
//! in the odometry frame. Pure: fed hand-made or measured [`Candidate`]s, no GPU, no world.
//!
//! # The model
//! The track holds a position and a velocity in the odometry frame (an alpha-beta filter: a
//! constant-velocity model with fixed gains), the time it was last matched, and the target's
//! appearance: its physical width (m, the blob's angular width at its range) and its mean
//! colour (the frame's 8-bit sRGB values averaged over the blob's pixels). The colour follows
//! each match with weight [`APPEARANCE_RATE`]. The width is the mean of the first
//! [`WIDTH_SETTLE`] widths matched, then follows with the same weight the matches at least
//! [`WIDTH_TEACHES`] of it: a target going behind a post narrows faster than that from frame
//! to frame, so its slivers do not shrink the width the size test holds it to. A blob cut by
//! the image's left or right edge has no width (it would be too small): it is not checked
//! for size and does not teach the track.
//!
//! # One frame ([`Tracker::update`])
//! 1. Predict to the frame's time: `p = x + v dt`.
//! 2. Gate: a candidate is admissible when its offset from the prediction, split along and
//!    across the line of sight from the robot, lies in the ellipse of semi-axes
//!    `g = gate + gate_speed * (t - last match)` along it and `g + gate_bearing * range`
//!    across it (`range` the prediction's distance from the robot): wheel odometry's yaw
//!    wanders from the body's by up to some 0.06 rad from one frame to the next while the
//!    robot turns, which moves everything seen sideways in the odometry frame, the more the
//!    farther; a look-alike crossing between robot and target is apart from it along the line
//!    of sight, where the gate stays tight. Its width (when both have one, and the
//!    track's has settled) at most `size_ratio` times the track's and its colour within
//!    `color_tolerance` of the track's.
//!    A narrower blob is admissible: a target partly hidden behind a post looks narrower,
//!    never wider, while a blob merged with a red neighbour or a larger red object is
//!    wider.
//! 3. The admissible candidate of lowest cost wins: the offset's elliptical norm (position,
//!    1 at the gate's edge) `+ size_weight min(1, |ln(width ratio)| / ln(size_ratio)) + color_weight
//!    colour distance / color_tolerance`. Look-alikes share size and colour, so position
//!    decides between them; ties go to the larger blob, then the first.
//! 4. A match updates the filter (`x = p + alpha r`, `v += beta r / dt` for the residual `r`,
//!    the speed clamped to `max_speed`); the first match after a coast takes the blob's
//!    position as it is and the mean velocity over the gap (the prediction ran on unchecked).
//!    No match: the track coasts (no target, the prediction goes on).
//!
//! A frame taken more than `coast` seconds after the last match finds the track lost before
//! any association: a new track starts on that frame's largest candidate, or on the next
//! frame's that has one (the rule without a track). A new track after a lost one is a
//! [`TrackEventKind::Switched`].
//!
//! Every step is logged as a [`TrackEvent`]: `Started`, `Coasting` (the first unmatched
//! frame), `Recovered`, `Lost`, `Switched`. Track ids count from 1 per tracker (per run).

use crate::scene::TrackerDef;
use crate::types::{TrackEvent, TrackEventKind};

/// Weight of a matched blob's width and colour in the track's appearance (an exponential
/// average over about five matches: the shirt's shading changes as the person turns).
pub const APPEARANCE_RATE: f64 = 0.2;

/// Matches with a width after which the track's width has settled: until then it is their
/// mean and blobs are not refused for size (a track begun on a partly hidden target learns
/// the whole width first).
pub const WIDTH_SETTLE: u32 = 5;

/// A settled width learns only from blobs at least this fraction of it (range noise moves a
/// whole person's width by under 10 %).
pub const WIDTH_TEACHES: f64 = 0.9;

/// One blob as the tracker sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Position in the odometry frame, m.
    pub x: f64,
    /// Position in the odometry frame, m.
    pub y: f64,
    /// Physical width, m: the blob's angular width times its range; `None` when the blob
    /// touches the image's left or right edge (its width is cut).
    pub width: Option<f64>,
    /// Mean colour, sRGB, 0 to 255 a channel.
    pub color: [f64; 3],
    /// Pixels in the blob: the largest starts a track.
    pub pixels: u32,
}

/// The track: the target's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackState {
    /// The track's id, from 1.
    pub id: u32,
    /// Position at `t`, m (odometry frame).
    pub x: f64,
    /// Position at `t`, m.
    pub y: f64,
    /// Velocity, m/s.
    pub vx: f64,
    /// Velocity, m/s.
    pub vy: f64,
    /// Time of the last match, s (the state's time: coasting does not move it).
    pub t: f64,
    /// Physical width, m (`None` until a blob whole in the image is matched).
    pub width: Option<f64>,
    /// Matches that had a width (the width has settled from [`WIDTH_SETTLE`] on).
    pub widths: u32,
    /// Mean colour, sRGB.
    pub color: [f64; 3],
    /// True while unmatched (after a `Coasting` event).
    pub coasting: bool,
}

impl TrackState {
    /// The predicted position at time `t`, m.
    pub fn predict(&self, t: f64) -> (f64, f64) {
        let dt = (t - self.t).max(0.0);
        (self.x + self.vx * dt, self.y + self.vy * dt)
    }
}

/// A single-target tracker; see the module docs.
#[derive(Debug, Clone)]
pub struct Tracker {
    def: TrackerDef,
    track: Option<TrackState>,
    /// The id the next track gets.
    next_id: u32,
    /// A lost track's id, until a new track replaces it.
    lost: Option<u32>,
    events: Vec<TrackEvent>,
}

impl Tracker {
    /// A tracker with these tunables and no track.
    pub fn new(def: &TrackerDef) -> Tracker {
        Tracker {
            def: def.clone(),
            track: None,
            next_id: 1,
            lost: None,
            events: Vec::new(),
        }
    }

    /// The tunables.
    pub fn def(&self) -> &TrackerDef {
        &self.def
    }

    /// The track, if one is held (also while it coasts).
    pub fn track(&self) -> Option<&TrackState> {
        self.track.as_ref()
    }

    /// The current track's id (also while it coasts); `None` before the first and once lost.
    pub fn track_id(&self) -> Option<u32> {
        self.track.map(|s| s.id)
    }

    /// The position gate along the line of sight at time `t`, m:
    /// `gate + gate_speed * (t - last match)`.
    pub fn gate_at(&self, t: f64) -> Option<f64> {
        self.track
            .map(|s| self.def.gate + self.def.gate_speed * (t - s.t).max(0.0))
    }

    /// The gate's semi-axes at time `t` seen from `from` (the robot's position, odometry
    /// frame), m: along the line of sight to the prediction, and across it.
    pub fn gates(&self, t: f64, from: (f64, f64)) -> Option<(f64, f64)> {
        let s = self.track.as_ref()?;
        let along = self.gate_at(t)?;
        let (px, py) = s.predict(t);
        let range = (px - from.0).hypot(py - from.1);
        Some((along, along + self.def.gate_bearing * range))
    }

    /// The offset of `c` from the prediction at `t`, seen from `from`, in units of the gate:
    /// 1 on its edge.
    pub fn gated_error(&self, t: f64, from: (f64, f64), c: &Candidate) -> Option<f64> {
        let s = self.track.as_ref()?;
        let (along, across) = self.gates(t, from)?;
        let (px, py) = s.predict(t);
        let (ux, uy) = (px - from.0, py - from.1);
        let n = ux.hypot(uy);
        // Seen from on top of it, every direction is along the line of sight.
        let (ux, uy) = if n > 1e-9 {
            (ux / n, uy / n)
        } else {
            (1.0, 0.0)
        };
        let (ex, ey) = (c.x - px, c.y - py);
        let (e_along, e_across) = (ex * ux + ey * uy, ey * ux - ex * uy);
        Some((e_along / along).hypot(e_across / across))
    }

    /// Whether `c`, in a frame taken at `t` from `from` (the robot's odometry position), is
    /// admissible for the track, and its cost if so.
    pub fn cost(&self, t: f64, from: (f64, f64), c: &Candidate) -> Option<f64> {
        let s = self.track.as_ref()?;
        let error = self.gated_error(t, from, c)?;
        if error.is_nan() || error > 1.0 {
            return None;
        }
        let max_size = self.def.size_ratio.ln();
        let size = match (c.width, s.width) {
            (Some(a), Some(b)) => (a / b).ln(),
            _ => 0.0,
        };
        // Wider is refused once the width has settled; narrower (partly hidden) only costs.
        if s.widths >= WIDTH_SETTLE && (size.is_nan() || size > max_size) {
            return None;
        }
        let size = (size.abs() / max_size).min(1.0);
        let color = color_distance(&c.color, &s.color);
        if color.is_nan() || color > self.def.color_tolerance {
            return None;
        }
        Some(
            error
                + self.def.size_weight * size
                + self.def.color_weight * color / self.def.color_tolerance,
        )
    }

    /// One frame taken at `t` (s) from `from` (the robot's position, odometry frame), with
    /// these candidates: returns the index of the target's, or `None` (no candidate, or the
    /// track coasts). Events go to [`Tracker::take_events`].
    pub fn update(&mut self, t: f64, from: (f64, f64), candidates: &[Candidate]) -> Option<usize> {
        let Some(s) = self.track else {
            return self.start(t, candidates);
        };
        let unseen = (t - s.t).max(0.0);
        if unseen > self.def.coast {
            // Coasted past the limit: lost, whatever this frame holds.
            self.push(
                t,
                TrackEventKind::Lost {
                    id: s.id,
                    coasted: unseen,
                },
            );
            self.track = None;
            self.lost = Some(s.id);
            return self.start(t, candidates);
        }
        let mut best: Option<(usize, f64)> = None;
        for (i, c) in candidates.iter().enumerate() {
            let Some(cost) = self.cost(t, from, c) else {
                continue;
            };
            let better = best
                .is_none_or(|(b, bc)| cost < bc || (cost == bc && c.pixels > candidates[b].pixels));
            if better {
                best = Some((i, cost));
            }
        }
        match best {
            Some((i, _)) => {
                self.matched(t, &candidates[i]);
                if s.coasting {
                    self.push(
                        t,
                        TrackEventKind::Recovered {
                            id: s.id,
                            after: unseen,
                        },
                    );
                }
                Some(i)
            }
            None => {
                if !s.coasting {
                    self.push(t, TrackEventKind::Coasting { id: s.id });
                    if let Some(s) = self.track.as_mut() {
                        s.coasting = true;
                    }
                }
                None
            }
        }
    }

    /// Moves the events logged so far onto `out`, oldest first.
    pub fn take_events(&mut self, out: &mut Vec<TrackEvent>) {
        out.append(&mut self.events);
    }

    /// The events logged and not yet taken.
    pub fn events(&self) -> &[TrackEvent] {
        &self.events
    }

    /// Forgets the track (no event; ids go on counting).
    pub fn reset(&mut self) {
        self.track = None;
        self.lost = None;
    }

    /// Starts a track on the largest candidate (ties: the first), if any.
    fn start(&mut self, t: f64, candidates: &[Candidate]) -> Option<usize> {
        let mut largest: Option<usize> = None;
        for (i, c) in candidates.iter().enumerate() {
            if largest.is_none_or(|l| c.pixels > candidates[l].pixels) {
                largest = Some(i);
            }
        }
        let i = largest?;
        let c = candidates[i];
        let id = self.next_id;
        self.next_id += 1;
        self.track = Some(TrackState {
            id,
            x: c.x,
            y: c.y,
            vx: 0.0,
            vy: 0.0,
            t,
            width: c.width,
            widths: u32::from(c.width.is_some()),
            color: c.color,
            coasting: false,
        });
        self.push(t, TrackEventKind::Started { id, x: c.x, y: c.y });
        if let Some(from) = self.lost.take() {
            self.push(t, TrackEventKind::Switched { from, to: id });
        }
        Some(i)
    }

    /// The filter's update on a match.
    fn matched(&mut self, t: f64, c: &Candidate) {
        let (alpha, beta, max_speed) = (self.def.alpha, self.def.beta, self.def.max_speed);
        let Some(s) = self.track.as_mut() else {
            return;
        };
        let dt = (t - s.t).max(0.0);
        if s.coasting {
            // Recovered: the prediction has run on unchecked, so the blob is taken as it is,
            // and the velocity is the mean over the gap.
            if dt > 0.0 {
                s.vx = (c.x - s.x) / dt;
                s.vy = (c.y - s.y) / dt;
            }
            s.x = c.x;
            s.y = c.y;
        } else {
            let (px, py) = s.predict(t);
            let (rx, ry) = (c.x - px, c.y - py);
            s.x = px + alpha * rx;
            s.y = py + alpha * ry;
            if dt > 0.0 {
                s.vx += beta * rx / dt;
                s.vy += beta * ry / dt;
            }
        }
        let speed = s.vx.hypot(s.vy);
        if speed > max_speed {
            let k = max_speed / speed;
            s.vx *= k;
            s.vy *= k;
        }
        s.t = t;
        if let Some(b) = c.width {
            let a = s.width.unwrap_or(b);
            if s.widths < WIDTH_SETTLE {
                s.width = Some(a + (b - a) / (s.widths + 1) as f64);
                s.widths += 1;
            } else if b >= WIDTH_TEACHES * a {
                s.width = Some(a + APPEARANCE_RATE * (b - a));
                s.widths = s.widths.saturating_add(1);
            }
        }
        for (a, b) in s.color.iter_mut().zip(c.color) {
            *a += APPEARANCE_RATE * (b - *a);
        }
        s.coasting = false;
    }

    fn push(&mut self, t: f64, kind: TrackEventKind) {
        self.events.push(TrackEvent { t, kind });
    }
}

/// Euclidean distance between two colours, in their units.
pub fn color_distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    d.sqrt()
}

#[cfg(test)]
#[path = "track_tests.rs"]
mod tests;
