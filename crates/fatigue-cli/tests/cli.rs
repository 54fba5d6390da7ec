//! The binary as a user meets it: exit codes and messages.

use std::process::Command;

fn fatigue_usd() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fatigue-usd"))
}

#[test]
fn without_pxr_the_error_says_which_python_where_it_looked_and_the_fix() {
    let empty = tempfile::tempdir().unwrap();
    let layer = empty.path().join("x.usda");
    std::fs::write(&layer, "#usda 1.0\n").unwrap();
    // A venv with no site-packages: the embedded interpreter finds no pxr.
    let out = fatigue_usd()
        .args(["inspect", layer.to_str().unwrap()])
        .env("VIRTUAL_ENV", empty.path())
        .env_remove("FATIGUE_USD_VENV")
        .env_remove("PYTHONPATH")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(0) {
        eprintln!("SKIP: the base Python itself has pxr installed, so this machine cannot show the missing-pxr error");
        return;
    }
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("cannot import pxr"), "{stderr}");
    assert!(
        stderr.contains("Python:") && stderr.contains("searched sys.path"),
        "{stderr}"
    );
    assert!(stderr.contains("pip install usd-core"), "{stderr}");
}

#[test]
fn every_subcommand_has_help_with_an_example() {
    for sub in [
        "author",
        "demo",
        "synth",
        "features",
        "character",
        "inspect",
        "diff",
        "validate",
    ] {
        let out = fatigue_usd().args([sub, "--help"]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{sub}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("Example"),
            "{sub} --help has no example:\n{text}"
        );
    }
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(
        fatigue_usd()
            .args(["author"])
            .output()
            .unwrap()
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        fatigue_usd()
            .args(["no-such"])
            .output()
            .unwrap()
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        fatigue_usd()
            .arg("--version")
            .output()
            .unwrap()
            .status
            .code(),
        Some(0)
    );
}

#[test]
fn a_missing_capture_names_the_file() {
    let out = fatigue_usd()
        .args(["features", "/nonexistent/capture.csv"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.starts_with("fatigue-usd: error:") && stderr.contains("/nonexistent/capture.csv"),
        "{stderr}"
    );
}
