//! One GPU (llvmpipe in CI) shared by a test binary's runs, lent to each `Sim` as the
//! application layer does.
#![allow(dead_code)]

use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;

use followbot::output::metrics::Metrics;
use followbot::render::{Backend, Gpu};
use followbot::scene::SceneDef;
use followbot::sim::{RunOptions, Sim};

/// The test binary's GPU, opened on first use; a machine without one fails the test with the
/// adapter error (render tests never skip).
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new(Backend::Auto).map_err(|e| e.to_string())) {
        Ok(g) => g,
        Err(e) => panic!("no GPU adapter for the tests: {e}"),
    }
}

/// The GPU a run of `scene` with `opts` needs, if any.
pub fn gpu_for(scene: &SceneDef, opts: &RunOptions) -> Option<&'static Gpu> {
    opts.needs_gpu(scene).then(gpu)
}

/// A whole run of `scene` with `opts`.
pub fn run(scene: &SceneDef, opts: &RunOptions) -> followbot::Result<Metrics> {
    Sim::new(scene, gpu_for(scene, opts), opts)?.run(&AtomicBool::new(false), |_, _| {})
}
