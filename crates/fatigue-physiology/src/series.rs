//! Small numeric helpers over time series: interpolation, medians, smoothing.

/// Linear interpolation of irregular samples (times ascending) at `t`; holds the end values
/// outside the sampled span. Empty input, or a non-finite result (a NaN gap), gives `None`.
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    let n = times.len().min(values.len());
    if n == 0 {
        return None;
    }
    if t <= times[0] {
        return finite(values[0]);
    }
    if t >= times[n - 1] {
        return finite(values[n - 1]);
    }
    // First index with times[i] > t; the bracket is [i - 1, i].
    let i = times[..n].partition_point(|&x| x <= t);
    let (t0, t1) = (times[i - 1], times[i]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    finite(values[i - 1] + w * (values[i] - values[i - 1]))
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Value of a uniformly sampled series at time `t` (linear interpolation, held at the ends);
/// `None` for an empty series, a bad rate or a non-finite result.
pub fn sample_uniform(samples: &[f64], start_s: f64, rate_hz: f64, t: f64) -> Option<f64> {
    if samples.is_empty() || !is_positive(rate_hz) {
        return None;
    }
    let x = (t - start_s) * rate_hz;
    if x <= 0.0 {
        return finite(samples[0]);
    }
    let last = samples.len() - 1;
    if x >= last as f64 {
        return finite(samples[last]);
    }
    let i = x.floor() as usize;
    let w = x - i as f64;
    finite(samples[i] + w * (samples[i + 1] - samples[i]))
}

/// Median of the finite values (mean of the middle two for an even count); `None` when empty.
pub fn median(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let v = sorted_finite(values)?;
    let mid = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[mid]
    } else {
        0.5 * (v[mid - 1] + v[mid])
    })
}

/// The q-quantile (0..1, nearest rank on the sorted finite values).
pub fn percentile(values: impl IntoIterator<Item = f64>, q: f64) -> Option<f64> {
    let v = sorted_finite(values)?;
    let rank = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    Some(v[rank])
}

/// The finite values in ascending order; `None` when there are none.
fn sorted_finite(values: impl IntoIterator<Item = f64>) -> Option<Vec<f64>> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v)
}

/// Zero-phase first-order low-pass (a forward then a backward exponential pass) of a series
/// sampled every `dt_s`: smooths on time constant `tau_s` without shifting events in time.
pub fn smooth_zero_phase(values: &mut [f64], dt_s: f64, tau_s: f64) {
    if values.is_empty() || !is_positive(tau_s) {
        return;
    }
    let alpha = 1.0 - (-dt_s / tau_s).exp();
    let mut y = values[0];
    for v in values.iter_mut() {
        y += alpha * (*v - y);
        *v = y;
    }
    let mut y = *values.last().unwrap_or(&0.0);
    for v in values.iter_mut().rev() {
        y += alpha * (*v - y);
        *v = y;
    }
}

/// Running median over `2 * half + 1` neighbours: removes isolated outliers (a missed or extra
/// beat) while keeping steps.
pub fn running_median(values: &[f64], half: usize) -> Vec<f64> {
    (0..values.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(values.len());
            median(values[lo..hi].iter().copied()).unwrap_or(values[i])
        })
        .collect()
}

/// A finite number above zero (false for NaN, which a plain `> 0.0` test would let through when negated).
pub fn is_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

pub fn clamp01(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

/// Smooth 0..1 ramp between `edge0` and `edge1` (cubic Hermite).
pub fn smoothstep(edge0: f64, edge1: f64, x: f64) -> f64 {
    let t = clamp01((x - edge0) / (edge1 - edge0));
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_brackets_and_holds_ends() {
        let t = [0.0, 1.0, 3.0];
        let v = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&t, &v, 2.0), Some(20.0));
        assert_eq!(interpolate(&t, &v, -5.0), Some(0.0));
        assert_eq!(interpolate(&t, &v, 9.0), Some(30.0));
        assert_eq!(sample_uniform(&[0.0, 2.0, 4.0], 1.0, 2.0, 1.75), Some(3.0));
    }

    #[test]
    fn zero_phase_smoothing_keeps_a_symmetric_bump_centred() {
        let mut v: Vec<f64> = (0..201)
            .map(|i| if (95..=105).contains(&i) { 1.0 } else { 0.0 })
            .collect();
        smooth_zero_phase(&mut v, 0.1, 1.0);
        let peak = v
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert!((peak as i64 - 100).abs() <= 1, "peak at {peak}");
    }

    #[test]
    fn running_median_removes_an_outlier() {
        let v = [60.0, 61.0, 120.0, 62.0, 61.0];
        assert_eq!(running_median(&v, 1)[2], 62.0);
    }
}
