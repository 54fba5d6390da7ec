//! The procedural character: skeleton consistency, skin weights, closed outward mesh,
//! vertex budget, UVs and face shapes.

use std::collections::HashMap;
use std::time::Instant;

use fatigue_rig::procedural::{build, skeleton, CharacterOptions, Sex, PROCEDURAL_JOINTS};
use fatigue_rig::volume::enclosed_volume;
use fatigue_rig::{Character, Interpolation};

fn options(vertices: usize) -> CharacterOptions {
    CharacterOptions {
        vertices,
        ..CharacterOptions::default()
    }
}

#[test]
fn skeleton_has_the_procedural_joints_and_consistent_transforms() {
    for sex in [Sex::Male, Sex::Female] {
        let skel = skeleton(&CharacterOptions {
            sex,
            ..CharacterOptions::default()
        });
        assert_eq!(skel.path, "/Character/Skeleton");
        assert_eq!(
            skel.joints,
            PROCEDURAL_JOINTS
                .iter()
                .map(|j| j.to_string())
                .collect::<Vec<_>>()
        );
        assert_eq!(skel.bind_transforms.len(), skel.joints.len());
        assert_eq!(skel.rest_transforms.len(), skel.joints.len());
        for j in 0..skel.joints.len() {
            let parent = skel.parent_of(j);
            if j > 0 {
                assert!(
                    parent.is_some_and(|p| p < j),
                    "joint {} must follow its parent",
                    skel.joints[j]
                );
            }
            let composed = match parent {
                Some(p) => skel.bind_transforms[p] * skel.rest_transforms[j],
                None => skel.rest_transforms[j],
            };
            let error = (composed - skel.bind_transforms[j])
                .to_cols_array()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                error < 1e-9,
                "bind != parent * rest for {} (error {error})",
                skel.joints[j]
            );
        }
        let position = |name: &str| {
            let j = skel.joints.iter().position(|p| p.ends_with(name)).unwrap();
            skel.bind_transforms[j].w_axis.truncate()
        };
        // T-pose, Y up, facing +Z, left is +X.
        assert!(position("LeftHand").x > 0.6 && position("RightHand").x < -0.6);
        assert!((position("LeftHand").y - position("LeftArm").y).abs() < 0.02);
        assert!(position("Head").y > 1.5 && position("Head").y < 1.78);
        assert!(position("LeftToeBase").z > position("LeftFoot").z);
        assert!(position("LeftFoot").y > 0.0 && position("LeftFoot").y < 0.1);
    }
}

fn edge_face_counts(counts: &[i32], indices: &[i32]) -> HashMap<(i32, i32), (u32, u32)> {
    // (a, b) with a < b -> (times seen as a->b, times seen as b->a)
    let mut edges: HashMap<(i32, i32), (u32, u32)> = HashMap::new();
    let mut start = 0;
    for &count in counts {
        let face = &indices[start..start + count as usize];
        for k in 0..face.len() {
            let (a, b) = (face[k], face[(k + 1) % face.len()]);
            let entry = edges.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                entry.0 += 1;
            } else {
                entry.1 += 1;
            }
        }
        start += count as usize;
    }
    edges
}

fn check_character(character: &Character, target: usize) {
    assert_eq!(character.root, "/Character");
    assert_eq!(character.meshes.len(), 1);
    let mesh = &character.meshes[0];
    assert_eq!(mesh.path, "/Character/Body");
    let n = mesh.points.len();
    let deviation = (n as f64 - target as f64).abs() / target as f64;
    eprintln!(
        "target {target} vertices: built {n} ({:.1} % off), {} faces",
        deviation * 100.0,
        mesh.face_vertex_counts.len()
    );
    assert!(
        deviation < 0.2,
        "vertex count {n} is not within 20 % of {target}"
    );

    // Closed and consistently oriented: every edge in exactly two faces, once each way.
    for ((a, b), (forward, backward)) in
        edge_face_counts(&mesh.face_vertex_counts, &mesh.face_vertex_indices)
    {
        assert!(
            forward == 1 && backward == 1,
            "edge {a}-{b} is used {forward}+{backward} times"
        );
    }
    let volume = enclosed_volume(
        &mesh.points,
        &mesh.face_vertex_counts,
        &mesh.face_vertex_indices,
    );
    eprintln!("enclosed volume {volume:.4} m^3");
    // A 75 kg body is about 0.075 m^3; overlapping parts at the joints add a little.
    assert!(volume > 0.05 && volume < 0.12, "volume {volume}");

    let min_y = mesh.points.iter().map(|p| p.y).fold(f32::MAX, f32::min);
    assert!(
        min_y.abs() < 0.01,
        "feet should stand on y = 0, lowest point {min_y}"
    );

    let skin = mesh.skinning.as_ref().unwrap();
    assert_eq!(skin.element_size, 4);
    assert_eq!(skin.joint_indices.len(), n * 4);
    assert_eq!(skin.joint_weights.len(), n * 4);
    for v in 0..n {
        let w = &skin.joint_weights[v * 4..v * 4 + 4];
        let sum: f32 = w.iter().sum();
        assert!(
            (sum - 1.0).abs() < 1e-5,
            "weights of vertex {v} sum to {sum}"
        );
        assert!(
            w.windows(2).all(|p| p[0] >= p[1]),
            "weights of vertex {v} are not sorted: {w:?}"
        );
        for &j in &skin.joint_indices[v * 4..v * 4 + 4] {
            assert!(j >= 0 && (j as usize) < PROCEDURAL_JOINTS.len());
        }
    }

    let (normals, interpolation) = mesh.normals.as_ref().unwrap();
    assert_eq!(*interpolation, Interpolation::Vertex);
    assert_eq!(normals.len(), n);
    assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-3));

    let uv = mesh.uv.as_ref().unwrap();
    assert_eq!(uv.interpolation, Interpolation::FaceVarying);
    assert_eq!(
        uv.indices.as_ref().unwrap().len(),
        mesh.face_vertex_indices.len()
    );
    assert!(uv
        .values
        .iter()
        .all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y)));

    for name in ["chest", "abdomen", "face"] {
        let subset = mesh.subsets.iter().find(|s| s.name == name).unwrap();
        assert!(!subset.indices.is_empty(), "subset {name} is empty");
    }
    for name in ["jawOpen", "nostrilFlare"] {
        let shape = mesh.blend_shapes.iter().find(|s| s.name == name).unwrap();
        let indices = shape.point_indices.as_ref().unwrap();
        assert_eq!(indices.len(), shape.offsets.len());
        assert!(!indices.is_empty(), "{name} moves nothing");
        assert!(indices.len() < n / 10, "{name} should be sparse");
        let largest = shape.offsets.iter().map(|o| o.length()).fold(0.0, f32::max);
        assert!(
            largest > 0.001 && largest < 0.05,
            "{name} largest offset {largest} m"
        );
        // Face shapes move only points on the head.
        assert!(indices.iter().all(|&i| mesh.points[i as usize].y > 1.5));
    }
}

#[test]
fn procedural_body_is_closed_outward_weighted_and_on_budget() {
    for target in [3_000, 10_000] {
        check_character(&build(&options(target)), target);
    }
}

#[test]
fn procedural_body_at_fifty_thousand_vertices() {
    let started = Instant::now();
    let character = build(&options(50_000));
    eprintln!(
        "built 50k-vertex character in {:.3} s (this profile)",
        started.elapsed().as_secs_f64()
    );
    check_character(&character, 50_000);
}

#[test]
fn height_mass_and_sex_shape_the_body() {
    let volume_of = |o: &CharacterOptions| {
        let m = &build(o).meshes[0];
        enclosed_volume(&m.points, &m.face_vertex_counts, &m.face_vertex_indices)
    };
    let base = CharacterOptions {
        vertices: 4_000,
        ..CharacterOptions::default()
    };
    let heavy = CharacterOptions {
        mass_kg: 100.0,
        ..base
    };
    let tall = CharacterOptions {
        height_m: 1.95,
        ..base
    };
    let female = CharacterOptions {
        sex: Sex::Female,
        mass_kg: 62.0,
        height_m: 1.65,
        ..base
    };
    let (v_base, v_heavy, v_female) = (volume_of(&base), volume_of(&heavy), volume_of(&female));
    assert!(
        v_heavy > v_base * 1.15,
        "heavier should be bigger: {v_heavy} vs {v_base}"
    );
    assert!(
        v_female < v_base,
        "a 62 kg, 1.65 m body should be smaller: {v_female} vs {v_base}"
    );
    let top = build(&tall).meshes[0]
        .points
        .iter()
        .map(|p| p.y)
        .fold(f32::MIN, f32::max);
    assert!(
        (top - 1.95).abs() < 0.05,
        "top of the head at {top} for a 1.95 m character"
    );
    // Same options, same bits.
    let a = build(&base);
    let b = build(&base);
    assert_eq!(a.meshes[0].points, b.meshes[0].points);
}
