//! The synthetic point arrays of the bridge benchmark, defined so that numpy computes
//! bit-identical values (benches/peers/sdf_points.py implements the same formula).
//!
//! Every input is an exact f32 (integers below 2^16 over a power of two), and frame `f`
//! is `base + f * step` in f32 arithmetic: one IEEE multiply (exact here) and one add,
//! the same two operations numpy's float32 arrays perform, so both sides write the same
//! bytes and usdc's value deduplication cannot favour either.

use glam::Vec3;

/// Knuth's multiplicative hash constant: spreads consecutive indices over 0..2^16.
const HASH: u64 = 2_654_435_761;

fn base_component(k: u64) -> f32 {
    ((k * HASH) % 65_536) as f32 / 65_536.0
}

fn step_component(k: u64) -> f32 {
    ((k % 7) as f32 - 3.0) / 1024.0
}

/// Frame `frame` of an array of `count` points.
pub fn points(count: usize, frame: usize) -> Vec<Vec3> {
    let f = frame as f32;
    (0..count as u64)
        .map(|i| {
            let c = |axis: u64| base_component(3 * i + axis) + f * step_component(3 * i + axis);
            Vec3::new(c(0), c(1), c(2))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_differ_and_repeat_exactly() {
        let a = points(1000, 3);
        assert_eq!(a, points(1000, 3), "the formula must be deterministic");
        assert_ne!(
            a,
            points(1000, 4),
            "consecutive frames must differ (no dedup shortcut)"
        );
    }

    #[test]
    fn first_values_match_the_numpy_formula() {
        // By hand: 2654435761 = 0x9E3779B1, so k = 1 hashes to 0x79B1 and k = 0 to 0.
        let p = points(1, 0);
        assert_eq!(p[0].x, 0.0);
        assert_eq!(p[0].y, (0x79B1 as f32) / 65_536.0);
        assert_eq!(points(1, 2)[0].x, 2.0 * (-3.0 / 1024.0));
    }

    /// The peer script's numpy formula gives the same bytes (what makes the two sides of
    /// the bridge benchmark write the same data). Skips where the venv's pxr is missing.
    #[test]
    fn peer_script_builds_the_same_arrays() {
        use pyo3::prelude::*;
        let script = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../benches/peers/sdf_points.py"
        );
        let result = fatigue_pxr::with_pxr(|pxr| {
            let py = pxr.py;
            let run = || -> PyResult<Vec<Vec<u8>>> {
                let util = py.import("importlib.util")?;
                let spec = util.call_method1("spec_from_file_location", ("sdf_points", script))?;
                let module = util.call_method1("module_from_spec", (&spec,))?;
                spec.getattr("loader")?
                    .call_method1("exec_module", (&module,))?;
                let (samples, _types) = module
                    .call_method1("synthetic_samples", (3, 500))?
                    .extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?;
                let series = samples
                    .call_method0("values")?
                    .try_iter()?
                    .next()
                    .expect("one attribute")?;
                series
                    .try_iter()?
                    .map(|item| {
                        item?
                            .get_item(1)?
                            .call_method0("tobytes")?
                            .extract::<Vec<u8>>()
                    })
                    .collect()
            };
            run().map_err(|e| fatigue_pxr::PxrError::Python {
                context: "running sdf_points.synthetic_samples".into(),
                message: e.to_string(),
            })
        });
        let frames = match result {
            Ok(frames) => frames,
            Err(fatigue_pxr::PxrError::PxrMissing(why)) => {
                eprintln!("SKIP peer_script_builds_the_same_arrays: {why}");
                return;
            }
            Err(e) => panic!("{e}"),
        };
        assert_eq!(frames.len(), 3);
        for (f, bytes) in frames.iter().enumerate() {
            let ours: Vec<u8> = points(500, f)
                .iter()
                .flat_map(|p| [p.x, p.y, p.z])
                .flat_map(f32::to_le_bytes)
                .collect();
            assert_eq!(bytes, &ours, "frame {f} differs between Rust and numpy");
        }
    }
}
