//! The per-frame parameters every later stage consumes.

use serde::{Deserialize, Serialize};

/// Whether a parameter came from its own sensor or was estimated from others.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Provenance {
    Measured,
    Estimated,
    /// `--model sine`: the paper's periodic comparison baseline.
    Synthetic,
}

/// One value per output frame for each parameter. Frame k is at `start_s + k / fps`
/// seconds on the capture time base, and at USD time code `k` (+ the shot's start frame).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameParams {
    pub fps: f64,
    pub start_s: f64,
    /// Total lung volume, litres (residual volume <= v <= TLC).
    pub lung_volume_l: Vec<f32>,
    /// Lung volume at the end of quiet expiration (FRC), litres: the rest pose's volume.
    pub lung_rest_volume_l: f32,
    /// Heart volume, millilitres (about 240 at end diastole).
    pub heart_volume_ml: Vec<f32>,
    pub heart_rest_volume_ml: f32,
    pub heart_rate_bpm: Vec<f32>,
    pub resp_rate_bpm: Vec<f32>,
    /// Skin flushing 0..1.
    pub flush: Vec<f32>,
    /// Skin wetness 0..1.
    pub sweat: Vec<f32>,
    /// Active sweat glands N (Price and Thomas 1957).
    pub active_glands: Vec<f32>,
    pub skin_temp_c: Vec<f32>,
    /// Face weights 0..1.
    pub mouth_open: Vec<f32>,
    pub nostril_flare: Vec<f32>,
    /// Exertion index 0..1.
    pub exertion: Vec<f32>,
    /// Tidal volume of the breath under way, litres (drives the face weights).
    pub tidal_volume_l: Vec<f32>,
    /// Parameter name -> provenance ("lung_volume_l" -> measured, ...).
    pub provenance: Vec<(String, Provenance)>,
    /// One line per parameter that had to be estimated or neutralized, and why.
    pub warnings: Vec<String>,
}

impl FrameParams {
    pub fn frame_count(&self) -> usize {
        self.lung_volume_l.len()
    }
    pub fn time_of(&self, frame: usize) -> f64 {
        self.start_s + frame as f64 / self.fps
    }
    /// Where a parameter came from; `None` for a name that is not a parameter.
    pub fn provenance_of(&self, parameter: &str) -> Option<Provenance> {
        provenance_in(&self.provenance, parameter)
    }
}

/// The provenance recorded for `parameter` in a (name, provenance) list, if any.
pub(crate) fn provenance_in(list: &[(String, Provenance)], parameter: &str) -> Option<Provenance> {
    list.iter()
        .find(|(name, _)| name == parameter)
        .map(|(_, p)| *p)
}
