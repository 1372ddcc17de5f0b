//! `followbot eval-vision`: a run with the camera, every frame's detection against its ground
//! truth.

use std::sync::atomic::AtomicBool;

use crate::error::Result;
use crate::output::VisionRecords;
use crate::render::Backend;
use crate::scene::{SceneDef, VisionSource};
use crate::sim::{RunOptions, Sim};
use crate::vision::eval::{EvalConfig, VisionReport, evaluate};

/// Runs `scene` with the camera (whatever its vision source) and evaluates the detector over
/// every frame; `progress(step, total)` as [`Sim::run_steps`] calls it.
pub fn eval_vision(
    scene: &SceneDef,
    backend: Backend,
    stop: &AtomicBool,
    progress: impl FnMut(u64, u64),
) -> Result<VisionReport> {
    let mut scene = scene.clone();
    scene.vision.source = VisionSource::Camera;
    let opts = RunOptions::default();
    let gpu = opts.open_gpu(&scene, backend)?;
    let mut records = VisionRecords::default();
    {
        let sinks: Vec<Box<dyn crate::output::Sink + '_>> = vec![Box::new(&mut records)];
        let mut sim = Sim::with_sinks(&scene, gpu.as_ref(), &opts, sinks)?;
        let result = sim.run_steps(stop, progress);
        sim.close(result)?;
    }
    Ok(evaluate(&records.records, &EvalConfig::default()))
}
