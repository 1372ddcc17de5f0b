//! The robot's sensors: the laser scanner and wheel odometry.

pub mod laser;
pub mod odometry;
