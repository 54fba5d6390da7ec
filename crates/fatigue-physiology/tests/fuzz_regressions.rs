//! Subject profiles that once crashed `Profile::from_toml_str` or what is derived from an
//! accepted profile (found by the `subject_toml` fuzz target in `fuzz/`), replayed so they stay
//! fixed. Every file under `tests/fuzz-cases/subject_toml/` is replayed; a new crash input only
//! needs to be dropped there.

use fatigue_physiology::Profile;
use std::path::{Path, PathBuf};

fn cases(target: &str) -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-cases")
        .join(target);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries.map(|e| e.unwrap().path()).collect(),
        Err(_) => return Vec::new(),
    };
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
            (path, text)
        })
        .collect()
}

/// What the fuzz target checks: a refused profile names its source; an accepted one gives
/// finite model inputs.
fn replay(name: &str, text: &str) {
    match Profile::from_toml_str(text, name) {
        Err(error) => {
            let message = error.to_string();
            assert!(
                message.contains(name),
                "error does not name {name}: {message}"
            );
        }
        Ok(profile) => {
            let lungs = profile.lung_volumes();
            for (what, value) in [
                ("hr_max_bpm", profile.hr_max_bpm()),
                ("resting_hr_bpm", profile.resting_hr_bpm()),
                ("vo2max", profile.vo2max_ml_kg_min()),
                ("tlc_l", lungs.tlc_l),
                ("frc_l", lungs.frc_l),
                ("vt_l", lungs.vt_l),
            ] {
                assert!(value.is_finite(), "{name}: {what} is {value}");
            }
        }
    }
}

#[test]
fn subject_toml_cases_never_panic() {
    for (path, text) in cases("subject_toml") {
        replay(&path.display().to_string(), &text);
    }
}
