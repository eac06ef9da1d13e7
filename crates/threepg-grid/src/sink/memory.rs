//! The statistics kept in memory as arrays (what the Python and R packages hand back): per
//! cell, output and statistic, NaN where a cell has no data.

use super::{GridSink, OutputLayout};
use crate::{CellStats, GridError};

/// Arrays of a grid run's statistics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MemorySink {
    /// The run's layout (after the run).
    pub layout: Option<OutputLayout>,
    /// `[cell][output][statistic]` (cells of the whole grid; outputs as
    /// [`OutputLayout::output`] orders them).
    pub values: Vec<f64>,
    /// `[cell][output]`: the draws with a finite value (0 without data).
    pub n: Vec<usize>,
    /// `[cell][output][draw]`, when every draw is kept.
    pub draws: Vec<f64>,
}

impl GridSink for MemorySink {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        let (cells, outputs) = (layout.grid.n_cells(), layout.n_outputs());
        self.values = vec![f64::NAN; cells * outputs * layout.stats.len()];
        self.n = vec![0; cells * outputs];
        self.draws = vec![f64::NAN; cells * outputs * layout.draws.len()];
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("write before begin".into()))?;
        let (outputs, n_stats, n_draws) = (layout.n_outputs(), layout.stats.len(), layout.draws.len());
        for (i, stats) in cells.iter().enumerate() {
            let Some(stats) = stats else { continue };
            let k = first + i;
            self.values[k * outputs * n_stats..(k + 1) * outputs * n_stats].copy_from_slice(&stats.values);
            self.n[k * outputs..(k + 1) * outputs].copy_from_slice(&stats.n);
            if n_draws > 0 {
                self.draws[k * outputs * n_draws..(k + 1) * outputs * n_draws].copy_from_slice(&stats.draws);
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        Ok(())
    }
}
