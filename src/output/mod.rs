//! What a run writes: logs, metrics, frames and plots. Every file is written atomically
//! (a temporary file in the same folder, renamed into place when complete).

pub mod log;
pub mod metrics;

pub use log::{AtomicFile, write_atomic};
