//! `threepg run INPUT --parameter-sets SETS.csv`: one run per parameter set on all cores, keeping
//! only the chosen variables at the chosen months; a progress bar on long batches.

use crate::files::{write_stdout, Output, Outputs};
use crate::output::{csv_field, month_end, number, Format, ParquetTable};
use crate::Failure;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};
use threepg_batch::{BatchOptions, Cell, Kernel, Month, ParameterTable};

/// The elementary functions of a batch of parameter sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Math {
    /// Every run bit for bit as r3PG: the C library's exp/log/pow, computed by the vector
    /// kernels where they give its bits (glibc on x86-64 with AVX2 + FMA), else per run.
    Exact,
    /// The vector kernels in any case: the same bits as exact where they agree with the C
    /// library, else within 1e-12 of exact.
    Fast,
}

impl Math {
    /// The batch engine's elementary-function kernel for this choice.
    pub fn kernel(self) -> Kernel {
        match self {
            Math::Exact => Kernel::Libm,
            Math::Fast => Kernel::Vector,
        }
    }
}

/// The numbers of the runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Precision {
    /// IEEE double precision.
    Double,
    /// IEEE single precision (float32).
    Single,
}

impl From<Precision> for threepg_batch::Precision {
    fn from(p: Precision) -> Self {
        match p {
            Precision::Double => threepg_batch::Precision::Double,
            Precision::Single => threepg_batch::Precision::Single,
        }
    }
}

/// Where a batch of runs is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Device {
    /// The batch engine: SIMD lanes on every core.
    Cpu,
    /// The first NVIDIA GPU: the generated kernel (threepg-gpu).
    Cuda,
    /// The generated kernel compiled for this CPU by the C compiler.
    CpuKernel,
}

/// The generated kernel that `--device` and `--precision` ask for (`None`: the CPU batch
/// engine, which alone has `--math fast`).
pub fn kernel_target(
    device: Device,
    precision: Precision,
    math: Math,
) -> Result<Option<(threepg_gpu::Device, threepg_gpu::Precision)>, Failure> {
    let device = match device {
        Device::Cpu => return Ok(None),
        Device::Cuda => threepg_gpu::Device::Cuda,
        Device::CpuKernel => threepg_gpu::Device::Host,
    };
    if math == Math::Fast {
        return Err(Failure::input(
            "--math fast is the CPU batch engine's; the generated kernel (--device cuda or cpu-kernel) computes with its device's library",
        ));
    }
    Ok(Some((device, precision.into())))
}

/// A generated kernel's error as the command line reports it: bad runs are input errors, a
/// missing GPU or compiler names the `--device`.
pub fn device_failure(device: threepg_gpu::Device, e: threepg_gpu::GpuError) -> Failure {
    match e {
        threepg_gpu::GpuError::Batch(e) => Failure::input(e),
        e => Failure::internal(format!(
            "--device {}: {e}",
            if device == threepg_gpu::Device::Cuda { "cuda" } else { "cpu-kernel" }
        )),
    }
}
use crate::select::output_row;
use threepg_core::{Inputs, RunOptions, Var};

/// Parses `--at`: `last`, `first` or `YYYY-MM`, comma-separated.
fn parse_months(text: &str, inputs: &Inputs<f64>) -> Result<Vec<Month>, Failure> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| output_row(s, inputs).map(Month::Index).map_err(|e| Failure::input(format!("--at: {e}"))))
        .collect()
}

/// A progress bar that appears only when the work takes longer than a second and standard
/// error is a terminal (batches of runs, sensitivity designs).
pub(crate) struct Progress {
    bar: ProgressBar,
    start: Instant,
    show: bool,
}

impl Progress {
    pub(crate) fn new(total: usize) -> Self {
        Progress::with_template(total, "{elapsed_precise} [{bar:40}] {pos}/{len} runs ({per_sec}, {eta} left)")
    }

    /// A bar counting `unit` (`cells`), with a message after it ([`Progress::message`]).
    pub(crate) fn counting(total: usize, unit: &str) -> Self {
        Progress::with_template(
            total,
            &format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left, {{msg}})"),
        )
    }

    fn with_template(total: usize, template: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::hidden());
        bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
        Progress { bar, start: Instant::now(), show: std::io::stderr().is_terminal() }
    }

    /// The message after the bar (e.g. a rate).
    pub(crate) fn message(&self, text: String) {
        self.bar.set_message(text);
    }

    pub(crate) fn update(&self, done: usize) {
        if self.show && self.bar.is_hidden() && self.start.elapsed() > Duration::from_secs(1) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_position(done as u64);
    }

    /// Moves the bar to `done` of `total` (a total known only once the work starts).
    pub(crate) fn update_of(&self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        self.update(done);
    }

    /// Removes the bar.
    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// What a batch of runs keeps, how it computes, and where its long table goes: the part that
/// `--parameter-sets` and `--sites` share.
pub struct BatchJob<'a> {
    /// The variables kept (of every species).
    pub variables: &'a [Var],
    /// `--at`: the months kept.
    pub at: &'a str,
    /// Options of every run.
    pub run_options: RunOptions,
    /// `--math`, `--device`, `--precision`.
    pub engine: (Math, Device, Precision),
    /// The outputs of the command.
    pub outs: &'a Outputs,
    /// The table's output (`None`: standard output).
    pub table: Option<Output>,
    /// CSV or Parquet.
    pub format: Format,
}

/// Runs every parameter set of `sets` on `base` and writes `run,species,variable,date,value`
/// as `job` says.
pub fn run_sets(base: &Inputs<f64>, sets: &Path, job: &BatchJob) -> Result<(), Failure> {
    let BatchJob {
        variables: vars,
        at,
        run_options,
        engine: (math, device, precision),
        outs,
        table: table_out,
        format,
    } = *job;
    let table = ParameterTable::from_csv_path(sets).map_err(Failure::input)?;
    table.check(base).map_err(|e| Failure::input(format!("{}: {e}", sets.display())))?;
    let months = parse_months(at, base)?;
    let cells: Vec<Cell> = months
        .iter()
        .flat_map(|&month| {
            (0..base.species.len()).flat_map(move |species| vars.iter().map(move |&var| Cell { species, var, month }))
        })
        .collect();
    let progress = Progress::new(table.n_runs());
    let report = |done: usize, _total: usize| progress.update(done);
    let opts = BatchOptions {
        kernel: math.kernel(),
        precision: precision.into(),
        run_options,
        progress: Some(&report),
        ..BatchOptions::default()
    };
    let target = kernel_target(device, precision, math)?;
    let engine = match target {
        None => threepg_gpu::Engine::Cpu(opts),
        Some((device, precision)) => {
            progress.message("tracing the model and compiling the kernel".into());
            threepg_gpu::Engine::Kernel { device, precision, run_options }
        }
    };
    let reduced = engine.run_parameter_sets(base, &table, &cells).map_err(|e| match target {
        Some((device, _)) => device_failure(device, e),
        None => Failure::input(e),
    })?;
    progress.update(table.n_runs());
    progress.finish();
    // each kept value as (run, species, variable, date, value)
    let (reduced, table) = (&reduced, &table);
    let rows = move || {
        (0..reduced.n_runs()).flat_map(move |run| {
            reduced.cells.iter().enumerate().filter_map(move |(k, cell)| {
                let v = reduced.get(run, k)?;
                let Month::Index(m) = cell.month else { unreachable!("months are resolved by the batch") };
                Some((
                    table.run_id(run),
                    base.species[cell.species].name.as_str(),
                    cell.var.name(),
                    month_end(base.date(m)),
                    v,
                ))
            })
        })
    };
    let text = |w: &mut dyn Write| -> std::io::Result<()> {
        writeln!(w, "run,species,variable,date,value")?;
        for (run, species, var, date, v) in rows() {
            writeln!(w, "{},{},{var},{date},{}", csv_field(run), csv_field(species), number(v))?;
        }
        Ok(())
    };
    match table_out {
        Some(t) if format == Format::Parquet => outs.write(t, |w| {
            let meta = crate::output::run_metadata(&run_options);
            let mut pq = ParquetTable::new(w, &["run", "species", "variable", "date"], "value", &meta)?;
            for (run, species, var, date, v) in rows() {
                pq.push(&[run, species, var, &date], v)?;
            }
            pq.finish()
        }),
        Some(t) => outs.write(t, |w| text(w)),
        None => write_stdout(text),
    }
}
