//! Grids as tables by cell (CSV, or Parquet for a `.parquet` file): a cell table (the id column
//! `cell`, or `site` for a table of sites; optionally `x`, `y` and `mask`, site and species
//! values, and `climate`: a climate file of the cell's own) and a long climate table (`cell,
//! year, month` and the climate variables; `site` for `cell` as in the cell table). Either may
//! be left out: without the cell table the cells are those of the climate table, in order of
//! first appearance; without either climate every cell takes the stand's climate. Both tables
//! are read whole (for grids of moderate size; NetCDF is read block by block); the climate
//! files of a `climate` column are read block by block.

use super::{checked, GridSource};
use crate::cell::{CLIMATE_OPTIONAL, CLIMATE_REQUIRED, SITE_VALUES, SPECIES_VALUES};
use crate::grid::{Coord, Grid, Layout};
use crate::{CellData, GridError};
use rayon::prelude::*;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use threepg_core::YearMonth;
use threepg_io::{Cell, Table};

/// A grid read from tables by cell.
#[derive(Debug, Clone)]
pub struct TableGrid {
    grid: Grid,
    /// Per cell: values, or `None` when masked or without climate rows.
    cells: Vec<Option<CellData>>,
    /// Per cell: its climate file (the cell table's `climate` column), read when the cell is.
    climate_files: Vec<Option<PathBuf>>,
}

/// What messages call a table of `key`s: `the cell table` or `the table of sites`.
fn table_of(key: &str) -> &'static str {
    if key == "site" {
        "table of sites"
    } else {
        "cell table"
    }
}

/// The id column of a table by cell: `cell`, or `site` for a table of sites.
fn id_column(t: &Table, what: &str) -> Result<(usize, &'static str), GridError> {
    match (t.column_index("cell"), t.column_index("site")) {
        (Some(c), None) => Ok((c, "cell")),
        (None, Some(c)) => Ok((c, "site")),
        (Some(_), Some(_)) => {
            Err(GridError::Input(format!("{}: give the id column `cell` or `site`, not both", t.source)))
        }
        (None, None) => Err(GridError::Input(format!(
            "{}: the {what} needs an id column, `cell` (a grid's cells) or `site` (a table of sites)",
            t.source
        ))),
    }
}

fn input(e: threepg_io::InputError) -> GridError {
    GridError::Input(e.to_string())
}

/// A CSV or Parquet table (by its extension), rows numbered from 2 as a spreadsheet shows a
/// CSV file (the header is row 1) and from 1 for Parquet.
pub fn read_table(path: &Path) -> Result<Table, GridError> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) {
        return threepg_io::read_csv(path).map_err(input);
    }
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let name = path.display().to_string();
    let bad = |e: String| GridError::Input(format!("{name}: {e}"));
    let file = std::fs::File::open(path).map_err(|e| bad(e.to_string()))?;
    let reader = SerializedFileReader::new(file).map_err(|e| bad(format!("not a Parquet file: {e}")))?;
    let headers: Vec<String> =
        reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    let mut rows = Vec::new();
    for (i, row) in reader.get_row_iter(None).map_err(|e| bad(e.to_string()))?.enumerate() {
        let row = row.map_err(|e| bad(e.to_string()))?;
        let mut cells = Vec::with_capacity(headers.len());
        let mut texts = Vec::with_capacity(headers.len());
        for (column, field) in row.get_column_iter() {
            let (cell, text) = match field {
                Field::Null => (Cell::Empty, String::new()),
                Field::Str(s) => (Cell::from_field(s.trim()), s.trim().to_string()),
                Field::Double(x) if x.is_nan() => (Cell::Empty, String::new()),
                Field::Double(x) => (Cell::Number(*x), threepg_io::Num(*x).to_string()),
                Field::Float(x) if x.is_nan() => (Cell::Empty, String::new()),
                Field::Float(x) => (Cell::Number(*x as f64), threepg_io::Num(*x as f64).to_string()),
                Field::Byte(_)
                | Field::Short(_)
                | Field::Int(_)
                | Field::Long(_)
                | Field::UByte(_)
                | Field::UShort(_)
                | Field::UInt(_)
                | Field::ULong(_) => {
                    let text = field.to_string();
                    (Cell::from_field(&text), text)
                }
                other => {
                    return Err(bad(format!(
                        "row {}, column `{column}`: {other} is not a number or a text (write dates as YYYY-MM text)",
                        i + 1
                    )))
                }
            };
            cells.push(cell);
            texts.push(text);
        }
        rows.push(threepg_io::Row { number: i + 1, cells, texts });
    }
    Ok(Table { source: name, headers, rows })
}

fn at(table: &Table, row: usize, col: usize) -> String {
    format!("{}, row {}, column `{}`", table.source, table.rows[row].number, table.headers[col])
}

fn number(table: &Table, row: usize, col: usize) -> Result<f64, GridError> {
    match &table.rows[row].cells[col] {
        Cell::Number(v) => Ok(*v),
        Cell::Empty => Ok(f64::NAN),
        Cell::Text(t) => Err(GridError::Input(format!("{}: `{t}` is not a number", at(table, row, col)))),
    }
}

fn id(table: &Table, row: usize, col: usize) -> Result<String, GridError> {
    let text = table.rows[row].texts[col].trim().to_string();
    if text.is_empty() {
        return Err(GridError::Input(format!("{}: the id is empty", at(table, row, col))));
    }
    Ok(text)
}

impl TableGrid {
    /// Reads the cell table `cells` and the climate table `climate` (at least one of them;
    /// CSV, or Parquet where the name ends in `.parquet`).
    pub fn read(cells: Option<&Path>, climate: Option<&Path>) -> Result<TableGrid, GridError> {
        let cells = cells.map(read_table).transpose()?;
        let climate = climate.map(read_table).transpose()?;
        TableGrid::from_tables(cells.as_ref(), climate.as_ref())
    }

    /// The grid of a cell table and a climate table (at least one of them).
    pub fn from_tables(cells: Option<&Table>, climate: Option<&Table>) -> Result<TableGrid, GridError> {
        let mut order: Vec<String> = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut site_names = Vec::new();
        let mut species_names = Vec::new();
        let mut site_values: Vec<Vec<f64>> = Vec::new();
        let mut species_values: Vec<Vec<f64>> = Vec::new();
        let mut masked: Vec<bool> = Vec::new();
        let mut xy: Option<(Vec<f64>, Vec<f64>)> = None;
        let mut climate_files: Vec<Option<PathBuf>> = Vec::new();
        let mut noun = "cell";
        if let Some(t) = cells {
            let col = |name: &str| t.column_index(name);
            let (id_col, key) = id_column(t, "cell table")?;
            noun = key;
            for (c, h) in t.headers.iter().enumerate() {
                let known = [key, "x", "y", "mask", "climate"].contains(&h.as_str())
                    || SITE_VALUES.contains(&h.as_str())
                    || SPECIES_VALUES.contains(&h.as_str());
                if !known {
                    return Err(GridError::Input(format!(
                        "{}, column {}: `{h}` is not a column of a {} ({key}, x, y, mask, climate, the site values \
                         {} or the species values {})",
                        t.source,
                        c + 1,
                        table_of(key),
                        SITE_VALUES.join(", "),
                        SPECIES_VALUES.join(", ")
                    )));
                }
                if t.headers[..c].contains(h) {
                    return Err(GridError::Input(format!("{}: column `{h}` appears twice", t.source)));
                }
            }
            let site_cols: Vec<(usize, &'static str)> =
                SITE_VALUES.iter().filter_map(|&n| col(n).map(|c| (c, n))).collect();
            let species_cols: Vec<(usize, &'static str)> =
                SPECIES_VALUES.iter().filter_map(|&n| col(n).map(|c| (c, n))).collect();
            site_names = site_cols.iter().map(|&(_, n)| n).collect();
            species_names = species_cols.iter().map(|&(_, n)| n).collect();
            let (x_col, y_col) = (col("x"), col("y"));
            if x_col.is_some() != y_col.is_some() {
                return Err(GridError::Input(format!("{}: give both `x` and `y`, or neither", t.source)));
            }
            let mut xs = Vec::new();
            let mut ys = Vec::new();
            for r in 0..t.rows.len() {
                let name = id(t, r, id_col)?;
                if let Some(&first) = index.get(&name) {
                    return Err(GridError::Input(format!(
                        "{}: {key} `{name}` is given twice (rows {} and {})",
                        t.source, t.rows[first].number, t.rows[r].number
                    )));
                }
                if let Some(c) = col("climate") {
                    let file = t.rows[r].texts[c].trim();
                    let path = (!file.is_empty()).then(|| {
                        let folder = Path::new(&t.source).parent().unwrap_or(Path::new(""));
                        folder.join(file)
                    });
                    if let Some(p) = path.as_ref().filter(|p| !p.is_file()) {
                        return Err(GridError::Input(format!(
                            "{}: the climate file {} is not there (a file, relative to the table's folder)",
                            at(t, r, c),
                            p.display()
                        )));
                    }
                    climate_files.push(path);
                }
                index.insert(name.clone(), order.len());
                order.push(name);
                site_values.push(site_cols.iter().map(|&(c, _)| number(t, r, c)).collect::<Result<_, _>>()?);
                species_values.push(species_cols.iter().map(|&(c, _)| number(t, r, c)).collect::<Result<_, _>>()?);
                masked.push(match col("mask") {
                    Some(c) => {
                        let m = number(t, r, c)?;
                        m.is_nan() || m == 0.0
                    }
                    None => false,
                });
                if let (Some(xc), Some(yc)) = (x_col, y_col) {
                    xs.push(number(t, r, xc)?);
                    ys.push(number(t, r, yc)?);
                }
            }
            if x_col.is_some() {
                xy = Some((xs, ys));
            }
        }
        if climate.is_some() && climate_files.iter().any(Option::is_some) {
            return Err(GridError::Input(format!(
                "{}: the column `climate` names climate files, and a climate table by {noun} is given too: give \
                 the climate one way",
                cells.map(|t| t.source.as_str()).unwrap_or_default()
            )));
        }
        let (climate_names, months, series) = match climate {
            Some(t) => {
                let (names, months, series) = read_climate(t, cells.is_some(), &mut order, &mut index)?;
                (names, Some(months), Some(series))
            }
            None => (Vec::new(), None, None),
        };
        if cells.is_none() {
            site_values = vec![Vec::new(); order.len()];
            species_values = vec![Vec::new(); order.len()];
            masked = vec![false; order.len()];
        }
        let grid = Grid {
            layout: Layout::List {
                ids: order.clone(),
                xy: xy.map(|(x, y)| (Coord::new("x", x), Coord::new("y", y))),
                noun,
            },
            crs: None,
            site: site_names,
            species: species_names,
            climate: climate_names,
            months,
            attributes: Vec::new(),
        };
        let mut out = Vec::with_capacity(order.len());
        let mut series = series;
        for k in 0..order.len() {
            let climate = match &mut series {
                Some(s) => match s[k].take() {
                    Some(c) => c,
                    None => {
                        out.push(None);
                        continue;
                    }
                },
                None => Vec::new(),
            };
            let data = CellData {
                site: std::mem::take(&mut site_values[k]),
                species: std::mem::take(&mut species_values[k]),
                climate,
                climate_table: None,
            };
            out.push(if masked[k] { None } else { checked(&grid, k, data)? });
        }
        climate_files.resize(out.len(), None);
        Ok(TableGrid { grid, cells: out, climate_files })
    }

    /// Whether cells have climate files of their own (the cell table's `climate` column; about
    /// 0.4 MB each in memory while their block is run, for 47 years of months).
    pub fn has_climate_files(&self) -> bool {
        self.climate_files.iter().any(Option::is_some)
    }

    /// The cells without data (masked, NaN values, or no rows in the climate table).
    pub fn without_data(&self) -> impl Iterator<Item = usize> + '_ {
        self.cells.iter().enumerate().filter(|(_, c)| c.is_none()).map(|(k, _)| k)
    }
}

/// A cell's climate while read: its first month, the row of that month, the series.
type CellSeries = (YearMonth, usize, Vec<Vec<f64>>);

type ClimateColumns = (Vec<&'static str>, (YearMonth, usize), Vec<Option<Vec<Vec<f64>>>>);

/// The long climate table by cell: per cell (in `order`, extended by new cells unless
/// `fixed`) its series, which must cover the same consecutive months in every cell.
fn read_climate(
    t: &Table,
    fixed: bool,
    order: &mut Vec<String>,
    index: &mut HashMap<String, usize>,
) -> Result<ClimateColumns, GridError> {
    let col = |name: &str| t.column_index(name);
    let need = |name: &str| {
        col(name)
            .ok_or_else(|| GridError::Input(format!("{}: the climate table by cell needs a column `{name}`", t.source)))
    };
    let (id_col, key) = id_column(t, "climate table by cell")?;
    let (year_col, month_col) = (need("year")?, need("month")?);
    for name in CLIMATE_REQUIRED {
        need(name)?;
    }
    for (c, h) in t.headers.iter().enumerate() {
        if ![key, "year", "month"].contains(&h.as_str())
            && !CLIMATE_REQUIRED.contains(&h.as_str())
            && !CLIMATE_OPTIONAL.contains(&h.as_str())
        {
            return Err(GridError::Input(format!(
                "{}, column {}: `{h}` is not a climate variable ({}, {})",
                t.source,
                c + 1,
                CLIMATE_REQUIRED.join(", "),
                CLIMATE_OPTIONAL.join(", ")
            )));
        }
    }
    let names: Vec<&'static str> =
        CLIMATE_REQUIRED.iter().chain(CLIMATE_OPTIONAL.iter()).copied().filter(|n| col(n).is_some()).collect();
    let cols: Vec<usize> = names.iter().map(|n| col(n).unwrap_or_default()).collect();
    // per cell: (first month, its row, values per variable)
    let mut per_cell: Vec<Option<CellSeries>> = vec![None; order.len()];
    for r in 0..t.rows.len() {
        let name = id(t, r, id_col)?;
        let k = match index.get(&name) {
            Some(&k) => k,
            None if fixed => {
                return Err(GridError::Input(format!(
                    "{}: {key} `{name}` is not in the {}",
                    at(t, r, id_col),
                    table_of(key)
                )))
            }
            None => {
                index.insert(name.clone(), order.len());
                order.push(name);
                per_cell.push(None);
                order.len() - 1
            }
        };
        let year = number(t, r, year_col)?;
        let month = number(t, r, month_col)?;
        let ym = (year.fract() == 0.0 && month.fract() == 0.0 && (1.0..=12.0).contains(&month) && year >= 1.0)
            .then(|| YearMonth::new(year as i32, month as u32))
            .ok_or_else(|| {
                GridError::Input(format!("{}: `{}`-`{}` is not a year and month", at(t, r, year_col), year, month))
            })?;
        let values: Vec<f64> = cols.iter().map(|&c| number(t, r, c)).collect::<Result<_, _>>()?;
        match &mut per_cell[k] {
            None => per_cell[k] = Some((ym, r, values.into_iter().map(|v| vec![v]).collect())),
            Some((first, _, series)) => {
                let expected = first.plus(series[0].len() as i64);
                if ym != expected {
                    return Err(GridError::Input(format!(
                        "{}: {key} `{}` has {ym} after {}: each {key}'s months must follow one another without gaps",
                        at(t, r, year_col),
                        order[k],
                        expected.plus(-1)
                    )));
                }
                for (s, v) in series.iter_mut().zip(values) {
                    s.push(v);
                }
            }
        }
    }
    let mut axis: Option<(YearMonth, usize, usize)> = None;
    let mut out = Vec::with_capacity(order.len());
    for (k, c) in per_cell.into_iter().enumerate() {
        match c {
            None => out.push(None),
            Some((first, row, series)) => {
                let n = series[0].len();
                match axis {
                    None => axis = Some((first, n, k)),
                    Some((f0, n0, k0)) if (f0, n0) != (first, n) => {
                        return Err(GridError::Input(format!(
                            "{}: {key} `{}` has climate from {first} for {n} months, but {key} `{}` from {f0} for {n0} \
                             months (row {}): every {key} needs the same months",
                            t.source, order[k], order[k0], t.rows[row].number
                        )))
                    }
                    Some(_) => {}
                }
                out.push(Some(series));
            }
        }
    }
    let (first, n, _) = axis.ok_or_else(|| GridError::Input(format!("{}: the climate table has no rows", t.source)))?;
    Ok((names, (first, n), out))
}

impl GridSource for TableGrid {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn read(&mut self, cells: Range<usize>) -> Result<Vec<Option<CellData>>, GridError> {
        let mut out = self.cells[cells.clone()].to_vec();
        // the block's climate files, read in parallel; the first error in cell order
        let read: Vec<Result<(), GridError>> = out
            .par_iter_mut()
            .zip(&self.climate_files[cells.clone()])
            .enumerate()
            .map(|(i, (data, file))| {
                if let (Some(data), Some(file)) = (data, file) {
                    let table = read_table(file).map_err(|e| {
                        GridError::Input(format!("the climate file of {}: {e}", self.grid.describe(cells.start + i)))
                    })?;
                    data.climate_table = Some(table);
                }
                Ok(())
            })
            .collect();
        read.into_iter().collect::<Result<(), _>>()?;
        Ok(out)
    }
}
