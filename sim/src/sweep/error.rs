//! What can go wrong with a sweep as a whole ([`SweepError`]): the definition, the writing and
//! the reading share it (a single failed point is a row of the CSV, not an error).

use std::path::PathBuf;

/// What went wrong with a study as a whole (a single failed point is a row, not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The base scenario cannot carry the study (for example `sigma` on explicit positions).
    #[error("study {study}: {message}")]
    BadInput {
        /// Study name.
        study: &'static str,
        /// What is wrong and what would be right.
        message: String,
    },
    /// An output could not be written.
    #[error("{0}")]
    Write(String),
    /// A CSV could not be read back.
    #[error("{}: line {line}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0: the file as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
}
