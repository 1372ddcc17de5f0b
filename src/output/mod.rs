//! What a run writes: logs, metrics, frame sequences and plots. Every file is written
//! atomically (a temporary file in the same folder, renamed into place when complete).

mod font;
pub mod frames;
pub mod log;
pub mod metrics;
pub mod plot;
pub mod rundir;
pub mod verdict;

pub use frames::{FrameWriter, FramesWritten, Stream};
pub use log::{AtomicFile, write_atomic};
