//! The synthetic capture: deterministic, fast, and physiologically shaped.

use fatigue_physiology::synth::{synthesize, Exercise, SynthOptions, Truth};
use fatigue_physiology::{Fitness, Profile, Sex};
use fatigue_signals::{Capture, EventKind, Role};

fn mean_between(truth: &Truth, curve: &[f64], from_s: f64, to_s: f64) -> f64 {
    let rate = truth.curves.rate_hz;
    let (a, b) = (
        (from_s * rate) as usize,
        ((to_s * rate) as usize).min(curve.len()),
    );
    curve[a..b].iter().sum::<f64>() / (b - a) as f64
}

fn short_options() -> SynthOptions {
    SynthOptions {
        idle_s: 20.0,
        duration_s: 60.0,
        cooldown_s: 20.0,
        rate_hz: 512.0,
        ..SynthOptions::default()
    }
}

#[test]
fn same_seed_same_capture_and_another_seed_differs() {
    let options = SynthOptions {
        noise: 0.5,
        seed: 42,
        ..short_options()
    };
    let (a, ta) = synthesize(&options);
    let (b, tb) = synthesize(&options);
    assert_eq!(ta.r_peaks_s, tb.r_peaks_s);
    for (ca, cb) in a.channels.iter().zip(&b.channels) {
        assert_eq!(ca.samples, cb.samples, "channel {}", ca.name);
    }
    let (_, tc) = synthesize(&SynthOptions {
        seed: 43,
        ..options.clone()
    });
    assert_ne!(ta.r_peaks_s, tc.r_peaks_s);
}

#[test]
fn noise_never_moves_a_beat_or_a_breath() {
    let (_, clean) = synthesize(&SynthOptions {
        noise: 0.0,
        ..short_options()
    });
    let (_, noisy) = synthesize(&SynthOptions {
        noise: 1.0,
        ..short_options()
    });
    assert_eq!(clean.r_peaks_s, noisy.r_peaks_s);
    assert_eq!(clean.breath_onsets_s, noisy.breath_onsets_s);
}

#[test]
fn capture_has_the_six_channels_events_and_ttl_edge() {
    let (capture, truth): (Capture, Truth) = synthesize(&short_options());
    for (role, unit) in [
        (Role::Ekg, "uV"),
        (Role::Bvp, "au"),
        (Role::Gsr, "uS"),
        (Role::Resp, "au"),
        (Role::Temp, "degC"),
        (Role::Ttl, "V"),
    ] {
        let c = capture
            .channel(role)
            .unwrap_or_else(|| panic!("missing {role:?}"));
        assert_eq!(c.unit, unit);
        assert_eq!(c.samples.len(), (100.0 * 512.0) as usize);
    }
    assert_eq!(
        capture.event(EventKind::ExerciseStart).unwrap().time_s,
        20.0
    );
    assert_eq!(capture.event(EventKind::ExerciseEnd).unwrap().time_s, 80.0);
    let ttl = capture.channel(Role::Ttl).unwrap();
    let edge = ttl.samples.iter().position(|&v| v > 2.5).unwrap() as f64 / ttl.rate_hz;
    assert!((edge - truth.mocap_start_s).abs() <= 1.0 / ttl.rate_hz && truth.mocap_start_s == 1.0);
}

#[test]
fn heart_rate_follows_first_order_kinetics_towards_hrmax() {
    let options = SynthOptions::default();
    let (_, truth) = synthesize(&options);
    let p = &options.profile;
    let rest = p.resting_hr_bpm();
    let target = rest + 0.7 * (p.hr_max_bpm() - rest);
    // One time constant into the exercise, HR has covered 1 - 1/e of the way (tau = 56 s, active).
    let at = |t: f64| truth.curves.hr_bpm[(t * truth.curves.rate_hz) as usize];
    let covered = (at(30.0 + 56.0) - rest) / (target - rest);
    assert!(
        (covered - (1.0 - (-1.0f64).exp())).abs() < 0.02,
        "covered {covered}"
    );
    // Beats agree with the curve: median RR-derived HR in the last 10 s of exercise.
    let beats_hr: Vec<f64> = truth
        .r_peaks_s
        .windows(2)
        .filter(|w| w[0] > 140.0 && w[0] < 150.0)
        .map(|w| 60.0 / (w[1] - w[0]))
        .collect();
    let mean = beats_hr.iter().sum::<f64>() / beats_hr.len() as f64;
    assert!(
        (mean - at(145.0)).abs() < 3.0,
        "beats {mean} vs curve {}",
        at(145.0)
    );
    // The unfit get there more slowly (tau 70 s).
    let unfit = Profile {
        fitness: Some(Fitness::Sedentary),
        ..Profile::default_for(Sex::Male)
    };
    let unfit_rest = unfit.resting_hr_bpm();
    let unfit_target = unfit_rest + 0.7 * (unfit.hr_max_bpm() - unfit_rest);
    let (_, slow) = synthesize(&SynthOptions {
        profile: unfit,
        ..options
    });
    let slow_covered = (slow.curves.hr_bpm[(86.0 * slow.curves.rate_hz) as usize] - unfit_rest)
        / (unfit_target - unfit_rest);
    assert!(
        slow_covered < covered - 0.05,
        "unfit {slow_covered} vs active {covered}"
    );
}

#[test]
fn exercise_raises_breathing_sweat_and_pulse_and_dips_temperature() {
    let (_, truth) = synthesize(&SynthOptions {
        exercise: Exercise::Stairs,
        ..SynthOptions::default()
    });
    let c = &truth.curves;
    let (rest, late) = ((5.0, 28.0), (120.0, 150.0));
    let m = |curve: &[f64], span: (f64, f64)| mean_between(&truth, curve, span.0, span.1);
    assert!(m(&c.resp_rate_bpm, late) > m(&c.resp_rate_bpm, rest) + 5.0);
    assert!(m(&c.tidal_volume_l, late) > 2.0 * m(&c.tidal_volume_l, rest));
    assert!(m(&c.bvp_amplitude, late) > 1.5 * m(&c.bvp_amplitude, rest));
    assert!(m(&c.skin_temp_c, late) < m(&c.skin_temp_c, rest) - 0.3);
    let onset_into_exercise = truth.sweat_onset_s - truth.exercise_start_s;
    assert!(
        (90.0..=180.0).contains(&onset_into_exercise),
        "sweat onset {onset_into_exercise} s into exercise"
    );
    assert!(m(&c.gsr_tonic_us, (175.0, 185.0)) > m(&c.gsr_tonic_us, rest) + 1.0);
    assert!(!truth.scr_onsets_s.is_empty());
    // Temperature recovers towards rest in the cool-down.
    assert!(m(&c.skin_temp_c, (205.0, 210.0)) > m(&c.skin_temp_c, (145.0, 150.0)));
}

#[test]
fn out_of_range_options_are_reported_and_clamped() {
    let bad = SynthOptions {
        intensity: 1.5,
        ..short_options()
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("intensity = 1.5"), "{e}");
    let (capture, _) = synthesize(&SynthOptions {
        duration_s: f64::NAN,
        idle_s: -3.0,
        cooldown_s: 10.0,
        ..short_options()
    });
    assert_eq!(capture.channel(Role::Ekg).unwrap().samples.len(), 10 * 512);
}

#[test]
fn full_capture_is_quick_to_make() {
    // 210 s at 2048 Hz; the release bar is well under a second, debug gets more room.
    let start = std::time::Instant::now();
    let (capture, truth) = synthesize(&SynthOptions {
        noise: 0.3,
        ..SynthOptions::default()
    });
    let elapsed = start.elapsed().as_secs_f64();
    eprintln!("synthesize 210 s x 2048 Hz: {elapsed:.3} s");
    assert_eq!(
        capture.channel(Role::Ekg).unwrap().samples.len(),
        210 * 2048
    );
    assert!(truth.r_peaks_s.len() > 250);
    assert!(elapsed < 10.0);
}

#[test]
fn exercise_and_model_names_parse_as_the_cli_spells_them() {
    assert_eq!("squats".parse::<Exercise>().unwrap(), Exercise::Squats);
    assert_eq!(
        "jumping-jacks".parse::<Exercise>().unwrap(),
        Exercise::JumpingJacks
    );
    assert!("yoga"
        .parse::<Exercise>()
        .unwrap_err()
        .to_string()
        .contains("jumping-jacks, squats, stairs"));
    assert_eq!(
        "sine".parse::<fatigue_physiology::Model>().unwrap(),
        fatigue_physiology::Model::Sine
    );
    let json = serde_json::to_string(&SynthOptions::default()).unwrap();
    assert!(json.contains("\"jumping-jacks\""), "{json}");
}

#[test]
fn clean_ekg_has_its_r_peaks_at_the_true_times_with_p_and_t_waves_around_them() {
    let (capture, truth) = synthesize(&SynthOptions {
        noise: 0.0,
        ..short_options()
    });
    let ekg = capture.channel(Role::Ekg).unwrap();
    let rate = ekg.rate_hz;
    let at = |t: f64| ekg.samples[(t * rate).round() as usize];
    for (i, (&r, &amplitude)) in truth
        .r_peaks_s
        .iter()
        .zip(&truth.qrs_amplitude_uv)
        .enumerate()
        .skip(1)
        .take(15)
    {
        // The largest sample within 50 ms of the true R peak is the R peak itself.
        let (lo, hi) = (((r - 0.05) * rate) as usize, ((r + 0.05) * rate) as usize);
        let argmax = (lo..hi)
            .max_by(|&a, &b| ekg.samples[a].total_cmp(&ekg.samples[b]))
            .unwrap();
        assert!(
            (argmax as f64 / rate - r).abs() <= 1.5 / rate,
            "beat {i}: R at {} not {r}",
            argmax as f64 / rate
        );
        // Height: the R wave plus at most the respiratory wander (40 uV) and neighbouring waves.
        assert!(
            (at(r) - amplitude).abs() < 80.0,
            "beat {i}: R height {} vs {amplitude}",
            at(r)
        );
        // At rest, a T wave of a quarter of R about 0.3 s after it, and a P wave 0.2 s before.
        let rr = truth.r_peaks_s[i + 1] - r;
        let baseline = at(r - 0.45 * rr.sqrt());
        assert!(
            at(r + 0.30 * rr.sqrt()) - baseline > 0.15 * amplitude,
            "beat {i}: no T wave"
        );
        assert!(
            at(r - 0.20 * rr.sqrt()) - baseline > 0.06 * amplitude,
            "beat {i}: no P wave"
        );
    }
}
