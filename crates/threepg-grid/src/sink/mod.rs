//! Where the cells' statistics go: a [`GridSink`] receives them block by block, in cell order.

pub mod csv;
pub mod geotiff;
pub mod memory;
#[cfg(feature = "netcdf")]
pub mod netcdf;
pub mod parquet;

use crate::{CellStats, Grid, GridError, Request};
use std::ops::Range;
use threepg_core::{Var, YearMonth};

/// What a sink writes: the grid, the cells run, and the outputs and statistics of each cell.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputLayout {
    /// The grid.
    pub grid: Grid,
    /// The cells of this run (all of the grid, or a slice).
    pub cells: Range<usize>,
    /// The output variables.
    pub variables: Vec<Var>,
    /// The output months (calendar months of the runs).
    pub months: Vec<YearMonth>,
    /// The stand's species.
    pub species: Vec<String>,
    /// The statistics' names ([`Request::stat_names`]).
    pub stats: Vec<String>,
    /// The quantiles' probabilities (the first statistics).
    pub quantiles: Vec<f64>,
    /// Whether the mean and sd follow the quantiles.
    pub moments: bool,
    /// The draws' ids, when every draw is kept (else empty).
    pub draws: Vec<String>,
    /// The number of draws run per cell.
    pub n_draws: usize,
    /// Attributes describing the run (`threepg_version`, `threepg_math`, settings,
    /// corrections), written as global attributes or file metadata.
    pub metadata: Vec<(String, String)>,
}

impl OutputLayout {
    /// Number of outputs per cell: variables × months × species.
    pub fn n_outputs(&self) -> usize {
        self.variables.len() * self.months.len() * self.species.len()
    }

    /// The index of output (variable `v`, month `t`, species `s`) in [`CellStats`].
    pub fn output(&self, v: usize, t: usize, s: usize) -> usize {
        (v * self.months.len() + t) * self.species.len() + s
    }

    pub(crate) fn new(grid: &Grid, cells: Range<usize>, request: &Request, months: Vec<YearMonth>) -> Self {
        OutputLayout {
            grid: grid.clone(),
            cells,
            variables: request.variables.clone(),
            months,
            species: Vec::new(),
            stats: request.stat_names(),
            quantiles: request.quantiles.clone(),
            moments: request.moments,
            draws: Vec::new(),
            n_draws: 0,
            metadata: Vec::new(),
        }
    }
}

/// One row of a table by cell: a cell with data, an output variable, species and month.
pub(crate) struct Row<'a> {
    pub cell: String,
    pub xy: Option<(f64, f64)>,
    pub species: &'a str,
    pub variable: &'static str,
    pub date: String,
    pub n: usize,
    pub stats: &'a [f64],
    pub draws: &'a [f64],
}

/// The rows of a table by cell of the cells `first, ...` (those with data), cell by cell,
/// variable by variable, month by month, species by species.
pub(crate) fn for_each_row<E>(
    layout: &OutputLayout,
    first: usize,
    cells: &[Option<CellStats>],
    mut f: impl FnMut(Row) -> Result<(), E>,
) -> Result<(), E> {
    let (n_stats, n_draws) = (layout.stats.len(), layout.draws.len());
    for (i, stats) in cells.iter().enumerate() {
        let Some(stats) = stats else { continue };
        let k = first + i;
        let (cell, xy) = (layout.grid.id(k), layout.grid.xy(k));
        for (v, var) in layout.variables.iter().enumerate() {
            for (t, month) in layout.months.iter().enumerate() {
                for (s, species) in layout.species.iter().enumerate() {
                    let o = layout.output(v, t, s);
                    f(Row {
                        cell: cell.clone(),
                        xy,
                        species,
                        variable: var.name(),
                        date: month.end_date(),
                        n: stats.n[o],
                        stats: &stats.values[o * n_stats..(o + 1) * n_stats],
                        draws: if n_draws > 0 { &stats.draws[o * n_draws..(o + 1) * n_draws] } else { &[] },
                    })?;
                }
            }
        }
    }
    Ok(())
}

/// Receives a grid run's results.
pub trait GridSink {
    /// Called once before the first block.
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError>;
    /// The statistics of the cells `first, first + 1, ...` (`None`: no data, skipped), in cell
    /// order, block after block.
    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError>;
    /// Called once after the last block: the output is complete.
    fn finish(&mut self) -> Result<(), GridError>;
}

/// Several sinks fed the same results (a file and a map, say), in order.
pub struct Tee<'a>(pub Vec<&'a mut dyn GridSink>);

impl GridSink for Tee<'_> {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        self.0.iter_mut().try_for_each(|s| s.begin(layout))
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        self.0.iter_mut().try_for_each(|s| s.write(first, cells))
    }

    fn finish(&mut self) -> Result<(), GridError> {
        self.0.iter_mut().try_for_each(|s| s.finish())
    }
}
