//! `followbot run --mcap` (issue 19): the recording read back with the `mcap` crate against
//! the run's own files, through the binary as a user calls it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use followbot::geom::Pose2;
use foxglove::Decode;
use foxglove::messages::{CompressedImage, FrameTransforms, LaserScan, RawImage};
use glam::{DQuat, DVec3};

fn followbot(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_followbot"))
        .args(args)
        .output()
        .expect("run followbot");
    assert!(
        out.status.success(),
        "followbot {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn default_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.ron")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A 2-s run of the default scene into `out`, with camera frames and scans logged, and
/// `extra` arguments.
fn run(out: &Path, extra: &[&str]) {
    let scene = default_scene();
    let mut args = vec![
        "run",
        s(&scene),
        "--out",
        s(out),
        "--duration",
        "2",
        "--frames",
        "camera",
        "--log",
        "scans",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    followbot(&args);
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .map(str::to_string)
        .collect()
}

/// One message as read back.
struct Msg {
    topic: String,
    log_time: u64,
    publish_time: u64,
    data: Vec<u8>,
}

/// Each channel's topic with its schema's name and encoding and its message encoding.
type Channels = BTreeMap<String, (String, String, String)>;

fn read(path: &Path) -> (Vec<Msg>, Channels) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes)
        .expect("a readable summary")
        .expect("a summary section");
    let channels = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().expect("every channel has a schema");
            (
                c.topic.clone(),
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    c.message_encoding.clone(),
                ),
            )
        })
        .collect();
    let msgs = mcap::MessageStream::new(&bytes)
        .expect("a message stream")
        .map(|m| {
            let m = m.expect("a whole message");
            Msg {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                publish_time: m.publish_time,
                data: m.data.into_owned(),
            }
        })
        .collect();
    (msgs, channels)
}

fn on<'a>(msgs: &'a [Msg], topic: &str) -> Vec<&'a Msg> {
    msgs.iter().filter(|m| m.topic == topic).collect()
}

fn metrics_without_timings(p: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p).expect("metrics.json")).expect("JSON");
    let map = v.as_object_mut().expect("an object");
    for k in ["wall_seconds", "real_time_factor", "stages", "adapter"] {
        map.remove(k);
    }
    v
}

#[test]
fn issue_19_the_recording_matches_the_run_and_changes_nothing_else() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let plain = tmp.path().join("plain");
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    run(&plain, &[]);
    run(&a, &["--mcap"]);
    run(&b, &["--mcap"]);

    // The other outputs are the same with and without the recording.
    for f in [
        "trajectory.csv",
        "vision.csv",
        "events.jsonl",
        "scans.jsonl",
    ] {
        assert_eq!(
            std::fs::read(plain.join(f)).expect("plain"),
            std::fs::read(a.join(f)).expect("with mcap"),
            "{f} differs with --mcap"
        );
    }
    assert_eq!(
        metrics_without_timings(&plain.join("metrics.json")),
        metrics_without_timings(&a.join("metrics.json"))
    );
    assert!(!plain.join("run.mcap").exists());
    // Same scene and seed, same MCAP bytes.
    let bytes_a = std::fs::read(a.join("run.mcap")).expect("run.mcap");
    assert_eq!(
        bytes_a,
        std::fs::read(b.join("run.mcap")).expect("run.mcap"),
        "two runs gave different MCAP bytes"
    );

    let (msgs, channels) = read(&a.join("run.mcap"));
    // Channels and schemas.
    let want = [
        ("/scan", "foxglove.LaserScan", "protobuf"),
        ("/camera/image", "foxglove.CompressedImage", "protobuf"),
        ("/camera/depth", "foxglove.RawImage", "protobuf"),
        (
            "/camera/calibration",
            "foxglove.CameraCalibration",
            "protobuf",
        ),
        ("/tf", "foxglove.FrameTransforms", "protobuf"),
        ("/odom", "foxglove.PoseInFrame", "protobuf"),
        ("/robot/pose", "foxglove.PoseInFrame", "protobuf"),
        ("/people", "foxglove.SceneUpdate", "protobuf"),
        ("/obstacles", "foxglove.SceneUpdate", "protobuf"),
        ("/paths", "foxglove.SceneUpdate", "protobuf"),
        ("/detections", "foxglove.ImageAnnotations", "protobuf"),
        ("/follower", "followbot.Follower", "json"),
        ("/truth", "followbot.Truth", "json"),
        ("/sonar", "foxglove.SceneUpdate", "protobuf"),
    ];
    for (topic, schema, enc) in want {
        let (name, schema_enc, msg_enc) = channels
            .get(topic)
            .unwrap_or_else(|| panic!("no channel {topic}"));
        assert_eq!(name, schema, "{topic}");
        assert_eq!(msg_enc, enc, "{topic}");
        assert_eq!(
            schema_enc,
            if enc == "json" {
                "jsonschema"
            } else {
                "protobuf"
            },
            "{topic}"
        );
    }
    assert_eq!(channels.len(), want.len());

    // Counts: the run's scans, camera frames and control ticks.
    let scans = lines(&a.join("scans.jsonl"));
    let frames = lines(&a.join("vision.csv")).len() - 1;
    let ticks = lines(&a.join("trajectory.csv")).len() - 1;
    assert_eq!((scans.len(), frames, ticks), (20, 30, 60));
    for (topic, n) in [
        ("/scan", scans.len()),
        ("/camera/image", frames),
        ("/camera/depth", frames),
        ("/camera/calibration", frames),
        ("/detections", frames),
        ("/truth", frames),
        ("/tf", ticks),
        ("/odom", ticks),
        ("/robot/pose", ticks),
        ("/people", ticks),
        ("/follower", ticks),
        ("/obstacles", 1),
        ("/paths", ticks.div_ceil(30)),
        // the default robot has no rear sonar ring
        ("/sonar", 0),
    ] {
        assert_eq!(on(&msgs, topic).len(), n, "{topic}");
    }
    // Time is simulated time: never back within a channel, log = publish time, within the run.
    for topic in channels.keys() {
        let ts: Vec<u64> = on(&msgs, topic).iter().map(|m| m.log_time).collect();
        assert!(ts.windows(2).all(|w| w[0] <= w[1]), "{topic} goes back");
        // The scene's dt is 0.016666667 s: 120 steps end a little past 2 s.
        assert!(
            ts.iter().all(|&t| t <= 2_000_001_000),
            "{topic} past the run"
        );
    }
    assert!(msgs.iter().all(|m| m.log_time == m.publish_time));

    // A LaserScan's ranges are the same scan's in scans.jsonl (null: no return).
    for (i, m) in on(&msgs, "/scan").iter().enumerate().step_by(7) {
        let scan = LaserScan::decode(&m.data[..]).expect("a LaserScan");
        assert_eq!(scan.frame_id, "laser");
        let line: serde_json::Value = serde_json::from_str(&scans[i]).expect("JSON");
        let want = line["ranges"].as_array().expect("ranges");
        assert_eq!(scan.ranges.len(), want.len());
        for (got, w) in scan.ranges.iter().zip(want) {
            match w.as_f64() {
                // JSON holds the f32's shortest form: compare as f32.
                Some(w) => assert_eq!(*got as f32, w as f32, "scan {i}"),
                None => assert!(!got.is_finite(), "scan {i}: {got} should be no return"),
            }
        }
        let stamp = line["stamp"].as_f64().expect("stamp");
        assert_eq!(m.log_time, (stamp * 1e9).round() as u64);
    }

    // The image decodes to the PNG frame of that instant; depth comes with it.
    for i in [0usize, 17] {
        let img = CompressedImage::decode(&on(&msgs, "/camera/image")[i].data[..]).expect("image");
        assert_eq!(img.format, "png");
        let got = image::load_from_memory(&img.data).expect("a PNG").to_rgb8();
        let want = image::open(a.join(format!("frames/camera_{i:06}.png")))
            .expect("frame PNG")
            .to_rgb8();
        assert_eq!(got.dimensions(), want.dimensions());
        assert!(got.as_raw() == want.as_raw(), "frame {i}'s pixels differ");
        let depth = RawImage::decode(&on(&msgs, "/camera/depth")[i].data[..]).expect("depth");
        assert_eq!((depth.width, depth.height, depth.step), (320, 240, 640));
        assert_eq!(depth.encoding, "16UC1");
        assert!(
            depth.data.chunks(2).any(|c| c != [0, 0]),
            "some depth is seen"
        );
    }

    // The transform chain puts the laser where `scan --pose` puts it for the same robot pose.
    let scene = followbot::scene::load_file(&default_scene()).expect("scene");
    let rows = lines(&a.join("trajectory.csv"));
    let tfs = on(&msgs, "/tf");
    for k in [0usize, 30, 59] {
        let cols: Vec<f64> = rows[1 + k]
            .split(',')
            .take(4)
            .map(|c| c.parse().expect("a number"))
            .collect();
        let tf = FrameTransforms::decode(&tfs[k].data[..]).expect("FrameTransforms");
        let mut pose: BTreeMap<String, (String, DVec3, DQuat)> = BTreeMap::new();
        for t in &tf.transforms {
            let p = t.translation.as_ref().expect("translation");
            let q = t.rotation.as_ref().expect("rotation");
            pose.insert(
                t.child_frame_id.clone(),
                (
                    t.parent_frame_id.clone(),
                    DVec3::new(p.x, p.y, p.z),
                    DQuat::from_xyzw(q.x, q.y, q.z, q.w),
                ),
            );
        }
        // Compose laser -> base_link -> odom -> world.
        let (mut at, mut rot, mut frame) = (DVec3::ZERO, DQuat::IDENTITY, "laser".to_string());
        let mut chain = vec![frame.clone()];
        while let Some((parent, p, q)) = pose.get(&frame) {
            at = *p + *q * at;
            rot = *q * rot;
            frame = parent.clone();
            chain.push(frame.clone());
        }
        assert_eq!(chain, ["laser", "base_link", "odom", "world"]);
        let robot = Pose2::new(cols[1], cols[2], cols[3]);
        let (_, laser) = followbot::app::at_pose::scan_at_pose(&scene, robot).expect("scan");
        let want = DVec3::new(
            laser.translation.x as f64,
            laser.translation.y as f64,
            laser.translation.z as f64,
        );
        // trajectory.csv holds 6 decimals; the world's poses are f32.
        assert!(
            (at - want).length() < 1e-4,
            "tick {k}: tf {at} vs scan --pose {want}"
        );
        let fwd = rot * DVec3::X;
        let r = laser.rotation;
        let want_fwd = DQuat::from_xyzw(r.x as f64, r.y as f64, r.z as f64, r.w as f64) * DVec3::X;
        assert!((fwd - want_fwd).length() < 1e-4, "tick {k}: laser heading");
    }

    // /follower carries the state of each tick and, after a state change, its reason.
    let follower: Vec<serde_json::Value> = on(&msgs, "/follower")
        .iter()
        .map(|m| serde_json::from_slice(&m.data).expect("JSON"))
        .collect();
    for (k, f) in follower.iter().enumerate() {
        let state = rows[1 + k].rsplit(',').next().expect("state");
        assert_eq!(f["state"], state, "tick {k}");
    }
    let events = lines(&a.join("events.jsonl"));
    if let Some(e) = events.iter().find(|l| l.contains("\"event\":\"state\"")) {
        let e: serde_json::Value = serde_json::from_str(e).expect("JSON");
        assert!(
            follower.iter().any(|f| f["reason"] == e["reason"]),
            "the reason {} is recorded",
            e["reason"]
        );
    }
    // Nothing temporary is left behind.
    assert!(!a.join(".run.mcap.tmp").exists());
}

#[test]
fn issue_19_oracle_runs_record_every_nth_image_without_depth() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("oracle");
    let file = tmp.path().join("elsewhere/rec.mcap");
    let arg = format!("--mcap={}", s(&file));
    let scene = default_scene();
    followbot(&[
        "run",
        s(&scene),
        "--out",
        s(&out),
        "--duration",
        "1",
        "--vision",
        "oracle",
        &arg,
        "--mcap-every",
        "4",
        "--quiet",
    ]);
    assert!(!out.join("run.mcap").exists());
    let (msgs, _) = read(&file);
    // 1 s: 15 camera frames, every 4th an image; the oracle reads no depth.
    assert_eq!(on(&msgs, "/camera/image").len(), 4);
    assert_eq!(on(&msgs, "/camera/calibration").len(), 4);
    assert_eq!(on(&msgs, "/camera/depth").len(), 0);
    assert_eq!(on(&msgs, "/detections").len(), 15);
    assert_eq!(on(&msgs, "/tf").len(), 30);
}

#[test]
fn issue16_the_rear_sonar_ring_is_recorded_with_every_scan() {
    use foxglove::messages::SceneUpdate;
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/crowd_behind.ron");
    let out = tmp.path().join("behind");
    followbot(&[
        "run",
        s(&scene),
        "--out",
        s(&out),
        "--mcap",
        "--mcap-every",
        "1000",
        "--quiet",
    ]);
    let (msgs, channels) = read(&out.join("run.mcap"));
    assert_eq!(channels["/sonar"].0, "foxglove.SceneUpdate");
    let scans = on(&msgs, "/scan");
    let sonar = on(&msgs, "/sonar");
    // 20 s of scans at 10 Hz, each with the ring's echoes at the same time
    assert!(scans.len() >= 200, "{} scans", scans.len());
    assert_eq!(sonar.len(), scans.len());
    let mut most = 0;
    for (m, scan) in sonar.iter().zip(&scans) {
        assert_eq!(m.log_time, scan.log_time);
        let u = SceneUpdate::decode(m.data.as_slice()).expect("a SceneUpdate");
        let [e] = u.entities.as_slice() else {
            panic!("one entity: {:?}", u.entities)
        };
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("sonar", "base_link"));
        // at most one echo a beam, each at the ring's height, within its 3 m of a beam's
        // start (the farthest start, the chassis' back corner, is 0.33 m from the axle's
        // centre), and no farther forward than the side beams' cones reach (they start 0.2 m
        // behind the axle and open 10 degrees to either side of abeam)
        assert!(e.cubes.len() <= 8, "{}", e.cubes.len());
        for c in &e.cubes {
            let p = c
                .pose
                .as_ref()
                .and_then(|p| p.position.as_ref())
                .expect("a position");
            assert!((p.z - 0.2).abs() < 1e-9, "{p:?}");
            assert!(p.x.hypot(p.y) < 3.34, "{p:?}");
            assert!(p.x < -0.19 + p.y.abs() * 10f64.to_radians().tan(), "{p:?}");
        }
        most = most.max(e.cubes.len());
    }
    // the bystanders behind the robot are heard
    assert!(most > 0);
}
