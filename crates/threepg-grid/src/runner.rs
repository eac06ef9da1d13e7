//! The grid run: block by block, every cell with data at every draw on the batch engine, and
//! the cells' statistics handed to the sink as each block completes.

use crate::cell::Stand;
use crate::draws::{DrawSet, Resolved};
use crate::sink::{GridSink, OutputLayout};
use crate::source::GridSource;
use crate::stats::{reduce, CellStats, Request};
use crate::{CellData, GridError};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Mutex;
use threepg_batch::{pack::compatible_groups, run_reduced, BatchOptions, Kernel, Month};
use threepg_core::{Inputs, YearMonth};

/// How to run a grid.
#[derive(Clone)]
pub struct GridOptions<'a> {
    /// The batch engine's options (lanes, kernel, threads, run options); its `progress` is
    /// replaced by the grid's.
    pub batch: BatchOptions<'a>,
    /// Cells read and run together (memory: the block's inputs and `9 · draws · outputs` bytes
    /// per cell).
    pub block: usize,
    /// The cells to run (`None`: all); the others are neither read nor written.
    pub cells: Option<Range<usize>>,
    /// Called with the progress after every batch of runs.
    pub progress: Option<&'a (dyn Fn(GridProgress) + Sync)>,
    /// Run the cells on a generated kernel (threepg-gpu: the GPU, or the kernel compiled for
    /// the CPU) in a precision, instead of the batch engine; one kernel per kind of cell (soil
    /// class), made when the first such cell comes.
    pub kernel: Option<(threepg_gpu::Device, threepg_gpu::Precision)>,
    /// Which draws each cell runs: all of them, or its own.
    pub pairing: Pairing,
}

impl Default for GridOptions<'_> {
    fn default() -> Self {
        GridOptions {
            batch: BatchOptions::default(),
            block: 256,
            cells: None,
            progress: None,
            kernel: None,
            pairing: Pairing::Cross,
        }
    }
}

/// Which draws a cell runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pairing {
    /// Every cell at every draw (`cells × draws` runs).
    #[default]
    Cross,
    /// Cell `k` at draw `k` alone (as many draws as the grid has cells; one run per cell). Its
    /// one draw is kept as the draw `paired`.
    Zip,
}

/// Progress of a grid run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridProgress {
    /// Cells finished (with data or skipped).
    pub cells_done: usize,
    /// Cells to run.
    pub cells: usize,
    /// Runs finished.
    pub runs_done: usize,
}

/// What a grid run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Cells run.
    pub cells: usize,
    /// Cells skipped (no data).
    pub skipped: usize,
    /// Runs (cells × draws).
    pub runs: usize,
    /// The preparation's first warnings (each names its cell) and a line saying how many more.
    pub warnings: Vec<String>,
}

/// Warnings of the cells' preparation: the first few distinct texts in full, each naming the
/// cell that gave it, or with the count of cells where several gave it (a text about the
/// stand's own tables comes from every cell), then how many more.
#[derive(Default)]
struct Warnings {
    /// The distinct texts: the first cell that gave each (as messages name it), and how many.
    shown: Vec<(String, String, usize)>,
    more: usize,
    cells: usize,
}

/// Distinct warnings given in full.
const SHOWN_WARNINGS: usize = 5;

impl Warnings {
    /// The warnings `texts` of the cell that messages name `cell`.
    fn add(&mut self, cell: impl Fn() -> String, texts: Vec<String>) {
        self.cells += usize::from(!texts.is_empty());
        for t in texts {
            if let Some((_, _, n)) = self.shown.iter_mut().find(|(s, _, _)| *s == t) {
                *n += 1;
            } else if self.shown.len() < SHOWN_WARNINGS {
                self.shown.push((t, cell(), 1));
            } else {
                self.more += 1;
            }
        }
    }

    /// The lines to show, counting in `noun`s (`cell`, `site`).
    fn lines(self, noun: &str) -> Vec<String> {
        let mut out: Vec<String> = self
            .shown
            .into_iter()
            .map(|(t, cell, n)| if n > 1 { format!("{t} ({n} {noun}s)") } else { format!("{cell}: {t}") })
            .collect();
        if self.more > 0 {
            out.push(format!("... and {} more warnings ({} {noun}s gave warnings)", self.more, self.cells));
        }
        out
    }
}

/// The calendar month of each output month of `request` for runs like `base`, checked.
fn output_months(request: &Request, base: &Inputs<f64>) -> Result<Vec<YearMonth>, GridError> {
    let n = base.n_months();
    let (first, last) = (base.date(0), base.date(n.saturating_sub(1)));
    request
        .months
        .iter()
        .map(|m| {
            let row = match *m {
                Month::Last => n.checked_sub(1),
                Month::Index(i) => Some(i),
                Month::Date(d) => usize::try_from(d.index() - base.site.from.index()).ok(),
            };
            match row {
                Some(r) if r < n => Ok(base.date(r)),
                _ => Err(GridError::Input(format!(
                    "output month {}: the runs' output months are {first} to {last}",
                    match m {
                        Month::Date(d) => d.to_string(),
                        Month::Index(i) => format!("row {i}"),
                        Month::Last => "last".into(),
                    }
                ))),
            }
        })
        .collect()
}

/// Runs every cell of `source` (or `options.cells`) with data at every draw of `draws`, the
/// cells' stands made from `stand`, and writes the statistics of `request` to `sink`. Cells
/// without data are skipped; every cell must be compatible with the first (the same months and
/// species: the stand's).
pub fn run(
    source: &mut dyn GridSource,
    stand: &Stand,
    draws: &DrawSet,
    request: &Request,
    options: &GridOptions,
    sink: &mut dyn GridSink,
) -> Result<Report, GridError> {
    request.check()?;
    if draws.is_empty() {
        return Err(GridError::Input("--draws: no draws".into()));
    }
    let n_cells = source.grid().n_cells();
    if options.pairing == Pairing::Zip && draws.len() != n_cells {
        return Err(GridError::Input(format!(
            "paired one to one, {n_cells} {}s need as many draws, not {}",
            source.grid().noun(),
            draws.len()
        )));
    }
    let range = options.cells.clone().unwrap_or(0..n_cells);
    if range.end > n_cells || range.start >= range.end {
        return Err(GridError::Input(format!("cells {}:{} of a grid of {n_cells} cells", range.start, range.end)));
    }
    let block = options.block.max(1);
    let stand = stand.prepared();
    let blocks: Vec<Range<usize>> =
        (range.start..range.end).step_by(block).map(|s| s..(s + block).min(range.end)).collect();

    // the first cell with data: the runs' structure, the draws and the output months
    let mut first_block: Option<(usize, Vec<Option<CellData>>)> = None;
    let mut base = None;
    for (b, cells) in blocks.iter().enumerate() {
        let data = source.read(cells.clone())?;
        if let Some((i, d)) = data.iter().enumerate().find_map(|(i, d)| d.as_ref().map(|d| (i, d))) {
            base = Some(stand.cell(source.grid(), cells.start + i, d)?.0);
            first_block = Some((b, data));
            break;
        }
    }
    let base = base.ok_or_else(|| {
        GridError::Input(format!(
            "no cell of the grid has data (cells {}:{}; all masked or NaN)",
            range.start, range.end
        ))
    })?;
    let resolved = draws.resolve(&base)?;
    let months = output_months(request, &base)?;
    let wanted = request.cells(&base);
    // the draws run per cell, and the draw of a cell's d-th run
    let n_draws = match options.pairing {
        Pairing::Cross => draws.len(),
        Pairing::Zip => 1,
    };
    let draw_of = |cell: usize, d: usize| match options.pairing {
        Pairing::Cross => d,
        Pairing::Zip => cell,
    };
    let mut layout = OutputLayout::new(source.grid(), range.clone(), request, months);
    layout.species = base.species.iter().map(|s| s.name.clone()).collect();
    layout.n_draws = n_draws;
    if request.every_draw {
        layout.draws = match options.pairing {
            Pairing::Cross => (0..n_draws).map(|k| draws.id(k)).collect(),
            Pairing::Zip => vec!["paired".into()],
        };
    }
    layout.metadata = metadata(options, n_draws, &range);
    sink.begin(&layout)?;

    let mut report = Report { cells: 0, skipped: 0, runs: 0, warnings: Vec::new() };
    let mut warnings = Warnings::default();
    let total = range.len();
    let mut cells_done = 0;
    let mut kernels = Vec::new();
    let (skip_to, mut kept) = match first_block {
        Some((b, d)) => (b, Some(d)),
        None => (0, None),
    };
    for (b, cells) in blocks.iter().enumerate() {
        if b < skip_to {
            // blocks before the first cell with data have none
            sink.write(cells.start, &vec![None; cells.len()])?;
            report.skipped += cells.len();
            cells_done += cells.len();
            continue;
        }
        let data = match kept.take() {
            Some(d) if b == skip_to => d,
            _ => source.read(cells.clone())?,
        };
        let grid = source.grid();
        // the cells' stands, prepared on the threads; the warnings and the first error in cell order
        let prepared: Vec<Option<Result<Prepared, GridError>>> = threepg_batch::in_pool(&options.batch, || {
            data.par_iter().enumerate().map(|(i, d)| d.as_ref().map(|d| stand.cell(grid, cells.start + i, d))).collect()
        })?;
        let mut inputs: Vec<Option<Inputs<f64>>> = Vec::with_capacity(data.len());
        for (i, p) in prepared.into_iter().enumerate() {
            inputs.push(match p.transpose()? {
                Some((cell, w)) => {
                    warnings.add(|| grid.describe(cells.start + i), w);
                    Some(cell)
                }
                None => None,
            });
        }
        let draw = |c: usize, d: usize| draw_of(cells.start + c, d);
        let stats =
            run_block(&inputs, (&resolved, &draw), request, &wanted, n_draws, options, &mut kernels, |runs_done| {
                if let Some(p) = options.progress {
                    p(GridProgress { cells_done, cells: total, runs_done: report.runs + runs_done });
                }
            })?;
        let with_data = inputs.iter().filter(|i| i.is_some()).count();
        report.cells += with_data;
        report.skipped += inputs.len() - with_data;
        report.runs += with_data * n_draws;
        cells_done += cells.len();
        sink.write(cells.start, &stats)?;
        if let Some(p) = options.progress {
            p(GridProgress { cells_done, cells: total, runs_done: report.runs });
        }
    }
    sink.finish()?;
    report.warnings = warnings.lines(source.grid().noun());
    Ok(report)
}

/// A cell's inputs and the warnings of their preparation.
type Prepared = (Inputs<f64>, Vec<String>);

/// The run's description for the outputs' metadata.
fn metadata(options: &GridOptions, n_draws: usize, range: &Range<usize>) -> Vec<(String, String)> {
    let mut out = vec![
        ("threepg_version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        (
            "threepg_math".to_string(),
            match (options.kernel, options.batch.kernel) {
                (Some(_), _) | (None, Kernel::Libm) => "exact",
                (None, Kernel::Vector) => "fast",
            }
            .to_string(),
        ),
        ("threepg_draws".to_string(), n_draws.to_string()),
        ("threepg_cells".to_string(), format!("{}:{}", range.start, range.end)),
    ];
    if let Some((device, precision)) = options.kernel {
        out.push(("threepg_device".to_string(), format!("{device:?} kernel, {precision:?} precision").to_lowercase()));
    }
    let corrections = options.batch.run_options.corrections;
    if !corrections.is_empty() {
        out.push(("threepg_corrections".to_string(), corrections.to_string()));
    }
    if options.batch.run_options.first_call {
        out.push(("threepg_first_call".to_string(), "true".to_string()));
    }
    out
}

/// Runs the cells of one block (those with inputs) at their `n_draws` draws (`draw(c, d)`: the
/// draw of the block's cell `c`'s `d`-th run), in groups of cells that can share lanes (the
/// same soil class), and reduces each cell. With `options.kernel`, a group
/// runs on the kernel of `kernels` made for its kind of cell (made and kept there if none fits).
// One argument per part of a grid run that a block needs.
#[allow(clippy::too_many_arguments)]
fn run_block(
    inputs: &[Option<Inputs<f64>>],
    (resolved, draw): (&Resolved, &(dyn Fn(usize, usize) -> usize + Sync)),
    request: &Request,
    wanted: &[threepg_batch::Cell],
    n_draws: usize,
    options: &GridOptions,
    kernels: &mut Vec<threepg_gpu::Kernel>,
    progress: impl Fn(usize) + Sync,
) -> Result<Vec<Option<CellStats>>, GridError> {
    let with_data: Vec<usize> = (0..inputs.len()).filter(|&i| inputs[i].is_some()).collect();
    let groups: Vec<Vec<usize>> =
        compatible_groups(with_data.len(), |i| inputs[with_data[i]].as_ref().expect("a cell with inputs"))
            .into_iter()
            .map(|g| g.into_iter().map(|i| with_data[i]).collect())
            .collect();
    let mut out: Vec<Option<CellStats>> = vec![None; inputs.len()];
    let mut done = 0;
    for group in groups {
        let failure: Mutex<Option<GridError>> = Mutex::new(None);
        let cell_of = |i: usize| inputs[group[i / n_draws]].as_ref().expect("grouped cells have inputs");
        let runs = |i: usize| {
            let cell = cell_of(i);
            resolved.apply(cell, draw(group[i / n_draws], i % n_draws)).unwrap_or_else(|e| {
                if let Ok(mut f) = failure.lock() {
                    f.get_or_insert(e);
                }
                cell.clone()
            })
        };
        let report = |d: usize, _: usize| progress(done + d);
        let n_runs = group.len() * n_draws;
        let reduced = match options.kernel {
            None => run_reduced(n_runs, &runs, wanted, &BatchOptions { progress: Some(&report), ..options.batch })?,
            Some((device, precision)) => {
                let first = cell_of(0);
                let k = match kernels.iter().position(|k| k.fits(first)) {
                    Some(k) => k,
                    None => {
                        let run_options = &options.batch.run_options;
                        kernels.push(threepg_gpu::Kernel::new(first, wanted, run_options, device, precision)?);
                        kernels.len() - 1
                    }
                };
                let reduced = kernels[k].run(n_runs, &runs)?.reduced;
                report(n_runs, n_runs);
                reduced
            }
        };
        if let Some(e) = failure.into_inner().ok().flatten() {
            return Err(e);
        }
        for (c, &i) in group.iter().enumerate() {
            out[i] = Some(reduce(request, &reduced, c, n_draws));
        }
        done += group.len() * n_draws;
    }
    Ok(out)
}
