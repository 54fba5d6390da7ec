//! Writing into the output folder without ever leaving a half-written file under a final
//! name: each file goes to a hidden temporary name beside its target and is renamed into
//! place (a rename within one folder is atomic on POSIX file systems).

use crate::error::ReportError;
use std::path::{Path, PathBuf};

/// Makes sure `out` is a folder, creating it (and its parents) when missing.
pub fn prepare_folder(out: &Path) -> Result<(), ReportError> {
    if out.exists() && !out.is_dir() {
        return Err(ReportError::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(|source| ReportError::Output {
        path: out.to_path_buf(),
        action: "creating the folder",
        source,
    })
}

/// Writes `bytes` to `out/name` through `out/.name.partial`.
pub fn write_atomically(out: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf, ReportError> {
    let target = out.join(name);
    let staging = out.join(format!(".{name}.partial"));
    std::fs::write(&staging, bytes).map_err(|source| ReportError::Output {
        path: staging.clone(),
        action: "writing",
        source,
    })?;
    std::fs::rename(&staging, &target).map_err(|source| {
        let _ = std::fs::remove_file(&staging);
        ReportError::Output {
            path: target.clone(),
            action: "renaming into place",
            source,
        }
    })?;
    Ok(target)
}
