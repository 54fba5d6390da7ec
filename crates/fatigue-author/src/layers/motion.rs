//! motion.usdc: the character's one SkelAnimation, bound on the SkelRoot.
//!
//! A skeleton plays one SkelAnimation (FACTS.md, Blender): joint motion lives here and
//! the blend-shape channels (face, optional chest shapes) are authored on the same prim
//! by their own layers. Translations, rotations and scales are always all authored with
//! the length of `joints` — Hydra 2 drops the geometry otherwise (OpenUSD issue 3873).

use super::ShotBasics;
use fatigue_motion::SkelAnimation;
use fatigue_pxr::{AttrOptions, Layer, Pxr, PxrError, Specifier, Value, Variability};
use glam::{Quat, Vec3};
use indicatif::ProgressBar;
use std::path::Path;

/// Where the animation prim goes for a SkelRoot.
pub fn animation_path(skel_root: &str) -> String {
    format!("{skel_root}/FatigueAnimation")
}

/// The rest pose as a one-frame animation (a shot without mocap still binds an animation,
/// so face and chest blend-shape weights have somewhere to live).
pub fn rest_pose(skeleton: &fatigue_rig::Skeleton) -> SkelAnimation {
    let mut translations = Vec::new();
    let mut rotations = Vec::new();
    let mut scales = Vec::new();
    for m in &skeleton.rest_transforms {
        let (s, r, t) = m.to_scale_rotation_translation();
        translations.push(t.as_vec3());
        rotations.push(r.as_quat().normalize());
        scales.push(s.as_vec3());
    }
    SkelAnimation {
        joints: skeleton.joints.clone(),
        fps: 24.0,
        start_frame: 0.0,
        translations: vec![translations],
        rotations: vec![rotations],
        scales: vec![scales],
    }
}

pub fn write(
    pxr: &Pxr<'_>,
    path: &Path,
    basics: &ShotBasics,
    skel_root: &str,
    animation: &SkelAnimation,
    progress: &ProgressBar,
) -> Result<(), PxrError> {
    let layer = basics.create_layer(pxr, path, "motion")?;
    author(pxr, &layer, skel_root, animation, progress)?;
    layer.save()?;
    Ok(())
}

pub fn author(
    pxr: &Pxr<'_>,
    layer: &Layer<'_>,
    skel_root: &str,
    animation: &SkelAnimation,
    progress: &ProgressBar,
) -> Result<(), PxrError> {
    let anim = animation_path(skel_root);
    layer.prim(pxr, &anim, Specifier::Def, Some("SkelAnimation"))?;
    let uniform = AttrOptions {
        variability: Some(Variability::Uniform),
        ..Default::default()
    };
    layer.attribute_with_default(
        pxr,
        &anim,
        "joints",
        "token[]",
        &uniform,
        Value::TokenArray(&animation.joints),
    )?;
    for (name, type_name) in [
        ("translations", "float3[]"),
        ("rotations", "quatf[]"),
        ("scales", "half3[]"),
    ] {
        layer.attribute(pxr, &anim, name, type_name, &AttrOptions::default())?;
    }
    let frames = animation.frame_count();
    if frames == 1 {
        // Static pose: defaults, no samples.
        layer.set_default(
            pxr,
            &anim,
            "translations",
            Value::Vec3fArray(&animation.translations[0]),
        )?;
        layer.set_default(
            pxr,
            &anim,
            "rotations",
            Value::QuatfArray(&animation.rotations[0]),
        )?;
        layer.set_default(
            pxr,
            &anim,
            "scales",
            Value::Half3Array(&animation.scales[0]),
        )?;
    } else {
        let t = layer.attribute_path(pxr, &anim, "translations")?;
        let r = layer.attribute_path(pxr, &anim, "rotations")?;
        let s = layer.attribute_path(pxr, &anim, "scales")?;
        for f in 0..frames {
            let time = animation.start_frame + f as f64;
            layer.set_time_sample(pxr, &t, time, Value::Vec3fArray(&animation.translations[f]))?;
            let rotations: Vec<Quat> = animation.rotations[f]
                .iter()
                .map(|q| q.normalize())
                .collect();
            layer.set_time_sample(pxr, &r, time, Value::QuatfArray(&rotations))?;
            let scales: &[Vec3] = &animation.scales[f];
            layer.set_time_sample(pxr, &s, time, Value::Half3Array(scales))?;
            progress.inc(1);
        }
    }
    bind(pxr, layer, skel_root, &anim)
}

/// `skel:animationSource` on the SkelRoot (safer across usdview versions than on the
/// Skeleton itself: OpenUSD issue 2621).
pub fn bind(pxr: &Pxr<'_>, layer: &Layer<'_>, skel_root: &str, anim: &str) -> Result<(), PxrError> {
    layer.over(pxr, skel_root)?;
    layer.prepend_api_schemas(pxr, skel_root, &["SkelBindingAPI"])?;
    layer.relationship(pxr, skel_root, "skel:animationSource", &[anim])
}

/// Blend-shape channels on the animation prim (one array of names, one of weights per frame).
pub fn author_weights(
    pxr: &Pxr<'_>,
    layer: &Layer<'_>,
    skel_root: &str,
    names: &[String],
    weights_at: &dyn Fn(usize, &mut [f32]),
    frames: &[usize],
) -> Result<(), PxrError> {
    let anim = animation_path(skel_root);
    layer.prim(pxr, &anim, Specifier::Def, Some("SkelAnimation"))?;
    let uniform = AttrOptions {
        variability: Some(Variability::Uniform),
        ..Default::default()
    };
    layer.attribute_with_default(
        pxr,
        &anim,
        "blendShapes",
        "token[]",
        &uniform,
        Value::TokenArray(names),
    )?;
    layer.attribute(
        pxr,
        &anim,
        "blendShapeWeights",
        "float[]",
        &AttrOptions::default(),
    )?;
    let attr = layer.attribute_path(pxr, &anim, "blendShapeWeights")?;
    let mut w = vec![0.0f32; names.len()];
    for &f in frames {
        weights_at(f, &mut w);
        layer.set_time_sample(pxr, &attr, f as f64, Value::FloatArray(&w))?;
    }
    bind(pxr, layer, skel_root, &anim)
}
