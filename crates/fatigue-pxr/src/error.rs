//! Bridge errors: Python exceptions turned into messages a user can act on.

use pyo3::prelude::*;

#[derive(Debug, thiserror::Error)]
pub enum PxrError {
    /// `import pxr` failed: says which Python ran, where it looked, and how to fix it.
    #[error("{0}")]
    PxrMissing(String),
    /// A pxr call raised; the message is pxr's own, prefixed with what we were doing.
    #[error("{context}: {message}")]
    Python { context: String, message: String },
    /// The asset is unusable for fatigue-usd (no mesh, not USD, ...).
    #[error("{path}: {message}")]
    Asset { path: String, message: String },
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

impl PxrError {
    pub(crate) fn python(context: impl Into<String>, err: pyo3::PyErr) -> Self {
        let message = pyo3::Python::attach(|py| {
            let value = err.value(py);
            let text = value.str().map(|s| s.to_string()).unwrap_or_default();
            let kind = value
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            // pxr's Tf errors are multi-line ("Error in ... at line ..."); keep the gist.
            // Tf repeats the same error per layer it touched: keep each distinct part once.
            let mut parts: Vec<&str> = Vec::new();
            for part in text
                .split(['\t', '\n'])
                .map(str::trim)
                .filter(|p| !p.is_empty())
            {
                if !parts.contains(&part) {
                    parts.push(part);
                }
            }
            let mut text = parts.join(" | ");
            if text.len() > 600 {
                let cut = text
                    .char_indices()
                    .nth(600)
                    .map(|(i, _)| i)
                    .unwrap_or(text.len());
                text.truncate(cut);
                text.push_str("...");
            }
            if text.is_empty() {
                kind
            } else {
                format!("{kind}: {text}")
            }
        });
        PxrError::Python {
            context: context.into(),
            message,
        }
    }
}

/// Attach a context to pyo3 results.
pub(crate) trait Context<T> {
    fn context(self, what: impl FnOnce() -> String) -> Result<T, PxrError>;
}

impl<T, E: Into<PyErr>> Context<T> for Result<T, E> {
    fn context(self, what: impl FnOnce() -> String) -> Result<T, PxrError> {
        self.map_err(|e| PxrError::python(what(), e.into()))
    }
}
