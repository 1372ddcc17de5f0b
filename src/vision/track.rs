//! The target tracker (issue 16): one target kept through look-alikes and short occlusions,
//! in the odometry frame. Pure: fed hand-made or measured [`Candidate`]s, no GPU, no world.
//!
//! # The model
//! The track holds a position and a velocity in the odometry frame (an alpha-beta filter: a
//! constant-velocity model with fixed gains), the time it was last matched, and the target's
//! appearance: its physical width (m, from the blob's box width, its range and fx) and its
//! mean colour (the frame's 8-bit sRGB values averaged over the blob's pixels). Width and
//! colour follow each match with weight [`APPEARANCE_RATE`].
//!
//! # One frame ([`Tracker::update`])
//! 1. Predict to the frame's time: `p = x + v dt`.
//! 2. Gate: a candidate is admissible when its distance to the prediction is at most
//!    `gate + gate_speed * (t - last match)`, its width is within `size_ratio` of the track's
//!    either way and its colour within `color_tolerance` of the track's.
//! 3. The admissible candidate of lowest cost wins: `error / gate_now` (position, 1 at the
//!    gate's edge) `+ size_weight |ln(width ratio)| / ln(size_ratio) + color_weight
//!    colour distance / color_tolerance`. Look-alikes share size and colour, so position
//!    decides between them; ties go to the larger blob, then the first.
//! 4. A match updates the filter (`x = p + alpha r`, `v += beta r / dt` for the residual `r`,
//!    the speed clamped to `max_speed`). No match: the track coasts (no target, the prediction
//!    goes on).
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

/// One blob as the tracker sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Position in the odometry frame, m.
    pub x: f64,
    /// Position in the odometry frame, m.
    pub y: f64,
    /// Physical width, m (box width, px, times range over fx).
    pub width: f64,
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
    /// Physical width, m.
    pub width: f64,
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

    /// The position gate at time `t`, m: `gate + gate_speed * (t - last match)`.
    pub fn gate_at(&self, t: f64) -> Option<f64> {
        self.track
            .map(|s| self.def.gate + self.def.gate_speed * (t - s.t).max(0.0))
    }

    /// Whether `c` is admissible for the track at time `t`, and its cost if so.
    pub fn cost(&self, t: f64, c: &Candidate) -> Option<f64> {
        let s = self.track.as_ref()?;
        let gate = self.gate_at(t)?;
        let (px, py) = s.predict(t);
        let error = (c.x - px).hypot(c.y - py);
        if !(error <= gate) {
            return None;
        }
        let size = (c.width / s.width).ln().abs();
        let max_size = self.def.size_ratio.ln();
        if !(size <= max_size) {
            return None;
        }
        let color = color_distance(&c.color, &s.color);
        if !(color <= self.def.color_tolerance) {
            return None;
        }
        Some(
            error / gate
                + self.def.size_weight * size / max_size
                + self.def.color_weight * color / self.def.color_tolerance,
        )
    }

    /// One frame taken at `t` (s) with these candidates: returns the index of the target's, or
    /// `None` (no candidate, or the track coasts). Events go to [`Tracker::take_events`].
    pub fn update(&mut self, t: f64, candidates: &[Candidate]) -> Option<usize> {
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
            let Some(cost) = self.cost(t, c) else {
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
        let (px, py) = s.predict(t);
        let (rx, ry) = (c.x - px, c.y - py);
        s.x = px + alpha * rx;
        s.y = py + alpha * ry;
        if dt > 0.0 {
            s.vx += beta * rx / dt;
            s.vy += beta * ry / dt;
        }
        let speed = s.vx.hypot(s.vy);
        if speed > max_speed {
            let k = max_speed / speed;
            s.vx *= k;
            s.vy *= k;
        }
        s.t = t;
        s.width += APPEARANCE_RATE * (c.width - s.width);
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
