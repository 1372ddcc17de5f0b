//! The controllers a scene can name: one line each in [`BUILTIN`].

use super::{Controller, Follower, Script, face::FaceTarget};
use crate::error::{Error, Result};
use crate::scene::{ControllerDef, SceneDef};

/// Builds a controller for a scene.
pub type Factory = fn(&SceneDef) -> Box<dyn Controller>;

/// The controllers `controller: Named("...")` can pick, by name. Register a new one here.
pub const BUILTIN: &[(&str, Factory)] = &[
    ("follower", |s| Box::new(Follower::new(&s.follower, &s.robot))),
    ("face_target", |s| Box::new(FaceTarget::new(&s.follower))),
];

/// The registered names, in order.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN.iter().map(|(n, _)| *n)
}

/// The controller the scene asks for.
pub fn build(scene: &SceneDef) -> Result<Box<dyn Controller>> {
    match &scene.controller {
        ControllerDef::Follower => Ok(Box::new(Follower::new(&scene.follower, &scene.robot))),
        ControllerDef::Script(steps) => Ok(Box::new(Script::new(steps))),
        ControllerDef::Named(name) => BUILTIN
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, make)| make(scene))
            .ok_or_else(|| Error::UnknownController {
                name: name.clone(),
                known: builtin_names().collect::<Vec<_>>().join(", "),
            }),
    }
}
