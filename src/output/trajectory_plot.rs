//! `trajectory.png` as a [`Sink`]: the paths, dummy points and state changes of a run, drawn
//! when it closes (the drawing is [`super::plot`]).

use std::path::PathBuf;

use crate::control::ControlEvent;
use crate::error::Result;
use crate::geom::Pose2;
use crate::output::plot::{PlotData, plot_trajectory, save_png};
use crate::output::report::Metrics;
use crate::output::sink::{Sink, Tick};
use crate::output::tracks::Track;
use crate::scene::SceneDef;

/// Size of `trajectory.png`, px.
const PLOT_SIZE: (u32, u32) = (960, 720);

/// Most dummy points and state marks kept for the plot (the first ones; events.jsonl has all).
const MAX_MARKS: usize = 4096;

/// Draws `trajectory.png` into a run folder at the end of the run.
pub struct TrajectoryPlot<'a> {
    scene: &'a SceneDef,
    path: PathBuf,
    /// The odometry frame's origin in the world: the robot's start pose.
    odom_origin: Pose2,
    robot: Track,
    human: Track,
    dummy_points: Vec<(f64, f64)>,
    state_changes: Vec<(f64, f64, &'static str)>,
}

impl<'a> TrajectoryPlot<'a> {
    /// A plot of a run of `scene`, to be written to `path`.
    pub fn new(scene: &'a SceneDef, path: PathBuf) -> Self {
        let s = &scene.robot.start;
        Self {
            scene,
            path,
            odom_origin: Pose2::new(s.x, s.y, s.yaw_deg.to_radians()),
            robot: Track::new(),
            human: Track::new(),
            dummy_points: Vec::new(),
            state_changes: Vec::new(),
        }
    }
}

impl Sink for TrajectoryPlot<'_> {
    fn tick(&mut self, tick: &Tick) -> Result<()> {
        self.robot.push((tick.robot.x, tick.robot.y));
        if let Some(h) = tick.human {
            self.human.push(h);
        }
        Ok(())
    }

    fn event(&mut self, ev: &ControlEvent, robot: Pose2) -> Result<()> {
        match ev {
            ControlEvent::State { to, .. } if self.state_changes.len() < MAX_MARKS => {
                self.state_changes.push((robot.x, robot.y, to.name()));
            }
            ControlEvent::DummyPoint { x, y, .. } if self.dummy_points.len() < MAX_MARKS => {
                self.dummy_points
                    .push(self.odom_origin.transform_point(*x, *y));
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(&mut self, _metrics: &Metrics) -> Result<()> {
        let human = self.human.points_f64();
        let robot = self.robot.points_f64();
        let data = PlotData {
            scene: self.scene,
            human: &human,
            robot: &robot,
            dummy_points: &self.dummy_points,
            state_changes: &self.state_changes,
            title: "",
        };
        let img = plot_trajectory(&data, PLOT_SIZE.0, PLOT_SIZE.1);
        save_png(&img, &self.path)
    }
}
