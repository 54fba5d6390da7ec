//! Errors that name the file and the place in it.

use std::path::PathBuf;

/// Everything that can go wrong reading or conditioning a capture.
/// Every variant names the file; parse errors also name the line (1-based) or byte offset.
#[derive(Debug, thiserror::Error)]
pub enum SignalError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    /// Binary files: the place is a byte offset.
    #[error("{path}: byte offset {offset}: {message}")]
    Binary {
        path: PathBuf,
        offset: u64,
        message: String,
    },
    #[error("{path}: channel '{channel}': {message}")]
    Channel {
        path: PathBuf,
        channel: String,
        message: String,
    },
}
