//! Sensor dropouts and rails: find non-finite and clipped stretches, interpolate across them and
//! say so; refuse a channel that is flat or has nothing usable left.

use std::borrow::Cow;

use crate::capture::Channel;

/// A channel's samples made safe for filtering, with a warning per repaired stretch. A clean
/// channel is borrowed as it is: an hour at 2048 Hz is 59 MB a copy.
#[derive(Debug, Clone)]
pub struct Repaired<'a> {
    pub samples: Cow<'a, [f64]>,
    pub warnings: Vec<String>,
}

/// Why a channel cannot be conditioned at all.
#[derive(Debug, Clone, PartialEq)]
pub enum Unusable {
    NoFiniteSamples,
    Flat(f64),
    TooShort(f64),
}

impl std::fmt::Display for Unusable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unusable::NoFiniteSamples => write!(f, "no finite samples"),
            Unusable::Flat(v) => write!(
                f,
                "flat at {v} for the whole recording (leads off or sensor unplugged?)"
            ),
            Unusable::TooShort(s) => write!(f, "only {s:.2} s of data"),
        }
    }
}

/// Stretches shorter than this many samples at a rail are ordinary peaks, not clipping.
const MIN_CLIPPED_RUN: usize = 5;

/// Interpolate over NaN/inf and clipped stretches. Clipping is a run of at least
/// `max(5 samples, 10 ms)` sitting exactly on the recording's own maximum or minimum.
pub fn repair(channel: &Channel, min_seconds: f64) -> Result<Repaired<'_>, Unusable> {
    let x = &channel.samples;
    let (lo, hi) = x
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return Err(Unusable::NoFiniteSamples);
    }
    if (x.len() as f64) < min_seconds * channel.rate_hz {
        return Err(Unusable::TooShort(channel.duration_s()));
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        return Err(Unusable::Flat(lo));
    }
    let min_run = MIN_CLIPPED_RUN.max((0.01 * channel.rate_hz).ceil() as usize);
    let spans: Vec<((usize, usize), &str)> = runs(x, |v| !v.is_finite(), 1)
        .into_iter()
        .map(|s| (s, "missing (NaN/inf) samples"))
        .chain(
            runs(x, |v| v == hi || v == lo, min_run)
                .into_iter()
                .map(|s| (s, "clipped samples at the sensor's rail")),
        )
        .collect();
    if spans.is_empty() {
        return Ok(Repaired {
            samples: Cow::Borrowed(x),
            warnings: Vec::new(),
        });
    }
    let mut bad = vec![false; x.len()];
    let mut warnings = Vec::new();
    for (span, what) in spans {
        for b in &mut bad[span.0..span.1] {
            *b = true;
        }
        warnings.push(format!(
            "channel '{}': {} {what} interpolated over {:.3}-{:.3} s",
            channel.name,
            span.1 - span.0,
            channel.time_of(span.0),
            channel.time_of(span.1)
        ));
    }
    let good = bad.iter().filter(|b| !**b).count();
    if good < 2 {
        return Err(Unusable::NoFiniteSamples);
    }
    Ok(Repaired {
        samples: Cow::Owned(interpolate(x, &bad)),
        warnings,
    })
}

/// Half-open index ranges where `pred` holds for at least `min_len` consecutive samples.
fn runs(x: &[f64], pred: impl Fn(f64) -> bool, min_len: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for (i, &v) in x.iter().enumerate() {
        match (pred(v), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s >= min_len {
                    out.push((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        if x.len() - s >= min_len {
            out.push((s, x.len()));
        }
    }
    out
}

/// Linear interpolation across flagged samples; flagged ends take the nearest good value.
fn interpolate(x: &[f64], bad: &[bool]) -> Vec<f64> {
    let mut out = x.to_vec();
    let mut last_good: Option<usize> = None;
    let mut i = 0;
    while i < x.len() {
        if !bad[i] {
            last_good = Some(i);
            i += 1;
            continue;
        }
        let start = i;
        while i < x.len() && bad[i] {
            i += 1;
        }
        let next_good = if i < x.len() { Some(i) } else { None };
        for (k, slot) in out.iter_mut().enumerate().take(i).skip(start) {
            *slot = match (last_good, next_good) {
                (Some(a), Some(b)) => x[a] + (x[b] - x[a]) * (k - a) as f64 / (b - a) as f64,
                (Some(a), None) => x[a],
                (None, Some(b)) => x[b],
                (None, None) => 0.0,
            };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::Role;

    fn channel(samples: Vec<f64>) -> Channel {
        Channel {
            name: "gsr".into(),
            role: Role::Gsr,
            unit: "uS".into(),
            rate_hz: 100.0,
            start_s: 0.0,
            samples,
        }
    }

    #[test]
    fn a_clean_channel_is_borrowed_not_copied() {
        let c = channel((0..1000).map(|i| (i as f64 * 0.01).sin()).collect());
        let r = repair(&c, 1.0).unwrap();
        assert!(matches!(r.samples, Cow::Borrowed(_)));
        assert!(r.warnings.is_empty());
        assert_eq!(&*r.samples, c.samples.as_slice());
    }

    #[test]
    fn nan_runs_are_interpolated_and_reported() {
        let mut x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.01).sin()).collect();
        x[100] = f64::NAN;
        x[101] = f64::INFINITY;
        let c = channel(x.clone());
        let r = repair(&c, 1.0).unwrap();
        assert!(r.samples.iter().all(|v| v.is_finite()));
        assert!((r.samples[100] - (x[99] + (x[102] - x[99]) / 3.0)).abs() < 1e-12);
        assert_eq!(r.warnings.len(), 1);
        assert!(
            r.warnings[0].contains("'gsr'") && r.warnings[0].contains("1.000-1.020 s"),
            "{}",
            r.warnings[0]
        );
    }

    #[test]
    fn clipped_flat_and_empty() {
        let mut x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.05).sin()).collect();
        for v in &mut x[400..420] {
            *v = 1.5;
        }
        let c = channel(x);
        let r = repair(&c, 1.0).unwrap();
        assert!(r.warnings.iter().any(|w| w.contains("clipped")));
        assert!(r.samples[410] < 1.5);
        assert_eq!(
            repair(&channel(vec![2.0; 500]), 1.0).unwrap_err(),
            Unusable::Flat(2.0)
        );
        assert_eq!(
            repair(&channel(vec![f64::NAN; 500]), 1.0).unwrap_err(),
            Unusable::NoFiniteSamples
        );
    }
}
