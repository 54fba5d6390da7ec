//! Biosignals in, clean features out.
//!
//! The first stage of the pipeline (files -> **signals** -> physiology -> rig -> usd):
//! readers turn lab, clinical and wearable files into one [`Capture`] ([`read_capture`]), and the
//! conditioning modules turn each channel into the [`Features`] the physiology needs
//! ([`process`]). Pure Rust: nothing here knows about USD or Python.
//!
//! Module names follow NeuroKit2's: each signal module has `clean`, `peaks`, `rate`, `process`.

pub mod bvp;
pub mod capture;
pub mod csv_format;
pub mod ekg;
pub mod error;
pub mod events;
pub mod features;
pub mod filters;
pub mod gsr;
pub mod options;
pub mod prepare;
mod process;
pub mod quality;
pub mod readers;
pub mod resp;
pub mod score;
pub mod spectral_rate;
pub mod temp;

pub use capture::{Capture, Channel, Event, EventKind, Role};
pub use error::SignalError;
pub use features::{BvpFeatures, EkgFeatures, Features, GsrFeatures, RespFeatures, TempFeatures};
pub use options::{Mains, ProcessOptions, ReadOptions};
pub use prepare::PreparedCapture;
pub use process::{process, process_prepared};
pub use readers::read_capture;
