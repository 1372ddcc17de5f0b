//! `followbot preview SCENE --out layout.png`: a scene's layout drawn without running it: the
//! floor, the obstacles, the start poses, the person's planned path, axes in metres (the
//! scale), as the trajectory plot draws them.

use std::path::Path;

use image::RgbImage;

use crate::Result;
use crate::output::plot::{PlotData, plot_trajectory, save_png};
use crate::scene::{MotionDef, SceneDef};

/// The person's planned path, m: the start, then a `Path`'s waypoints, or a `Replay`'s
/// velocities integrated step by step (obstacles ignored); the start alone for the other
/// motions, whose course is not known before the run.
pub fn planned_path(scene: &SceneDef) -> Vec<(f64, f64)> {
    let Some(h) = &scene.human else {
        return Vec::new();
    };
    let mut path = vec![(h.start.x, h.start.y)];
    match &h.motion {
        MotionDef::Path(wps) | MotionDef::Cycle(wps) => path.extend(wps.iter().map(|w| (w.x, w.y))),
        MotionDef::Replay(samples) => {
            let dt = scene.sim.dt;
            let (mut x, mut y) = (h.start.x, h.start.y);
            let (mut v, mut next) = ((0.0, 0.0), 0);
            for step in 0..scene.total_steps() {
                let t = step as f64 * dt;
                while let Some(&(ts, vx, vy)) = samples.get(next) {
                    if ts > t + dt / 2.0 {
                        break;
                    }
                    v = (vx, vy);
                    next += 1;
                }
                (x, y) = (x + v.0 * dt, y + v.1 * dt);
                if step % 6 == 5 {
                    path.push((x, y));
                }
            }
        }
        MotionDef::Stand | MotionDef::RandomWalk(_) | MotionDef::Driven => {}
    }
    path
}

/// The layout of `scene` as a `width` x `height` picture.
pub fn layout(scene: &SceneDef, width: u32, height: u32) -> RgbImage {
    let human = planned_path(scene);
    let r = &scene.robot.start;
    let robot = [(r.x, r.y)];
    let title = format!("{} (layout)", scene.name);
    plot_trajectory(
        &PlotData {
            scene,
            human: &human,
            robot: &robot,
            dummy_points: &[],
            state_changes: &[],
            title: &title,
        },
        width,
        height,
    )
}

/// Writes the layout of `scene` to `out` (PNG, 800 x 600).
pub fn preview(scene: &SceneDef, out: &Path) -> Result<()> {
    save_png(&layout(scene, 800, 600), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_and_replay_plans() {
        let (mut s, _) =
            crate::scene::load::load_or_default(None).unwrap_or_else(|e| panic!("{e}"));
        let Some(h) = s.human.clone() else {
            panic!("the default scene has a person");
        };
        let start = (h.start.x, h.start.y);
        if let MotionDef::Path(w) = &h.motion {
            assert_eq!(planned_path(&s).len(), w.len() + 1);
        }
        // East at 1 m/s from t = 1 s for a 3 s scene: 2 m east of the start.
        if let Some(h) = s.human.as_mut() {
            h.motion = MotionDef::Replay(vec![(1.0, 1.0, 0.0)]);
        }
        s.sim.duration = 3.0;
        let p = planned_path(&s);
        let end = p[p.len() - 1];
        assert!(
            (end.0 - start.0 - 2.0).abs() < 0.02 && (end.1 - start.1).abs() < 1e-9,
            "{end:?}"
        );
        // The picture is drawn: not all one colour.
        let img = layout(&s, 200, 150);
        assert!(img.pixels().any(|p| p != img.get_pixel(0, 0)));
    }
}
