//! The SkelAnimation's joint samples in value clips compose, through UsdSkel, to exactly the
//! joint transforms a single motion layer gives, and the face's blend-shape weights on the
//! same prim still resolve.

mod common;

use fatigue_author::pipeline::{author, AuthorRequest, MotionSource, RunPart};
use fatigue_motion::procedural::MotionOptions;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

fn shot(chunk_frames: usize, out: &Path) -> PathBuf {
    author(&request(chunk_frames, out)).unwrap();
    out.join("shot.usda")
}

fn request(chunk_frames: usize, out: &Path) -> AuthorRequest {
    let input = common::synthetic_capture(2.0, 6.0, 2.0, 5);
    let mut request = AuthorRequest::new(input, common::default_base(), out.to_path_buf());
    request.fps = Some(6.0);
    request.motion = MotionSource::Procedural(MotionOptions {
        fps: 6.0,
        idle_s: 1.0,
        exercise_s: 6.0,
        cooldown_s: 1.0,
        ..MotionOptions::default()
    });
    request.anatomy = false;
    request.droplets = false;
    request.chunk_frames = chunk_frames;
    request
}

/// Per frame, every joint's local transform as UsdSkel computes it (16 doubles a joint).
fn joint_transforms(shot: &Path) -> Vec<Vec<f64>> {
    fatigue_pxr::with_pxr(|pxr| {
        let skel = pxr.module("pxr.UsdSkel").unwrap();
        let stage = common::open_stage(pxr, shot);
        let prim = stage
            .call_method1("GetPrimAtPath", ("/Character/FatigueAnimation",))
            .unwrap();
        // The face layer's blend-shape weights live on the same prim, outside the clips.
        let weights = prim
            .call_method1("GetAttribute", ("blendShapeWeights",))
            .unwrap();
        let anim = skel.getattr("Animation").unwrap().call1((&prim,)).unwrap();
        let query = skel
            .getattr("Cache")
            .unwrap()
            .call0()
            .unwrap()
            .call_method1("GetAnimQuery", (anim,))
            .unwrap();
        assert!(query.is_truthy().unwrap(), "UsdSkel finds the animation");
        let end: f64 = stage
            .call_method0("GetEndTimeCode")
            .unwrap()
            .extract()
            .unwrap();
        let frames = (0..=end as usize).map(|f| f as f64);
        // Half frames too: interpolation across chunk seams.
        let halves = (0..end as usize).map(|f| f as f64 + 0.5);
        Ok(frames
            .chain(halves)
            .map(|t| {
                let xforms = query
                    .call_method1("ComputeJointLocalTransforms", (t,))
                    .unwrap();
                let flat = pxr
                    .np
                    .getattr("ascontiguousarray")
                    .unwrap()
                    .call1((xforms, "float64"))
                    .unwrap()
                    .call_method0("ravel")
                    .unwrap();
                let mut values = flat.extract::<Vec<f64>>().unwrap();
                let w = weights.call_method1("Get", (t,)).unwrap();
                assert!(!w.is_none(), "blend-shape weights at {t}");
                let w = pxr
                    .np
                    .getattr("ascontiguousarray")
                    .unwrap()
                    .call1((w, "float64"))
                    .unwrap();
                values.extend(w.extract::<Vec<f64>>().unwrap());
                values
            })
            .collect())
    })
    .unwrap()
}

#[test]
fn joint_motion_in_value_clips_equals_one_layer() {
    let single_dir = tempfile::tempdir().unwrap();
    let clipped_dir = tempfile::tempdir().unwrap();
    let single = shot(0, &single_dir.path().join("shot"));
    let clipped = shot(7, &clipped_dir.path().join("shot"));
    let clips = clipped_dir.path().join("shot/clips");
    assert!(clips.join("motion.0000.usdc").exists());
    assert!(clips.join("motion.manifest.usda").exists());
    assert!(!single_dir.path().join("shot/clips").exists());

    let a = joint_transforms(&single);
    let b = joint_transforms(&clipped);
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 2 * 40, "{} times", a.len());
    let frames = a.len().div_ceil(2);
    let mut moved = false;
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.len(), y.len());
        if k < frames {
            // On frames the samples themselves: exact.
            assert_eq!(x, y, "time index {k}");
        } else {
            // Between frames USD interpolates in clip time vs stage time.
            for (p, q) in x.iter().zip(y) {
                assert!(
                    (p - q).abs() <= 1e-5 * p.abs().max(1.0),
                    "time index {k}: {p} vs {q}"
                );
            }
        }
        moved |= x != &a[0];
    }
    assert!(moved, "the joints move, so the comparison compares motion");
}

#[test]
fn assembling_without_a_motion_chunk_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shot");
    // Frames 0..7 only: the first chunk of every chunked layer, motion's among them.
    let mut first = request(7, &out);
    first.part = RunPart::Chunks(0..7);
    author(&first).unwrap();
    assert!(out.join("clips/motion.0000.usdc").exists());
    let mut assemble = request(7, &out);
    assemble.part = RunPart::Assemble;
    let message = author(&assemble).unwrap_err().to_string();
    assert!(message.contains(".0001.usdc: missing"), "{message}");
    // Every other chunk, then the assembly goes through.
    let mut rest = request(7, &out);
    rest.part = RunPart::Chunks(7..usize::MAX);
    author(&rest).unwrap();
    std::fs::remove_file(out.join("clips/motion.0001.usdc")).unwrap();
    let message = author(&assemble).unwrap_err().to_string();
    assert!(message.contains("motion.0001.usdc: missing"), "{message}");
}
