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
    let mut extent = Extent::default();
    x.iter().for_each(|&v| extent.add(v));
    extent.check(channel.rate_hz, min_seconds)?;
    let (lo, hi) = (extent.lo, extent.hi);
    let min_run = min_clipped_run(channel.rate_hz);
    let spans: Vec<((usize, usize), &str)> = runs(x, |v| !v.is_finite(), 1)
        .into_iter()
        .map(|s| (s, MISSING))
        .chain(
            runs(x, |v| v == hi || v == lo, min_run)
                .into_iter()
                .map(|s| (s, CLIPPED)),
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
        warnings.push(span_warning(channel, span, what));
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

const MISSING: &str = "missing (NaN/inf) samples";
const CLIPPED: &str = "clipped samples at the sensor's rail";

fn span_warning(channel: &Channel, span: (usize, usize), what: &str) -> String {
    format!(
        "channel '{}': {} {what} interpolated over {:.3}-{:.3} s",
        channel.name,
        span.1 - span.0,
        channel.time_of(span.0),
        channel.time_of(span.1)
    )
}

fn min_clipped_run(rate_hz: f64) -> usize {
    MIN_CLIPPED_RUN.max((0.01 * rate_hz).ceil() as usize)
}

/// What [`repair`] must know of a whole channel before it can judge one sample: its finite
/// extremes (clipping sits on them) and its length. A reader that streams a channel gathers
/// this in a first pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    pub lo: f64,
    pub hi: f64,
    pub samples: usize,
}

impl Default for Extent {
    fn default() -> Self {
        Extent {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            samples: 0,
        }
    }
}

impl Extent {
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
        self.samples += 1;
    }

    /// Why a channel of this extent cannot be conditioned at all, if it cannot.
    pub fn check(&self, rate_hz: f64, min_seconds: f64) -> Result<(), Unusable> {
        if self.lo > self.hi {
            return Err(Unusable::NoFiniteSamples);
        }
        if (self.samples as f64) < min_seconds * rate_hz {
            return Err(Unusable::TooShort(self.samples as f64 / rate_hz));
        }
        if self.hi - self.lo <= f64::EPSILON * self.hi.abs().max(1.0) {
            return Err(Unusable::Flat(self.lo));
        }
        Ok(())
    }
}

/// [`repair`] as the samples arrive, for a channel whose [`Extent`] is known: each repaired
/// sample goes to `emit` as soon as it is decided (a gap when the next good sample arrives),
/// and the samples and warnings are the ones [`repair`] gives.
#[derive(Debug, Clone)]
pub struct StreamingRepair {
    channel: Channel,
    extent: Extent,
    min_run: usize,
    seen: usize,
    last_good: Option<f64>,
    good: usize,
    /// Bad samples since the last good one, interpolated once the next good one arrives.
    gap: usize,
    /// Samples on a rail, not yet known to be a clipped run.
    held: Vec<f64>,
    /// Start of the clipped run being skipped, once `held` reached `min_run`.
    clipped_from: Option<usize>,
    missing_from: Option<usize>,
    missing: Vec<(usize, usize)>,
    clipped: Vec<(usize, usize)>,
}

impl StreamingRepair {
    /// `channel` names the channel and gives its rate and start for the warnings (its samples
    /// are not used).
    pub fn new(channel: Channel, extent: Extent) -> Self {
        let min_run = min_clipped_run(channel.rate_hz);
        StreamingRepair {
            channel,
            extent,
            min_run,
            seen: 0,
            last_good: None,
            good: 0,
            gap: 0,
            held: Vec::new(),
            clipped_from: None,
            missing_from: None,
            missing: Vec::new(),
            clipped: Vec::new(),
        }
    }

    pub fn push(&mut self, v: f64, emit: &mut impl FnMut(f64)) {
        let i = self.seen;
        self.seen += 1;
        if !v.is_finite() {
            self.end_rail_run(i, emit);
            self.missing_from.get_or_insert(i);
            self.gap += 1;
            return;
        }
        if let Some(start) = self.missing_from.take() {
            self.missing.push((start, i));
        }
        if v == self.extent.hi || v == self.extent.lo {
            if self.clipped_from.is_some() {
                self.gap += 1;
            } else {
                self.held.push(v);
                if self.held.len() >= self.min_run {
                    self.clipped_from = Some(i + 1 - self.held.len());
                    self.gap += self.held.len();
                    self.held.clear();
                }
            }
            return;
        }
        self.end_rail_run(i, emit);
        self.emit_good(v, emit);
    }

    /// The warnings (as [`repair`] words them), or why nothing usable is left.
    pub fn finish(mut self, emit: &mut impl FnMut(f64)) -> Result<Vec<String>, Unusable> {
        let end = self.seen;
        self.end_rail_run(end, emit);
        if let Some(start) = self.missing_from.take() {
            self.missing.push((start, end));
        }
        // Flagged ends take the nearest good value, as in `interpolate`.
        let hold = self.last_good.unwrap_or(0.0);
        for _ in 0..self.gap {
            emit(hold);
        }
        if !(self.missing.is_empty() && self.clipped.is_empty()) && self.good < 2 {
            return Err(Unusable::NoFiniteSamples);
        }
        let channel = &self.channel;
        Ok(self
            .missing
            .iter()
            .map(|&span| span_warning(channel, span, MISSING))
            .chain(
                self.clipped
                    .iter()
                    .map(|&span| span_warning(channel, span, CLIPPED)),
            )
            .collect())
    }

    /// A run on a rail ends at sample `end`: a clipped run is closed, a shorter one was good.
    fn end_rail_run(&mut self, end: usize, emit: &mut impl FnMut(f64)) {
        if let Some(start) = self.clipped_from.take() {
            self.clipped.push((start, end));
        }
        let held = std::mem::take(&mut self.held);
        for &v in &held {
            self.emit_good(v, emit);
        }
        self.held = held;
        self.held.clear();
    }

    fn emit_good(&mut self, v: f64, emit: &mut impl FnMut(f64)) {
        let span = (self.gap + 1) as f64;
        for k in 1..=self.gap {
            // The expression of `interpolate`, so both give the same samples.
            emit(match self.last_good {
                Some(a) => a + (v - a) * k as f64 / span,
                None => v,
            });
        }
        self.gap = 0;
        emit(v);
        self.last_good = Some(v);
        self.good += 1;
    }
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

    /// Repair `samples` both ways; both must give the same samples and warnings.
    fn assert_streaming_equals_whole(samples: Vec<f64>) {
        let c = channel(samples);
        let whole = repair(&c, 1.0);
        let mut extent = Extent::default();
        c.samples.iter().for_each(|&v| extent.add(v));
        let streamed = extent.check(c.rate_hz, 1.0).and_then(|()| {
            let mut out = Vec::new();
            let mut streaming = StreamingRepair::new(channel(Vec::new()), extent);
            for &v in &c.samples {
                streaming.push(v, &mut |r| out.push(r));
            }
            streaming.finish(&mut |r| out.push(r)).map(|w| (out, w))
        });
        match (whole, streamed) {
            (Ok(w), Ok((samples, warnings))) => {
                assert_eq!(samples.len(), c.samples.len());
                for (k, (a, b)) in w.samples.iter().zip(&samples).enumerate() {
                    assert!(
                        a.to_bits() == b.to_bits(),
                        "sample {k}: {a} whole, {b} streamed"
                    );
                }
                assert_eq!(w.warnings, warnings);
            }
            (Err(a), Err(b)) => assert_eq!(a, b),
            (a, b) => panic!("whole {a:?}, streamed {b:?}"),
        }
    }

    #[test]
    fn streaming_repair_equals_whole_repair() {
        let base: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.05).sin()).collect();
        assert_streaming_equals_whole(base.clone());
        let mut x = base.clone();
        // Leading and trailing gaps, a gap touching a clipped run, a short rail run (a peak,
        // kept), a clipped run of both rails, a lone inf.
        for i in [0, 1, 2, 500, 998, 999] {
            x[i] = f64::NAN;
        }
        for v in &mut x[400..420] {
            *v = 1.5;
        }
        x[420] = f64::NAN;
        for v in &mut x[600..603] {
            *v = 1.5;
        }
        for (k, v) in x[700..712].iter_mut().enumerate() {
            *v = if k % 2 == 0 { 1.5 } else { -1.5 };
        }
        x[800] = f64::INFINITY;
        assert_streaming_equals_whole(x.clone());
        // A channel ending on a clipped run, and one starting with one.
        let mut y = base.clone();
        for v in &mut y[990..] {
            *v = 2.0;
        }
        for v in &mut y[..8] {
            *v = -2.0;
        }
        assert_streaming_equals_whole(y);
        // Nothing usable: too short, flat, no finite sample, all on a rail but one.
        assert_streaming_equals_whole(base[..50].to_vec());
        assert_streaming_equals_whole(vec![3.0; 500]);
        assert_streaming_equals_whole(vec![f64::NAN; 500]);
        let mut z = vec![1.0; 500];
        z[250] = 0.0;
        z[251] = 0.5;
        assert_streaming_equals_whole(z);
    }
}
