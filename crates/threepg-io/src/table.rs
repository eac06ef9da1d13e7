//! Input tables, independent of the file format they came from, and reading them from CSV.
//!
//! A [`Table`] is a header row and data rows of [`Cell`]s. The CSV reader here is one source; a
//! spreadsheet reader can fill the same structure (with typed cells and its own row numbers).

use crate::error::{did_you_mean, InputError, Location, Num};
use std::path::Path;
use threepg_core::YearMonth;

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// No value: an empty cell, or R's missing value `NA` (also `NaN`).
    Empty,
    /// A number.
    Number(f64),
    /// Anything else.
    Text(String),
}

impl Cell {
    /// The cell a CSV field (already trimmed) stands for: empty, `NA` and `NaN` are [`Cell::Empty`],
    /// a field that Rust's correctly rounded `str::parse::<f64>` accepts is a [`Cell::Number`]
    /// (r3PG's tables hold shortest round-trip decimals, so the doubles come back exactly), and
    /// anything else is [`Cell::Text`].
    pub fn from_field(field: &str) -> Cell {
        if field.is_empty() || field == "NA" {
            return Cell::Empty;
        }
        match field.parse::<f64>() {
            Ok(x) => Cell::Number(x),
            Err(_) => Cell::Text(field.to_string()),
        }
    }
}

/// One data row of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The row number the user sees: the header is row 1, so for a CSV file this is the line
    /// where the record starts.
    pub number: usize,
    /// The parsed cells, one per column.
    pub cells: Vec<Cell>,
    /// The cells as written (for messages that quote what the user typed, e.g. `01.2000`).
    pub texts: Vec<String>,
}

/// A table: named columns and data rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Where the table came from, as error messages name it: `"site.csv"`, `"input.xlsx:site"`.
    pub source: String,
    /// The column names.
    pub headers: Vec<String>,
    /// The data rows.
    pub rows: Vec<Row>,
}

/// The input tables of one run, as r3PG's `run_3PG` takes them.
#[derive(Debug, Clone, PartialEq)]
pub struct Tables {
    /// The `site` table (one row).
    pub site: Table,
    /// The `species` table (one row per species or cohort).
    pub species: Table,
    /// The `climate` table (monthly rows).
    pub climate: Table,
    /// The `thinning` table, if any.
    pub thinning: Option<Table>,
    /// The `parameters` table (defaults where absent).
    pub parameters: Option<Table>,
    /// The `size_dist` table, if any.
    pub size_dist: Option<Table>,
}

/// Reads the tables of one run from the CSV files of a folder: `site.csv`, `species.csv` and
/// `climate.csv` (required) and `thinning.csv`, `parameters.csv` and `size_dist.csv` (optional;
/// an absent file is r3PG's `NULL`).
pub fn read_dir(dir: &Path) -> Result<Tables, InputError> {
    let required = |name: &str| {
        let path = dir.join(name);
        if path.is_file() {
            read_csv(&path)
        } else {
            Err(InputError::Read {
                path: path.display().to_string(),
                message: format!("the required table file {name} is missing"),
            })
        }
    };
    let optional = |name: &str| {
        let path = dir.join(name);
        path.is_file().then(|| read_csv(&path)).transpose()
    };
    Ok(Tables {
        site: required("site.csv")?,
        species: required("species.csv")?,
        climate: required("climate.csv")?,
        thinning: optional("thinning.csv")?,
        parameters: optional("parameters.csv")?,
        size_dist: optional("size_dist.csv")?,
    })
}

/// Reads one CSV file (UTF-8, comma-separated, one header row) into a [`Table`] whose source is
/// the path as given.
pub fn read_csv(path: &Path) -> Result<Table, InputError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| InputError::Read { path: name.clone(), message: e.to_string() })?;
    let text = String::from_utf8(bytes).map_err(|_| InputError::Read {
        path: name.clone(),
        message: "the file is not UTF-8 text; save it as UTF-8 CSV".to_string(),
    })?;
    Table::from_csv(name, &text)
}

/// One column of a data frame (R's, pandas'), as [`Table::from_columns`] takes it.
#[derive(Debug, Clone, Copy)]
pub enum Column<'a> {
    /// Numbers; NaN (R's `NA`, pandas' missing value) is an empty cell.
    Numbers(&'a [f64]),
    /// Text (also dates and factors as their labels); an empty string is an empty cell, and a
    /// text that reads as a number is that number, as in a CSV file.
    Texts(&'a [&'a str]),
}

impl Column<'_> {
    fn len(&self) -> usize {
        match self {
            Column::Numbers(x) => x.len(),
            Column::Texts(t) => t.len(),
        }
    }
}

/// Columns whose numbers messages quote as written, because they hold text or months.
const TEXT_COLUMNS: &[&str] = &["from", "to", "planted", "species", "parameter", "setting", "value", "date", "run"];

impl Table {
    /// The table `source` from the columns of a data frame, named by `headers` (trimmed). Rows
    /// are numbered as data frames number them: the first data row is row 1. A column of
    /// another length than the first is an error naming it.
    pub fn from_columns(source: &str, headers: &[String], columns: &[Column<'_>]) -> Result<Table, InputError> {
        let headers: Vec<String> = headers.iter().map(|h| h.trim().to_string()).collect();
        let n = columns.first().map_or(0, Column::len);
        let mut rows: Vec<Row> = (0..n)
            .map(|i| Row {
                number: i + 1,
                cells: Vec::with_capacity(headers.len()),
                texts: Vec::with_capacity(headers.len()),
            })
            .collect();
        for (name, column) in headers.iter().zip(columns) {
            if column.len() != n {
                return Err(InputError::invalid(
                    Location::table(source).column(name),
                    format!("{} values for {n} rows", column.len()),
                ));
            }
            match column {
                Column::Numbers(x) => {
                    // messages quote a number as written only where it is not finite, implausibly
                    // large, or not expected (a month such as `from`): formatting every climate
                    // cell would double the time of a run from R
                    let quoted = TEXT_COLUMNS.contains(&name.as_str());
                    for (row, &v) in rows.iter_mut().zip(x.iter()) {
                        let (cell, text) = if v.is_nan() {
                            (Cell::Empty, String::new())
                        } else if v.is_finite() && v.abs() < 1e4 && !quoted {
                            (Cell::Number(v), String::new())
                        } else {
                            (Cell::Number(v), Num(v).to_string())
                        };
                        row.cells.push(cell);
                        row.texts.push(text);
                    }
                }
                Column::Texts(texts) => {
                    for (row, t) in rows.iter_mut().zip(texts.iter()) {
                        let t = t.trim();
                        row.cells.push(Cell::from_field(t));
                        row.texts.push(t.to_string());
                    }
                }
            }
        }
        Ok(Table { source: source.to_string(), headers, rows })
    }

    /// Parses CSV text: comma-separated, one header row, quoted fields allowed, fields and headers
    /// trimmed, a leading UTF-8 byte-order mark and blank lines ignored.
    pub fn from_csv(source: impl Into<String>, text: &str) -> Result<Table, InputError> {
        let source = source.into();
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let read_error = |message: String| InputError::Read { path: source.clone(), message };
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
        let headers: Vec<String> =
            reader.headers().map_err(|e| read_error(e.to_string()))?.iter().map(str::to_string).collect();
        if headers.is_empty() || headers == [""] {
            return Err(read_error("the file is empty: a header row naming the columns is needed".to_string()));
        }
        for (separator, name) in [(';', "semicolons"), ('\t', "tabs")] {
            if headers.len() == 1 && headers[0].contains(separator) {
                return Err(read_error(format!(
                    "the header has a single column containing {}: the file seems to be separated by {name}, \
                     but r3PG tables are comma-separated",
                    if separator == ';' { "`;`" } else { "tabs" }
                )));
            }
        }
        let mut lines = LineCounter::new(text);
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| match e.kind() {
                csv::ErrorKind::UnequalLengths { pos: Some(pos), len, .. } => read_error(format!(
                    "row {} has {len} fields, but the header has {} columns",
                    lines.line_at(pos.byte() as usize),
                    headers.len()
                )),
                _ => read_error(e.to_string()),
            })?;
            let byte = record.position().map_or(0, |p| p.byte() as usize);
            rows.push(Row {
                number: lines.line_at(byte),
                cells: record.iter().map(Cell::from_field).collect(),
                texts: record.iter().map(str::to_string).collect(),
            });
        }
        Ok(Table { source, headers, rows })
    }

    /// The index of the column named `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    /// Checks that the column names are unique, that every `required` column is present, and that
    /// every other column is one of `optional`.
    pub(crate) fn check_columns(&self, required: &[&str], optional: &[&str]) -> Result<(), InputError> {
        let known = || required.iter().chain(optional).copied();
        let allowed = || {
            let mut s = format!("the columns of this table are {}", required.join(", "));
            if !optional.is_empty() {
                s += &format!(", and optionally {}", optional.join(", "));
            }
            s
        };
        for (i, h) in self.headers.iter().enumerate() {
            if h.is_empty() {
                return Err(InputError::invalid(
                    Location::table(&self.source),
                    format!("column {} has no name; {}", i + 1, allowed()),
                ));
            }
            if let Some(j) = self.headers[..i].iter().position(|g| g == h) {
                return Err(InputError::invalid(
                    Location::table(&self.source).column(h),
                    format!("the column appears twice (columns {} and {})", j + 1, i + 1),
                ));
            }
            if !known().any(|k| k == h) {
                return Err(InputError::invalid(
                    Location::table(&self.source).column(h),
                    format!("unknown column{}; {}", did_you_mean(h, known()), allowed()),
                ));
            }
        }
        let missing: Vec<&str> = required.iter().copied().filter(|r| self.column_index(r).is_none()).collect();
        if !missing.is_empty() {
            return Err(InputError::invalid(
                Location::table(&self.source),
                format!(
                    "missing column{} {}; {}",
                    if missing.len() > 1 { "s" } else { "" },
                    missing.join(", "),
                    allowed()
                ),
            ));
        }
        Ok(())
    }

    /// The index of column `name`, which must be present.
    pub(crate) fn column(&self, name: &str) -> Result<usize, InputError> {
        self.column_index(name)
            .ok_or_else(|| InputError::invalid(Location::table(&self.source), format!("missing column {name}")))
    }

    /// The place of cell (`row`, `col`); `row` is the 0-based index into [`Table::rows`].
    pub(crate) fn at(&self, row: usize, col: usize) -> Location {
        Location::table(&self.source).row(self.rows[row].number).column(&self.headers[col])
    }

    fn cell(&self, row: usize, col: usize) -> &Cell {
        self.rows[row].cells.get(col).unwrap_or(&Cell::Empty)
    }

    /// Cell (`row`, `col`) as the user wrote it.
    pub(crate) fn text(&self, row: usize, col: usize) -> &str {
        self.rows[row].texts.get(col).map_or("", String::as_str)
    }

    /// The number in cell (`row`, `col`), `None` if the cell is empty; an error for text or a
    /// non-finite number.
    pub(crate) fn number(&self, row: usize, col: usize) -> Result<Option<f64>, InputError> {
        match self.cell(row, col) {
            Cell::Empty => Ok(None),
            Cell::Number(x) if x.is_finite() => Ok(Some(*x)),
            Cell::Number(_) => Err(InputError::invalid(
                self.at(row, col),
                format!(
                    "{} is not a finite number (leave the cell empty or write NA for a missing value)",
                    self.text(row, col)
                ),
            )),
            Cell::Text(s) => Err(InputError::invalid(self.at(row, col), format!("`{s}` is not a number"))),
        }
    }

    /// The number in cell (`row`, `col`), which must not be empty.
    pub(crate) fn required_number(&self, row: usize, col: usize) -> Result<f64, InputError> {
        self.number(row, col)?
            .ok_or_else(|| InputError::invalid(self.at(row, col), "the cell is empty (NA); a number is needed"))
    }

    /// The text of cell (`row`, `col`), which must not be empty (a number is written back in
    /// Rust's shortest form).
    pub(crate) fn required_text(&self, row: usize, col: usize) -> Result<String, InputError> {
        match self.cell(row, col) {
            Cell::Empty => Err(InputError::invalid(self.at(row, col), "the cell is empty (NA); a name is needed")),
            Cell::Number(x) => Ok(x.to_string()),
            Cell::Text(s) => Ok(s.clone()),
        }
    }

    /// The calendar month in cell (`row`, `col`), written `YYYY-MM` as r3PG documents it (also
    /// accepted, as R's `as.Date` does: a one-digit month, and a full date `YYYY-MM-DD`, whose day
    /// is dropped).
    pub(crate) fn year_month(&self, row: usize, col: usize) -> Result<YearMonth, InputError> {
        let shown = match self.cell(row, col) {
            Cell::Empty => String::new(),
            Cell::Number(_) => self.text(row, col).to_string(),
            Cell::Text(s) => {
                if let Some(ym) = YearMonth::parse(s) {
                    return Ok(ym);
                }
                s.clone()
            }
        };
        let what = if shown.is_empty() {
            "the cell is empty (NA)".to_string()
        } else {
            format!("`{shown}` is not a year-month")
        };
        Err(InputError::invalid(self.at(row, col), format!("{what}; write the month as YYYY-MM, e.g. 2001-01")))
    }
}

/// Turns byte offsets of a text, visited in increasing order, into line numbers (1-based) of the
/// first non-blank line at or after the offset.
struct LineCounter<'a> {
    text: &'a [u8],
    byte: usize,
    line: usize,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        Self { text: text.as_bytes(), byte: 0, line: 1 }
    }

    fn line_at(&mut self, byte: usize) -> usize {
        // The CSV reader reports a record at the end of the previous one, before any blank lines.
        let mut start = byte.min(self.text.len());
        while start < self.text.len() && matches!(self.text[start], b'\n' | b'\r') {
            start += 1;
        }
        if start >= self.byte {
            self.line += self.text[self.byte..start].iter().filter(|&&b| b == b'\n').count();
            self.byte = start;
        }
        self.line
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_with_bom_quotes_blank_lines_and_spaces() {
        let t = Table::from_csv("t.csv", "\u{feff}a, b ,c\n\n1,\" x \",NA\r\n\n\n4,\"5\n5\",\n7,8e-1,9").unwrap();
        assert_eq!(t.headers, ["a", "b", "c"]);
        let numbers: Vec<usize> = t.rows.iter().map(|r| r.number).collect();
        assert_eq!(numbers, [3, 6, 8]);
        assert_eq!(t.rows[0].cells, [Cell::Number(1.0), Cell::Text("x".into()), Cell::Empty]);
        assert_eq!(t.rows[1].cells[1], Cell::Text("5\n5".into()));
        assert_eq!(t.rows[2].cells[1], Cell::Number(0.8));
    }

    #[test]
    fn ragged_rows_are_reported_with_their_row_number() {
        let e = Table::from_csv("t.csv", "a,b\n1,2\n\n1,2,3\n").unwrap_err();
        assert_eq!(e.to_string(), "t.csv: row 4 has 3 fields, but the header has 2 columns");
    }

    #[test]
    fn semicolon_separated_files_are_recognised() {
        let e = Table::from_csv("t.csv", "a;b\n1;2\n").unwrap_err();
        assert!(e.to_string().contains("semicolons"), "{e}");
    }

    #[test]
    fn year_months() {
        assert_eq!(YearMonth::parse("2001-01"), Some(YearMonth::new(2001, 1)));
        assert_eq!(YearMonth::parse("2001-1"), Some(YearMonth::new(2001, 1)));
        assert_eq!(YearMonth::parse("2000-02-29"), Some(YearMonth::new(2000, 2)));
        for bad in ["2001-13", "2001", "2001/01", "01-2001x", "2001-02-29", "2001-01-01-01", "-2001-01", "2001-00"] {
            assert_eq!(YearMonth::parse(bad), None, "{bad}");
        }
    }
}
