//! Detector evaluation against ground truth: the statistics of `followbot eval-vision`.
//!
//! The caller (the simulator) pairs each camera frame's detection with a [`GroundTruth`]
//! computed from geometry, and [`evaluate`] summarises them:
//!
//! * A detection on a visible frame is a **hit** when its centroid is within
//!   [`EvalConfig::match_margin_px`] of the truth box (the box grown by the margin on every
//!   side), or, when the truth has no box, within [`EvalConfig::match_radius_px`] of the truth
//!   centroid. A detection far from the truth (a distractor) is not a hit.
//! * **Detection rate** = hits / visible frames (`None` with no visible frame). The looser
//!   "anything detected while visible" count is reported too, as `detected_visible`.
//! * **False positives** = detections on frames where the target is not visible, plus
//!   detections on visible frames that are not hits; both counts are also given apart.
//! * **Errors** over the hits only: centroid (px, Euclidean), bearing (deg, absolute, wrapped
//!   to [0, 180]), range (m, absolute).
//! * **Percentiles** interpolate linearly between order statistics (NumPy's default, Hyndman
//!   and Fan's type 7): for sorted x_0 <= ... <= x_{n-1}, the p-th percentile is at rank
//!   h = (n - 1) p / 100, x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)). So the median
//!   is the middle value, or the mean of the two middle ones.

use serde::{Deserialize, Serialize};

use super::Detection;
use crate::geom::wrap_angle;
use crate::world::truth::ShirtTruth;

/// What was really in view in one camera frame, from geometry (not from the image).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Whether any of the shirt is visible (in the image and not occluded).
    pub visible: bool,
    /// Projected shirt centroid column, px (continuous, like [`Detection::cx`]).
    pub cx: f64,
    /// Projected shirt centroid row, px.
    pub cy: f64,
    /// Projected shirt box (x0, y0, x1, y1), px, continuous, clipped to the image; `None` when
    /// not computed.
    pub bbox: Option<[f64; 4]>,
    /// True bearing from the camera's axis, rad, left positive (as [`Detection::bearing`]).
    pub bearing: f64,
    /// True camera-to-shirt-surface range, m (as [`Detection::range`]).
    pub range: f64,
    /// Estimated visible shirt area, px, when known.
    pub pixels: Option<f64>,
}

impl GroundTruth {
    /// The evaluation's view of a frame's label.
    pub fn from_label(t: &ShirtTruth) -> GroundTruth {
        GroundTruth {
            visible: t.visible,
            cx: t.cx,
            cy: t.cy,
            bbox: t.visible.then_some(t.bbox),
            bearing: t.bearing,
            range: t.range,
            pixels: Some(t.area),
        }
    }
}

/// One camera frame: what the detector said and what was true.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameRecord {
    /// The detector's output.
    pub detected: Option<Detection>,
    /// Ground truth.
    pub truth: GroundTruth,
}

/// How detections are matched to the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    /// A detection whose centroid lies within this many px of the truth box is a hit.
    /// Default 5.
    pub match_margin_px: f64,
    /// Without a truth box: within this many px of the truth centroid. Default 20.
    pub match_radius_px: f64,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            match_margin_px: 5.0,
            match_radius_px: 20.0,
        }
    }
}

/// Median, 95th percentile and maximum of one error, over `n` samples (`None`s when n = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ErrorStats {
    /// Samples.
    pub n: usize,
    /// Median.
    pub median: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
}

impl ErrorStats {
    /// The statistics of `values` (reordered; NaNs must not occur).
    pub fn of(values: &mut [f64]) -> Self {
        values.sort_by(f64::total_cmp);
        Self {
            n: values.len(),
            median: percentile_sorted(values, 50.0),
            p95: percentile_sorted(values, 95.0),
            max: values.last().copied(),
        }
    }
}

/// The p-th percentile (0..=100) of sorted values, linear between order statistics (type 7).
pub fn percentile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * (p / 100.0).clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The summary `followbot eval-vision` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VisionReport {
    /// Camera frames.
    pub frames: usize,
    /// Frames where the target was visible.
    pub visible_frames: usize,
    /// Frames with a detection.
    pub detected_frames: usize,
    /// Frames with a detection while visible (hit or not).
    pub detected_visible: usize,
    /// Detections that matched the truth.
    pub hits: usize,
    /// hits / visible_frames.
    pub detection_rate: Option<f64>,
    /// Detections while not visible plus detections far from the truth.
    pub false_positives: usize,
    /// Detections while not visible.
    pub false_positives_not_visible: usize,
    /// Detections while visible but far from the truth.
    pub false_positives_far: usize,
    /// Centroid error over hits, px.
    pub centroid_error_px: ErrorStats,
    /// Absolute bearing error over hits, deg.
    pub bearing_error_deg: ErrorStats,
    /// Absolute range error over hits, m.
    pub range_error_m: ErrorStats,
    /// The matching rule used.
    pub config: EvalConfig,
}

/// Whether a detection matches the truth (see the module docs).
pub fn is_hit(det: &Detection, truth: &GroundTruth, cfg: &EvalConfig) -> bool {
    if !truth.visible {
        return false;
    }
    match truth.bbox {
        Some([x0, y0, x1, y1]) => {
            let m = cfg.match_margin_px;
            det.cx >= x0 - m && det.cx <= x1 + m && det.cy >= y0 - m && det.cy <= y1 + m
        }
        None => (det.cx - truth.cx).hypot(det.cy - truth.cy) <= cfg.match_radius_px,
    }
}

/// Summarises per-frame records.
pub fn evaluate(records: &[FrameRecord], cfg: &EvalConfig) -> VisionReport {
    let (mut visible, mut detected, mut detected_visible, mut hits) = (0, 0, 0, 0);
    let (mut fp_hidden, mut fp_far) = (0, 0);
    let (mut ec, mut eb, mut er) = (Vec::new(), Vec::new(), Vec::new());
    for r in records {
        let t = &r.truth;
        visible += t.visible as usize;
        let Some(d) = &r.detected else { continue };
        detected += 1;
        if !t.visible {
            fp_hidden += 1;
            continue;
        }
        detected_visible += 1;
        if !is_hit(d, t, cfg) {
            fp_far += 1;
            continue;
        }
        hits += 1;
        ec.push((d.cx - t.cx).hypot(d.cy - t.cy));
        eb.push(wrap_angle(d.bearing - t.bearing).abs().to_degrees());
        er.push((d.range - t.range).abs());
    }
    VisionReport {
        frames: records.len(),
        visible_frames: visible,
        detected_frames: detected,
        detected_visible,
        hits,
        detection_rate: (visible > 0).then(|| hits as f64 / visible as f64),
        false_positives: fp_hidden + fp_far,
        false_positives_not_visible: fp_hidden,
        false_positives_far: fp_far,
        centroid_error_px: ErrorStats::of(&mut ec),
        bearing_error_deg: ErrorStats::of(&mut eb),
        range_error_m: ErrorStats::of(&mut er),
        config: *cfg,
    }
}

impl VisionReport {
    /// A human-readable table.
    pub fn table(&self) -> String {
        let opt = |x: Option<f64>, prec: usize| match x {
            Some(v) => format!("{v:.prec$}"),
            None => "-".to_string(),
        };
        let mut s = String::new();
        s += &format!("frames                {}\n", self.frames);
        s += &format!("visible               {}\n", self.visible_frames);
        s += &format!(
            "detected              {} ({} while visible)\n",
            self.detected_frames, self.detected_visible
        );
        s += &format!(
            "detection rate        {} ({} hits / {} visible)\n",
            opt(self.detection_rate, 3),
            self.hits,
            self.visible_frames
        );
        s += &format!(
            "false positives       {} ({} not visible, {} far from truth)\n",
            self.false_positives, self.false_positives_not_visible, self.false_positives_far
        );
        s += &format!(
            "{:<22}{:>10}{:>10}{:>10}\n",
            "error (over hits)", "median", "p95", "max"
        );
        for (name, e, prec) in [
            ("centroid (px)", &self.centroid_error_px, 2),
            ("bearing (deg)", &self.bearing_error_deg, 3),
            ("range (m)", &self.range_error_m, 4),
        ] {
            s += &format!(
                "{:<22}{:>10}{:>10}{:>10}\n",
                name,
                opt(e.median, prec),
                opt(e.p95, prec),
                opt(e.max, prec)
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(visible: bool, cx: f64) -> GroundTruth {
        GroundTruth {
            visible,
            cx,
            cy: 100.0,
            bbox: Some([cx - 10.0, 80.0, cx + 10.0, 120.0]),
            bearing: 0.1,
            range: 2.0,
            pixels: None,
        }
    }

    fn det(cx: f64, bearing: f64, range: f64) -> Detection {
        Detection {
            cx,
            cy: 100.0,
            pixels: 100,
            bbox: [0; 4],
            rel_size: 0.0,
            bearing,
            range,
            x: 0.0,
            y: 0.0,
        }
    }

    #[test]
    fn percentiles_interpolate_between_ranks() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(percentile_sorted(&v, 50.0), Some(5.5));
        assert!((percentile_sorted(&v, 95.0).unwrap() - 9.55).abs() < 1e-12);
        assert_eq!(percentile_sorted(&v, 0.0), Some(1.0));
        assert_eq!(percentile_sorted(&v, 100.0), Some(10.0));
        assert_eq!(percentile_sorted(&[4.0], 95.0), Some(4.0));
        assert_eq!(percentile_sorted(&[], 50.0), None);
        assert_eq!(percentile_sorted(&[1.0, 2.0, 4.0], 50.0), Some(2.0));
    }

    #[test]
    fn rates_false_positives_and_errors() {
        let mut recs = Vec::new();
        // 10 visible frames with hits, centroid errors 0..9 px, bearing error 0.01 rad x k
        // (sign alternating), range error 0.01 m x k.
        for k in 0..10 {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            recs.push(FrameRecord {
                detected: Some(det(
                    150.0 + k as f64,
                    0.1 + s * 0.01 * k as f64,
                    2.0 - 0.01 * k as f64,
                )),
                truth: truth(true, 150.0),
            });
        }
        // 2 visible frames missed, 1 visible frame with a far detection (a distractor),
        // 3 hidden frames, one of them with a detection.
        recs.push(FrameRecord {
            detected: None,
            truth: truth(true, 150.0),
        });
        recs.push(FrameRecord {
            detected: None,
            truth: truth(true, 150.0),
        });
        recs.push(FrameRecord {
            detected: Some(det(30.0, 0.9, 3.0)),
            truth: truth(true, 150.0),
        });
        recs.push(FrameRecord {
            detected: None,
            truth: truth(false, 0.0),
        });
        recs.push(FrameRecord {
            detected: None,
            truth: truth(false, 0.0),
        });
        recs.push(FrameRecord {
            detected: Some(det(40.0, 0.5, 1.0)),
            truth: truth(false, 0.0),
        });
        let r = evaluate(&recs, &EvalConfig::default());
        assert_eq!(r.frames, 16);
        assert_eq!(r.visible_frames, 13);
        assert_eq!(r.detected_frames, 12);
        assert_eq!(r.detected_visible, 11);
        assert_eq!(r.hits, 10);
        assert_eq!(r.detection_rate, Some(10.0 / 13.0));
        assert_eq!(r.false_positives, 2);
        assert_eq!(
            (r.false_positives_not_visible, r.false_positives_far),
            (1, 1)
        );
        let c = r.centroid_error_px;
        assert_eq!((c.n, c.median, c.max), (10, Some(4.5), Some(9.0)));
        assert!((c.p95.unwrap() - 8.55).abs() < 1e-12);
        let b = r.bearing_error_deg;
        assert!((b.median.unwrap() - 0.045f64.to_degrees()).abs() < 1e-9);
        assert!((b.p95.unwrap() - 0.0855f64.to_degrees()).abs() < 1e-9);
        assert!((r.range_error_m.median.unwrap() - 0.045).abs() < 1e-12);
        let table = r.table();
        assert!(table.contains("detection rate        0.769"), "{table}");
        assert!(table.contains("1 not visible, 1 far"), "{table}");
        // Serialises for --json.
        let json = serde_json::to_string(&r).unwrap();
        assert!(json.contains("\"detection_rate\""));
    }

    #[test]
    fn matching_uses_the_box_margin_or_the_radius() {
        let cfg = EvalConfig::default();
        let t = truth(true, 150.0); // box x 140..160
        assert!(is_hit(&det(164.9, 0.0, 0.0), &t, &cfg));
        assert!(!is_hit(&det(165.1, 0.0, 0.0), &t, &cfg));
        let t = GroundTruth { bbox: None, ..t };
        assert!(is_hit(&det(169.9, 0.0, 0.0), &t, &cfg));
        assert!(!is_hit(&det(170.1, 0.0, 0.0), &t, &cfg));
        assert!(!is_hit(
            &det(150.0, 0.0, 0.0),
            &GroundTruth {
                visible: false,
                ..t
            },
            &cfg
        ));
    }

    #[test]
    fn no_frames_no_rates() {
        let r = evaluate(&[], &EvalConfig::default());
        assert_eq!(r.detection_rate, None);
        assert_eq!(r.centroid_error_px, ErrorStats::default());
        assert!(r.table().contains("detection rate        -"));
    }

    #[test]
    fn bearing_error_wraps() {
        let recs = [FrameRecord {
            detected: Some(det(150.0, 3.1, 2.0)),
            truth: GroundTruth {
                bearing: -3.1,
                ..truth(true, 150.0)
            },
        }];
        let r = evaluate(&recs, &EvalConfig::default());
        let e = r.bearing_error_deg.median.unwrap();
        assert!(
            (e - (std::f64::consts::TAU - 6.2).to_degrees()).abs() < 1e-9,
            "{e}"
        );
    }
}
