//! chest.usdc: the breathing and beating chest.
//!
//! Default output: time-sampled rest `points` on an `over` of each deformed mesh. They are
//! rest (bind-space) points, so UsdSkel skins them like the base's own (FACTS.md: Blender
//! imports them as a mesh cache before the armature; UsdSkel's BakeSkinning reads them per
//! frame). Optional output: UsdSkelBlendShape targets (chest expand, abdomen out,
//! heartbeat) whose weights ride in the character's SkelAnimation.

use super::ShotBasics;
use crate::clips::{dense_frames, write_heavy_layer, ClipPlan};
use crate::output::StagedOutput;
use fatigue_pxr::{AttrOptions, Pxr, PxrError, Specifier, Value, Variability};
use glam::Vec3;
use indicatif::ProgressBar;
use rayon::prelude::*;

/// One mesh's points over time.
pub struct PointsTrack<'a> {
    pub mesh_path: String,
    pub point_count: usize,
    /// Writes frame `f`'s points into the slice (length `point_count`).
    pub evaluate: Box<dyn Fn(usize, &mut [Vec3]) + Sync + Send + 'a>,
}

/// Frames computed in parallel before they are handed to pxr: enough to keep both cores
/// busy, few enough that memory stays flat (10k points x 64 frames = 7.7 MB).
const BATCH: usize = 64;

/// Declare `points` on every track's prim and author its samples for `frames` (an empty
/// range declares only: a clip manifest).
pub fn author_points(pxr: &Pxr<'_>, layer: &fatigue_pxr::Layer<'_>, tracks: &[PointsTrack<'_>], frames: std::ops::Range<usize>, progress: &ProgressBar) -> Result<(), PxrError> {
    for track in tracks {
        layer.over(pxr, &track.mesh_path)?;
        layer.attribute(pxr, &track.mesh_path, "points", "point3f[]", &AttrOptions::default())?;
    }
    let paths: Vec<_> = tracks.iter().map(|t| layer.attribute_path(pxr, &t.mesh_path, "points")).collect::<Result<_, _>>()?;
    let frame_list: Vec<usize> = frames.collect();
    for batch in frame_list.chunks(BATCH) {
        for (track, attr) in tracks.iter().zip(&paths) {
            let computed: Vec<Vec<Vec3>> = fatigue_pxr::detached(pxr.py, || {
                batch
                    .par_iter()
                    .map(|&f| {
                        let mut out = vec![Vec3::ZERO; track.point_count];
                        (track.evaluate)(f, &mut out);
                        out
                    })
                    .collect()
            });
            for (&f, points) in batch.iter().zip(&computed) {
                layer.set_time_sample(pxr, attr, f as f64, Value::Vec3fArray(points))?;
            }
        }
        progress.inc(batch.len() as u64);
    }
    Ok(())
}

/// The chest layer (or any layer of point tracks), straight or in value clips.
/// `extra` goes into customLayerData (the rest volumes the displacements are relative to).
#[allow(clippy::too_many_arguments)]
pub fn write_points_layer(pxr: &Pxr<'_>, staged: &mut StagedOutput, file: &str, basics: &ShotBasics, name: &str, tracks: &[PointsTrack<'_>], extra: Option<serde_json::Value>, plan: &ClipPlan, progress: &ProgressBar) -> Result<(), PxrError> {
    let prims: Vec<String> = tracks.iter().map(|t| t.mesh_path.clone()).collect();
    let mut write_static = |layer: &fatigue_pxr::Layer<'_>| -> Result<(), PxrError> {
        layer.set_metadata(pxr, &basics.metadata(name, extra.clone()))?;
        for p in &prims {
            layer.over(pxr, p)?;
        }
        Ok(())
    };
    let mut write_samples = |layer: &fatigue_pxr::Layer<'_>, frames: std::ops::Range<usize>| author_points(pxr, layer, tracks, dense_frames(&frames, basics.frame_count), progress);
    write_heavy_layer(pxr, staged, basics, name, file, plan, &prims, &mut write_static, &mut write_samples)
}

/// A blend-shape target to add to a mesh: sparse offsets in rest space.
pub struct ShapeTarget {
    pub name: String,
    pub point_indices: Vec<i32>,
    pub offsets: Vec<Vec3>,
}

/// Define BlendShape targets under `mesh_path` and bind the mesh's complete list
/// (existing names first, then ours): `skel:blendShapes` is one array, it does not merge.
pub fn author_blend_shapes(pxr: &Pxr<'_>, layer: &fatigue_pxr::Layer<'_>, mesh_path: &str, existing: &[(String, String)], added: &[ShapeTarget]) -> Result<Vec<String>, PxrError> {
    layer.over(pxr, mesh_path)?;
    layer.prepend_api_schemas(pxr, mesh_path, &["SkelBindingAPI"])?;
    let mut names: Vec<String> = existing.iter().map(|(n, _)| n.clone()).collect();
    let mut targets: Vec<String> = existing.iter().map(|(_, p)| p.clone()).collect();
    for shape in added {
        let prim = format!("{mesh_path}/{}", shape.name);
        layer.prim(pxr, &prim, Specifier::Def, Some("BlendShape"))?;
        layer.attribute_with_default(pxr, &prim, "offsets", "vector3f[]", &AttrOptions { variability: Some(Variability::Uniform), ..Default::default() }, Value::Vec3fArray(&shape.offsets))?;
        layer.attribute_with_default(pxr, &prim, "pointIndices", "int[]", &AttrOptions { variability: Some(Variability::Uniform), ..Default::default() }, Value::IntArray(&shape.point_indices))?;
        names.push(shape.name.clone());
        targets.push(prim);
    }
    layer.attribute_with_default(pxr, mesh_path, "skel:blendShapes", "token[]", &AttrOptions { variability: Some(Variability::Uniform), ..Default::default() }, Value::TokenArray(&names))?;
    let target_refs: Vec<&str> = targets.iter().map(String::as_str).collect();
    layer.relationship(pxr, mesh_path, "skel:blendShapeTargets", &target_refs)?;
    Ok(names)
}
