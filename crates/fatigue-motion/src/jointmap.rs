//! Which mocap joint drives which character joint.
//!
//! Built-in presets name the joints of common skeletons by canonical [`Role`]; pairing a
//! source preset with a target preset gives a [`JointMap`]. A user map in TOML pairs joints by
//! name directly, for skeletons no preset knows.

use std::path::Path;

use crate::error::MotionError;

/// The body parts retargeting cares about. Fingers, jaw and twist bones are left at rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    LeftShoulder,
    LeftUpperArm,
    LeftForearm,
    LeftHand,
    RightShoulder,
    RightUpperArm,
    RightForearm,
    RightHand,
    LeftThigh,
    LeftShin,
    LeftFoot,
    LeftToe,
    RightThigh,
    RightShin,
    RightFoot,
    RightToe,
}

impl Role {
    pub const ALL: [Role; 21] = [
        Role::Hips,
        Role::Spine,
        Role::Chest,
        Role::Neck,
        Role::Head,
        Role::LeftShoulder,
        Role::LeftUpperArm,
        Role::LeftForearm,
        Role::LeftHand,
        Role::RightShoulder,
        Role::RightUpperArm,
        Role::RightForearm,
        Role::RightHand,
        Role::LeftThigh,
        Role::LeftShin,
        Role::LeftFoot,
        Role::LeftToe,
        Role::RightThigh,
        Role::RightShin,
        Role::RightFoot,
        Role::RightToe,
    ];
}

/// Skeleton naming conventions the tool recognises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// CMU's BVH conversion and MotionBuilder / HumanIK names (Hips, Spine, Spine1, LeftArm, ...).
    Cmu,
    /// Blender's Rigify metarig as exported to USD (spine, spine_001, upper_arm_L, ...).
    Rigify,
    /// Mixamo: MotionBuilder names behind a "mixamorig:" namespace.
    Mixamo,
    /// Unreal Engine mannequin (pelvis, spine_01, upperarm_l, calf_l, ball_l, ...).
    Unreal,
    /// The procedural character of fatigue-rig (Hips, Spine, Chest, LeftArm, ...).
    Procedural,
}

/// Fewest roles a preset must find in a skeleton for auto-detection to pick it.
const MIN_DETECTED_ROLES: usize = 12;

impl Preset {
    /// In detection order: on a tie the earlier preset wins.
    pub const ALL: [Preset; 5] = [
        Preset::Cmu,
        Preset::Procedural,
        Preset::Rigify,
        Preset::Mixamo,
        Preset::Unreal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Preset::Cmu => "cmu",
            Preset::Rigify => "rigify",
            Preset::Mixamo => "mixamo",
            Preset::Unreal => "unreal",
            Preset::Procedural => "procedural",
        }
    }

    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name))
    }

    /// Joint names that may play `role`, best first (the first one present is used).
    pub fn candidates(self, role: Role) -> &'static [&'static str] {
        use Role::*;
        match self {
            Preset::Cmu | Preset::Mixamo => motionbuilder_candidates(role),
            Preset::Rigify => match role {
                Hips => &["spine"],
                Spine => &["spine_001"],
                Chest => &["spine_003"],
                Neck => &["spine_004"],
                Head => &["spine_006", "spine_005"],
                LeftShoulder => &["shoulder_L"],
                LeftUpperArm => &["upper_arm_L"],
                LeftForearm => &["forearm_L"],
                LeftHand => &["hand_L"],
                RightShoulder => &["shoulder_R"],
                RightUpperArm => &["upper_arm_R"],
                RightForearm => &["forearm_R"],
                RightHand => &["hand_R"],
                LeftThigh => &["thigh_L"],
                LeftShin => &["shin_L"],
                LeftFoot => &["foot_L"],
                LeftToe => &["toe_L"],
                RightThigh => &["thigh_R"],
                RightShin => &["shin_R"],
                RightFoot => &["foot_R"],
                RightToe => &["toe_R"],
            },
            Preset::Unreal => match role {
                Hips => &["pelvis"],
                Spine => &["spine_01"],
                Chest => &["spine_03", "spine_02"],
                Neck => &["neck_01"],
                Head => &["head"],
                LeftShoulder => &["clavicle_l"],
                LeftUpperArm => &["upperarm_l"],
                LeftForearm => &["lowerarm_l"],
                LeftHand => &["hand_l"],
                RightShoulder => &["clavicle_r"],
                RightUpperArm => &["upperarm_r"],
                RightForearm => &["lowerarm_r"],
                RightHand => &["hand_r"],
                LeftThigh => &["thigh_l"],
                LeftShin => &["calf_l"],
                LeftFoot => &["foot_l"],
                LeftToe => &["ball_l"],
                RightThigh => &["thigh_r"],
                RightShin => &["calf_r"],
                RightFoot => &["foot_r"],
                RightToe => &["ball_r"],
            },
            // fatigue-rig names its limbs the MotionBuilder way but has its own chest, one
            // neck joint and only the "ToeBase" spelling.
            Preset::Procedural => match role {
                Chest => &["Chest"],
                Neck => &["Neck"],
                LeftToe => &["LeftToeBase"],
                RightToe => &["RightToeBase"],
                _ => motionbuilder_candidates(role),
            },
        }
    }

    /// The joint (as given in `joints`: a name or a path) playing each role, where one is found.
    pub fn resolve<'j>(self, joints: &[&'j str]) -> Vec<(Role, &'j str)> {
        Role::ALL
            .into_iter()
            .filter_map(|role| {
                self.candidates(role).iter().find_map(|candidate| {
                    joints
                        .iter()
                        .find(|j| self.matches(j, candidate))
                        .map(|j| (role, *j))
                })
            })
            .collect()
    }

    /// The preset that names the most roles in `joints` (at least 12 of 21), if any.
    pub fn detect(joints: &[&str]) -> Option<Preset> {
        let mut best: Option<(Preset, usize)> = None;
        for preset in Preset::ALL {
            let found = preset.resolve(joints).len();
            if found >= MIN_DETECTED_ROLES && best.is_none_or(|(_, n)| found > n) {
                best = Some((preset, found));
            }
        }
        best.map(|(p, _)| p)
    }

    /// Whether a joint (name or "a/b/c" path) is the preset's `candidate`. Blender writes "."
    /// in bone names as "_" in USD, so both spellings match; Mixamo needs its namespace.
    fn matches(self, joint: &str, candidate: &str) -> bool {
        let name = joint.rsplit('/').next().unwrap_or(joint);
        match self {
            Preset::Mixamo => match name.split_once(':') {
                Some((namespace, bare)) => namespace.starts_with("mixamorig") && bare == candidate,
                None => name
                    .strip_prefix("mixamorig")
                    .and_then(|rest| rest.split_once('_'))
                    .is_some_and(|(digits, bare)| {
                        digits.chars().all(|c| c.is_ascii_digit()) && bare == candidate
                    }),
            },
            Preset::Rigify => name.replace('.', "_") == candidate,
            _ => name == candidate,
        }
    }
}

/// MotionBuilder / HumanIK joint names, best first, as CMU's BVH conversion and Mixamo use them.
/// CMU has Spine1 as its chest and Neck/Neck1; MotionBuilder adds Spine2.
fn motionbuilder_candidates(role: Role) -> &'static [&'static str] {
    use Role::*;
    match role {
        Hips => &["Hips"],
        Spine => &["Spine"],
        Chest => &["Spine2", "Spine1"],
        Neck => &["Neck1", "Neck"],
        Head => &["Head"],
        LeftShoulder => &["LeftShoulder"],
        LeftUpperArm => &["LeftArm"],
        LeftForearm => &["LeftForeArm"],
        LeftHand => &["LeftHand"],
        RightShoulder => &["RightShoulder"],
        RightUpperArm => &["RightArm"],
        RightForearm => &["RightForeArm"],
        RightHand => &["RightHand"],
        LeftThigh => &["LeftUpLeg"],
        LeftShin => &["LeftLeg"],
        LeftFoot => &["LeftFoot"],
        LeftToe => &["LeftToeBase", "LeftToe"],
        RightThigh => &["RightUpLeg"],
        RightShin => &["RightLeg"],
        RightFoot => &["RightFoot"],
        RightToe => &["RightToeBase", "RightToe"],
    }
}

/// One source joint driving one target joint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointPair {
    /// Joint name in the mocap file.
    pub source: String,
    /// Joint name or path in the target skeleton.
    pub target: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct JointMap {
    pub pairs: Vec<JointPair>,
}

impl JointMap {
    pub fn new(pairs: impl IntoIterator<Item = (String, String)>) -> JointMap {
        JointMap {
            pairs: pairs
                .into_iter()
                .map(|(source, target)| JointPair { source, target })
                .collect(),
        }
    }

    /// Pairs every role both presets find in their skeletons.
    pub fn from_presets(
        source: Preset,
        source_joints: &[&str],
        target: Preset,
        target_joints: &[&str],
    ) -> JointMap {
        let targets = target.resolve(target_joints);
        let pairs = source
            .resolve(source_joints)
            .into_iter()
            .filter_map(|(role, s)| {
                targets
                    .iter()
                    .find(|(r, _)| *r == role)
                    .map(|(_, t)| (s.to_string(), t.to_string()))
            });
        JointMap::new(pairs)
    }

    /// Detects both skeletons' presets and pairs them; the error says which side was not recognised.
    pub fn auto(source_joints: &[&str], target_joints: &[&str]) -> Result<JointMap, MotionError> {
        let unknown = |side: &str, joints: &[&str]| {
            let shown: Vec<&str> = joints.iter().take(8).copied().collect();
            MotionError::Retarget(format!(
                "no joint-map preset recognises the {side} skeleton (joints {}...); give a TOML joint map",
                shown.join(", ")
            ))
        };
        let source =
            Preset::detect(source_joints).ok_or_else(|| unknown("mocap", source_joints))?;
        let target =
            Preset::detect(target_joints).ok_or_else(|| unknown("target", target_joints))?;
        Ok(JointMap::from_presets(
            source,
            source_joints,
            target,
            target_joints,
        ))
    }

    /// [`JointMap::auto`] for a BVH take onto a skeleton.
    pub fn auto_for(
        bvh: &crate::bvh::Bvh,
        target: &fatigue_rig::Skeleton,
    ) -> Result<JointMap, MotionError> {
        let source: Vec<&str> = bvh.joints.iter().map(|j| j.name.as_str()).collect();
        let target_joints: Vec<&str> = target.joints.iter().map(String::as_str).collect();
        JointMap::auto(&source, &target_joints)
    }

    /// A user map: `source_joint = "target_joint"` lines, at top level or under `[joints]`.
    pub fn from_toml_str(text: &str, source: &Path) -> Result<JointMap, MotionError> {
        let error = |line: Option<usize>, message: String| MotionError::JointMap {
            file: source.to_path_buf(),
            line,
            message,
        };
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e.span().map(|span| line_of(text, span.start));
            error(line, e.message().to_string())
        })?;
        let entries = match table.get("joints") {
            Some(toml::Value::Table(joints)) => joints,
            Some(_) => {
                return Err(error(
                    find_key_line(text, "joints"),
                    "'joints' must be a table of source = \"target\"".into(),
                ))
            }
            None => &table,
        };
        let mut pairs = Vec::new();
        for (source_joint, value) in entries {
            let toml::Value::String(target_joint) = value else {
                return Err(error(
                    find_key_line(text, source_joint),
                    format!(
                        "'{source_joint}' must map to a target joint name in quotes, found {value}"
                    ),
                ));
            };
            pairs.push((source_joint.clone(), target_joint.clone()));
        }
        if pairs.is_empty() {
            return Err(error(None, "the joint map pairs no joints".into()));
        }
        Ok(JointMap::new(pairs))
    }

    pub fn read_toml(path: impl AsRef<Path>) -> Result<JointMap, MotionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| MotionError::io(path, e))?;
        JointMap::from_toml_str(&text, path)
    }

    /// The target joint `source` drives, if any.
    pub fn target_of(&self, source: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|p| p.source == source)
            .map(|p| p.target.as_str())
    }
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// 1-based line where `key` is assigned (`key =`, `"key" =`) or opened as `[key]`.
fn find_key_line(text: &str, key: &str) -> Option<usize> {
    let assigned = |line: &str| {
        let line = line.trim();
        let rest = line
            .strip_prefix('"')
            .and_then(|l| l.strip_prefix(key))
            .and_then(|l| l.strip_prefix('"'));
        let rest = rest.or_else(|| line.strip_prefix(key));
        rest.is_some_and(|r| r.trim_start().starts_with('=')) || line == format!("[{key}]")
    };
    text.lines().position(assigned).map(|i| i + 1)
}
