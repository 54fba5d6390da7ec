//! The layer set: fatigue time samples authored as USD layers over a base asset.
//!
//! This crate is the last stage's logic (files -> signals -> physiology -> rig -> **usd**):
//! [`pipeline`] runs the core crates in order and [`layers`] writes each effect's layer
//! through the bridge (`fatigue-pxr`), into a [`output::StagedOutput`] that lands all at
//! once. It is the library behind `fatigue-usd author`/`demo` and the Python API.

pub mod c3d_capture;
pub mod character;
pub mod clips;
pub mod error;
pub mod layers;
pub mod output;
pub mod pipeline;
pub mod shot;
pub mod texture;
