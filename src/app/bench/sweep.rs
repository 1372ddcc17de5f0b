//! `followbot bench --sweep`: the throughput of a sweep of the standard workload on `--jobs`
//! worker threads, in simulated seconds per wall second across the machine, against one run's
//! real-time factor (issue 18: at least 1.5x with two jobs on a 2-core machine).
//!
//! Each round runs the standard variant once (its real-time factor as `followbot bench`
//! reports it: stepping and close, set-up excluded), then a sweep of `2 * jobs` runs of the
//! same scene (seeds 0, 1, ...) through [`crate::app::sweep::run::run`] into a temporary folder,
//! timed whole: every run's set-up (GPU device, pipelines), stepping and files. The ratio is
//! taken within each round and its median over the rounds is judged, as the bench's other
//! ratios are.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::{STANDARD_SCENE, Variant, run_variant};
use crate::Result;
use crate::app::sweep::Sweep;
use crate::render::Backend;

/// The target: sweep throughput over one run's real-time factor, at least.
pub const THROUGHPUT_RATIO: f64 = 1.5;

/// One round's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepRound {
    /// One run's real-time factor.
    pub single_rtf: f64,
    /// Simulated seconds of the sweep's runs over its wall time.
    pub throughput: f64,
    /// Wall time of the sweep, s.
    pub wall_seconds: f64,
    /// `throughput / single_rtf`.
    pub ratio: f64,
    /// CPU seconds (the whole process: rasteriser threads too) per simulated second of the
    /// single run, and of the sweep: on a busy host, where wall figures follow the share of
    /// the cores the process gets, these say whether running side by side costs extra work.
    pub single_cpu_per_sim: f64,
    /// See `single_cpu_per_sim`.
    pub sweep_cpu_per_sim: f64,
}

/// The bench's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepBench {
    /// Worker threads.
    pub jobs: usize,
    /// Runs in each round's sweep.
    pub runs: usize,
    /// Every round.
    pub rounds: Vec<SweepRound>,
    /// Medians over the rounds: single RTF, throughput, ratio.
    pub median: SweepRound,
    /// Runs that failed (their time still counts in the wall time).
    pub failed: usize,
    /// The first failed run's error.
    pub first_failure: Option<String>,
    /// `median.ratio >= THROUGHPUT_RATIO` and no run failed.
    pub pass: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// Runs `rounds` rounds with `jobs` workers.
pub fn bench(jobs: usize, rounds: usize, backend: Backend) -> Result<SweepBench> {
    let tmp = std::env::temp_dir().join(format!("followbot-sweep-bench-{}", std::process::id()));
    let result = bench_in(&tmp, jobs.max(1), rounds.max(1), backend);
    // The runs' files are the bench's by-product; a failure to remove them is not the bench's.
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

fn bench_in(tmp: &Path, jobs: usize, rounds: usize, backend: Backend) -> Result<SweepBench> {
    crate::output::log::create_dir(tmp)?;
    let scene = tmp.join("bench_standard.ron");
    crate::output::write_atomic(&scene, STANDARD_SCENE.as_bytes())?;
    let runs = 2 * jobs;
    let file = tmp.join("sweep.ron");
    let text =
        format!("(name: \"bench_sweep\", scene: \"bench_standard.ron\", seeds: (0, {runs}))");
    crate::output::write_atomic(&file, text.as_bytes())?;
    let sweep = Sweep::load(&file)?;
    let stop = AtomicBool::new(false);
    let mut out = Vec::with_capacity(rounds);
    let (mut failed, mut first_failure) = (0, None);
    for round in 0..rounds {
        let single = run_variant(None, Variant::Standard, None, backend, &stop)?;
        let dir = tmp.join(format!("round{round}"));
        let r = sweep_command(&file, &dir, jobs, backend, &sweep)?;
        let (cpu, sim) = (r.cpu, r.sim);
        failed += r.failed;
        first_failure = first_failure.or(r.first_failure);
        out.push(SweepRound {
            single_rtf: single.real_time_factor,
            throughput: r.throughput,
            wall_seconds: r.wall_seconds,
            ratio: r.throughput / single.real_time_factor.max(f64::MIN_POSITIVE),
            single_cpu_per_sim: single.cpu_seconds.unwrap_or(0.0) / single.sim_seconds.max(1e-9),
            sweep_cpu_per_sim: cpu / sim.max(1e-9),
        });
    }
    let med = SweepRound {
        single_rtf: median(out.iter().map(|r| r.single_rtf).collect()),
        throughput: median(out.iter().map(|r| r.throughput).collect()),
        wall_seconds: median(out.iter().map(|r| r.wall_seconds).collect()),
        ratio: median(out.iter().map(|r| r.ratio).collect()),
        single_cpu_per_sim: median(out.iter().map(|r| r.single_cpu_per_sim).collect()),
        sweep_cpu_per_sim: median(out.iter().map(|r| r.sweep_cpu_per_sim).collect()),
    };
    Ok(SweepBench {
        jobs,
        runs,
        pass: med.ratio >= THROUGHPUT_RATIO && failed == 0,
        failed,
        first_failure,
        rounds: out,
        median: med,
    })
}

/// What one `followbot sweep` child did.
struct ChildSweep {
    throughput: f64,
    wall_seconds: f64,
    /// CPU seconds of the child, its threads and Mesa's included.
    cpu: f64,
    sim: f64,
    failed: usize,
    first_failure: Option<String>,
}

/// Runs `followbot sweep FILE -j JOBS --out DIR --quiet` as a child process, as a user runs
/// it (with its own choice of rasteriser threads), timed whole; every run's sim time counts
/// when its metrics.json is complete.
fn sweep_command(
    file: &Path,
    dir: &Path,
    jobs: usize,
    backend: Backend,
    sweep: &Sweep,
) -> Result<ChildSweep> {
    let exe = std::env::current_exe()
        .map_err(|e| crate::Error::io("finding the followbot executable", Path::new("."), e))?;
    let cpu0 = super::children_cpu_time();
    let started = std::time::Instant::now();
    let out = std::process::Command::new(&exe)
        .arg("sweep")
        .arg(file)
        .args([
            "--jobs",
            &jobs.to_string(),
            "--quiet",
            "--backend",
            backend.name(),
        ])
        .arg("--out")
        .arg(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| crate::Error::io("running", &exe, e))?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let cpu = cpu0
        .zip(super::children_cpu_time())
        .map_or(0.0, |(a, b)| b - a);
    let (mut sim, mut failed, mut first_failure) = (0.0, 0, None);
    for key in sweep.plan.runs() {
        match crate::app::sweep::run::read_metrics(&crate::app::sweep::run::run_dir(dir, &key.id)) {
            Some(m) => sim += m.get("sim_seconds").and_then(|v| v.as_f64()).unwrap_or(0.0),
            None => {
                failed += 1;
                first_failure.get_or_insert_with(|| {
                    format!(
                        "run {} did not complete (sweep exited with {}: {})",
                        key.id,
                        out.status,
                        String::from_utf8_lossy(&out.stderr).trim()
                    )
                });
            }
        }
    }
    Ok(ChildSweep {
        throughput: sim / wall_seconds.max(1e-9),
        wall_seconds,
        cpu,
        sim,
        failed,
        first_failure,
    })
}

impl SweepBench {
    /// A table for the terminal.
    pub fn table(&self) -> String {
        let mut s = format!(
            "sweep of {} standard-workload runs on {} jobs, {} rounds\n\
             | round | single-run RTF | sweep sim s / wall s | sweep wall s | ratio | single cpu s / sim s | sweep cpu s / sim s |\n\
             |---|---:|---:|---:|---:|---:|---:|\n",
            self.runs,
            self.jobs,
            self.rounds.len()
        );
        for (i, r) in self.rounds.iter().enumerate() {
            s.push_str(&format!(
                "| {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.4} | {:.4} |\n",
                i + 1,
                r.single_rtf,
                r.throughput,
                r.wall_seconds,
                r.ratio,
                r.single_cpu_per_sim,
                r.sweep_cpu_per_sim
            ));
        }
        let m = &self.median;
        s.push_str(&format!(
            "| median | {:.1} | {:.1} | {:.2} | {:.2} | {:.4} | {:.4} |\ntarget: ratio >= {THROUGHPUT_RATIO}: {}\n",
            m.single_rtf,
            m.throughput,
            m.wall_seconds,
            m.ratio,
            m.single_cpu_per_sim,
            m.sweep_cpu_per_sim,
            if self.pass { "pass" } else { "FAIL" }
        ));
        if let Some(e) = &self.first_failure {
            s.push_str(&format!("{} runs failed; the first: {e}\n", self.failed));
        }
        s
    }
}
