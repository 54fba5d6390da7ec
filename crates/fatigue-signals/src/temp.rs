//! Skin temperature: smoothed level, resting baseline, change from baseline.

use crate::features::TempFeatures;
use crate::filters::{self, butterworth, decimate, sosfiltfilt, Pass};

const WORK_RATE_HZ: f64 = 4.0;

/// The integer factor `clean` decimates a recording at `rate_hz` by (1: none).
pub fn decimation_factor(rate_hz: f64) -> usize {
    (rate_hz / WORK_RATE_HZ).floor().max(1.0) as usize
}

/// Decimate to about 4 Hz and low-pass at 0.1 Hz (Butterworth 2, zero-phase): skin temperature
/// moves over tens of seconds; faster wiggles are sensor noise.
pub fn clean(signal: &[f64], rate_hz: f64) -> (Vec<f64>, f64) {
    let factor = decimation_factor(rate_hz);
    let reduced = decimate(signal, factor, rate_hz);
    let rate = rate_hz / factor as f64;
    let smoothed = if rate > 0.4 {
        sosfiltfilt(&butterworth(2, 0.1, rate, Pass::Low), &reduced)
    } else {
        reduced
    };
    (smoothed, rate)
}

/// Resting baseline: the median of the smoothed level before exercise starts when at least 5 s
/// of idle precede it, else the median of the first `default_s` seconds.
pub fn baseline(
    smoothed: &[f64],
    rate_hz: f64,
    start_s: f64,
    exercise_start_s: Option<f64>,
    default_s: f64,
) -> f64 {
    let idle_end = match exercise_start_s {
        Some(t) if t - start_s >= 5.0 => t - start_s,
        _ => default_s,
    };
    let count = ((idle_end * rate_hz) as usize).clamp(1, smoothed.len().max(1));
    filters::median(&smoothed[..count.min(smoothed.len())])
}

/// All temperature features for a repaired channel in deg C.
pub fn process(
    samples: &[f64],
    rate_hz: f64,
    start_s: f64,
    exercise_start_s: Option<f64>,
    default_s: f64,
) -> TempFeatures {
    let (smoothed, rate) = clean(samples, rate_hz);
    let base = baseline(&smoothed, rate, start_s, exercise_start_s, default_s);
    TempFeatures {
        rate_hz: rate,
        start_s,
        change_c: smoothed.iter().map(|v| v - base).collect(),
        smoothed_c: smoothed,
        baseline_c: base,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_is_the_idle_level() {
        let rate = 4.0;
        // 60 s at 34 C, then a fall to 32 C during exercise.
        let x: Vec<f64> = (0..(rate * 300.0) as usize)
            .map(|i| {
                let t = i as f64 / rate;
                if t < 60.0 {
                    34.0
                } else {
                    34.0 - 2.0 * (1.0 - (-(t - 60.0) / 40.0).exp())
                }
            })
            .collect();
        let f = process(&x, rate, 0.0, Some(60.0), 30.0);
        assert!((f.baseline_c - 34.0).abs() < 0.01);
        assert!((f.change_c.last().unwrap() + 2.0).abs() < 0.05);
        let g = process(&x, rate, 0.0, None, 30.0);
        assert!((g.baseline_c - 34.0).abs() < 0.01);
    }
}
