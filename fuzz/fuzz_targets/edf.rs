//! EDF, EDF+ and BDF files, header and data records (`readers::edf::parse`).
#![no_main]

use fatigue_signals::readers::edf;
use fatigue_signals::ReadOptions;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = edf::parse(data, Path::new("fuzz.edf"), &ReadOptions::default());
});
