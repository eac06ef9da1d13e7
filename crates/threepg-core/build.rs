//! Links glibc's vector math library (libmvec) where it exists (x86-64 GNU/Linux), for the
//! two functions r3PG's gfortran build takes from it (see `csrc/libmvec_shim.c`). Elsewhere the
//! scalar C library is used and results may differ from r3PG in the last bit.

use std::path::Path;

fn main() {
    println!("cargo:rustc-check-cfg=cfg(threepg_libmvec)");
    println!("cargo:rerun-if-changed=csrc/libmvec_shim.c");
    println!("cargo:rerun-if-env-changed=THREEPG_NO_LIBMVEC");
    let target = std::env::var("TARGET").unwrap_or_default();
    let dirs = ["/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu", "/usr/lib64", "/lib64", "/usr/lib"];
    let have_libmvec = target == "x86_64-unknown-linux-gnu"
        && std::env::var_os("THREEPG_NO_LIBMVEC").is_none()
        && dirs.iter().any(|d| Path::new(d).join("libmvec.so").exists());
    if have_libmvec {
        cc::Build::new().file("csrc/libmvec_shim.c").opt_level(2).compile("threepg_libmvec_shim");
        println!("cargo:rustc-link-lib=dylib=mvec");
        println!("cargo:rustc-cfg=threepg_libmvec");
    } else {
        println!(
            "cargo:warning=libmvec not found: solar tables use the scalar C library (last-bit differences from r3PG)"
        );
    }
}
