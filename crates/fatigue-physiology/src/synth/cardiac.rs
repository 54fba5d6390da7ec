//! Heartbeats: their timing (kinetics plus variability), the EKG they write, and the pulse
//! they send to the finger.

use super::breathing::{Breath, BreathCursor};
use super::{Drivers, Protocol, SynthOptions};
use crate::prng::Rng;
use std::f64::consts::TAU;

#[derive(Debug, Clone, Copy)]
pub(crate) struct Beat {
    /// R-peak time, seconds.
    pub time_s: f64,
    /// Interval to the next beat, seconds.
    pub rr_s: f64,
    pub r_amplitude_uv: f64,
    /// Exertion (fraction of HR reserve) at the beat: exercise shortens systole and weakens HRV.
    pub exertion: f64,
}

impl Beat {
    /// How much the beat's slower events (P and T waves, the pulse wave) stretch in time:
    /// sqrt(RR), as McSharry et al. (2003) scale them, with RR held to 0.25-2 s.
    fn timing_stretch(&self) -> f64 {
        self.rr_s.clamp(0.25, 2.0).sqrt()
    }
}

/// Respiratory sinus arrhythmia at rest: RR swings by this fraction with each breath.
const RSA_DEPTH: f64 = 0.04;
/// Slower, random RR variability (AR(1) process), fraction of RR and its step memory.
const LF_DEPTH: f64 = 0.015;
const LF_MEMORY: f64 = 0.9;
/// R-wave height at rest, microvolts.
const R_AMPLITUDE_UV: f64 = 1000.0;

/// Phase 0..1 of the breath under way at `t`.
fn breath_phase(cursor: &mut BreathCursor, t: f64) -> f64 {
    cursor.at(t).map(|(_, p)| p).unwrap_or(0.0)
}

/// Beat times follow the kinetic heart rate; RSA (in step with breathing, fading with exertion)
/// and a slow random component give the heart-rate variability.
pub(crate) fn beats(
    options: &SynthOptions,
    drivers: &Drivers,
    breaths: &[Breath],
    protocol: &Protocol,
) -> Vec<Beat> {
    let mut rng = Rng::stream(options.seed, "beats");
    let mut cursor = BreathCursor::new(breaths);
    let mut lf = 0.0;
    let mut t = rng.range(0.1, 0.6);
    let mut out = Vec::new();
    while t < protocol.total_s + 0.5 {
        let hr = drivers.at(&drivers.hr_bpm, t);
        let exertion = drivers.at(&drivers.exertion, t);
        let phase = breath_phase(&mut cursor, t);
        lf = LF_MEMORY * lf + (1.0 - LF_MEMORY * LF_MEMORY).sqrt() * rng.normal();
        // Inspiration speeds the heart (shorter RR), expiration slows it.
        let rsa = -RSA_DEPTH * (1.0 - exertion) * (TAU * phase).sin();
        let rr = 60.0 / hr * (1.0 + rsa + LF_DEPTH * (1.0 - 0.6 * exertion) * lf);
        // The electrical axis swings with breathing, so the R wave does too (about 5 %).
        let r_amplitude_uv =
            R_AMPLITUDE_UV * (1.0 + 0.05 * (TAU * phase).cos() + 0.02 * rng.normal());
        out.push(Beat {
            time_s: t,
            rr_s: rr,
            r_amplitude_uv,
            exertion,
        });
        t += rr;
    }
    out
}

/// One Gaussian wave of the P-QRS-T complex: offset from the R peak, height and width (s, uV).
struct Wave {
    offset_s: f64,
    amplitude_uv: f64,
    width_s: f64,
}

/// The P, Q, R, S and T waves of a beat, after McSharry et al. (2003, IEEE TBME 50: 289),
/// who build the EKG from Gaussians and stretch the P and T timings by sqrt(RR).
fn waves(beat: &Beat) -> [Wave; 5] {
    let stretch = beat.timing_stretch();
    let r = beat.r_amplitude_uv;
    [
        Wave {
            offset_s: -0.20 * stretch,
            amplitude_uv: 0.12 * r,
            width_s: 0.025,
        },
        Wave {
            offset_s: -0.025,
            amplitude_uv: -0.12 * r,
            width_s: 0.010,
        },
        Wave {
            offset_s: 0.0,
            amplitude_uv: r,
            width_s: 0.010,
        },
        Wave {
            offset_s: 0.028,
            amplitude_uv: -0.20 * r,
            width_s: 0.012,
        },
        Wave {
            offset_s: 0.30 * stretch,
            amplitude_uv: 0.28 * r,
            width_s: 0.055 * stretch,
        },
    ]
}

/// Adds a Gaussian bump centred at `centre_s` to `signal` (only within 4 widths of it).
fn add_gaussian(signal: &mut [f64], rate: f64, centre_s: f64, amplitude: f64, width_s: f64) {
    let reach = 4.0 * width_s;
    let first = ((centre_s - reach) * rate).floor().max(0.0) as usize;
    let last = (((centre_s + reach) * rate).ceil().max(0.0) as usize).min(signal.len());
    let inv = 1.0 / (2.0 * width_s * width_s);
    for (i, s) in signal.iter_mut().enumerate().take(last).skip(first) {
        let d = i as f64 / rate - centre_s;
        *s += amplitude * (-d * d * inv).exp();
    }
}

/// Broadband noise with most of its power below `corner_hz` (white noise through one pole).
struct LowPassNoise {
    alpha: f64,
    state: f64,
    gain: f64,
}

impl LowPassNoise {
    fn new(corner_hz: f64, rate: f64) -> LowPassNoise {
        let alpha = 1.0 - (-TAU * corner_hz / rate).exp();
        // Keeps the output's standard deviation at 1 for unit white input.
        let gain = ((2.0 - alpha) / alpha).sqrt();
        LowPassNoise {
            alpha,
            state: 0.0,
            gain,
        }
    }
    fn next(&mut self, white: f64) -> f64 {
        self.state += self.alpha * (white - self.state);
        self.state * self.gain
    }
}

/// The EKG, microvolts: P-QRS-T per beat, respiratory baseline wander, and, scaled by
/// `noise`, sensor noise, 50 Hz mains, muscle noise and electrode motion during exercise.
pub(crate) fn ekg(
    options: &SynthOptions,
    beats: &[Beat],
    breaths: &[Breath],
    drivers: &Drivers,
    protocol: &Protocol,
    n: usize,
) -> Vec<f64> {
    let rate = options.rate_hz;
    let mut signal = vec![0.0; n];
    for beat in beats {
        for w in waves(beat) {
            add_gaussian(
                &mut signal,
                rate,
                beat.time_s + w.offset_s,
                w.amplitude_uv,
                w.width_s,
            );
        }
    }
    let mut rng = Rng::stream(options.seed, "ekg noise");
    let mut cursor = BreathCursor::new(breaths);
    let mut muscle = LowPassNoise::new(150.0, rate);
    let mut motion = LowPassNoise::new(3.0, rate);
    let mains_phase = rng.range(0.0, TAU);
    let noise = options.noise;
    for (i, s) in signal.iter_mut().enumerate() {
        let t = i as f64 / rate;
        let load = drivers.at(&drivers.load, t);
        let wander = 40.0 * (TAU * breath_phase(&mut cursor, t)).sin();
        let exercise_artifacts = if load > 0.0 {
            let cadence = (TAU * protocol.cadence_hz * t).sin();
            150.0 * cadence + 60.0 * motion.next(rng.normal()) + 25.0 * muscle.next(rng.normal())
        } else {
            0.0
        };
        *s += wander
            + noise
                * (15.0 * rng.normal()
                    + 40.0 * (TAU * 50.0 * t + mains_phase).sin()
                    + exercise_artifacts);
    }
    signal
}

/// The finger photoplethysmogram (au) and the true pulse amplitude on the control grid.
/// Each pulse is a systolic wave and a smaller dicrotic wave, arriving one pulse-arrival time
/// after its R peak; the amplitude grows with skin vasodilation.
pub(crate) fn bvp(
    options: &SynthOptions,
    beats: &[Beat],
    breaths: &[Breath],
    drivers: &Drivers,
    protocol: &Protocol,
    n: usize,
) -> (Vec<f64>, Vec<f64>) {
    let rate = options.rate_hz;
    let amplitude_at = |vasodilation: f64| 1.0 + 1.5 * vasodilation;
    let mut signal = vec![0.0; n];
    for beat in beats {
        let vaso = drivers.at(&drivers.vasodilation, beat.time_s);
        // Pulse arrival time shortens as blood pressure rises with exertion.
        let foot = beat.time_s + 0.22 - 0.06 * beat.exertion;
        let s = beat.timing_stretch();
        let a = amplitude_at(vaso);
        add_gaussian(&mut signal, rate, foot + 0.15 * s, a, 0.055 * s);
        add_gaussian(&mut signal, rate, foot + 0.38 * s, 0.35 * a, 0.08 * s);
    }
    let mut rng = Rng::stream(options.seed, "bvp noise");
    let mut cursor = BreathCursor::new(breaths);
    let mut motion = LowPassNoise::new(2.0, rate);
    for (i, s) in signal.iter_mut().enumerate() {
        let t = i as f64 / rate;
        let load = drivers.at(&drivers.load, t);
        let breathing = 0.08 * (TAU * breath_phase(&mut cursor, t)).sin();
        let artifacts = if load > 0.0 {
            0.2 * (TAU * protocol.cadence_hz * t).sin() + 0.1 * motion.next(rng.normal())
        } else {
            0.0
        };
        *s += breathing + options.noise * (0.02 * rng.normal() + artifacts);
    }
    let truth = drivers
        .vasodilation
        .iter()
        .map(|&v| amplitude_at(v))
        .collect();
    (signal, truth)
}
