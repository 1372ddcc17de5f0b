//! What the target tracker reports (issue 16): plain data, handed from vision to the run's
//! outputs as `ControlEvent::Track`.

use serde::Serialize;

/// Something the target tracker did at a camera frame. In `events.jsonl`:
/// `{"event": "track", "t", "kind": "started", "id", "x", "y"}` and the like (the kind's
/// fields beside `t`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackEvent {
    /// Capture time of the frame, s.
    pub t: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: TrackEventKind,
}

/// The kinds of [`TrackEvent`]. Track ids count from 1 in each run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TrackEventKind {
    /// A track began on a blob, at (x, y), m, in the odometry frame.
    Started {
        /// The new track's id.
        id: u32,
        /// Position, m (odometry frame).
        x: f64,
        /// Position, m (odometry frame).
        y: f64,
    },
    /// The track had no admissible candidate in this frame, its first such frame: it coasts
    /// (no target is reported, the prediction goes on).
    Coasting {
        /// The track's id.
        id: u32,
    },
    /// The track was matched again after coasting for `after` seconds.
    Recovered {
        /// The track's id.
        id: u32,
        /// Time since its last match, s.
        after: f64,
    },
    /// The track coasted past the tracker's limit and was dropped.
    Lost {
        /// The track's id.
        id: u32,
        /// Time since its last match, s.
        coasted: f64,
    },
    /// A new track replaced a lost one: the identity the robot follows changed (the tracker
    /// cannot tell whether the new track is the same person).
    Switched {
        /// The lost track's id.
        from: u32,
        /// The new track's id.
        to: u32,
    },
}

impl TrackEventKind {
    /// The kind's name as `events.jsonl` spells it (`started`, `coasting`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            TrackEventKind::Started { .. } => "started",
            TrackEventKind::Coasting { .. } => "coasting",
            TrackEventKind::Recovered { .. } => "recovered",
            TrackEventKind::Lost { .. } => "lost",
            TrackEventKind::Switched { .. } => "switched",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_serialise_flat_with_their_kind() {
        let e = TrackEvent {
            t: 1.5,
            kind: TrackEventKind::Switched { from: 1, to: 2 },
        };
        let v = serde_json::to_value(e).expect("json");
        assert_eq!(
            v,
            serde_json::json!({"t": 1.5, "kind": "switched", "from": 1, "to": 2})
        );
        assert_eq!(e.kind.name(), "switched");
    }
}
