fn main() {
    // Lets `cargo test` of this crate link against libpython.
    pyo3_build_config::add_libpython_rpath_link_args();
}
