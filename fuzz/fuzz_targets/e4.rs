//! Empatica E4 session folders (`readers::e4::read`). The input is split at NUL bytes into
//! BVP.csv, EDA.csv, TEMP.csv, HR.csv, ACC.csv, tags.csv and IBI.csv, in that order; a file with
//! no part is absent, so the missing-file paths are reached too.
#![no_main]

mod scratch;

use fatigue_signals::readers::e4;
use fatigue_signals::ReadOptions;
use libfuzzer_sys::fuzz_target;

const FILES: [&str; 7] = [
    "BVP.csv", "EDA.csv", "TEMP.csv", "HR.csv", "ACC.csv", "tags.csv", "IBI.csv",
];

fuzz_target!(|data: &[u8]| {
    let mut parts = data.split(|&b| b == 0);
    for name in FILES {
        scratch::put(name, parts.next());
    }
    let _ = e4::read(scratch::dir(), &ReadOptions::default());
});
