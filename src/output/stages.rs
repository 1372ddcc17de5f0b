//! Per-stage wall-clock timings of the tick, kept in fixed log-spaced histograms so that memory
//! stays flat however long the run (no sample list grows with duration).
//!
//! Every timer sits in [`crate::sim::Sim::tick`] and nowhere else: each stage starts a clock before
//! it runs and adds the elapsed time after. The one split the tick cannot see is inside a
//! frame's read: the eyes hand back the instant the pixels were ready, and the tick books the
//! wait before it as readback and the detection after it as detect. Medians are read off the histogram: bins are
//! 1/128 of a decade wide (1.8 %), so a median is within 0.9 % of the true sample median.

use std::time::{Duration, Instant};

use serde::Serialize;

/// The stages of a tick, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Wheel motors, the person's walk and the rapier step.
    Physics,
    /// One laser scan.
    Laser,
    /// Encoding and submitting a camera frame (and the ground-truth label).
    Render,
    /// Waiting for a frame's pixels (and copying out a frame that is to be written).
    Readback,
    /// The red-target detector (or the oracle) on one frame, on the mapped readback.
    Detect,
    /// The controller's update.
    Control,
    /// Logs, metrics and frames handed to the PNG writer.
    Record,
}

impl Stage {
    /// Every stage, in tick order.
    pub const ALL: [Stage; 7] = [
        Stage::Physics,
        Stage::Laser,
        Stage::Render,
        Stage::Readback,
        Stage::Detect,
        Stage::Control,
        Stage::Record,
    ];

    /// The stage's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Physics => "physics",
            Stage::Laser => "laser",
            Stage::Render => "render",
            Stage::Readback => "readback",
            Stage::Detect => "detect",
            Stage::Control => "control",
            Stage::Record => "record",
        }
    }
}

/// Bins per decade.
const PER_DECADE: f64 = 128.0;
/// Smallest time binned, s (10 ns); anything shorter lands in bin 0.
const FLOOR_S: f64 = 1e-8;
/// Nine decades: 10 ns to 10 s.
const BINS: usize = 9 * 128;

/// A log-spaced histogram of durations.
#[derive(Debug, Clone)]
struct Histogram {
    counts: Vec<u64>,
    n: u64,
    total: f64,
}

impl Histogram {
    fn new() -> Self {
        Self {
            counts: vec![0; BINS],
            n: 0,
            total: 0.0,
        }
    }

    fn add(&mut self, seconds: f64) {
        let bin = ((seconds / FLOOR_S).max(1.0).log10() * PER_DECADE) as usize;
        self.counts[bin.min(BINS - 1)] += 1;
        self.n += 1;
        self.total += seconds;
    }

    /// The median, at the geometric centre of its bin, s.
    fn median(&self) -> Option<f64> {
        if self.n == 0 {
            return None;
        }
        let half = self.n.div_ceil(2);
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= half {
                return Some(FLOOR_S * 10f64.powf((i as f64 + 0.5) / PER_DECADE));
            }
        }
        None
    }
}

/// The timings of one run.
#[derive(Debug, Clone)]
pub struct StageTimes {
    hist: Vec<Histogram>,
}

impl Default for StageTimes {
    fn default() -> Self {
        Self {
            hist: Stage::ALL.iter().map(|_| Histogram::new()).collect(),
        }
    }
}

/// One stage's figures, as `metrics.json` and `followbot bench` report them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StageReport {
    /// The stage.
    pub stage: &'static str,
    /// Times it ran.
    pub calls: u64,
    /// Median time per call, µs (within 0.9 %).
    pub median_us: Option<f64>,
    /// Mean time per call, µs.
    pub mean_us: Option<f64>,
    /// Total time, s.
    pub total_s: f64,
}

impl StageTimes {
    /// Adds the time since `start` to `stage`.
    pub fn add(&mut self, stage: Stage, start: Instant) {
        self.add_duration(stage, start.elapsed());
    }

    /// Adds the time from `start` to `end` to `stage` (zero if `end` is earlier).
    pub fn add_span(&mut self, stage: Stage, start: Instant, end: Instant) {
        self.add_duration(stage, end.saturating_duration_since(start));
    }

    /// Adds a duration to `stage`.
    pub fn add_duration(&mut self, stage: Stage, d: Duration) {
        self.hist[stage as usize].add(d.as_secs_f64());
    }

    /// The figures of every stage, in tick order.
    pub fn report(&self) -> Vec<StageReport> {
        Stage::ALL
            .iter()
            .map(|&s| {
                let h = &self.hist[s as usize];
                StageReport {
                    stage: s.name(),
                    calls: h.n,
                    median_us: h.median().map(|m| m * 1e6),
                    mean_us: (h.n > 0).then(|| h.total / h.n as f64 * 1e6),
                    total_s: h.total,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_is_within_a_bin() {
        let mut t = StageTimes::default();
        for us in [10.0, 20.0, 30.0, 40.0, 1000.0] {
            t.add_duration(Stage::Laser, Duration::from_secs_f64(us * 1e-6));
        }
        let r = t.report();
        let laser = r[1];
        assert_eq!(laser.stage, "laser");
        assert_eq!(laser.calls, 5);
        let m = laser.median_us.expect("median");
        assert!((m - 30.0).abs() / 30.0 < 0.01, "{m}");
        assert!((laser.mean_us.expect("mean") - 220.0).abs() < 1e-6);
        assert_eq!(r[0].calls, 0);
        assert_eq!(r[0].median_us, None);
    }

    #[test]
    fn extremes_are_clamped_into_the_histogram() {
        let mut t = StageTimes::default();
        t.add_duration(Stage::Physics, Duration::ZERO);
        t.add_duration(Stage::Physics, Duration::from_secs(100));
        assert_eq!(t.report()[0].calls, 2);
    }
}
