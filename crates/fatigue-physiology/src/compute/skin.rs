//! The skin: flushing from temperature and pulse amplitude, sweat from conductance.
//!
//! Both are computed on a 4 Hz working grid spanning the frames (plus margins, so smoothing has
//! room at the ends) and then interpolated to the frames.
//!
//! **Flush.** The paper sums 1/temperature and the BVP amplitude (section 6). The two terms have
//! unrelated units, so each is normalized to the resting baseline (median over the rest window)
//! before they are averaged:
//! - temperature term = (1/T - 1/T_rest) / (1/(T_rest - 2) - 1/T_rest): 0 at the resting skin
//!   temperature, 1 when the skin is 2 degC below it;
//! - BVP term = A / A_rest - 1: 0 at the resting pulse amplitude, 1 when it has doubled
//!   (per-pulse amplitudes, running median of 5 pulses against motion artifacts).
//!
//! The flush is the mean of the terms present, clamped to 0..1, then smoothed with a zero-phase
//! first-order filter of time constant 20 s: skin blood flow changes over tens of seconds, not
//! beat to beat.
//!
//! **Sweat.** Active glands N = (G - Ga) / Gg with Ga = 0.08 and Gg = 0.18 (Price and Thomas 1957,
//! MODEL.md). Wetness W (0..1) is sweat held on the skin. Secretion s = log10(G_tonic / G_rest),
//! clamped to 0..1: a tenfold rise in tonic conductance is full secretion, which keeps finger
//! and wrist electrodes on one scale. The first 15 % of that scale evaporates as fast as it is
//! made and never wets the skin; the rest, w = (s - 0.15) / 0.85, fills it while evaporation
//! drains it: dW/dt = w (1 - W) / 30 s - W / 300 s. The threshold and time constants are
//! modelling choices: sweat beads within about half a minute of strong secretion, and a wet face
//! takes minutes to dry.

use super::{rest_window, Frames, Notes};
use crate::error::PhysiologyError;
use crate::params::Provenance;
use crate::series::{
    clamp01, interpolate, is_positive, median, running_median, sample_uniform, smooth_zero_phase,
};
use fatigue_signals::Features;

/// Working-grid rate, Hz.
const GRID_HZ: f64 = 4.0;
/// Margin added on each side of the frame span for the smoothing, seconds.
const GRID_MARGIN_S: f64 = 60.0;
/// Skin this much colder than at rest gives a full temperature term, degC.
const FULL_FLUSH_TEMP_DROP_C: f64 = 2.0;
/// Flushing is smoothed on this time constant, seconds.
const FLUSH_TAU_S: f64 = 20.0;
/// Price and Thomas (1957): conductance unrelated to glands, and per active gland.
pub const GA_US: f64 = 0.08;
pub const GG_US: f64 = 0.18;
/// Sweat wetness time constants, seconds: filling at full secretion, and evaporation.
const SWEAT_FILL_TAU_S: f64 = 30.0;
const SWEAT_EVAPORATION_TAU_S: f64 = 300.0;
/// Share of the secretion scale that evaporates without wetting the skin.
const SWEAT_EVAPORATED_SHARE: f64 = 0.15;
/// Lowest resting conductance used as the reference (guards against a dry, near-zero start).
const MIN_REST_CONDUCTANCE_US: f64 = 0.05;
/// Skin temperature assumed when none is measured, degC (a typical thermoneutral face).
const NEUTRAL_SKIN_TEMP_C: f64 = 34.0;

pub(crate) struct SkinFrames {
    pub flush: Vec<f64>,
    pub wetness: Vec<f64>,
    pub active_glands: Vec<f64>,
    pub temp_c: Vec<f64>,
}

/// Uniform working grid around the frames.
struct Grid {
    start_s: f64,
    times: Vec<f64>,
}

impl Grid {
    fn around(frames: &Frames) -> Grid {
        // From the capture start at the latest, so sweat accumulated before the first frame counts.
        let first = (frames.times.first().copied().unwrap_or(0.0) - GRID_MARGIN_S).min(0.0);
        let last = frames.times.last().copied().unwrap_or(0.0) + GRID_MARGIN_S;
        let n = ((last - first) * GRID_HZ).ceil() as usize + 1;
        Grid {
            start_s: first,
            times: (0..n).map(|i| first + i as f64 / GRID_HZ).collect(),
        }
    }
    fn to_frames(&self, values: &[f64], frames: &Frames) -> Vec<f64> {
        frames
            .times
            .iter()
            .map(|&t| sample_uniform(values, self.start_s, GRID_HZ, t).unwrap_or(0.0))
            .collect()
    }
}

pub(crate) fn compute(
    features: &Features,
    frames: &Frames,
    notes: &mut Notes,
) -> Result<SkinFrames, PhysiologyError> {
    let grid = Grid::around(frames);
    let (rest_from, rest_to) = rest_window(features);
    // The resting level of a series: the median of its samples inside the rest window.
    let rest_median = |times: &[f64], values: &[f64]| {
        median(
            times
                .iter()
                .zip(values)
                .filter(|(t, _)| **t >= rest_from && **t < rest_to)
                .map(|(_, v)| *v),
        )
    };

    // Skin temperature on the grid.
    let temp = match &features.temp {
        Some(temp) if !temp.smoothed_c.is_empty() => {
            if !is_positive(temp.rate_hz) {
                return Err(PhysiologyError::Features(format!(
                    "temperature: rate_hz = {} must be positive",
                    temp.rate_hz
                )));
            }
            let on_grid: Vec<f64> = grid
                .times
                .iter()
                .map(|&t| {
                    sample_uniform(&temp.smoothed_c, temp.start_s, temp.rate_hz, t)
                        .unwrap_or(NEUTRAL_SKIN_TEMP_C)
                })
                .collect();
            let resting = rest_median(&grid.times, &on_grid).unwrap_or(temp.baseline_c);
            notes.mark("skin_temp_c", Provenance::Measured, None);
            Some((on_grid, resting))
        }
        _ => {
            notes.mark(
                "skin_temp_c",
                Provenance::Estimated,
                Some(format!("no skin temperature: held at a neutral {NEUTRAL_SKIN_TEMP_C} degC; flush uses BVP alone")),
            );
            None
        }
    };

    // Pulse amplitude on the grid.
    let pulse = features
        .bvp
        .as_ref()
        .filter(|b| b.amplitude.len() >= 5 && b.pulse_peaks_s.len() >= 5)
        .map(|bvp| {
            let n = bvp.amplitude.len().min(bvp.pulse_peaks_s.len());
            let amplitude = running_median(&bvp.amplitude[..n], 2);
            let times = &bvp.pulse_peaks_s[..n];
            let resting = rest_median(times, &amplitude)
                .or_else(|| median(amplitude.iter().copied()))
                .unwrap_or(1.0);
            let on_grid: Vec<f64> = grid
                .times
                .iter()
                .map(|&t| interpolate(times, &amplitude, t).unwrap_or(resting))
                .collect();
            (on_grid, resting)
        });

    // Flush: mean of the normalized terms present.
    let flush_provenance = match (&temp, &pulse) {
        (Some(_), Some(_)) => (Provenance::Measured, None),
        (None, None) => (
            Provenance::Estimated,
            Some("no temperature and no BVP: flush held at 0 (neutral)".to_string()),
        ),
        _ => (
            Provenance::Measured,
            Some("only one of temperature and BVP present: flush uses that term alone".to_string()),
        ),
    };
    notes.mark("flush", flush_provenance.0, flush_provenance.1);
    let mut flush: Vec<f64> = (0..grid.times.len())
        .map(|i| {
            let mut terms = Vec::with_capacity(2);
            if let Some((t, rest)) = &temp {
                let full = 1.0 / (rest - FULL_FLUSH_TEMP_DROP_C) - 1.0 / rest;
                terms.push((1.0 / t[i] - 1.0 / rest) / full);
            }
            if let Some((a, rest)) = &pulse {
                if *rest > 0.0 {
                    terms.push(a[i] / rest - 1.0);
                }
            }
            if terms.is_empty() {
                0.0
            } else {
                clamp01(terms.iter().sum::<f64>() / terms.len() as f64)
            }
        })
        .collect();
    smooth_zero_phase(&mut flush, 1.0 / GRID_HZ, FLUSH_TAU_S);

    // Sweat.
    let (glands, wetness) = match &features.gsr {
        Some(gsr) if !gsr.conductance_us.is_empty() && gsr.rate_hz > 0.0 => {
            notes.mark("sweat", Provenance::Measured, None);
            notes.mark("active_glands", Provenance::Measured, None);
            let at = |series: &[f64], t: f64| sample_uniform(series, gsr.start_s, gsr.rate_hz, t);
            let tonic_series = if gsr.tonic_us.len() == gsr.conductance_us.len() {
                &gsr.tonic_us
            } else {
                &gsr.conductance_us
            };
            let conductance: Vec<f64> = grid
                .times
                .iter()
                .map(|&t| at(&gsr.conductance_us, t).unwrap_or(0.0))
                .collect();
            let tonic: Vec<f64> = grid
                .times
                .iter()
                .map(|&t| at(tonic_series, t).unwrap_or(0.0))
                .collect();
            let resting = rest_median(&grid.times, &tonic)
                .unwrap_or(tonic[0])
                .max(MIN_REST_CONDUCTANCE_US);
            // Price and Thomas 1957: G = Ga + Gg N.
            let glands: Vec<f64> = conductance
                .iter()
                .map(|g| ((g - GA_US) / GG_US).max(0.0))
                .collect();
            let dt = 1.0 / GRID_HZ;
            let mut w = 0.0;
            let wetness = tonic
                .iter()
                .map(|&g| {
                    let secretion = clamp01((g.max(MIN_REST_CONDUCTANCE_US) / resting).log10());
                    let wetting = clamp01(
                        (secretion - SWEAT_EVAPORATED_SHARE) / (1.0 - SWEAT_EVAPORATED_SHARE),
                    );
                    w +=
                        dt * (wetting * (1.0 - w) / SWEAT_FILL_TAU_S - w / SWEAT_EVAPORATION_TAU_S);
                    w = clamp01(w);
                    w
                })
                .collect::<Vec<f64>>();
            (glands, wetness)
        }
        _ => {
            notes.mark(
                "sweat",
                Provenance::Estimated,
                Some("no skin conductance: sweat held at 0 (neutral)".to_string()),
            );
            notes.mark("active_glands", Provenance::Estimated, None);
            (vec![0.0; grid.times.len()], vec![0.0; grid.times.len()])
        }
    };

    let temp_c = match &temp {
        Some((t, _)) => grid.to_frames(t, frames),
        None => vec![NEUTRAL_SKIN_TEMP_C; frames.times.len()],
    };
    Ok(SkinFrames {
        flush: grid
            .to_frames(&flush, frames)
            .into_iter()
            .map(clamp01)
            .collect(),
        wetness: grid.to_frames(&wetness, frames),
        active_glands: grid.to_frames(&glands, frames),
        temp_c,
    })
}
