// The benchmark binary embeds Python: point its rpath at the libpython that pyo3 was
// configured with, so it never picks up another Python's library (FACTS.md).
fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
}
