//! Every captured channel over time, one panel each, with the events conditioning found
//! marked on the signal itself: R peaks on the EKG, pulse peaks on the BVP, breath onsets on
//! the respiration belt (the paper's Figure 11 layout, with its exercise start and end lines).

use super::{display_unit, event_lines, quantity, tag_times, trace};
use crate::envelope::Uniform;
use crate::figure::{palette, Figure, Glyph, KeyEntry, Layout, Markers, Panel};
use fatigue_signals::{Capture, Channel, Features, Role};

pub fn figure(capture: &Capture, features: &Features, layout: &Layout) -> Figure {
    let x_range = (
        capture
            .channels
            .iter()
            .map(|c| c.start_s)
            .fold(f64::INFINITY, f64::min)
            .min(0.0),
        capture.end_s(),
    );
    let columns = layout.plot_columns();
    let (events, mut key) = event_lines(features, &tag_times(capture), features.mocap_start_s);
    let mut marked = Vec::new();
    let panels = capture
        .channels
        .iter()
        .map(|channel| {
            let series = Uniform {
                samples: &channel.samples,
                start_s: channel.start_s,
                rate_hz: channel.rate_hz,
            };
            let mut panel = Panel::new(
                caption(channel),
                format!(
                    "{} ({})",
                    short_quantity(channel),
                    display_unit(&channel.unit)
                ),
            );
            panel
                .traces
                .push(trace(series, x_range, columns, palette::SIGNAL));
            if let Some((what, times, color)) = detected_events(channel, features) {
                let points: Vec<(f64, f64)> = times
                    .iter()
                    .filter_map(|&t| series.value_near(t).map(|v| (t, v)))
                    .collect();
                panel.caption = format!("{}  ·  {} {}", panel.caption, times.len(), what);
                if !marked.contains(&what) {
                    marked.push(what);
                    key.push(KeyEntry {
                        label: what.to_string(),
                        color,
                        glyph: Glyph::Dot,
                    });
                }
                panel.markers.push(Markers {
                    points,
                    color,
                    over_traces: true,
                });
            }
            panel
        })
        .collect();
    Figure {
        name: "raw_channels",
        title: format!("Raw channels: {}", capture.source.display()),
        x_label: "time (s)".into(),
        x_range,
        panels,
        events,
        key,
    }
}

fn caption(channel: &Channel) -> String {
    let what = quantity(channel.role, &channel.name);
    let name = if what == channel.name {
        what
    } else {
        format!("{}: {what}", channel.name)
    };
    format!(
        "{name} at {} Hz, {} samples",
        trim_rate(channel.rate_hz),
        channel.samples.len()
    )
}

/// The y-axis word: short enough to fit beside a 240 px panel.
fn short_quantity(channel: &Channel) -> String {
    match channel.role {
        Role::Bvp => "BVP".into(),
        Role::Gsr => "GSR".into(),
        Role::Resp => "belt".into(),
        Role::Temp => "temperature".into(),
        Role::Ttl => "TTL".into(),
        Role::Ekg => "EKG".into(),
        Role::Other => channel.name.clone(),
    }
}

fn trim_rate(rate_hz: f64) -> String {
    if rate_hz.fract() == 0.0 {
        format!("{rate_hz:.0}")
    } else {
        format!("{rate_hz:.3}")
    }
}

/// The events conditioning found on this very channel (only the EKG lead it used).
fn detected_events<'f>(
    channel: &Channel,
    features: &'f Features,
) -> Option<(&'static str, &'f [f64], plotters::style::RGBColor)> {
    match channel.role {
        Role::Ekg => features
            .ekg
            .as_ref()
            .filter(|e| e.channel == channel.name)
            .map(|e| ("R peaks", e.r_peaks_s.as_slice(), palette::R_PEAK)),
        Role::Bvp => features
            .bvp
            .as_ref()
            .map(|b| ("pulse peaks", b.pulse_peaks_s.as_slice(), palette::PULSE)),
        Role::Resp => features.resp.as_ref().map(|r| {
            (
                "breath onsets",
                r.breath_onsets_s.as_slice(),
                palette::BREATH,
            )
        }),
        _ => None,
    }
}
