//! MIT-format WFDB annotation files (`readers::wfdb::parse_annotations`).
#![no_main]

use fatigue_signals::readers::wfdb;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(annotations) = wfdb::parse_annotations(data, Path::new("fuzz.atr")) {
        for annotation in &annotations {
            let _ = (annotation.is_beat(), annotation.symbol());
        }
    }
});
