//! What the window shows from the run: a [`Sink`] lent to the simulation, fed the same records
//! as the run's files, read by the window after each batch of steps.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use crate::Result;
use crate::control::ControlEvent;
use crate::geom::Pose2;
use crate::output::sink::{CameraSeen, Contact, Sink, Tick};
use crate::output::tracks::Track;
use crate::render::Frame;
use crate::types::TrackEventKind;
use crate::vision::Detection;

/// The latest of the run, as the window shows it.
#[derive(Debug, Default)]
pub struct Feed {
    /// The latest control tick.
    pub tick: Option<Tick>,
    /// The latest robot camera frame and what the detector saw in it.
    pub camera: Option<(Arc<Frame>, Option<Detection>)>,
    /// The latest state change, as text (`Search -> Follow: target seen ...`), or the
    /// tracker's latest loss or switch of identity.
    pub last_event: Option<String>,
    /// Contacts the robot began so far.
    pub collisions: u64,
    /// The person's path on the floor, m, oldest first (thinned as the plot's are).
    pub human_path: Track,
    /// The robot's path on the floor, m, oldest first.
    pub robot_path: Track,
}

/// The sink the window lends to its run.
#[derive(Debug, Clone, Default)]
pub struct FeedSink(pub Rc<RefCell<Feed>>);

impl Sink for FeedSink {
    fn wants_camera_frame(&self, _index: u64) -> bool {
        true
    }

    fn contact(&mut self, _contact: &Contact) -> Result<()> {
        self.0.borrow_mut().collisions += 1;
        Ok(())
    }

    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        if let Some(f) = &seen.frame {
            self.0.borrow_mut().camera = Some((f.clone(), seen.detection));
        }
        Ok(())
    }

    fn tick(&mut self, tick: &Tick) -> Result<()> {
        let mut f = self.0.borrow_mut();
        f.tick = Some(*tick);
        f.robot_path.push((tick.robot.x, tick.robot.y));
        if let Some(h) = tick.human {
            f.human_path.push(h);
        }
        Ok(())
    }

    fn event(&mut self, event: &ControlEvent, _robot: Pose2) -> Result<()> {
        let text = match event {
            ControlEvent::State { t, from, to, cause } => {
                Some(format!("{t:.1}s {} -> {}: {cause}", from.name(), to.name()))
            }
            // issue 16: a lost track and a switch of identity show as the latest event
            ControlEvent::Track(e) => match e.kind {
                TrackEventKind::Lost { id, coasted } => Some(format!(
                    "{:.1}s track {id} lost ({coasted:.1} s unseen)",
                    e.t
                )),
                TrackEventKind::Switched { from, to } => {
                    Some(format!("{:.1}s track switched: {from} -> {to}", e.t))
                }
                _ => None,
            },
            ControlEvent::DummyPoint { .. } => None,
        };
        if let Some(text) = text {
            self.0.borrow_mut().last_event = Some(text);
        }
        Ok(())
    }
}
