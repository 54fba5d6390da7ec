//! What the through-pxr tests share: the embedded default character and a synthetic capture.
#![allow(dead_code)] // each test crate uses its own part

use fatigue_author::pipeline::CaptureInput;
use fatigue_physiology::synth::{synthesize, SynthOptions};
use std::path::{Path, PathBuf};

/// scenes/character.usda, the character `fatigue-usd demo` and the quick start use.
pub fn default_base() -> PathBuf {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/character.usda"
    ))
    .to_path_buf()
}

/// A synthetic capture (rest, exercise, cool-down seconds), in memory.
pub fn synthetic_capture(idle_s: f64, duration_s: f64, cooldown_s: f64, seed: u64) -> CaptureInput {
    let (capture, _) = synthesize(&SynthOptions {
        idle_s,
        duration_s,
        cooldown_s,
        seed,
        ..SynthOptions::default()
    });
    CaptureInput::InMemory {
        capture: Box::new(capture),
        label: "synthetic".into(),
    }
}

/// `Usd.Stage.Open(path)`.
pub fn open_stage<'py>(pxr: &fatigue_pxr::Pxr<'py>, path: &Path) -> pyo3::Bound<'py, pyo3::PyAny> {
    use pyo3::types::PyAnyMethods;
    pxr.usd
        .getattr("Stage")
        .and_then(|s| s.call_method1("Open", (path.to_str().expect("UTF-8 path"),)))
        .expect("the shot opens")
}
