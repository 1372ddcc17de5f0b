//! The library's error type: every variant carries the data and the place of the failure.
//! Only `main.rs` prints errors and maps them to exit codes.

use std::fmt;
use std::path::PathBuf;

/// A place in a source file, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub col: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

fn at(path: &std::path::Path, loc: &Option<Location>) -> String {
    match loc {
        Some(l) => format!("{}:{}", path.display(), l),
        None => path.display().to_string(),
    }
}

/// Everything that can go wrong in followbot.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file is not valid RON or does not match the scene schema.
    #[error("{}: {message}", at(path, &Some(*loc)))]
    Parse {
        /// The scene file.
        path: PathBuf,
        /// Where the parser stopped.
        loc: Location,
        /// What it found.
        message: String,
    },
    /// A scene field holds a value out of its range.
    #[error("{}: {field} {message}", at(path, loc))]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// Where the field stands in the file, when it could be found.
        loc: Option<Location>,
        /// Full path of the field, for example `robot.wheel_radius`.
        field: String,
        /// What is wrong, with the value and the bound: `must be > 0, got -0.1`.
        message: String,
    },
    /// A scene asks for more than followbot allows (memory or time).
    #[error("{}: {field} exceeds the limit: {message}", at(path, loc))]
    Limit {
        /// The scene file.
        path: PathBuf,
        /// Where the field stands in the file, when it could be found.
        loc: Option<Location>,
        /// Full path of the field.
        field: String,
        /// The value and the limit.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{op} {}: {source}", path.display())]
    Io {
        /// What was being done: "reading", "writing", "creating folder" ...
        op: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A scene file could not be read: missing, unreadable, not a regular file (bad input).
    #[error("reading {}: {message}", path.display())]
    SceneFile {
        /// The scene file.
        path: PathBuf,
        /// What is wrong: the OS error, or what the path is instead of a file.
        message: String,
    },
    /// No GPU adapter or device could be had, or the GPU failed during a run.
    #[error("GPU: {0}")]
    Gpu(String),
    /// The physics state became non-finite.
    #[error("physics: {0}")]
    Physics(String),
    /// A scene names a controller that is not registered.
    #[error("controller: Named({name:?}) is not a known controller; known: {known}")]
    UnknownController {
        /// The name the scene gave.
        name: String,
        /// The registered names, comma-separated.
        known: String,
    },
    /// A bug: code that should not fail did (a panic caught by `suite`).
    #[error("internal error: {0}")]
    Internal(String),
    /// The play window could not be opened or run (no display, no surface).
    #[error("window: {0}")]
    Window(String),
    /// A command-line argument is malformed.
    #[error("argument {arg}: {message}")]
    Arg {
        /// The argument, for example `--pose`.
        arg: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

impl Error {
    /// Shorthand for an [`Error::Io`].
    pub fn io(op: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            op,
            path: path.into(),
            source,
        }
    }

    /// True for errors in the user's input (scene files, arguments): exit code 2.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            Error::Parse { .. }
                | Error::Invalid { .. }
                | Error::Limit { .. }
                | Error::Arg { .. }
                | Error::UnknownController { .. }
                | Error::SceneFile { .. }
        )
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
