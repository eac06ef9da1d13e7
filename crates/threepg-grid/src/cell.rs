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
    /// A climate table of the cell's own, laid out as a stand's `climate.csv` (a table of
    /// sites' `climate` column), prepared as `threepg run` prepares that file; used where the
    /// grid has no per-cell series ([`Grid::months`] is `None`).
    pub climate_table: Option<Table>,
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

    /// The built-in example stand (threepg-core's `example`, as `threepg run --example` runs
    /// it) as tables.
    pub fn example() -> Stand {
        let example = threepg_io::example_tables();
        let table = |name: &str| -> Option<Table> {
            example
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(n, text)| Table::from_csv(*n, text).expect("the example's tables read"))
        };
        let required = |name: &str| table(name).expect("the example has the table");
        let tables = Tables {
            site: required("site.csv"),
            species: required("species.csv"),
            climate: required("climate.csv"),
            thinning: table("thinning.csv"),
            parameters: table("parameters.csv"),
            size_dist: table("size_dist.csv"),
        };
        let settings = threepg_io::read_settings(&required("settings.csv")).expect("the example's settings read");
        Stand { tables, settings, prepare: PrepareOptions::default() }
    }

    /// The stand's tables with cell `k`'s values written in, prepared; `Err` names the cell.
    /// The warnings of the preparation come back with the inputs. (For many cells,
    /// [`Stand::prepared`] prepares the stand's climate once.)
    pub fn cell(&self, grid: &Grid, k: usize, data: &CellData) -> Result<(Inputs<f64>, Vec<String>), GridError> {
        self.prepared().cell(grid, k, data)
    }

    /// The stand ready for many cells: its climate table prepared once (when the first cell
    /// that takes it comes), for the cells that take it.
    pub fn prepared(&self) -> PreparedStand<'_> {
        PreparedStand { stand: self, climate: std::sync::OnceLock::new() }
    }
}

/// A [`Stand`] whose climate table is prepared once, for preparing many cells.
#[derive(Debug, Clone)]
pub struct PreparedStand<'a> {
    stand: &'a Stand,
    /// The stand's climate, prepared (or why it cannot be), once a cell takes it.
    climate: std::sync::OnceLock<Result<threepg_io::SharedClimate, String>>,
}

impl PreparedStand<'_> {
    /// The stand's tables with cell `k`'s values written in, prepared as `threepg run` prepares
    /// a folder (bit for bit: the stand's climate is the same table under the same settings for
    /// every cell that takes it); `Err` names the cell. The warnings of the preparation come
    /// back with the inputs.
    pub fn cell(&self, grid: &Grid, k: usize, data: &CellData) -> Result<(Inputs<f64>, Vec<String>), GridError> {
        let stand = self.stand;
        let climate = &stand.tables.climate;
        let mut tables = Tables {
            site: stand.tables.site.clone(),
            species: stand.tables.species.clone(),
            // not cloned row by row: each branch below gives the climate (the cell's own table,
            // or the stand's prepared once)
            climate: Table { source: climate.source.clone(), headers: climate.headers.clone(), rows: Vec::new() },
            thinning: stand.tables.thinning.clone(),
            parameters: stand.tables.parameters.clone(),
            size_dist: stand.tables.size_dist.clone(),
        };
        for (name, &v) in grid.site.iter().zip(&data.site) {
            set(&mut tables.site, name, 0, v);
        }
        for (name, &v) in grid.species.iter().zip(&data.species) {
            for row in 0..tables.species.rows.len() {
                set(&mut tables.species, name, row, v);
            }
        }
        let in_cell = |e: threepg_io::InputError| GridError::Input(format!("{}: {e}", grid.describe(k)));
        let prepared = if let Some((first, n)) = grid.months {
            tables.climate = climate_table(grid, k, first, n, data)?;
            threepg_io::prepare_with(&tables, stand.settings, stand.prepare).map_err(in_cell)?
        } else if let Some(t) = &data.climate_table {
            let climate = threepg_io::prepare_shared_climate(&tables.site, t, stand.settings).map_err(in_cell)?;
            threepg_io::prepare_with_climate(&tables, &climate, stand.settings, stand.prepare).map_err(in_cell)?
        } else if !stand.tables.climate.headers.is_empty() {
            // cells cannot change the months (`from`, `to`) or the settings: the stand's climate
            // prepared once is the one each cell's tables would give
            let climate = self.climate.get_or_init(|| {
                threepg_io::prepare_shared_climate(&tables.site, &stand.tables.climate, stand.settings)
                    .map_err(|e| e.to_string())
            });
            let climate = climate.as_ref().map_err(|e| GridError::Input(format!("{}: {e}", grid.describe(k))))?;
            threepg_io::prepare_with_climate(&tables, climate, stand.settings, stand.prepare).map_err(in_cell)?
        } else {
            return Err(GridError::Input(format!(
                "the grid gives no climate, and the stand has no climate table ({}): give the climate per cell, \
                 or one climate.csv for every cell",
                stand.tables.climate.source
            )));
        };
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
