//! One BioGraph Infiniti text export (`readers::biograph::parse_export`).
#![no_main]

use fatigue_signals::readers::biograph;
use fatigue_signals::ReadOptions;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = biograph::parse_export(&text, Path::new("fuzz.txt"), &ReadOptions::default());
});
