//! WFDB headers (`readers::wfdb::read`): the input is the `.hea` text; the scratch folder holds
//! small signal files `100.dat` and `105.dat` for it to point at.
#![no_main]

mod scratch;

use fatigue_signals::readers::wfdb;
use fatigue_signals::ReadOptions;
use libfuzzer_sys::fuzz_target;
use std::sync::Once;

fuzz_target!(|data: &[u8]| {
    static DATA_FILES: Once = Once::new();
    DATA_FILES.call_once(|| {
        // 600 bytes: 200 two-signal frames in format 212, 150 in format 16 (two signals).
        let signal: Vec<u8> = (0..600u32).map(|i| (i * 37 % 251) as u8).collect();
        scratch::put("100.dat", Some(&signal));
        scratch::put("105.dat", Some(&signal));
    });
    // A header naming a device or a system file would make the reader slurp it: not a parser
    // question, so such inputs are skipped.
    if data.windows(5).any(|w| w == b"/dev/" || w == b"/proc" || w == b"/sys/") {
        return;
    }
    let header = scratch::put("fuzz.hea", Some(data));
    let _ = wfdb::read(&header, &ReadOptions::default());
});
