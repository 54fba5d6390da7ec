//! Physiology: biosignal features to per-frame fatigue parameters.
//!
//! Third stage (files -> signals -> **physiology** -> rig -> usd). Implements the mapping of
//! Kider et al. 2011, section 6 (restated in MODEL.md): lungs, heart, flushing, sweat, face,
//! plus a subject profile, missing-channel estimation and the synthetic capture.

pub mod params;

pub use params::{FrameParams, Provenance};
