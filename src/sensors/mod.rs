//! The robot's sensors: the laser scanner, the optional rear sonar ring and wheel odometry.

pub mod laser;
pub mod odometry;
pub mod sonar;
