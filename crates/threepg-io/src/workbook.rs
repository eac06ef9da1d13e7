//! Reading the input tables from an Excel workbook (`.xlsx`, `.xls`, `.ods`) with one sheet per
//! table, as r3PG's own `data.input.xlsx`: sheets `site`, `species`, `climate` and optionally
//! `thinning`, `parameters`, `sizeDist` (or `size_dist`) and `settings`.

use crate::error::InputError;
use crate::table::{Cell, Row, Table, Tables};
use calamine::{open_workbook_auto, Data, Reader};
use std::path::Path;

/// Converts a spreadsheet cell. Dates become `YYYY-MM` text (r3PG's month format); text goes
/// through the same rules as a CSV field (`NA` is missing, numbers written as text are numbers).
fn cell(d: &Data) -> Cell {
    match d {
        Data::Empty => Cell::Empty,
        Data::Float(x) => Cell::from_field(&format!("{x:?}")),
        Data::Int(i) => Cell::Number(*i as f64),
        Data::String(s) => Cell::from_field(s.trim()),
        Data::Bool(b) => Cell::Text(b.to_string()),
        Data::DateTime(dt) => Cell::Text(serial_to_month(dt.as_f64())),
        Data::DateTimeIso(s) => Cell::Text(s.chars().take(7).collect()),
        Data::DurationIso(s) => Cell::Text(s.clone()),
        Data::Error(e) => Cell::Text(format!("#{e:?}")),
    }
}

/// The `YYYY-MM` of an Excel date serial (days since 1899-12-30).
fn serial_to_month(serial: f64) -> String {
    // civil-from-days (H. Hinnant's algorithm), from 1970-01-01
    let z = serial.floor() as i64 - 25569 + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}")
}

/// The sheets of a workbook as tables, plus its `settings` sheet if any.
pub fn read_workbook(path: &Path) -> Result<(Tables, Option<Table>), InputError> {
    let name = path.display().to_string();
    let read_error = |message: String| InputError::Read { path: name.clone(), message };
    let mut book = open_workbook_auto(path).map_err(|e| read_error(format!("cannot read the workbook: {e}")))?;
    let sheets = book.sheet_names().to_vec();
    let mut sheet = |wanted: &[&str], required: bool| -> Result<Option<Table>, InputError> {
        let Some(sheet) = sheets.iter().find(|s| wanted.contains(&s.as_str())) else {
            return if required {
                Err(read_error(format!(
                    "the workbook has no sheet `{}` (its sheets are {})",
                    wanted[0],
                    sheets.join(", ")
                )))
            } else {
                Ok(None)
            };
        };
        let range = book.worksheet_range(sheet).map_err(|e| read_error(format!("sheet {sheet}: {e}")))?;
        let source = format!("{name}, sheet {sheet}");
        let first_row = range.start().map_or(0, |(r, _)| r as usize) + 1;
        let mut rows = range.rows();
        let headers: Vec<String> = match rows.next() {
            Some(h) => h.iter().map(|c| c.to_string().trim().to_string()).collect(),
            None => return Err(InputError::Read { path: source, message: "the sheet is empty".into() }),
        };
        let rows = rows
            .enumerate()
            .map(|(i, r)| Row {
                number: first_row + 1 + i,
                cells: r.iter().map(cell).collect(),
                texts: r.iter().map(|c| c.to_string().trim().to_string()).collect(),
            })
            .filter(|r| r.cells.iter().any(|c| *c != Cell::Empty))
            .collect();
        Ok(Some(Table { source, headers, rows }))
    };
    let tables = Tables {
        site: sheet(&["site"], true)?.unwrap_or_else(|| unreachable!("required sheet")),
        species: sheet(&["species"], true)?.unwrap_or_else(|| unreachable!("required sheet")),
        climate: sheet(&["climate"], true)?.unwrap_or_else(|| unreachable!("required sheet")),
        thinning: sheet(&["thinning"], false)?,
        parameters: sheet(&["parameters"], false)?,
        size_dist: sheet(&["sizeDist", "size_dist"], false)?,
    };
    let settings = sheet(&["settings"], false)?;
    Ok((tables, settings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excel_serials_become_months() {
        assert_eq!(serial_to_month(25569.0), "1970-01");
        assert_eq!(serial_to_month(36892.0), "2001-01"); // 2001-01-01
        assert_eq!(serial_to_month(36922.5), "2001-01"); // 2001-01-31 noon
    }
}
