//! Project-format and generic CSV/TSV captures (`readers::csv::parse`).
//! The first byte picks the read options, so the paths that depend on them are reached too.
#![no_main]

use fatigue_signals::readers::csv;
use fatigue_signals::ReadOptions;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&flags, text)) = data.split_first() else {
        return;
    };
    let mut options = ReadOptions::default();
    if flags & 1 != 0 {
        options.rate_hz = Some(100.0);
    }
    if flags & 2 != 0 {
        options.gsr_gain = Some(0.25);
        options.gsr_offset = -1.0;
    }
    let _ = csv::parse(text, Path::new("fuzz.csv"), &options);
});
