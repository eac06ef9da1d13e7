//! Where the cells' statistics go: a [`GridSink`] receives them block by block, in cell order.

pub mod csv;
pub mod geotiff;
#[cfg(feature = "netcdf")]
pub mod netcdf;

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
