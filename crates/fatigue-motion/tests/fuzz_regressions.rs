//! Inputs that once crashed a reader of this crate (found by the fuzz targets in `fuzz/`, or
//! while writing them), replayed so they stay fixed. Each must give an error that names the
//! file, never a panic, an abort or a stack overflow.
//!
//! Every file under `tests/fuzz-cases/<reader>/` is replayed; a new crash input only needs to
//! be dropped there. Tests that pin down a particular case and its message follow.

use fatigue_motion::bvh::parse_bvh;
use fatigue_motion::c3d::parse_c3d;
use fatigue_motion::jointmap::JointMap;
use fatigue_motion::MotionError;
use std::path::{Path, PathBuf};

fn cases(reader: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-cases")
        .join(reader);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries.map(|e| e.unwrap().path()).collect(),
        Err(_) => return Vec::new(),
    };
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect()
}

/// The message names the file it is about (a fuzz case may be accepted, which is fine too).
fn assert_names_file<T>(result: Result<T, MotionError>, path: &Path) {
    if let Err(error) = result {
        let message = error.to_string();
        assert!(
            message.contains(&path.display().to_string()),
            "error does not name {}: {message}",
            path.display()
        );
    }
}

#[test]
fn bvh_cases_never_panic() {
    for (path, bytes) in cases("bvh") {
        assert_names_file(parse_bvh(&String::from_utf8_lossy(&bytes), &path), &path);
    }
}

#[test]
fn c3d_cases_never_panic() {
    for (path, bytes) in cases("c3d") {
        assert_names_file(parse_c3d(&bytes, &path), &path);
    }
}

#[test]
fn joint_map_cases_never_panic() {
    for (path, bytes) in cases("jointmap") {
        assert_names_file(
            JointMap::from_toml_str(&String::from_utf8_lossy(&bytes), &path),
            &path,
        );
    }
}

#[test]
fn bvh_frame_count_is_not_trusted_for_allocation() {
    // 'Frames: 100000000000000' once reserved 2.4 PB up front and aborted the process.
    let text = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\n\
                Frames: 100000000000000\nFrame Time: 0.1\n1\n";
    let error = parse_bvh(text, Path::new("huge.bvh"))
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with("huge.bvh:") && error.contains("only 1 frame lines"),
        "{error}"
    );
}

#[test]
fn bvh_nesting_is_bounded_not_a_stack_overflow() {
    // 100,000 nested joints once overflowed the stack of the recursive hierarchy parser.
    let depth = 100_000;
    let mut text = String::from("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n");
    text += &"JOINT b\n{\nOFFSET 0 0 0\n".repeat(depth);
    text += &"}\n".repeat(depth + 1);
    text += "MOTION\nFrames: 0\nFrame Time: 0.1\n";
    let error = parse_bvh(&text, Path::new("deep.bvh"))
        .unwrap_err()
        .to_string();
    assert!(error.contains("nest deeper than"), "{error}");
    // The error points at the 256th JOINT, the first one below the limit: line 5 + 3 * 255.
    assert!(error.starts_with("deep.bvh:770:"), "{error}");

    // A realistic depth still reads.
    let mut text = String::from("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n");
    text += &"JOINT b\n{\nOFFSET 0 0 0\n".repeat(60);
    text += &"}\n".repeat(61);
    text += "MOTION\nFrames: 0\nFrame Time: 0.1\n";
    assert_eq!(
        parse_bvh(&text, Path::new("ok.bvh")).unwrap().joints.len(),
        61
    );
}

#[test]
fn c3d_parameter_dimension_overflow_is_an_error() {
    // A parameter with 255 dimensions of 255 each: their product overflowed and panicked.
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-cases/c3d/dimension-product-overflow.c3d");
    let bytes = std::fs::read(&path).unwrap();
    let error = parse_c3d(&bytes, &path).unwrap_err().to_string();
    assert!(error.contains("at byte"), "{error}");
}

#[test]
fn c3d_parameter_data_length_overflow_is_an_error() {
    // A float parameter whose value count times 4 overflowed usize.
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-cases/c3d/parameter-length-overflow.c3d");
    let bytes = std::fs::read(&path).unwrap();
    let error = parse_c3d(&bytes, &path).unwrap_err().to_string();
    assert!(error.contains("at byte"), "{error}");
}

/// Counts stored as floats (POINT:USED, POINT:FRAMES, ANALOG:USED) of 1e30 once sized
/// allocations or loops by usize::MAX.
#[test]
fn c3d_absurd_float_counts_are_errors() {
    let expectations = [
        (
            "points-float-huge.c3d",
            "points: more than a C3D file can hold",
        ),
        (
            "analog-channels-float-huge.c3d",
            "analog channels: more than a C3D file can hold",
        ),
        (
            "frames-float-huge.c3d",
            "data ends after 1 of 18446744073709551615 frames",
        ),
        ("frames-without-points.c3d", "no points or analog channels"),
    ];
    for (name, expected) in expectations {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz-cases/c3d")
            .join(name);
        let bytes = std::fs::read(&path).unwrap();
        let error = parse_c3d(&bytes, &path).unwrap_err().to_string();
        assert!(error.contains(expected), "{name}: {error}");
    }
}
