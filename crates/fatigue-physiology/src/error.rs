//! Errors that name where the bad value came from.

use std::path::PathBuf;

/// Everything that can go wrong turning a profile and features into frame parameters.
#[derive(Debug, thiserror::Error)]
pub enum PhysiologyError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The profile text is not valid TOML or has an unknown or mistyped field.
    #[error("{source_name}: {message}")]
    ProfileSyntax {
        source_name: String,
        message: String,
    },
    /// A profile field parsed but its value is impossible for a person.
    #[error("{source_name}: {field} = {value} is out of range {min}..{max}")]
    ProfileRange {
        source_name: String,
        field: String,
        value: f64,
        min: f64,
        max: f64,
    },
    /// Profile fields that are each plausible but contradict one another.
    #[error("{source_name}: {message}")]
    ProfileInconsistent {
        source_name: String,
        message: String,
    },
    /// Options to `compute` that cannot produce frames.
    #[error("parameter options: {0}")]
    Options(String),
    /// Features that cannot be mapped (e.g. a channel series with a zero rate).
    #[error("features: {0}")]
    Features(String),
}
