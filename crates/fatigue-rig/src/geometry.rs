//! Mesh helpers shared by regions, chest and organs: fan triangulation, normals, the
//! volume gradient, welding of coincident points and vertex neighbourhoods.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

/// Call `visit(face)` with the point indices of every usable face of a polygon mesh, in
/// order. Faces that name points out of range are skipped; the walk stops at the first face
/// that runs past the index buffer.
fn for_each_valid_face(
    point_count: usize,
    counts: &[i32],
    indices: &[i32],
    mut visit: impl FnMut(&[i32]),
) {
    let mut start = 0usize;
    for &count in counts {
        let end = start + count.max(0) as usize;
        if end > indices.len() {
            return;
        }
        let face = &indices[start..end];
        if face.iter().all(|&i| i >= 0 && (i as usize) < point_count) {
            visit(face);
        }
        start = end;
    }
}

/// Call `visit(a, b, c)` for every triangle of a fan-triangulated polygon mesh. Faces
/// that run past the index buffer or name points out of range are skipped.
pub fn for_each_triangle(
    point_count: usize,
    counts: &[i32],
    indices: &[i32],
    mut visit: impl FnMut(usize, usize, usize),
) {
    for_each_valid_face(point_count, counts, indices, |face| {
        for k in 1..face.len().saturating_sub(1) {
            visit(face[0] as usize, face[k] as usize, face[k + 1] as usize);
        }
    });
}

/// Area-weighted vertex normals (unit length; zero for isolated points).
pub fn vertex_normals(points: &[Vec3], counts: &[i32], indices: &[i32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; points.len()];
    for_each_triangle(points.len(), counts, indices, |a, b, c| {
        let n = (points[b] - points[a]).cross(points[c] - points[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    });
    for n in &mut normals {
        *n = n.normalize_or_zero();
    }
    normals
}

/// dV/dp for every point: how fast the enclosed volume grows when the point moves.
/// For a closed triangle fan around a point this is exactly a third of the summed face
/// area vectors (the divergence theorem differentiated by the point position).
pub fn volume_gradient(points: &[Vec3], counts: &[i32], indices: &[i32]) -> Vec<DVec3> {
    let mut gradient = vec![DVec3::ZERO; points.len()];
    for_each_triangle(points.len(), counts, indices, |a, b, c| {
        let (pa, pb, pc) = (
            points[a].as_dvec3(),
            points[b].as_dvec3(),
            points[c].as_dvec3(),
        );
        let area_vector = (pb - pa).cross(pc - pa) / 2.0;
        for v in [a, b, c] {
            gradient[v] += area_vector / 3.0;
        }
    });
    gradient
}

/// Points that sit at exactly the same position (seams split for UVs or normals) get
/// the same group, so that deformations never tear them apart.
pub struct Welding {
    /// Group of every point.
    pub group: Vec<u32>,
    pub group_count: usize,
}

impl Welding {
    pub fn new(points: &[Vec3]) -> Self {
        let mut by_position: HashMap<[u32; 3], u32> = HashMap::with_capacity(points.len());
        let mut group = Vec::with_capacity(points.len());
        for p in points {
            // +0.0 and -0.0 are the same place.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits);
            let next = by_position.len() as u32;
            group.push(*by_position.entry(key).or_insert(next));
        }
        Welding {
            group,
            group_count: by_position.len(),
        }
    }

    /// Sum a per-point quantity per group and hand every point its group's total.
    pub fn share_sum(&self, values: &mut [DVec3]) {
        let mut totals = vec![DVec3::ZERO; self.group_count];
        for (v, &g) in values.iter().zip(&self.group) {
            totals[g as usize] += *v;
        }
        for (v, &g) in values.iter_mut().zip(&self.group) {
            *v = totals[g as usize];
        }
    }

    /// Average a per-point scalar per group.
    pub fn share_mean(&self, values: &mut [f32]) {
        let mut totals = vec![(0.0f64, 0u32); self.group_count];
        for (v, &g) in values.iter().zip(&self.group) {
            totals[g as usize].0 += *v as f64;
            totals[g as usize].1 += 1;
        }
        for (v, &g) in values.iter_mut().zip(&self.group) {
            let (sum, n) = totals[g as usize];
            *v = (sum / n as f64) as f32;
        }
    }
}

/// Neighbouring points of every point (through face edges), welded seams included.
pub fn neighbours(
    points: &[Vec3],
    counts: &[i32],
    indices: &[i32],
    welding: &Welding,
) -> Vec<Vec<u32>> {
    let mut by_group: Vec<Vec<u32>> = vec![Vec::new(); welding.group_count];
    for_each_valid_face(points.len(), counts, indices, |face| {
        let count = face.len();
        for k in 0..count {
            let a = face[k] as usize;
            let b = face[(k + 1) % count] as usize;
            by_group[welding.group[a] as usize].push(b as u32);
            by_group[welding.group[b] as usize].push(a as u32);
        }
    });
    for list in &mut by_group {
        list.sort_unstable();
        list.dedup();
    }
    welding
        .group
        .iter()
        .map(|&g| by_group[g as usize].clone())
        .collect()
}

/// Smoothstep from 0 at `edge0` to 1 at `edge1` (either order).
pub fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    if edge0 == edge1 {
        return if x < edge0 { 0.0 } else { 1.0 };
    }
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
