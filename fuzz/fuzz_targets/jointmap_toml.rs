//! User joint maps (`JointMap::from_toml_str`).
#![no_main]

use fatigue_motion::jointmap::JointMap;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(map) = JointMap::from_toml_str(&text, Path::new("fuzz.toml")) {
        let _ = map.target_of("Hips");
    }
});
