//! Where a run chooses its sinks: one line per output.

use crate::error::Result;
use crate::output::log::WriteBudget;
use crate::output::run_files::{RunFiles, RunFilesOptions};
use crate::output::sink::Sink;
use crate::output::trajectory_plot::TrajectoryPlot;
use crate::scene::SceneDef;

use super::RunOptions;

/// The sinks `opts` asks for, in the order they are fed and finished: the MCAP recording (its
/// own file, with or without a run folder), the plot, then the run folder's files (whose
/// `metrics.json` is written last of all).
pub fn standard<'a>(scene: &'a SceneDef, opts: &RunOptions) -> Result<Vec<Box<dyn Sink + 'a>>> {
    // The run folder first: it takes the folder's lock and clears an earlier run's files
    // before any other sink writes there; it is fed and finished last.
    let files = match &opts.out {
        Some(dir) => {
            let budget: Option<WriteBudget> = opts
                .faults
                .disk_bytes
                .map(|b| std::sync::Arc::new(std::sync::atomic::AtomicU64::new(b)));
            let mcap_here = opts
                .mcap
                .as_ref()
                .is_some_and(|m| m.path == dir.join("run.mcap"));
            Some(RunFiles::new(
                dir,
                RunFilesOptions {
                    scans: opts.log_scans,
                    camera_frames: opts.frames.camera,
                    overview_frames: opts.frames.overview,
                    frame_every: opts.frame_every,
                    plot: opts.plot,
                    mcap: mcap_here,
                    budget,
                },
            )?)
        }
        None => None,
    };
    let mut sinks: Vec<Box<dyn Sink + 'a>> = Vec::new();
    if let Some(m) = &opts.mcap {
        sinks.push(Box::new(crate::output::mcap::McapSink::new(scene, m)?));
    }
    let Some(files) = files else {
        return Ok(sinks);
    };
    if opts.plot {
        sinks.push(Box::new(TrajectoryPlot::new(
            scene,
            files.dir().join("trajectory.png"),
        )));
    }
    sinks.push(Box::new(files));
    Ok(sinks)
}
