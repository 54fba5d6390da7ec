//! Closed tubes swept from elliptic cross-sections: the building block of the procedural body.
//!
//! A tube is a stack of rings (ellipses in the plane spanned by `u` and `v`) along a
//! straight axis, closed at both ends by shrinking rings and a pole, so every edge is
//! shared by exactly two faces. Faces are wound so that their normals point outward.

use glam::{Vec2, Vec3};

/// One key cross-section: centre, and half-extents along the tube's `u` and `v` axes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Key {
    /// Position along the tube axis.
    pub s: f32,
    /// Centre offset in the (u, v) plane.
    pub offset: Vec2,
    pub half_u: f32,
    pub half_v: f32,
}

impl Key {
    pub const fn new(s: f32, half_u: f32, half_v: f32, offset_v: f32) -> Self {
        Key {
            s,
            offset: Vec2::new(0.0, offset_v),
            half_u,
            half_v,
        }
    }
    pub fn scaled(self, length: f32, girth: f32) -> Self {
        Key {
            s: self.s * length,
            offset: self.offset * length,
            half_u: self.half_u * length * girth,
            half_v: self.half_v * length * girth,
        }
    }
}

/// A tube along `axis` starting at `origin`; keys are in metres along the axis.
#[derive(Debug, Clone)]
pub(crate) struct TubeSpec {
    pub origin: Vec3,
    pub axis: Vec3,
    pub u: Vec3,
    pub v: Vec3,
    pub keys: Vec<Key>,
    /// Cap depth at each end as a fraction of the end section's smaller half-extent
    /// (1 = a hemisphere; less = a flatter dome).
    pub start_cap: f32,
    pub end_cap: f32,
}

/// A tube's geometry with the faceVarying UVs of its own chart.
pub(crate) struct TubeMesh {
    pub points: Vec<Vec3>,
    pub face_vertex_counts: Vec<i32>,
    pub face_vertex_indices: Vec<i32>,
    pub uv_values: Vec<Vec2>,
    /// One entry per face-vertex, indexing `uv_values`.
    pub uv_indices: Vec<i32>,
}

impl TubeSpec {
    pub fn length(&self) -> f32 {
        self.keys.last().map(|k| k.s).unwrap_or(0.0) - self.keys.first().map(|k| k.s).unwrap_or(0.0)
    }

    /// Mean ellipse circumference over the keys (Ramanujan's first approximation).
    pub fn mean_circumference(&self) -> f32 {
        let sum: f32 = self
            .keys
            .iter()
            .map(|k| {
                std::f32::consts::PI
                    * (3.0 * (k.half_u + k.half_v)
                        - ((3.0 * k.half_u + k.half_v) * (k.half_u + 3.0 * k.half_v)).sqrt())
            })
            .sum();
        sum / self.keys.len().max(1) as f32
    }

    /// Ring and around counts for a target edge length.
    pub fn resolution(&self, edge: f32) -> (usize, usize) {
        let around = ((self.mean_circumference() / edge / 4.0).round() as usize).max(2) * 4;
        let rings = ((self.length() / edge).round() as usize).max(4);
        (rings, around)
    }

    /// Cap rings added at each end (a quarter circle of rings, then the pole).
    pub fn cap_rings(around: usize) -> usize {
        (around / 8).clamp(2, 8)
    }

    /// Number of vertices `build` produces for a given edge length.
    pub fn vertex_count(&self, edge: f32) -> usize {
        let (rings, around) = self.resolution(edge);
        (rings + 2 * (Self::cap_rings(around) - 1)) * around + 2
    }

    /// The cross-section at axis position `s` (Catmull-Rom through the keys, so the
    /// silhouette is smooth rather than faceted at every key).
    fn section(&self, s: f32) -> Key {
        let keys = &self.keys;
        let last = keys.len() - 1;
        let mut i = 0;
        while i + 1 < last && s > keys[i + 1].s {
            i += 1;
        }
        let (k1, k2) = (keys[i], keys[i + 1]);
        let k0 = if i == 0 { k1 } else { keys[i - 1] };
        let k3 = if i + 2 > last { k2 } else { keys[i + 2] };
        let t = ((s - k1.s) / (k2.s - k1.s).max(1e-9)).clamp(0.0, 1.0);
        let spline = |a: f32, b: f32, c: f32, d: f32| {
            let t2 = t * t;
            let t3 = t2 * t;
            0.5 * (2.0 * b
                + (c - a) * t
                + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2
                + (3.0 * b - a - 3.0 * c + d) * t3)
        };
        // Clamp between neighbouring keys so the spline never overshoots into a bulge.
        let bounded = |a: f32, b: f32, c: f32, d: f32| spline(a, b, c, d).clamp(b.min(c), b.max(c));
        Key {
            s,
            offset: Vec2::new(
                bounded(k0.offset.x, k1.offset.x, k2.offset.x, k3.offset.x),
                bounded(k0.offset.y, k1.offset.y, k2.offset.y, k3.offset.y),
            ),
            half_u: bounded(k0.half_u, k1.half_u, k2.half_u, k3.half_u).max(1e-4),
            half_v: bounded(k0.half_v, k1.half_v, k2.half_v, k3.half_v).max(1e-4),
        }
    }

    fn ring_point(&self, key: &Key, axial: f32, scale: f32, theta: f32) -> Vec3 {
        self.origin
            + self.axis * axial
            + self.u * (key.offset.x + scale * key.half_u * theta.cos())
            + self.v * (key.offset.y + scale * key.half_v * theta.sin())
    }

    /// Sweep the tube; its UV chart fills `uv_rect` = (min, max).
    pub fn build(&self, edge: f32, uv_rect: (Vec2, Vec2)) -> TubeMesh {
        use std::f32::consts::{FRAC_PI_2, TAU};
        let (rings, around) = self.resolution(edge);
        let caps = Self::cap_rings(around);
        let s0 = self.keys[0].s;
        let s1 = self.keys[self.keys.len() - 1].s;

        // Rings from the start cap through the body to the end cap, as (key, axial, scale).
        let mut ring_specs: Vec<(Key, f32, f32)> = Vec::new();
        let first = self.section(s0);
        let last = self.section(s1);
        let start_depth = self.start_cap * first.half_u.min(first.half_v);
        let end_depth = self.end_cap * last.half_u.min(last.half_v);
        for c in (1..caps).rev() {
            let phi = FRAC_PI_2 * c as f32 / caps as f32;
            ring_specs.push((first, s0 - start_depth * phi.sin(), phi.cos()));
        }
        for r in 0..rings {
            let s = s0 + (s1 - s0) * r as f32 / (rings - 1) as f32;
            ring_specs.push((self.section(s), s, 1.0));
        }
        for c in 1..caps {
            let phi = FRAC_PI_2 * c as f32 / caps as f32;
            ring_specs.push((last, s1 + end_depth * phi.sin(), phi.cos()));
        }

        let ring_count = ring_specs.len();
        let mut points = Vec::with_capacity(ring_count * around + 2);
        let start_pole = self.origin
            + self.axis * (s0 - start_depth)
            + self.u * first.offset.x
            + self.v * first.offset.y;
        let end_pole = self.origin
            + self.axis * (s1 + end_depth)
            + self.u * last.offset.x
            + self.v * last.offset.y;
        points.push(start_pole);
        for (key, axial, scale) in &ring_specs {
            for c in 0..around {
                let theta = TAU * c as f32 / around as f32;
                points.push(self.ring_point(key, *axial, *scale, theta));
            }
        }
        points.push(end_pole);
        let end_index = (points.len() - 1) as i32;
        let vertex = |ring: usize, col: usize| (1 + ring * around + col % around) as i32;

        // UVs: a (around + 1) x ring_count grid (the seam column is duplicated), plus poles.
        let (uv_min, uv_max) = uv_rect;
        let mut uv_values = Vec::with_capacity(ring_count * (around + 1) + 2);
        for r in 0..ring_count {
            for c in 0..=around {
                let t = Vec2::new(
                    c as f32 / around as f32,
                    (r as f32 + 1.0) / (ring_count as f32 + 1.0),
                );
                uv_values.push(uv_min + (uv_max - uv_min) * t);
            }
        }
        let uv_start_pole = uv_values.len() as i32;
        uv_values.push(uv_min + (uv_max - uv_min) * Vec2::new(0.5, 0.0));
        uv_values.push(uv_min + (uv_max - uv_min) * Vec2::new(0.5, 1.0));
        let uv = |ring: usize, col: usize| (ring * (around + 1) + col) as i32;

        let mut counts = Vec::new();
        let mut indices = Vec::new();
        let mut uv_indices = Vec::new();
        // Winding: with u x v = axis, increasing theta runs counter-clockwise seen from the
        // end of the axis, so (ring r, col c) -> (r, c+1) -> (r+1, c+1) -> (r+1, c) faces outward.
        for c in 0..around {
            counts.push(3);
            indices.extend([0, vertex(0, c + 1), vertex(0, c)]);
            uv_indices.extend([uv_start_pole, uv(0, c + 1), uv(0, c)]);
        }
        for r in 0..ring_count - 1 {
            for c in 0..around {
                counts.push(4);
                indices.extend([
                    vertex(r, c),
                    vertex(r, c + 1),
                    vertex(r + 1, c + 1),
                    vertex(r + 1, c),
                ]);
                uv_indices.extend([uv(r, c), uv(r, c + 1), uv(r + 1, c + 1), uv(r + 1, c)]);
            }
        }
        let last_ring = ring_count - 1;
        for c in 0..around {
            counts.push(3);
            indices.extend([vertex(last_ring, c), vertex(last_ring, c + 1), end_index]);
            uv_indices.extend([uv(last_ring, c), uv(last_ring, c + 1), uv_start_pole + 1]);
        }
        let mut mesh = TubeMesh {
            points,
            face_vertex_counts: counts,
            face_vertex_indices: indices,
            uv_values,
            uv_indices,
        };
        // The handedness of (u, v, axis) decides the winding; flip when the frame is left-handed.
        if self.u.cross(self.v).dot(self.axis) < 0.0 {
            mesh.reverse_winding();
        }
        mesh
    }
}

impl TubeMesh {
    pub fn reverse_winding(&mut self) {
        let mut start = 0;
        for &count in &self.face_vertex_counts {
            let end = start + count as usize;
            self.face_vertex_indices[start..end].reverse();
            self.uv_indices[start..end].reverse();
            start = end;
        }
    }
}
