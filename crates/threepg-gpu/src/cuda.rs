//! The generated source on an NVIDIA GPU: compiled at run time by NVRTC for the device's
//! architecture and launched one thread per run through `cudarc`, whose CUDA libraries are
//! loaded when first needed. Without a driver, NVRTC or a device, [`CudaKernel::compile`]
//! returns [`GpuError::NoDevice`] saying which is missing, and never crashes.

use crate::{Buffers, GpuError};
use cudarc::driver::{CudaContext, CudaFunction, CudaStream, LaunchConfig, PushKernelArg};
use cudarc::nvrtc::{compile_ptx_with_opts, CompileOptions};
use std::sync::Arc;

/// Threads per block: small enough for a kernel that uses every register of a thread.
const BLOCK: u32 = 128;

/// A generated program compiled for the first CUDA device.
pub struct CudaKernel {
    stream: Arc<CudaStream>,
    func: CudaFunction,
    /// The device's name and compute capability.
    pub device: String,
}

impl std::fmt::Debug for CudaKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CudaKernel({})", self.device)
    }
}

fn driver(e: impl std::fmt::Debug) -> GpuError {
    GpuError::Driver(format!("{e:?}"))
}

/// Whether the CUDA driver and NVRTC libraries can be loaded; `Err` names the missing one.
pub fn libraries() -> Result<(), GpuError> {
    // SAFETY: only tries to open the shared libraries
    if !unsafe { cudarc::driver::sys::is_culib_present() } {
        return Err(GpuError::NoDevice("no CUDA driver library (libcuda) was found".into()));
    }
    // SAFETY: as above
    if !unsafe { cudarc::nvrtc::sys::is_culib_present() } {
        return Err(GpuError::NoDevice("no NVRTC library (libnvrtc, CUDA toolkit 12) was found".into()));
    }
    Ok(())
}

/// Runs `f`, turning a panic inside the CUDA bindings into an error.
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, GpuError>) -> Result<T, GpuError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|_| Err(GpuError::Driver(format!("the CUDA libraries failed during {what}"))))
}

impl CudaKernel {
    /// Compiles `source` with NVRTC (`--fmad=false`, IEEE division and square root) for the
    /// first device and loads it.
    pub fn compile(source: &str) -> Result<CudaKernel, GpuError> {
        libraries()?;
        guarded("compilation", || {
            let n = CudaContext::device_count().map_err(|e| GpuError::NoDevice(format!("CUDA driver: {e:?}")))?;
            if n < 1 {
                return Err(GpuError::NoDevice("the CUDA driver sees no GPU".into()));
            }
            let ctx = CudaContext::new(0).map_err(driver)?;
            let (major, minor) = ctx.compute_capability().map_err(driver)?;
            let name = ctx.name().map_err(driver)?;
            let opts = CompileOptions {
                fmad: Some(false),
                prec_div: Some(true),
                prec_sqrt: Some(true),
                ftz: Some(false),
                options: vec![format!("--gpu-architecture=compute_{major}{minor}"), "--std=c++17".into()],
                name: Some("threepg_kernel.cu".into()),
                ..Default::default()
            };
            let ptx = compile_ptx_with_opts(source, opts)
                .map_err(|e| GpuError::Compile(format!("NVRTC failed on the generated kernel: {e:?}")))?;
            let module = ctx.load_module(ptx).map_err(driver)?;
            let func = module.load_function("threepg_runs").map_err(driver)?;
            Ok(CudaKernel { stream: ctx.default_stream(), func, device: format!("{name} (sm_{major}{minor})") })
        })
    }

    /// Runs every run of `b`: the outputs and their masks (`n_cells × n`), and the kernel's
    /// time in milliseconds (between events around the launch).
    pub(crate) fn run(&self, b: &Buffers, n_cells: usize) -> Result<(Vec<f64>, Vec<f64>, f64), GpuError> {
        guarded("a run", || {
            let s = &self.stream;
            let at_least_one = |v: &[f64]| if v.is_empty() { vec![0.0] } else { v.to_vec() };
            let at_least_one_i = |v: &[i32]| if v.is_empty() { vec![0] } else { v.to_vec() };
            let inputs = s.clone_htod(&at_least_one(&b.inputs)).map_err(driver)?;
            let clim = s.clone_htod(&at_least_one(&b.climate)).map_err(driver)?;
            let cser = s.clone_htod(&at_least_one_i(&b.series)).map_err(driver)?;
            let cls = s.clone_htod(&at_least_one_i(&b.month_class)).map_err(driver)?;
            let lit = s.clone_htod(&at_least_one(&b.lit)).map_err(driver)?;
            let idx = s.clone_htod(&at_least_one_i(&b.idx)).map_err(driver)?;
            let ctab = s.clone_htod(&b.cells).map_err(driver)?;
            let size = (n_cells * b.n).max(1);
            let mut out = s.alloc_zeros::<f64>(size).map_err(driver)?;
            let mut outm = s.alloc_zeros::<f64>(size).map_err(driver)?;
            let n = b.n as i64;
            let blocks = b.n.div_ceil(BLOCK as usize) as u32;
            let cfg = LaunchConfig { grid_dim: (blocks.max(1), 1, 1), block_dim: (BLOCK, 1, 1), shared_mem_bytes: 0 };
            let timing = Some(cudarc::driver::sys::CUevent_flags::CU_EVENT_DEFAULT);
            let start = s.record_event(timing).map_err(driver)?;
            let mut launch = s.launch_builder(&self.func);
            launch
                .arg(&n)
                .arg(&inputs)
                .arg(&clim)
                .arg(&cser)
                .arg(&cls)
                .arg(&lit)
                .arg(&idx)
                .arg(&ctab)
                .arg(&mut out)
                .arg(&mut outm);
            // SAFETY: the arguments are those of codegen's `threepg_runs`, with the buffer sizes
            // the program was generated for (`Buffers::new`)
            unsafe { launch.launch(cfg) }.map_err(driver)?;
            let end = s.record_event(timing).map_err(driver)?;
            let ms = start.elapsed_ms(&end).map_err(driver)? as f64;
            let values = s.clone_dtoh(&out).map_err(driver)?;
            let masks = s.clone_dtoh(&outm).map_err(driver)?;
            Ok((values, masks, ms))
        })
    }
}
