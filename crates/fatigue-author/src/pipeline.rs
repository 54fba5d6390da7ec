//! The whole job, stage by stage: capture -> features -> frame parameters -> geometry ->
//! layers. `author` is what `fatigue-usd author` and `demo` run; the Python API calls the
//! same functions.

use crate::layers::{self, anatomy, chest, droplets, face, motion, skin, state, ShotBasics};
use crate::output::{relative_asset_path, StagedOutput};
use crate::shot;
use fatigue_motion::{FirstFrames, JointPoses};
use fatigue_physiology::{Model, ParamOptions, Profile};
use fatigue_pxr::{with_pxr, Pxr};
use fatigue_rig::regions::{find_regions, MeshRegions, RegionConfig};
use fatigue_rig::Character;
use fatigue_signals::{Capture, Features, PreparedCapture, ProcessOptions, ReadOptions};
use glam::Vec3;
use indicatif::{ProgressBar, ProgressStyle};
use sha2::Digest;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use crate::error::AuthorError;

macro_rules! input_err {
    ($($t:tt)*) => { AuthorError::Input(format!($($t)*)) };
}

/// How the chest is authored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChestMode {
    /// Time-sampled rest points (every consumer honours them).
    #[default]
    Points,
    /// UsdSkelBlendShape targets with weights in the SkelAnimation.
    BlendShapes,
}

/// Where the motion comes from.
#[derive(Debug, Clone)]
pub enum MotionSource {
    /// The base's rest pose (no mocap).
    Rest,
    /// A BVH file retargeted onto the base skeleton.
    Bvh {
        path: PathBuf,
        joint_map: Option<PathBuf>,
        scale: Option<f64>,
    },
    /// A procedural exercise (for the procedural character).
    Procedural(fatigue_motion::procedural::MotionOptions),
}

/// Everything `author` needs.
#[derive(Debug, Clone)]
pub struct AuthorRequest {
    pub capture: CaptureInput,
    pub base: PathBuf,
    pub out: PathBuf,
    pub motion: MotionSource,
    pub profile: Profile,
    /// Where the profile came from (recorded in the layer metadata).
    pub profile_source: Option<PathBuf>,
    /// Output frame rate; None = the mocap's, else 24.
    pub fps: Option<f64>,
    pub chest: ChestMode,
    pub model: Model,
    /// Seconds on the capture timeline of shot frame 0; None = TTL edge, else 0.
    pub mocap_offset_s: Option<f64>,
    pub read_options: ReadOptions,
    /// Skin primvars are sampled every this many frames (flush and sweat change over
    /// seconds); None: twice a second.
    pub skin_step: Option<usize>,
    pub anatomy: bool,
    pub droplets: bool,
    /// Frames to author when the shot has no mocap (None: the whole capture).
    pub frame_count: Option<usize>,
    /// Heavy samples go into value clips of this many frames (0: one layer each).
    pub chunk_frames: usize,
    /// Which part of the shot this run writes (whole, some chunks, or the rest).
    pub part: RunPart,
    pub show_progress: bool,
    /// Optical markers (C3D) authored as time-sampled points beside the character.
    pub markers: Option<PathBuf>,
}

/// What a run writes: farm nodes each write some chunks (`--frames A:B`), then one
/// `--assemble` writes everything else and the clip metadata that ties them together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunPart {
    Whole,
    /// Only the clip chunks starting in these frames.
    Chunks(std::ops::Range<usize>),
    /// Everything but the chunks, which must already be in `--out/clips`.
    Assemble,
}

/// The capture: a file/folder to read, or one already in memory (synthetic).
#[derive(Debug, Clone)]
pub enum CaptureInput {
    File(PathBuf),
    InMemory {
        capture: Box<Capture>,
        label: String,
    },
}

impl AuthorRequest {
    pub fn new(capture: CaptureInput, base: PathBuf, out: PathBuf) -> Self {
        AuthorRequest {
            capture,
            base,
            out,
            motion: MotionSource::Rest,
            profile: Profile::default_for(fatigue_physiology::Sex::Male),
            profile_source: None,
            fps: None,
            chest: ChestMode::Points,
            model: Model::Data,
            mocap_offset_s: None,
            read_options: ReadOptions::default(),
            skin_step: None,
            anatomy: true,
            droplets: true,
            frame_count: None,
            chunk_frames: crate::clips::DEFAULT_CHUNK_FRAMES,
            part: RunPart::Whole,
            show_progress: false,
            markers: None,
        }
    }
}

/// What a run wrote, for the one-screen summary and `--json`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AuthorSummary {
    pub out: PathBuf,
    pub frames: usize,
    pub fps: f64,
    pub duration_s: f64,
    /// Capture time (s) of shot frame 0 (the mocap start).
    pub capture_start_s: f64,
    pub layers: Vec<(String, u64)>,
    pub seconds: f64,
    pub warnings: Vec<String>,
    pub measured: Vec<String>,
    pub estimated: Vec<String>,
}

/// Read a capture file or folder of any supported kind, C3D analog channels included.
pub fn read_capture(path: &Path, read: &ReadOptions) -> Result<Capture, AuthorError> {
    if has_extension(path, "c3d") {
        let c3d = fatigue_motion::c3d::read_c3d(path)?;
        return crate::c3d_capture::capture_from_c3d(&c3d).map_err(AuthorError::Input);
    }
    Ok(fatigue_signals::read_capture(path, read)?)
}

/// Read a capture file or folder of any supported kind for conditioning. A large CSV or
/// EDF/BDF file is prepared as it is read and never held at its recorded rate; smaller
/// files and other formats (C3D analog channels included) are read whole and released once
/// each channel is at its work rate (fatigue_signals::prepare).
pub fn read_prepared(
    path: &Path,
    read: &ReadOptions,
    process: &ProcessOptions,
) -> Result<PreparedCapture, AuthorError> {
    if has_extension(path, "c3d") {
        return Ok(PreparedCapture::from_capture(
            &read_capture(path, read)?,
            process,
        )?);
    }
    Ok(fatigue_signals::readers::read_prepared(
        path, read, process,
    )?)
}

/// Condition a capture, holding a capture file no longer than [`read_prepared`] does.
pub fn features_of(input: &CaptureInput, read: &ReadOptions) -> Result<Features, AuthorError> {
    let options = process_options(read);
    let prepared = match input {
        CaptureInput::File(p) => read_prepared(p, read, &options)?,
        CaptureInput::InMemory { capture, .. } => PreparedCapture::from_capture(capture, &options)?,
    };
    Ok(fatigue_signals::process_prepared(&prepared, &options)?)
}

/// Conditioning as the read options ask for it (the EKG channel chosen by name).
fn process_options(read: &ReadOptions) -> ProcessOptions {
    ProcessOptions {
        ekg_channel: read.ekg_channel.clone(),
        ..ProcessOptions::default()
    }
}

/// Read and condition a capture.
pub fn load_features(
    input: &CaptureInput,
    read: &ReadOptions,
) -> Result<(Capture, Features), AuthorError> {
    let capture = match input {
        CaptureInput::File(p) => read_capture(p, read)?,
        CaptureInput::InMemory { capture, .. } => (**capture).clone(),
    };
    let features = fatigue_signals::process(&capture, &process_options(read))?;
    Ok((capture, features))
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

fn progress_bar(show: bool, len: u64, what: &str) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} frames {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

fn file_sha256(path: &Path) -> Option<String> {
    let mut hasher = sha2::Sha256::new();
    if path.is_dir() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(path)
            .ok()?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .collect();
        entries.sort();
        for e in entries {
            hasher.update(e.file_name()?.to_string_lossy().as_bytes());
            hash_file(&mut hasher, &e)?;
        }
    } else {
        hash_file(&mut hasher, path)?;
    }
    Some(
        hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
    )
}

/// Hash a file as it is read: an hour's capture is a gigabyte of text.
fn hash_file(hasher: &mut sha2::Sha256, path: &Path) -> Option<()> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).ok()?;
    let mut buffer = vec![0u8; 1 << 20];
    loop {
        match file.read(&mut buffer) {
            Ok(0) => return Some(()),
            Ok(n) => hasher.update(&buffer[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => return None,
        }
    }
}

/// Only the file name goes into metadata: no absolute machine paths in what we write.
fn input_record(path: &Path) -> serde_json::Value {
    serde_json::json!({
        "name": path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        "sha256": file_sha256(path).unwrap_or_default(),
    })
}

/// The animation the shot plays, at `fps`: a procedural take is computed frame by frame as
/// the motion layer is written (never held whole); a BVH take is retargeted in memory.
fn build_motion(
    pxr_character: &Character,
    source: &MotionSource,
    fps: Option<f64>,
) -> Result<Option<Box<dyn JointPoses>>, AuthorError> {
    let Some(skeleton) = pxr_character.skeletons.first() else {
        return Ok(None);
    };
    Ok(Some(match source {
        MotionSource::Rest => Box::new(motion::rest_pose(skeleton)),
        MotionSource::Bvh { path, .. } if has_extension(path, "c3d") => {
            return Err(input_err!("{}: a C3D holds markers, not a skeleton to retarget; give it as --markers (and a BVH of the same take as --mocap)", path.display()));
        }
        MotionSource::Bvh {
            path,
            joint_map,
            scale,
        } => {
            let bvh = fatigue_motion::bvh::read_bvh(path)?;
            let source_joints: Vec<&str> = bvh.joints.iter().map(|j| j.name.as_str()).collect();
            let target_joints: Vec<&str> = skeleton
                .joints
                .iter()
                .map(|j| j.rsplit('/').next().unwrap_or(j))
                .collect();
            let map = match joint_map {
                Some(p) => fatigue_motion::jointmap::JointMap::read_toml(p)?,
                None => fatigue_motion::jointmap::JointMap::auto(&source_joints, &target_joints)?,
            };
            let options = fatigue_motion::retarget::RetargetOptions {
                fps: fps.unwrap_or_else(|| bvh.fps()),
                start_frame: 0.0,
                scale: *scale,
                source_offset_s: 0.0,
                frame_count: None,
                ..Default::default()
            };
            Box::new(fatigue_motion::retarget::retarget(
                &bvh,
                skeleton,
                pxr_character.up_axis,
                pxr_character.meters_per_unit,
                &map,
                &options,
            )?)
        }
        MotionSource::Procedural(options) => Box::new(
            fatigue_motion::procedural::ProceduralMotion::new(skeleton, options),
        ),
    }))
}

/// Sweat shows where the skin flushes and over the trunk (forehead, chest, back).
fn sweat_mask(r: &MeshRegions) -> Vec<f32> {
    (0..r.chest.len())
        .map(|v| (r.flush[v] + r.chest[v] + 0.6 * r.abdomen[v]).min(1.0))
        .collect()
}

/// Skin samples a second: flush and sweat are smoothed over tens of seconds (docs/model.md),
/// so two a second, linearly interpolated by USD, lose nothing visible.
const SKIN_SAMPLES_PER_SECOND: f64 = 2.0;

/// Side of the square flush-mask texture, texels.
const FLUSH_TEXTURE_SIZE: usize = 512;

/// Run the whole job into `request.out`.
pub fn author(request: &AuthorRequest) -> Result<AuthorSummary, AuthorError> {
    let started = Instant::now();
    std::thread::scope(|scope| {
        // Conditioning needs no Python: it runs on its own thread while pxr starts and
        // reads the base. Only the features go on: a long capture file is never held at
        // its recorded rate (an hour at 2048 Hz is hundreds of MB).
        let conditioning = scope.spawn(|| features_of(&request.capture, &request.read_options));
        with_pxr(|pxr| {
            let character = fatigue_pxr::read_character(pxr, &request.base, None);
            let features = fatigue_pxr::detached(pxr.py, || conditioning.join())
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            // A bad capture is reported before a bad base, as when they ran in turn.
            Ok(features
                .and_then(|features| author_with(pxr, request, &features, character?, started)))
        })?
    })
}

fn author_with(
    pxr: &Pxr<'_>,
    request: &AuthorRequest,
    features: &Features,
    character: Character,
    started: Instant,
) -> Result<AuthorSummary, AuthorError> {
    let offset_s = request
        .mocap_offset_s
        .or(features.mocap_start_s)
        .unwrap_or(0.0);
    let animation = build_motion(&character, &request.motion, request.fps)?;
    let has_mocap = !matches!(request.motion, MotionSource::Rest);
    let fps = request
        .fps
        .or_else(|| animation.as_ref().filter(|_| has_mocap).map(|a| a.fps()))
        .unwrap_or(24.0);
    let capture_frames = ((features.duration_s - offset_s).max(0.0) * fps).floor() as usize;
    let frame_count = match (&animation, has_mocap) {
        (Some(a), true) => a.frame_count().min(capture_frames.max(1)),
        _ => request.frame_count.unwrap_or(capture_frames),
    };
    if frame_count == 0 {
        return Err(input_err!("{}: the capture is shorter than one frame at {fps} fps (after the mocap offset of {offset_s:.3} s)", capture_label(&request.capture)));
    }
    let params = fatigue_physiology::compute(
        features,
        &request.profile,
        &ParamOptions {
            fps,
            start_s: offset_s,
            frame_count,
            model: request.model,
        },
    )?;
    let regions = find_regions(&character, &RegionConfig::default())?;
    let basics = ShotBasics::new(&character, fps, frame_count);
    let planned: Vec<&str> = layers::LAYER_ORDER
        .iter()
        .copied()
        .chain([shot::ROOT_LAYER, shot::SHOT_LAYER])
        .collect();
    let protected = vec![request.base.clone()];
    let mut staged = StagedOutput::prepare(&request.out, &protected, &planned)?;
    let plan = clip_plan(request, frame_count)?;
    let writes_layers = plan.write_layers;
    let mut sublayers: Vec<String> = Vec::new();
    let mut warnings: Vec<String> = features.warnings.clone();
    warnings.extend(params.warnings.iter().cloned());

    // state: FatigueAPI on the root.
    let root_prim = character.root.clone();
    state::write(
        pxr,
        &mut staged,
        "state.usda",
        &basics,
        &root_prim,
        &params,
        model_token(request.model),
        &plan,
    )?;
    sublayers.push("state.usda".into());
    interrupt_point()?;

    let skel_root = character.skel_root.clone();
    let mut face_channels: Vec<String> = Vec::new();
    let mut face_added: Vec<(usize, Vec<(String, String)>)> = Vec::new();
    // face: weights for fitting shapes, or shapes we add.
    if let Some(skel_root) = &skel_root {
        let mut added = Vec::new();
        for (i, (mesh, r)) in character.meshes.iter().zip(&regions).enumerate() {
            let has_fitting = mesh
                .blend_shapes
                .iter()
                .any(|b| face::channel_of(&b.name).is_some());
            if !has_fitting && mesh.skinning.is_some() {
                let shapes = face::shapes_from_regions(mesh, r, character.meters_per_unit);
                if !shapes.is_empty() {
                    added.push(face::AddedFace { mesh: i, shapes });
                }
            }
        }
        face_channels = face::write(
            pxr,
            &mut staged,
            "face.usda",
            &basics,
            skel_root,
            &character.meshes,
            &added,
            &params,
            &plan,
        )?;
        face_added = added
            .iter()
            .map(|a| {
                (
                    a.mesh,
                    a.shapes
                        .iter()
                        .map(|s| {
                            (
                                s.name.clone(),
                                format!("{}/{}", character.meshes[a.mesh].path, s.name),
                            )
                        })
                        .collect(),
                )
            })
            .collect();
        sublayers.push("face.usda".into());
        interrupt_point()?;
    } else {
        warnings.push(
            "the base has no SkelRoot: face weights are not authored (they need UsdSkel)".into(),
        );
    }

    // skin: flush and sweat primvars, masks, materials.
    let mut skin_meshes = Vec::new();
    for (mesh_index, (mesh, r)) in character.meshes.iter().zip(&regions).enumerate() {
        // The flush mask in UV space, beside the layers (textures/<mesh>_flush_mask.exr).
        let flush_texture =
            match crate::texture::rasterize_uv_mask(mesh, &r.flush, FLUSH_TEXTURE_SIZE) {
                Some(image) => {
                    let name = format!("textures/flush_mask_{mesh_index}.exr");
                    if writes_layers {
                        crate::texture::write_exr_mask(
                            &staged.path(&name),
                            &image,
                            FLUSH_TEXTURE_SIZE,
                        )
                        .map_err(AuthorError::Input)?;
                    }
                    Some(format!("./{name}"))
                }
                None => None,
            };
        let surface = match &mesh.material {
            Some(m) => fatigue_pxr::read_preview_surfaces(pxr, &request.base, m)?
                .into_iter()
                .next(),
            None => None,
        };
        let masks: Vec<(&'static str, Vec<f32>)> = r
            .regions()
            .iter()
            .map(|(n, w, _)| (*n, w.to_vec()))
            .collect();
        skin_meshes.push(skin::SkinMesh {
            path: &mesh.path,
            point_count: mesh.points.len(),
            masks,
            flush_mask: r.flush.clone(),
            sweat_mask: sweat_mask(r),
            surface,
            flush_texture,
        });
    }
    let skin_step = request
        .skin_step
        .unwrap_or_else(|| (fps / SKIN_SAMPLES_PER_SECOND).round().max(1.0) as usize);
    skin::write(
        pxr,
        &mut staged,
        "skin.usdc",
        &basics,
        &skin_meshes,
        &params,
        skin_step,
        &plan,
    )?;
    sublayers.push("skin.usdc".into());
    interrupt_point()?;

    // chest: the organ model's displacement of the rest points.
    let chest_models: Vec<(usize, fatigue_rig::chest::ChestModel)> = character
        .meshes
        .iter()
        .zip(&regions)
        .enumerate()
        .filter(|(_, (_, r))| r.chest.iter().chain(&r.abdomen).any(|&w| w > 0.0))
        .map(|(i, (m, r))| {
            (
                i,
                fatigue_rig::chest::ChestModel::fit(
                    m,
                    r,
                    &character,
                    &fatigue_rig::chest::ChestOptions::default(),
                ),
            )
        })
        .collect();
    let lung_rest = params.lung_rest_volume_l;
    let heart_rest = params.heart_rest_volume_ml;
    let progress = progress_bar(
        request.show_progress,
        (frame_count * chest_models.len().max(1)) as u64,
        "chest",
    );
    match request.chest {
        ChestMode::Points => {
            let tracks: Vec<chest::PointsTrack<'_>> = chest_models
                .iter()
                .map(|(i, model)| {
                    let params = &params;
                    chest::PointsTrack {
                        mesh_path: character.meshes[*i].path.clone(),
                        point_count: character.meshes[*i].points.len(),
                        evaluate: Box::new(move |f: usize, out: &mut [Vec3]| {
                            model.displacement(
                                params.lung_volume_l[f] - lung_rest,
                                params.heart_volume_ml[f] - heart_rest,
                                out,
                            )
                        }),
                    }
                })
                .collect();
            let chest_options = fatigue_rig::chest::ChestOptions::default();
            let rest = serde_json::json!({
                "lungRestVolumeLitres": lung_rest,
                "heartRestVolumeMillilitres": heart_rest,
                "ribFraction": chest_options.rib_fraction,
                "heartWallFraction": chest_options.heart_wall_fraction,
            });
            chest::write_points_layer(
                pxr,
                &mut staged,
                "chest.usdc",
                &basics,
                "chest",
                &tracks,
                Some(rest),
                &plan,
                &progress,
            )?;
        }
        ChestMode::BlendShapes => {
            let Some(skel_root) = &skel_root else {
                return Err(input_err!("{}: --chest blendshapes needs a skinned character under a SkelRoot; use --chest points", request.base.display()));
            };
            let shapes = chest::BlendShapeInputs {
                character: &character,
                models: &chest_models,
                face_channels: &face_channels,
                face_added: &face_added,
            };
            if writes_layers {
                chest::write_blend_shapes_layer(
                    pxr,
                    &staged.path("chest.usdc"),
                    &basics,
                    skel_root,
                    &shapes,
                    &params,
                )?;
            }
        }
    }
    progress.finish_and_clear();
    sublayers.push("chest.usdc".into());
    interrupt_point()?;

    // anatomy: organs inside the torso.
    if request.anatomy {
        if let Some((i, _)) = chest_models.first() {
            let mesh = &character.meshes[*i];
            let anatomy_options = fatigue_rig::organs::AnatomyOptions {
                rest_lung_volume_l: params.lung_rest_volume_l,
                rest_heart_volume_ml: params.heart_rest_volume_ml,
                ..Default::default()
            };
            let anatomy_model = fatigue_rig::organs::build_anatomy(
                mesh,
                &regions[*i],
                &character,
                &anatomy_options,
            )?;
            let binding = mesh.skinning.as_ref().and_then(|s| {
                let skeleton = character.skeletons.iter().find(|k| k.path == s.skeleton)?;
                let by_name = anatomy_model.bind_joint.as_deref().and_then(|name| {
                    skeleton
                        .joints
                        .iter()
                        .position(|j| j == name || j.rsplit('/').next() == Some(name))
                });
                let chest_joint = by_name.or_else(|| chest_joint_index(skeleton))?;
                Some(anatomy::OrganBinding {
                    skeleton: s.skeleton.clone(),
                    chest_joint: chest_joint as i32,
                    geom_bind_transform: s.geom_bind_transform,
                })
            });
            let parent = skel_root.clone().unwrap_or_else(|| character.root.clone());
            let organs = anatomy::organs_of(&anatomy_model, &params);
            let progress = progress_bar(request.show_progress, frame_count as u64, "anatomy");
            anatomy::write(
                pxr,
                &mut staged,
                "anatomy.usdc",
                &basics,
                &parent,
                organs,
                binding.as_ref(),
                &plan,
                &progress,
            )?;
            progress.finish_and_clear();
            sublayers.push("anatomy.usdc".into());
            interrupt_point()?;
        }
    }

    // droplets on the largest skinned mesh's sweat region.
    if request.droplets {
        if let Some((mesh, r)) = character
            .meshes
            .iter()
            .zip(&regions)
            .max_by_key(|(m, _)| m.points.len())
        {
            let parent = skel_root.clone().unwrap_or_else(|| character.root.clone());
            let progress = progress_bar(request.show_progress, frame_count as u64, "droplets");
            droplets::write(
                pxr,
                &mut staged,
                "droplets.usdc",
                &basics,
                &parent,
                mesh,
                &sweat_mask(r),
                &params,
                character.up_axis,
                &droplets::DropletOptions::default(),
                &plan,
                &progress,
            )?;
            progress.finish_and_clear();
            sublayers.push("droplets.usdc".into());
            interrupt_point()?;
        }
    }

    // motion: the one SkelAnimation.
    // Whether the joint samples went into clips (a static pose has none).
    let mut motion_chunked = false;
    if let (Some(skel_root), Some(mut animation)) = (&skel_root, animation) {
        // A take longer than the capture plays only while the capture lasts.
        let mut shot_motion = FirstFrames::new(animation.as_mut(), frame_count);
        motion_chunked = shot_motion.frame_count() > 1;
        let progress = progress_bar(
            request.show_progress,
            shot_motion.frame_count() as u64,
            "motion",
        );
        motion::write(
            pxr,
            &mut staged,
            "motion.usdc",
            &basics,
            skel_root,
            &mut shot_motion,
            &plan,
            &progress,
        )?;
        progress.finish_and_clear();
        sublayers.push("motion.usdc".into());
        interrupt_point()?;
    }

    // markers: the optical markers, for comparison with the retargeted skeleton.
    if let Some(markers) = &request.markers {
        let c3d = fatigue_motion::c3d::read_c3d(markers)?;
        if writes_layers {
            let parent = character.root.clone();
            layers::markers::write(
                pxr,
                &staged.path("markers.usdc"),
                &basics,
                &parent,
                &c3d,
                character.up_axis,
            )?;
        }
        sublayers.push("markers.usdc".into());
        interrupt_point()?;
    }

    // Root and shot.
    let mut order: Vec<String> = layers::LAYER_ORDER
        .iter()
        .filter(|l| sublayers.iter().any(|s| s == *l))
        .map(|s| s.to_string())
        .collect();
    if request.chest == ChestMode::BlendShapes {
        // Its complete blend-shape lists (face channels included) must win over the face
        // layer's face-only ones: USD arrays do not merge across layers.
        if let (Some(chest), Some(face)) = (
            order.iter().position(|l| l == "chest.usdc"),
            order.iter().position(|l| l == "face.usda"),
        ) {
            let layer = order.remove(chest);
            order.insert(face, layer);
        }
    }
    let provenance = serde_json::json!({
        "inputs": {
            "capture": capture_record(&request.capture),
            "base": input_record(&request.base),
            "motion": motion_record(&request.motion),
            "subject": request.profile_source.as_deref().map(input_record).unwrap_or(serde_json::Value::String("default".into())),
        },
        "subject": serde_json::to_value(&request.profile).unwrap_or_default(),
        "model": model_token(request.model),
        "chest": match request.chest { ChestMode::Points => "points", ChestMode::BlendShapes => "blendshapes" },
        "captureStartSeconds": offset_s,
        "measured": params.provenance.iter().filter(|(_, p)| *p == fatigue_physiology::Provenance::Measured).map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "estimated": params.provenance.iter().filter(|(_, p)| *p == fatigue_physiology::Provenance::Estimated).map(|(n, _)| n.clone()).collect::<Vec<_>>(),
    });
    if writes_layers {
        if plan.chunked() {
            let chunked: Vec<&str> = order
                .iter()
                .map(String::as_str)
                .filter(|l| {
                    ["state.usda", "face.usda", "skin.usdc", "anatomy.usdc", "droplets.usdc"]
                        .contains(l)
                        // `--chest blendshapes` writes its layer whole, without chunks.
                        || (*l == "chest.usdc" && request.chest == ChestMode::Points)
                        || (*l == "motion.usdc" && motion_chunked)
                })
                .collect();
            check_chunks_present(&request.out, &plan, &chunked)?;
        }
        shot::write_root(
            pxr,
            &staged.path(shot::ROOT_LAYER),
            &basics,
            &order,
            provenance,
        )?;
        let base_rel = relative_asset_path(&request.base, staged.final_dir());
        shot::write_shot(pxr, &staged.path(shot::SHOT_LAYER), &basics, &base_rel)?;
    }
    let written = staged.commit()?;
    let layers = crate::output::summarize_files(&written, &request.out);
    Ok(AuthorSummary {
        out: request.out.clone(),
        frames: frame_count,
        fps,
        duration_s: frame_count as f64 / fps,
        capture_start_s: offset_s,
        layers,
        seconds: started.elapsed().as_secs_f64(),
        warnings,
        measured: params
            .provenance
            .iter()
            .filter(|(_, p)| *p == fatigue_physiology::Provenance::Measured)
            .map(|(n, _)| n.clone())
            .collect(),
        estimated: params
            .provenance
            .iter()
            .filter(|(_, p)| *p == fatigue_physiology::Provenance::Estimated)
            .map(|(n, _)| n.clone())
            .collect(),
    })
}

/// The clip plan for this run, checking `--frames` against the chunk grid.
fn clip_plan(
    request: &AuthorRequest,
    frame_count: usize,
) -> Result<crate::clips::ClipPlan, AuthorError> {
    let mut plan = crate::clips::ClipPlan {
        chunk_frames: request.chunk_frames,
        frame_count,
        only_frames: None,
        write_layers: true,
    };
    match &request.part {
        RunPart::Whole => {}
        RunPart::Chunks(range) => {
            if !plan.chunked() {
                return Err(input_err!("--frames needs value clips: the take has {frame_count} frames and --chunk-frames is {} (use a smaller --chunk-frames)", request.chunk_frames));
            }
            let c = request.chunk_frames;
            if range.start % c != 0
                || (range.end % c != 0 && range.end < frame_count)
                || range.start >= frame_count
            {
                return Err(input_err!("--frames {}:{} must start on a chunk boundary (a multiple of --chunk-frames {c}) and end on one or at the take's end ({frame_count})", range.start, range.end));
            }
            plan.only_frames = Some(range.clone());
            plan.write_layers = false;
        }
        RunPart::Assemble => {
            if !plan.chunked() {
                return Err(input_err!("--assemble needs value clips: the take has {frame_count} frames and --chunk-frames is {}", request.chunk_frames));
            }
            plan.only_frames = Some(0..0);
        }
    }
    Ok(plan)
}

/// `--assemble` ties together chunks earlier runs wrote: every one of `chunked_layers`
/// must be there.
fn check_chunks_present(
    out: &Path,
    plan: &crate::clips::ClipPlan,
    chunked_layers: &[&str],
) -> Result<(), AuthorError> {
    if plan.only_frames.as_ref().is_some_and(|r| r.is_empty()) {
        for layer in chunked_layers {
            let name = layer.split_once('.').map_or(*layer, |(stem, _)| stem);
            for (k, chunk) in plan.chunks().iter().enumerate() {
                let file = out.join(crate::clips::chunk_name(name, k));
                if !file.exists() {
                    return Err(input_err!(
                        "{}: missing (frames {}:{}); run `author --frames {}:{}` first",
                        file.display(),
                        chunk.start,
                        chunk.end,
                        chunk.start,
                        chunk.end
                    ));
                }
            }
        }
    }
    Ok(())
}

fn capture_label(input: &CaptureInput) -> String {
    match input {
        CaptureInput::File(p) => p.display().to_string(),
        CaptureInput::InMemory { label, .. } => label.clone(),
    }
}

fn capture_record(input: &CaptureInput) -> serde_json::Value {
    match input {
        CaptureInput::File(p) => input_record(p),
        CaptureInput::InMemory { label, .. } => serde_json::json!({ "name": label }),
    }
}

fn motion_record(source: &MotionSource) -> serde_json::Value {
    match source {
        MotionSource::Rest => serde_json::Value::String("rest pose".into()),
        MotionSource::Bvh { path, .. } => input_record(path),
        MotionSource::Procedural(o) => {
            serde_json::json!({ "procedural": format!("{:?}", o.exercise) })
        }
    }
}

fn model_token(model: Model) -> &'static str {
    match model {
        Model::Data => "data",
        Model::Sine => "sine",
    }
}

/// Stop between layers once SIGINT/SIGTERM has arrived: the error unwinds the run, and
/// dropping its StagedOutput removes the staging folder after the last write.
fn interrupt_point() -> Result<(), AuthorError> {
    crate::output::check_interrupted().map_err(|e| AuthorError::Input(e.to_string()))
}

/// The joint the rib cage hangs on: the procedural "Chest", Rigify "spine_003",
/// Mixamo "Spine2", CMU "Spine1", Unreal "spine_03", else the deepest spine joint below the neck.
fn chest_joint_index(skeleton: &fatigue_rig::Skeleton) -> Option<usize> {
    const NAMES: [&str; 7] = [
        "Chest",
        "spine_003",
        "mixamorig:Spine2",
        "Spine2",
        "spine_03",
        "Spine1",
        "chest",
    ];
    for name in NAMES {
        if let Some(i) = (0..skeleton.joints.len()).find(|&j| skeleton.joint_name(j) == name) {
            return Some(i);
        }
    }
    (0..skeleton.joints.len())
        .rev()
        .find(|&j| skeleton.joint_name(j).to_lowercase().contains("spine"))
}
