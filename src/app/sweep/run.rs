//! Running a sweep's runs on local worker threads, resuming past complete ones.
//!
//! The output folder holds `sweep.json` (the [`Plan`]) and `runs/<id>/` per run: `run.json`
//! (its parameters and seed), then the run's own files (`metrics.json` last), or
//! `failed.json` when the run could not be built or ended in an error. Every file is written
//! under a temporary name and renamed into place, so shards that share the folder never see
//! each other's half-written files; each run has its own folder, and each shard its own runs.
//!
//! A run is complete when its `metrics.json` parses and says neither `interrupted` nor
//! `error`: such runs are skipped, so a sweep that was stopped (Ctrl-C, a killed job, a
//! preempted node) resumes where it was. Failed runs are run again.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use serde_json::json;

use super::shard::Shard;
use super::{Plan, RunKey, Sweep};
use crate::error::{Error, Result};
use crate::output::metrics::Metrics;
use crate::render::{Backend, Gpu};
use crate::scene::SceneDef;
use crate::sim::{RunOptions, Sim};

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The sweep's folder (`out/<name>` by default).
    pub out: PathBuf,
    /// Worker threads, at least 1.
    pub jobs: usize,
    /// This process's shard.
    pub shard: Shard,
    /// The wgpu backend of every run.
    pub backend: Backend,
}

/// Where the sweep stands, for a progress bar.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Progress {
    /// Runs of this shard.
    pub total: usize,
    /// Runs skipped because they were complete.
    pub skipped: usize,
    /// Runs that finished now.
    pub ran: usize,
    /// Runs that failed now.
    pub failed: usize,
    /// Simulated seconds of the runs finished now.
    pub sim_seconds: u64,
}

impl Progress {
    /// Runs done, skipped and failed included.
    pub fn done(&self) -> usize {
        self.skipped + self.ran + self.failed
    }
}

/// What a sweep did, for the summary line.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// The final counts.
    pub progress: Progress,
    /// Each failed run's id and error.
    pub failures: Vec<(String, String)>,
    /// Stopped by the stop flag before every run was done.
    pub interrupted: bool,
    /// Simulated seconds of the runs that ran, over the wall time of the sweep.
    pub throughput: f64,
    /// Wall time, s.
    pub wall_seconds: f64,
}

/// A run's folder.
pub fn run_dir(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(id)
}

/// Writes `bytes` to `path` through a temporary name unique to this process and thread, so
/// that shards writing the same file (sweep.json) never share a temporary file.
pub fn write_shared(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = path.with_file_name(format!(
        ".{name}.{}.{:?}.tmp",
        std::process::id(),
        std::thread::current().id()
    ));
    let write = || -> std::io::Result<()> {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io("writing", path, e)
    })
}

/// True when the run in `dir` finished: its metrics.json parses, with no error and not
/// interrupted.
pub fn is_complete(dir: &Path) -> bool {
    read_metrics(dir).is_some()
}

/// The metrics of a complete run in `dir`.
pub fn read_metrics(dir: &Path) -> Option<serde_json::Value> {
    let bytes = std::fs::read(dir.join("metrics.json")).ok()?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    let interrupted = v.get("interrupted").and_then(|b| b.as_bool()) != Some(false);
    let error = !v.get("error").is_none_or(|e| e.is_null());
    (!interrupted && !error).then_some(v)
}

/// Runs one scene into `dir`: the sweep's one call into the simulation. `gpu` is the
/// worker's own device, opened at its first run that renders and kept for the next ones
/// (opening one costs a run's set-up again; a device shared by all the workers queued their
/// frames on one queue and was slower on lavapipe, measured in issue 18). After a failed run
/// the device is dropped, so that a lost device is not lent again.
pub fn run_scene(
    scene: SceneDef,
    dir: &Path,
    backend: Backend,
    gpu: &mut Option<Gpu>,
    stop: &AtomicBool,
) -> Result<Metrics> {
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        ..RunOptions::default()
    };
    if gpu.is_none() && opts.needs_gpu(&scene) {
        *gpu = Some(Gpu::new(backend)?);
    }
    let lent = gpu.as_ref().filter(|_| opts.needs_gpu(&scene));
    let result = Sim::new(&scene, lent, &opts).and_then(|sim| sim.run(stop, |_, _| {}));
    if result.is_err() {
        *gpu = None;
    }
    result
}

/// `sweep.json` and the runs folder.
fn prepare(out: &Path, plan: &Plan) -> Result<()> {
    crate::output::log::create_dir(&out.join("runs"))?;
    let text = serde_json::to_string_pretty(plan)
        .map_err(|e| Error::io("encoding", out.join("sweep.json"), std::io::Error::other(e)))?;
    let path = out.join("sweep.json");
    if let Ok(old) = std::fs::read(&path)
        && let Ok(old) = serde_json::from_slice::<Plan>(&old)
        && old != *plan
    {
        return Err(Error::Arg {
            arg: "--out",
            message: format!(
                "{} holds another sweep's plan (name, axes or seeds differ): use a fresh folder",
                path.display()
            ),
        });
    }
    write_shared(&path, format!("{text}\n").as_bytes())
}

fn run_json(plan: &Plan, key: &RunKey) -> String {
    let params: serde_json::Map<String, serde_json::Value> = plan
        .params(&key.index)
        .into_iter()
        .map(|(p, v)| (p.to_string(), json!(v)))
        .collect();
    let v = json!({ "id": key.id, "params": params, "seed": key.seed });
    format!("{v:#}\n")
}

/// One run: its scene, its folder, run.json, the run, failed.json on failure.
fn one(
    sweep: &Sweep,
    key: &RunKey,
    opts: &SweepOptions,
    gpu: &mut Option<Gpu>,
    stop: &AtomicBool,
) -> std::result::Result<Metrics, String> {
    let dir = run_dir(&opts.out, &key.id);
    let mut attempt = || -> Result<Metrics> {
        crate::output::log::create_dir(&dir)?;
        let _ = std::fs::remove_file(dir.join("failed.json"));
        write_shared(&dir.join("run.json"), run_json(&sweep.plan, key).as_bytes())?;
        let scene = sweep.scene_for(&key.index, key.seed)?;
        run_scene(scene, &dir, opts.backend, gpu, stop)
    };
    attempt().map_err(|e| {
        let msg = e.to_string();
        let v = json!({ "id": key.id, "error": msg });
        // The run's own error is what matters; a failure to record it too is in the report.
        let _ = write_shared(&dir.join("failed.json"), format!("{v:#}\n").as_bytes());
        msg
    })
}

/// Runs this shard's runs that are not complete yet, on `opts.jobs` threads, calling
/// `progress` after each. Failed runs are recorded and the sweep goes on; `stop` ends it after
/// the runs in progress (which write their files as interrupted and are run again next time).
pub fn run(
    sweep: &Sweep,
    opts: &SweepOptions,
    stop: &AtomicBool,
    mut progress: impl FnMut(&Progress),
) -> Result<SweepReport> {
    let started = std::time::Instant::now();
    prepare(&opts.out, &sweep.plan)?;
    let mine: Vec<RunKey> = sweep
        .plan
        .runs()
        .into_iter()
        .filter(|k| opts.shard.owns(&k.id))
        .collect();
    let mut p = Progress {
        total: mine.len(),
        ..Progress::default()
    };
    let todo: Vec<&RunKey> = mine
        .iter()
        .filter(|k| !is_complete(&run_dir(&opts.out, &k.id)))
        .collect();
    p.skipped = mine.len() - todo.len();
    progress(&p);
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let mut sim_seconds = 0.0;
    let (tx, rx) = mpsc::channel::<std::result::Result<f64, ()>>();
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1).min(todo.len().max(1)) {
            let tx = tx.clone();
            let (todo, next, failures) = (&todo, &next, &failures);
            s.spawn(move || {
                // This worker's device, kept from run to run.
                let mut gpu = None;
                loop {
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(key) = todo.get(i) else { break };
                    let r = match one(sweep, key, opts, &mut gpu, stop) {
                        Ok(m) if m.interrupted => break,
                        Ok(m) => Ok(m.sim_seconds),
                        Err(e) => {
                            if let Ok(mut f) = failures.lock() {
                                f.push((key.id.clone(), e));
                            }
                            Err(())
                        }
                    };
                    if tx.send(r).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for r in rx {
            match r {
                Ok(secs) => {
                    p.ran += 1;
                    sim_seconds += secs;
                }
                Err(()) => p.failed += 1,
            }
            p.sim_seconds = sim_seconds as u64;
            progress(&p);
        }
    });
    let wall = started.elapsed().as_secs_f64();
    let mut failures = failures.into_inner().unwrap_or_default();
    failures.sort();
    Ok(SweepReport {
        progress: p,
        interrupted: p.done() < p.total,
        failures,
        throughput: if wall > 0.0 { sim_seconds / wall } else { 0.0 },
        wall_seconds: wall,
    })
}
