//! What a run writes: logs, metrics, frame sequences and plots, each behind the [`Sink`] seam.
//! Every file is written atomically (a temporary file in the same folder, renamed into place
//! when complete).

pub mod font;
pub mod frames;
pub mod log;
pub mod mcap;
pub mod metrics;
pub mod plot;
pub mod report;
pub mod run_files;
pub mod rundir;
pub mod schema;
pub mod sink;
pub mod social;
pub mod stages;
pub mod tracks;
pub mod trajectory_plot;
pub mod verdict;
pub mod vision_records;

pub use frames::{FrameWriter, FramesWritten, Stream};
pub use log::{AtomicFile, write_atomic};
pub use run_files::{RunFiles, RunFilesOptions};
pub use sink::{CameraSeen, Contact, Sink, Tick};
pub use social::{PersonSample, SocialMetrics, SocialTick};
pub use trajectory_plot::TrajectoryPlot;
pub use vision_records::VisionRecords;
