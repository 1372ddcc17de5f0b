//! The social metrics' input (issue 16): what the loop keeps between control ticks to build a
//! [`SocialTick`] from the world, and the building of it. The one place the sim fills the
//! field's metrics; the lead adds the bystanders and the person ids here.

use crate::geom::Pose2;
use crate::output::social::{PersonSample, SocialTick, TARGET_ID, robot_radius};
use crate::scene::RobotDef;
use crate::world::World;
use crate::world::truth::ShirtTruth;

/// What the loop remembers for the social metrics between control ticks.
#[derive(Debug, Clone, Copy, Default)]
pub struct SocialFeed {
    /// The robot's circle for surface distances, m ([`robot_radius`]).
    robot_radius: f64,
    /// Ground truth of the latest camera frame: the shirt visible (`None`: no frame yet).
    frame_visible: Option<bool>,
    /// The world's contact count (obstacles and person) at the previous control tick.
    contacts: u64,
}

impl SocialFeed {
    /// A feed for a run of a robot built from `robot`.
    pub fn new(robot: &RobotDef) -> Self {
        Self {
            robot_radius: robot_radius(robot),
            ..Self::default()
        }
    }

    /// A camera frame was seen, with its ground truth (`None`: the scene has no person).
    pub fn frame(&mut self, truth: Option<&ShirtTruth>) {
        self.frame_visible = Some(truth.is_some_and(|t| t.visible));
    }

    /// The tick at simulated time `world.time`, of period `dt` s, with the robot at `robot`
    /// and `detected` whether the latest frame had a detection. Today's world has one person,
    /// the target (id [`TARGET_ID`]), and no bystanders; a detection counts as on the target
    /// when the latest frame's truth has the shirt visible. `in_contact` is true when the
    /// robot began a touch on any physics step since the previous control tick (the world
    /// counts touches as they begin).
    pub fn tick(
        &mut self,
        world: &World,
        robot: Pose2,
        dt: f64,
        detected: bool,
    ) -> SocialTick<'static> {
        let target = world.human.as_ref().map(|h| {
            let (x, y) = h.position(&world.physics);
            PersonSample {
                id: TARGET_ID,
                x,
                y,
                radius: h.def.radius,
            }
        });
        let contacts = u64::from(world.contacts.obstacles) + u64::from(world.contacts.human);
        let in_contact = contacts != self.contacts;
        self.contacts = contacts;
        let on_target = self.frame_visible.map(|v| v && detected);
        SocialTick {
            t: world.time,
            dt,
            robot,
            robot_radius: self.robot_radius,
            target,
            bystanders: &[],
            target_visible: self.frame_visible,
            target_detected: on_target,
            followed: (on_target == Some(true)).then_some(TARGET_ID),
            in_contact,
        }
    }
}
