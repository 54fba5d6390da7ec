use crate::{Failure, Verbosity, EXIT_OK};
use clap::Args;
use std::path::{Path, PathBuf};

/// Summarize a capture, a layer or a shot, or a base asset's body regions.
///
/// A readable summary of a capture (channels, rates, events) or of a USD layer or shot
/// (frames, prims, attributes, value ranges); with --regions, the body regions found on a
/// base asset.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  fatigue-usd inspect capture.csv\n  fatigue-usd inspect shot/shot.usda --json\n  fatigue-usd inspect --regions character.usda"
)]
pub struct InspectArgs {
    pub path: PathBuf,
    /// Treat PATH as a base asset and print the regions found on each mesh.
    #[arg(long)]
    pub regions: bool,
    #[arg(long)]
    pub json: bool,
    /// How many time samples per attribute are scanned for value ranges.
    #[arg(long, default_value_t = 8)]
    pub samples: usize,
}

pub fn is_usd(path: &Path) -> bool {
    matches!(
        path.extension().and_then(|e| e.to_str()),
        Some("usd" | "usda" | "usdc" | "usdz")
    )
}

pub fn run(args: InspectArgs, verbosity: Verbosity) -> Result<i32, Failure> {
    if args.regions {
        return regions(&args);
    }
    if is_usd(&args.path) {
        let summary = fatigue_pxr::with_pxr(|pxr| {
            fatigue_pxr::read_stage_summary(pxr, &args.path, args.samples)
        })?;
        if args.json {
            println!(
                "{}",
                serde_json::to_string_pretty(&summary).unwrap_or_default()
            );
            return Ok(EXIT_OK);
        }
        let frames = (summary.end_time_code - summary.start_time_code + 1.0).max(0.0);
        println!(
            "{}: upAxis {}, metersPerUnit {}, {} frames at {} fps ({:.1} s)",
            summary.path,
            summary.up_axis,
            summary.meters_per_unit,
            frames,
            summary.time_codes_per_second,
            frames / summary.time_codes_per_second.max(1e-9)
        );
        for s in &summary.sublayers {
            println!("  sublayer {s}");
        }
        for p in &summary.prims {
            println!("{} {}", p.path, p.type_name);
            for a in &p.attributes {
                if a.time_samples == 0 && verbosity.verbose == 0 && a.range.is_none() {
                    continue;
                }
                let range = a
                    .range
                    .map(|(lo, hi)| format!("  [{lo:.4} .. {hi:.4}]"))
                    .unwrap_or_default();
                let samples = if a.time_samples > 0 {
                    format!("  {} samples", a.time_samples)
                } else {
                    String::new()
                };
                println!("    {} {}{}{}", a.type_name, a.name, samples, range);
            }
        }
        return Ok(EXIT_OK);
    }
    let capture = fatigue_author::pipeline::read_capture(
        &args.path,
        &fatigue_signals::ReadOptions::default(),
    )?;
    if args.json {
        let channels: Vec<_> = capture.channels.iter().map(|c| {
            let (lo, hi) = c.samples.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            serde_json::json!({ "name": c.name, "role": c.role, "unit": c.unit, "rate_hz": c.rate_hz, "start_s": c.start_s, "samples": c.samples.len(), "duration_s": c.duration_s(), "min": lo, "max": hi })
        }).collect();
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({ "source": capture.source, "format": capture.format, "channels": channels, "events": capture.events })).unwrap_or_default());
        return Ok(EXIT_OK);
    }
    println!(
        "{} ({} format), {:.1} s",
        capture.source.display(),
        capture.format,
        capture.end_s()
    );
    for c in &capture.channels {
        let (lo, hi) = c
            .samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        println!(
            "  {:<12} {:<6} {:>8.2} Hz  {:>9} samples  {:>7.1} s  [{lo:.3} .. {hi:.3}] {}",
            c.name,
            format!("{:?}", c.role).to_lowercase(),
            c.rate_hz,
            c.samples.len(),
            c.duration_s(),
            c.unit
        );
    }
    for e in &capture.events {
        println!("  event {:>9.3} s  {:?} {}", e.time_s, e.kind, e.label);
    }
    Ok(EXIT_OK)
}

fn regions(args: &InspectArgs) -> Result<i32, Failure> {
    let character =
        fatigue_pxr::with_pxr(|pxr| fatigue_pxr::read_character(pxr, &args.path, None))?;
    let regions = fatigue_rig::regions::find_regions(
        &character,
        &fatigue_rig::regions::RegionConfig::default(),
    )?;
    if args.json {
        let out: Vec<_> = regions.iter().map(|r| {
            let counts: serde_json::Map<String, serde_json::Value> = r.regions().iter().map(|(n, w, src)| (n.to_string(), serde_json::json!({ "vertices": fatigue_rig::regions::MeshRegions::count(w, 0.0), "core": fatigue_rig::regions::MeshRegions::count(w, 0.5), "source": src }))).collect();
            serde_json::json!({ "mesh": r.mesh, "points": r.chest.len(), "regions": counts, "landmarks": r.landmarks })
        }).collect();
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        println!(
            "{}: up {}, metersPerUnit {}, {} mesh(es), {} skeleton(s)",
            character.source,
            character.up_axis.as_token(),
            character.meters_per_unit,
            character.meshes.len(),
            character.skeletons.len()
        );
        for r in &regions {
            print!("{}", r.summary());
        }
    }
    Ok(EXIT_OK)
}
