//! The report's figures, built from the pipeline's data:
//! - [`raw`]: every captured channel with its detected events (the paper's Figure 11),
//! - [`derived`]: the per-frame parameters that drive the character,
//! - [`motion`]: head height from the mocap against respiration, temperature and GSR
//!   (the paper's Figure 7).

pub mod derived;
pub mod motion;
pub mod raw;

use crate::envelope::{envelope, Uniform};
use crate::figure::{palette, EventLine, Glyph, KeyEntry, Trace};
use fatigue_signals::{Capture, EventKind, Features, Role};
use plotters::style::RGBColor;

/// The unit as a reader of the plot expects to see it.
pub fn display_unit(unit: &str) -> &str {
    match unit {
        "uV" => "µV",
        "uS" => "µS",
        "degC" | "C" => "°C",
        "au" | "" => "arbitrary units",
        other => other,
    }
}

/// What a channel of this role measures, in words.
pub fn quantity(role: Role, channel_name: &str) -> String {
    match role {
        Role::Ekg => "EKG".into(),
        Role::Bvp => "blood volume pulse".into(),
        Role::Gsr => "skin conductance".into(),
        Role::Resp => "respiration".into(),
        Role::Temp => "skin temperature".into(),
        Role::Ttl => "TTL sync".into(),
        Role::Other => channel_name.into(),
    }
}

/// One polyline set for a uniform series over the figure's time span.
pub fn trace(series: Uniform<'_>, x_range: (f64, f64), columns: usize, color: RGBColor) -> Trace {
    Trace {
        lines: envelope(series, x_range.0, x_range.1, columns),
        color,
        width_px: 1,
    }
}

/// Capture times of the plain tags (protocol button presses), which have no meaning of their own.
pub fn tag_times(capture: &Capture) -> Vec<f64> {
    capture
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Tag && e.time_s.is_finite())
        .map(|e| e.time_s)
        .collect()
}

/// The vertical lines every figure carries and their key entries: exercise start and end
/// (dashed, one colour), the mocap start from the TTL line, and thin lines at plain tags.
pub fn event_lines(
    features: &Features,
    tags: &[f64],
    mocap_start_s: Option<f64>,
) -> (Vec<EventLine>, Vec<KeyEntry>) {
    let mut lines = Vec::new();
    let mut key = Vec::new();
    if !tags.is_empty() {
        lines.extend(tags.iter().map(|&time_s| EventLine {
            time_s,
            color: palette::TAG,
            dashed: false,
        }));
        key.push(KeyEntry {
            label: format!("{} tags", tags.len()),
            color: palette::TAG,
            glyph: Glyph::ThinLine,
        });
    }
    if let Some((start, end)) = features.exercise_s {
        lines.push(EventLine {
            time_s: start,
            color: palette::EXERCISE,
            dashed: true,
        });
        lines.push(EventLine {
            time_s: end,
            color: palette::EXERCISE,
            dashed: true,
        });
        key.push(KeyEntry {
            label: format!("exercise {start:.1} s to {end:.1} s"),
            color: palette::EXERCISE,
            glyph: Glyph::DashedLine,
        });
    }
    if let Some(t) = mocap_start_s {
        lines.push(EventLine {
            time_s: t,
            color: palette::MOCAP,
            dashed: true,
        });
        key.push(KeyEntry {
            label: format!("mocap start {t:.2} s"),
            color: palette::MOCAP,
            glyph: Glyph::DashedLine,
        });
    }
    (lines, key)
}

pub fn to_f64(values: &[f32]) -> Vec<f64> {
    values.iter().map(|&v| v as f64).collect()
}
