#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod bench;
pub mod control;
pub mod error;
pub mod geom;
pub mod output;
pub mod render;
pub mod scene;
pub mod sensors;
pub mod sim;
pub mod suite;
pub mod suite_guard;
pub mod vision;
pub mod world;

pub use error::{Error, Result};
