//! The window's cameras: behind the robot, behind the person, the top view and a free orbit
//! (mouse drag, wheel zoom). They are drawn by a [`render::Overview`](crate::render::Overview)
//! in `Fixed` or `Top` mode on the window's GPU, apart from the robot's camera, which still
//! sees only its own frames. Also the projection of world points (the dummy point, the last
//! seen position) onto the window's picture, to mark them.

use glam::Vec3;

use crate::render::Intrinsics;
use crate::scene::{FixedViewDef, OverviewMode};

/// Which camera the window shows (Tab cycles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewKind {
    /// Behind and above the robot, following it.
    #[default]
    ChaseRobot,
    /// Behind and above the person, following them.
    ChasePerson,
    /// The whole floor from straight above, +y up.
    Top,
    /// A free camera round the floor's centre: drag to turn, wheel to zoom.
    Orbit,
}

impl ViewKind {
    /// The next camera in the cycle.
    pub fn next(self) -> ViewKind {
        match self {
            ViewKind::ChaseRobot => ViewKind::ChasePerson,
            ViewKind::ChasePerson => ViewKind::Top,
            ViewKind::Top => ViewKind::Orbit,
            ViewKind::Orbit => ViewKind::ChaseRobot,
        }
    }

    /// Its name on the panel and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ViewKind::ChaseRobot => "chase-robot",
            ViewKind::ChasePerson => "chase-person",
            ViewKind::Top => "top",
            ViewKind::Orbit => "orbit",
        }
    }

    /// Parses a name as [`ViewKind::name`] writes it.
    pub fn parse(s: &str) -> Option<ViewKind> {
        [
            ViewKind::ChaseRobot,
            ViewKind::ChasePerson,
            ViewKind::Top,
            ViewKind::Orbit,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }
}

/// Chase cameras: this far behind, m ...
pub const CHASE_DISTANCE: f64 = 3.5;
/// ... this high, m ...
pub const CHASE_HEIGHT: f64 = 2.2;
/// ... looking at this height, m.
pub const CHASE_LOOK_HEIGHT: f64 = 0.6;
/// How much of the gap to the followed body's heading a chase camera turns per second.
pub const CHASE_TURN_RATE: f64 = 2.5;

/// The window's camera state.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewState {
    /// The camera shown.
    pub kind: ViewKind,
    /// A chase camera's heading, rad (eases toward the followed body's heading).
    pub chase_yaw: Option<f64>,
    /// The orbit camera's azimuth, rad.
    pub azimuth: f64,
    /// The orbit camera's elevation above the floor, rad.
    pub elevation: f64,
    /// The orbit camera's distance from the floor's centre, m.
    pub distance: f64,
}

impl ViewState {
    /// A camera of `kind`, the orbit at a distance that suits a floor of `floor` (m).
    pub fn new(kind: ViewKind, floor: [f64; 2]) -> ViewState {
        ViewState {
            kind,
            chase_yaw: None,
            azimuth: -std::f64::consts::FRAC_PI_2,
            elevation: 0.6,
            distance: floor[0].max(floor[1]).max(2.0),
        }
    }

    /// Tab: the next camera.
    pub fn cycle(&mut self) {
        self.kind = self.kind.next();
        self.chase_yaw = None;
    }

    /// A mouse drag of `(dx, dy)` pixels turns the orbit camera.
    pub fn drag(&mut self, dx: f64, dy: f64) {
        self.azimuth -= dx * 0.01;
        self.elevation = (self.elevation + dy * 0.01).clamp(0.05, 1.55);
    }

    /// `lines` of the mouse wheel zoom the orbit camera (positive: nearer).
    pub fn zoom(&mut self, lines: f64) {
        self.distance = (self.distance * 0.9f64.powf(lines)).clamp(1.0, 200.0);
    }

    /// The overview mode that draws this camera now. `robot` and `person` are the poses
    /// followed (x, y, heading), `dt` the wall-clock time since the last frame, s.
    pub fn mode(
        &mut self,
        robot: (f64, f64, f64),
        person: Option<(f64, f64, f64)>,
        dt: f64,
    ) -> OverviewMode {
        let chase = |yaw: &mut Option<f64>, (x, y, h): (f64, f64, f64)| {
            let a = yaw.get_or_insert(h);
            let gap = crate::geom::wrap_angle(h - *a);
            *a = crate::geom::wrap_angle(*a + gap * (CHASE_TURN_RATE * dt).min(1.0));
            let (s, c) = a.sin_cos();
            OverviewMode::Fixed(FixedViewDef {
                eye: [x - c * CHASE_DISTANCE, y - s * CHASE_DISTANCE, CHASE_HEIGHT],
                target: [x + c, y + s, CHASE_LOOK_HEIGHT],
            })
        };
        match (self.kind, person) {
            (ViewKind::ChaseRobot, _) | (ViewKind::ChasePerson, None) => {
                chase(&mut self.chase_yaw, robot)
            }
            (ViewKind::ChasePerson, Some(p)) => chase(&mut self.chase_yaw, p),
            (ViewKind::Top, _) => OverviewMode::Top,
            (ViewKind::Orbit, _) => {
                let (ce, se) = (self.elevation.cos(), self.elevation.sin());
                let (sa, ca) = self.azimuth.sin_cos();
                let d = self.distance;
                OverviewMode::Fixed(FixedViewDef {
                    eye: [d * ce * ca, d * ce * sa, d * se],
                    target: [0.0, 0.0, 0.0],
                })
            }
        }
    }

    /// The heading "forward" means for the keys and the stick, rad: the camera's heading on
    /// the floor (+y in the top view).
    pub fn forward_yaw(&self) -> f64 {
        match self.kind {
            ViewKind::ChaseRobot | ViewKind::ChasePerson => {
                self.chase_yaw.unwrap_or(std::f64::consts::FRAC_PI_2)
            }
            ViewKind::Top => std::f64::consts::FRAC_PI_2,
            ViewKind::Orbit => self.azimuth + std::f64::consts::PI,
        }
    }
}

/// Projects world point `p` seen from `eye` looking at `target` (image up toward `up`)
/// through `k` to pixel coordinates; `None` behind the eye.
pub fn project(k: &Intrinsics, eye: Vec3, target: Vec3, up: Vec3, p: Vec3) -> Option<(f64, f64)> {
    let f = (target - eye).normalize_or_zero();
    let r = f.cross(up).normalize_or_zero();
    let u = r.cross(f);
    let d = p - eye;
    let z = f64::from(d.dot(f));
    if z <= 0.05 {
        return None;
    }
    let x = k.cx + k.fx * f64::from(d.dot(r)) / z;
    let y = k.cy - k.fy * f64::from(d.dot(u)) / z;
    Some((x, y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tab_cycles_through_all_four() {
        let mut v = ViewState::new(ViewKind::ChaseRobot, [10.0, 10.0]);
        let mut seen = vec![v.kind];
        for _ in 0..4 {
            v.cycle();
            seen.push(v.kind);
        }
        assert_eq!(seen[0], seen[4]);
        assert_eq!(seen[..4].len(), 4);
        for (i, a) in seen[..4].iter().enumerate() {
            assert!(seen[..4].iter().skip(i + 1).all(|b| b != a));
            assert_eq!(ViewKind::parse(a.name()), Some(*a));
        }
    }

    #[test]
    fn chase_is_behind_the_person() {
        let mut v = ViewState::new(ViewKind::ChasePerson, [10.0, 10.0]);
        let m = v.mode(
            (0.0, 0.0, 0.0),
            Some((2.0, 1.0, std::f64::consts::FRAC_PI_2)),
            0.1,
        );
        let OverviewMode::Fixed(f) = m else {
            panic!("a chase camera is a fixed view");
        };
        assert!((f.eye[0] - 2.0).abs() < 1e-9 && (f.eye[1] - (1.0 - CHASE_DISTANCE)).abs() < 1e-9);
        assert!((v.forward_yaw() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn projection_centres_the_target() {
        let k = Intrinsics::from_hfov(640, 480, 90.0);
        let (eye, target) = (Vec3::new(0.0, -5.0, 2.0), Vec3::new(0.0, 0.0, 0.0));
        let (x, y) = project(&k, eye, target, Vec3::Z, target).unwrap_or((-1.0, -1.0));
        assert!(
            (x - k.cx).abs() < 1e-3 && (y - k.cy).abs() < 1e-3,
            "{x} {y}"
        );
        // A point to the right (+x, seen from -y) lands right of centre; behind: none.
        let (x, _) = project(&k, eye, target, Vec3::Z, Vec3::X).unwrap_or((-1.0, -1.0));
        assert!(x > k.cx);
        assert!(project(&k, eye, target, Vec3::Z, Vec3::new(0.0, -10.0, 2.0)).is_none());
    }
}
