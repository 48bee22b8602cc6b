//! Errors of loading a scenario: each names the file, the field and what is allowed.

use std::path::PathBuf;

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// File path.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML, has an unknown key, a missing field or a wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// File name (or `builtin:<name>`).
        file: String,
        /// One-line reason, with `line:column` when known.
        message: String,
    },
    /// The file parses but describes an invalid scenario.
    #[error("{file}: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// One-line reason naming the field and the allowed range.
        message: String,
    },
    /// No built-in scenario has that name.
    #[error("no built-in scenario named `{name}`; available: {available}")]
    Unknown {
        /// Requested name.
        name: String,
        /// Comma-separated names that exist.
        available: String,
    },
    /// Two scenarios of one collection share a name.
    #[error("duplicate scenario name `{name}` in {first} and {second}")]
    Duplicate {
        /// The shared name.
        name: String,
        /// First file.
        first: String,
        /// Second file.
        second: String,
    },
}
