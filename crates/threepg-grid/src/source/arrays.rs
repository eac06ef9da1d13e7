//! Grids held in memory as arrays (what the Python and R packages hand over): a list of cells,
//! each value one array over the cells, each climate variable one array over cells × months
//! (cell by cell), and the months of the climate.

use super::{checked, GridSource};
use crate::cell::{CLIMATE_OPTIONAL, CLIMATE_REQUIRED, SITE_VALUES, SPECIES_VALUES};
use crate::grid::{Grid, Layout};
use crate::{CellData, GridError};
use std::ops::Range;
use threepg_core::YearMonth;

/// A grid of `n` cells from arrays.
#[derive(Debug, Clone)]
pub struct ArrayGrid {
    grid: Grid,
    site: Vec<Vec<f64>>,
    species: Vec<Vec<f64>>,
    climate: Vec<Vec<f64>>,
    n_months: usize,
}

/// The name among `known` (as a `'static` name of the grid), or `None`.
fn known(name: &str, lists: &[&[&'static str]]) -> Option<&'static str> {
    lists.iter().flat_map(|l| l.iter()).find(|k| **k == name).copied()
}

impl ArrayGrid {
    /// A grid of `n` cells: `values` are site and species values (names of
    /// [`SITE_VALUES`] and [`SPECIES_VALUES`]) with one value per cell; `climate` the climate
    /// variables with `n × months.len()` values, cell after cell; `months` the climate's
    /// consecutive months. Errors name the variable.
    pub fn new(
        n: usize,
        values: Vec<(String, Vec<f64>)>,
        climate: Vec<(String, Vec<f64>)>,
        months: &[YearMonth],
    ) -> Result<ArrayGrid, GridError> {
        let mut grid = Grid {
            layout: Layout::List { ids: (0..n).map(|k| k.to_string()).collect(), xy: None, noun: "cell" },
            crs: None,
            site: Vec::new(),
            species: Vec::new(),
            climate: Vec::new(),
            months: None,
            attributes: Vec::new(),
        };
        let (mut site, mut species, mut series) = (Vec::new(), Vec::new(), Vec::new());
        for (name, v) in values {
            if v.len() != n {
                return Err(GridError::Input(format!("`{name}` has {} values for {n} cells", v.len())));
            }
            if let Some(s) = known(&name, &[&SITE_VALUES]) {
                grid.site.push(s);
                site.push(v);
            } else if let Some(s) = known(&name, &[&SPECIES_VALUES]) {
                grid.species.push(s);
                species.push(v);
            } else {
                return Err(GridError::Input(format!(
                    "`{name}` is not a site or species value ({}, {})",
                    SITE_VALUES.join(", "),
                    SPECIES_VALUES.join(", ")
                )));
            }
        }
        for (name, v) in climate {
            let c = known(&name, &[&CLIMATE_REQUIRED, &CLIMATE_OPTIONAL]).ok_or_else(|| {
                GridError::Input(format!(
                    "`{name}` is not a climate variable ({}, {})",
                    CLIMATE_REQUIRED.join(", "),
                    CLIMATE_OPTIONAL.join(", ")
                ))
            })?;
            if v.len() != n * months.len() {
                return Err(GridError::Input(format!(
                    "`{name}` has {} values for {n} cells × {} months",
                    v.len(),
                    months.len()
                )));
            }
            grid.climate.push(c);
            series.push(v);
        }
        if !grid.climate.is_empty() {
            if let Some(missing) = CLIMATE_REQUIRED.iter().find(|c| !grid.climate.contains(c)) {
                return Err(GridError::Input(format!("the climate variable `{missing}` is missing")));
            }
            for (i, w) in months.windows(2).enumerate() {
                if w[1] != w[0].plus(1) {
                    return Err(GridError::Input(format!(
                        "time step {} is in {} after {}: the climate needs one step per month, without gaps",
                        i + 2,
                        w[1],
                        w[0]
                    )));
                }
            }
            let first = *months.first().ok_or_else(|| GridError::Input("the climate has no months".into()))?;
            grid.months = Some((first, months.len()));
        }
        Ok(ArrayGrid { grid, site, species, climate: series, n_months: months.len() })
    }
}

impl GridSource for ArrayGrid {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn read(&mut self, cells: Range<usize>) -> Result<Vec<Option<CellData>>, GridError> {
        let nt = self.n_months;
        cells
            .map(|k| {
                let data = CellData {
                    site: self.site.iter().map(|v| v[k]).collect(),
                    species: self.species.iter().map(|v| v[k]).collect(),
                    climate: self.climate.iter().map(|v| v[k * nt..(k + 1) * nt].to_vec()).collect(),
                    climate_table: None,
                };
                checked(&self.grid, k, data)
            })
            .collect()
    }
}
