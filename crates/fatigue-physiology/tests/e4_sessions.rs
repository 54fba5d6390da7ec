//! The real Empatica E4 sessions: flush and sweat rise with exercise (issue 4 bar).
//! Skips when ../shared/data is absent (a fresh clone).

use fatigue_physiology::evaluation::session_phase_means;
use fatigue_physiology::{Profile, Provenance, Sex};
use std::path::PathBuf;

fn e4_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        .join("exercise/e4");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("SKIP: {} not found (shared data absent)", dir.display());
        None
    }
}

fn check_session(name: &str) {
    let Some(dir) = e4_dir() else { return };
    // 4 fps keeps the debug-build test quick; the skin curves change over seconds.
    let (means, params) =
        session_phase_means(&dir.join(name), &Profile::default_for(Sex::Male), 4.0).unwrap();
    eprintln!("{name}:");
    for m in &means {
        eprintln!(
            "  {:<13} {:>5.0}-{:<5.0} flush {:.3} sweat {:.3} glands {:6.2} HR {:5.1} temp {:.2}",
            m.phase.name,
            m.phase.from_s,
            m.phase.to_s,
            m.flush,
            m.sweat,
            m.active_glands,
            m.heart_rate_bpm,
            m.skin_temp_c
        );
    }
    let (rest, last_third) = (&means[0], &means[3]);
    assert!(
        last_third.flush > rest.flush,
        "{name}: flush {} in the last third vs {} at rest",
        last_third.flush,
        rest.flush
    );
    assert!(
        last_third.sweat > rest.sweat + 0.3,
        "{name}: sweat {} in the last third vs {} at rest",
        last_third.sweat,
        rest.sweat
    );
    // A wrist device: no EKG, no belt; both estimated and said so.
    assert_eq!(
        params.provenance_of("heart_rate_bpm"),
        Some(Provenance::Estimated)
    );
    assert_eq!(
        params.provenance_of("lung_volume_l"),
        Some(Provenance::Estimated)
    );
    assert_eq!(params.provenance_of("sweat"), Some(Provenance::Measured));
    assert!(params
        .warnings
        .iter()
        .any(|w| w.starts_with("lung_volume_l:")));
}

#[test]
fn aerobic_session_flushes_and_sweats_late_in_exercise() {
    check_session("AEROBIC/S01");
}

#[test]
fn anaerobic_session_flushes_and_sweats_late_in_exercise() {
    check_session("ANAEROBIC/S01");
}
