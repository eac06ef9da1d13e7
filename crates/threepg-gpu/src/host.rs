//! The generated source compiled for the CPU and loaded as a shared library: the check of the
//! generated code on machines without a GPU, and a CPU engine of its own.
//!
//! - [`HostKernel::compile`]: its host branch, as C, by the system C compiler (`$CC`, else
//!   `cc`).
//! - [`HostKernel::compile_cuda_on_cpu`]: its CUDA branch, the code NVRTC compiles, as C++ by
//!   the system C++ compiler (`$CXX`, else `c++`), with a small header that maps CUDA's
//!   built-ins (`blockIdx`, `threadIdx`, `__longlong_as_double`, the qualifiers) and
//!   launches the kernel's threads one after the other.
//!
//! Flags: `-O1 -ffp-contract=off -fno-builtin` (no fused multiply-adds, no compile-time
//! evaluation of library calls), so that every operation is the one the `f64` model performs,
//! with the same C library; then those of `THREEPG_KERNEL_CFLAGS` (for example `-O0`, which
//! compiles about three times faster, for checks of few runs: the results are the same bits).

use crate::{Buffers, GpuError};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

type Entry = unsafe extern "C" fn(
    first: i64,
    end: i64,
    n: i64,
    inputs: *const f64,
    clim: *const f64,
    cser: *const i32,
    cls: *const i32,
    lit: *const f64,
    idx: *const i32,
    ctab: *const i32,
    out: *mut f64,
    outm: *mut f64,
    acos_v: extern "C" fn(f64) -> f64,
    atan_v: extern "C" fn(f64) -> f64,
    pow_s: extern "C" fn(f32, f32) -> f32,
);

extern "C" fn acos_vector(x: f64) -> f64 {
    threepg_core::Real::acos_vector_libm(x)
}

extern "C" fn atan_vector(x: f64) -> f64 {
    threepg_core::Real::atan_vector_libm(x)
}

/// The power of the CPU's float32 lanes ([`threepg_batch::Single`]) on one lane, for the float32
/// kernel on the host (the same bits whatever the lane).
extern "C" fn pow_single(x: f32, y: f32) -> f32 {
    threepg_batch::kernels::pow_single(&[x], &[y])[0]
}

/// A generated program compiled for this CPU.
pub struct HostKernel {
    entry: Entry,
    _lib: libloading::Library,
}

impl std::fmt::Debug for HostKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("HostKernel")
    }
}

static BUILDS: AtomicUsize = AtomicUsize::new(0);

/// CUDA's built-ins on the CPU, before the source (its `__CUDACC_RTC__` branch then compiles).
const CUDA_ON_CPU_HEADER: &str = r#"
#include <cmath>
#include <cstring>
#define __CUDACC_RTC__ 1
#define __device__
#define __global__
#define __forceinline__ inline
using std::exp; using std::log; using std::pow; using std::sqrt; using std::sin; using std::cos;
using std::acos; using std::atan; using std::fabs; using std::trunc; using std::round;
struct tp_dim3 { unsigned x, y, z; };
static thread_local tp_dim3 blockIdx, threadIdx;
static const tp_dim3 blockDim = {128, 1, 1};
static inline double __longlong_as_double(long long b) { double d; std::memcpy(&d, &b, sizeof d); return d; }
"#;

/// After the source: the kernel's threads one after the other, with the host entry's signature.
const CUDA_ON_CPU_LAUNCH: &str = r#"
extern "C" void threepg_runs_on_cpu(tp_long first, tp_long end, tp_long n, const double* in, const double* clim,
    const int* cser, const int* cls, const double* lit, const int* idx, const int* ctab, double* out, double* outm,
    double (*)(double), double (*)(double), float (*)(float, float)) {
  for (tp_long i = first; i < end; ++i) {
    blockIdx.x = (unsigned)(i / blockDim.x);
    threadIdx.x = (unsigned)(i % blockDim.x);
    threepg_runs(n, in, clim, cser, cls, lit, idx, ctab, out, outm);
  }
}
"#;

impl HostKernel {
    /// Compiles the host branch of `source` (from [`crate::codegen::source`]) as C and loads it.
    pub fn compile(source: &str) -> Result<HostKernel, GpuError> {
        Self::build("c", "CC", "cc", source, "threepg_runs\0")
    }

    /// Compiles the CUDA branch of `source` as C++ with CUDA's built-ins mapped to the CPU, and
    /// loads it: the code the GPU runs, checked without a GPU (CUDA's `acos`/`atan` are the C
    /// library's here, where the host branch uses the vector library's as the model).
    pub fn compile_cuda_on_cpu(source: &str) -> Result<HostKernel, GpuError> {
        let text = format!("{CUDA_ON_CPU_HEADER}{source}{CUDA_ON_CPU_LAUNCH}");
        Self::build("c++", "CXX", "c++", &text, "threepg_runs_on_cpu\0")
    }

    fn build(language: &str, var: &str, default: &str, source: &str, entry: &str) -> Result<HostKernel, GpuError> {
        let dir = std::env::temp_dir().join(format!(
            "threepg-gpu-{}-{}",
            std::process::id(),
            BUILDS.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).map_err(|e| GpuError::Compile(format!("{}: {e}", dir.display())))?;
        let compiler = std::env::var(var).unwrap_or_else(|_| default.into());
        let result = Self::build_in(&dir, language, &compiler, var, source, entry);
        let _ = std::fs::remove_dir_all(&dir);
        result
    }

    fn build_in(
        dir: &std::path::Path,
        language: &str,
        cc: &str,
        var: &str,
        source: &str,
        entry: &str,
    ) -> Result<HostKernel, GpuError> {
        let (src, lib): (PathBuf, PathBuf) = (dir.join("threepg_kernel.src"), dir.join("libthreepg_kernel.so"));
        std::fs::write(&src, source).map_err(|e| GpuError::Compile(format!("{}: {e}", src.display())))?;
        let output = Command::new(cc)
            .args(["-x", language, "-O1", "-fPIC", "-shared", "-ffp-contract=off", "-fno-builtin", "-fno-fast-math"])
            .args(["-w"])
            .args(std::env::var("THREEPG_KERNEL_CFLAGS").unwrap_or_default().split_whitespace())
            .arg("-o")
            .arg(&lib)
            .arg(&src)
            .arg("-lm")
            .output()
            .map_err(|e| GpuError::Compile(format!("cannot run the compiler `{cc}` (set {var}): {e}")))?;
        if !output.status.success() {
            let log = String::from_utf8_lossy(&output.stderr);
            let tail: Vec<&str> = log.lines().take(20).collect();
            return Err(GpuError::Compile(format!("`{cc}` failed on the generated kernel:\n{}", tail.join("\n"))));
        }
        // every symbol resolved now (a missing one is an error here, not a crash in a run)
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        // SAFETY: the library is the one just compiled from generated code: no initialisers
        let lib: libloading::Library = unsafe { Library::open(Some(&lib), RTLD_NOW | RTLD_LOCAL) }
            .map_err(|e| GpuError::Compile(format!("cannot load the compiled kernel: {e}")))?
            .into();
        // SAFETY: `threepg_runs` has the signature of `Entry` (codegen's host entry)
        let entry: Entry = *unsafe { lib.get::<Entry>(entry.as_bytes()) }
            .map_err(|e| GpuError::Compile(format!("the compiled kernel has no entry: {e}")))?;
        Ok(HostKernel { entry, _lib: lib })
    }

    /// Runs every run of `b` on the threads of rayon's current pool, in tasks of `task` runs.
    pub(crate) fn run(&self, b: &Buffers, out: &mut [f64], outm: &mut [f64], task: usize) {
        struct Out(*mut f64, *mut f64);
        // SAFETY: every task writes the elements of its own runs only (`c·n + i`, `i` in the task)
        unsafe impl Sync for Out {}
        let o = Out(out.as_mut_ptr(), outm.as_mut_ptr());
        let n = b.n as i64;
        let tasks = b.n.div_ceil(task.max(1));
        (0..tasks).into_par_iter().for_each(|t| {
            let first = (t * task) as i64;
            let end = ((t + 1) * task).min(b.n) as i64;
            let o = &o;
            // SAFETY: the buffers have the sizes the program was generated for (`Buffers::new`);
            // runs first..end write only their own output elements
            unsafe {
                (self.entry)(
                    first,
                    end,
                    n,
                    b.inputs.as_ptr(),
                    b.climate.as_ptr(),
                    b.series.as_ptr(),
                    b.month_class.as_ptr(),
                    b.lit.as_ptr(),
                    b.idx.as_ptr(),
                    b.cells.as_ptr(),
                    o.0,
                    o.1,
                    acos_vector,
                    atan_vector,
                    pow_single,
                )
            }
        });
    }
}
