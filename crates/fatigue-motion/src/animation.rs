//! Joint animation in UsdSkel's terms: local joint transforms per frame.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// What becomes a UsdSkelAnimation. Every per-frame array has the length of `joints`
/// (Hydra 2 drops the geometry when translations, rotations or scales are missing or short).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SkelAnimation {
    /// Joint paths in the target skeleton's naming (may be a subset or another order).
    pub joints: Vec<String>,
    /// Frames per second of the samples below; frame k is at time code `start_frame + k`.
    pub fps: f64,
    pub start_frame: f64,
    /// [frame][joint] local translation, in the target skeleton's units.
    pub translations: Vec<Vec<Vec3>>,
    /// [frame][joint] local rotation.
    pub rotations: Vec<Vec<Quat>>,
    /// [frame][joint] local scale.
    pub scales: Vec<Vec<Vec3>>,
}

impl SkelAnimation {
    pub fn frame_count(&self) -> usize {
        self.rotations.len()
    }
}
