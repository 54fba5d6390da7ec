//! Synthetic capture -> signal processing -> scores against the truth, then per-phase means of
//! the frame parameters.
//! `cargo run --release -p fatigue-physiology --example roundtrip [seed] [noise] [exercise]`

use fatigue_physiology::evaluation::{phase_means, round_trip, session_phases};
use fatigue_physiology::synth::{Exercise, SynthOptions};
use fatigue_physiology::{compute, Model, ParamOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let seed = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let noise = args.next().and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let exercise = match args.next().map(|s| s.parse::<Exercise>()) {
        None => Exercise::JumpingJacks,
        Some(Ok(e)) => e,
        Some(Err(e)) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let options = SynthOptions {
        seed,
        noise,
        exercise,
        ..SynthOptions::default()
    };
    let (r, features) = match round_trip(&options) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("round trip failed: {e}");
            std::process::exit(1);
        }
    };
    println!("synth seed {seed}, noise {noise}: 30 s idle, 120 s {exercise:?} at 0.7, 60 s cool-down, 2048 Hz");
    println!("process(): {:.3} s", r.process_seconds);
    println!(
        "R peaks: truth {} detected {}  TP {} FN {} FP {}  sensitivity {:.4}%  +P {:.4}%",
        r.true_beats,
        r.detected_beats,
        r.true_positives,
        r.false_negatives,
        r.false_positives,
        100.0 * r.sensitivity,
        100.0 * r.positive_predictivity
    );
    if !r.first_errors.is_empty() {
        println!("  first errors: {:?}", r.first_errors);
    }
    println!(
        "median HR: truth {:.2} detected {:.2} bpm",
        r.median_hr_truth_bpm, r.median_hr_detected_bpm
    );
    println!(
        "breaths: truth {} detected {}  onsets within 0.5 s: sensitivity {:.1}% +P {:.1}%  median rate truth {:.2} detected {:.2} /min",
        r.true_breaths, r.detected_breaths, 100.0 * r.breath_sensitivity, 100.0 * r.breath_positive_predictivity,
        r.median_breath_rate_truth_bpm, r.median_breath_rate_detected_bpm
    );
    if !r.first_breath_errors.is_empty() {
        println!("  breath errors: {:?}", r.first_breath_errors);
    }
    let params = match compute(
        &features,
        &options.profile,
        &ParamOptions::covering(&features, 24.0, Model::Data),
    ) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("compute failed: {e}");
            std::process::exit(1);
        }
    };
    for w in &params.warnings {
        println!("warning: {w}");
    }
    let span = features.exercise_s.unwrap_or((30.0, 150.0));
    println!(
        "{:<14} {:>6} {:>6} {:>7} {:>6} {:>6} {:>6} {:>7}",
        "phase", "flush", "sweat", "glands", "HR", "resp", "exert", "temp"
    );
    for phase in session_phases(span, features.duration_s) {
        let m = phase_means(&params, &phase);
        println!(
            "{:<14} {:>6.3} {:>6.3} {:>7.1} {:>6.1} {:>6.1} {:>6.3} {:>7.2}",
            m.phase.name,
            m.flush,
            m.sweat,
            m.active_glands,
            m.heart_rate_bpm,
            m.resp_rate_bpm,
            m.exertion,
            m.skin_temp_c
        );
    }
}
