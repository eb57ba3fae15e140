//! The one error type of avsim. Every message names the bad value, so a user can fix it.

use std::path::PathBuf;

/// Everything that can go wrong in avsim because of what a user passed in.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("cannot access '{path}': {source}")]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is not valid for its format.
    #[error("malformed {format} file '{path}': {message}")]
    Format {
        /// Format name, e.g. `"PLY"`.
        format: &'static str,
        /// The offending file.
        path: PathBuf,
        /// What is wrong, with the line or byte offset where known.
        message: String,
    },
    /// A mesh that cannot be used (empty, NaN vertices, indices out of range, …).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A parameter outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidArgument {
        /// Parameter name as the user wrote it.
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// What would be valid.
        reason: String,
    },
    /// The scene has no floor the agent can stand and walk on.
    #[error("no walkable floor: {0}")]
    NoWalkableFloor(String),
    /// An operation that is not valid in the object's current state (e.g. stepping after close).
    #[error("invalid state: {0}")]
    State(String),
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(name: &'static str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidArgument { name, value: value.to_string(), reason: reason.into() }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }

    /// Shorthand for [`Error::Format`].
    pub fn format(format: &'static str, path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Format { format, path: path.into(), message: message.into() }
    }
}
