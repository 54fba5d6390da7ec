//! `fatigue_usd._native`: the command tree and the pipeline API, exposed to Python.
//!
//! Built by maturin into the `fatigue-usd` wheel. It links no libpython: it runs inside
//! whatever Python imports it (usd-core's, or a DCC's), and reaches pxr through that
//! interpreter. usd-core is a GIL build, hence `gil_used = true`.

use pyo3::prelude::*;

/// Run the `fatigue-usd` command line with `argv` (including the program name); returns
/// the exit code (0 ok, 1 a check failed, 2 usage or input error).
#[pyfunction]
fn main(argv: Vec<String>) -> i32 {
    fatigue_cli::run(argv)
}

/// The tool's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule(gil_used = true)]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(main, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
