//! The author benchmark: a whole take through `fatigue_author::pipeline::author`, the same
//! code `fatigue-usd author`/`demo` run, onto a procedural character.
//!
//! Inputs are built before the clock starts (the character asset and the synthesized
//! capture are written to disk): what is timed is the author run itself, reading the base
//! and the capture, conditioning the signals, the physiology, the geometry and every layer.
//!
//! Where the time goes, without touching the pipeline: each layer is saved (to a staging
//! folder, then renamed, which keeps the mtime) in a fixed order, so the gaps between the
//! files' modification times are the per-layer costs, compute and pxr together (and, for a
//! gap, whatever the pipeline did between two saves: see [`layer_includes`]).

use crate::measure::{reset_peak_rss, seconds_since, CpuSamples, CpuTimeline, Usage};
use clap::Args;
use fatigue_author::pipeline::{self, AuthorRequest, CaptureInput, MotionSource};
use fatigue_motion::procedural::{Exercise as Motion, MotionOptions};
use fatigue_physiology::synth::{Exercise, SynthOptions};
use fatigue_rig::CharacterOptions;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

#[derive(Args, Debug)]
pub struct AuthorArgs {
    /// Length of the take (the mocap), seconds.
    #[arg(long, default_value_t = 120.0)]
    pub seconds: f64,
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Target vertex count of the procedural character (the result is within ~10 %).
    #[arg(long, default_value_t = 10_000)]
    pub vertices: usize,
    /// Work folder: the base goes to <out>/character, the shot to <out>/shot.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frames per value-clip chunk of the heavy layers (0: one layer each); default: the
    /// pipeline's.
    #[arg(long)]
    pub chunk_frames: Option<usize>,
    /// Also time signal conditioning on its own (it runs again inside the author run).
    #[arg(long)]
    pub time_signals: bool,
}

/// Seconds of capture before the mocap starts (the synthetic capture's TTL edge).
const MOCAP_START_S: f64 = 1.0;

/// What each layer's time covers besides its own writing, in pipeline order
/// (crates/fatigue-author/src/pipeline.rs).
fn layer_includes(name: &str) -> &'static str {
    match name {
        "state.usda" => {
            "reading the base and the capture, signal conditioning, physiology, regions, then the FatigueAPI state"
        }
        "face.usda" => "face shapes and weights",
        "skin.usdc" => "region masks, flush and sweat primvars",
        "chest.usdc" => "chest model fit and per-frame points",
        "anatomy.usdc" => "organ build and per-frame organ points",
        "droplets.usdc" => "sweat droplet simulation and points",
        "motion.usdc" => "the SkelAnimation",
        "fatigue.usda" | "shot.usda" => "root/shot layers",
        "textures" => "flush mask textures (written with the skin layer)",
        "(commit)" => "moving the staged files into place",
        _ => "",
    }
}

pub fn run(args: &AuthorArgs) -> Result<String, String> {
    let valid =
        args.seconds >= 1.0 && args.seconds.is_finite() && args.fps > 0.0 && args.fps.is_finite();
    if !valid {
        return Err(format!(
            "--seconds {} and --fps {} must be positive (seconds at least 1)",
            args.seconds, args.fps
        ));
    }
    let base = write_base(&args.out.join("character"), args.vertices)?;
    let vertices: usize = fatigue_rig::procedural::build(&character_options(args.vertices))
        .meshes
        .iter()
        .map(|m| m.points.len())
        .sum();
    let request = take_request(args, base)?;
    let expected_frames = (args.seconds * args.fps).round() as usize;

    let signals_s = if args.time_signals {
        let started = Instant::now();
        pipeline::load_features(&request.capture, &request.read_options)
            .map_err(|e| e.to_string())?;
        Some(seconds_since(started))
    } else {
        None
    };

    let inputs = Usage::now();
    // The take's peak should not count what building its inputs freed (the synthetic
    // capture's truth curves): where the OS allows, the high-water mark restarts here.
    let peak_reset = reset_peak_rss();
    let before = Usage::now();
    let timeline = CpuTimeline::start();
    let wall_start = SystemTime::now();
    let started = Instant::now();
    let summary = pipeline::author(&request).map_err(|e| e.to_string())?;
    let total_s = seconds_since(started);
    let wall_end = SystemTime::now();
    let after = Usage::now();
    let cpu = timeline.finish();

    let layers = layer_breakdown(&request.out, wall_start, wall_end, &cpu);
    let report = serde_json::json!({
        "bench": "author",
        "side": "fatigue-usd author (Rust, release)",
        "seconds": args.seconds,
        "fps": args.fps,
        "frames": summary.frames,
        "expected_frames": expected_frames,
        "chunk_frames": request.chunk_frames,
        "vertices": vertices,
        "total_s": total_s,
        "per_frame_ms": 1000.0 * total_s / summary.frames.max(1) as f64,
        "cpu_s": after.cpu_since(&before),
        "sys_s": after.sys_s - before.sys_s,
        "signals_s": signals_s,
        "layers": layers,
        "shot_bytes": layers.iter().filter_map(|l| l["bytes"].as_u64()).sum::<u64>(),
        "chest_layer": request.out.join("chest.usdc"),
        "peak_rss_building_inputs_mib": inputs.peak_rss_mib,
        "peak_rss_reset": peak_reset,
        "peak_rss_before_author_mib": before.peak_rss_mib,
        "peak_rss_mib": after.peak_rss_mib,
        "warnings": summary.warnings,
    });
    Ok(report.to_string())
}

fn character_options(vertices: usize) -> CharacterOptions {
    CharacterOptions {
        vertices,
        ..CharacterOptions::default()
    }
}

/// The procedural character as a base asset on disk, like `fatigue-usd character` writes it.
fn write_base(dir: &Path, vertices: usize) -> Result<PathBuf, String> {
    if !(500..=2_000_000).contains(&vertices) {
        return Err(format!(
            "--vertices {vertices} is out of range 500..2000000"
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("character.usda");
    let character = fatigue_rig::procedural::build(&character_options(vertices));
    let doc = format!("fatigue-bench procedural character, {vertices} target vertices");
    fatigue_pxr::with_pxr(|pxr| {
        fatigue_author::character::write_character(pxr, &path, &character, &doc)
    })
    .map_err(|e| e.to_string())?;
    Ok(path)
}

/// A synthetic capture one second longer than the take (the mocap starts at 1 s) and a
/// jumping-jacks motion exactly `seconds` long, so the shot has seconds x fps frames.
fn take_request(args: &AuthorArgs, base: PathBuf) -> Result<AuthorRequest, String> {
    let capture_s = args.seconds + MOCAP_START_S;
    // A sixth idle, half exercise, the rest cool-down (the demo's proportions, stretched).
    let synth = SynthOptions {
        exercise: Exercise::JumpingJacks,
        idle_s: capture_s / 6.0,
        duration_s: capture_s / 2.0,
        cooldown_s: capture_s / 3.0,
        noise: 0.2,
        seed: args.seed,
        ..SynthOptions::default()
    };
    synth.validate().map_err(|e| e.to_string())?;
    let (capture, truth) = fatigue_physiology::synth::synthesize(&synth);
    let motion = MotionOptions {
        exercise: Motion::JumpingJacks,
        fps: args.fps,
        idle_s: (truth.exercise_start_s - truth.mocap_start_s).max(0.0),
        exercise_s: truth.exercise_end_s - truth.exercise_start_s,
        cooldown_s: synth.cooldown_s,
        ..MotionOptions::default()
    };
    // On disk, as a farm run reads it: the pipeline conditions a capture file as it reads
    // it, so the take's memory does not hold the recording.
    let capture_path = args.out.join("capture.csv");
    fatigue_signals::csv_format::write_capture(&capture, &capture_path)
        .map_err(|e| e.to_string())?;
    drop(capture);
    let mut request = AuthorRequest::new(
        CaptureInput::File(capture_path),
        base,
        args.out.join("shot"),
    );
    request.motion = MotionSource::Procedural(motion);
    request.fps = Some(args.fps);
    if let Some(frames) = args.chunk_frames {
        request.chunk_frames = frames;
    }
    Ok(request)
}

/// Per-layer seconds from the modification times of every file the run wrote, in the
/// order they were saved. A layer's value-clip chunks and manifest (`clips/chest.0003.usdc`,
/// saved just before `chest.usdc`) are summed into the layer's row.
fn layer_breakdown(
    out: &Path,
    start: SystemTime,
    end: SystemTime,
    cpu: &CpuSamples,
) -> Vec<serde_json::Value> {
    let mut saved = Vec::new();
    files_under(out, Path::new(""), &mut saved);
    saved.sort();
    let gap = |from: SystemTime, to: SystemTime| {
        to.duration_since(from)
            .map(|d| d.as_secs_f64())
            .unwrap_or(0.0)
    };
    let cpu_between = |from: SystemTime, to: SystemTime| cpu.between(from, to).unwrap_or(0.0);
    let mut groups: Vec<LayerTime> = Vec::new();
    let mut previous = start;
    for (modified, name, bytes) in &saved {
        let key = layer_key(name);
        let (seconds, cpu_s) = (gap(previous, *modified), cpu_between(previous, *modified));
        previous = *modified;
        let group = match groups.iter_mut().position(|g| g.key == key) {
            Some(i) => &mut groups[i],
            None => {
                groups.push(LayerTime {
                    key: key.clone(),
                    layer: key,
                    seconds: 0.0,
                    cpu_s: 0.0,
                    bytes: 0,
                    files: 0,
                    ends: *modified,
                });
                groups.last_mut().expect("just pushed")
            }
        };
        if !name.contains('/') {
            group.layer = name.clone();
        }
        group.seconds += seconds;
        group.cpu_s += cpu_s;
        group.bytes += bytes;
        group.files += 1;
        group.ends = *modified;
    }
    groups.push(LayerTime {
        key: String::new(),
        layer: "(commit)".into(),
        seconds: gap(previous, end),
        cpu_s: cpu_between(previous, end),
        bytes: 0,
        files: 0,
        ends: end,
    });
    groups
        .into_iter()
        .map(|g| {
            // The peak RSS so far when the layer's last file was saved: where it rises is
            // where the memory goes.
            let peak = cpu.at(g.ends).map(|u| u.peak_rss_mib);
            serde_json::json!({ "layer": g.layer, "seconds": g.seconds, "cpu_s": g.cpu_s, "bytes": g.bytes, "files": g.files, "peak_rss_mib_after": peak, "includes": layer_includes(&g.layer) })
        })
        .collect()
}

/// Every file below `dir` as (mtime, path relative to the walk's root with '/', bytes).
fn files_under(dir: &Path, relative: &Path, found: &mut Vec<(SystemTime, String, u64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let rel = relative.join(entry.file_name());
        match entry.metadata() {
            Ok(m) if m.is_dir() => files_under(&path, &rel, found),
            Ok(m) => {
                if let Ok(modified) = m.modified() {
                    let name = rel
                        .components()
                        .map(|c| c.as_os_str().to_string_lossy())
                        .collect::<Vec<_>>()
                        .join("/");
                    found.push((modified, name, m.len()));
                }
            }
            Err(_) => {}
        }
    }
}

/// The layer a file belongs to: "chest.usdc", "clips/chest.0003.usdc" and
/// "clips/chest.manifest.usda" -> "chest"; "textures/flush_mask_0.exr" -> "textures".
fn layer_key(name: &str) -> String {
    let file = name.strip_prefix("clips/").unwrap_or(name);
    let first = file.split('/').next().unwrap_or(file);
    first.split('.').next().unwrap_or(first).to_string()
}

struct LayerTime {
    key: String,
    /// The top-level layer file's name, else the key.
    layer: String,
    seconds: f64,
    cpu_s: f64,
    bytes: u64,
    files: usize,
    /// When its last file was saved.
    ends: SystemTime,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn clip_chunks_belong_to_their_layer() {
        assert_eq!(layer_key("clips/chest.0003.usdc"), "chest");
        assert_eq!(layer_key("clips/chest.manifest.usda"), "chest");
        assert_eq!(layer_key("chest.usdc"), "chest");
        assert_eq!(layer_key("textures/flush_mask_0.exr"), "textures");
    }

    #[test]
    fn breakdown_charges_each_gap_to_the_file_saved_at_its_end() {
        let dir =
            std::env::temp_dir().join(format!("fatigue-bench-breakdown-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("clips")).expect("temp dir");
        let start = SystemTime::now() - Duration::from_secs(100);
        let names = [
            "state.usda",
            "clips/chest.0000.usdc",
            "clips/chest.0001.usdc",
            "chest.usdc",
            "shot.usda",
        ];
        // Saved 10, 30, 59, 60 and 61 s after the start.
        for (name, at) in names.iter().zip([10u64, 30, 59, 60, 61]) {
            let file = std::fs::File::create(dir.join(name)).expect("temp file");
            file.set_modified(start + Duration::from_secs(at))
                .expect("set mtime");
        }
        let no_cpu = crate::measure::CpuTimeline::start().finish();
        let rows = layer_breakdown(&dir, start, start + Duration::from_secs(65), &no_cpu);
        let _ = std::fs::remove_dir_all(&dir);
        let seconds: Vec<(String, f64)> = rows
            .iter()
            .map(|r| {
                (
                    r["layer"].as_str().unwrap_or("").to_string(),
                    r["seconds"].as_f64().unwrap_or(-1.0),
                )
            })
            .collect();
        let expected = [
            ("state.usda", 10.0),
            ("chest.usdc", 50.0),
            ("shot.usda", 1.0),
            ("(commit)", 4.0),
        ];
        assert_eq!(seconds.len(), expected.len(), "{seconds:?}");
        for ((name, s), (want_name, want_s)) in seconds.iter().zip(expected) {
            assert_eq!(name, want_name);
            assert!((s - want_s).abs() < 1e-6, "{name}: {s} s, want {want_s}");
        }
        assert_eq!(rows[1]["files"], 3);
    }
}
