//! Where the plot's parts go: the world box in view, the world-to-pixel mapping, the ticks
//! and the legend rows.

use image::Rgb;

use super::raster::Rect;
use super::{PERSON_COLOUR, PlotData, ROBOT_COLOUR};
use crate::output::font::{self, ADVANCE, GLYPH_H};
use crate::scene::ObstacleDef;
use crate::scene::solid::Footprint;

/// World-to-pixel mapping: equal scale on both axes, y up.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// World point at the plot centre, m.
    pub cx: f64,
    pub cy: f64,
    /// Scale, px per m.
    pub k: f64,
    /// Plot centre, px.
    pub pcx: f64,
    pub pcy: f64,
}

impl View {
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.pcx + (x - self.cx) * self.k,
            self.pcy - (y - self.cy) * self.k,
        )
    }
    /// World x range across the plot, m.
    pub fn x_range(&self, plot: &Rect) -> (f64, f64) {
        let h = plot.w() as f64 / 2.0 / self.k;
        (self.cx - h, self.cx + h)
    }
    pub fn y_range(&self, plot: &Rect) -> (f64, f64) {
        let h = plot.h() as f64 / 2.0 / self.k;
        (self.cy - h, self.cy + h)
    }
}

/// A world-space bounding box, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Bounds {
    pub fn of(pts: impl IntoIterator<Item = (f64, f64)>) -> Option<Bounds> {
        pts.into_iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .fold(None, |b, (x, y)| {
                Some(match b {
                    None => Bounds {
                        x0: x,
                        y0: y,
                        x1: x,
                        y1: y,
                    },
                    Some(b) => Bounds {
                        x0: b.x0.min(x),
                        y0: b.y0.min(y),
                        x1: b.x1.max(x),
                        y1: b.y1.max(y),
                    },
                })
            })
    }
    pub fn union(a: Option<Bounds>, b: Bounds) -> Bounds {
        match a {
            None => b,
            Some(a) => Bounds {
                x0: a.x0.min(b.x0),
                y0: a.y0.min(b.y0),
                x1: a.x1.max(b.x1),
                y1: a.y1.max(b.y1),
            },
        }
    }
    pub fn intersect(&self, o: &Bounds) -> Option<Bounds> {
        let b = Bounds {
            x0: self.x0.max(o.x0),
            y0: self.y0.max(o.y0),
            x1: self.x1.min(o.x1),
            y1: self.y1.min(o.y1),
        };
        (b.x0 <= b.x1 && b.y0 <= b.y1).then_some(b)
    }
    /// Centre and half-extents, computed on halves so that nothing overflows.
    pub fn centre_half(&self) -> (f64, f64, f64, f64) {
        (
            self.x0 / 2.0 + self.x1 / 2.0,
            self.y0 / 2.0 + self.y1 / 2.0,
            self.x1 / 2.0 - self.x0 / 2.0,
            self.y1 / 2.0 - self.y0 / 2.0,
        )
    }
}

/// An obstacle's footprint in world coordinates, m.
pub enum Shape {
    Polygon([(f64, f64); 4]),
    Circle((f64, f64), f64),
}

pub fn shape(o: &ObstacleDef) -> Option<(Shape, [f32; 3])> {
    let s = o.solid();
    let sh = match s.footprint {
        Footprint::Rect { .. } => Shape::Polygon(s.corners()?.map(|[x, y]| (x, y))),
        Footprint::Disc { radius } => Shape::Circle((s.center[0], s.center[1]), radius),
    };
    let colour = s.color;
    let ok = match &sh {
        Shape::Polygon(p) => p.iter().all(|q| q.0.is_finite() && q.1.is_finite()),
        Shape::Circle(c, r) => c.0.is_finite() && c.1.is_finite() && r.is_finite() && *r > 0.0,
    };
    ok.then_some((sh, colour))
}

pub fn shape_bounds(s: &Shape) -> Option<Bounds> {
    match s {
        Shape::Polygon(p) => Bounds::of(p.iter().copied()),
        Shape::Circle(c, r) => Some(Bounds {
            x0: c.0 - r,
            y0: c.1 - r,
            x1: c.0 + r,
            y1: c.1 + r,
        }),
    }
}

/// The world box the plot must show (see the module docs).
pub fn data_bounds(data: &PlotData) -> Bounds {
    let marks = data.state_changes.iter().map(|p| (p.0, p.1));
    let paths = Bounds::of(
        data.human
            .iter()
            .chain(data.robot)
            .chain(data.dummy_points)
            .copied()
            .chain(marks),
    );
    let obstacles = data
        .scene
        .obstacles
        .iter()
        .filter_map(|o| shape(o).and_then(|(s, _)| shape_bounds(&s)));
    match paths {
        Some(p) => {
            let (_, _, hx, hy) = p.centre_half();
            let reach = (hx.max(hy)).max(2.0);
            let near = Bounds {
                x0: p.x0 - reach,
                y0: p.y0 - reach,
                x1: p.x1 + reach,
                y1: p.y1 + reach,
            };
            obstacles
                .filter_map(|b| b.intersect(&near))
                .fold(p, |acc, b| Bounds::union(Some(acc), b))
        }
        None => match obstacles.fold(None, |acc, b| Some(Bounds::union(acc, b))) {
            Some(b) => b,
            None => {
                let [sx, sy] = data.scene.world.floor.size;
                let (hx, hy) = if sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0 {
                    (sx / 2.0, sy / 2.0)
                } else {
                    (1.0, 1.0)
                };
                Bounds {
                    x0: -hx,
                    y0: -hy,
                    x1: hx,
                    y1: hy,
                }
            }
        },
    }
}

/// A nice tick step, 1, 2 or 5 x 10^k, at least `v`.
pub fn nice_step(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * e)
        .find(|s| *s >= v * (1.0 - 1e-9))
        .unwrap_or(10.0 * e)
}

/// The 1, 2 or 5 x 10^k nearest to `v` on a log scale.
pub fn nearest_nice(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(v.log10().floor());
    let score = |c: f64| (c / v).ln().abs();
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * e)
        .fold(e, |best, c| if score(c) < score(best) { c } else { best })
}

/// A tick label: fixed point with as many decimals as the step needs; exponent form when huge.
pub fn tick_label(k: i64, step: f64) -> String {
    if k == 0 {
        return "0".into();
    }
    let v = k as f64 * step;
    if step >= 1e5 || v.abs() >= 1e6 {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10() - 1e-9).ceil().clamp(0.0, 6.0) as usize
    };
    format!("{v:.decimals$}")
}

/// Ticks (world value, label) within `lo..=hi` every `step`; none when absurd.
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<(f64, String)> {
    let (a, b) = ((lo / step).ceil(), (hi / step).floor());
    if !(a.is_finite() && b.is_finite()) || a.abs() > 1e15 || b.abs() > 1e15 || b - a > 200.0 {
        return Vec::new();
    }
    (a as i64..=b as i64)
        .map(|k| (k as f64 * step, tick_label(k, step)))
        .collect()
}

/// Where everything goes, px.
pub struct Layout {
    /// Text scale: each font pixel is s x s image pixels.
    pub s: u32,
    pub plot: Rect,
    pub legend: Rect,
    pub view: View,
    pub x_ticks: Vec<(f64, String)>,
    pub y_ticks: Vec<(f64, String)>,
    pub title_y: i64,
    /// Legend rows: sample and label.
    pub rows: Vec<(Sample, String)>,
}

/// What a legend row shows left of its label.
#[derive(Debug, Clone, Copy)]
pub enum Sample {
    Line(Rgb<u8>),
    Marker(Marker),
    Cross,
    State,
}

#[derive(Debug, Clone, Copy)]
pub enum Marker {
    Circle,
    Square,
}

impl Layout {
    pub fn new(data: &PlotData, width: u32, height: u32) -> Layout {
        let (w, h) = (i64::from(width), i64::from(height));
        let s = (f64::from(width.min(height)) / 300.0)
            .round()
            .clamp(1.0, 4.0) as u32;
        let si = i64::from(s);
        let (pad, lh, tick) = (6 * si, i64::from(GLYPH_H) * si, 3 * si + 1);
        let rows = legend_rows(data);
        let label_w = rows
            .iter()
            .map(|(_, l)| i64::from(font::text_width(l, s)))
            .max()
            .unwrap_or(0);
        let (legend_w, legend_h) = (
            pad + 14 * si + pad + label_w + pad,
            rows.len() as i64 * (lh + 3 * si) + 2 * pad - 3 * si,
        );
        let outside = w - legend_w - 2 * pad > w * 11 / 20;
        let top = pad + i64::from(GLYPH_H) * (si + 1) + pad;
        let bottom = tick + pad / 2 + lh + pad / 2 + lh + pad;
        let right = if outside { legend_w + 3 * pad } else { 2 * pad };
        let b = data_bounds(data);
        let (cx, cy, hx, hy) = b.centre_half();
        let grow = |hv: f64| (hv * 1.08 + 0.3).clamp(1.0, 1e300);
        let (hx, hy) = (grow(hx), grow(hy));
        // The y labels' width moves the plot, which may change the ticks: fit twice, first with
        // a guess of four characters, then with the labels the guess gave.
        let fit = |ylab_w: i64| {
            let left = pad + lh + pad + ylab_w + pad / 2 + tick;
            let plot = Rect::new(
                left,
                top,
                (w - left - right).max(1),
                (h - top - bottom).max(1),
            );
            let k = (plot.w() as f64 / (2.0 * hx)).min(plot.h() as f64 / (2.0 * hy));
            let view = View {
                cx,
                cy,
                k,
                pcx: (plot.x0 + plot.x1) as f64 / 2.0,
                pcy: (plot.y0 + plot.y1) as f64 / 2.0,
            };
            let (xr, yr) = (view.x_range(&plot), view.y_range(&plot));
            // About nine ticks along the longer side, at least 24 text pixels apart; then grow
            // the step until the x labels fit between ticks with room to spare.
            let spacing = (plot.w().max(plot.h()) as f64 / 9.0).max(24.0 * f64::from(s));
            let mut step = nearest_nice(spacing / k);
            let (mut x_ticks, mut y_ticks);
            loop {
                x_ticks = ticks(xr.0, xr.1, step);
                y_ticks = ticks(yr.0, yr.1, step);
                let widest = x_ticks
                    .iter()
                    .map(|t| font::text_width(&t.1, s))
                    .max()
                    .unwrap_or(0);
                if (f64::from(widest) + 2.0 * f64::from(ADVANCE * s)) <= step * k
                    || !step.is_finite()
                    || step > 1e306
                {
                    break;
                }
                step = nice_step(step * 1.5);
            }
            (plot, view, x_ticks, y_ticks)
        };
        let (_, _, _, guess) = fit(4 * i64::from(ADVANCE) * si);
        let ylab_w = guess
            .iter()
            .map(|t| i64::from(font::text_width(&t.1, s)))
            .max();
        let (plot, view, x_ticks, y_ticks) = fit(ylab_w.unwrap_or(0));
        let legend = if outside {
            Rect::new(plot.x1 + 2 * pad, plot.y0, legend_w, legend_h)
        } else {
            Rect::new(plot.x1 - legend_w - pad, plot.y0 + pad, legend_w, legend_h)
        };
        Layout {
            s,
            plot,
            legend,
            view,
            x_ticks,
            y_ticks,
            title_y: pad,
            rows,
        }
    }
}

pub fn legend_rows(data: &PlotData) -> Vec<(Sample, String)> {
    let mut rows = vec![
        (Sample::Line(PERSON_COLOUR), "person".to_string()),
        (Sample::Line(ROBOT_COLOUR), "robot".to_string()),
        (Sample::Marker(Marker::Circle), "start".to_string()),
        (Sample::Marker(Marker::Square), "end".to_string()),
        (Sample::Cross, "dummy point".to_string()),
    ];
    let mut names: Vec<String> = Vec::new();
    for known in ["Search", "Follow", "Avoid", "Reacquire"] {
        if data
            .state_changes
            .iter()
            .any(|p| p.2.eq_ignore_ascii_case(known))
        {
            names.push(known.to_string());
        }
    }
    for p in data.state_changes {
        if !names.iter().any(|n| n.eq_ignore_ascii_case(p.2)) {
            names.push(p.2.to_string());
        }
    }
    rows.extend(names.into_iter().map(|n| (Sample::State, n)));
    rows
}
