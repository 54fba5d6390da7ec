//! Biosignals in, clean features out.
//!
//! The first stage of the pipeline (files -> **signals** -> physiology -> rig -> usd):
//! readers turn lab, clinical and wearable files into one [`Capture`], and the
//! conditioning modules turn each channel into the [`Features`] the physiology needs.
//! Pure Rust: nothing here knows about USD or Python.

pub mod capture;
pub mod error;
pub mod features;

pub use capture::{Capture, Channel, Event, EventKind, Role};
pub use error::SignalError;
pub use features::{BvpFeatures, EkgFeatures, Features, GsrFeatures, RespFeatures, TempFeatures};
