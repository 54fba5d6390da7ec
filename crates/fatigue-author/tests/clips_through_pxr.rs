//! Value clips on nested prims of one take compose to exactly what single layers give: the
//! SkelAnimation's joint samples (motion) and blend-shape weights (face), two clip sets on
//! the same prim, read through UsdSkel; the state layer's fatigue:* samples, whose clips sit
//! on the root prim above both; and the chest points on the mesh below it.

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

const FATIGUE_ATTRIBUTES: [&str; 11] = [
    "fatigue:heartRate",
    "fatigue:respirationRate",
    "fatigue:lungVolume",
    "fatigue:heartVolume",
    "fatigue:flush",
    "fatigue:sweat",
    "fatigue:activeSweatGlands",
    "fatigue:skinTemperature",
    "fatigue:exertion",
    "fatigue:mouthOpen",
    "fatigue:nostrilFlare",
];

/// What the composed shot says at one time, each part flattened to doubles.
#[derive(Debug, PartialEq)]
struct Composed {
    /// Every joint's local transform as UsdSkel computes it (16 doubles a joint).
    joints: Vec<f64>,
    blend_shape_weights: Vec<f64>,
    fatigue: Vec<f64>,
    chest_points: Vec<f64>,
}

impl Composed {
    fn parts(&self) -> [(&'static str, &[f64]); 4] {
        [
            ("joint transforms", &self.joints),
            ("blendShapeWeights", &self.blend_shape_weights),
            ("fatigue:*", &self.fatigue),
            ("chest points", &self.chest_points),
        ]
    }
}

/// `attribute.Get(t)`.
fn value_at<'py>(attribute: &Bound<'py, PyAny>, t: f64) -> Bound<'py, PyAny> {
    attribute.call_method1("Get", (t,)).unwrap()
}

/// The composed shot at every frame, then at every half frame (interpolation across seams).
fn composed(shot: &Path) -> Vec<(f64, Composed)> {
    fatigue_pxr::with_pxr(|pxr| {
        let skel = pxr.module("pxr.UsdSkel").unwrap();
        let stage = common::open_stage(pxr, shot);
        let prim_at = |path: &str| stage.call_method1("GetPrimAtPath", (path,)).unwrap();
        let anim_prim = prim_at("/Character/FatigueAnimation");
        let weights = anim_prim
            .call_method1("GetAttribute", ("blendShapeWeights",))
            .unwrap();
        let root = prim_at("/Character");
        let fatigue: Vec<_> = FATIGUE_ATTRIBUTES
            .iter()
            .map(|name| root.call_method1("GetAttribute", (*name,)).unwrap())
            .collect();
        let points = prim_at("/Character/Body")
            .call_method1("GetAttribute", ("points",))
            .unwrap();
        let anim = skel
            .getattr("Animation")
            .unwrap()
            .call1((&anim_prim,))
            .unwrap();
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
        let doubles = |value: Bound<'_, PyAny>, what: &str, t: f64| -> Vec<f64> {
            assert!(!value.is_none(), "{what} at {t}");
            pxr.np
                .getattr("ascontiguousarray")
                .unwrap()
                .call1((value, "float64"))
                .unwrap()
                .call_method0("ravel")
                .unwrap()
                .extract::<Vec<f64>>()
                .unwrap()
        };
        let frames = (0..=end as usize).map(|f| f as f64);
        let halves = (0..end as usize).map(|f| f as f64 + 0.5);
        Ok(frames
            .chain(halves)
            .map(|t| {
                let xforms = query
                    .call_method1("ComputeJointLocalTransforms", (t,))
                    .unwrap();
                let state = FATIGUE_ATTRIBUTES
                    .iter()
                    .zip(&fatigue)
                    .map(|(name, attr)| {
                        let value = value_at(attr, t);
                        assert!(!value.is_none(), "{name} at {t}");
                        value.extract::<f64>().unwrap()
                    })
                    .collect();
                (
                    t,
                    Composed {
                        joints: doubles(xforms, "joint transforms", t),
                        blend_shape_weights: doubles(value_at(&weights, t), "blendShapeWeights", t),
                        fatigue: state,
                        chest_points: doubles(value_at(&points, t), "chest points", t),
                    },
                )
            })
            .collect())
    })
    .unwrap()
}

#[test]
fn clips_on_nested_prims_equal_single_layers() {
    let single_dir = tempfile::tempdir().unwrap();
    let clipped_dir = tempfile::tempdir().unwrap();
    let single = shot(0, &single_dir.path().join("shot"));
    let clipped = shot(7, &clipped_dir.path().join("shot"));
    let clips = clipped_dir.path().join("shot/clips");
    for layer in ["motion", "face", "state", "chest"] {
        assert!(clips.join(format!("{layer}.0000.usdc")).exists(), "{layer}");
        assert!(
            clips.join(format!("{layer}.manifest.usda")).exists(),
            "{layer}"
        );
    }
    assert!(!single_dir.path().join("shot/clips").exists());

    let a = composed(&single);
    let b = composed(&clipped);
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 2 * 40, "{} times", a.len());
    for ((t, x), (_, y)) in a.iter().zip(&b) {
        for ((what, p), (_, q)) in x.parts().into_iter().zip(y.parts()) {
            assert_eq!(p.len(), q.len(), "{what} at {t}");
            if t.fract() == 0.0 {
                // On frames the samples themselves: exact.
                assert_eq!(p, q, "{what} at {t}");
            } else {
                // Between frames USD interpolates in clip time vs stage time.
                for (u, v) in p.iter().zip(q) {
                    assert!(
                        (u - v).abs() <= 1e-5 * u.abs().max(1.0),
                        "{what} at {t}: {u} vs {v}"
                    );
                }
            }
        }
    }
    // Each part changes over the take, so the comparison compares animation.
    let first = &a[0].1;
    for (k, (what, values)) in first.parts().into_iter().enumerate() {
        assert!(
            a.iter().any(|(_, c)| c.parts()[k].1 != values),
            "{what} never changes"
        );
    }
}

#[test]
fn assembling_without_a_motion_state_or_face_chunk_is_a_clear_error() {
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
    // Every other chunk; then a chunk missing from any of these layers is named, and with
    // all of them there the assembly goes through.
    let mut rest = request(7, &out);
    rest.part = RunPart::Chunks(7..usize::MAX);
    author(&rest).unwrap();
    for layer in ["motion", "state", "face"] {
        let chunk = format!("clips/{layer}.0001.usdc");
        let kept = std::fs::read(out.join(&chunk)).unwrap();
        std::fs::remove_file(out.join(&chunk)).unwrap();
        let message = author(&assemble).unwrap_err().to_string();
        assert!(message.contains(&format!("{chunk}: missing")), "{message}");
        std::fs::write(out.join(&chunk), kept).unwrap();
    }
    author(&assemble).unwrap();
}
