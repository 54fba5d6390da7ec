//! Forward kinematics of a [`SkelAnimation`] on a [`Skeleton`], the way UsdSkel poses joints.

use glam::{DMat4, DQuat, DVec3};

use fatigue_rig::Skeleton;

use crate::animation::SkelAnimation;

/// Skeleton-space transform of every skeleton joint at `frame` (UsdSkel's "joint world" space,
/// before the Skeleton prim's own transform). Joints the animation does not name keep their rest
/// transform. Panics if `frame >= anim.frame_count()`, like slice indexing.
pub fn world_transforms(skeleton: &Skeleton, anim: &SkelAnimation, frame: usize) -> Vec<DMat4> {
    let animated = animation_index(skeleton, anim);
    let mut world: Vec<DMat4> = Vec::with_capacity(skeleton.joints.len());
    for (joint, animated) in animated.iter().enumerate() {
        let local = match *animated {
            Some(k) => DMat4::from_scale_rotation_translation(
                anim.scales[frame][k].as_dvec3(),
                anim.rotations[frame][k].as_dquat(),
                anim.translations[frame][k].as_dvec3(),
            ),
            None => skeleton.rest_transforms[joint],
        };
        let placed = match parent_before(skeleton, joint) {
            Some(parent) => world[parent] * local,
            None => local,
        };
        world.push(placed);
    }
    world
}

/// The parent of `joint`, trusted only when it comes earlier in the list (as UsdSkel requires),
/// so a malformed joint order cannot index a transform not yet computed.
pub(crate) fn parent_before(skeleton: &Skeleton, joint: usize) -> Option<usize> {
    skeleton.parent_of(joint).filter(|&p| p < joint)
}

/// For each skeleton joint, its index in the animation's joint list (UsdSkel maps by path).
pub(crate) fn animation_index(skeleton: &Skeleton, anim: &SkelAnimation) -> Vec<Option<usize>> {
    skeleton
        .joints
        .iter()
        .map(|path| anim.joints.iter().position(|j| j == path))
        .collect()
}

/// The rest pose split into parts: local translations and rotations, and skeleton-space
/// positions and rotations by composing the local rest transforms.
#[derive(Debug, Clone)]
pub(crate) struct RestPose {
    pub local_translations: Vec<DVec3>,
    pub local_rotations: Vec<DQuat>,
    pub world_positions: Vec<DVec3>,
    pub world_rotations: Vec<DQuat>,
}

impl RestPose {
    pub fn of(skeleton: &Skeleton) -> RestPose {
        let count = skeleton.joints.len();
        let parents: Vec<Option<usize>> = (0..count).map(|j| parent_before(skeleton, j)).collect();
        let mut pose = RestPose {
            local_translations: Vec::with_capacity(count),
            local_rotations: Vec::with_capacity(count),
            world_positions: Vec::with_capacity(count),
            world_rotations: Vec::with_capacity(count),
        };
        for (joint, parent) in parents.iter().enumerate() {
            // Rest transforms are rigid in the assets we read; any scale is dropped here.
            let (_, rotation, translation) =
                skeleton.rest_transforms[joint].to_scale_rotation_translation();
            let rotation = rotation.normalize();
            pose.local_translations.push(translation);
            pose.local_rotations.push(rotation);
            let (position, world_rotation) = match parent {
                Some(p) => (
                    pose.world_positions[*p] + pose.world_rotations[*p] * translation,
                    (pose.world_rotations[*p] * rotation).normalize(),
                ),
                None => (translation, rotation),
            };
            pose.world_positions.push(position);
            pose.world_rotations.push(world_rotation);
        }
        pose
    }
}
