//! Issue 16's scenes, run with the camera: a crowd crossing between robot and target, a red
//! look-alike crossing, a red look-alike walking beside the target and turning away, a
//! corridor with people coming the other way, an impassive walker closing in on the waiting
//! robot. Each passes its `expect` (no contact, the right final distance, the detection never
//! on anyone else); the look-alike crossing fails without the tracker (the old pixel rule
//! follows the look-alike) and the walker meets a robot that does not back off: the checks
//! can fail.
//! Also the person-id labels of `render --labels` against a rendered frame.

use std::path::Path;

use followbot::app::at_pose::{Which, render_at_pose_with};
use followbot::geom::Pose2;
use followbot::scene::{SceneDef, VisionSource, load_file};
use followbot::sim::RunOptions;
#[path = "common/gpu.rs"]
mod gpu_common;

fn scene(name: &str) -> SceneDef {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.ron"));
    load_file(&p).expect("scene loads")
}

fn passes(name: &str) {
    let s = scene(name);
    let m = gpu_common::run(&s, &RunOptions::default()).expect("run");
    let v = m.verdict.as_ref().expect("the scene has expect");
    assert_eq!(v.outcome.name(), "pass", "{name}: {:?}", v.failed);
    let social = m.social.as_ref().expect("social metrics");
    assert_eq!(social.identity_switches, 0, "{name}");
    assert_eq!(social.wrong_person_seconds, Some(0.0), "{name}");
    let c = m.collisions;
    assert_eq!((c.obstacles, c.human, c.bystanders), (0, 0, 0), "{name}");
}

#[test]
fn issue16_a_crowd_crossing_between_robot_and_target() {
    let s = scene("crowd_crossing");
    assert!(s.people.len() >= 10, "a crowd of at least 10");
    passes("crowd_crossing");
}

#[test]
fn issue16_a_red_look_alike_crossing_and_without_the_tracker() {
    passes("lookalike_crossing");
    // The same scene with the tracker off: the pixel rule takes the look-alike.
    let mut s = scene("lookalike_crossing");
    s.vision.tracker.enabled = false;
    let m = gpu_common::run(&s, &RunOptions::default()).expect("run");
    let social = m.social.expect("social metrics");
    assert!(
        social.identity_switches > 0 && social.wrong_person_seconds.unwrap_or(0.0) > 0.5,
        "without the tracker the look-alike was never followed: {social:?}"
    );
}

#[test]
fn issue16_a_red_look_alike_beside_the_target_turning_away() {
    passes("lookalike_beside");
}

#[test]
fn issue16_a_corridor_with_people_coming_the_other_way() {
    passes("corridor_oncoming");
}

/// The crowd-density sweep's case that ended too near the person (5 bystanders, seed 8: 0.62 m
/// before): going round a bystander by a dummy point placed beside the standing target took the
/// robot into their personal space. Now going round ends once the person, in view, is within
/// the follow distance.
/// `crowd_crossing` with a seeded crowd of `count` (as `sweeps/crowd_density.ron` makes it).
fn crowd_crossing(count: u32, seed: u64, vision: VisionSource) -> SceneDef {
    let mut s = scene("crowd_crossing");
    s.crowd.as_mut().expect("the scene's crowd entry").count = count;
    s.sim.seed = seed;
    s.vision.source = vision;
    s
}

#[test]
fn issue16_going_round_a_bystander_ends_at_the_follow_distance() {
    let s = crowd_crossing(5, 8, VisionSource::Oracle);
    let m = gpu_common::run(&s, &RunOptions::default()).expect("run");
    let d = m.final_distance.expect("a final distance");
    assert!((0.8..=2.0).contains(&d), "final distance {d:.2} m");
    let v = m.verdict.as_ref().expect("the scene has expect");
    assert_eq!(v.outcome.name(), "pass", "{:?}", v.failed);
    let c = m.collisions;
    assert_eq!((c.obstacles, c.human, c.bystanders), (0, 0, 0));
}

#[test]
fn issue16_a_robot_turning_among_people_keeps_its_corners_off_them() {
    // VFH+ with the camera among 20 bystanders (seed 4): at t = 16.8 s the robot, nearly
    // standing, turned its rear corner onto a bystander beside it (a contact 0.28 s ahead,
    // past the turn check's old quarter second, each tick). It fails without the longer
    // turn check.
    let mut s = crowd_crossing(20, 4, VisionSource::Camera);
    s.follower.avoidance = followbot::scene::AvoidanceDef::Vfh(Default::default());
    let m = gpu_common::run(&s, &RunOptions::default()).expect("run");
    let c = m.collisions;
    assert_eq!(
        (c.obstacles, c.human, c.bystanders),
        (0, 0, 0),
        "contacts: {c:?}"
    );
}

#[test]
fn issue16_a_walker_closing_in_gets_room_instead_of_a_contact() {
    // An impassive bystander walks at the waiting robot faster than its usual back-off.
    passes("closing_walker");
    // Without backing off (back_speed 0 turns it off) the same walker meets the robot.
    let mut s = scene("closing_walker");
    s.follower.safety.back_speed = 0.0;
    let m = gpu_common::run(&s, &RunOptions::default()).expect("run");
    assert!(
        m.collisions.bystanders > 0,
        "the walker never reached a robot that stood its ground: {:?}",
        m.collisions
    );
}

#[test]
fn issue16_the_rear_sonar_ring_keeps_a_back_off_off_someone_behind() {
    // Backing off from a walker closing in, with a bystander standing in the way it came, in
    // the laser's blind sector: the ring's echo ends the back-off before them.
    let s = scene("crowd_behind");
    assert!(s.sonar.rear && s.crowd.as_ref().is_some_and(|c| c.count >= 20));
    passes("crowd_behind");
    // Without the ring the robot reverses into them.
    let mut off = s.clone();
    off.sonar.rear = false;
    let m = gpu_common::run(&off, &RunOptions::default()).expect("run");
    assert!(
        m.collisions.bystanders > 0 && m.collisions.robot_on_person > 0,
        "no robot-on-person touch without the ring: {:?}",
        m.collisions
    );
}

/// Pixels the people of `s` change in the robot camera's image at `pose` (against the same
/// scene without them) and the pixels its labels give someone: (both, either, per id).
fn drawn_and_labelled(
    s: &SceneDef,
    pose: Pose2,
) -> (usize, usize, std::collections::BTreeMap<u16, usize>) {
    let mut empty = s.clone();
    empty.human = None;
    empty.people.clear();
    let gpu = gpu_common::gpu();
    let with = render_at_pose_with(s, pose, Which::Robot, gpu, true).expect("render");
    let without = render_at_pose_with(&empty, pose, Which::Robot, gpu, false).expect("render");
    let labels = with.labels.as_ref().expect("labels");
    let (a, b) = (&with.frame.rgb, &without.frame.rgb);
    let (mut both, mut either) = (0usize, 0usize);
    let mut ids = std::collections::BTreeMap::new();
    for (i, &id) in labels.iter().enumerate() {
        let drawn = (0..3).any(|c| a[3 * i + c] != b[3 * i + c]);
        let labelled = id != 0;
        both += usize::from(drawn && labelled);
        either += usize::from(drawn || labelled);
        *ids.entry(id).or_insert(0) += 1;
    }
    (both, either, ids)
}

#[test]
fn issue16_far_people_are_drawn_exactly_where_their_labels_say() {
    // Past ROUND_BELOW_PX people are ray-cast, not meshed: their pixels are the pixels the
    // labels (exact geometry) give them, behind a box and behind each other. Drawn as meshes
    // (the coarsest polygons) 5 of these 333 pixels differ.
    let far = r#"
        obstacles: [Box(center: (4.2, 0.75), size: (0.3, 0.3, 1.0), yaw_deg: 0.0)],
        human: (start: (x: 6.0, y: 0.45, yaw_deg: 0.0)),
        people: [
            (id: 7, start: (x: 5.0, y: 0.05, yaw_deg: 0.0), shirt_color: (0.1, 0.3, 0.7)),
            (id: 8, start: (x: 7.5, y: -0.6, yaw_deg: 0.0), shirt_color: (0.2, 0.6, 0.2)),"#;
    let text = format!("(name: \"far\", {far} ])");
    let s = followbot::scene::load_str(&text, Path::new("far.ron")).expect("scene");
    let (both, either, ids) = drawn_and_labelled(&s, Pose2::new(0.0, 0.0, 0.0));
    assert!(
        either - both <= 1,
        "{} of {either} pixels drawn or labelled are not both",
        either - both
    );
    for id in [1u16, 7, 8] {
        assert!(
            ids.get(&id).copied().unwrap_or(0) > 40,
            "person {id} in view: {ids:?}"
        );
    }
    // A near person, drawn as a mesh, in front of a far one drawn round: each hides the
    // right one (edges of the mesh's polygons aside).
    let near = "(id: 9, start: (x: 2.0, y: 0.2, yaw_deg: 0.0), shirt_color: (0.6, 0.6, 0.2))";
    let text = format!("(name: \"mixed\", {far} {near} ])");
    let s = followbot::scene::load_str(&text, Path::new("mixed.ron")).expect("scene");
    let (both, either, ids) = drawn_and_labelled(&s, Pose2::new(0.0, 0.0, 0.0));
    let iou = both as f64 / either.max(1) as f64;
    assert!(
        iou > 0.99,
        "labels and drawn people overlap by {iou:.4} only"
    );
    assert!(
        ids.get(&9).copied().unwrap_or(0) > 1000,
        "the near person: {ids:?}"
    );
}

#[test]
fn issue16_person_labels_match_the_rendered_people() {
    // Two people in view of the robot's camera, one partly behind the other.
    let text = r#"(name: "labels",
        human: (start: (x: 3.0, y: 0.3, yaw_deg: 0.0)),
        people: [(id: 7, start: (x: 2.0, y: -0.4, yaw_deg: 0.0), shirt_color: (0.1, 0.3, 0.7))])"#;
    let s = followbot::scene::load_str(text, Path::new("labels.ron")).expect("scene");
    let empty = followbot::scene::load_str(r#"(name: "labels")"#, Path::new("e.ron")).expect("e");
    let gpu = gpu_common::gpu();
    let pose = Pose2::new(0.0, 0.0, 0.0);
    let with = render_at_pose_with(&s, pose, Which::Robot, gpu, true).expect("render");
    let without = render_at_pose_with(&empty, pose, Which::Robot, gpu, false).expect("render");
    let labels = with.labels.as_ref().expect("labels");
    let (a, b) = (&with.frame.rgb, &without.frame.rgb);
    // Pixels the people changed against the empty scene, and pixels labelled with someone.
    let (mut both, mut either, mut ids) = (0usize, 0usize, [0usize; 2]);
    for (i, &id) in labels.iter().enumerate() {
        let drawn = (0..3).any(|c| a[3 * i + c].abs_diff(b[3 * i + c]) > 8);
        let labelled = id != 0;
        both += usize::from(drawn && labelled);
        either += usize::from(drawn || labelled);
        match id {
            1 => ids[0] += 1,
            7 => ids[1] += 1,
            _ => {}
        }
    }
    let iou = both as f64 / either.max(1) as f64;
    // Edges differ by antialiasing-free rasterisation rules and shading: 0.9 leaves them room.
    assert!(
        iou > 0.9,
        "labels and drawn people overlap by {iou:.3} only"
    );
    assert!(
        ids[0] > 500 && ids[1] > 500,
        "both people labelled: {ids:?}"
    );
    assert!(labels.iter().all(|&id| id == 0 || id == 1 || id == 7));
}

#[test]
fn issue16_far_people_with_the_early_depth_test_are_drawn_as_without_it() {
    // The bench's crowds (the target and 49 or 199 bystanders among 40 boxes) seen from the
    // walking robot, a frame a second for 40 s, drawn with the far people who may take the
    // early depth test doing so and with every one writing their depth from the shader. The
    // frames are the same but where two surfaces meet a ray at the same depth within rounding
    // (a ray grazing the legs just under the shirt): the two ways may settle such a tie
    // differently. So: every pixel whose colour differs has depths within a millimetre in the
    // two frames (an occlusion got wrong would differ by the gap between the surfaces), such
    // pixels are rare, and the depths agree to the bit everywhere else.
    use followbot::app::bench::{Variant, variant_setup};
    use followbot::render::Camera;
    use followbot::world::World;
    let gpu = gpu_common::gpu();
    let (mut early_parts, mut exact_parts, mut ties, mut pixels) = (0u32, 0u32, 0usize, 0usize);
    for v in [Variant::People50, Variant::People200] {
        let (s, _) = variant_setup(scene("bench_standard"), v, None, None);
        let mut world = World::build(&s).expect("world");
        let mut early = Camera::new(gpu, &s).expect("camera");
        let mut exact = Camera::new(gpu, &s).expect("camera");
        exact.set_early_far_people(false);
        for step in 0..2400 {
            world.step(s.sim.dt);
            if step % 60 != 0 {
                continue;
            }
            let a = early.render(gpu, &world).expect("render");
            let b = exact.render(gpu, &world).expect("render");
            let (n, m) = early.far_parts();
            assert_eq!(exact.far_parts(), (n + m, 0), "{}: step {step}", v.name());
            exact_parts += n;
            early_parts += m;
            pixels += a.depth.len();
            for (i, (da, db)) in a.depth.iter().zip(&b.depth).enumerate() {
                let same_colour = a.rgb[3 * i..3 * i + 3] == b.rgb[3 * i..3 * i + 3];
                if same_colour && da.to_bits() == db.to_bits() {
                    continue;
                }
                assert!(
                    (da - db).abs() < 1e-3,
                    "{}: step {step}, pixel {i}: depth {da} against {db}",
                    v.name()
                );
                ties += usize::from(!same_colour);
            }
        }
    }
    assert!(
        early_parts > 300 && exact_parts > 300,
        "both ways drawn: {early_parts} parts early, {exact_parts} exact"
    );
    eprintln!("{ties} of {pixels} pixels tied; {early_parts} parts early, {exact_parts} exact");
    assert!(ties * 100_000 < pixels, "{ties} of {pixels} pixels tied");
}

#[test]
fn issue16_frames_for_the_detector_alone_leave_out_people_and_detect_the_same() {
    // The bench's crowds in no red (49 and 199 bystanders) and the two look-alike scenes (red
    // bystanders), seen every half second for 30 s from a robot at its start turned a little
    // further each time and, every other time, from 1.2 m behind the target facing it (as it
    // follows: people beyond the target overlap its image, wholly behind it): each frame
    // drawn whole and for the detector alone (`render::redcull`). The second may
    // leave people out, but every pixel the detector's rule passes in either frame passes in
    // both, with the same colour and the same depth to the bit, and the detection is the same.
    // People must be left out and pictures must differ, or the comparison proves nothing.
    use followbot::app::bench::{Variant, variant_setup};
    use followbot::render::Camera;
    use followbot::vision::{Detector, PixelRule};
    use followbot::world::World;
    let gpu = gpu_common::gpu();
    let (mut left_out, mut differing, mut red_pixels, mut detections) = (0u64, 0u64, 0u64, 0u64);
    let mut per_scene = Vec::new();
    let scenes = [
        variant_setup(scene("bench_standard"), Variant::People50, None, None).0,
        variant_setup(scene("bench_standard"), Variant::People200, None, None).0,
        scene("lookalike_crossing"),
        scene("lookalike_beside"),
    ];
    for s in &scenes {
        let mut world = World::build(s).expect("world");
        let mut whole = Camera::new(gpu, s).expect("camera");
        let mut red_only = Camera::new(gpu, s).expect("camera");
        red_only.set_red_only(true);
        let rule = PixelRule::from_def(&s.vision);
        let start = s.robot.start;
        let (mut scene_left_out, mut scene_red) = (0u64, 0u64);
        for step in 0..1800u32 {
            world.step(s.sim.dt);
            if step % 30 != 0 {
                continue;
            }
            let k = step / 30;
            let behind = world.human_position().filter(|_| k % 2 == 1).map(|(x, y)| {
                let a = 0.3 * f64::from(k);
                Pose2 {
                    x: x - 1.2 * a.cos(),
                    y: y - 1.2 * a.sin(),
                    yaw: a,
                }
            });
            let turn = f64::from(k) * 0.4;
            world.place_robot(behind.unwrap_or(Pose2 {
                x: start.x,
                y: start.y,
                yaw: start.yaw_deg.to_radians() + (turn.sin() * 1.2),
            }));
            let a = whole.render(gpu, &world).expect("render");
            let b = red_only.render(gpu, &world).expect("render");
            scene_left_out += u64::from(red_only.people_left_out());
            assert_eq!(whole.people_left_out(), 0);
            for i in 0..a.depth.len() {
                let (ca, cb) = (&a.rgb[3 * i..3 * i + 3], &b.rgb[3 * i..3 * i + 3]);
                let (ra, rb) = (
                    rule.is_red(ca[0], ca[1], ca[2]),
                    rule.is_red(cb[0], cb[1], cb[2]),
                );
                assert_eq!(
                    ra, rb,
                    "{}: step {step}, pixel {i}: {ca:?} against {cb:?}",
                    s.name
                );
                if ra {
                    scene_red += 1;
                    assert_eq!(ca, cb, "{}: step {step}, pixel {i}", s.name);
                    assert_eq!(
                        a.depth[i].to_bits(),
                        b.depth[i].to_bits(),
                        "{}: step {step}, pixel {i}",
                        s.name
                    );
                }
                differing += u64::from(ca != cb);
            }
            let mut d = Detector::new(&s.vision, &s.camera);
            let (da, db) = (d.detect(&a), d.detect(&b));
            assert_eq!(da, db, "{}: step {step}", s.name);
            detections += u64::from(da.is_some());
        }
        per_scene.push((s.name.clone(), scene_left_out, scene_red));
        left_out += scene_left_out;
        red_pixels += scene_red;
    }
    eprintln!(
        "{per_scene:?}: {left_out} people left out, {differing} pixels differ, {red_pixels} red \
         pixels the same, {detections} detections"
    );
    // The crowds in no red leave many out; every scene shows red somewhere.
    assert!(
        per_scene[0].1 > 200 && per_scene[1].1 > 1000,
        "{per_scene:?}"
    );
    assert!(per_scene.iter().all(|p| p.2 > 1000), "{per_scene:?}");
    assert!(
        differing > 10_000 && detections > 50,
        "{differing} pixels, {detections} detections"
    );
}
