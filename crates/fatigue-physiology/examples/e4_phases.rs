//! Per-phase means of flush, sweat and the rest on the real Empatica E4 sessions.
//! `cargo run --release -p fatigue-physiology --example e4_phases [session folder ...]`

use fatigue_physiology::evaluation::session_phase_means;
use fatigue_physiology::{Profile, Sex};
use std::path::PathBuf;

fn main() {
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/exercise/e4"
    ));
    let mut sessions: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    if sessions.is_empty() {
        sessions = vec![data.join("AEROBIC/S01"), data.join("ANAEROBIC/S01")];
    }
    let profile = Profile::default_for(Sex::Male);
    for session in sessions {
        match session_phase_means(&session, &profile, 24.0) {
            Err(e) => eprintln!("{e}"),
            Ok((means, params)) => {
                println!("{}", session.display());
                for w in &params.warnings {
                    println!("  warning: {w}");
                }
                println!(
                    "  {:<14} {:>13} {:>6} {:>6} {:>7} {:>6} {:>6} {:>6} {:>7}",
                    "phase", "span s", "flush", "sweat", "glands", "HR", "resp", "exert", "temp"
                );
                for m in means {
                    println!(
                        "  {:<14} {:>6.0}-{:<6.0} {:>6.3} {:>6.3} {:>7.2} {:>6.1} {:>6.1} {:>6.3} {:>7.2}",
                        m.phase.name, m.phase.from_s, m.phase.to_s, m.flush, m.sweat, m.active_glands,
                        m.heart_rate_bpm, m.resp_rate_bpm, m.exertion, m.skin_temp_c
                    );
                }
            }
        }
    }
}
