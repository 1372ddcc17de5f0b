//! `followbot compare`: every scene with every avoidance strategy (issue 17), one table, and
//! the trajectories of one scene side by side in one PNG.
//!
//! Each run is a normal run of the scene with `follower.avoidance` replaced, written to
//! `OUT/<scene>/<strategy>/`; the table reads the runs' metrics, the picture their
//! `trajectory.csv`. Rows are judged against the scene's own `expect` as `suite` judges them.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use image::RgbImage;
use serde_json::{Value, json};

use super::GpuCache;
use super::suite::{RowOutcome, SuiteRow, collisions_cell, text_table};
use crate::error::{Error, Result};
use crate::output::metrics::Metrics;
use crate::output::plot::{PlotData, plot_trajectory};
use crate::output::write_atomic;
use crate::scene::{AvoidanceDef, SceneDef, VisionSource};
use crate::sim::{RunOptions, Sim};

/// The strategies of a `--strategies` list such as `dummy,vfh,pf`, with their default
/// parameters, in the order given, each once.
pub fn parse_strategies(list: &str) -> Result<Vec<AvoidanceDef>> {
    let mut out: Vec<AvoidanceDef> = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let s = AvoidanceDef::from_short_name(name).ok_or_else(|| Error::Arg {
            arg: "--strategies",
            message: format!("unknown strategy {name:?}: expected dummy, vfh or pf"),
        })?;
        if !out.iter().any(|o| o.short_name() == s.short_name()) {
            out.push(s);
        }
    }
    if out.is_empty() {
        return Err(Error::Arg {
            arg: "--strategies",
            message: "no strategy given: expected a list such as dummy,vfh,pf".into(),
        });
    }
    Ok(out)
}

/// `scene` with its follower's avoidance replaced by `strategy`. A scene that already names
/// the same strategy keeps its own parameters for it.
pub fn with_strategy(scene: &SceneDef, strategy: &AvoidanceDef) -> SceneDef {
    let mut s = scene.clone();
    if s.follower.avoidance.short_name() != strategy.short_name() {
        s.follower.avoidance = strategy.clone();
    }
    s
}

/// One scene run with one strategy.
#[derive(Debug, Clone)]
pub struct CompareRow {
    /// `dummy`, `vfh` or `pf`.
    pub strategy: &'static str,
    /// The run, as `suite` keeps it.
    pub row: SuiteRow,
    /// The run's folder, if it wrote one.
    pub dir: Option<PathBuf>,
}

/// Runs `scene` (from `path`) with `strategy`, writing to `out/<scene>/<strategy>` when `out`
/// is given. A failed run is a row with its error.
pub fn run_one(
    path: &Path,
    scene: &SceneDef,
    strategy: &AvoidanceDef,
    vision: Option<VisionSource>,
    gpus: &mut GpuCache,
    out: Option<&Path>,
    stop: &AtomicBool,
) -> CompareRow {
    let started = std::time::Instant::now();
    let mut s = with_strategy(scene, strategy);
    if let Some(v) = vision {
        s.vision.source = v;
    }
    let dir = out.map(|o| o.join(&scene.name).join(strategy.short_name()));
    let opts = RunOptions {
        out: dir.clone(),
        ..RunOptions::default()
    };
    let result = gpus
        .for_run(&s, &opts)
        .and_then(|gpu| Sim::new(&s, gpu, &opts))
        .and_then(|sim| sim.run(stop, |_, _| {}));
    let row = match result {
        Ok(m) => SuiteRow::ran(path, m),
        Err(e) => SuiteRow::errored(path, &e, started.elapsed().as_secs_f64()),
    };
    CompareRow {
        strategy: strategy.short_name(),
        row,
        dir,
    }
}

/// Seconds lost: every closed loss and the one still open at the end.
pub fn lost_seconds(m: &Metrics) -> f64 {
    m.follower.reacquire_seconds.iter().sum::<f64>()
        + m.follower.unrecovered_loss_seconds.unwrap_or(0.0)
}

fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "-".into(),
    }
}

const HEADERS: [&str; 10] = [
    "scene",
    "strategy",
    "verdict",
    "collisions",
    "min clr m",
    "follow s",
    "mean d m",
    "lost s",
    "path m",
    "failed",
];

fn cells(r: &CompareRow) -> [String; 10] {
    let m = r.row.metrics.as_ref();
    let failed = match r.row.outcome() {
        RowOutcome::Error => r.row.error_message().unwrap_or("no metrics").to_string(),
        _ => r.row.failed_criteria().join(", "),
    };
    [
        r.row.scene.clone(),
        r.strategy.to_string(),
        r.row.outcome().name().to_string(),
        m.map_or("-".into(), collisions_cell),
        num(m.and_then(|m| m.min_clearance), 3),
        num(
            m.map(|m| m.state_seconds.get("Follow").copied().unwrap_or(0.0)),
            1,
        ),
        num(m.and_then(|m| m.following.map(|f| f.mean)), 3),
        num(m.map(lost_seconds), 2),
        num(m.map(|m| m.path_lengths.robot), 2),
        failed,
    ]
}

/// A fixed-width text table, one line per run: scene, strategy, verdict, collisions
/// (obstacles/person, then /bystanders when any), minimum clearance, time in `Follow`, mean following distance, time
/// lost, the robot's path length, the failed criteria (or the error); then a totals line.
pub fn table(rows: &[CompareRow]) -> String {
    let body: Vec<[String; 10]> = rows.iter().map(cells).collect();
    let mut out = text_table(&HEADERS, &body, 3);
    let pass = rows
        .iter()
        .filter(|r| r.row.outcome() == RowOutcome::Pass)
        .count();
    out.push_str(&format!("{} runs: {pass} pass\n", rows.len()));
    out
}

/// The same table in Markdown.
pub fn markdown(rows: &[CompareRow]) -> String {
    let mut out = format!("| {} |\n", HEADERS.join(" | "));
    out.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---|\n");
    for r in rows {
        let c = cells(r).map(|s| s.replace('|', "\\|").replace('\n', " "));
        out.push_str(&format!("| {} |\n", c.join(" | ")));
    }
    out
}

/// Every run's row and metrics as JSON.
pub fn summary_json(rows: &[CompareRow]) -> Value {
    let runs: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "scene": r.row.scene,
                "strategy": r.strategy,
                "outcome": r.row.outcome(),
                "failed": r.row.failed_criteria(),
                "error": r.row.error_message(),
                "lost_seconds": r.row.metrics.as_ref().map(lost_seconds),
                "metrics": r.row.metrics,
            })
        })
        .collect();
    json!({
        "runs": runs,
        "all_passed": rows.iter().all(|r| r.row.outcome() == RowOutcome::Pass),
    })
}

/// Writes `compare.json` and `compare.md` into `dir`.
pub fn write_summary(dir: &Path, rows: &[CompareRow]) -> Result<()> {
    let path = dir.join("compare.json");
    let json = serde_json::to_vec_pretty(&summary_json(rows))
        .map_err(|e| Error::io("writing", &path, e.into()))?;
    write_atomic(&path, &json)?;
    write_atomic(&dir.join("compare.md"), markdown(rows).as_bytes())
}

/// The robot's and the person's paths and the state changes from a run's `trajectory.csv`.
pub struct Track {
    /// Robot positions, world, m.
    pub robot: Vec<(f64, f64)>,
    /// Person positions, world, m.
    pub human: Vec<(f64, f64)>,
    /// Where the state changed and to what.
    pub changes: Vec<(f64, f64, String)>,
}

/// Reads `trajectory.csv` of a run folder (columns as `followbot run` writes them).
pub fn read_track(dir: &Path) -> Result<Track> {
    let path = dir.join("trajectory.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io("reading", &path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            let e = std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("no column {name:?}"),
            );
            Error::io("reading", &path, e)
        })
    };
    let (x, y, hx, hy, st) = (
        col("x")?,
        col("y")?,
        col("human_x")?,
        col("human_y")?,
        col("state")?,
    );
    let mut t = Track {
        robot: Vec::new(),
        human: Vec::new(),
        changes: Vec::new(),
    };
    let mut last_state = String::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let get = |i: usize| f.get(i).and_then(|s| s.parse::<f64>().ok());
        if let (Some(px), Some(py)) = (get(x), get(y)) {
            t.robot.push((px, py));
            let state = f.get(st).copied().unwrap_or_default();
            if state != last_state {
                t.changes.push((px, py, state.to_string()));
                last_state = state.to_string();
            }
        }
        if let (Some(px), Some(py)) = (get(hx), get(hy)) {
            t.human.push((px, py));
        }
    }
    Ok(t)
}

/// One plot per run of `scene`, side by side, each `w` x `h` px and titled with the
/// strategy's name.
pub fn side_by_side(scene: &SceneDef, runs: &[(&str, Track)], w: u32, h: u32) -> RgbImage {
    let mut img = RgbImage::new(w * runs.len().max(1) as u32, h);
    for (i, (name, t)) in runs.iter().enumerate() {
        let changes: Vec<(f64, f64, &str)> = t
            .changes
            .iter()
            .map(|(x, y, s)| (*x, *y, s.as_str()))
            .collect();
        let title = format!("{}: {name}", scene.name);
        let data = PlotData {
            scene,
            human: &t.human,
            robot: &t.robot,
            dummy_points: &[],
            state_changes: &changes,
            title: &title,
        };
        let one = plot_trajectory(&data, w, h);
        image::imageops::replace(&mut img, &one, i64::from(w) * i as i64, 0);
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strategies_parse_in_order_once_and_unknown_names_are_errors() {
        let s = parse_strategies("vfh, dummy,vfh,pf").expect("valid");
        let names: Vec<&str> = s.iter().map(AvoidanceDef::short_name).collect();
        assert_eq!(names, ["vfh", "dummy", "pf"]);
        let e = parse_strategies("dummy,dwa").expect_err("dwa is not built");
        assert!(e.to_string().contains("unknown strategy \"dwa\""), "{e}");
        assert!(parse_strategies(" , ").is_err());
    }

    #[test]
    fn a_scene_keeps_its_own_parameters_for_its_own_strategy() {
        let mut scene = crate::scene::load_str(
            "(name: \"s\", follower: (avoidance: Vfh(window: 3.0)))",
            Path::new("s.ron"),
        )
        .expect("valid scene");
        let vfh = AvoidanceDef::Vfh(Default::default());
        let kept = with_strategy(&scene, &vfh);
        assert_eq!(kept.follower.avoidance, scene.follower.avoidance);
        let pf = with_strategy(&scene, &AvoidanceDef::PotentialField(Default::default()));
        assert_eq!(pf.follower.avoidance.short_name(), "pf");
        scene.follower.avoidance = AvoidanceDef::DummyPoint;
        assert_eq!(with_strategy(&scene, &vfh).follower.avoidance, vfh);
    }
}
