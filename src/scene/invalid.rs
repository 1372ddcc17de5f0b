//! A failed range check, before it is placed in a file: what validation and the bounds
//! return, and [`ValidationError::locate`] turns into a located [`Error`].

use std::path::Path;

use crate::error::Error;

/// A failed range check, before it is placed in a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationError {
    /// Full field path, e.g. `robot.wheel_radius`.
    pub field: String,
    /// What is wrong, e.g. `must be > 0, got -0.1`.
    pub message: String,
    /// A resource limit rather than a plain range error.
    pub limit: bool,
}

impl ValidationError {
    /// Turns this into an [`Error`] placed in `path`, finding the field in `text`.
    pub fn locate(self, text: &str, path: &Path) -> Error {
        let loc = super::locate::find_field(text, &self.field);
        if self.limit {
            Error::Limit {
                path: path.to_path_buf(),
                loc,
                field: self.field,
                message: self.message,
            }
        } else {
            Error::Invalid {
                path: path.to_path_buf(),
                loc,
                field: self.field,
                message: self.message,
            }
        }
    }
}
