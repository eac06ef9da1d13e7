//! A cell's stand: the stand folder's tables with the cell's site, species and climate values
//! written in, prepared as `threepg run` prepares a folder.

use crate::grid::Grid;
use crate::GridError;
use std::path::Path;
use threepg_core::{Inputs, Settings};
use threepg_io::{Cell, Column, Num, PrepareOptions, Table, Tables};

/// Site values a grid may give per cell (r3PG's `site` columns; `from` and `to` are the
/// stand's, shared by every cell).
pub const SITE_VALUES: [&str; 6] = ["latitude", "altitude", "soil_class", "asw_i", "asw_min", "asw_max"];

/// Species values a grid may give per cell (r3PG's `species` columns); each sets every species
/// of the stand. Planting dates are the stand's.
pub const SPECIES_VALUES: [&str; 5] = ["fertility", "stems_n", "biom_stem", "biom_root", "biom_foliage"];

/// Climate variables a grid with per-cell climate must give (r3PG's `climate` columns, in the
/// model's units: °C, mm month⁻¹, MJ m⁻² d⁻¹, days month⁻¹).
pub const CLIMATE_REQUIRED: [&str; 5] = ["tmp_min", "tmp_max", "prcp", "srad", "frost_days"];

/// Climate variables a grid may give per cell (°C, mbar, ppm, per mil); r3PG derives or
/// defaults them otherwise.
pub const CLIMATE_OPTIONAL: [&str; 4] = ["tmp_ave", "vpd_day", "co2", "d13catm"];

/// The values of one cell, in the order of the grid's names ([`Grid::site`], [`Grid::species`],
/// [`Grid::climate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CellData {
    /// Site values.
    pub site: Vec<f64>,
    /// Species initial values.
    pub species: Vec<f64>,
    /// Monthly climate, one series per variable, from [`Grid::months`]' first month.
    pub climate: Vec<Vec<f64>>,
}

/// The stand that every cell starts from: r3PG's tables (the climate table may be empty when
/// the grid gives every cell's climate) and the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Stand {
    /// The tables.
    pub tables: Tables,
    /// The settings.
    pub settings: Settings,
    /// Preparation options (as `threepg run --replay-past-thinnings`).
    pub prepare: PrepareOptions,
}

impl Stand {
    /// Reads a stand folder or workbook as `threepg run` does; a folder may leave out
    /// `climate.csv` when the grid gives the climate.
    pub fn read(path: &Path) -> Result<Stand, GridError> {
        let input = |e: threepg_io::InputError| GridError::Input(e.to_string());
        if path.is_dir() && !path.join("climate.csv").exists() {
            let read = |name: &str| -> Result<Option<Table>, GridError> {
                let p = path.join(name);
                p.is_file().then(|| threepg_io::read_csv(&p)).transpose().map_err(input)
            };
            let required = |name: &str| -> Result<Table, GridError> {
                read(name)?.ok_or_else(|| {
                    GridError::Input(format!(
                        "{}: the required table file {name} is missing",
                        path.join(name).display()
                    ))
                })
            };
            let tables = Tables {
                site: required("site.csv")?,
                species: required("species.csv")?,
                climate: Table {
                    source: path.join("climate.csv").display().to_string(),
                    headers: vec![],
                    rows: vec![],
                },
                thinning: read("thinning.csv")?,
                parameters: read("parameters.csv")?,
                size_dist: read("size_dist.csv")?,
            };
            let settings = read("settings.csv")?.as_ref().map(threepg_io::read_settings).transpose().map_err(input)?;
            return Ok(Stand { tables, settings: settings.unwrap_or_default(), prepare: PrepareOptions::default() });
        }
        let (tables, settings) = threepg_io::read_input(path).map_err(input)?;
        Ok(Stand { tables, settings, prepare: PrepareOptions::default() })
    }

    /// The stand's tables with cell `k`'s values written in, prepared; `Err` names the cell.
    /// The warnings of the preparation come back with the inputs.
    pub fn cell(&self, grid: &Grid, k: usize, data: &CellData) -> Result<(Inputs<f64>, Vec<String>), GridError> {
        let mut tables = self.tables.clone();
        for (name, &v) in grid.site.iter().zip(&data.site) {
            set(&mut tables.site, name, 0, v);
        }
        for (name, &v) in grid.species.iter().zip(&data.species) {
            for row in 0..tables.species.rows.len() {
                set(&mut tables.species, name, row, v);
            }
        }
        if let Some((first, n)) = grid.months {
            tables.climate = climate_table(grid, k, first, n, data)?;
        } else if tables.climate.headers.is_empty() {
            return Err(GridError::Input(format!(
                "the grid gives no climate, and the stand has no climate table ({}): give the climate per cell, \
                 or one climate.csv for every cell",
                tables.climate.source
            )));
        }
        let prepared = threepg_io::prepare_with(&tables, self.settings, self.prepare)
            .map_err(|e| GridError::Input(format!("{}: {e}", grid.describe(k))))?;
        Ok((prepared.inputs, prepared.warnings))
    }
}

/// Sets column `name` of data row `row` to `v`, adding the column where the table lacks it.
fn set(table: &mut Table, name: &str, row: usize, v: f64) {
    let col = match table.column_index(name) {
        Some(c) => c,
        None => {
            table.headers.push(name.to_string());
            for r in &mut table.rows {
                r.cells.push(Cell::Empty);
                r.texts.push(String::new());
            }
            table.headers.len() - 1
        }
    };
    if let Some(r) = table.rows.get_mut(row) {
        r.cells[col] = Cell::Number(v);
        r.texts[col] = Num(v).to_string();
    }
}

/// The climate table of cell `k`: `year, month` and the grid's variables.
fn climate_table(
    grid: &Grid,
    k: usize,
    first: threepg_core::YearMonth,
    n: usize,
    data: &CellData,
) -> Result<Table, GridError> {
    let months: Vec<threepg_core::YearMonth> = (0..n).map(|i| first.plus(i as i64)).collect();
    let year: Vec<f64> = months.iter().map(|m| m.year as f64).collect();
    let month: Vec<f64> = months.iter().map(|m| m.month as f64).collect();
    let mut headers = vec!["year".to_string(), "month".to_string()];
    headers.extend(grid.climate.iter().map(|s| s.to_string()));
    let mut columns = vec![Column::Numbers(&year), Column::Numbers(&month)];
    columns.extend(data.climate.iter().map(|c| Column::Numbers(c)));
    Table::from_columns(&format!("climate of {}", grid.describe(k)), &headers, &columns)
        .map_err(|e| GridError::Input(e.to_string()))
}
