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
    /// `[frame][joint]`: local translation, in the target skeleton's units.
    pub translations: Vec<Vec<Vec3>>,
    /// `[frame][joint]`: local rotation.
    pub rotations: Vec<Vec<Quat>>,
    /// `[frame][joint]`: local scale.
    pub scales: Vec<Vec<Vec3>>,
}

impl SkelAnimation {
    pub fn frame_count(&self) -> usize {
        self.rotations.len()
    }

    /// Checks what UsdSkel and Hydra need: every frame has translations, rotations and scales,
    /// each the length of `joints`, all finite; the message names the first problem.
    pub fn check_complete(&self) -> Result<(), String> {
        let frames = self.rotations.len();
        if self.translations.len() != frames || self.scales.len() != frames {
            return Err(format!(
                "{} translation, {frames} rotation and {} scale frames",
                self.translations.len(),
                self.scales.len()
            ));
        }
        let joints = self.joints.len();
        for frame in 0..frames {
            let lengths = [
                self.translations[frame].len(),
                self.rotations[frame].len(),
                self.scales[frame].len(),
            ];
            if lengths.iter().any(|&n| n != joints) {
                return Err(format!("frame {frame}: translations/rotations/scales have {lengths:?} entries for {joints} joints"));
            }
            let finite = self.translations[frame]
                .iter()
                .chain(&self.scales[frame])
                .all(|v| v.is_finite())
                && self.rotations[frame].iter().all(|q| q.is_finite());
            if !finite {
                return Err(format!("frame {frame}: a value is not finite"));
            }
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(format!("fps {} is not positive", self.fps));
        }
        Ok(())
    }
}
