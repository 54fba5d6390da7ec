//! BVH text (`bvh::parse_bvh`): Ok or Err on any input, never a panic; and a file it accepts
//! must survive what the pipeline does next with it (rest pose, sampling, forward kinematics).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(bvh) = fatigue_motion::bvh::parse_bvh(&text, Path::new("fuzz.bvh")) else {
        return;
    };
    let _ = (bvh.fps(), bvh.duration_s(), bvh.channel_count());
    let rest = bvh.rest_local_transforms();
    let _ = bvh.world_transforms_of(&rest);
    if bvh.frame_count() > 0 {
        for frame in 0..bvh.frame_count().min(3) {
            let _ = bvh.world_positions(frame);
        }
        let _ = bvh.sample_local_transforms(bvh.frame_count() as f64 * 0.5 + 0.25);
    }
});
