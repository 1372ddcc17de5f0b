//! `followbot suite`: run many scenes, judge each against its `expect` section, and write a
//! summary (`summary.json`, `summary.md`) beside a text table for the terminal.
//!
//! The runs themselves are the caller's (`main.rs` drives [`crate::sim::Sim`]); this module
//! finds the scene files, holds one [`SuiteRow`] per scene, whether its run finished or failed,
//! and formats the results. A scene whose run failed is a row with the error, never a gap.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::{Value, json};

use std::sync::atomic::{AtomicBool, Ordering};

use super::GpuCache;
use crate::error::{Error, Result};
use crate::output::metrics::Metrics;
use crate::output::write_atomic;
use crate::render::Backend;
use crate::scene::{self, VisionSource};
use crate::sim::{RunOptions, Sim};

/// What became of one scene of a suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RowOutcome {
    /// The run finished and met every criterion.
    Pass,
    /// The run finished (or was interrupted) and failed a criterion.
    Fail,
    /// The scene could not be loaded, or its run ended in an error.
    Error,
    /// The run finished without error, but the scene has no `expect` section: not a test.
    Untested,
}

impl RowOutcome {
    /// `pass`, `fail`, `error` or `untested`.
    pub fn name(&self) -> &'static str {
        match self {
            RowOutcome::Pass => "pass",
            RowOutcome::Fail => "fail",
            RowOutcome::Error => "error",
            RowOutcome::Untested => "untested",
        }
    }
}

/// One scene of a suite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteRow {
    /// The scene's name (its file stem when the file could not be loaded).
    pub scene: String,
    /// The scene file.
    pub path: PathBuf,
    /// The run's metrics, when it got far enough to have any.
    pub metrics: Option<Metrics>,
    /// Why the scene could not be loaded or run, if it could not.
    pub error: Option<String>,
    /// Wall-clock time spent on the scene (load and run), s.
    pub wall_seconds: f64,
}

impl SuiteRow {
    /// A scene whose run returned metrics (possibly with `metrics.error` set).
    pub fn ran(path: &Path, metrics: Metrics) -> Self {
        Self {
            scene: metrics.scene.clone(),
            path: path.to_path_buf(),
            wall_seconds: metrics.wall_seconds,
            error: None,
            metrics: Some(metrics),
        }
    }

    /// A scene that failed to load or run: `error` is the message, `wall_seconds` the time
    /// spent before it failed. The row is named after the file stem.
    pub fn errored(path: &Path, error: impl std::fmt::Display, wall_seconds: f64) -> Self {
        let scene = path.file_stem().map_or_else(
            || path.display().to_string(),
            |s| s.to_string_lossy().into(),
        );
        Self {
            scene,
            path: path.to_path_buf(),
            metrics: None,
            error: Some(error.to_string()),
            wall_seconds,
        }
    }

    /// Pass, fail, error or untested. An error (a load failure, or `metrics.error`) wins over
    /// the verdict.
    pub fn outcome(&self) -> RowOutcome {
        match (&self.error, &self.metrics) {
            (Some(_), _) | (None, None) => RowOutcome::Error,
            (None, Some(m)) if m.error.is_some() => RowOutcome::Error,
            (None, Some(m)) => match &m.verdict {
                Some(v) if v.passed() => RowOutcome::Pass,
                Some(_) => RowOutcome::Fail,
                None if m.interrupted => RowOutcome::Fail,
                None => RowOutcome::Untested,
            },
        }
    }

    /// The error message: the row's own, or the run's.
    pub fn error_message(&self) -> Option<&str> {
        self.error
            .as_deref()
            .or_else(|| self.metrics.as_ref().and_then(|m| m.error.as_deref()))
    }

    /// Names of the failed criteria, in order, each once.
    pub fn failed_criteria(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        if let Some(v) = self.metrics.as_ref().and_then(|m| m.verdict.as_ref()) {
            for n in v.failed_names() {
                if !names.contains(&n) {
                    names.push(n);
                }
            }
        }
        names
    }
}

/// True when no row failed or errored (`untested` rows, scenes without `expect` that ran
/// cleanly, do not fail a suite). An empty suite passes.
pub fn all_passed(rows: &[SuiteRow]) -> bool {
    rows.iter()
        .all(|r| matches!(r.outcome(), RowOutcome::Pass | RowOutcome::Untested))
}

/// The scene files named by `args`: a file is taken as it is, a folder gives its `*.ron`
/// files sorted by name (not recursing); no arguments means the folder `scenes`. Fails, naming
/// the path, on a path that cannot be read or a folder without scene files.
pub fn scene_files(args: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let default = [PathBuf::from("scenes")];
    let args = if args.is_empty() { &default[..] } else { args };
    let mut out = Vec::new();
    for a in args {
        let meta = std::fs::metadata(a).map_err(|e| Error::io("reading", a, e))?;
        if !meta.is_dir() {
            out.push(a.clone());
            continue;
        }
        let mut found = Vec::new();
        for e in std::fs::read_dir(a).map_err(|e| Error::io("reading folder", a, e))? {
            let p = e.map_err(|e| Error::io("reading folder", a, e))?.path();
            if p.extension().is_some_and(|x| x == "ron") && p.is_file() {
                found.push(p);
            }
        }
        if found.is_empty() {
            let e = std::io::Error::new(std::io::ErrorKind::NotFound, "no *.ron scene files");
            return Err(Error::io("reading folder", a, e));
        }
        found.sort();
        out.extend(found);
    }
    Ok(out)
}

/// `1.234` for a value, `-` for none.
fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        Some(v) => v.to_string(),
        None => "-".into(),
    }
}

/// The longest reacquisition, and the unrecovered loss after it when one is open:
/// `1.50`, `1.50, open 3.20`, `-, open 3.20`.
fn reacquire_cell(m: Option<&Metrics>) -> String {
    let Some(f) = m.map(|m| &m.follower) else {
        return "-".into();
    };
    let max = num(f.max_reacquire_seconds, 2);
    match f.unrecovered_loss_seconds {
        Some(open) => format!("{max}, open {open:.2}"),
        None => max,
    }
}

const HEADERS: [&str; 12] = [
    "scene",
    "verdict",
    "collisions",
    "min clr m",
    "mean d m",
    "final d m",
    "avoids",
    "max reacq s",
    "sim s",
    "wall s",
    "rt factor",
    "failed",
];

/// The cells of one row, in the order of [`HEADERS`].
fn cells(r: &SuiteRow) -> [String; 12] {
    let m = r.metrics.as_ref();
    let failed = match r.outcome() {
        RowOutcome::Error => r.error_message().unwrap_or("no metrics").to_string(),
        _ => r.failed_criteria().join(", "),
    };
    [
        r.scene.clone(),
        r.outcome().name().to_string(),
        m.map_or("-".into(), collisions_cell),
        num(m.and_then(|m| m.min_clearance), 3),
        num(m.and_then(|m| m.following.map(|f| f.mean)), 3),
        num(m.and_then(|m| m.final_distance), 3),
        m.map_or("-".into(), |m| m.follower.avoid_count.to_string()),
        reacquire_cell(m),
        num(m.map(|m| m.sim_seconds), 1),
        num(Some(r.wall_seconds), 2),
        num(m.map(|m| m.real_time_factor), 2),
        failed,
    ]
}

/// A fixed-width text table, one line per scene and a totals line: scene, verdict, collisions
/// (obstacles/person, then /bystanders when any), minimum clearance, mean and final distance, avoidance manoeuvres, the
/// longest reacquisition (and an open loss), simulated and wall seconds, real-time factor, and the failed
/// criteria (or the error message).
pub fn table(rows: &[SuiteRow]) -> String {
    let body: Vec<[String; 12]> = rows.iter().map(cells).collect();
    let mut out = text_table(&HEADERS, &body, 2);
    out.push_str(&totals(rows));
    out.push('\n');
    out
}

/// A fixed-width text table: a header line, then one line per row; the first `left` columns
/// are left-aligned, the others right-aligned, the last one not padded. Shared by `suite` and
/// `compare`.
pub(crate) fn text_table<const N: usize>(
    headers: &[&str; N],
    body: &[[String; N]],
    left: usize,
) -> String {
    let mut width = headers.map(str::len);
    for c in body {
        for (w, s) in width.iter_mut().zip(c) {
            *w = (*w).max(s.chars().count());
        }
    }
    let line = |c: &[String]| {
        let mut s = String::new();
        for (i, (cell, w)) in c.iter().zip(width).enumerate() {
            if i + 1 == c.len() {
                s.push_str(cell); // the last column is not padded
            } else if i < left {
                s.push_str(&format!("{cell:<w$}  "));
            } else {
                s.push_str(&format!("{cell:>w$}  "));
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(&headers.map(String::from));
    for c in body {
        out.push_str(&line(c));
    }
    out
}

/// A run's contacts as a table cell: obstacles/person, and /bystanders when there were any.
pub(crate) fn collisions_cell(m: &Metrics) -> String {
    let c = &m.collisions;
    match c.bystanders {
        0 => format!("{}/{}", c.obstacles, c.human),
        b => format!("{}/{}/{b}", c.obstacles, c.human),
    }
}

/// `3 scenes: 2 pass, 1 fail, 0 error, 0 untested`.
fn totals(rows: &[SuiteRow]) -> String {
    let count = |o: RowOutcome| rows.iter().filter(|r| r.outcome() == o).count();
    format!(
        "{} scenes: {} pass, {} fail, {} error, {} untested",
        rows.len(),
        count(RowOutcome::Pass),
        count(RowOutcome::Fail),
        count(RowOutcome::Error),
        count(RowOutcome::Untested)
    )
}

/// The summary as JSON: counts, `all_passed`, and per scene its outcome, failed criteria,
/// error and full metrics.
pub fn summary_json(rows: &[SuiteRow]) -> Value {
    let count = |o: RowOutcome| rows.iter().filter(|r| r.outcome() == o).count();
    let scenes: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "scene": r.scene,
                "path": r.path.display().to_string(),
                "outcome": r.outcome(),
                "failed": r.failed_criteria(),
                "error": r.error_message(),
                "wall_seconds": r.wall_seconds,
                "metrics": r.metrics,
            })
        })
        .collect();
    json!({
        "scenes": rows.len(),
        "pass": count(RowOutcome::Pass),
        "fail": count(RowOutcome::Fail),
        "error": count(RowOutcome::Error),
        "untested": count(RowOutcome::Untested),
        "all_passed": all_passed(rows),
        "rows": scenes,
    })
}

/// Escapes a cell for a Markdown table.
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The summary as a Markdown table (for the README), with the totals below it.
pub fn summary_md(rows: &[SuiteRow]) -> String {
    let mut out = String::new();
    let head: Vec<String> = HEADERS.iter().map(|h| md_cell(h)).collect();
    out.push_str(&format!("| {} |\n", head.join(" | ")));
    let align: Vec<&str> = (0..HEADERS.len())
        .map(|i| {
            if i < 2 || i + 1 == HEADERS.len() {
                "---"
            } else {
                "---:"
            }
        })
        .collect();
    out.push_str(&format!("|{}|\n", align.join("|")));
    for r in rows {
        let c: Vec<String> = cells(r).iter().map(|c| md_cell(c)).collect();
        out.push_str(&format!("| {} |\n", c.join(" | ")));
    }
    out.push('\n');
    out.push_str(&totals(rows));
    out.push('\n');
    out
}

/// Writes `summary.json` and `summary.md` into `dir` (which must exist), each atomically.
pub fn write_summary(dir: &Path, rows: &[SuiteRow]) -> Result<()> {
    let path = dir.join("summary.json");
    let json = serde_json::to_vec_pretty(&summary_json(rows))
        .map_err(|e| Error::io("writing", &path, e.into()))?;
    write_atomic(&path, &json)?;
    write_atomic(&dir.join("summary.md"), summary_md(rows).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::verdict::judge;
    use crate::scene::ExpectDef;

    fn metrics(scene: &str, final_distance: f64, expect: Option<ExpectDef>) -> Metrics {
        let mut m = Metrics {
            scene: scene.into(),
            sim_seconds: 30.0,
            wall_seconds: 3.0,
            real_time_factor: 10.0,
            final_distance: Some(final_distance),
            min_clearance: Some(0.25),
            ..Metrics::default()
        };
        m.follower.avoid_count = 3;
        m.follower.max_reacquire_seconds = Some(1.5);
        if scene == "delta" {
            m.follower.unrecovered_loss_seconds = Some(3.2);
        }
        m.verdict = expect.map(|e| judge(&e, &m));
        m
    }

    fn rows() -> Vec<SuiteRow> {
        let e = ExpectDef {
            final_distance: Some([0.7, 1.3]),
            ..ExpectDef::default()
        };
        vec![
            SuiteRow::ran(
                Path::new("scenes/a.ron"),
                metrics("alpha", 1.0, Some(e.clone())),
            ),
            SuiteRow::ran(Path::new("scenes/b.ron"), metrics("bravo", 1.42, Some(e))),
            SuiteRow::errored(Path::new("scenes/c.ron"), "c.ron:3:1: expected ')'", 0.01),
            SuiteRow::ran(Path::new("scenes/d.ron"), metrics("delta", 2.0, None)),
        ]
    }

    #[test]
    fn outcomes_of_rows() {
        let r = rows();
        let o: Vec<RowOutcome> = r.iter().map(SuiteRow::outcome).collect();
        use RowOutcome::*;
        assert_eq!(o, [Pass, Fail, Error, Untested]);
        assert_eq!(r[1].failed_criteria(), ["final_distance"]);
        assert_eq!(r[2].scene, "c");
        assert_eq!(r[2].error_message(), Some("c.ron:3:1: expected ')'"));
        // a run that returned metrics with an error is an error row
        let mut m = metrics("echo", 1.0, None);
        m.error = Some("physics: NaN".into());
        assert_eq!(SuiteRow::ran(Path::new("e.ron"), m).outcome(), Error);
    }

    #[test]
    fn all_passed_needs_every_test_to_pass() {
        let r = rows();
        assert!(!all_passed(&r));
        assert!(all_passed(&[r[0].clone(), r[3].clone()]));
        assert!(!all_passed(&[r[0].clone(), r[2].clone()]));
        assert!(!all_passed(&r[1..2]));
        assert!(all_passed(&[]));
    }

    #[test]
    fn table_lists_every_scene_and_verdict() {
        let t = table(&rows());
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 1 + 4 + 1, "{t}");
        assert!(lines[0].starts_with("scene"));
        for (line, (scene, verdict)) in lines[1..].iter().zip([
            ("alpha", "pass"),
            ("bravo", "fail"),
            ("c", "error"),
            ("delta", "untested"),
        ]) {
            assert!(line.starts_with(scene), "{line}");
            assert!(line.contains(verdict), "{line}");
        }
        assert!(lines[2].contains("1.420") && lines[2].ends_with("final_distance"));
        assert!(lines[3].contains("expected ')'"));
        assert!(lines[4].contains("1.50, open 3.20"), "{}", lines[4]);
        assert!(lines[1].contains("0/0") && lines[1].contains("0.250"));
        // fixed width: the verdict column starts at the same place on every line
        let col = lines[0].find("verdict").unwrap();
        for l in &lines[1..5] {
            assert_ne!(&l[col..col + 1], " ", "{l}");
            assert_eq!(&l[col - 2..col], "  ", "{l}");
        }
        assert_eq!(lines[5], "4 scenes: 1 pass, 1 fail, 1 error, 1 untested");
    }

    #[test]
    fn markdown_lists_every_scene_and_escapes_pipes() {
        let mut r = rows();
        r.push(SuiteRow::errored(Path::new("x.ron"), "a | b", 0.0));
        let md = summary_md(&r);
        let lines: Vec<&str> = md.lines().collect();
        assert!(lines[0].starts_with("| scene | verdict |"));
        assert!(lines[1].starts_with("|---|---|---:|"));
        for (scene, verdict) in [("alpha", "pass"), ("bravo", "fail"), ("c", "error")] {
            assert!(
                lines
                    .iter()
                    .any(|l| l.starts_with(&format!("| {scene} | {verdict} |"))),
                "{md}"
            );
        }
        assert!(md.contains("a \\| b"));
        // every table line has the same number of unescaped separators
        let seps = |l: &str| l.replace("\\|", "").matches('|').count();
        assert!(
            lines[..7].iter().all(|l| seps(l) == HEADERS.len() + 1),
            "{md}"
        );
    }

    #[test]
    fn summary_json_counts_and_rows() {
        let j = summary_json(&rows());
        assert_eq!(j["scenes"], 4);
        assert_eq!(
            (&j["pass"], &j["fail"], &j["error"], &j["untested"]),
            (&json!(1), &json!(1), &json!(1), &json!(1))
        );
        assert_eq!(j["all_passed"], false);
        assert_eq!(j["rows"][1]["outcome"], "fail");
        assert_eq!(j["rows"][1]["failed"], json!(["final_distance"]));
        assert_eq!(
            j["rows"][1]["metrics"]["verdict"]["failed"][0]["value"],
            json!(1.42)
        );
        assert_eq!(j["rows"][2]["metrics"], Value::Null);
        assert_eq!(j["rows"][2]["error"], "c.ron:3:1: expected ')'");
    }

    #[test]
    fn write_summary_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        write_summary(dir.path(), &rows()).unwrap();
        let j: Value =
            serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(j["scenes"], 4);
        let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
        assert!(md.contains("| bravo | fail |"));
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // a missing folder is an error naming it
        let missing = dir.path().join("nope");
        let e = write_summary(&missing, &rows()).unwrap_err();
        assert!(e.to_string().contains("nope"), "{e}");
    }

    #[test]
    fn scene_files_expands_folders_sorted() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["b.ron", "a.ron", "notes.txt", "c.ron.bak"] {
            std::fs::write(dir.path().join(name), "()").unwrap();
        }
        std::fs::create_dir(dir.path().join("sub.ron")).unwrap();
        let single = dir.path().join("notes.txt");
        let files = scene_files(&[dir.path().to_path_buf(), single.clone()]).unwrap();
        assert_eq!(
            files,
            [dir.path().join("a.ron"), dir.path().join("b.ron"), single]
        );
    }

    #[test]
    fn scene_files_errors_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.ron");
        let e = scene_files(std::slice::from_ref(&missing)).unwrap_err();
        assert!(e.to_string().contains("missing.ron"), "{e}");
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        let e = scene_files(std::slice::from_ref(&empty)).unwrap_err();
        assert!(
            e.to_string().contains("empty") && e.to_string().contains("no *.ron"),
            "{e}"
        );
    }

    #[test]
    fn scene_files_defaults_to_the_shipped_scenes() {
        // cargo runs unit tests in the package root, where scenes/ is
        let files = scene_files(&[]).unwrap();
        assert!(
            files.contains(&PathBuf::from("scenes/default.ron")),
            "{files:?}"
        );
    }
}

/// How `followbot suite` runs its scenes.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    /// The folder each run's folder goes under (`<out>/<scene name>`).
    pub out: PathBuf,
    /// Replaces each scene's `vision.source`.
    pub vision: Option<VisionSource>,
    /// The wgpu backend of the one GPU the runs share.
    pub backend: Backend,
}

/// What the suite tells its caller as it goes.
#[derive(Debug, Clone, Copy)]
pub enum SuiteProgress<'p> {
    /// A scene file without an `expect` section, not run.
    Skipped(&'p Path),
    /// A scene about to run.
    Running(&'p Path, &'p str),
}

/// Runs every scene file in `files` that has an `expect` section, one row each, on one GPU
/// opened for all of them; a scene that fails to load or run is an error row and the others
/// still run. Stops between scenes when `stop` is set.
pub fn run_suite(
    files: &[PathBuf],
    opts: &SuiteOptions,
    stop: &AtomicBool,
    mut progress: impl FnMut(SuiteProgress),
) -> Vec<SuiteRow> {
    let mut gpus = GpuCache::new(opts.backend);
    let mut rows = Vec::new();
    let mut folders = super::suite_guard::FolderNames::default();
    for path in files {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let started = std::time::Instant::now();
        let mut scene = match scene::load_file(path) {
            Ok(s) if s.expect.is_none() => {
                progress(SuiteProgress::Skipped(path));
                continue;
            }
            Ok(s) => s,
            Err(e) => {
                rows.push(SuiteRow::errored(path, &e, 0.0));
                continue;
            }
        };
        if let Some(v) = opts.vision {
            scene.vision.source = v;
        }
        progress(SuiteProgress::Running(path, &scene.name));
        let run = RunOptions {
            out: Some(opts.out.join(folders.next(&scene.name))),
            ..RunOptions::default()
        };
        // A run that panics is that scene's error row; the suite goes on (issue 14).
        let result = super::suite_guard::catch("the run", || {
            gpus.for_run(&scene, &run)
                .and_then(|gpu| Sim::new(&scene, gpu, &run))
                .and_then(|sim| sim.run(stop, |_, _| {}))
        });
        rows.push(match result {
            Ok(m) => SuiteRow::ran(path, m),
            Err(e) => SuiteRow::errored(path, &e, started.elapsed().as_secs_f64()),
        });
    }
    rows
}
