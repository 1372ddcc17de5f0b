//! Issue 14 (reliability), command-line side: exit codes, closed pipes, suite, bench and
//! Mesa's noise, on the release binary.

use std::path::Path;
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_followbot"))
}

fn code(cmd: &mut Command) -> (i32, String) {
    let out = cmd.output().expect("followbot runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn issue14_unreadable_scenes_exit_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let lp = dir.path().join("loop.ron");
    std::os::unix::fs::symlink(&lp, &lp).expect("symlink loop");
    let missing = dir.path().join("missing.ron");
    for (what, path) in [
        ("missing", missing.as_path()),
        ("folder", dir.path()),
        ("loop", lp.as_path()),
    ] {
        let out = dir.path().join("out");
        let (c, err) = code(
            bin()
                .arg("run")
                .arg(path)
                .arg("--out")
                .arg(&out)
                .arg("--quiet"),
        );
        assert_eq!(c, 2, "{what}: {err}");
        assert!(err.contains(&path.display().to_string()), "{what}: {err}");
        let (c, _) = code(bin().arg("validate").arg(path));
        assert_eq!(c, 2, "validate {what}");
    }
}

#[test]
fn issue14_duration_and_pose_are_validated() {
    let (c, err) = code(bin().args(["run", "--duration", "1e12", "--quiet", "--vision", "oracle"]));
    assert_eq!(c, 2, "{err}");
    assert!(
        err.contains("--duration") && err.contains("exceeds the limit"),
        "{err}"
    );
    let (c, err) = code(bin().args(["scan", "scenes/default.ron", "--pose", "1e300,0,0"]));
    assert_eq!(c, 2, "{err}");
    assert!(err.contains("pose.x must be within"), "{err}");
}

#[test]
fn issue14_a_closed_stdout_pipe_does_not_panic() {
    // Many scenes, so that the output outgrows any pipe buffer after the reader is gone.
    let mut cmd = bin();
    cmd.arg("validate");
    for _ in 0..5000 {
        cmd.arg("scenes/default.ron");
    }
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    drop(child.stdout.take()); // the reader goes away at once
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

fn scene_file(dir: &Path, file: &str, name: &str) {
    let text = format!(
        "(name: \"{name}\", sim: (duration: 1.0), human: (start: (x: 2.0, y: 0.0)), expect: (max_collisions: 0))"
    );
    std::fs::write(dir.join(file), text).expect("scene");
}

#[test]
fn issue14_suite_keeps_scenes_apart_and_writes_the_summary() {
    let dir = tempfile::tempdir().expect("tmp");
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).expect("scenes");
    scene_file(&scenes, "a.ron", "dup");
    scene_file(&scenes, "b.ron", "dup");
    scene_file(&scenes, "c.ron", "summary.json");
    std::fs::write(scenes.join("d.ron"), "(name: \"broken\"").expect("broken");
    let out = dir.path().join("out");
    let (c, err) = code(
        bin()
            .arg("suite")
            .arg(&scenes)
            .arg("--out")
            .arg(&out)
            .args(["--vision", "oracle", "-q"]),
    );
    assert_eq!(c, 1, "the broken scene fails the suite: {err}");
    for d in ["dup", "dup-2", "summary.json-2"] {
        assert!(out.join(d).join("metrics.json").is_file(), "{d} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("summary.json parses");
    let text = summary.to_string();
    assert!(text.contains("broken") || text.contains("d.ron"), "{text}");
    assert!(out.join("summary.md").is_file());
}

#[test]
fn issue14_render_prints_no_xdg_runtime_dir_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("f.png");
    let mut cmd = bin();
    cmd.args(["render", "scenes/default.ron", "--pose", "0,0,0", "--out"])
        .arg(&out)
        .env_remove("XDG_RUNTIME_DIR");
    let (c, err) = code(&mut cmd);
    assert_eq!(c, 0, "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    let (c, err) = code(
        bin()
            .args(["render", "scenes/default.ron", "--pose", "0,0,0", "--out"])
            .arg(&out)
            .env("WGPU_BACKEND", "nonsense"),
    );
    assert_eq!(c, 1, "{err}");
    assert!(
        err.contains("WGPU_BACKEND") && err.contains("vulkan") && !err.contains("install"),
        "{err}"
    );
}

#[test]
fn issue14_bench_ctrl_c_removes_its_temporary_folder() {
    let child = bin()
        .args([
            "bench",
            "--variant",
            "frames",
            "--duration",
            "60",
            "--backend",
            "gl",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let dir = std::env::temp_dir().join(format!("followbot-bench-{}", child.id()));
    let t0 = std::time::Instant::now();
    while !dir.join("frames").exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(dir.exists(), "the bench never made its folder");
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let out = child.wait_with_output().expect("wait");
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!dir.exists(), "{} left behind", dir.display());
}
