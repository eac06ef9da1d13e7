//! Makes the absence of the r3PG reference data visible when the tests are built (cargo shows a
//! build script's `cargo:warning=` lines): the tests that need the data are then skipped (and
//! fail when `THREEPG_REQUIRE_SHARED` is set). The folder is looked up as
//! `threepg_testkit::shared::dir` does: `THREEPG_SHARED`, or `../shared` beside the workspace.
//! The script runs again when `THREEPG_SHARED` changes; at run time every skipped test says so
//! on standard error too.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=THREEPG_SHARED");
    let dir = match std::env::var_os("THREEPG_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"))
            .join("../../../shared"),
    };
    println!("cargo:rerun-if-changed=build.rs");
    if !dir.join("reference").is_dir() {
        println!(
            "cargo:warning=r3PG reference data not found at {}: the reference tests will be SKIPPED (set THREEPG_SHARED; THREEPG_REQUIRE_SHARED=1 makes this an error)",
            dir.display()
        );
    }
}
