//! R-peak accuracy on MIT-BIH records 100 and 105 (lead MLII) against the cardiologists' beat
//! annotations: sensitivity and positive predictivity with a 150 ms tolerance, one-to-one matching.
//! The time printed is `process` on the record, its MLII lead conditioned in 5-minute blocks.
//!
//! `cargo run --release -p fatigue-signals --example mitdb_score [DATA_DIR]`

use fatigue_signals::readers::wfdb;
use fatigue_signals::{ProcessOptions, ReadOptions, Role};
use std::path::PathBuf;

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/data/ecg/mitdb"
            ))
        });
    let mut failed = false;
    for record in ["100", "105"] {
        let hea = dir.join(format!("{record}.hea"));
        let capture = match wfdb::read(&hea, &ReadOptions::default()) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("skipping {record}: {e}");
                continue;
            }
        };
        let lead = capture
            .channels
            .iter()
            .find(|c| c.name == "MLII" && c.role == Role::Ekg)
            .expect("MLII");
        let reference: Vec<f64> = wfdb::read_annotations(&dir.join(format!("{record}.atr")))
            .expect("annotations")
            .iter()
            .filter(|a| a.is_beat())
            .map(|a| a.sample as f64 / lead.rate_hz)
            .collect();
        // The product's path: `process` on the whole record, conditioned in 5-minute blocks.
        let options = ProcessOptions {
            ekg_channel: Some("MLII".into()),
            ..ProcessOptions::default()
        };
        let started = std::time::Instant::now();
        let features = fatigue_signals::process(&capture, &options).expect("features");
        let elapsed = started.elapsed();
        let detected: Vec<f64> = features.ekg.expect("EKG features").r_peaks_s;
        let score = fatigue_signals::score::match_beats(&reference, &detected, 0.15);
        let pass = score.sensitivity() >= 0.997 && score.positive_predictivity() >= 0.997;
        failed |= !pass;
        println!(
            "record {record}: reference {} detected {} TP {} FN {} FP {}  Se {:.2}%  +P {:.2}%  ({:.1} ms)  {}",
            reference.len(),
            detected.len(),
            score.true_positives,
            score.false_negatives,
            score.false_positives,
            100.0 * score.sensitivity(),
            100.0 * score.positive_predictivity(),
            elapsed.as_secs_f64() * 1000.0,
            if pass { "PASS" } else { "FAIL (bar 99.7%)" }
        );
        if std::env::var("MITDB_VERBOSE").is_ok() {
            for (t, kind) in score.errors.iter().take(200) {
                let near = |list: &[f64]| -> String {
                    list.iter()
                        .filter(|x| (**x - t).abs() < 1.5)
                        .map(|x| format!("{:.2}", x - t))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                println!(
                    "  {kind} at {t:.3} s   ref[{}]   det[{}]",
                    near(&reference),
                    near(&detected)
                );
            }
        }
    }
    if failed {
        std::process::exit(1);
    }
}
