//! The targets judged on a bench's runs, and the plain-text table of a report.

use std::fmt::Write as _;

use super::{BenchReport, Check, Figure, Variant, VariantReport, targets};

/// `f` of two variants' runs, taken within each round (runs next to each other, on the
/// machine as it was then), then the median over the rounds; `None` when no round ran both.
fn per_round(
    rounds: &[Vec<VariantReport>],
    a: Variant,
    b: Variant,
    f: &dyn Fn(&VariantReport, &VariantReport) -> Option<f64>,
) -> Option<f64> {
    let values = rounds
        .iter()
        .filter_map(|round| {
            let find = |v: Variant| round.iter().find(|r| r.variant == v);
            f(find(a)?, find(b)?)
        })
        .collect();
    median(values)
}

/// The ratio of `f` between variants `num` and `den`, per round, the median over the rounds.
fn ratio(
    rounds: &[Vec<VariantReport>],
    num: Variant,
    den: Variant,
    f: &dyn Fn(&VariantReport) -> Option<f64>,
) -> Option<f64> {
    per_round(rounds, num, den, &|n, d| Some(f(n)? / f(d)?))
}

/// The targets of issue 8 against the variants that ran.
pub fn judge(rounds: &[Vec<VariantReport>]) -> Vec<Check> {
    use targets::*;
    let rows = median_rows(rounds);
    let get = |v: Variant| rows.iter().find(|r| r.variant == v);
    let paired = |num: Variant, den: Variant, f: &dyn Fn(&VariantReport) -> Option<f64>| {
        ratio(rounds, num, den, f)
    };
    let mut checks = Vec::new();
    let mut at_least = |what: &str, value: f64, min: f64| {
        checks.push(Check {
            what: what.into(),
            value,
            target: format!(">= {min}"),
            pass: value >= min,
        });
    };
    if let Some(s) = get(Variant::Standard) {
        at_least(
            "real-time factor, standard",
            s.real_time_factor,
            RTF_STANDARD,
        );
    }
    if let Some(f) = get(Variant::Frames) {
        at_least(
            "real-time factor, PNG frames",
            f.real_time_factor,
            RTF_FRAMES,
        );
    }
    if let Some(o) = get(Variant::Oracle) {
        at_least("real-time factor, oracle", o.real_time_factor, RTF_ORACLE);
    }
    let mut at_most = |what: &str, value: f64, max: f64| {
        checks.push(Check {
            what: what.into(),
            value,
            target: format!("<= {max}"),
            pass: value <= max,
        });
    };
    let std = get(Variant::Standard);
    if let Some(m) = std.and_then(|s| s.peak_mb) {
        at_most("peak memory, standard, MB", m, PEAK_MB);
    }
    if let Some(r) = paired(Variant::Long, Variant::Standard, &|r| r.peak_mb) {
        at_most("peak memory, 10x duration / standard", r, LONG_MEMORY_RATIO);
    }
    if let Some(r) = paired(Variant::Obstacles2x, Variant::Standard, &|r| {
        Some(r.wall_seconds)
    }) {
        at_most("wall time, 2x obstacles / standard", r, OBSTACLES_RATIO);
    }
    if let Some(r) = paired(Variant::Mcap, Variant::Standard, &|r| Some(r.wall_seconds)) {
        at_most("wall time, MCAP recording / standard", r, MCAP_RATIO);
    }
    // Issue 16: people cost little more than one (the standard run has one person).
    if let Some(r) = paired(Variant::People50, Variant::Standard, &|r| {
        Some(r.wall_seconds)
    }) {
        at_most("wall time, 50 people / 1", r, PEOPLE_50_RATIO);
    }
    if let Some(r) = paired(Variant::People200, Variant::Standard, &|r| {
        Some(r.wall_seconds)
    }) {
        at_most("wall time, 200 people / 1", r, PEOPLE_200_RATIO);
    }
    // A frame's GPU work lands in `render` where the backend runs it at submit (GL on
    // llvmpipe) and in `readback` where it runs it asynchronously (Vulkan on lavapipe): the
    // target is judged on the two together; the render stage alone, and the whole camera
    // path with the detection, are shown beside it.
    let cam = |f: &dyn Fn(&VariantReport) -> Option<f64>| {
        paired(Variant::Camera640, Variant::Standard, f)
    };
    if let Some(r) = cam(&|r| Some(r.median_us("render")? + r.median_us("readback")?)) {
        at_most("render+readback median, 640x480 / 320x240", r, RENDER_RATIO);
    }
    if let Some(r) = cam(&|r| r.median_us("render")) {
        at_most("render median alone, 640x480 / 320x240", r, RENDER_RATIO);
    }
    if let Some(r) =
        cam(&|r| Some(r.median_us("render")? + r.median_us("readback")? + r.median_us("detect")?))
    {
        at_most("render+readback+detect, 640x480 / 320x240", r, RENDER_RATIO);
    }
    checks
}

/// What a crowd costs, reported beside the targets and not judged (issue 16): the wall-time
/// ratios of the crowds run with the oracle (the simulation's own share, nothing rendered),
/// and what one bystander adds to one physics step, camera on and off: the extra wall time
/// of the crowd's run over the one-person run of the same round, divided by the bystanders
/// and the run's physics steps; and the 200-person crowd as sparse as the 50-person one
/// (its ratio and its cost per bystander-step), which tells the crowd's size from its density;
/// and the floor under each judged crowd ratio: the oracle crowd's stepping-thread CPU over
/// the one-person camera run's wall time. The camera run of a crowd does all its oracle run
/// does on that one thread (and submits, reads back and detects besides), so where this floor
/// is near or over the target, no cheaper camera path can bring the judged ratio under it.
pub fn figures(rounds: &[Vec<VariantReport>]) -> Vec<Figure> {
    use Variant::{
        Oracle, People50, People50Oracle, People200, People200Oracle, People200Wide,
        People200WideOracle, Standard,
    };
    let mut out = Vec::new();
    let mut put = |what: String, value: Option<f64>, unit: &'static str| {
        if let Some(value) = value {
            out.push(Figure { what, value, unit });
        }
    };
    let wall = |r: &VariantReport| Some(r.wall_seconds);
    for (crowd, what) in [(People50Oracle, "50"), (People200Oracle, "200")] {
        let value = ratio(rounds, crowd, Oracle, &wall);
        put(format!("wall time, {what} people / 1, oracle"), value, "x");
    }
    for (crowd, what) in [(People50Oracle, "50"), (People200Oracle, "200")] {
        let floor =
            |c: &VariantReport, one: &VariantReport| Some(c.main_cpu_seconds? / one.wall_seconds);
        let value = per_round(rounds, crowd, Standard, &floor);
        put(
            format!("floor of {what} people / 1: oracle's main-thread CPU / 1's wall"),
            value,
            "x",
        );
    }
    let value = ratio(rounds, People200Wide, Standard, &wall);
    put(
        "wall time, 200 people at 50's density / 1".into(),
        value,
        "x",
    );
    for (crowd, one, what) in [
        (People50, Standard, "50 people, camera"),
        (People200, Standard, "200 people, camera"),
        (People50Oracle, Oracle, "50 people, oracle"),
        (People200Oracle, Oracle, "200 people, oracle"),
        (
            People200WideOracle,
            Oracle,
            "200 people at 50's density, oracle",
        ),
    ] {
        let per_step = |c: &VariantReport, o: &VariantReport| {
            per_bystander_step(crowd, c, c.wall_seconds - o.wall_seconds)
        };
        let value = per_round(rounds, crowd, one, &per_step);
        put(format!("wall per bystander-step, {what}"), value, "us");
    }
    // What the targets leave a bystander per step: the extra wall time they allow over the
    // one-person run, over the bystanders and the steps.
    for (crowd, max, what) in [
        (People50, targets::PEOPLE_50_RATIO, "50 people"),
        (People200, targets::PEOPLE_200_RATIO, "200 people"),
    ] {
        let budget = |c: &VariantReport, o: &VariantReport| {
            per_bystander_step(crowd, c, (max - 1.0) * o.wall_seconds)
        };
        let value = per_round(rounds, crowd, Standard, &budget);
        put(
            format!("target's budget per bystander-step, {what}"),
            value,
            "us",
        );
    }
    out
}

/// `seconds` of wall time spread over the bystanders of crowd variant `crowd` and the physics
/// steps of its run `run`, µs; `None` without bystanders or steps.
fn per_bystander_step(crowd: Variant, run: &VariantReport, seconds: f64) -> Option<f64> {
    let bystanders = crowd.people()?.saturating_sub(1) as f64;
    let steps = run.stages.iter().find(|s| s.stage == "physics")?.calls as f64;
    (steps > 0.0 && bystanders > 0.0).then(|| seconds / (bystanders * steps) * 1e6)
}

/// The median of `values` (the upper middle one of an even count), `None` when empty.
fn median(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied()
}

/// Each variant's run with the median wall time over the rounds, in the first round's order.
pub fn median_rows(rounds: &[Vec<VariantReport>]) -> Vec<VariantReport> {
    let Some(first) = rounds.first() else {
        return Vec::new();
    };
    first
        .iter()
        .filter_map(|r0| {
            let mut runs: Vec<&VariantReport> = rounds
                .iter()
                .filter_map(|round| round.iter().find(|r| r.variant == r0.variant))
                .collect();
            runs.sort_by(|a, b| a.wall_seconds.total_cmp(&b.wall_seconds));
            runs.get(runs.len() / 2).map(|r| (*r).clone())
        })
        .collect()
}

impl BenchReport {
    /// The report as a plain-text table: one row per variant, the stage medians, the targets.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "scene: {}", self.scene);
        let _ = writeln!(
            s,
            "machine: {} cores, {}; adapter: {}",
            self.machine.cores,
            self.machine.cpu.as_deref().unwrap_or("unknown CPU"),
            self.machine.adapter.as_deref().unwrap_or("none")
        );
        let _ = writeln!(
            s,
            "{} rounds of every variant; each row: the variant's run with the median wall time; \
             ratios between variants: the median of the rounds' ratios",
            self.repeat
        );
        let _ = writeln!(s);
        let stages = [
            "physics", "laser", "render", "readback", "detect", "control", "record",
        ];
        let _ = write!(
            s,
            "{:<22} {:>5} {:>7} {:>7} {:>7} {:>6} {:>6} {:>7} {:>8}",
            "variant", "obst", "camera", "sim s", "wall s", "cpu s", "main s", "RTF", "peak MB"
        );
        for st in stages {
            let _ = write!(s, " {:>9}", st);
        }
        let _ = writeln!(s);
        for r in &self.variants {
            let _ = write!(
                s,
                "{:<22} {:>5} {:>7} {:>7.1} {:>7.2} {:>6} {:>6} {:>7.1} {:>8}",
                r.variant.name(),
                r.obstacles,
                format!("{}x{}", r.camera[0], r.camera[1]),
                r.sim_seconds,
                r.wall_seconds,
                r.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
                r.main_cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
                r.real_time_factor,
                r.peak_mb.map_or("-".into(), |m| format!("{m:.1}"))
            );
            for st in stages {
                let m = r.median_us(st).map_or("-".into(), |m| format!("{m:.1}"));
                let _ = write!(s, " {:>9}", m);
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(
            s,
            "(cpu s: every thread's CPU; main s: the stepping thread's alone; stage columns: \
             median per call, µs)"
        );
        let _ = writeln!(s);
        // The labels' column: as wide as the longest label.
        let w = (self.checks.iter().map(|c| c.what.chars().count()))
            .chain(self.figures.iter().map(|f| f.what.chars().count()))
            .fold(48, usize::max);
        for c in &self.checks {
            let _ = writeln!(
                s,
                "{:<w$} {:>9.2}  target {:<7} {}",
                c.what,
                c.value,
                c.target,
                if c.pass { "pass" } else { "MISS" }
            );
        }
        if !self.figures.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "not judged (what a crowd costs; see README, Performance):"
            );
            for f in &self.figures {
                let _ = writeln!(s, "{:<w$} {:>9.2}  {}", f.what, f.value, f.unit);
            }
        }
        s
    }
}
