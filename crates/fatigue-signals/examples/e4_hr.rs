//! Heart rate from the E4's BVP against the device's own HR.csv (a 10 s moving average at 1 Hz,
//! starting 10 s after the BVP): median absolute error in bpm, per session.
//!
//! Also a check on the reference itself: over the seated rest before the first protocol tag
//! (wrist still), the mean rate our pulses give (pulses counted over the time they span)
//! against HR.csv's mean over the same seconds. `benches/signals.sh` prints NeuroKit2's
//! figures for the same sessions next to these.
//!
//! `cargo run --release -p fatigue-signals --example e4_hr [E4_DIR]`

use fatigue_signals::{read_capture, score, EventKind, ProcessOptions, ReadOptions};
use std::path::PathBuf;

fn main() {
    let root = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/data/exercise/e4"
            ))
        });
    let mut failed = false;
    for session in ["AEROBIC/S01", "ANAEROBIC/S01"] {
        let dir = root.join(session);
        let capture = match read_capture(&dir, &ReadOptions::default()) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("skipping {session}: {e}");
                continue;
            }
        };
        let started = std::time::Instant::now();
        let features =
            fatigue_signals::process(&capture, &ProcessOptions::default()).expect("features");
        let elapsed = started.elapsed();
        let device = capture
            .channels
            .iter()
            .find(|c| c.name == "hr")
            .expect("HR.csv channel");
        let bvp = features.bvp.as_ref().expect("BVP features");
        let times: Vec<f64> = (0..device.samples.len())
            .map(|i| device.time_of(i))
            .collect();
        let ours = score::windowed_rate(&bvp.pulse_peaks_s, &times, 10.0);
        let mut errors: Vec<f64> = ours
            .iter()
            .zip(&device.samples)
            .filter_map(|(o, d)| o.map(|o| (o - d).abs()))
            .collect();
        errors.sort_by(|a, b| a.total_cmp(b));
        let mae = fatigue_signals::filters::median(&errors);
        let pass = mae <= 5.0;
        failed |= !pass;
        println!(
            "{session}: {} HR reports, {} pulses, median |ours - HR.csv| = {mae:.2} bpm, 90th pct {:.1} bpm ({:.0} ms)  {}",
            errors.len(),
            bvp.pulse_peaks_s.len(),
            fatigue_signals::filters::quantile(&errors, 0.9),
            elapsed.as_secs_f64() * 1000.0,
            if pass { "PASS" } else { "FAIL (bar 5 bpm)" }
        );
        if let Some(first_tag) = capture.event(EventKind::Tag) {
            let rest = (times[0], first_tag.time_s);
            let pulses: Vec<f64> = bvp
                .pulse_peaks_s
                .iter()
                .copied()
                .filter(|t| (rest.0..rest.1).contains(t))
                .collect();
            let reported: Vec<f64> = times
                .iter()
                .zip(&device.samples)
                .filter(|(t, _)| (rest.0..rest.1).contains(*t))
                .map(|(_, hr)| *hr)
                .collect();
            if let (Some(first), Some(last), false) =
                (pulses.first(), pulses.last(), reported.is_empty())
            {
                let counted = 60.0 * (pulses.len() - 1) as f64 / (last - first);
                let device_mean = reported.iter().sum::<f64>() / reported.len() as f64;
                println!(
                    "{session}: seated rest {:.0}-{:.0} s: {} pulses = {counted:.1} bpm; HR.csv mean {device_mean:.1} bpm",
                    rest.0,
                    rest.1,
                    pulses.len()
                );
            }
        }
    }
    if failed {
        std::process::exit(1);
    }
}
