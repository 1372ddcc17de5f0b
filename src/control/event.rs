//! What a controller reports besides its commands: its state, its events, and what it
//! believes (for logs, metrics, recordings and windows; never fed back into the world).

use serde::{Serialize, Serializer};

use super::cause::Cause;
use crate::types::TrackEvent;

/// The follower's states, named as in the paper's flow charts. Other controllers report the
/// state that describes them best (a controller that only turns toward the target is always
/// in `Follow` once it has seen it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum State {
    /// No target yet: turn in place until it is seen.
    Search,
    /// Face the target and keep the follow distance.
    Follow,
    /// Go round an obstacle through a dummy point.
    Avoid,
    /// Target lost: go to where it was last seen.
    Reacquire,
}

impl State {
    /// The state's name as logs and `expect.must_enter` spell it.
    pub fn name(&self) -> &'static str {
        match self {
            State::Search => "Search",
            State::Follow => "Follow",
            State::Avoid => "Avoid",
            State::Reacquire => "Reacquire",
        }
    }
}

/// Something a controller did that the run logs to `events.jsonl`:
/// `{"t", "event": "state", "from", "to", "reason", "cause"}` or
/// `{"t", "event": "dummy_point", "x", "y"}`; or something the target tracker did, at a
/// camera frame (issue 16): `{"event": "track", "t", "kind", ...}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum ControlEvent {
    /// A state transition.
    State {
        /// Time, s.
        t: f64,
        /// The state left.
        from: State,
        /// The state entered.
        to: State,
        /// Why (logged as its text, `reason`, and its kind, `cause`).
        #[serde(flatten, serialize_with = "cause_fields")]
        cause: Cause,
    },
    /// A dummy point was placed to go round an obstacle (odometry frame).
    DummyPoint {
        /// Time, s.
        t: f64,
        /// x, m.
        x: f64,
        /// y, m.
        y: f64,
    },
    /// The target tracker's event (issue 16): a track started, coasting, recovered, lost,
    /// or the identity followed switched. Raised by the detector, not the controller.
    Track(TrackEvent),
}

/// The follower's events under their old name.
pub type FollowerEvent = ControlEvent;

fn cause_fields<S: Serializer>(cause: &Cause, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(2))?;
    m.serialize_entry("reason", &cause.to_string())?;
    m.serialize_entry("cause", cause.kind())?;
    m.end()
}

/// What a controller believes at a tick, for displays and recordings (the window's panel,
/// MCAP's `/follower`). Positions are in the odometry frame, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Status {
    /// The state, when the controller has one.
    pub state: Option<State>,
    /// The target's estimated position, when it has one.
    pub target: Option<(f64, f64)>,
    /// Where the target was last seen.
    pub last_seen: Option<(f64, f64)>,
    /// The dummy point being driven to.
    pub dummy_point: Option<(f64, f64)>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::TrackEventKind;

    #[test]
    fn a_track_event_is_one_flat_line_tagged_track() {
        let e = ControlEvent::Track(TrackEvent {
            t: 2.5,
            kind: TrackEventKind::Started {
                id: 1,
                x: 1.0,
                y: -0.5,
            },
        });
        let text = serde_json::to_string(&e).expect("json");
        assert_eq!(
            text,
            r#"{"event":"track","t":2.5,"kind":"started","id":1,"x":1.0,"y":-0.5}"#
        );
    }
}
