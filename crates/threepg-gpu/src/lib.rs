//! # threepg-gpu
//!
//! 3-PG runs on an NVIDIA GPU from the one model of `threepg-core`, with no second copy of its
//! equations: the month step is *traced* ([`trace::Trace`], a number type that records the
//! operations the unchanged model performs), turned into a [`program::Program`] (the set-up of
//! a run, a few month bodies, and the calendar that tells each month which body to run and
//! with which constants), and written out as CUDA C ([`codegen::source`]). NVRTC compiles it
//! at run time; `cudarc` loads the CUDA libraries dynamically, so the crate builds and runs
//! everywhere and [`Device::Cuda`] says clearly when there is no driver or GPU.
//!
//! The same source compiles as C for the CPU ([`Device::Host`]): that is how the generated
//! code is checked without a GPU, bit for bit against `threepg_core::run::<f64>` (both call
//! the same C library) on every reference case.
//!
//! [`Kernel`] serves the batch engine's reduced-output request ([`threepg_batch::Cell`]s of
//! many runs, [`threepg_batch::Reduced`] back), so an analysis can use the GPU by one option.
//!
//! ```no_run
//! use threepg_batch::{Cell, Month};
//! use threepg_gpu::{Device, Kernel, Precision};
//! let base = threepg_core::example::inputs();
//! let cells = [Cell { species: 0, var: threepg_core::Var::biom_stem, month: Month::Last }];
//! let kernel = Kernel::new(&base, &cells, &Default::default(), Device::Cuda, Precision::Double)?;
//! let runs = |i: usize| {
//!     let mut x = base.clone();
//!     x.species[0].parameters.alphaCx *= 1.0 + 1e-4 * i as f64;
//!     x
//! };
//! let out = kernel.run(100_000, &runs)?;
//! println!("{:?}", out.reduced.get(0, 0));
//! # Ok::<(), threepg_gpu::GpuError>(())
//! ```
#![warn(missing_docs)]

pub mod codegen;
pub mod cuda;
pub mod host;
pub mod program;
pub mod trace;

use rayon::prelude::*;
use std::fmt;
use std::time::Instant;
use threepg_batch::{BatchError, BatchOptions, Cell, ParameterTable, Reduced, Runs};
use threepg_core::{Inputs, RunOptions};

pub use codegen::Precision;

/// Where the generated program runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Device {
    /// The first NVIDIA GPU (CUDA driver and NVRTC 12 loaded at run time).
    Cuda,
    /// This CPU: the same source compiled as C (threads of rayon's current pool).
    Host,
    /// This CPU running the source's CUDA branch (what NVRTC compiles), as C++ with CUDA's
    /// built-ins mapped: the GPU's code checked without a GPU.
    CudaOnCpu,
}

/// What went wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No CUDA driver, NVRTC or GPU on this machine.
    NoDevice(String),
    /// The model could not be traced into a program.
    Trace(String),
    /// The generated source did not compile.
    Compile(String),
    /// A CUDA driver call failed.
    Driver(String),
    /// The runs or the request (as the batch engine reports them).
    Batch(BatchError),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoDevice(m) => write!(f, "no CUDA GPU: {m}"),
            GpuError::Trace(m) => write!(f, "tracing the model: {m}"),
            GpuError::Compile(m) => write!(f, "compiling the kernel: {m}"),
            GpuError::Driver(m) => write!(f, "CUDA driver: {m}"),
            GpuError::Batch(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for GpuError {}

impl From<BatchError> for GpuError {
    fn from(e: BatchError) -> Self {
        GpuError::Batch(e)
    }
}

/// The buffers of one launch (layouts in [`codegen`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Buffers {
    pub n: usize,
    pub inputs: Vec<f64>,
    pub climate: Vec<f64>,
    pub series: Vec<i32>,
    pub month_class: Vec<i32>,
    pub lit: Vec<f64>,
    pub idx: Vec<i32>,
    pub cells: Vec<i32>,
}

impl Buffers {
    /// The inputs of runs `runs(0..n)`, which must have the shape of `r0`: the run inputs
    /// number by number, and the climate series: one for the runs with `r0`'s climate, one for
    /// each run of other climate that differs from the run before it (the draws of one grid
    /// cell share one). Runs are made and read on rayon's threads, in chunks.
    fn new(p: &program::Program, r0: &Inputs<f64>, n: usize, runs: Runs) -> Result<Buffers, GpuError> {
        /// Runs per chunk of the parallel pass.
        const CHUNK: usize = 512;
        /// The k-major input buffer, written by the chunks at their own runs' elements.
        struct Columns(*mut f64);
        // SAFETY: each chunk writes the elements `k·n + i` of its own runs `i` only
        unsafe impl Sync for Columns {}
        let n_in = p.n_inputs;
        let mut inputs = vec![0.0; n_in * n];
        let columns = Columns(inputs.as_mut_ptr());
        let columns = &columns;
        // per chunk: the runs whose climate is not r0's, with it where it differs from the run
        // before (in the chunk)
        type Climate = std::sync::Arc<threepg_core::Climate<f64>>;
        type Climates = Vec<(usize, Option<Climate>)>;
        // one climate (the runs of a stand or a cell share it), else the same values
        let same = |a: &Climate, b: &Climate| Climate::ptr_eq(a, b) || a == b;
        let chunks: Vec<Result<Climates, GpuError>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut own: Climates = Vec::new();
                let mut one = Vec::with_capacity(n_in);
                let mut previous_other = false;
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let run = runs(i);
                    if let Some(reason) = threepg_batch::pack::incompatibility(r0, &run) {
                        return Err(BatchError::Incompatible { run: i, reason }.into());
                    }
                    one.clear();
                    program::run_inputs(&run, &mut one);
                    if one.len() != n_in {
                        let reason = format!("{} input numbers instead of {n_in}", one.len());
                        return Err(BatchError::Incompatible { run: i, reason }.into());
                    }
                    for (k, x) in one.iter().enumerate() {
                        // SAFETY: `k·n + i < n_in·n`, and run `i` belongs to this chunk only
                        unsafe { *columns.0.add(k * n + i) = *x };
                    }
                    if same(&run.climate, &r0.climate) {
                        previous_other = false;
                    } else if previous_other
                        && own.iter().rev().find_map(|(_, c)| c.as_ref()).is_some_and(|c| same(c, &run.climate))
                    {
                        own.push((i, None));
                    } else {
                        own.push((i, Some(run.climate)));
                        previous_other = true;
                    }
                }
                Ok(own)
            })
            .collect();
        let mut climate = Vec::with_capacity(program::N_CLIMATE * p.n_months);
        program::run_climate(&r0.climate, &mut climate);
        let mut series = vec![0; n];
        let per_series = program::N_CLIMATE * p.n_months;
        for chunk in chunks {
            for (i, c) in chunk? {
                series[i] = match c {
                    Some(c) => {
                        let k = (climate.len() / per_series) as i32;
                        program::run_climate(&c, &mut climate);
                        k
                    }
                    None => (climate.len() / per_series) as i32 - 1,
                };
            }
        }
        Ok(Buffers {
            n,
            inputs,
            climate,
            series,
            month_class: p.month_class.iter().map(|&c| c as i32).collect(),
            lit: p.lit.clone(),
            idx: p.idx.clone(),
            cells: codegen::cell_table(p),
        })
    }
}

enum Compiled {
    Cuda(cuda::CudaKernel),
    Host(host::HostKernel),
}

/// A program for runs shaped like one stand, compiled for a device.
pub struct Kernel {
    r0: Inputs<f64>,
    cells: Vec<Cell>,
    program: program::Program,
    compiled: Compiled,
    /// Seconds spent tracing and generating the source.
    pub trace_s: f64,
    /// Seconds spent compiling it.
    pub compile_s: f64,
}

impl fmt::Debug for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Kernel").field("cells", &self.cells).field("device", &self.device()).finish()
    }
}

/// The result of [`Kernel::run`].
#[derive(Debug, Clone)]
pub struct Output {
    /// The kept cells, as the batch engine returns them.
    pub reduced: Reduced,
    /// Seconds of the kernel alone (GPU events; the host run's whole time on the CPU).
    pub kernel_s: f64,
    /// Seconds preparing the inputs, copying and collecting (besides the kernel).
    pub transfer_s: f64,
}

impl Kernel {
    /// Traces the model for runs shaped like `r0` (its species, thinning events, months and
    /// settings), keeping `cells`, and compiles the program for `device` in `precision`.
    pub fn new(
        r0: &Inputs<f64>,
        cells: &[Cell],
        options: &RunOptions,
        device: Device,
        precision: Precision,
    ) -> Result<Kernel, GpuError> {
        if device == Device::Cuda {
            cuda::libraries()?;
        }
        let t0 = Instant::now();
        for name in threepg_core::Climate::<f64>::VARIABLES {
            let months = r0.climate.number(name).map_or(0, Vec::len);
            if months != r0.n_months() {
                return Err(GpuError::Trace(format!(
                    "the climate has {months} months of {name}, not {}",
                    r0.n_months()
                )));
            }
        }
        let resolved = threepg_batch::resolve_cells(cells, r0)?;
        let rows: Vec<_> = resolved.iter().map(|c| (c.row(), c.species, c.var)).collect();
        let program = program::trace(r0, &rows, options).map_err(GpuError::Trace)?;
        let source = codegen::source(&program, precision);
        let trace_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let compiled = match device {
            Device::Cuda => Compiled::Cuda(cuda::CudaKernel::compile(&source)?),
            Device::Host => Compiled::Host(host::HostKernel::compile(&source)?),
            Device::CudaOnCpu => Compiled::Host(host::HostKernel::compile_cuda_on_cpu(&source)?),
        };
        Ok(Kernel {
            r0: r0.clone(),
            cells: resolved,
            program,
            compiled,
            trace_s,
            compile_s: t1.elapsed().as_secs_f64(),
        })
    }

    /// Whether runs like `run` can run on this kernel (the structure of the stand it was made
    /// for: species, thinning events, months, settings, start, planting and soil class).
    pub fn fits(&self, run: &Inputs<f64>) -> bool {
        threepg_batch::pack::incompatibility(&self.r0, run).is_none()
    }

    /// The device, in words.
    pub fn device(&self) -> String {
        match &self.compiled {
            Compiled::Cuda(k) => k.device.clone(),
            Compiled::Host(_) => "host CPU (generated code)".into(),
        }
    }

    /// The traced program.
    pub fn program(&self) -> &program::Program {
        &self.program
    }

    /// Runs `n_runs` runs, run `i` with the inputs `runs(i)` (shaped like the stand the kernel
    /// was made for), and keeps the kernel's cells of each.
    pub fn run(&self, n_runs: usize, runs: Runs) -> Result<Output, GpuError> {
        let n_cells = self.cells.len();
        if n_runs == 0 || n_cells == 0 {
            return Ok(Output {
                reduced: Reduced::from_parts(self.cells.clone(), vec![], vec![]),
                kernel_s: 0.0,
                transfer_s: 0.0,
            });
        }
        let t0 = Instant::now();
        let b = Buffers::new(&self.program, &self.r0, n_runs, runs)?;
        let prepared = t0.elapsed().as_secs_f64();
        let (out, outm, kernel_s) = match &self.compiled {
            Compiled::Cuda(k) => {
                let (v, m, ms) = k.run(&b, n_cells)?;
                (v, m, ms / 1000.0)
            }
            Compiled::Host(k) => {
                let t = Instant::now();
                let (mut v, mut m) = (vec![0.0; n_cells * n_runs], vec![0.0; n_cells * n_runs]);
                k.run(&b, &mut v, &mut m, 64);
                (v, m, t.elapsed().as_secs_f64())
            }
        };
        let mut values = vec![0.0; n_runs * n_cells];
        let mut masked = vec![false; n_runs * n_cells];
        for c in 0..n_cells {
            for i in 0..n_runs {
                values[i * n_cells + c] = out[c * n_runs + i];
                masked[i * n_cells + c] = outm[c * n_runs + i] != 0.0;
            }
        }
        let total = t0.elapsed().as_secs_f64();
        Ok(Output {
            reduced: Reduced::from_parts(self.cells.clone(), values, masked),
            kernel_s,
            transfer_s: (total - kernel_s).max(prepared),
        })
    }
}

/// Where a batch of runs is computed: the CPU batch engine or a generated kernel. What the
/// faces' `device` option chooses; each face calls [`Engine::run_parameter_sets`].
#[derive(Clone, Copy)]
pub enum Engine<'a> {
    /// The CPU batch engine (SIMD lanes on every core), with its options.
    Cpu(BatchOptions<'a>),
    /// The generated kernel on `device`, in `precision`.
    Kernel {
        /// The device.
        device: Device,
        /// The kernel's number type.
        precision: Precision,
        /// Options of every run.
        run_options: RunOptions,
    },
}

impl<'a> Engine<'a> {
    /// The engine named by the text options of the Python and R packages: `device` `cpu`,
    /// `cuda` or `cpu-kernel`; `precision` `double` or `single` (float32 lanes on the CPU, a
    /// `float` kernel on a device); `batch` the CPU engine's options (its `math` is the CPU's:
    /// `fast` with a kernel is an error).
    pub fn parse(device: &str, precision: &str, batch: BatchOptions<'a>) -> Result<Engine<'a>, String> {
        let precision = match precision {
            "double" => Precision::Double,
            "single" => Precision::Single,
            p => return Err(format!("precision: `{p}` is not double or single")),
        };
        let device = match device {
            "cpu" => return Ok(Engine::Cpu(BatchOptions { precision, ..batch })),
            "cuda" => Device::Cuda,
            "cpu-kernel" => Device::Host,
            d => return Err(format!("device: `{d}` is not cpu, cuda or cpu-kernel")),
        };
        if batch.kernel != threepg_batch::Kernel::Libm {
            return Err("math: fast is the CPU batch engine's (device cpu); the generated kernel computes \
                        with its device's library"
                .into());
        }
        Ok(Engine::Kernel { device, precision, run_options: batch.run_options })
    }

    /// The runs of `table` applied to `base` with `cells` kept, as
    /// [`threepg_batch::run_parameter_sets`] computes them, on this engine.
    pub fn run_parameter_sets(
        &self,
        base: &Inputs<f64>,
        table: &ParameterTable,
        cells: &[Cell],
    ) -> Result<Reduced, GpuError> {
        match self {
            Engine::Cpu(opts) => Ok(threepg_batch::run_parameter_sets(base, table, cells, opts)?),
            Engine::Kernel { device, precision, run_options } => {
                table.check(base)?;
                let kernel = Kernel::new(base, cells, run_options, *device, *precision)?;
                let runs = |i: usize| table.apply(base, i);
                Ok(kernel.run(table.n_runs(), &runs)?.reduced)
            }
        }
    }
}
