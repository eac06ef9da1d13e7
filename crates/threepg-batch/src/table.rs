//! A table of per-run parameter overrides applied to a base input (`--parameter-sets`).
//!
//! One row per run. A column is named by a parameter (`alphaCx`, any name of
//! `threepg_core::PARAMETERS`) or a size-distribution entry (`threepg_core::SIZE_DIST`),
//! optionally followed by `:SPECIES` to set it for one species only (`alphaCx:Fagus
//! sylvatica`). An optional column `species` names the one species that the row's plain columns
//! set; without it (or where it is empty) they set every species. Empty and `NA` cells keep the
//! base value.

use crate::BatchError;
use threepg_core::Inputs;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Table {
    Parameter,
    SizeDist,
}

#[derive(Debug, Clone, PartialEq)]
struct Column {
    name: String,
    table: Table,
    /// Only this species (by name), from `name:SPECIES`.
    species: Option<String>,
}

/// Per-run overrides of parameter values (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterTable {
    columns: Vec<Column>,
    /// The `species` column, if any (`None` cells: every species).
    species: Option<Vec<Option<String>>>,
    /// `rows[run][column]`, NaN = keep the base value.
    rows: Vec<Vec<f64>>,
}

fn column(header: &str) -> Result<Column, BatchError> {
    let (name, species) = match header.split_once(':') {
        Some((n, s)) => (n.trim(), Some(s.trim().to_string())),
        None => (header.trim(), None),
    };
    let table = if threepg_core::PARAMETERS.iter().any(|p| p.name == name) {
        Table::Parameter
    } else if threepg_core::SIZE_DIST.iter().any(|p| p.name == name) {
        Table::SizeDist
    } else {
        return Err(BatchError::Table(format!("unknown parameter `{name}` (column `{header}`)")));
    };
    Ok(Column { name: name.to_string(), table, species })
}

impl ParameterTable {
    /// A table from column headers (see the module documentation; no `species` among them),
    /// the optional species of each row, and the rows (NaN keeps the base value).
    pub fn new(headers: &[&str], species: Option<Vec<Option<String>>>, rows: Vec<Vec<f64>>) -> Result<Self, BatchError> {
        let columns = headers.iter().map(|h| column(h)).collect::<Result<Vec<_>, _>>()?;
        for (i, r) in rows.iter().enumerate() {
            if r.len() != columns.len() {
                return Err(BatchError::Table(format!("row {} has {} values for {} columns", i + 1, r.len(), columns.len())));
            }
        }
        if let Some(s) = &species {
            if s.len() != rows.len() {
                return Err(BatchError::Table(format!("{} species for {} rows", s.len(), rows.len())));
            }
        }
        Ok(Self { columns, species, rows })
    }

    /// Reads a CSV table (header line, comma-separated; a `species` column is optional).
    pub fn from_csv<Rd: std::io::Read>(reader: Rd) -> Result<Self, BatchError> {
        let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(reader);
        let headers = rdr.headers().map_err(|e| BatchError::Table(e.to_string()))?.clone();
        let species_col = headers.iter().position(|h| h == "species");
        let names: Vec<&str> = headers.iter().enumerate().filter(|(i, _)| Some(*i) != species_col).map(|(_, h)| h).collect();
        let mut rows = Vec::new();
        let mut species = Vec::new();
        for (line, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| BatchError::Table(e.to_string()))?;
            let mut row = Vec::with_capacity(names.len());
            for (i, cell) in rec.iter().enumerate() {
                if Some(i) == species_col {
                    species.push((!cell.is_empty()).then(|| cell.to_string()));
                } else if cell.is_empty() || cell == "NA" {
                    row.push(f64::NAN);
                } else {
                    row.push(cell.parse::<f64>().map_err(|_| {
                        BatchError::Table(format!("row {}, column `{}`: `{cell}` is not a number", line + 1, &headers[i]))
                    })?);
                }
            }
            rows.push(row);
        }
        Self::new(&names, species_col.map(|_| species), rows)
    }

    /// Reads a CSV file (see [`Self::from_csv`]).
    pub fn from_csv_path(path: &std::path::Path) -> Result<Self, BatchError> {
        let f = std::fs::File::open(path).map_err(|e| BatchError::Table(format!("{}: {e}", path.display())))?;
        Self::from_csv(f)
    }

    /// Number of runs (rows).
    pub fn n_runs(&self) -> usize {
        self.rows.len()
    }

    /// Checks that every species named in the table is in `base`.
    pub fn check(&self, base: &Inputs<f64>) -> Result<(), BatchError> {
        let known = |s: &str| base.species.iter().any(|x| x.name == s);
        let names = base.species.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
        for c in &self.columns {
            if let Some(s) = &c.species {
                if !known(s) {
                    return Err(BatchError::Table(format!("column `{}:{s}`: no species `{s}` (species: {names})", c.name)));
                }
            }
        }
        for (i, s) in self.species.iter().flatten().enumerate() {
            if let Some(s) = s {
                if !known(s) {
                    return Err(BatchError::Table(format!("row {}: no species `{s}` (species: {names})", i + 1)));
                }
            }
        }
        Ok(())
    }

    /// The inputs of run `run`: `base` with the row's overrides.
    pub fn apply(&self, base: &Inputs<f64>, run: usize) -> Inputs<f64> {
        let mut x = base.clone();
        let row_species = self.species.as_ref().and_then(|s| s[run].as_deref());
        for (c, &v) in self.columns.iter().zip(&self.rows[run]) {
            if v.is_nan() {
                continue;
            }
            for sp in x.species.iter_mut() {
                let target = c.species.as_deref().or(row_species);
                if target.is_some_and(|t| t != sp.name) {
                    continue;
                }
                let slot = match c.table {
                    Table::Parameter => sp.parameters.get_mut(&c.name),
                    Table::SizeDist => sp.size_dist.get_mut(&c.name),
                };
                *slot.expect("checked column") = v;
            }
        }
        x
    }
}
