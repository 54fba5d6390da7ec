//! Times the synthetic capture and prints what it contains.
//! `cargo run --release -p fatigue-physiology --example synth_stats`

use fatigue_physiology::synth::{synthesize, SynthOptions};

fn main() {
    let options = SynthOptions {
        noise: 0.3,
        ..SynthOptions::default()
    };
    let start = std::time::Instant::now();
    let (capture, truth) = synthesize(&options);
    let elapsed = start.elapsed();
    let samples: usize = capture.channels.iter().map(|c| c.samples.len()).sum();
    println!(
        "synthesize: {:.3} s for {} channels, {} samples",
        elapsed.as_secs_f64(),
        capture.channels.len(),
        samples
    );
    println!(
        "beats {}, breaths {}, SCRs {}, sweat onset {:.1} s",
        truth.r_peaks_s.len(),
        truth.breath_onsets_s.len(),
        truth.scr_onsets_s.len(),
        truth.sweat_onset_s
    );
    let c = &truth.curves;
    for t in [10.0, 40.0, 90.0, 149.0, 180.0, 209.0] {
        let i = ((t * c.rate_hz) as usize).min(c.hr_bpm.len() - 1);
        println!(
            "t={t:5.0} s  hr {:5.1}  resp {:4.1}/min  Vt {:.2} L  temp {:.2} C  gsr {:.2} uS  bvp amp {:.2}",
            c.hr_bpm[i], c.resp_rate_bpm[i], c.tidal_volume_l[i], c.skin_temp_c[i], c.gsr_tonic_us[i], c.bvp_amplitude[i]
        );
    }
}
