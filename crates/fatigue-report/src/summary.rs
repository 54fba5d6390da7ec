//! The numbers a reader wants before the plots: how long, how many beats and breaths, at
//! what rates, how much sweat, from what temperature, when the exercise was.

use crate::figures::motion::MotionSummary;
use fatigue_physiology::FrameParams;
use fatigue_signals::{Capture, Features};

/// One row of the summary table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub label: String,
    pub value: String,
}

const ABSENT: &str = "not in this capture";

fn row(label: &str, value: impl Into<String>) -> Row {
    Row {
        label: label.into(),
        value: value.into(),
    }
}

pub fn rows(
    capture: &Capture,
    features: &Features,
    params: &FrameParams,
    motion: Option<&MotionSummary>,
) -> Vec<Row> {
    let mut rows = vec![
        row(
            "capture",
            format!(
                "{} ({} reader, {} channels)",
                capture.source.display(),
                capture.format,
                capture.channels.len()
            ),
        ),
        row(
            "duration",
            format!(
                "{:.1} s ({})",
                features.duration_s,
                minutes(features.duration_s)
            ),
        ),
    ];
    match (&features.ekg, &features.bvp) {
        (Some(e), _) if !e.r_peaks_s.is_empty() => {
            rows.push(row(
                "beats",
                format!("{} R peaks on {}", e.r_peaks_s.len(), e.channel),
            ));
            rows.push(row(
                "median heart rate",
                format!("{:.1} bpm (EKG)", e.hr_bpm_median),
            ));
        }
        (_, Some(b)) if !b.pulse_peaks_s.is_empty() => {
            rows.push(row(
                "beats",
                format!("{} BVP pulses (no EKG)", b.pulse_peaks_s.len()),
            ));
            rows.push(row(
                "median heart rate",
                format!("{:.1} bpm (BVP pulse rate)", b.rate_bpm_median),
            ));
        }
        _ => {
            rows.push(row("beats", ABSENT));
            rows.push(row("median heart rate", ABSENT));
        }
    }
    match &features.resp {
        Some(r) => {
            rows.push(row("breaths", r.breath_onsets_s.len().to_string()));
            rows.push(row(
                "median breathing rate",
                format!("{:.1} breaths/min", r.rate_bpm_median),
            ));
        }
        None => {
            rows.push(row("breaths", ABSENT));
            rows.push(row("median breathing rate", ABSENT));
        }
    }
    rows.push(match &features.gsr {
        Some(g) => row(
            "mean active sweat glands",
            format!("{:.1} (N = (Gt - Ga) / Gg)", g.active_glands_mean),
        ),
        None => row("mean active sweat glands", ABSENT),
    });
    rows.push(match &features.temp {
        Some(t) => row(
            "skin temperature baseline",
            format!("{:.2} °C", t.baseline_c),
        ),
        None => row("skin temperature baseline", ABSENT),
    });
    rows.push(match features.exercise_s {
        Some((a, b)) => row(
            "exercise",
            format!("{a:.1} s to {b:.1} s ({})", minutes(b - a)),
        ),
        None => row(
            "exercise",
            "no exercise events (give --exercise START..END)",
        ),
    });
    if let Some(t) = features.mocap_start_s {
        rows.push(row("mocap start (TTL)", format!("{t:.3} s")));
    }
    let last = params.time_of(params.frame_count().saturating_sub(1));
    rows.push(row(
        "frames",
        format!(
            "{} frames at {} fps ({:.2} s to {:.2} s)",
            params.frame_count(),
            params.fps,
            params.start_s,
            last
        ),
    ));
    if let Some(m) = motion {
        let range = m
            .head_height_range
            .map(|(lo, hi)| format!(", head height {lo:.2} to {hi:.2} {}", m.height_unit))
            .unwrap_or_default();
        rows.push(row(
            "mocap",
            format!(
                "{} frames at {:.0} fps from {:.2} s, joint '{}'{range}",
                m.frames, m.fps, m.offset_s, m.head_joint
            ),
        ));
    }
    rows
}

fn minutes(seconds: f64) -> String {
    let total = seconds.max(0.0).round() as u64;
    format!("{}:{:02} min", total / 60, total % 60)
}

#[cfg(test)]
mod tests {
    use super::minutes;

    #[test]
    fn minutes_round_to_the_second() {
        assert_eq!(minutes(2039.6), "34:00 min");
        assert_eq!(minutes(65.2), "1:05 min");
    }
}
