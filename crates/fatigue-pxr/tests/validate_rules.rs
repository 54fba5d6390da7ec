//! `validate` catches each of fatigue-usd's own rules when a layer breaks it: a small shot in
//! tests/validate breaks every one (ours.usda says it was written by fatigue-usd).

use fatigue_pxr::{validate_shot, with_pxr};
use std::path::Path;

#[test]
fn every_own_rule_fires_on_the_layer_that_breaks_it() {
    let shot = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/validate/shot.usda"
    ));
    let report = with_pxr(|pxr| validate_shot(pxr, shot, 100)).unwrap();
    assert!(!report.passed());
    assert_eq!(
        report.layers_checked.len(),
        1,
        "{:?}",
        report.layers_checked
    );
    let ours: Vec<String> = report
        .findings
        .iter()
        .filter(|f| !f.check.starts_with("UsdValidation:"))
        .map(|f| format!("{} {}: {}", f.severity, f.check, f.message))
        .collect();
    for expected in [
        "error units: ours.usda: upAxis Z differs from the stage Y",
        "error relative-paths: ours.usda: absolute asset path /absolute/elsewhere.usda",
        "error relative-paths: ours.usda: /Root/Body.tex is an absolute path /abs/texture.exr",
        "error over-targets: ours.usda: over /Root/Missing lands on no prim the base defines",
        "error point-counts: /Root/Body: 2 points at time 1, base has 3",
        "error skel-animation: /Root/Anim: translations has 1 entries at time 0, expected 2",
        "error skel-animation: /Root/Anim: scales not authored (Hydra 2 drops the geometry)",
    ] {
        assert!(
            ours.iter().any(|f| f == expected),
            "missing {expected:?} in {ours:#?}"
        );
    }
    // The base's own mesh and the over on a prim it defines are fine.
    assert!(!ours.iter().any(|f| f.contains("over /Root/Body ")));
    assert!(!ours.iter().any(|f| f.contains("rotations")));
}
