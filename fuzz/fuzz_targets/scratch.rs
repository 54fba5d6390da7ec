//! A per-process scratch folder for the readers that only take a path (E4 sessions, WFDB
//! records): each input is written there as files, then read back through the real reader.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The folder, created on first use and reused for every input of this process.
pub fn dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("fatigue-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the fuzz scratch folder");
        dir
    })
}

/// Write `bytes` as `name` in the scratch folder, or remove `name` when `bytes` is None, so no
/// file survives from the previous input.
pub fn put(name: &str, bytes: Option<&[u8]>) -> PathBuf {
    let path = dir().join(name);
    match bytes {
        Some(bytes) => std::fs::write(&path, bytes).expect("write a fuzz scratch file"),
        None => {
            let _ = std::fs::remove_file(&path);
        }
    }
    path
}
