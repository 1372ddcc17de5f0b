//! The paper's follower state machine (section III, Figs. 3 and 5).
//!
//! PLACEHOLDER until the follower issue lands: it stands still in `Search`.

use serde::Serialize;

use super::{Observation, WheelCommand};
use crate::scene::{FollowerDef, RobotDef};

/// The follower's states, named as in the paper's flow charts.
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

/// Something the follower did that the run logs to `events.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum FollowerEvent {
    /// A state transition.
    State {
        /// Time, s.
        t: f64,
        /// The state left.
        from: State,
        /// The state entered.
        to: State,
        /// Why.
        reason: String,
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
}

/// The follower.
#[derive(Debug, Clone)]
pub struct Follower {
    def: FollowerDef,
    state: State,
    events: Vec<FollowerEvent>,
}

impl Follower {
    /// A follower with the scene's parameters for a robot of the scene's size.
    pub fn new(def: &FollowerDef, _robot: &RobotDef) -> Self {
        Self {
            def: def.clone(),
            state: State::Search,
            events: Vec::new(),
        }
    }

    /// The parameters.
    pub fn def(&self) -> &FollowerDef {
        &self.def
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Takes the events logged since the last call.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, FollowerEvent> {
        self.events.drain(..)
    }

    /// One control tick.
    pub fn update(&mut self, _obs: &Observation) -> WheelCommand {
        WheelCommand::STOP
    }
}
