//! What can go wrong while writing a report, each naming the file or figure involved.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// `--out` names something that exists and is not a folder.
    #[error("{path}: exists and is not a folder; give --out a folder (it is created if missing)")]
    NotAFolder { path: PathBuf },
    /// Creating the folder, writing a file or renaming it into place failed.
    #[error("{path}: {action} failed: {source}; check that the folder is writable")]
    Output {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// plotters could not draw a figure (a backend error, not a data problem).
    #[error("figure '{figure}': drawing failed: {message}")]
    Draw { figure: String, message: String },
    /// The embedded font could not be registered (a corrupt build, never user input).
    #[error("the embedded font could not be loaded")]
    Font,
    /// The inputs hold nothing to plot.
    #[error("{0}")]
    Empty(String),
    /// A [`crate::ReportOptions`] value out of range.
    #[error("report options: {0}")]
    Options(String),
}

impl ReportError {
    pub(crate) fn draw(figure: &str, error: impl std::fmt::Display) -> ReportError {
        ReportError::Draw {
            figure: figure.to_string(),
            message: error.to_string(),
        }
    }
}
