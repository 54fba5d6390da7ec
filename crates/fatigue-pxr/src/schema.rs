//! Registering the codeless `FatigueAPI` schema with pxr's plugin registry.
//!
//! The wheel's Python package registers its bundled copy of schemas/FatigueAPI at import.
//! Rust hosts that embed Python (the dev binary, tests) have no package folder, so the
//! same two files are compiled in here and written once to a cache folder keyed by their
//! content. Layers that use the schema open without it either way (codeless schemas only
//! add fallbacks and ApplyAPI checks).

use pyo3::prelude::*;
use std::path::PathBuf;

pub const PLUGIN_NAME: &str = "fatigueUsd";
pub const API_NAME: &str = "FatigueAPI";
pub const PLUG_INFO: &str = include_str!("../../../schemas/FatigueAPI/plugInfo.json");
pub const GENERATED_SCHEMA: &str = include_str!("../../../schemas/FatigueAPI/generatedSchema.usda");

/// Register the plugin unless some copy of it already is. Failure is not fatal: authoring
/// does not need the plugin, only `ApplyAPI` and schema fallbacks do.
pub(crate) fn register(py: Python<'_>) {
    let _ = try_register(py);
}

fn try_register(py: Python<'_>) -> PyResult<()> {
    let plug = PyModule::import(py, "pxr.Plug")?;
    let registry = plug.getattr("Registry")?.call0()?;
    if !registry
        .call_method1("GetPluginWithName", (PLUGIN_NAME,))?
        .is_none()
    {
        return Ok(());
    }
    let Some(dir) = materialize() else {
        return Ok(());
    };
    registry.call_method1("RegisterPlugins", (dir.to_string_lossy().as_ref(),))?;
    Ok(())
}

/// Write the embedded plugin into `<cache>/fatigue-usd/schema-<hash>/` (idempotent).
fn materialize() -> Option<PathBuf> {
    let hash = fnv1a(PLUG_INFO.as_bytes()) ^ fnv1a(GENERATED_SCHEMA.as_bytes()).rotate_left(1);
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    let dir = base.join("fatigue-usd").join(format!("schema-{hash:016x}"));
    let info = dir.join("plugInfo.json");
    if !info.exists() {
        std::fs::create_dir_all(&dir).ok()?;
        // Write the schema before plugInfo.json: a concurrent reader that sees plugInfo
        // must also see the schema it points at.
        write_atomic(&dir.join("generatedSchema.usda"), GENERATED_SCHEMA)?;
        write_atomic(&info, PLUG_INFO)?;
    }
    std::fs::canonicalize(&dir).ok()
}

fn write_atomic(path: &std::path::Path, text: &str) -> Option<()> {
    let temp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&temp, text).ok()?;
    std::fs::rename(&temp, path).ok()
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x100000001b3)
    })
}
