//! Chest deformation from lung and heart volume: the organ model of Kider et al. (SCA 2011,
//! section 6), not a sine.
//!
//! A lung volume change dV splits between the rib cage (which widens and deepens the chest)
//! and the diaphragm (which pushes the abdominal wall out). Each share becomes a
//! displacement field over its region: per-vertex weight w_i (smooth falloff) times a
//! direction d_i, scaled by one magnitude s chosen so that the enclosed volume of the
//! surface grows by exactly that share to first order:
//!
//!   dV = sum_i s w_i (d_i . g_i),   g_i = dV/dp_i = (1/3) sum of adjacent face area vectors
//!
//! (the divergence theorem differentiated by the vertex position: g_i is the vertex's share
//! of the surface area, pointing outward). So s = dV / sum_i w_i (d_i . g_i): displacement
//! times the weighted, direction-projected area of the region. The heartbeat adds a small
//! patch over the left chest whose volume is a fraction of the heart's volume change.
//!
//! Everything lives in the mesh's rest (bind) space, so it composes with skinning: USD
//! applies rest points and blend shapes before the skeleton moves them.

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::character::{Character, Mesh};
use crate::geometry::{neighbours, smoothstep, volume_gradient, Welding};
use crate::regions::MeshRegions;

/// Cubic metres in a litre.
const CUBIC_METRES_PER_LITRE: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChestOptions {
    /// Share of a lung volume change taken by rib-cage expansion; the rest is the
    /// diaphragm's, seen at the abdominal wall. About 0.6-0.7 in quiet breathing standing
    /// or sitting, about 0.3-0.4 supine (Konno and Mead, J Appl Physiol 22:407, 1967;
    /// Sharp et al., Am Rev Respir Dis 112:1975).
    pub rib_fraction: f32,
    /// Share of the heart's volume change that shows as chest-wall volume over the heart
    /// (the apex beat is a displacement of about a millimetre).
    pub heart_wall_fraction: f32,
    /// Radius of the heartbeat patch on the skin, in metres.
    pub heart_patch_radius_m: f32,
    /// How much the abdominal displacement favours the front of the belly (0 = all
    /// round, 1 = front only); the back and flanks are stiffer than the anterior wall.
    pub abdomen_front_bias: f32,
}

impl Default for ChestOptions {
    fn default() -> Self {
        ChestOptions {
            rib_fraction: 0.6,
            heart_wall_fraction: 0.1,
            heart_patch_radius_m: 0.06,
            abdomen_front_bias: 0.75,
        }
    }
}

/// Sparse offsets per unit, for the blend-shape output: weight = lung volume change in
/// litres for the rib and abdomen shapes (both already include their share), heart volume
/// change in millilitres for the heart shape.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ChestBasis {
    pub rib_per_litre: Vec<(u32, Vec3)>,
    pub abdomen_per_litre: Vec<(u32, Vec3)>,
    pub heart_per_ml: Vec<(u32, Vec3)>,
}

/// The fitted chest of one mesh: rest points and the sparse displacement fields.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChestModel {
    pub mesh: String,
    rest: Vec<Vec3>,
    /// (point, offset per litre of lung volume change: rib share + abdominal share).
    lung: Vec<(u32, Vec3)>,
    /// (point, offset per millilitre of heart volume change).
    heart: Vec<(u32, Vec3)>,
    basis: ChestBasis,
}

impl ChestModel {
    /// Fit the displacement fields of `mesh` over its `regions` (as found by
    /// [`crate::regions::find_regions`]). Regions that do not match the mesh, or a
    /// degenerate mesh, give a model that moves nothing.
    pub fn fit(
        mesh: &Mesh,
        regions: &MeshRegions,
        character: &Character,
        options: &ChestOptions,
    ) -> ChestModel {
        let n = mesh.points.len();
        let mut model = ChestModel {
            mesh: mesh.path.clone(),
            rest: mesh.points.clone(),
            lung: Vec::new(),
            heart: Vec::new(),
            basis: ChestBasis::default(),
        };
        if regions.chest.len() != n || regions.abdomen.len() != n || n == 0 {
            return model;
        }
        // One litre in the mesh's rest space: litres -> m^3 -> stage units^3, then through
        // the rest-to-world scale (the determinant of its linear part).
        let metres = character.meters_per_unit.max(1e-12);
        let rest_scale = regions.rest_to_world.determinant().abs().max(1e-30);
        let litre = CUBIC_METRES_PER_LITRE / (metres * metres * metres) / rest_scale;

        let welding = Welding::new(&mesh.points);
        let mut gradient = volume_gradient(
            &mesh.points,
            &mesh.face_vertex_counts,
            &mesh.face_vertex_indices,
        );
        welding.share_sum(&mut gradient);
        // Count every welded group once when summing areas.
        let mut seen = vec![false; welding.group_count];
        let first_of_group: Vec<bool> = welding
            .group
            .iter()
            .map(|&g| !std::mem::replace(&mut seen[g as usize], true))
            .collect();

        let frame = regions.frame;
        let horizontal_normal = |v: usize| {
            let normal = gradient[v].normalize_or_zero().as_vec3();
            (normal - frame.up * normal.dot(frame.up)).normalize_or_zero()
        };
        // The rib cage widens and deepens: outward in the horizontal plane.
        let rib: Vec<(f32, Vec3)> = (0..n)
            .map(|v| (regions.chest[v], horizontal_normal(v)))
            .collect();
        // The abdominal wall moves out, mostly at the front.
        let bias = options.abdomen_front_bias.clamp(0.0, 1.0);
        let abdomen: Vec<(f32, Vec3)> = (0..n)
            .map(|v| {
                let d = horizontal_normal(v);
                let front = smoothstep(-0.2, 0.6, d.dot(frame.forward));
                (regions.abdomen[v] * (1.0 - bias + bias * front), d)
            })
            .collect();
        let heart = heart_patch(mesh, regions, character, options, &gradient, &welding);

        let scaled = |field: &[(f32, Vec3)], volume: f64| -> Vec<(u32, Vec3)> {
            let projected_area: f64 = (0..n)
                .filter(|&v| first_of_group[v])
                .map(|v| field[v].0 as f64 * field[v].1.as_dvec3().dot(gradient[v]))
                .sum();
            if projected_area <= 0.0 || !projected_area.is_finite() {
                return Vec::new();
            }
            let magnitude = volume / projected_area;
            (0..n)
                .filter(|&v| field[v].0 > 0.0 && field[v].1 != Vec3::ZERO)
                .map(|v| {
                    (
                        v as u32,
                        (field[v].1.as_dvec3() * (field[v].0 as f64 * magnitude)).as_vec3(),
                    )
                })
                .collect()
        };
        let rib_fraction = options.rib_fraction.clamp(0.0, 1.0) as f64;
        model.basis.rib_per_litre = scaled(&rib, rib_fraction * litre);
        model.basis.abdomen_per_litre = scaled(&abdomen, (1.0 - rib_fraction) * litre);
        model.basis.heart_per_ml = scaled(
            &heart,
            options.heart_wall_fraction.max(0.0) as f64 * litre * 1e-3,
        );

        // Merge rib and abdomen into one lung field for the per-frame loop.
        let mut lung = vec![Vec3::ZERO; n];
        let mut touched = vec![false; n];
        for &(v, offset) in model
            .basis
            .rib_per_litre
            .iter()
            .chain(&model.basis.abdomen_per_litre)
        {
            lung[v as usize] += offset;
            touched[v as usize] = true;
        }
        model.lung = (0..n)
            .filter(|&v| touched[v])
            .map(|v| (v as u32, lung[v]))
            .collect();
        model.heart = model.basis.heart_per_ml.clone();
        model
    }

    /// Write the deformed points (rest + displacement) for a lung volume change in litres
    /// and a heart volume change in millilitres, both relative to the rest shape. No
    /// allocation; zero changes give the rest points bit for bit. When `out` is shorter
    /// or longer than the mesh, only the common prefix is written.
    pub fn displacement(&self, lung_delta_l: f32, heart_delta_ml: f32, out: &mut [Vec3]) {
        let n = out.len().min(self.rest.len());
        out[..n].copy_from_slice(&self.rest[..n]);
        if lung_delta_l != 0.0 && lung_delta_l.is_finite() {
            for &(v, per_litre) in &self.lung {
                if let Some(point) = out.get_mut(v as usize) {
                    *point += per_litre * lung_delta_l;
                }
            }
        }
        if heart_delta_ml != 0.0 && heart_delta_ml.is_finite() {
            for &(v, per_ml) in &self.heart {
                if let Some(point) = out.get_mut(v as usize) {
                    *point += per_ml * heart_delta_ml;
                }
            }
        }
    }

    /// The sparse per-unit offsets, for authoring as blend shapes.
    pub fn basis(&self) -> ChestBasis {
        self.basis.clone()
    }

    pub fn rest_points(&self) -> &[Vec3] {
        &self.rest
    }

    /// Largest displacement per litre of lung volume change, in rest-space units.
    pub fn max_offset_per_litre(&self) -> f32 {
        self.lung
            .iter()
            .map(|(_, o)| o.length())
            .fold(0.0, f32::max)
    }

    /// Largest displacement per millilitre of heart volume change, in rest-space units.
    pub fn max_offset_per_ml(&self) -> f32 {
        self.heart
            .iter()
            .map(|(_, o)| o.length())
            .fold(0.0, f32::max)
    }
}

/// Weights and directions of the heartbeat patch: skin over the heart, left of the
/// sternum at about the fifth intercostal space (the apex beat), on the front of the chest.
fn heart_patch(
    mesh: &Mesh,
    regions: &MeshRegions,
    character: &Character,
    options: &ChestOptions,
    gradient: &[DVec3],
    welding: &Welding,
) -> Vec<(f32, Vec3)> {
    let n = mesh.points.len();
    let world = regions.world_frame;
    let lm = regions.landmarks;
    let to_world = regions.rest_to_world;
    let points: Vec<Vec3> = mesh
        .points
        .iter()
        .map(|p| to_world.transform_point3(p.as_dvec3()).as_vec3())
        .collect();
    let stature = (lm.top - lm.floor).max(1e-6);
    // The apex: about 0.38 of the way down from the neck to the pelvis, 0.05 of stature left.
    let height = lm.neck - 0.38 * (lm.neck - lm.pelvis);
    let lateral = lm.axis_point.dot(world.left) + 0.05 * stature;
    let score = |v: usize| {
        let p = points[v];
        (p - lm.axis_point).dot(world.forward)
            - 3.0 * (p.dot(world.up) - height).abs()
            - 3.0 * (p.dot(world.left) - lateral).abs()
    };
    let Some(apex) = (0..n)
        .filter(|&v| regions.chest[v] > 0.3)
        .max_by(|&a, &b| score(a).total_cmp(&score(b)))
    else {
        return vec![(0.0, Vec3::ZERO); n];
    };
    // On a coarse mesh the patch must still reach past the apex's own ring of neighbours.
    let ring = neighbours(
        &mesh.points,
        &mesh.face_vertex_counts,
        &mesh.face_vertex_indices,
        welding,
    )[apex]
        .iter()
        .map(|&u| points[u as usize].distance(points[apex]))
        .fold(0.0f32, f32::max);
    let radius = ((options.heart_patch_radius_m as f64 / character.meters_per_unit.max(1e-12))
        as f32)
        .max(1.5 * ring);
    let outward = |v: usize| gradient[v].normalize_or_zero().as_vec3();
    (0..n)
        .map(|v| {
            let d = points[v].distance(points[apex]) / radius.max(1e-9);
            let normal = outward(v);
            let facing = regions.frame.forward.dot(normal);
            if d >= 1.0 || facing <= 0.0 {
                (0.0, Vec3::ZERO)
            } else {
                ((1.0 - d * d).powi(2) * smoothstep(0.0, 0.4, facing), normal)
            }
        })
        .collect()
}
