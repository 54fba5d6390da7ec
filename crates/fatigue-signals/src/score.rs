//! Beat-by-beat scoring of a detector against reference annotations (as the EC57 standard
//! counts them): one-to-one matching within a tolerance.

/// Counts from matching detected beats to reference beats.
#[derive(Debug, Clone, Default)]
pub struct BeatScore {
    pub true_positives: usize,
    pub false_negatives: usize,
    pub false_positives: usize,
    /// Each miss ("FN") and false detection ("FP") with its time, for inspection.
    pub errors: Vec<(f64, &'static str)>,
}

impl BeatScore {
    /// TP / (TP + FN).
    pub fn sensitivity(&self) -> f64 {
        ratio(
            self.true_positives,
            self.true_positives + self.false_negatives,
        )
    }
    /// TP / (TP + FP).
    pub fn positive_predictivity(&self) -> f64 {
        ratio(
            self.true_positives,
            self.true_positives + self.false_positives,
        )
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 {
        1.0
    } else {
        a as f64 / b as f64
    }
}

/// Match two ascending lists of times (seconds): each reference beat pairs with at most one
/// detection no further than `tolerance_s`, nearest first.
pub fn match_beats(reference: &[f64], detected: &[f64], tolerance_s: f64) -> BeatScore {
    let mut score = BeatScore::default();
    let mut used = vec![false; detected.len()];
    let mut j = 0;
    for &r in reference {
        while j < detected.len() && detected[j] < r - tolerance_s {
            j += 1;
        }
        // Nearest unused detection within the window.
        let mut best: Option<usize> = None;
        let mut k = j;
        while k < detected.len() && detected[k] <= r + tolerance_s {
            if !used[k] && best.is_none_or(|b| (detected[k] - r).abs() < (detected[b] - r).abs()) {
                best = Some(k);
            }
            k += 1;
        }
        match best {
            Some(b) => {
                used[b] = true;
                score.true_positives += 1;
            }
            None => {
                score.false_negatives += 1;
                score.errors.push((r, "FN"));
            }
        }
    }
    for (k, u) in used.iter().enumerate() {
        if !u {
            score.false_positives += 1;
            score.errors.push((detected[k], "FP"));
        }
    }
    score.errors.sort_by(|a, b| a.0.total_cmp(&b.0));
    score
}

/// Heart rate comparable with a device's 10 s moving average: for each report time t, the
/// median of the instantaneous rates (60 / interval) of the beats in (t - window, t]; the median
/// because one missed or extra pulse would otherwise move a 10 s mean by 10-20 bpm. Times with
/// no interval in their window get None.
pub fn windowed_rate(beats_s: &[f64], report_times_s: &[f64], window_s: f64) -> Vec<Option<f64>> {
    report_times_s
        .iter()
        .map(|&t| {
            let rates: Vec<f64> = beats_s
                .windows(2)
                .filter(|w| w[1] > t - window_s && w[1] <= t && w[1] > w[0])
                .map(|w| 60.0 / (w[1] - w[0]))
                .collect();
            (!rates.is_empty()).then(|| crate::filters::median(&rates))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_to_one_matching() {
        let reference = [1.0, 2.0, 3.0];
        // Two detections near 1.0 (one is extra), none near 3.0, one stray.
        let detected = [0.95, 1.05, 2.1, 5.0];
        let s = match_beats(&reference, &detected, 0.15);
        assert_eq!(
            (s.true_positives, s.false_negatives, s.false_positives),
            (2, 1, 2)
        );
        assert!((s.sensitivity() - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn windowed_rate_averages_recent_beats() {
        let beats: Vec<f64> = (0..30).map(|i| i as f64 * 0.5).collect();
        let r = windowed_rate(&beats, &[0.1, 10.0], 10.0);
        assert_eq!(r[0], None);
        assert!((r[1].unwrap() - 120.0).abs() < 1e-9);
        let jittered = [0.0, 0.5, 1.0, 1.2, 1.5, 2.0];
        assert!((windowed_rate(&jittered, &[2.0], 10.0)[0].unwrap() - 120.0).abs() < 1e-9);
    }
}
