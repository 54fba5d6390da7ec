//! One module per authored layer. Each writes a complete, saved layer file and nothing
//! else; `shot` ties them together. Layer order in fatigue.usda (strongest first) is
//! [`LAYER_ORDER`].

pub mod anatomy;
pub mod chest;
pub mod droplets;
pub mod face;
pub mod markers;
pub mod motion;
pub mod skin;
pub mod state;

use fatigue_pxr::{Layer, LayerMetadata, Pxr, PxrError};
use fatigue_rig::Character;
use std::path::Path;

/// File names of the per-effect layers, strongest first, as fatigue.usda sublayers them.
pub const LAYER_ORDER: [&str; 8] = [
    "state.usda",
    "face.usda",
    "skin.usdc",
    "chest.usdc",
    "anatomy.usdc",
    "droplets.usdc",
    "motion.usdc",
    "markers.usdc",
];

/// What every layer of a shot shares: units and timing of the base, and the frame range.
#[derive(Debug, Clone)]
pub struct ShotBasics {
    pub up_axis: String,
    pub meters_per_unit: f64,
    pub fps: f64,
    pub frame_count: usize,
    /// The base's defaultPrim name (without the slash).
    pub default_prim: Option<String>,
}

impl ShotBasics {
    pub fn new(character: &Character, fps: f64, frame_count: usize) -> Self {
        let default_prim = character
            .root
            .trim_start_matches('/')
            .split('/')
            .next()
            .filter(|s| !s.is_empty())
            .map(str::to_string);
        ShotBasics {
            up_axis: character.up_axis.as_token().to_string(),
            meters_per_unit: character.meters_per_unit,
            fps,
            frame_count,
            default_prim,
        }
    }

    pub fn end_time_code(&self) -> f64 {
        self.frame_count.saturating_sub(1) as f64
    }

    /// Layer metadata every fatigue layer carries (customLayerData marks it as ours).
    pub fn metadata(&self, layer: &str, extra: Option<serde_json::Value>) -> LayerMetadata {
        let mut data = serde_json::json!({
            fatigue_pxr::GENERATOR_KEY: fatigue_pxr::GENERATOR,
            "version": env!("CARGO_PKG_VERSION"),
            "layer": layer,
        });
        if let (Some(serde_json::Value::Object(extra)), Some(map)) = (extra, data.as_object_mut()) {
            map.extend(extra);
        }
        LayerMetadata {
            up_axis: Some(self.up_axis.clone()),
            meters_per_unit: Some(self.meters_per_unit),
            time_codes_per_second: Some(self.fps),
            frames_per_second: Some(self.fps),
            start_time_code: Some(0.0),
            end_time_code: Some(self.end_time_code()),
            default_prim: self.default_prim.clone(),
            doc: None,
            custom_layer_data: Some(data),
        }
    }

    pub fn create_layer<'py>(
        &self,
        pxr: &Pxr<'py>,
        path: &Path,
        layer: &str,
    ) -> Result<Layer<'py>, PxrError> {
        let l = Layer::create(pxr, path)?;
        l.set_metadata(pxr, &self.metadata(layer, None))?;
        Ok(l)
    }
}

/// Time codes at which slowly varying quantities are sampled: every `step` frames and
/// always the last frame (USD interpolates linearly in between).
pub fn sparse_frames(frame_count: usize, step: usize) -> Vec<usize> {
    let step = step.max(1);
    let mut frames: Vec<usize> = (0..frame_count).step_by(step).collect();
    if frame_count > 0 && frames.last() != Some(&(frame_count - 1)) {
        frames.push(frame_count - 1);
    }
    frames
}
