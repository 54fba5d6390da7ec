//! A capture recorded into a C3D file's analog channels (labs often route the biosignal
//! amplifier into the mocap system's ADC): the analog channels become a `Capture`.
//! It lives here, not in fatigue-signals, because the C3D parser belongs to
//! fatigue-motion and the signals stage must not depend on the motion stage.

use fatigue_motion::c3d::C3d;
use fatigue_signals::readers::biograph::role_from_label;
use fatigue_signals::{Capture, Channel, Role};

/// Analog channels with a recognizable biosignal label (EKG/ECG, BVP/PPG, SC/GSR/EDA,
/// Resp, Temp, TTL/Trigger/Sync) in canonical units; the C3D's frame 0 is the mocap start.
pub fn capture_from_c3d(c3d: &C3d) -> Result<Capture, String> {
    let mut channels = Vec::new();
    for (k, label) in c3d.analog_labels.iter().enumerate() {
        let Some(role) = role_from_label(label) else {
            continue;
        };
        let unit = c3d
            .analog_units
            .get(k)
            .map(|u| u.trim().to_string())
            .unwrap_or_default();
        // EKG to microvolts; everything else as recorded (volts for TTL, uS for GSR).
        let scale = match (role, unit.to_lowercase().as_str()) {
            (Role::Ekg, "v") => 1e6,
            (Role::Ekg, "mv") => 1e3,
            (Role::Temp, "f") | (Role::Temp, "degf") => f64::NAN, // converted below
            _ => 1.0,
        };
        let samples: Vec<f64> = c3d.analog[k]
            .iter()
            .map(|&v| {
                if scale.is_nan() {
                    (v as f64 - 32.0) * 5.0 / 9.0
                } else {
                    v as f64 * scale
                }
            })
            .collect();
        let canonical = match role {
            Role::Ekg => "uV",
            Role::Gsr => "uS",
            Role::Temp => "degC",
            Role::Ttl => "V",
            _ => "au",
        };
        channels.push(Channel {
            name: label.clone(),
            role,
            unit: canonical.into(),
            rate_hz: c3d.analog_rate,
            start_s: 0.0,
            samples,
        });
    }
    if !channels
        .iter()
        .any(|c| c.role != Role::Other && c.role != Role::Ttl)
    {
        return Err(format!(
            "{}: no biosignal among the C3D's {} analog channels (labels: {}); name them EKG, BVP, GSR, Resp, Temp or TTL",
            c3d.source.display(),
            c3d.analog_labels.len(),
            c3d.analog_labels.iter().take(12).cloned().collect::<Vec<_>>().join(", ")
        ));
    }
    Ok(Capture {
        source: c3d.source.clone(),
        format: "c3d".into(),
        channels,
        events: Vec::new(),
    })
}
