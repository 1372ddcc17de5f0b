//! The sweep's PNG plots, drawn with plotters on its bitmap backend: for each axis with more
//! than one value, the success rate against it (the other axes pooled) with its 95 % Wilson
//! interval, and the mean of a chosen metric with a 95 % interval (mean ± 1.96 s/√n, normal
//! approximation; none for a single run). The font is DejaVu Sans, embedded
//! (`assets/fonts/`, with its licence), so that the bytes are the same on every machine.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::Plan;
use super::merge::{Row, Z95, group_by};
use crate::error::{Error, Result};

/// The embedded font.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// Plot size, px.
const SIZE: (u32, u32) = (800, 500);

fn font_ready() -> Result<()> {
    static READY: OnceLock<bool> = OnceLock::new();
    let ok = *READY.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::io(
            "reading the embedded font",
            "assets/fonts/DejaVuSans.ttf",
            std::io::Error::other("not a font plotters can read"),
        ))
    }
}

/// One point of a plot: (low, value, high).
pub type Point = Option<(f64, f64, f64)>;

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io("drawing", path, std::io::Error::other(e.to_string()))
}

/// Draws one plot: `labels` along x (one category each), `points` with their intervals.
pub fn draw(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    labels: &[String],
    points: &[Point],
    y_range: Option<(f64, f64)>,
) -> Result<Vec<u8>> {
    font_ready()?;
    let (w, h) = SIZE;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let (y0, y1) = y_range.unwrap_or_else(|| {
        let (lo, hi) = points
            .iter()
            .flatten()
            .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.2)));
        if lo > hi {
            (0.0, 1.0)
        } else {
            let pad = ((hi - lo) * 0.1).max(1e-3);
            ((lo - pad).min(0.0f64.max(lo - pad)), hi + pad)
        }
    });
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        // A segmented range a..b has the segments a ..= b: one per label.
        let n = labels.len().max(1) as i32;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((0..n - 1).into_segmented(), y0..y1)
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_labels(labels.len().max(1))
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                    labels.get(*i as usize).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            })
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        let blue = RGBColor(31, 90, 180);
        let pts: Vec<(SegmentValue<i32>, f64)> = points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.map(|p| (SegmentValue::CenterOf(i as i32), p.1)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.iter().cloned(), blue.stroke_width(2)))
            .map_err(|e| plot_error(path, e))?;
        chart
            .draw_series(points.iter().enumerate().filter_map(|(i, p)| {
                p.map(|(lo, mid, hi)| {
                    ErrorBar::new_vertical(
                        SegmentValue::CenterOf(i as i32),
                        lo,
                        mid,
                        hi,
                        blue.stroke_width(2),
                        12,
                    )
                })
            }))
            .map_err(|e| plot_error(path, e))?;
        chart
            .draw_series(
                pts.iter()
                    .map(|(x, y)| Circle::new((x.clone(), *y), 4, blue.filled())),
            )
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    crate::output::frames::encode_rgb(&buf, w, h, path)
}

/// A file name from an axis path or metric: letters, digits, `.`, `-` and `_` kept.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes `plots/success_<axis>.png` and `plots/<metric>_<axis>.png` for every axis with
/// more than one value; returns the files written.
pub fn write_plots(dir: &Path, plan: &Plan, rows: &[Row], metric: &str) -> Result<Vec<PathBuf>> {
    let out = dir.join("plots");
    let mut files = Vec::new();
    for (k, axis) in plan.axes.iter().enumerate() {
        if axis.values.len() < 2 {
            continue;
        }
        crate::output::log::create_dir(&out)?;
        let groups = group_by(rows, |r| vec![r.params[k].clone()], &[metric]);
        let labels: Vec<String> = groups.iter().map(|g| g.params[0].clone()).collect();
        let success: Vec<Point> = groups
            .iter()
            .map(|g| {
                g.rate().map(|r| {
                    let (lo, hi) = g.interval();
                    (lo, r, hi)
                })
            })
            .collect();
        let runs: u64 = groups.iter().map(|g| g.ok).sum();
        let p = out.join(format!("success_{}.png", file_part(&axis.path)));
        let png = draw(
            &p,
            &format!("{}: success rate ({runs} runs, 95 % Wilson)", plan.name),
            &axis.path,
            "success rate",
            &labels,
            &success,
            Some((0.0, 1.05)),
        )?;
        crate::output::write_atomic(&p, &png)?;
        files.push(p);
        let values: Vec<Point> = groups
            .iter()
            .map(|g| {
                let key = g.params[0].as_str();
                let v: Vec<f64> = rows
                    .iter()
                    .filter(|r| r.status == "ok" && r.params[k] == key)
                    .filter_map(|r| r.num(metric))
                    .collect();
                mean_interval(&v)
            })
            .collect();
        if values.iter().all(Option::is_none) {
            continue;
        }
        let p = out.join(format!(
            "{}_{}.png",
            file_part(metric),
            file_part(&axis.path)
        ));
        let png = draw(
            &p,
            &format!("{}: mean {metric} (95 % interval)", plan.name),
            &axis.path,
            metric,
            &labels,
            &values,
            None,
        )?;
        crate::output::write_atomic(&p, &png)?;
        files.push(p);
    }
    Ok(files)
}

/// Mean and its 95 % interval (normal approximation), `None` without values.
pub fn mean_interval(v: &[f64]) -> Point {
    let m = super::merge::mean(v)?;
    if v.len() < 2 {
        return Some((m, m, m));
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
    let half = Z95 * (var / v.len() as f64).sqrt();
    Some((m - half, m, m + half))
}
