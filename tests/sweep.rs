//! `followbot sweep` end to end: a sweep killed in the middle resumes without rerunning its
//! complete runs, and the merged results equal those of one uninterrupted run with `-j 2` and
//! those of three shards run one after another into one folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use followbot::app::sweep::run::{is_complete, run_dir};
use followbot::app::sweep::{Plan, Sweep};

const EXE: &str = env!("CARGO_BIN_EXE_followbot");

/// The lost-corner scene, 30 s, and a sweep of 2 speeds x 6 seeds with the oracle.
fn setup(dir: &Path) -> PathBuf {
    let scene = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lost_corner.ron"),
    )
    .expect("scene");
    std::fs::write(dir.join("base.ron"), scene).expect("write scene");
    let sweep = dir.join("s.ron");
    std::fs::write(
        &sweep,
        r#"(
    name: "resume",
    scene: "base.ron",
    axes: {
        "human.speed": [1.2, 2.0],
        "vision.source": [Oracle],
        "laser.noise_std": [0.01],
        "sim.duration": [30.0],
    },
    seeds: (0, 6),
)"#,
    )
    .expect("write sweep");
    sweep
}

fn sweep(args: &[&str]) -> String {
    let out = Command::new(EXE)
        .arg("sweep")
        .args(args)
        .env("WGPU_BACKEND", "gl")
        .output()
        .expect("followbot runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{args:?}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

fn complete(out: &Path, plan: &Plan) -> Vec<String> {
    plan.runs()
        .into_iter()
        .filter(|k| is_complete(&run_dir(out, &k.id)))
        .map(|k| k.id)
        .collect()
}

#[test]
fn a_killed_sweep_resumes_and_shards_merge_to_the_same_results() {
    let tmp = tempfile::tempdir().expect("dir");
    let file = setup(tmp.path());
    let plan = Sweep::load(&file).expect("sweep").plan;
    assert_eq!(plan.len(), 12);
    let a = tmp.path().join("a");
    let a_s = a.to_str().expect("utf-8");

    // Kill the sweep (SIGKILL: no chance to tidy up) once a few runs are complete.
    let mut child = Command::new(EXE)
        .args([
            "sweep",
            file.to_str().expect("utf-8"),
            "--out",
            a_s,
            "-j",
            "1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    let t0 = Instant::now();
    while complete(&a, &plan).len() < 3 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("kill");
    child.wait().expect("wait");
    let before = complete(&a, &plan);
    assert!(
        before.len() >= 3 && before.len() < 12,
        "the kill should land mid-sweep: {} runs complete",
        before.len()
    );
    let kept: Vec<Vec<u8>> = before
        .iter()
        .map(|id| std::fs::read(run_dir(&a, id).join("metrics.json")).expect("metrics"))
        .collect();

    // Resume: the complete runs are skipped (their files untouched), the rest run.
    let line = sweep(&[file.to_str().expect("utf-8"), "--out", a_s, "-j", "2"]);
    assert!(
        line.contains(&format!("{} skipped", before.len())),
        "{line}"
    );
    assert_eq!(complete(&a, &plan).len(), 12);
    for (id, bytes) in before.iter().zip(&kept) {
        let now = std::fs::read(run_dir(&a, id).join("metrics.json")).expect("metrics");
        assert_eq!(&now, bytes, "run {id} was rerun");
    }
    let line = sweep(&[file.to_str().expect("utf-8"), "--out", a_s, "--quiet"]);
    assert!(line.is_empty(), "{line}");
    sweep(&["merge", a_s]);

    // The same sweep uninterrupted, and as three shards into one folder.
    let b = tmp.path().join("b");
    sweep(&[
        file.to_str().expect("utf-8"),
        "--out",
        b.to_str().expect("utf-8"),
        "-j",
        "2",
        "--merge",
    ]);
    let c = tmp.path().join("c");
    let c_s = c.to_str().expect("utf-8");
    let mut sizes = Vec::new();
    for i in 0..3 {
        let line = sweep(&[
            file.to_str().expect("utf-8"),
            "--out",
            c_s,
            "--shard",
            &format!("{i}/3"),
        ]);
        let runs: usize = line
            .split(": ")
            .nth(2)
            .and_then(|s| s.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no run count in {line}"));
        sizes.push(runs);
    }
    assert_eq!(sizes.iter().sum::<usize>(), 12, "{sizes:?}");
    sweep(&["merge", c_s]);
    for f in [
        "results.csv",
        "summary.csv",
        "summary.md",
        "plots/success_human.speed.png",
    ] {
        let x = std::fs::read(a.join(f)).expect(f);
        assert_eq!(
            x,
            std::fs::read(b.join(f)).expect(f),
            "{f}: resumed vs whole"
        );
        assert_eq!(
            x,
            std::fs::read(c.join(f)).expect(f),
            "{f}: shards vs whole"
        );
    }
    let results = std::fs::read_to_string(b.join("results.csv")).expect("csv");
    assert_eq!(results.lines().count(), 13);
    assert_eq!(results.lines().filter(|l| l.contains(",ok,")).count(), 12);
}

#[test]
fn a_bad_sweep_file_is_an_input_error_with_its_place() {
    let tmp = tempfile::tempdir().expect("dir");
    let file = setup(tmp.path());
    let text = std::fs::read_to_string(&file)
        .expect("read")
        .replace("[1.2, 2.0]", "[1.2, -2.0]");
    std::fs::write(&file, text).expect("write");
    let out = Command::new(EXE)
        .args(["sweep", file.to_str().expect("utf-8")])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("s.ron:5:30: axes[\"human.speed\"] = -2.0: human.speed must be >= 0"),
        "{err}"
    );
}

#[test]
fn a_failed_run_is_recorded_and_the_sweep_goes_on() {
    let tmp = tempfile::tempdir().expect("dir");
    let file = setup(tmp.path());
    let text = std::fs::read_to_string(&file)
        .expect("read")
        .replace("seeds: (0, 6)", "seeds: (0, 2)")
        .replace("[30.0]", "[3.0]");
    std::fs::write(&file, text).expect("write");
    let plan = Sweep::load(&file).expect("sweep").plan;
    let out = tmp.path().join("o");
    // One run cannot write its metrics.json: a folder stands in its place.
    let victim = plan.runs()[1].id.clone();
    std::fs::create_dir_all(run_dir(&out, &victim).join("metrics.json")).expect("dir");
    let o = Command::new(EXE)
        .args(["sweep", file.to_str().expect("utf-8"), "--out"])
        .arg(&out)
        .args(["-j", "2", "--merge"])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        stdout.contains("4 runs: 3 ran, 0 skipped (complete), 1 failed"),
        "{stdout}"
    );
    assert!(
        stderr.contains(&format!("run {victim} failed: ")),
        "{stderr}"
    );
    assert!(run_dir(&out, &victim).join("failed.json").is_file());
    // The merge went on without it: three rows ok, the failed one an error with its cause.
    let results = std::fs::read_to_string(out.join("results.csv")).expect("csv");
    assert_eq!(results.lines().filter(|l| l.contains(",ok,")).count(), 3);
    let row = results
        .lines()
        .find(|l| l.starts_with(&victim))
        .expect("the failed run's row");
    assert!(
        row.contains(",error,") && row.contains("metrics.json"),
        "{row}"
    );
}

/// Every sweep shipped in `sweeps/` loads, and every one of its runs makes a valid scene
/// carrying its seed (a renamed field or a scene edit that breaks a shipped sweep fails here,
/// not in a user's first minute with it).
#[test]
fn every_shipped_sweep_builds_all_its_scenes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("sweeps/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    for file in &files {
        let sweep = Sweep::load(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let runs = sweep.plan.runs();
        assert!(!runs.is_empty(), "{}: no runs", file.display());
        assert_eq!(runs.len(), sweep.plan.len(), "{}", file.display());
        let mut ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), runs.len(), "{}: run ids repeat", file.display());
        for run in &runs {
            let scene = sweep
                .scene_for(&run.index, run.seed)
                .unwrap_or_else(|e| panic!("{} run {}: {e}", file.display(), run.id));
            assert_eq!(scene.sim.seed, run.seed, "{}", file.display());
        }
    }
}
