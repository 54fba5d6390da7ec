//! Subject profiles (`Profile::from_toml_str`): Ok or Err on any text, never a panic; and a
//! profile that validated must give the model finite inputs.
#![no_main]

use fatigue_physiology::Profile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(profile) = Profile::from_toml_str(&text, "fuzz.toml") else {
        return;
    };
    let lungs = profile.lung_volumes();
    for (what, value) in [
        ("hr_max_bpm", profile.hr_max_bpm()),
        ("resting_hr_bpm", profile.resting_hr_bpm()),
        ("vo2max", profile.vo2max_ml_kg_min()),
        ("hr_tau_on_s", profile.hr_tau_on_s()),
        ("hr_tau_off_s", profile.hr_tau_off_s()),
        ("max_exercise_vt_l", profile.max_exercise_vt_l()),
        ("tlc_l", lungs.tlc_l),
        ("frc_l", lungs.frc_l),
        ("irv_l", lungs.irv_l),
    ] {
        assert!(value.is_finite(), "{what} = {value} for an accepted profile");
    }
    let _ = profile.to_toml_string();
});
