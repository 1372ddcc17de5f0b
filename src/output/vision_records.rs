//! Every camera frame's detection and label, kept in memory for the detector's evaluation
//! (`followbot eval-vision`): a [`Sink`] the caller lends to the run and reads afterwards.

use crate::error::Result;
use crate::output::sink::{CameraSeen, Sink};
use crate::vision::eval::{FrameRecord, GroundTruth};

/// The frames of a run with ground truth (a scene with a person), in order.
#[derive(Debug, Clone, Default)]
pub struct VisionRecords {
    /// One record per camera frame that had a label.
    pub records: Vec<FrameRecord>,
}

impl Sink for VisionRecords {
    fn camera(&mut self, seen: &CameraSeen) -> Result<()> {
        if let Some(t) = &seen.truth {
            self.records.push(FrameRecord {
                detected: seen.detection,
                truth: GroundTruth::from_label(t),
            });
        }
        Ok(())
    }
}
