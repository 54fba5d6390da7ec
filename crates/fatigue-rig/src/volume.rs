//! Enclosed volume of a polygon mesh.

use glam::Vec3;

use crate::geometry::for_each_triangle;

/// Signed volume enclosed by a closed polygon mesh (divergence theorem: the sum over
/// triangles of a . (b x c) / 6, polygons triangulated as fans). Positive when faces
/// are wound counter-clockwise seen from outside. Accumulated in f64 about the mesh's
/// first point, so large offsets from the origin cost no precision. Faces with
/// out-of-range indices are skipped; an open mesh gives a value that depends on where
/// its holes are.
pub fn enclosed_volume(points: &[Vec3], counts: &[i32], indices: &[i32]) -> f64 {
    let Some(origin) = points.first().map(|p| p.as_dvec3()) else {
        return 0.0;
    };
    let mut six_volume = 0.0f64;
    for_each_triangle(points.len(), counts, indices, |a, b, c| {
        let pa = points[a].as_dvec3() - origin;
        let pb = points[b].as_dvec3() - origin;
        let pc = points[c].as_dvec3() - origin;
        six_volume += pa.dot(pb.cross(pc));
    });
    six_volume / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube as six outward quads.
    fn cube() -> (Vec<Vec3>, Vec<i32>, Vec<i32>) {
        let points = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) + 10.0)
            .collect();
        let indices = vec![
            0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5,
        ];
        (points, vec![4; 6], indices)
    }

    #[test]
    fn unit_cube_encloses_one_and_flips_sign_when_inverted() {
        let (points, counts, mut indices) = cube();
        assert!((enclosed_volume(&points, &counts, &indices) - 1.0).abs() < 1e-9);
        for face in indices.chunks_mut(4) {
            face.reverse();
        }
        assert!((enclosed_volume(&points, &counts, &indices) + 1.0).abs() < 1e-9);
    }

    #[test]
    fn bad_faces_are_skipped_not_panicked_on() {
        let (points, mut counts, mut indices) = cube();
        indices[0] = 99;
        counts.push(7);
        let volume = enclosed_volume(&points, &counts, &indices);
        assert!(volume.is_finite());
        assert_eq!(enclosed_volume(&[], &[], &[]), 0.0);
    }
}
