// Test binaries of this crate embed Python: point their rpath at the libpython that
// pyo3 was configured with, so they never pick up another Python's library (FACTS.md).
fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
}
