//! Heart rate tracked through a spectrogram, for pulse signals that wrist motion corrupts.
//!
//! Beat-by-beat detectors lose their way when an arm swings at a rate near the pulse: peaks go
//! missing or double. The spectrum of a few seconds of pulse still holds the heart rate as its
//! strongest line most of the time, and where it does not, the heart rate of the seconds around
//! it does: so we (1) take 8 s power spectra every second (Hann window, 1 bpm bins, 40-200 bpm),
//! (2) subtract the normalised spectrum of the accelerometer when there is one (motion lines,
//! as in the spectral-subtraction step of TROIKA, Zhang et al. 2015, IEEE TBME 62(2)), and
//! (3) pick the most likely smooth path through the spectrogram by dynamic programming
//! (Viterbi), penalising the square of each second's rate change.

use crate::filters::{bandpass, decimate, sosfiltfilt};

/// Seconds of signal behind each spectrum (TROIKA and most wrist-PPG trackers use 8 s).
const WINDOW_S: f64 = 8.0;
const MIN_BPM: usize = 40;
const MAX_BPM: usize = 200;
/// Log-likelihood cost of a rate change of d bpm from one second to the next: d^2 times this.
/// At 0.1 a change beyond 8 bpm/s costs more than any spectrum can pay back (ln(1e3) = 6.9).
const CHANGE_PENALTY: f64 = 0.1;
/// Largest rate change per second the path may take.
const MAX_CHANGE_BPM: usize = 10;
/// Floor under the normalised power before the log, so an empty bin is unlikely, not impossible.
const POWER_FLOOR: f64 = 1e-3;
/// Rate the signals are brought to before the spectra: the band of interest ends at 3.3 Hz,
/// and each spectrum costs in proportion to its samples.
const ANALYSIS_RATE_HZ: f64 = 16.0;

/// A motion reference (an accelerometer axis) with its own rate and start.
pub struct Motion<'a> {
    pub samples: &'a [f64],
    pub rate_hz: f64,
    /// Start relative to the pulse signal's first sample (s).
    pub offset_s: f64,
}

/// Heart rate (bpm) for each whole second of `pulse` (second k covers the window centred near
/// k + 0.5 s, clamped inside the signal). Empty when the signal is shorter than 3 s.
pub fn track(pulse: &[f64], rate_hz: f64, motion: &[Motion]) -> Vec<f64> {
    let (pulse, pulse_rate) = to_analysis_rate(pulse, rate_hz);
    let duration_s = pulse.len() as f64 / pulse_rate;
    if duration_s < 3.0 {
        return Vec::new();
    }
    let motion: Vec<(Vec<f64>, f64, f64)> = motion
        .iter()
        .filter(|m| m.rate_hz > 2.0 * 4.0 && m.samples.len() as f64 / m.rate_hz >= 3.0)
        .map(|m| {
            // Only the pulse band of the motion matters; drop gravity and tremor.
            let band = sosfiltfilt(&bandpass(2, 0.5, 4.0, m.rate_hz), m.samples);
            let (x, r) = to_analysis_rate(&band, m.rate_hz);
            (x, r, m.offset_s)
        })
        .collect();
    let window_s = WINDOW_S.min(duration_s);
    let seconds = duration_s.floor() as usize;
    let spectra: Vec<Vec<f64>> = (0..seconds.max(1))
        .map(|k| {
            let lo_s = (k as f64 + 0.5 - window_s / 2.0).clamp(0.0, duration_s - window_s);
            let mut power = normalised(band_power(&pulse, pulse_rate, lo_s, window_s));
            let mut motion_power = vec![0.0; power.len()];
            for (x, r, offset) in &motion {
                for (m, p) in
                    motion_power
                        .iter_mut()
                        .zip(band_power(x, *r, lo_s - offset, window_s))
                {
                    *m += p;
                }
            }
            let motion_power = normalised(motion_power);
            for (p, m) in power.iter_mut().zip(&motion_power) {
                *p = (*p - m).max(0.0);
            }
            power
        })
        .collect();
    viterbi(&spectra)
        .into_iter()
        .map(|bin| (MIN_BPM + bin) as f64)
        .collect()
}

fn to_analysis_rate(signal: &[f64], rate_hz: f64) -> (Vec<f64>, f64) {
    let factor = (rate_hz / ANALYSIS_RATE_HZ).floor().max(1.0) as usize;
    (decimate(signal, factor, rate_hz), rate_hz / factor as f64)
}

/// Scaled so the largest bin is 1 (all zeros stay zeros).
fn normalised(mut power: Vec<f64>) -> Vec<f64> {
    let max = power.iter().cloned().fold(0.0, f64::max);
    if max > 0.0 {
        power.iter_mut().for_each(|p| *p /= max);
    }
    power
}

/// Power at each whole bpm from MIN_BPM to MAX_BPM of the Hann-windowed stretch starting at
/// `lo_s` (Goertzel's recurrence, one pass a bin). Zeros where the stretch is outside the signal.
fn band_power(signal: &[f64], rate_hz: f64, lo_s: f64, window_s: f64) -> Vec<f64> {
    let bins = MAX_BPM - MIN_BPM + 1;
    let lo = (lo_s * rate_hz).round().max(0.0) as usize;
    let hi = (((lo_s + window_s) * rate_hz).round().max(0.0) as usize).min(signal.len());
    if hi < lo + 16 {
        return vec![0.0; bins];
    }
    let stretch = &signal[lo..hi];
    let n = stretch.len();
    let mean = stretch.iter().sum::<f64>() / n as f64;
    let windowed: Vec<f64> = stretch
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            (v - mean) * hann
        })
        .collect();
    (MIN_BPM..=MAX_BPM)
        .map(|bpm| {
            let omega = 2.0 * std::f64::consts::PI * bpm as f64 / 60.0 / rate_hz;
            let coefficient = 2.0 * omega.cos();
            let (mut s1, mut s2) = (0.0, 0.0);
            for &x in &windowed {
                let s = x + coefficient * s1 - s2;
                s2 = s1;
                s1 = s;
            }
            s1 * s1 + s2 * s2 - coefficient * s1 * s2
        })
        .collect()
}

/// The bin path maximising the summed log power minus the change penalty.
fn viterbi(spectra: &[Vec<f64>]) -> Vec<usize> {
    let Some(first) = spectra.first() else {
        return Vec::new();
    };
    let bins = first.len();
    let emission =
        |power: &Vec<f64>| -> Vec<f64> { power.iter().map(|p| (p + POWER_FLOOR).ln()).collect() };
    let mut score = emission(first);
    let mut back: Vec<Vec<u16>> = Vec::with_capacity(spectra.len());
    for power in &spectra[1..] {
        let gain = emission(power);
        let mut next = vec![f64::NEG_INFINITY; bins];
        let mut from = vec![0u16; bins];
        for to in 0..bins {
            let lo = to.saturating_sub(MAX_CHANGE_BPM);
            let hi = (to + MAX_CHANGE_BPM).min(bins - 1);
            for (j, s) in score.iter().enumerate().take(hi + 1).skip(lo) {
                let d = to as f64 - j as f64;
                let candidate = s - CHANGE_PENALTY * d * d;
                if candidate > next[to] {
                    next[to] = candidate;
                    from[to] = j as u16;
                }
            }
            next[to] += gain[to];
        }
        score = next;
        back.push(from);
    }
    let mut state = (0..bins)
        .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        .unwrap_or(0);
    let mut path = vec![state];
    for from in back.iter().rev() {
        state = from[state] as usize;
        path.push(state);
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_pulse_not_the_arm() {
        // 60 s of pulse at 90 bpm under a stronger 120/min arm swing that the accelerometer sees.
        let rate = 64.0;
        let n = (60.0 * rate) as usize;
        let pulse: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / rate;
                (2.0 * std::f64::consts::PI * 1.5 * t).sin()
                    + 1.5 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
            })
            .collect();
        let acc: Vec<f64> = (0..n / 2)
            .map(|i| (2.0 * std::f64::consts::PI * 2.0 * i as f64 / 32.0).sin())
            .collect();
        let motion = [Motion {
            samples: &acc,
            rate_hz: 32.0,
            offset_s: 0.0,
        }];
        let with_motion = track(&pulse, rate, &motion);
        assert_eq!(with_motion.len(), 60);
        assert!(
            with_motion.iter().all(|&b| (b - 90.0).abs() <= 1.0),
            "{with_motion:?}"
        );
        // Without the accelerometer the stronger line wins: the reference is what helps.
        let blind = track(&pulse, rate, &[]);
        assert!(blind.iter().all(|&b| (b - 120.0).abs() <= 1.0), "{blind:?}");
        assert!(track(&pulse[..100], rate, &[]).is_empty());
    }

    #[test]
    fn path_is_smooth_through_a_dropout() {
        // Rate ramps 80 -> 110 bpm; 6 s of the signal are flat (sensor lifted).
        let rate = 64.0;
        let n = (90.0 * rate) as usize;
        let mut phase = 0.0;
        let pulse: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / rate;
                phase += (80.0 + 30.0 * t / 90.0) / 60.0 / rate;
                if (40.0..46.0).contains(&t) {
                    0.0
                } else {
                    (2.0 * std::f64::consts::PI * phase).sin()
                }
            })
            .collect();
        let bpm = track(&pulse, rate, &[]);
        for (k, b) in bpm.iter().enumerate() {
            let truth = 80.0 + 30.0 * (k as f64 + 0.5) / 90.0;
            assert!((b - truth).abs() <= 3.0, "second {k}: {b} vs {truth}");
        }
    }
}
