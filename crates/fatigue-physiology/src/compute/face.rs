//! Face weights from the breathing: when a breath happens and how deep it is.
//!
//! Minute ventilation VE = rate x tidal volume decides the route: people breathe through the
//! nose at rest and switch to oronasal breathing at about 35 L/min (Niinimaa, Cole, Mintz and
//! Shephard 1980, Respir Physiol 42: 61-71). So the mouth opens as VE passes 25..45 L/min,
//! opening wider on each inspiration; the nostrils flare with inspiratory flow, more so the
//! harder the subject breathes.

use super::lungs::{LungFrames, INSPIRATORY_FRACTION};
use super::Frames;
use crate::series::{clamp01, smoothstep};

/// VE range over which breathing moves from the nose to the mouth, L/min.
const MOUTH_BREATHING_VE: (f64, f64) = (25.0, 45.0);
/// VE range over which nostril flaring grows from slight to full, L/min.
const FLARE_VE: (f64, f64) = (10.0, 40.0);
/// Share of the flare seen even in quiet breathing.
const RESTING_FLARE: f64 = 0.15;

pub(crate) struct FaceFrames {
    pub mouth_open: Vec<f64>,
    pub nostril_flare: Vec<f64>,
}

pub(crate) fn compute(lungs: &LungFrames, frames: &Frames) -> FaceFrames {
    let n = lungs.volume_l.len();
    let mut mouth_open = Vec::with_capacity(n);
    let mut nostril_flare = Vec::with_capacity(n);
    for k in 0..n {
        let tidal = lungs.tidal_l[k].max(0.05);
        let rate = lungs.rate_bpm[k].max(1.0);
        let ventilation = rate * tidal;
        // How far into this breath the lungs are (0 at end expiration, 1 at the top).
        let fill = clamp01((lungs.volume_l[k] - lungs.rest_l) / tidal);
        // Inspiratory flow relative to the mean flow of this breath's inspiration.
        let (before, after) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let span = (after - before).max(1) as f64 * frames.dt;
        let flow = (lungs.volume_l[after] - lungs.volume_l[before]) / span;
        let mean_inspiratory_flow = tidal / (INSPIRATORY_FRACTION * 60.0 / rate);
        let inflow = clamp01(flow / mean_inspiratory_flow);

        let mouth_route = smoothstep(MOUTH_BREATHING_VE.0, MOUTH_BREATHING_VE.1, ventilation);
        mouth_open.push(mouth_route * (0.55 + 0.45 * fill));
        let effort = smoothstep(FLARE_VE.0, FLARE_VE.1, ventilation);
        nostril_flare.push(inflow * (RESTING_FLARE + (1.0 - RESTING_FLARE) * effort));
    }
    FaceFrames {
        mouth_open,
        nostril_flare,
    }
}
