//! Downsampling for drawing that loses nothing: each pixel column keeps the smallest and the
//! largest sample that falls into it, in the order they occurred, so every spike and every
//! R peak still reaches its true height on screen.

use fatigue_physiology::series::is_positive;

/// A uniformly sampled series on the capture's time base.
#[derive(Debug, Clone, Copy)]
pub struct Uniform<'a> {
    pub samples: &'a [f64],
    pub start_s: f64,
    pub rate_hz: f64,
}

impl Uniform<'_> {
    pub fn time_of(&self, index: usize) -> f64 {
        self.start_s + index as f64 / self.rate_hz
    }

    /// The sample nearest to `t`, if `t` lies within the series and that sample is finite.
    pub fn value_near(&self, t: f64) -> Option<f64> {
        if self.samples.is_empty() || !is_positive(self.rate_hz) {
            return None;
        }
        let x = ((t - self.start_s) * self.rate_hz).round();
        if x < 0.0 || x >= self.samples.len() as f64 {
            return None;
        }
        let v = self.samples[x as usize];
        v.is_finite().then_some(v)
    }

    /// Index range of the samples with times inside `[t0, t1]`.
    fn indices_within(&self, t0: f64, t1: f64) -> std::ops::Range<usize> {
        let n = self.samples.len();
        if n == 0 || !is_positive(self.rate_hz) {
            return 0..0;
        }
        let first = ((t0 - self.start_s) * self.rate_hz).ceil().max(0.0);
        let last = ((t1 - self.start_s) * self.rate_hz).floor();
        if last < 0.0 || first >= n as f64 || last < first {
            return 0..0;
        }
        first as usize..(last as usize + 1).min(n)
    }
}

/// Polylines to draw for `series` over `[t0, t1]` with about `columns` pixel columns. A run
/// of non-finite samples (a gap) ends one polyline and the next finite sample starts another.
pub fn envelope(series: Uniform<'_>, t0: f64, t1: f64, columns: usize) -> Vec<Vec<(f64, f64)>> {
    let range = series.indices_within(t0, t1);
    let columns = columns.max(1);
    let mut lines = Lines::default();
    if range.len() <= 2 * columns {
        for i in range {
            lines.push(series.time_of(i), series.samples[i]);
        }
        return lines.finish();
    }
    let (first, count) = (range.start, range.len());
    for column in 0..columns {
        let lo = first + column * count / columns;
        let hi = first + (column + 1) * count / columns;
        match extremes(&series.samples[lo..hi]) {
            Some(((a, va), (b, vb))) => {
                lines.push(series.time_of(lo + a), va);
                if b != a {
                    lines.push(series.time_of(lo + b), vb);
                }
            }
            None => lines.push(series.time_of(lo), f64::NAN),
        }
    }
    lines.finish()
}

/// The (index, value) of the first and the second of {min, max} in time order; `None` when
/// the bucket holds no finite sample.
fn extremes(bucket: &[f64]) -> Option<((usize, f64), (usize, f64))> {
    let mut min: Option<(usize, f64)> = None;
    let mut max: Option<(usize, f64)> = None;
    for (i, &v) in bucket.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        if min.is_none_or(|(_, m)| v < m) {
            min = Some((i, v));
        }
        if max.is_none_or(|(_, m)| v > m) {
            max = Some((i, v));
        }
    }
    let (min, max) = (min?, max?);
    Some(if min.0 <= max.0 {
        (min, max)
    } else {
        (max, min)
    })
}

/// Collects points into polylines, breaking at non-finite values.
#[derive(Default)]
struct Lines {
    done: Vec<Vec<(f64, f64)>>,
    current: Vec<(f64, f64)>,
}

impl Lines {
    fn push(&mut self, t: f64, v: f64) {
        if v.is_finite() {
            self.current.push((t, v));
        } else if !self.current.is_empty() {
            self.done.push(std::mem::take(&mut self.current));
        }
    }
    fn finish(mut self) -> Vec<Vec<(f64, f64)>> {
        if !self.current.is_empty() {
            self.done.push(self.current);
        }
        self.done
    }
}

/// Finite (min, max) of the values of (time, value) points; `None` when there are none.
pub fn value_range<'a>(points: impl IntoIterator<Item = &'a (f64, f64)>) -> Option<(f64, f64)> {
    finite_range(points.into_iter().map(|&(_, v)| v))
}

/// Finite (min, max) of some values; `None` when none is finite.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_spike_survives_heavy_downsampling() {
        let mut samples = vec![0.0; 100_000];
        samples[54_321] = 7.5;
        samples[12_345] = -3.0;
        let series = Uniform {
            samples: &samples,
            start_s: 0.0,
            rate_hz: 1000.0,
        };
        let lines = envelope(series, 0.0, 100.0, 500);
        let points: Vec<_> = lines.iter().flatten().collect();
        assert!(points.len() <= 1000, "{} points", points.len());
        assert_eq!(value_range(points.iter().copied()), Some((-3.0, 7.5)));
        // The spike is drawn at its own time, not at the start of its bucket.
        assert!(points
            .iter()
            .any(|&&(t, v)| v == 7.5 && (t - 54.321).abs() < 1e-9));
    }

    #[test]
    fn gaps_split_the_line_and_short_series_pass_through() {
        let samples = [1.0, 2.0, f64::NAN, f64::NAN, 3.0, 4.0, 5.0];
        let series = Uniform {
            samples: &samples,
            start_s: 10.0,
            rate_hz: 2.0,
        };
        let lines = envelope(series, 0.0, 100.0, 100);
        assert_eq!(
            lines,
            vec![
                vec![(10.0, 1.0), (10.5, 2.0)],
                vec![(12.0, 3.0), (12.5, 4.0), (13.0, 5.0)]
            ]
        );
        // Only the samples inside the window are drawn.
        let inside = envelope(series, 12.4, 12.6, 100);
        assert_eq!(inside, vec![vec![(12.5, 4.0)]]);
        assert_eq!(series.value_near(12.9), Some(5.0));
        assert_eq!(series.value_near(11.0), None);
    }
}
