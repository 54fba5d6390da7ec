//! Body proportions of the procedural character, as fractions of standing height.
//!
//! Landmark heights follow the segment-length ratios of Drillis and Contini (1966), as
//! tabulated in Winter, "Biomechanics and Motor Control of Human Movement" (4th ed., fig. 4.1):
//! hip 0.530 H, knee 0.285 H, ankle 0.039 H, shoulder 0.818 H, chin 0.870 H, upper arm
//! 0.186 H, forearm 0.146 H, hand 0.108 H, foot length 0.152 H. A few are rounded so that
//! the T-pose arm span stays close to the height, as it is in most adults.

use glam::Vec3;

use super::{CharacterOptions, Sex};

/// Mean body-mass index of the default subject (75 kg at 1.78 m); girth scales against it.
const REFERENCE_BMI: f32 = 75.0 / (1.78 * 1.78);

/// Everything the skeleton and the skin need to agree on, in metres (Y up, facing +Z,
/// the character's left is +X, feet on y = 0).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Proportions {
    pub height: f32,
    /// Multiplies cross-section radii of the trunk and limbs (mass at a fixed height).
    pub girth: f32,
    /// Multiplies shoulder width (narrower for women).
    pub shoulder_scale: f32,
    /// Multiplies hip width (wider for women).
    pub hip_scale: f32,
    pub is_female: bool,
}

impl Proportions {
    pub fn new(options: &CharacterOptions) -> Self {
        let height = if options.height_m.is_finite() && options.height_m > 0.3 {
            options.height_m
        } else {
            1.78
        };
        let mass = if options.mass_kg.is_finite() && options.mass_kg > 10.0 {
            options.mass_kg
        } else {
            REFERENCE_BMI * height * height
        };
        // Cross-section area grows with mass at a fixed height, so radii grow with its square root.
        let bmi = mass / (height * height);
        let girth = (bmi / REFERENCE_BMI).sqrt().clamp(0.7, 1.6);
        let is_female = options.sex == Sex::Female;
        Proportions {
            height,
            girth,
            shoulder_scale: if is_female { 0.9 } else { 1.0 },
            hip_scale: if is_female { 1.08 } else { 1.0 },
            is_female,
        }
    }

    /// A point given in fractions of height.
    pub fn at(&self, x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x, y, z) * self.height
    }

    // Trunk landmarks (fractions of height).
    pub const HIPS: f32 = 0.530;
    pub const SPINE: f32 = 0.600;
    pub const CHEST: f32 = 0.690;
    pub const NECK: f32 = 0.818;
    pub const HEAD: f32 = 0.870;
    pub const KNEE: f32 = 0.285;
    pub const ANKLE: f32 = 0.039;
    pub const SHOULDER_Y: f32 = 0.800;

    pub fn hip_x(&self) -> f32 {
        0.055 * self.hip_scale
    }
    pub fn clavicle_x(&self) -> f32 {
        0.020 * self.shoulder_scale
    }
    pub fn shoulder_x(&self) -> f32 {
        0.110 * self.shoulder_scale
    }
    pub fn elbow_x(&self) -> f32 {
        self.shoulder_x() + 0.170
    }
    pub fn wrist_x(&self) -> f32 {
        self.elbow_x() + 0.140
    }
    /// The jaw hinge (temporomandibular joint), just in front of the ear.
    pub fn jaw(&self) -> Vec3 {
        self.at(0.0, 0.888, 0.012)
    }
    /// Ball of the foot, where the toes bend.
    pub fn toe_z(&self) -> f32 {
        0.100
    }
    /// Mouth and nostril heights (fractions of height), used by the face shapes.
    pub const MOUTH_Y: f32 = 0.893;
    pub const NOSTRIL_Y: f32 = 0.908;
}
