//! C3D bytes: `parse_c3d` must return Ok or Err, never panic, on any input.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fatigue_motion::c3d::parse_c3d(data, Path::new("fuzz.c3d"));
});
