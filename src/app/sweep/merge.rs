//! `followbot sweep merge DIR`: every run of the plan in `DIR/sweep.json` into
//! `results.csv` (one row per run), `summary.csv` and `summary.md` (one row per combination
//! of parameters); `super::report` adds the plots ([`super::plots`]).
//!
//! A run is `ok` when its metrics.json is complete, `error` when it has a failed.json (or a
//! metrics.json with an error), `missing` otherwise (not run yet, or interrupted). A run
//! succeeds when its verdict is `pass` (the scene's `expect` section); for a scene without
//! one, when it had no collision. The success rate is over the `ok` runs, with the Wilson
//! score interval at 95 %; means and 95th percentiles (nearest rank: the ceil(0.95 n)-th
//! smallest) are over the `ok` runs where the metric is defined. Timings (wall time,
//! real-time factor, stage times) and the adapter are left out, so that the same runs give the
//! same bytes wherever they ran.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::{Plan, run};
use crate::error::{Error, Result};

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The main metrics of the summary: (column, the flattened metric).
pub const MAIN_METRICS: [(&str, &str); 5] = [
    ("collisions", "collisions.total"),
    ("min_clearance", "min_clearance"),
    ("mean_distance", "following.mean"),
    ("final_distance", "final_distance"),
    ("max_lost_s", "follower.max_lost_seconds"),
];

/// The Wilson score interval of `k` successes in `n` trials at normal quantile `z`:
/// `(low, high)`; `(0, 1)` for no trials.
pub fn wilson(k: u64, n: u64, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The mean of `v`, `None` when empty.
pub fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The nearest-rank 95th percentile: the ceil(0.95 n)-th smallest, `None` when empty.
pub fn p95(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = (0.95 * s.len() as f64).ceil() as usize;
    Some(s[rank.clamp(1, s.len()) - 1])
}

/// What became of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The run id.
    pub id: String,
    /// Each axis's value, in the plan's order.
    pub params: Vec<String>,
    /// The seed.
    pub seed: u64,
    /// `ok`, `error` or `missing`.
    pub status: &'static str,
    /// The run's success (see the module's documentation); `None` unless `ok`.
    pub success: Option<bool>,
    /// `pass`, `fail`, or empty.
    pub verdict: String,
    /// The failed criteria, `;`-separated.
    pub failed: String,
    /// The error of a failed run.
    pub error: String,
    /// The flattened metrics (timings left out).
    pub metrics: BTreeMap<String, Value>,
}

impl Row {
    /// A metric as a number, if the run has it.
    pub fn num(&self, key: &str) -> Option<f64> {
        self.metrics.get(key).and_then(Value::as_f64)
    }
}

/// Keys left out of results.csv: they differ between machines or runs of the same input
/// (timings, the adapter), or have columns of their own (seed, verdict, error).
const SKIPPED: [&str; 9] = [
    "seed",
    "interrupted",
    "scene",
    "wall_seconds",
    "real_time_factor",
    "stages",
    "adapter",
    "verdict",
    "error",
];

fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) => {
            for (k, v) in m {
                if prefix.is_empty() && SKIPPED.contains(&k.as_str()) {
                    continue;
                }
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        Value::Array(a) => {
            let parts: Vec<String> = a.iter().map(plain).collect();
            out.insert(prefix.to_string(), Value::String(parts.join(";")));
        }
        v => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

fn plain(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// The row of a run from its folder.
pub fn read_row(plan: &Plan, key: &super::RunKey, dir: &Path) -> Row {
    let mut row = Row {
        id: key.id.clone(),
        params: plan
            .params(&key.index)
            .iter()
            .map(|(_, v)| v.to_string())
            .collect(),
        seed: key.seed,
        status: "missing",
        success: None,
        verdict: String::new(),
        failed: String::new(),
        error: String::new(),
        metrics: BTreeMap::new(),
    };
    if let Some(m) = run::read_metrics(dir) {
        flatten("", &m, &mut row.metrics);
        let c = |k: &str| row.num(k).unwrap_or(0.0);
        let total = c("collisions.obstacles") + c("collisions.human") + c("collisions.bystanders");
        row.metrics
            .insert("collisions.total".into(), serde_json::json!(total as u64));
        row.status = "ok";
        match m.get("verdict").filter(|v| !v.is_null()) {
            Some(v) => {
                row.verdict = v.get("outcome").map(plain).unwrap_or_default();
                let failed: Vec<String> = v
                    .get("failed")
                    .and_then(Value::as_array)
                    .map(|a| {
                        a.iter()
                            .filter_map(|f| f.get("criterion").map(plain))
                            .collect()
                    })
                    .unwrap_or_default();
                row.failed = failed.join(";");
                row.success = Some(row.verdict == "pass");
            }
            None => row.success = Some(total == 0.0),
        }
        return row;
    }
    let error = std::fs::read(dir.join("failed.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .and_then(|v| v.get("error").map(plain))
        .or_else(|| {
            std::fs::read(dir.join("metrics.json"))
                .ok()
                .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
                .and_then(|v| v.get("error").filter(|e| !e.is_null()).map(plain))
        });
    if let Some(e) = error {
        row.status = "error";
        row.error = e;
    }
    row
}

/// Every run of the plan in `dir`, in the plan's order.
pub fn read_rows(dir: &Path) -> Result<(Plan, Vec<Row>)> {
    let path = dir.join("sweep.json");
    let bytes = std::fs::read(&path).map_err(|e| Error::io("reading", &path, e))?;
    let plan: Plan = serde_json::from_slice(&bytes).map_err(|e| Error::Parse {
        path: path.clone(),
        loc: crate::error::Location {
            line: e.line(),
            col: e.column(),
        },
        message: format!("not a sweep plan: {e}"),
    })?;
    let rows = plan
        .runs()
        .iter()
        .map(|k| read_row(&plan, k, &run::run_dir(dir, &k.id)))
        .collect();
    Ok((plan, rows))
}

/// A CSV field, quoted when it must be.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `results.csv`: a header, then one row per run.
pub fn results_csv(plan: &Plan, rows: &[Row]) -> String {
    let keys: BTreeSet<&str> = rows
        .iter()
        .flat_map(|r| r.metrics.keys().map(String::as_str))
        .collect();
    let mut head: Vec<String> = vec!["id".into()];
    head.extend(plan.axes.iter().map(|a| a.path.clone()));
    head.extend(["seed", "status", "success", "verdict", "failed", "error"].map(String::from));
    head.extend(keys.iter().map(|k| k.to_string()));
    let mut out = head
        .iter()
        .map(|h| csv_field(h))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for r in rows {
        let mut f: Vec<String> = vec![r.id.clone()];
        f.extend(r.params.iter().cloned());
        f.push(r.seed.to_string());
        f.push(r.status.into());
        f.push(r.success.map(|s| s.to_string()).unwrap_or_default());
        f.extend([r.verdict.clone(), r.failed.clone(), r.error.clone()]);
        f.extend(
            keys.iter()
                .map(|k| r.metrics.get(*k).map(plain).unwrap_or_default()),
        );
        out.push_str(&f.iter().map(|s| csv_field(s)).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    out
}

/// One combination of parameters (or, for plots, one value of one axis): its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The parameters that make the group.
    pub params: Vec<String>,
    /// Runs that finished.
    pub ok: u64,
    /// Runs that failed.
    pub errors: u64,
    /// Runs not (completely) run.
    pub missing: u64,
    /// Successes among the finished runs.
    pub successes: u64,
    /// Mean and p95 of each of [`MAIN_METRICS`], and of any extra metric asked for.
    pub stats: Vec<(String, Option<f64>, Option<f64>)>,
}

impl Group {
    /// Success rate over the finished runs (`None` without any).
    pub fn rate(&self) -> Option<f64> {
        (self.ok > 0).then(|| self.successes as f64 / self.ok as f64)
    }

    /// The 95 % Wilson interval of the success rate.
    pub fn interval(&self) -> (f64, f64) {
        wilson(self.successes, self.ok, Z95)
    }
}

/// The rows grouped by `key` (the group's parameters), in the order first seen, with the
/// statistics of `metrics` (flattened names).
pub fn group_by(rows: &[Row], key: impl Fn(&Row) -> Vec<String>, metrics: &[&str]) -> Vec<Group> {
    let mut order: Vec<Vec<String>> = Vec::new();
    let mut members: BTreeMap<Vec<String>, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        let k = key(r);
        if !members.contains_key(&k) {
            order.push(k.clone());
        }
        members.entry(k).or_default().push(r);
    }
    order
        .into_iter()
        .map(|k| {
            let rs = &members[&k];
            let ok: Vec<&&Row> = rs.iter().filter(|r| r.status == "ok").collect();
            let count = |s: &str| rs.iter().filter(|r| r.status == s).count() as u64;
            let stats = metrics
                .iter()
                .map(|m| {
                    let v: Vec<f64> = ok.iter().filter_map(|r| r.num(m)).collect();
                    (m.to_string(), mean(&v), p95(&v))
                })
                .collect();
            Group {
                params: k,
                ok: ok.len() as u64,
                errors: count("error"),
                missing: count("missing"),
                successes: ok.iter().filter(|r| r.success == Some(true)).count() as u64,
                stats,
            }
        })
        .collect()
}

fn fmt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.4}")).unwrap_or_default()
}

/// The per-combination groups of the summary.
pub fn summary_groups(rows: &[Row]) -> Vec<Group> {
    let metrics: Vec<&str> = MAIN_METRICS.iter().map(|(_, m)| *m).collect();
    group_by(rows, |r| r.params.clone(), &metrics)
}

fn summary_head(plan: &Plan) -> Vec<String> {
    let mut h: Vec<String> = plan.axes.iter().map(|a| a.path.clone()).collect();
    h.extend(
        [
            "runs",
            "errors",
            "missing",
            "successes",
            "success_rate",
            "wilson95_low",
            "wilson95_high",
        ]
        .map(String::from),
    );
    for (name, _) in MAIN_METRICS {
        h.push(format!("{name}_mean"));
        h.push(format!("{name}_p95"));
    }
    h
}

fn summary_cells(g: &Group) -> Vec<String> {
    let (lo, hi) = g.interval();
    let mut c = g.params.clone();
    c.extend([
        g.ok.to_string(),
        g.errors.to_string(),
        g.missing.to_string(),
        g.successes.to_string(),
        fmt(g.rate()),
        fmt((g.ok > 0).then_some(lo)),
        fmt((g.ok > 0).then_some(hi)),
    ]);
    for (_, m, p) in &g.stats {
        c.push(fmt(*m));
        c.push(fmt(*p));
    }
    c
}

/// `summary.csv`.
pub fn summary_csv(plan: &Plan, groups: &[Group]) -> String {
    let mut out = summary_head(plan).join(",");
    out.push('\n');
    for g in groups {
        let c: Vec<String> = summary_cells(g).iter().map(|s| csv_field(s)).collect();
        out.push_str(&c.join(","));
        out.push('\n');
    }
    out
}

/// `summary.md`: a title, what the columns mean, and the table.
pub fn summary_md(plan: &Plan, groups: &[Group]) -> String {
    let mut out = format!(
        "# Sweep {}\n\nBase scene `{}`, {} seeds, {} combinations. Success: the run's verdict is pass \
         (no collision for a scene without `expect`); rate over finished runs, 95 % Wilson \
         interval; mean and p95 (nearest rank) over finished runs.\n\n",
        plan.name,
        plan.scene,
        plan.seeds.len(),
        groups.len()
    );
    let head = summary_head(plan);
    out.push_str(&format!("| {} |\n", head.join(" | ")));
    let align: Vec<&str> = head
        .iter()
        .enumerate()
        .map(|(i, _)| if i < plan.axes.len() { "---" } else { "---:" })
        .collect();
    out.push_str(&format!("| {} |\n", align.join(" | ")));
    for g in groups {
        let c: Vec<String> = summary_cells(g)
            .iter()
            .map(|s| {
                if s.is_empty() {
                    "-".into()
                } else {
                    s.replace('|', "\\|")
                }
            })
            .collect();
        out.push_str(&format!("| {} |\n", c.join(" | ")));
    }
    out
}

/// Reads the sweep in `dir` and writes its tables (`results.csv`, `summary.csv`,
/// `summary.md`); returns the plan, the rows and the files written. `metric` (a flattened
/// metric name, e.g. `follower.max_lost_seconds`) must be a number of some finished run.
pub fn write_tables(dir: &Path, metric: &str) -> Result<(Plan, Vec<Row>, Vec<PathBuf>)> {
    let (plan, rows) = read_rows(dir)?;
    let ok: Vec<&Row> = rows.iter().filter(|r| r.status == "ok").collect();
    if !ok.is_empty() && !ok.iter().any(|r| r.num(metric).is_some()) {
        let numeric: BTreeSet<&str> = ok
            .iter()
            .flat_map(|r| {
                r.metrics
                    .iter()
                    .filter(|(_, v)| v.is_number())
                    .map(|(k, _)| k.as_str())
            })
            .collect();
        let names: Vec<&str> = numeric.into_iter().collect();
        return Err(Error::Arg {
            arg: "--metric",
            message: format!(
                "no finished run has a number `{metric}`; the numeric columns are {}",
                names.join(", ")
            ),
        });
    }
    let groups = summary_groups(&rows);
    let mut files = Vec::new();
    for (name, text) in [
        ("results.csv", results_csv(&plan, &rows)),
        ("summary.csv", summary_csv(&plan, &groups)),
        ("summary.md", summary_md(&plan, &groups)),
    ] {
        let p = dir.join(name);
        run::write_shared(&p, text.as_bytes())?;
        files.push(p);
    }
    Ok((plan, rows, files))
}

#[cfg(test)]
#[path = "merge_tests.rs"]
mod tests;
