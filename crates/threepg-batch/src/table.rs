//! A table of per-run parameter overrides applied to a base input (`--parameter-sets`).
//!
//! One row per run, or, with a `run` column (the run's id), one row per run and species: rows
//! with the same `run` id belong to the same run and are applied in order. A column is named by a parameter (`alphaCx`, any name of
//! `threepg_core::PARAMETERS`) or a size-distribution entry (`threepg_core::SIZE_DIST`),
//! optionally followed by `:SPECIES` to set it for one species only (`alphaCx:Fagus
//! sylvatica`). An optional column `species` names the one species that the row's plain columns
//! set; without it (or where it is empty) they set every species. Empty and `NA` cells keep the
//! base value.

use crate::BatchError;
use threepg_core::catalogue::PLAUSIBLE_MAGNITUDE;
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
    /// The `species` column, if any (`None` cells: every species), by row.
    species: Option<Vec<Option<String>>>,
    /// `rows[row][column]`, NaN = keep the base value.
    rows: Vec<Vec<f64>>,
    /// The id of each run (the `run` column, else the row number) and its rows.
    runs: Vec<(String, Vec<usize>)>,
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
        let names = threepg_core::PARAMETERS.iter().chain(threepg_core::SIZE_DIST).map(|p| p.name);
        let hint = threepg_core::catalogue::did_you_mean(name, names.chain(["run", "species"]));
        return Err(BatchError::Table(format!(
            "column `{header}`: unknown parameter `{name}`{hint} (see `threepg parameters`)"
        )));
    };
    Ok(Column { name: name.to_string(), table, species })
}

impl ParameterTable {
    /// A table from column headers (see the module documentation; no `species` among them),
    /// the optional species of each row, and the rows (NaN keeps the base value).
    pub fn new(
        headers: &[&str],
        species: Option<Vec<Option<String>>>,
        rows: Vec<Vec<f64>>,
    ) -> Result<Self, BatchError> {
        let columns = headers.iter().map(|h| column(h)).collect::<Result<Vec<_>, _>>()?;
        for (i, r) in rows.iter().enumerate() {
            if r.len() != columns.len() {
                return Err(BatchError::Table(format!(
                    "row {} has {} values for {} columns",
                    i + 1,
                    r.len(),
                    columns.len()
                )));
            }
        }
        if let Some(s) = &species {
            if s.len() != rows.len() {
                return Err(BatchError::Table(format!("{} species for {} rows", s.len(), rows.len())));
            }
        }
        let runs = (0..rows.len()).map(|i| ((i + 1).to_string(), vec![i])).collect();
        Ok(Self { columns, species, rows, runs })
    }

    /// Groups the rows into runs by their ids (`ids[row]`), in order of first appearance.
    pub fn with_run_ids(mut self, ids: Vec<String>) -> Result<Self, BatchError> {
        if ids.len() != self.rows.len() {
            return Err(BatchError::Table(format!("{} run ids for {} rows", ids.len(), self.rows.len())));
        }
        let mut runs: Vec<(String, Vec<usize>)> = Vec::new();
        let mut index: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
        for (row, id) in ids.into_iter().enumerate() {
            match index.get(&id) {
                Some(&r) => runs[r].1.push(row),
                None => {
                    index.insert(id.clone(), runs.len());
                    runs.push((id, vec![row]));
                }
            }
        }
        self.runs = runs;
        Ok(self)
    }

    /// The id of run `run` (its `run` cell, or its row number from 1).
    pub fn run_id(&self, run: usize) -> &str {
        &self.runs[run].0
    }

    /// Reads a CSV table (header line, comma-separated; `run` and `species` columns are
    /// optional; a leading UTF-8 byte-order mark is ignored). Rows are numbered as a spreadsheet
    /// shows them (the header is row 1).
    ///
    /// Errors name the row and column: a column given twice, an unknown parameter (with the
    /// closest names), a cell that is not a finite number of plausible size
    /// ([`PLAUSIBLE_MAGNITUDE`]; `NaN`, `Inf` and numbers that overflow are errors, an empty cell
    /// or `NA` keeps the base value), an empty run id, a run id given twice (with a `species`
    /// column: a run and species given twice), and a table without any parameter set.
    pub fn from_csv<Rd: std::io::Read>(reader: Rd) -> Result<Self, BatchError> {
        let mut text = String::new();
        let mut reader = reader;
        reader.read_to_string(&mut text).map_err(|e| BatchError::Table(format!("cannot read the table: {e}")))?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
        let headers = rdr.headers().map_err(|e| BatchError::Table(e.to_string()))?.clone();
        if headers.is_empty() || (headers.len() == 1 && headers[0].is_empty()) {
            return Err(BatchError::Table("the file is empty: a header row naming the columns is needed".into()));
        }
        for (i, h) in headers.iter().enumerate() {
            if h.is_empty() {
                return Err(BatchError::Table(format!("column {} has no name", i + 1)));
            }
            if let Some(j) = headers.iter().take(i).position(|g| g == h) {
                return Err(BatchError::Table(format!("column `{h}` appears twice (columns {} and {})", j + 1, i + 1)));
            }
        }
        let species_col = headers.iter().position(|h| h == "species");
        let run_col = headers.iter().position(|h| h == "run");
        let is_value = |i: usize| Some(i) != species_col && Some(i) != run_col;
        let names: Vec<&str> = headers.iter().enumerate().filter(|(i, _)| is_value(*i)).map(|(_, h)| h).collect();
        let columns = names.iter().map(|h| column(h)).collect::<Result<Vec<_>, _>>()?;
        let mut rows = Vec::new();
        let mut species = Vec::new();
        let mut ids = Vec::new();
        let mut seen: std::collections::HashMap<(String, Option<String>), usize> = std::collections::HashMap::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| match e.kind() {
                csv::ErrorKind::UnequalLengths { pos: Some(pos), len, .. } => BatchError::Table(format!(
                    "row {} has {len} fields, but the header has {} columns",
                    pos.line(),
                    headers.len()
                )),
                _ => BatchError::Table(e.to_string()),
            })?;
            let line = rec.position().map_or(rows.len() + 2, |p| p.line() as usize);
            let mut row = Vec::with_capacity(names.len());
            let mut row_species = None;
            for (i, cell) in rec.iter().enumerate() {
                let at = || format!("row {line}, column `{}`", &headers[i]);
                if Some(i) == species_col {
                    row_species = (!cell.is_empty()).then(|| cell.to_string());
                } else if Some(i) == run_col {
                    if cell.is_empty() {
                        return Err(BatchError::Table(format!("{}: the run id is empty", at())));
                    }
                    ids.push(cell.to_string());
                } else if cell.is_empty() || cell == "NA" {
                    row.push(f64::NAN);
                } else {
                    let v = cell
                        .parse::<f64>()
                        .map_err(|_| BatchError::Table(format!("{}: `{cell}` is not a number", at())))?;
                    if !v.is_finite() {
                        return Err(BatchError::Table(format!(
                            "{}: `{cell}` is not a finite number (leave the cell empty or write NA to keep the stand's value)",
                            at()
                        )));
                    }
                    if v.abs() > PLAUSIBLE_MAGNITUDE {
                        return Err(BatchError::Table(format!(
                            "{}: `{cell}` is implausibly large for a 3-PG parameter (more than {PLAUSIBLE_MAGNITUDE:e} in magnitude)",
                            at()
                        )));
                    }
                    row.push(v);
                }
            }
            let id = run_col.map_or_else(|| (rows.len() + 1).to_string(), |_| ids[ids.len() - 1].clone());
            let key = (id, row_species.clone());
            if let Some(first) = seen.insert(key.clone(), line) {
                let what = match (&key.1, species_col) {
                    (Some(sp), _) => format!("run `{}` and species `{sp}`", key.0),
                    (None, Some(_)) => format!("run `{}` for every species (empty species)", key.0),
                    (None, None) => format!("run `{}`", key.0),
                };
                let hint = if species_col.is_none() {
                    "; a run id may repeat only with a `species` column, one row per species"
                } else {
                    ""
                };
                return Err(BatchError::Table(format!(
                    "row {line}, column `run`: {what} is given twice, in rows {first} and {line}{hint}"
                )));
            }
            species.push(row_species);
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(BatchError::Table("the table has a header but no parameter set (no data row)".into()));
        }
        let runs = (0..rows.len()).map(|i| ((i + 1).to_string(), vec![i])).collect();
        let table = Self { columns, species: species_col.map(|_| species), rows, runs };
        if run_col.is_some() {
            table.with_run_ids(ids)
        } else {
            Ok(table)
        }
    }

    /// Reads a CSV file (see [`Self::from_csv`]).
    pub fn from_csv_path(path: &std::path::Path) -> Result<Self, BatchError> {
        let f = std::fs::File::open(path).map_err(|e| BatchError::Table(format!("{}: {e}", path.display())))?;
        Self::from_csv(f).map_err(|e| match e {
            BatchError::Table(m) => BatchError::Table(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Number of runs.
    pub fn n_runs(&self) -> usize {
        self.runs.len()
    }

    /// Checks that every species named in the table is in `base`.
    pub fn check(&self, base: &Inputs<f64>) -> Result<(), BatchError> {
        let known = |s: &str| base.species.iter().any(|x| x.name == s);
        let names = base.species.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
        for c in &self.columns {
            if let Some(s) = &c.species {
                if !known(s) {
                    return Err(BatchError::Table(format!(
                        "column `{}:{s}`: no species `{s}` (species: {names})",
                        c.name
                    )));
                }
            }
        }
        for (i, s) in self.species.iter().flatten().enumerate() {
            if let Some(s) = s {
                if !known(s) {
                    return Err(BatchError::Table(format!("row {}: no species `{s}` (species: {names})", i + 2)));
                }
            }
        }
        Ok(())
    }

    /// The inputs of run `run`: `base` with the overrides of the run's rows.
    pub fn apply(&self, base: &Inputs<f64>, run: usize) -> Inputs<f64> {
        let mut x = base.clone();
        for &row in &self.runs[run].1 {
            self.apply_row(&mut x, row);
        }
        x
    }

    fn apply_row(&self, x: &mut Inputs<f64>, row: usize) {
        let row_species = self.species.as_ref().and_then(|s| s[row].as_deref());
        for (c, &v) in self.columns.iter().zip(&self.rows[row]) {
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_with_one_run_id_form_one_run_with_species_values() {
        let mut base = threepg_core::example::inputs();
        base.species.push(base.species[0].clone());
        base.species[1].name = "Larix decidua".into();
        let csv = "run,species,alphaCx,k\nA,Picea abies,0.05,\nA,Larix decidua,0.07,0.6\nB,,0.04,\n";
        let t = ParameterTable::from_csv(csv.as_bytes()).unwrap();
        t.check(&base).unwrap();
        assert_eq!(t.n_runs(), 2);
        assert_eq!((t.run_id(0), t.run_id(1)), ("A", "B"));
        let a = t.apply(&base, 0);
        assert_eq!(a.species[0].parameters.alphaCx, 0.05);
        assert_eq!(a.species[1].parameters.alphaCx, 0.07);
        assert_eq!(a.species[1].parameters.k, 0.6);
        assert_eq!(a.species[0].parameters.k, base.species[0].parameters.k);
        let b = t.apply(&base, 1);
        assert!(b.species.iter().all(|s| s.parameters.alphaCx == 0.04));
        let e = ParameterTable::from_csv("run,alphaCx\n,1\n".as_bytes()).unwrap_err().to_string();
        assert!(e.contains("row 2"), "{e}");
    }
}
