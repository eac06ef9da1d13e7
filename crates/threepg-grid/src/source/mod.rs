//! Where the cells' values come from: a [`GridSource`] reads blocks of cells.

pub mod arrays;
#[cfg(feature = "netcdf")]
pub mod netcdf;
pub mod tables;

use crate::{CellData, Grid, GridError};
use std::ops::Range;

/// A grid's files, read block by block.
pub trait GridSource {
    /// The grid.
    fn grid(&self) -> &Grid;
    /// The values of the cells `cells` (indices of [`Grid::n_cells`]); `None` for a cell without
    /// data (masked, NaN or fill values), which is skipped.
    fn read(&mut self, cells: Range<usize>) -> Result<Vec<Option<CellData>>, GridError>;
}

/// A cell's values, or `None` where they say "no data": a site or species value that is NaN, or
/// a climate that is NaN in every month. A climate with some months NaN is an error naming
/// the variable and the first such month.
pub(crate) fn checked(grid: &Grid, k: usize, data: CellData) -> Result<Option<CellData>, GridError> {
    if data.site.iter().chain(&data.species).any(|v| v.is_nan()) {
        return Ok(None);
    }
    if !data.climate.is_empty() && data.climate.iter().all(|c| c.iter().all(|v| v.is_nan())) {
        return Ok(None);
    }
    for (name, series) in grid.climate.iter().zip(&data.climate) {
        if let Some(i) = series.iter().position(|v| v.is_nan()) {
            let month = grid.months.map(|(first, _)| first.plus(i as i64).to_string()).unwrap_or_default();
            return Err(GridError::Input(format!(
                "{}: `{name}` has no value in {month} (missing or fill value) but values in other months: \
                 a cell is either without data (skipped) or complete",
                grid.describe(k)
            )));
        }
    }
    Ok(Some(data))
}
