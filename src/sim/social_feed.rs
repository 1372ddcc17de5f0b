//! The social metrics' input (issue 16): what the loop keeps between control ticks to build a
//! [`SocialTick`] from the world, and the building of it. The one place the sim fills the
//! field's metrics.

use crate::geom::Pose2;
use crate::output::social::{PersonSample, SocialTick, robot_radius};
use crate::scene::RobotDef;
use crate::world::World;
use crate::world::truth::ShirtTruth;

/// What the loop remembers for the social metrics between control ticks.
#[derive(Debug, Clone, Default)]
pub struct SocialFeed {
    /// The robot's circle for surface distances, m ([`robot_radius`]).
    robot_radius: f64,
    /// Ground truth of the latest camera frame: the shirt visible (`None`: no frame yet).
    frame_visible: Option<bool>,
    /// Ground truth of the latest camera frame: the id of the person its detection lies on
    /// (`None` inside: no detection, or on no one; outer `None`: no frame yet).
    frame_person: Option<Option<u32>>,
    /// The world's contact count (obstacles and people) at the previous control tick.
    contacts: u64,
    /// The bystanders of the current tick (a buffer reused from tick to tick).
    pub bystanders: Vec<PersonSample>,
}

impl SocialFeed {
    /// A feed for a run of a robot built from `robot`.
    pub fn new(robot: &RobotDef) -> Self {
        Self {
            robot_radius: robot_radius(robot),
            ..Self::default()
        }
    }

    /// A camera frame was seen, with its ground truth (`None`: the scene has no person) and
    /// the id of the person its detection lies on.
    pub fn frame(&mut self, truth: Option<&ShirtTruth>, person: Option<u32>) {
        self.frame_visible = Some(truth.is_some_and(|t| t.visible));
        self.frame_person = Some(person);
    }

    /// Fills [`SocialFeed::bystanders`] from the world, then gives the tick at simulated time
    /// `world.time`, of period `dt` s, with the robot at `robot`, borrowing `bystanders` (taken
    /// out of the feed by the caller, to be handed back). A detection counts as on the target
    /// when the ray through its centroid meets the target (`vision.csv`'s `person`).
    /// `in_contact` is true when the robot began a touch on any physics step since the
    /// previous control tick (the world counts touches as they begin).
    pub fn tick<'a>(
        &mut self,
        world: &World,
        robot: Pose2,
        dt: f64,
        bystanders: &'a mut Vec<PersonSample>,
    ) -> SocialTick<'a> {
        let sample = |h: &crate::world::Human| {
            let (x, y) = h.position();
            PersonSample {
                id: h.id,
                x,
                y,
                radius: h.def.radius,
            }
        };
        let target = world.human().map(sample);
        bystanders.clear();
        bystanders.extend(world.bystanders().map(sample));
        let c = &world.contacts;
        let contacts = u64::from(c.obstacles) + u64::from(c.human) + u64::from(c.bystanders);
        let in_contact = contacts != self.contacts;
        self.contacts = contacts;
        let followed = self.frame_person.flatten();
        let on_target = self
            .frame_person
            .map(|p| p.is_some() && p == target.map(|t| t.id));
        SocialTick {
            t: world.time,
            dt,
            robot,
            robot_radius: self.robot_radius,
            target,
            bystanders,
            target_visible: self.frame_visible,
            target_detected: on_target,
            followed,
            in_contact,
        }
    }
}
