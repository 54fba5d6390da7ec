//! Opening shot.usda, the chest points at a frame are exactly the rest points plus the
//! organ model's displacement for that frame's lung and heart volumes.

mod common;

use fatigue_author::pipeline::{author, features_of, AuthorRequest};
use fatigue_physiology::{Model, ParamOptions};
use glam::Vec3;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

#[test]
fn composed_chest_points_are_rest_plus_the_computed_displacement() {
    let base = common::default_base();
    let input = common::synthetic_capture(4.0, 8.0, 2.0, 11);
    let out = tempfile::tempdir().unwrap();
    let mut request =
        AuthorRequest::new(input.clone(), base.to_path_buf(), out.path().join("shot"));
    request.fps = Some(6.0);
    request.anatomy = false;
    request.droplets = false;
    request.chunk_frames = 0;
    let summary = author(&request).unwrap();

    // The same computation, stage by stage, outside the pipeline.
    let features = features_of(&input, &Default::default()).unwrap();
    let params = fatigue_physiology::compute(
        &features,
        &request.profile,
        &ParamOptions {
            fps: 6.0,
            start_s: summary.capture_start_s,
            frame_count: summary.frames,
            model: Model::Data,
        },
    )
    .unwrap();
    let character =
        fatigue_pxr::with_pxr(|pxr| fatigue_pxr::read_character(pxr, &base, None)).unwrap();
    let regions = fatigue_rig::regions::find_regions(&character, &Default::default()).unwrap();
    let mesh = &character.meshes[0];
    let chest =
        fatigue_rig::chest::ChestModel::fit(mesh, &regions[0], &character, &Default::default());

    let shot = out.path().join("shot/shot.usda");
    let mut checked = 0;
    fatigue_pxr::with_pxr(|pxr| {
        let stage = common::open_stage(pxr, &shot);
        let points = stage
            .call_method1("GetPrimAtPath", (mesh.path.as_str(),))
            .unwrap()
            .call_method1("GetAttribute", ("points",))
            .unwrap();
        for frame in (0..summary.frames).step_by(7) {
            let value = points.call_method1("Get", (frame as f64,)).unwrap();
            let arr = pxr
                .np
                .getattr("ascontiguousarray")
                .unwrap()
                .call1((value, "float32"))
                .unwrap();
            let got: Vec<f32> = bytemuck::pod_collect_to_vec(
                arr.call_method0("tobytes")
                    .unwrap()
                    .cast::<PyBytes>()
                    .unwrap()
                    .as_bytes(),
            );
            let mut expected = vec![Vec3::ZERO; mesh.points.len()];
            chest.displacement(
                params.lung_volume_l[frame] - params.lung_rest_volume_l,
                params.heart_volume_ml[frame] - params.heart_rest_volume_ml,
                &mut expected,
            );
            assert_eq!(
                got,
                bytemuck::cast_slice::<Vec3, f32>(&expected),
                "frame {frame}"
            );
            checked += 1;
        }
        Ok(())
    })
    .unwrap();
    assert!(checked > 5);
    // And it is not trivially the rest pose.
    let mut deep = vec![Vec3::ZERO; mesh.points.len()];
    chest.displacement(1.0, 0.0, &mut deep);
    assert!(deep
        .iter()
        .zip(&mesh.points)
        .any(|(a, b)| (*a - *b).length() > 1e-4));
}
