//! The bar of issue 4: signal processing recovers the synthetic truth, and the 24 fps
//! parameters of a synthetic capture show exercise.

use fatigue_physiology::evaluation::{phase_means, round_trip, session_phases};
use fatigue_physiology::synth::SynthOptions;
use fatigue_physiology::{compute, Model, ParamOptions, Provenance};

#[test]
fn process_recovers_beats_heart_rate_and_breath_rate_from_a_noisy_synth_capture() {
    let options = SynthOptions {
        seed: 7,
        noise: 0.3,
        ..SynthOptions::default()
    };
    let (r, features) = round_trip(&options).expect("process() on a synth capture");
    eprintln!("{r:#?}");
    assert!(r.true_beats > 300);
    assert!(
        r.sensitivity >= 0.999,
        "R-peak sensitivity {:.4} (errors {:?})",
        r.sensitivity,
        r.first_errors
    );
    assert!(
        r.positive_predictivity >= 0.999,
        "R-peak +P {:.4} (errors {:?})",
        r.positive_predictivity,
        r.first_errors
    );
    assert!(
        (r.median_hr_detected_bpm - r.median_hr_truth_bpm).abs() <= 1.0,
        "median HR {r:?}"
    );
    assert!(
        (r.median_breath_rate_detected_bpm - r.median_breath_rate_truth_bpm).abs() <= 1.0,
        "breath rate {r:?}"
    );

    // The same features through the physiology: everything measured, exercise visible.
    let params = compute(
        &features,
        &options.profile,
        &ParamOptions::covering(&features, 24.0, Model::Data),
    )
    .unwrap();
    assert!(
        params
            .provenance
            .iter()
            .all(|(_, p)| *p == Provenance::Measured),
        "{:?}",
        params.provenance
    );
    assert!(params.warnings.is_empty(), "{:?}", params.warnings);
    let phases = session_phases(
        features.exercise_s.expect("synth has exercise events"),
        features.duration_s,
    );
    let rest = phase_means(&params, &phases[0]);
    let late = phase_means(&params, &phases[3]);
    assert!(late.heart_rate_bpm > rest.heart_rate_bpm + 40.0);
    assert!(late.resp_rate_bpm > rest.resp_rate_bpm + 6.0);
    assert!(late.flush > rest.flush + 0.2 && late.exertion > 0.4);
    // Sweating starts 1.5-3 min into the 2 min exercise, so the skin wets in the cool-down.
    let recovery = phase_means(&params, &phases[4]);
    assert!(
        recovery.active_glands > rest.active_glands + 10.0 && recovery.sweat > rest.sweat + 0.01,
        "{recovery:?}"
    );
}

#[test]
fn a_190_bpm_stretch_of_a_synth_capture_shows_every_detected_beat_at_24_fps() {
    use fatigue_physiology::{Fitness, Profile, Sex};
    // A 20-year-old athlete at full effort: HRmax = 208 - 0.7 * 20 = 194 bpm.
    let profile = Profile {
        age_years: 20.0,
        fitness: Some(Fitness::Athlete),
        ..Profile::default_for(Sex::Male)
    };
    let options = SynthOptions {
        profile,
        intensity: 1.0,
        idle_s: 10.0,
        duration_s: 200.0,
        cooldown_s: 10.0,
        noise: 0.3,
        seed: 11,
        ..SynthOptions::default()
    };
    let (capture, truth) = fatigue_physiology::synth::synthesize(&options);
    let features =
        fatigue_signals::process(&capture, &fatigue_signals::ProcessOptions::default()).unwrap();
    let beats = &features.ekg.as_ref().unwrap().r_peaks_s;
    // The last 40 s of exercise run at 190 bpm or more.
    let (from, to) = (170.0, 210.0);
    let in_stretch: Vec<f64> = beats
        .iter()
        .copied()
        .filter(|t| (from..to).contains(t))
        .collect();
    let hr =
        60.0 * (in_stretch.len() - 1) as f64 / (in_stretch[in_stretch.len() - 1] - in_stretch[0]);
    assert!(hr >= 188.0, "stretch runs at {hr:.1} bpm");
    assert!(
        (in_stretch.len() as i64
            - truth
                .r_peaks_s
                .iter()
                .filter(|t| (from..to).contains(*t))
                .count() as i64)
            .abs()
            <= 1
    );
    // Frames from mid-diastole after the first beat to mid-diastole after the last.
    let start_s = in_stretch[0] + 0.25;
    let end_s = in_stretch[in_stretch.len() - 1] + 0.25;
    let frame_options = ParamOptions {
        fps: 24.0,
        start_s,
        frame_count: ((end_s - start_s) * 24.0) as usize,
        model: Model::Data,
    };
    let params = compute(&features, &options.profile, &frame_options).unwrap();
    let v = &params.heart_volume_ml;
    let minima = (1..v.len() - 1)
        .filter(|&i| v[i] < v[i - 1] && v[i] <= v[i + 1])
        .count();
    eprintln!("190+ bpm stretch: {} beats after the first, {} heart-volume minima at 24 fps ({hr:.1} bpm)", in_stretch.len() - 1, minima);
    assert_eq!(minima, in_stretch.len() - 1);
}

#[test]
fn synth_capture_survives_the_project_csv_format() {
    use fatigue_signals::{EventKind, ReadOptions, Role};
    let options = SynthOptions {
        idle_s: 10.0,
        duration_s: 30.0,
        cooldown_s: 10.0,
        noise: 0.3,
        seed: 5,
        ..SynthOptions::default()
    };
    let (capture, truth) = fatigue_physiology::synth::synthesize(&options);
    let path = std::env::temp_dir().join(format!(
        "fatigue-physiology-synth-{}.csv",
        std::process::id()
    ));
    fatigue_signals::csv_format::write_capture(&capture, &path).unwrap();
    let back = fatigue_signals::read_capture(&path, &ReadOptions::default());
    let _ = std::fs::remove_file(&path);
    let back = back.unwrap();
    for role in [
        Role::Ekg,
        Role::Bvp,
        Role::Gsr,
        Role::Resp,
        Role::Temp,
        Role::Ttl,
    ] {
        let (a, b) = (
            capture.channel(role).unwrap(),
            back.channel(role)
                .unwrap_or_else(|| panic!("{role:?} lost")),
        );
        assert_eq!(a.samples.len(), b.samples.len(), "{role:?}");
        assert!((a.rate_hz - b.rate_hz).abs() < 1e-9);
    }
    for kind in [EventKind::ExerciseStart, EventKind::ExerciseEnd] {
        let (a, b) = (
            capture.event(kind).unwrap().time_s,
            back.event(kind)
                .unwrap_or_else(|| panic!("{kind:?} lost"))
                .time_s,
        );
        assert!((a - b).abs() < 1e-3, "{kind:?}: {a} vs {b}");
    }
    let features =
        fatigue_signals::process(&back, &fatigue_signals::ProcessOptions::default()).unwrap();
    let detected = features.ekg.unwrap().r_peaks_s;
    let inner = |v: &[f64]| v.iter().filter(|t| **t > 0.5 && **t < 49.5).count();
    assert_eq!(inner(&detected), inner(&truth.r_peaks_s));
    assert!((features.mocap_start_s.unwrap() - truth.mocap_start_s).abs() < 0.01);
}

#[test]
fn without_its_ekg_a_synth_capture_gets_its_heart_from_the_bvp() {
    let options = SynthOptions {
        seed: 3,
        noise: 0.3,
        ..SynthOptions::default()
    };
    let (mut capture, truth) = fatigue_physiology::synth::synthesize(&options);
    capture
        .channels
        .retain(|c| c.role != fatigue_signals::Role::Ekg);
    let features =
        fatigue_signals::process(&capture, &fatigue_signals::ProcessOptions::default()).unwrap();
    let params = compute(
        &features,
        &options.profile,
        &ParamOptions::covering(&features, 24.0, Model::Data),
    )
    .unwrap();
    assert_eq!(
        params.provenance_of("heart_volume_ml"),
        Some(Provenance::Estimated)
    );
    assert!(params
        .warnings
        .iter()
        .any(|w| w.starts_with("heart_volume_ml:") && w.contains("BVP")));
    // Heart rate in the last 20 s of exercise: BVP-based vs the true beats.
    let true_hr = 60.0
        * (truth
            .r_peaks_s
            .iter()
            .filter(|t| (130.0..150.0).contains(*t))
            .count() as f64)
        / 20.0;
    let frames: Vec<usize> = (0..params.frame_count())
        .filter(|&k| (130.0..150.0).contains(&params.time_of(k)))
        .collect();
    let hr = frames
        .iter()
        .map(|&k| params.heart_rate_bpm[k] as f64)
        .sum::<f64>()
        / frames.len() as f64;
    assert!(
        (hr - true_hr).abs() < 5.0,
        "BVP heart rate {hr:.1} vs truth {true_hr:.1}"
    );
}
