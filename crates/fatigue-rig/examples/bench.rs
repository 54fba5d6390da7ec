//! Timings for the report: `cargo run --release -p fatigue-rig --example bench`.
//! Builds the procedural character at 10k and 50k vertices, finds regions, fits the chest,
//! and runs the chest loop for 108,000 frames (15 minutes at 120 fps) on 10k points.

use std::time::Instant;

use fatigue_rig::chest::{ChestModel, ChestOptions};
use fatigue_rig::organs::{build_anatomy, AnatomyOptions};
use fatigue_rig::procedural::{build, CharacterOptions};
use fatigue_rig::regions::{find_regions, RegionConfig};
use glam::Vec3;

fn main() {
    for vertices in [10_000, 50_000] {
        let started = Instant::now();
        let character = build(&CharacterOptions {
            vertices,
            ..CharacterOptions::default()
        });
        let built = started.elapsed();
        let started = Instant::now();
        let regions = find_regions(&character, &RegionConfig::default()).expect("regions");
        let found = started.elapsed();
        let started = Instant::now();
        let chest = ChestModel::fit(
            &character.meshes[0],
            &regions[0],
            &character,
            &ChestOptions::default(),
        );
        let fitted = started.elapsed();
        let started = Instant::now();
        let anatomy = build_anatomy(
            &character.meshes[0],
            &regions[0],
            &character,
            &AnatomyOptions::default(),
        )
        .expect("anatomy");
        let organs_built = started.elapsed();
        println!(
            "{vertices} target: {} points; build {:.1} ms, regions {:.1} ms, chest fit {:.1} ms, organs {:.1} ms",
            character.meshes[0].points.len(),
            built.as_secs_f64() * 1e3,
            found.as_secs_f64() * 1e3,
            fitted.as_secs_f64() * 1e3,
            organs_built.as_secs_f64() * 1e3
        );
        if vertices == 10_000 {
            let mut out = vec![Vec3::ZERO; character.meshes[0].points.len()];
            let frames = 108_000;
            let started = Instant::now();
            let mut checksum = 0.0f32;
            for frame in 0..frames {
                let t = frame as f32 / 120.0;
                chest.displacement(0.25 * (t * 1.5).sin(), 35.0 * (t * 7.0).sin(), &mut out);
                checksum += out[frame % out.len()].y;
            }
            let elapsed = started.elapsed().as_secs_f64();
            println!("chest loop: {frames} frames x {} points in {elapsed:.2} s ({:.2} us/frame; checksum {checksum:.1})", out.len(), elapsed / frames as f64 * 1e6);
            let mut organs = anatomy.organs.clone();
            let started = Instant::now();
            for frame in 0..10_000 {
                let t = frame as f32 / 120.0;
                anatomy.deform_into(
                    3.0 + 0.25 * (t * 1.5).sin(),
                    240.0 - 35.0 * (t * 7.0).sin(),
                    &mut organs,
                );
            }
            let points: usize = organs.iter().map(|o| o.points.len()).sum();
            println!(
                "organ deform: {:.2} us/frame ({points} organ points)",
                started.elapsed().as_secs_f64() / 10_000.0 * 1e6
            );
        }
    }
}
