//! anatomy.usdc: lungs, heart, rib cage and spine inside the torso.
//!
//! Authored with `purpose = "guide"` so final renders stay clean by default (usdview
//! shows them with guides on: the x-ray view). The organs are rigidly skinned to the
//! chest joint so they ride along with the motion, and the lungs and heart carry
//! time-sampled points from the same volumes that drive the skin.

use super::chest::{author_points, PointsTrack};
use super::ShotBasics;
use fatigue_pxr::{AttrOptions, Pxr, PxrError, Specifier, Value, Variability};
use glam::{DMat4, Vec3};
use indicatif::ProgressBar;
use std::path::Path;

pub struct Organ<'a> {
    pub name: String,
    pub face_vertex_counts: Vec<i32>,
    pub face_vertex_indices: Vec<i32>,
    pub color: [f32; 3],
    pub rest_points: Vec<Vec3>,
    /// Animated organs (lungs, heart) give their points per frame.
    pub animated: Option<Box<dyn Fn(usize, &mut [Vec3]) + Sync + Send + 'a>>,
}

/// How the organs attach to the character's skeleton.
pub struct OrganBinding {
    pub skeleton: String,
    /// Index of the chest joint in the skeleton's joint order.
    pub chest_joint: i32,
    /// The body mesh's geomBindTransform: organ points are in the same rest space.
    pub geom_bind_transform: DMat4,
}

pub fn anatomy_root(parent: &str) -> String {
    format!("{parent}/FatigueAnatomy")
}

pub fn write(pxr: &Pxr<'_>, path: &Path, basics: &ShotBasics, parent: &str, organs: Vec<Organ<'_>>, binding: Option<&OrganBinding>, progress: &ProgressBar) -> Result<(), PxrError> {
    let layer = basics.create_layer(pxr, path, "anatomy")?;
    let root = anatomy_root(parent);
    layer.over(pxr, parent)?;
    layer.prim(pxr, &root, Specifier::Def, Some("Xform"))?;
    let uniform = AttrOptions { variability: Some(Variability::Uniform), ..Default::default() };
    layer.attribute_with_default(pxr, &root, "purpose", "token", &uniform, Value::Token("guide"))?;
    if let Some(b) = binding {
        layer.prepend_api_schemas(pxr, &root, &["SkelBindingAPI"])?;
        layer.relationship(pxr, &root, "skel:skeleton", &[&b.skeleton])?;
    }
    let mut tracks = Vec::new();
    for organ in organs {
        let prim = format!("{root}/{}", organ.name);
        layer.prim(pxr, &prim, Specifier::Def, Some("Mesh"))?;
        layer.attribute_with_default(pxr, &prim, "faceVertexCounts", "int[]", &AttrOptions::default(), Value::IntArray(&organ.face_vertex_counts))?;
        layer.attribute_with_default(pxr, &prim, "faceVertexIndices", "int[]", &AttrOptions::default(), Value::IntArray(&organ.face_vertex_indices))?;
        layer.attribute_with_default(pxr, &prim, "points", "point3f[]", &AttrOptions::default(), Value::Vec3fArray(&organ.rest_points))?;
        layer.attribute_with_default(pxr, &prim, "subdivisionScheme", "token", &uniform, Value::Token("none"))?;
        let color = [Vec3::from(organ.color)];
        layer.attribute_with_default(pxr, &prim, "primvars:displayColor", "color3f[]", &AttrOptions { interpolation: Some("constant"), ..Default::default() }, Value::Vec3fArray(&color))?;
        let extent = extent_of(&organ.rest_points);
        layer.attribute_with_default(pxr, &prim, "extent", "float3[]", &AttrOptions::default(), Value::Vec3fArray(&extent))?;
        if let Some(b) = binding {
            layer.prepend_api_schemas(pxr, &prim, &["SkelBindingAPI"])?;
            let constant = |size| AttrOptions { interpolation: Some("constant"), element_size: Some(size), ..Default::default() };
            layer.attribute_with_default(pxr, &prim, "primvars:skel:jointIndices", "int[]", &constant(1), Value::IntArray(&[b.chest_joint]))?;
            layer.attribute_with_default(pxr, &prim, "primvars:skel:jointWeights", "float[]", &constant(1), Value::FloatArray(&[1.0]))?;
            layer.attribute_with_default(pxr, &prim, "primvars:skel:geomBindTransform", "matrix4d", &AttrOptions::default(), Value::Matrix4d(&b.geom_bind_transform))?;
        }
        if let Some(animated) = organ.animated {
            tracks.push(PointsTrack { mesh_path: prim, point_count: organ.rest_points.len(), evaluate: animated });
        }
    }
    author_points(pxr, &layer, &tracks, 0..basics.frame_count, 0.0, progress)?;
    layer.save()?;
    Ok(())
}

pub fn extent_of(points: &[Vec3]) -> [Vec3; 2] {
    let lo = points.iter().copied().fold(Vec3::splat(f32::INFINITY), Vec3::min);
    let hi = points.iter().copied().fold(Vec3::splat(f32::NEG_INFINITY), Vec3::max);
    if points.is_empty() { [Vec3::ZERO; 2] } else { [lo, hi] }
}
