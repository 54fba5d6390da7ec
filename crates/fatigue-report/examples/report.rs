//! Writes a report without the CLI (which embeds Python): handy for looking at the figures.
//!
//!     cargo run -p fatigue-report --example report -- CAPTURE|synth OUT [BVH] [FPS]

use fatigue_physiology::{compute, Model, ParamOptions, Profile, Sex};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [source, out, rest @ ..] = args.as_slice() else {
        eprintln!("usage: report CAPTURE|synth OUT [BVH] [FPS]");
        std::process::exit(2);
    };
    let capture = if source == "synth" {
        fatigue_physiology::synth::synthesize(&Default::default()).0
    } else {
        fatigue_signals::read_capture(Path::new(source), &Default::default())?
    };
    let features = fatigue_signals::process(&capture, &Default::default())?;
    let bvh = rest
        .first()
        .map(fatigue_motion::bvh::read_bvh)
        .transpose()?;
    let fps = rest.get(1).map(|f| f.parse()).transpose()?.unwrap_or(30.0);
    let params = compute(
        &features,
        &Profile::default_for(Sex::Male),
        &ParamOptions::covering(&features, fps, Model::Data),
    )?;
    let started = std::time::Instant::now();
    let files = fatigue_report::write_report(
        &capture,
        &features,
        &params,
        bvh.as_ref(),
        Path::new(out),
        &Default::default(),
    )?;
    for f in &files {
        println!("{} ({} bytes)", f.display(), std::fs::metadata(f)?.len());
    }
    eprintln!("report written in {:.2} s", started.elapsed().as_secs_f64());
    Ok(())
}
