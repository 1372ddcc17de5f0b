//! The application layer: what the commands do, over the library. Each command's logic lives
//! here and returns data; `main.rs` parses arguments, prints and picks exit codes.
//!
//! - [`at_pose`]: a scan or a rendered view with the robot placed by hand (`scan`, `render`);
//! - [`suite`]: every scene with an `expect` section, one row per run (`suite`);
//! - [`eval`]: the detector against ground truth over a run (`eval-vision`);
//! - [`bench`](mod@bench): the standard workload and its variants (`bench`);
//! - [`preview`]: a scene's layout drawn without running it (`preview`);
//! - `play`: the window, the person driven live (`play`; only with the `play` feature).
//!
//! Commands that make several runs open one GPU for all of them ([`GpuCache`]).

pub mod at_pose;
pub mod bench;
pub mod compare;
pub mod eval;
#[cfg(feature = "play")]
pub mod play;
pub mod preview;
pub mod suite;
pub mod suite_guard;
pub mod sweep;

use crate::error::Result;
use crate::render::{Backend, Gpu};
use crate::scene::SceneDef;
use crate::sim::RunOptions;

/// One GPU for all the runs of a command, opened on the first run that needs one.
#[derive(Default)]
pub struct GpuCache {
    backend: Backend,
    gpu: Option<Gpu>,
}

impl GpuCache {
    /// A cache that opens `backend` when first asked.
    pub fn new(backend: Backend) -> Self {
        Self { backend, gpu: None }
    }

    /// The GPU a run of `scene` with `opts` needs (opened now if it is the first), or `None`
    /// when the run does not render.
    pub fn for_run(&mut self, scene: &SceneDef, opts: &RunOptions) -> Result<Option<&Gpu>> {
        if !opts.needs_gpu(scene) {
            return Ok(None);
        }
        self.get().map(Some)
    }

    /// The GPU, opened now if it is the first call.
    pub fn get(&mut self) -> Result<&Gpu> {
        if self.gpu.is_none() {
            self.gpu = Some(Gpu::new(self.backend)?);
        }
        self.gpu
            .as_ref()
            .ok_or_else(|| crate::Error::Gpu("the GPU could not be kept".into()))
    }
}
