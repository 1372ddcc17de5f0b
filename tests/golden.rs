//! Golden images of a scene with a cylinder and a wall, from the robot's camera and from a low
//! side view that shows the robot's wheels and caster, compared by region
//! (tests/common/golden.rs says where each tolerance comes from). And the check itself: a
//! person a little shorter, or a robot a little lower, passes the old whole-image bound and
//! fails the regions'.
//!
//! Bless with `FOLLOWBOT_BLESS=1 cargo test --release --test golden golden_`.

use std::path::Path;
use std::sync::OnceLock;

use followbot::render::{Backend, Camera, Frame, Gpu, Overview};
use followbot::scene::{self, SceneDef};
use followbot::world::World;

#[path = "common/golden.rs"]
mod golden_check;
use golden_check::{Region, body_regions, camera_map, compare_with_golden, golden, overview_map};

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new(Backend::Auto).map_err(|e| e.to_string())) {
        Ok(g) => g,
        Err(e) => panic!("no GPU adapter for the render tests: {e}"),
    }
}

/// The person 2.2 m ahead and a little left, a cylinder and a wall behind; the side view looks
/// looks at the robot from behind on its right, 0.4 m up, past it at the person.
const SCENE: &str = r#"(
    name: "cylinder_wall",
    obstacles: [
        Cylinder(center: (3.4, -0.9), radius: 0.3, height: 1.0),
        Wall(from: (4.6, -2.5), to: (4.6, 2.5), height: 2.0, thickness: 0.1),
    ],
    robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
    human: (start: (x: 2.2, y: 0.4, yaw_deg: 180.0)),
    overview: (
        mode: Fixed(eye: (-0.9, -1.3, 0.4), target: (0.3, 0.2, 0.2)),
        width: 320,
        height: 240,
    ),
)"#;

fn scene_with(edit: impl FnOnce(&mut SceneDef)) -> SceneDef {
    let mut s = scene::load_str(SCENE, Path::new("cylinder_wall.ron")).expect("scene");
    edit(&mut s);
    s
}

/// The robot camera's frame and the boxes of the bodies in it.
fn camera_view(s: &SceneDef) -> (Frame, Vec<Region>) {
    let g = gpu();
    let world = World::build(s).expect("world");
    let mut cam = Camera::new(g, s).expect("camera");
    let to_cam = camera_map(world.mount_pose(&s.camera.mount));
    let regions = body_regions(&world, &cam.intrinsics(), &to_cam);
    (cam.render(g, &world).expect("frame"), regions)
}

/// The side view's frame and the boxes of the bodies in it.
fn side_view(s: &SceneDef) -> (Frame, Vec<Region>) {
    let g = gpu();
    let world = World::build(s).expect("world");
    let mut ov = Overview::new(g, s).expect("overview");
    let regions = body_regions(&world, &ov.intrinsics(), &overview_map(ov.eye(&world)));
    (ov.render(g, &world, &[], &[]).expect("frame"), regions)
}

#[test]
fn golden_cylinder_and_wall() {
    let s = scene_with(|_| {});
    let (f, regions) = camera_view(&s);
    assert_eq!(
        regions.iter().map(|r| r.name).collect::<Vec<_>>(),
        ["person"]
    );
    golden("cylinder_wall_camera.png", &f, &regions);
    let (f, regions) = side_view(&s);
    assert_eq!(
        regions.iter().map(|r| r.name).collect::<Vec<_>>(),
        ["person", "robot"]
    );
    golden("cylinder_wall_side.png", &f, &regions);
}

#[test]
fn a_shorter_person_fails_the_person_box_and_passes_the_old_bound() {
    if std::env::var("FOLLOWBOT_BLESS").is_ok_and(|v| v == "1") {
        return; // the goldens are being rewritten
    }
    // 4 cm shorter: the head and the shirt's top move down by 4 cm.
    let s = scene_with(|s| s.human.as_mut().expect("person").height -= 0.04);
    let (f, regions) = camera_view(&s);
    let c = compare_with_golden("cylinder_wall_camera.png", &f, &regions);
    eprintln!("shorter person: {c:?}");
    let failures = c.failures();
    assert!(
        failures.len() == 1 && failures[0].contains("person's box"),
        "{failures:?}"
    );
    assert!(c.passes_whole_image_bound(), "{c:?}");
}

#[test]
fn a_lower_robot_fails_the_robot_box_and_passes_the_old_bound() {
    if std::env::var("FOLLOWBOT_BLESS").is_ok_and(|v| v == "1") {
        return;
    }
    // The chassis 1 cm lower.
    let s = scene_with(|s| s.robot.body_size[2] -= 0.01);
    let (f, regions) = side_view(&s);
    let c = compare_with_golden("cylinder_wall_side.png", &f, &regions);
    eprintln!("lower robot: {c:?}");
    let failures = c.failures();
    assert!(
        failures.len() == 1 && failures[0].contains("robot's box"),
        "{failures:?}"
    );
    assert!(c.passes_whole_image_bound(), "{c:?}");
}
