//! The bridge benchmark: time samples of one point3f[] written through `fatigue-pxr`.
//!
//! The arrays are built before the clock starts, as the peer's numpy arrays are: what is
//! timed is exactly the bridge (Rust slice -> numpy view -> Vt array -> SetTimeSample)
//! and pxr's own work, from `Layer::create` to the renamed file.

use crate::measure::{seconds_since, Usage};
use crate::synthetic;
use clap::Args;
use fatigue_pxr::{with_pxr, AttrOptions, Layer, Specifier, Value};
use glam::Vec3;
use std::path::PathBuf;
use std::time::Instant;

/// The prim both sides write (benches/peers/sdf_points.py uses the same path).
pub const PRIM: &str = "/Points";

#[derive(Args, Debug)]
pub struct BridgeArgs {
    /// Time samples to write.
    #[arg(long, default_value_t = 1000)]
    pub frames: usize,
    /// Points per sample.
    #[arg(long, default_value_t = 10_000)]
    pub points: usize,
    /// The .usdc to write (overwritten).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &BridgeArgs) -> Result<String, String> {
    if args.frames == 0 || args.points == 0 {
        return Err("--frames and --points must be at least 1".into());
    }
    let samples: Vec<Vec<Vec3>> = (0..args.frames)
        .map(|f| synthetic::points(args.points, f))
        .collect();
    let (author_s, save_s, cpu_s) = with_pxr(|pxr| {
        let before = Usage::now();
        let started = Instant::now();
        let layer = Layer::create(pxr, &args.out)?;
        layer.prim(pxr, PRIM, Specifier::Def, Some("Points"))?;
        layer.attribute(pxr, PRIM, "points", "point3f[]", &AttrOptions::default())?;
        let attr = layer.attribute_path(pxr, PRIM, "points")?;
        for (frame, points) in samples.iter().enumerate() {
            layer.set_time_sample(pxr, &attr, frame as f64, Value::Vec3fArray(points))?;
        }
        let author_s = seconds_since(started);
        let saving = Instant::now();
        layer.save()?;
        Ok((
            author_s,
            seconds_since(saving),
            Usage::now().cpu_since(&before),
        ))
    })
    .map_err(|e| e.to_string())?;
    let report = serde_json::json!({
        "bench": "bridge",
        "side": "fatigue-pxr bridge (Rust, release)",
        "frames": args.frames,
        "points": args.points,
        "author_s": author_s,
        "save_s": save_s,
        "total_s": author_s + save_s,
        "cpu_s": cpu_s,
        "file_bytes": std::fs::metadata(&args.out).map(|m| m.len()).unwrap_or(0),
        "peak_rss_mib": Usage::now().peak_rss_mib,
    });
    Ok(report.to_string())
}
