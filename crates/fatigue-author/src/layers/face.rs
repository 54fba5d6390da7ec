//! face.usda: mouth and nostril blend-shape weights from the breathing.
//!
//! Uses blend shapes the base already has when their names fit (ARKit-style `jawOpen`,
//! or `mouthOpen` / `nostrilFlare` variants); otherwise adds two sparse targets built
//! from the face regions. Weights ride in the character's SkelAnimation.

use super::chest::{author_blend_shapes, ShapeTarget};
use super::ShotBasics;
use fatigue_physiology::FrameParams;
use fatigue_pxr::{Pxr, PxrError};
use fatigue_rig::Mesh;
use std::path::Path;

pub const MOUTH_NAMES: [&str; 5] = ["jawOpen", "mouthOpen", "JawOpen", "MouthOpen", "mouth_open"];
pub const NOSTRIL_NAMES: [&str; 6] = ["nostrilFlare", "NostrilFlare", "noseFlare", "nostril_flare", "noseSneerLeft", "noseSneerRight"];

/// Which channel a blend-shape name is driven by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceChannel {
    Mouth,
    Nostril,
}

pub fn channel_of(name: &str) -> Option<FaceChannel> {
    if MOUTH_NAMES.contains(&name) {
        Some(FaceChannel::Mouth)
    } else if NOSTRIL_NAMES.contains(&name) {
        Some(FaceChannel::Nostril)
    } else {
        None
    }
}

/// Face shapes to add to one mesh (when it has none that fit).
pub struct AddedFace {
    pub mesh: usize,
    pub shapes: Vec<ShapeTarget>,
}

/// Author the face layer. `added` are shapes to create; the weights drive every fitting
/// shape on every mesh (existing and added). `extra_shapes` are other channels that
/// share the animation (the chest's, in blend-shape mode) and their weights.
pub fn write(
    pxr: &Pxr<'_>,
    path: &Path,
    basics: &ShotBasics,
    skel_root: &str,
    meshes: &[Mesh],
    added: &[AddedFace],
    params: &FrameParams,
) -> Result<Vec<String>, PxrError> {
    let layer = basics.create_layer(pxr, path, "face")?;
    let mut channel_names: Vec<String> = Vec::new();
    for (i, mesh) in meshes.iter().enumerate() {
        let existing: Vec<(String, String)> = mesh.blend_shapes.iter().map(|b| (b.name.clone(), b.path.clone())).collect();
        for (name, _) in &existing {
            if channel_of(name).is_some() && !channel_names.contains(name) {
                channel_names.push(name.clone());
            }
        }
        if let Some(add) = added.iter().find(|a| a.mesh == i) {
            let names = author_blend_shapes(pxr, &layer, &mesh.path, &existing, &add.shapes)?;
            for n in names.into_iter().filter(|n| channel_of(n).is_some()) {
                if !channel_names.contains(&n) {
                    channel_names.push(n);
                }
            }
        }
    }
    let channels: Vec<FaceChannel> = channel_names.iter().filter_map(|n| channel_of(n)).collect();
    let weights = |f: usize, out: &mut [f32]| {
        for (w, c) in out.iter_mut().zip(&channels) {
            *w = match c {
                FaceChannel::Mouth => params.mouth_open[f],
                FaceChannel::Nostril => params.nostril_flare[f],
            }
            .clamp(0.0, 1.0);
        }
    };
    let frames: Vec<usize> = (0..basics.frame_count).collect();
    super::motion::author_weights(pxr, &layer, skel_root, &channel_names, &weights, &frames)?;
    layer.save()?;
    Ok(channel_names)
}
