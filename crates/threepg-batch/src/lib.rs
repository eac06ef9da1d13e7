//! # threepg-batch
//!
//! Many runs of the 3-PG model at once: ensembles of parameter sets, sites and climates,
//! [`Lanes`] of runs advanced in lockstep by one pass of the unchanged model of
//! `threepg-core`, lane-chunks spread over all cores with rayon.
//!
//! * [`run_reduced`]: selected `(species, variable, month)` cells of each of up to millions of
//!   runs; memory is proportional to what is kept (runs are produced lazily by a closure).
//! * [`run_full`]: every output of a few runs.
//! * [`run_parameter_sets`]: runs from a base input and a [`ParameterTable`] of overrides.
//!
//! Results are deterministic: a run's values do not depend on its lane, the batch size, the
//! lane width or the thread count (arithmetic is IEEE-exact and every lane of every width uses
//! one kernel for the elementary functions). The kernel is chosen by [`BatchOptions::kernel`]:
//!
//! * [`Kernel::Libm`] (default): the C library's `exp`/`ln`/`pow`, bit for bit the scalar `f64`
//!   path (`threepg_core::run::<f64>`, r3PG-exact). With [`LaneWidth::Auto`] the runs go on
//!   16 lanes of the vector kernels where those compute this machine's C library's bits
//!   ([`kernels::agrees_with_libm`]: glibc ≥ 2.28 on x86-64 with AVX2 + FMA), with the whole
//!   month step compiled for AVX-512 or AVX2 + FMA, picked at run time
//!   ([`kernels::with_isa`]); else on 8 lanes, each calling the C library.
//! * [`Kernel::Vector`]: the vector kernels of [`kernels`] (glibc's algorithms, written for
//!   lanes) and the month step compiled for the CPU in any case, 16 lanes by default. On the
//!   machines above that is the same bits as `Libm`; with another C library the results agree
//!   with the scalar `f64` path to within 1e-12, not bit for bit. The `Scalar` width runs
//!   `Lanes<1, Vector>`.
//!
//! [`BatchOptions::precision`] [`Precision::Single`] runs float32 lanes instead ([`Single`], 16
//! runs per pass; docs/single-precision.md).
//!
//! [`implementation`] says which kernel and width a batch runs on. A width given explicitly
//! keeps its kernel: `Libm` with `X8` or `X16` always calls the C library lane by lane.
//!
//! ```
//! use threepg_batch::{run_reduced, BatchOptions, Cell, Month};
//! use threepg_core::Var;
//! let base = threepg_core::example::inputs();
//! let runs = |i: usize| {
//!     let mut x = base.clone();
//!     x.species[0].parameters.alphaCx *= 1.0 + 0.01 * i as f64;
//!     x
//! };
//! let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
//! let out = run_reduced(10, &runs, &cells, &BatchOptions::default()).unwrap();
//! assert_eq!(out.n_runs(), 10);
//! println!("{:?}", out.get(3, 0));
//! ```
#![warn(missing_docs)]

pub mod kernels;
pub mod lanes;
pub mod pack;
pub mod table;

pub use lanes::{Float, LaneMask, Lanes, Libm, MathKernel, Pack, Single, Vector};
pub use table::ParameterTable;

use pack::ClimateCache;
use rayon::prelude::*;
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use threepg_core::{run, FullOutput, Inputs, MonthView, Observer, RunOptions, Var, YearMonth};

/// How many runs advance together in one pass of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LaneWidth {
    /// The width and implementation that are fastest for the kernel ([`implementation`],
    /// measured in BENCHMARKS.md): 16 lanes of the vector kernels, whose calls then work on two
    /// independent vectors at a time, and 8 lanes where [`Kernel::Libm`] must call the C
    /// library per lane, whose calls gain nothing from more.
    #[default]
    Auto,
    /// One run per pass: the plain `f64` path (the baseline).
    Scalar,
    /// 8 runs per pass (16 in [`Precision::Single`], where 8 are no faster).
    X8,
    /// 16 runs per pass.
    X16,
}

impl LaneWidth {
    /// [`LaneWidth::Auto`] made concrete for `kernel`; other widths as they are.
    pub fn resolve(self, kernel: Kernel) -> LaneWidth {
        implementation(kernel, self).1
    }

    /// Runs per pass with `kernel`.
    pub fn lanes(self, kernel: Kernel) -> usize {
        match self.resolve(kernel) {
            LaneWidth::Scalar => 1,
            LaneWidth::Auto | LaneWidth::X8 => 8,
            LaneWidth::X16 => 16,
        }
    }
}

/// Which implementation of `exp`, `ln`, `pow` the runs of a batch use (the same for every lane,
/// lane width, batch size and thread count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The C library's bits: bit for bit the scalar `f64` path (r3PG-exact runs); computed by
    /// the vector kernels where they agree with the C library ([`implementation`]), else by the
    /// C library per lane ([`Libm`]).
    #[default]
    Libm,
    /// The vector kernels of [`kernels`] ([`Vector`]) in any case: glibc's algorithms, the C
    /// library's bits where [`kernels::agrees_with_libm`], else within 1e-12 of the scalar path;
    /// the same bits for every lane, width, batch size, thread count and AVX2 / AVX-512 CPU.
    Vector,
}

/// The numbers the runs of a batch compute in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// IEEE double precision, as the model and r3PG (the default).
    #[default]
    Double,
    /// IEEE single precision (float32): inputs, state and arithmetic in `f32`, twice the runs
    /// per vector register ([`Single`]); results widened to `f64`. The [`Kernel`] does not
    /// apply: `exp`, `ln`, `pow` are computed in double by the vector kernels and rounded to
    /// `f32`. Deterministic as double is (the same bits for every lane, width, batch size,
    /// thread count and AVX2 / AVX-512 CPU; CPUs without AVX2 + FMA call the C library and may
    /// differ in the last bit); its error against double is measured on every reference case
    /// in docs/single-precision.md.
    Single,
}

/// Progress of a batch: called from the worker threads after each task with
/// `(runs finished, total runs)`; it must be cheap (or throttle itself).
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// How to run a batch.
#[derive(Clone, Copy)]
pub struct BatchOptions<'a> {
    /// Runs advanced together per lane group (SIMD width).
    pub lanes: LaneWidth,
    /// The elementary-function kernel ([`Kernel::Libm`] by default).
    pub kernel: Kernel,
    /// The numbers of the runs ([`Precision::Double`] by default).
    pub precision: Precision,
    /// Worker threads; 0 = rayon's global pool (all cores, or `RAYON_NUM_THREADS`).
    pub threads: usize,
    /// Runs per task handed to a thread (rounded up to a multiple of the lane count).
    pub task_runs: usize,
    /// Options of every run (as for `threepg_core::run`).
    pub run_options: RunOptions,
    /// Called with the progress of the batch, if set.
    pub progress: Option<Progress<'a>>,
    /// The instruction-set variant of [`Kernel::Vector`]'s kernels and hot blocks for this
    /// batch's runs (`None`: the widest this CPU has). Every variant computes the same bits;
    /// the option is there to compare them. An error where the CPU lacks its instructions.
    pub isa: Option<kernels::Isa>,
}

impl Default for BatchOptions<'_> {
    fn default() -> Self {
        Self {
            lanes: LaneWidth::Auto,
            kernel: Kernel::Libm,
            precision: Precision::Double,
            threads: 0,
            task_runs: 64,
            run_options: RunOptions::default(),
            progress: None,
            isa: None,
        }
    }
}

impl fmt::Debug for BatchOptions<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BatchOptions")
            .field("lanes", &self.lanes)
            .field("kernel", &self.kernel)
            .field("precision", &self.precision)
            .field("threads", &self.threads)
            .field("task_runs", &self.task_runs)
            .field("run_options", &self.run_options)
            .field("progress", &self.progress.is_some())
            .field("isa", &self.isa)
            .finish()
    }
}

/// What went wrong with a batch.
#[derive(Debug, Clone, PartialEq)]
pub enum BatchError {
    /// Run `run` cannot share lanes with the other runs of the batch.
    Incompatible {
        /// Index of the run in the batch (0-based).
        run: usize,
        /// What differs from run 0.
        reason: String,
    },
    /// A requested cell does not exist.
    Request(String),
    /// The parameter table does not fit the base inputs.
    Table(String),
    /// The thread pool could not be built.
    Threads(String),
    /// The CPU lacks the instructions of the requested variant.
    Isa {
        /// The variant asked for.
        requested: kernels::Isa,
        /// The widest variant this CPU supports.
        widest: kernels::Isa,
    },
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BatchError::Incompatible { run, reason } => write!(f, "run {run} cannot be batched with run 0: {reason}"),
            BatchError::Request(m) => write!(f, "requested output: {m}"),
            BatchError::Table(m) => write!(f, "parameter table: {m}"),
            BatchError::Threads(m) => write!(f, "thread pool: {m}"),
            BatchError::Isa { requested, widest } => {
                write!(f, "this CPU has no {requested:?} instructions (widest: {widest:?})")
            }
        }
    }
}

impl std::error::Error for BatchError {}

/// Which output row of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Month {
    /// The last simulated month.
    Last,
    /// Output row, 0-based (0 = the initial state; r3PG's `month` column minus 1).
    Index(usize),
    /// The row of this calendar month.
    Date(YearMonth),
}

impl Month {
    /// `last`, `first` (the initial state) or a calendar month `YYYY-MM`.
    pub fn parse(text: &str) -> Option<Month> {
        match text.trim() {
            "last" => Some(Month::Last),
            "first" => Some(Month::Index(0)),
            m => YearMonth::parse(m).map(Month::Date),
        }
    }
}

/// One kept output cell of every run: variable `var` of species `species` (0-based) in `month`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// Species index (0-based).
    pub species: usize,
    /// Output variable.
    pub var: Var,
    /// Output row.
    pub month: Month,
}

/// The kept cells of every run of a batch: `n_runs × n_cells`, run-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduced {
    /// The requested cells with their months resolved to output rows ([`Month::Index`]).
    pub cells: Vec<Cell>,
    values: Vec<f64>,
    masked: Vec<bool>,
}

impl Reduced {
    /// Number of runs.
    pub fn n_runs(&self) -> usize {
        if self.cells.is_empty() {
            0
        } else {
            self.values.len() / self.cells.len()
        }
    }
    /// Cell `cell` of run `run`; `None` where r3PG writes NA (species not planted yet or
    /// without trees).
    pub fn get(&self, run: usize, cell: usize) -> Option<f64> {
        let k = run * self.cells.len() + cell;
        (!self.masked[k]).then(|| self.values[k])
    }
    /// All values, run-major (masked cells hold the model's value, usually 0 or NaN).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Whether each value is masked, same layout as [`Self::values`].
    pub fn masked(&self) -> &[bool] {
        &self.masked
    }
    /// The kept cells of a batch computed by another engine (threepg-gpu): `cells` resolved
    /// ([`resolve_cells`]), values and masks run-major.
    ///
    /// # Panics
    /// If the lengths of `values` and `masked` differ or are not a multiple of the cells'.
    pub fn from_parts(cells: Vec<Cell>, values: Vec<f64>, masked: Vec<bool>) -> Self {
        assert!(values.len() == masked.len() && (cells.is_empty() || values.len() % cells.len() == 0));
        Reduced { cells, values, masked }
    }
    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.values.capacity() * 8 + self.masked.capacity()
    }
}

/// The cells with their months resolved to output rows ([`Month::Index`]) for runs like `r0`;
/// an error names a species or month the runs do not have.
pub fn resolve_cells(cells: &[Cell], r0: &Inputs<f64>) -> Result<Vec<Cell>, BatchError> {
    let n_m = r0.n_months();
    cells
        .iter()
        .map(|c| {
            if c.species >= r0.species.len() {
                return Err(BatchError::Request(format!("species {} of {} (0-based)", c.species, r0.species.len())));
            }
            let row = match c.month {
                Month::Last => {
                    n_m.checked_sub(1).ok_or_else(|| BatchError::Request("the runs have no months".into()))?
                }
                Month::Index(i) => i,
                Month::Date(d) => {
                    let i = d.index() - r0.site.from.index();
                    if i < 0 {
                        return Err(BatchError::Request(format!("{d} is before the start {}", r0.site.from)));
                    }
                    i as usize
                }
            };
            if row >= n_m {
                return Err(BatchError::Request(format!("month row {row} of {n_m}")));
            }
            Ok(Cell { month: Month::Index(row), ..*c })
        })
        .collect()
}

impl Cell {
    /// The output row of a resolved cell ([`resolve_cells`]).
    ///
    /// # Panics
    /// If the cell's month is not resolved (a programming error).
    pub fn row(&self) -> usize {
        match self.month {
            Month::Index(i) => i,
            _ => panic!("Cell::row of a cell whose month is not resolved"),
        }
    }
}

/// Keeps the requested cells of the `used` real lanes of a chunk.
struct CellObserver<'a> {
    /// For every output row, the cells `(k, species, var)` taken in it.
    by_row: &'a [Vec<(usize, usize, Var)>],
    /// The variables of the cells (each once).
    vars: &'a [Var],
    n_cells: usize,
    used: usize,
    values: &'a mut [f64],
    masked: &'a mut [bool],
}

impl<P: Pack> Observer<P> for CellObserver<'_> {
    /// The requested cells' variables only (the run skips output-only quantities no cell asks for).
    fn reads(&self, var: Var) -> bool {
        self.vars.contains(&var)
    }

    fn month(&mut self, view: &MonthView<'_, P>) {
        let Some(cells) = self.by_row.get(view.index) else { return };
        for &(k, s, var) in cells {
            let v = view.value(s, var);
            let m = view.masked(s);
            for lane in 0..self.used {
                self.values[lane * self.n_cells + k] = v.lane(lane);
                self.masked[lane * self.n_cells + k] = P::mask_lane(m, lane);
            }
        }
    }
}

/// Keeps everything of the `used` real lanes.
struct FullObserver<'a> {
    outs: &'a mut [FullOutput],
}

impl<P: Pack> Observer<P> for FullObserver<'_> {
    fn month(&mut self, view: &MonthView<'_, P>) {
        let n = view.n_species();
        for o in self.outs.iter_mut() {
            o.push_month(view.date, n);
        }
        for s in 0..n {
            let m = view.masked(s);
            let values = view.values(s);
            for (lane, o) in self.outs.iter_mut().enumerate() {
                o.push_species(P::mask_lane(m, lane), values.iter().map(|x| x.lane(lane)));
            }
        }
    }
}

/// The inputs of runs `first .. first + used`, padded to `P::N` lanes with copies of the
/// first (the padding lanes compute a real run and are discarded), packed (a climate shared by
/// all of them from `climates`, the lane-wise climate kept on this thread).
fn chunk_inputs<P: Pack>(
    runs: Runs,
    first: usize,
    used: usize,
    climates: &mut ClimateCache<P>,
) -> Result<Inputs<P>, BatchError> {
    let mut v: Vec<Inputs<f64>> = (first..first + used).map(runs).collect();
    while v.len() < P::N {
        v.push(v[0].clone());
    }
    pack::pack::<P>(&v, first, climates)
}

/// The runs of a batch: run `i` has the inputs `runs(i)` (any `&closure` coerces to it). A
/// trait object, not a type parameter, so that the model is compiled once, in this crate, for
/// every lane type, not again for every caller's closure.
pub type Runs<'r> = &'r (dyn Fn(usize) -> Inputs<f64> + Sync);

/// Lets glibc's `malloc` keep up to 64 MiB of freed memory at the top of each heap, once per
/// process. A pass of 16 runs of their own climates (a grid's cells, `--sites`) allocates and
/// frees about 0.7 MB on its thread (the packed climate; runs of one shared climate reuse the
/// thread's packed copy of it). glibc gives freed memory at the top of a heap back to the
/// system once more than its trim threshold (128 KiB) is free there, unless an earlier large
/// free has raised that threshold, so a batch could fault every page of every pass in again:
/// 20,000 Solling runs of 20 sites made 180,000–360,000 page faults and ran 20–35 % slower
/// than with the threshold raised (1,450 faults). Elsewhere (another C library) this does
/// nothing.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            extern "C" {
                fn mallopt(param: std::ffi::c_int, value: std::ffi::c_int) -> std::ffi::c_int;
            }
            /// glibc's `M_TRIM_THRESHOLD` (malloc.h).
            const M_TRIM_THRESHOLD: std::ffi::c_int = -1;
            // SAFETY: mallopt only sets a tuning parameter of the allocator
            unsafe { mallopt(M_TRIM_THRESHOLD, 64 << 20) };
        });
    }
}

/// Runs `f` on the threads of `opts` (checking its instruction-set variant first): rayon's
/// parallel iterators in `f` use `opts.threads` threads (0: rayon's global pool).
pub fn in_pool<T: Send>(opts: &BatchOptions, f: impl FnOnce() -> T + Send) -> Result<T, BatchError> {
    keep_freed_memory();
    if let Some(v) = opts.isa {
        kernels::check(v)?;
    }
    let threads = opts.threads;
    if threads == 0 {
        Ok(f())
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| BatchError::Threads(e.to_string()))?;
        Ok(pool.install(f))
    }
}

fn task_size(opts: &BatchOptions, n: usize) -> usize {
    opts.task_runs.max(1).div_ceil(n) * n
}

fn reduced_with<P: Pack>(
    n_runs: usize,
    runs: Runs,
    cells: &[Cell],
    opts: &BatchOptions,
) -> Result<Reduced, BatchError> {
    if n_runs == 0 || cells.is_empty() {
        return Ok(Reduced { cells: cells.to_vec(), values: vec![], masked: vec![] });
    }
    let r0 = runs(0);
    let cells = resolve_cells(cells, &r0)?;
    let n_cells = cells.len();
    let mut by_row: Vec<Vec<(usize, usize, Var)>> = vec![Vec::new(); r0.n_months()];
    for (k, c) in cells.iter().enumerate() {
        by_row[c.row()].push((k, c.species, c.var));
    }
    while by_row.last().is_some_and(|v| v.is_empty()) {
        by_row.pop();
    }
    let mut vars: Vec<Var> = cells.iter().map(|c| c.var).collect();
    vars.sort_unstable();
    vars.dedup();
    let mut values = vec![f64::NAN; n_runs * n_cells];
    let mut masked = vec![false; n_runs * n_cells];
    let task = task_size(opts, P::N);
    let done = AtomicUsize::new(0);
    let (by_row, vars) = (&by_row, &vars[..]);
    let work = || {
        values.par_chunks_mut(task * n_cells).zip(masked.par_chunks_mut(task * n_cells)).enumerate().try_for_each_init(
            ClimateCache::default,
            |climates, (t, (vals, mask))| -> Result<(), BatchError> {
                let first = t * task;
                let in_task = vals.len() / n_cells;
                for (c, (vals, mask)) in
                    vals.chunks_mut(P::N * n_cells).zip(mask.chunks_mut(P::N * n_cells)).enumerate()
                {
                    let start = first + c * P::N;
                    let used = vals.len() / n_cells;
                    let inputs = chunk_inputs::<P>(runs, start, used, climates)?;
                    let mut obs = CellObserver { by_row, vars, n_cells, used, values: vals, masked: mask };
                    kernels::scoped(opts.isa, || run(&inputs, &opts.run_options, &mut obs));
                }
                let d = done.fetch_add(in_task, Ordering::Relaxed) + in_task;
                if let Some(p) = opts.progress {
                    p(d, n_runs);
                }
                Ok(())
            },
        )
    };
    in_pool(opts, work)??;
    Ok(Reduced { cells, values, masked })
}

/// The kernel and width that compute `kernel`'s results fastest at `lanes`: [`LaneWidth::Auto`]
/// with [`Kernel::Libm`] runs 16 lanes of the vector kernels where they compute this
/// machine's C library's bits ([`kernels::agrees_with_libm`]), else 8 lanes of the C library;
/// with [`Kernel::Vector`] 16 lanes. A width given explicitly keeps its kernel (so benchmarks
/// and checks can compare the two).
pub fn implementation(kernel: Kernel, lanes: LaneWidth) -> (Kernel, LaneWidth) {
    match (kernel, lanes) {
        (Kernel::Libm, LaneWidth::Auto) if kernels::agrees_with_libm() => (Kernel::Vector, LaneWidth::X16),
        (Kernel::Libm, LaneWidth::Auto) => (Kernel::Libm, LaneWidth::X8),
        (Kernel::Vector, LaneWidth::Auto) => (Kernel::Vector, LaneWidth::X16),
        other => other,
    }
}

/// Calls `$f::<P>($args)` with the number type `P` of `$opts`' precision, kernel and lane width
/// (single precision: 16 lanes of `f32`, or 1 for [`LaneWidth::Scalar`]: 8 lanes of `f32` run no
/// faster than 16 on AVX2 or AVX-512, and each width is the whole model compiled once more).
macro_rules! with_pack {
    ($opts:expr, $f:ident, $($args:expr),*) => {
        match $opts.precision {
            Precision::Single => match $opts.lanes {
                LaneWidth::Scalar => $f::<Lanes<1, Single>>($($args),*),
                LaneWidth::Auto | LaneWidth::X8 | LaneWidth::X16 => $f::<Lanes<16, Single>>($($args),*),
            },
            Precision::Double => with_pack!(double $opts, $f, $($args),*),
        }
    };
    (double $opts:expr, $f:ident, $($args:expr),*) => {
        match implementation($opts.kernel, $opts.lanes) {
            (Kernel::Libm, LaneWidth::Scalar) => $f::<f64>($($args),*),
            (Kernel::Libm, LaneWidth::Auto | LaneWidth::X8) => $f::<Lanes<8, Libm>>($($args),*),
            (Kernel::Libm, LaneWidth::X16) => $f::<Lanes<16, Libm>>($($args),*),
            (Kernel::Vector, LaneWidth::Scalar) => $f::<Lanes<1, Vector>>($($args),*),
            (Kernel::Vector, LaneWidth::X8) => $f::<Lanes<8, Vector>>($($args),*),
            (Kernel::Vector, LaneWidth::Auto | LaneWidth::X16) => $f::<Lanes<16, Vector>>($($args),*),
        }
    };
}

/// Runs `n_runs` runs, run `i` with the inputs `runs(i)` (called once per run, from the
/// worker threads; padding lanes call it again for the chunk's first run), and keeps the
/// requested `cells` of each. All runs must be compatible with run 0
/// ([`pack::incompatibility`]). Memory: `9 · n_runs · cells.len()` bytes plus one chunk of
/// inputs and model state per thread.
pub fn run_reduced(n_runs: usize, runs: Runs, cells: &[Cell], opts: &BatchOptions) -> Result<Reduced, BatchError> {
    with_pack!(opts, reduced_with, n_runs, runs, cells, opts)
}

fn full_with<P: Pack>(n_runs: usize, runs: Runs, opts: &BatchOptions) -> Result<Vec<FullOutput>, BatchError> {
    let mut outs = vec![FullOutput::default(); n_runs];
    let task = task_size(opts, P::N);
    let done = AtomicUsize::new(0);
    let work = || {
        outs.par_chunks_mut(task).enumerate().try_for_each_init(ClimateCache::default, |climates, (t, outs)| {
            let in_task = outs.len();
            for (c, outs) in outs.chunks_mut(P::N).enumerate() {
                let start = t * task + c * P::N;
                let inputs = chunk_inputs::<P>(runs, start, outs.len(), climates)?;
                kernels::scoped(opts.isa, || run(&inputs, &opts.run_options, &mut FullObserver { outs }));
            }
            let d = done.fetch_add(in_task, Ordering::Relaxed) + in_task;
            if let Some(p) = opts.progress {
                p(d, n_runs);
            }
            Ok(())
        })
    };
    in_pool(opts, work)??;
    Ok(outs)
}

/// Runs `n_runs` runs as [`run_reduced`] and keeps every output of each (106 variables × species ×
/// months: for few runs).
pub fn run_full(n_runs: usize, runs: Runs, opts: &BatchOptions) -> Result<Vec<FullOutput>, BatchError> {
    with_pack!(opts, full_with, n_runs, runs, opts)
}

/// The runs of `table` applied to `base` (one run per row), with the requested `cells` kept:
/// what `threepg run INPUT --parameter-sets SETS.csv` computes.
pub fn run_parameter_sets(
    base: &Inputs<f64>,
    table: &ParameterTable,
    cells: &[Cell],
    opts: &BatchOptions,
) -> Result<Reduced, BatchError> {
    table.check(base)?;
    let runs = |i: usize| table.apply(base, i);
    run_reduced(table.n_runs(), &runs, cells, opts)
}
