//! `followbot play` end to end under a virtual X server (Xvfb) on Mesa: a scripted session
//! (the person moves as scripted, the robot follows, the screenshot is a real frame, the
//! recording replays to the same trajectory), and a key sent to the real window from outside
//! with xdotool (the real input path). Needs `xvfb`, `xauth` and `xdotool` (`.ci/run`
//! installs them); without them these tests fail and say what is missing.
#![cfg(feature = "play")]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A virtual X server on a display of its own, stopped when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// Starts Xvfb and waits until it takes connections. Xvfb picks a free display itself and
    /// writes its number to the descriptor given by `-displayfd` (here its stdout) only once it
    /// is ready: its socket file appears earlier, while it is still setting up, and a client
    /// that connects then can be refused (it happened in CI on a loaded machine).
    fn start() -> Xvfb {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1600x900x24",
                "-nolisten",
                "tcp",
            ])
            .args(["-noreset"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!("cannot start Xvfb ({e}): apt-get install xvfb xauth xdotool")
            });
        let stdout = child.stdout.take().expect("Xvfb's stdout is piped");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let read = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(read.map(|_| line));
        });
        let line = match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(Ok(line)) => line,
            Ok(Err(e)) => panic!("reading Xvfb's display number: {e}"),
            Err(_) => panic!("Xvfb did not say it was ready in 60 s"),
        };
        let num: u32 = line
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("Xvfb exited or wrote no display number: {line:?}"));
        Xvfb {
            child,
            display: format!(":{num}"),
        }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM first, so that Xvfb removes its socket and lock file; SIGKILL leaves them.
        let _ = Command::new("kill")
            .arg(self.child.id().to_string())
            .status();
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(5) {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn followbot(display: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_followbot"));
    c.env("DISPLAY", display).env_remove("WAYLAND_DISPLAY");
    c
}

fn check(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}): {}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A small open floor: the robot at the origin facing +x, the person 1.6 m ahead.
const SCENE: &str = r#"(
    name: "play_test",
    sim: (dt: 0.016666667, duration: 10.0, seed: 3),
    world: (floor: (size: (16.0, 10.0), color: (0.6, 0.6, 0.6))),
    robot: (start: (x: -4.0, y: 0.0, yaw_deg: 0.0)),
    human: (start: (x: -2.4, y: 0.0, yaw_deg: 0.0)),
)"#;

/// `(t, robot x, robot y, person x, person y)` from a trajectory.csv.
fn trajectory(path: &Path) -> Vec<[f64; 5]> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            [f[0], f[1], f[2], f[7], f[8]]
        })
        .collect()
}

fn at(rows: &[[f64; 5]], t: f64) -> [f64; 5] {
    *rows
        .iter()
        .find(|r| r[0] >= t - 1e-6)
        .unwrap_or_else(|| panic!("no row at t = {t}"))
}

#[test]
fn scripted_session_moves_follows_shoots_and_replays() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    std::fs::write(d.join("scene.ron"), SCENE).expect("scene");
    // East (D) for 3 s at a walk, then stand.
    std::fs::write(
        d.join("inputs.ron"),
        r#"[(t: 0.5, keys: "D"), (t: 3.5, keys: "")]"#,
    )
    .expect("script");
    let t0 = Instant::now();
    let out = followbot(&x.display)
        .current_dir(d)
        .args([
            "play",
            "scene.ron",
            "--script",
            "inputs.ron",
            "--exit-after",
            "5",
            "--screenshot",
            "s.png",
            "--record",
            "r.ron",
            "--out",
            "live",
            "--camera",
            "top",
            "--speed",
            "8",
            "--size",
            "640x360",
        ])
        .output()
        .expect("run followbot play");
    check(&out, "play");
    eprintln!("play took {:.1} s", t0.elapsed().as_secs_f64());

    // The person moved as scripted: still before 0.5 s, 3 s east at 1.2 m/s, then still.
    let live = trajectory(&d.join("live/trajectory.csv"));
    let start = at(&live, 0.4);
    let walked = at(&live, 3.6);
    let end = *live.last().expect("rows");
    assert!(
        (start[3] + 2.4).abs() < 1e-6 && start[4].abs() < 1e-6,
        "{start:?}"
    );
    assert!(
        ((walked[3] - start[3]) - 3.6).abs() < 0.1,
        "walked {walked:?} from {start:?}"
    );
    assert!(walked[4].abs() < 1e-3 && (end[3] - walked[3]).abs() < 1e-6);
    assert!((end[0] - 5.0).abs() < 0.05, "ended at t = {}", end[0]);
    // The robot followed: it drove east after the person, and ends nearer than it would
    // standing still.
    assert!(end[1] - start[1] > 1.5, "robot from {start:?} to {end:?}");
    let gap = (end[3] - end[1]).hypot(end[4] - end[2]);
    assert!(gap < 2.5, "robot {gap:.2} m from the person at the end");

    // The screenshot is a real frame: the window's size, no colour over most of it (the
    // top view is floor, sky round it, the inset, the text), and the red of the shirt and
    // of the person's path.
    let img = image::open(d.join("s.png")).expect("screenshot").to_rgb8();
    assert_eq!(img.dimensions(), (640, 360));
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    let mut runs: Vec<usize> = colours
        .chunk_by(|a, b| a == b)
        .map(<[[u8; 3]]>::len)
        .collect();
    runs.sort_unstable();
    let most = runs.last().copied().unwrap_or(0) as f64 / colours.len() as f64;
    assert!(runs.len() >= 8, "only {} colours: blank?", runs.len());
    assert!(
        most < 0.8,
        "one colour covers {:.0}% of the frame",
        100.0 * most
    );
    let red = img
        .pixels()
        .filter(|p| p.0[0] > 150 && p.0[1] < 60 && p.0[2] < 60)
        .count();
    assert!(red > 30, "{red} red pixels: no person in the frame?");

    // The recording replays to the same trajectory, byte for byte.
    let out = followbot(&x.display)
        .current_dir(d)
        .args(["run", "r.ron", "--out", "replayed"])
        .output()
        .expect("run followbot run");
    check(&out, "run of the recording");
    let a = std::fs::read(d.join("live/trajectory.csv")).expect("live");
    let b = std::fs::read(d.join("replayed/trajectory.csv")).expect("replayed");
    assert!(a == b, "the replay's trajectory differs from the session's");
}

fn xdotool(display: &str, args: &[&str]) -> String {
    let run = || {
        Command::new("timeout")
            .arg("10")
            .arg("xdotool")
            .args(args)
            .env("DISPLAY", display)
            .output()
            .unwrap_or_else(|e| panic!("cannot run xdotool ({e}): apt-get install xdotool"))
    };
    // Xvfb::start waits until the server takes connections; should one still be refused
    // ("Can't open display") on a loaded machine, try again for a few seconds.
    let mut out = run();
    for _ in 0..10 {
        if out.status.success() || !String::from_utf8_lossy(&out.stderr).contains("open display") {
            break;
        }
        std::thread::sleep(Duration::from_millis(500));
        out = run();
    }
    check(&out, &format!("xdotool {args:?}"));
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn a_key_sent_to_the_window_drives_the_person() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    std::fs::write(d.join("scene.ron"), SCENE).expect("scene");
    let mut child = followbot(&x.display)
        .current_dir(d)
        .args([
            "play",
            "scene.ron",
            "--exit-after",
            "60",
            "--out",
            "live",
            "--camera",
            "top",
            "--size",
            "480x270",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start followbot play");
    let id = xdotool(
        &x.display,
        &["search", "--sync", "--name", "followbot play"],
    );
    let id = id.lines().next().unwrap_or_default().to_string();
    // No window manager: focus the window directly (windowactivate needs one).
    xdotool(&x.display, &["windowfocus", "--sync", &id]);
    std::thread::sleep(Duration::from_millis(500));
    // Hold D (east in the top view) for a second and a half, then Escape ends the session.
    xdotool(&x.display, &["keydown", "d"]);
    std::thread::sleep(Duration::from_millis(1500));
    xdotool(&x.display, &["keyup", "d"]);
    std::thread::sleep(Duration::from_millis(300));
    xdotool(&x.display, &["key", "Escape"]);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("play did not exit on Escape");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = child.wait_with_output().expect("output");
    assert!(
        status.success(),
        "play failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = trajectory(&d.join("live/trajectory.csv"));
    let (first, last) = (rows[0], *rows.last().expect("rows"));
    let moved = last[3] - first[3];
    // 1.5 s of wall clock at up to 1.2 m/s: at least a few decimetres east, not north.
    assert!(
        moved > 0.2 && moved < 2.5,
        "the person moved {moved:.2} m east"
    );
    assert!((last[4] - first[4]).abs() < 0.05, "{first:?} -> {last:?}");
}

#[test]
fn a_saved_scene_is_reloaded_and_a_broken_edit_is_kept_out() {
    let x = Xvfb::start();
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let scene = SCENE.replace(
        "    human:",
        "    obstacles: [Box(center: (2.0, 3.0), size: (0.6, 0.6, 1.0))],\n    human:",
    );
    std::fs::write(d.join("scene.ron"), &scene).expect("scene");
    let mut child = followbot(&x.display)
        .current_dir(d)
        .args([
            "play",
            "scene.ron",
            "--exit-after",
            "60",
            "--out",
            "live",
            "--camera",
            "top",
            "--size",
            "480x270",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start followbot play");
    let id = xdotool(
        &x.display,
        &["search", "--sync", "--name", "followbot play"],
    );
    let id = id.lines().next().unwrap_or_default().to_string();
    std::thread::sleep(Duration::from_millis(700));
    // A broken edit (a negative size): the window keeps playing the last good scene.
    std::fs::write(
        d.join("scene.ron"),
        scene.replace("(0.6, 0.6, 1.0)", "(0.6, -0.6, 1.0)"),
    )
    .expect("broken edit");
    std::thread::sleep(Duration::from_millis(1000));
    assert!(
        child.try_wait().expect("wait").is_none(),
        "play stopped on a broken edit"
    );
    // A good edit: the obstacle and the robot's start moved; the session restarts on it.
    let moved = scene
        .replace("center: (2.0, 3.0)", "center: (2.0, -3.0)")
        .replace(
            "(x: -4.0, y: 0.0, yaw_deg: 0.0)",
            "(x: -3.0, y: 1.0, yaw_deg: 0.0)",
        );
    std::fs::write(d.join("scene.ron"), moved).expect("good edit");
    std::thread::sleep(Duration::from_millis(1500));
    xdotool(&x.display, &["windowfocus", "--sync", &id]);
    xdotool(&x.display, &["key", "Escape"]);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("play did not exit on Escape");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = child.wait_with_output().expect("output");
    assert!(
        status.success(),
        "play failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The run folder is the restarted session's: it starts where the edit put the robot.
    let rows = trajectory(&d.join("live/trajectory.csv"));
    let first = rows[0];
    assert!(
        (first[1] + 3.0).abs() < 0.05 && (first[2] - 1.0).abs() < 0.05,
        "the session did not restart on the edited scene: {first:?}"
    );
}

#[test]
fn no_display_says_so_and_how_to_run_under_xvfb() {
    let out = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(["play", "--exit-after", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run followbot play");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no display") && err.contains("xvfb-run -a followbot play"),
        "{err}"
    );
}
