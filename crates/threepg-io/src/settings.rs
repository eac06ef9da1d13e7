//! The optional settings table (`settings.csv` or a `settings` sheet): columns `setting` and
//! `value`, one row per setting, r3PG's names and integer values.

use crate::error::{InputError, Location};
use crate::table::{Cell, Table};
use threepg_core::Settings;

/// Reads a settings table on top of r3PG's defaults.
pub fn read_settings(table: &Table) -> Result<Settings, InputError> {
    table.check_columns(&["setting", "value"], &[])?;
    let (name_col, value_col) = (table.column("setting")?, table.column("value")?);
    let mut settings = Settings::default();
    let mut seen: Vec<(String, usize)> = Vec::new();
    for row in &table.rows {
        let at = |col: &str| Location::table(&table.source).row(row.number).column(col);
        let name = match row.cells.get(name_col) {
            Some(Cell::Text(s)) => s.clone(),
            _ => return Err(InputError::invalid(at("setting"), "a setting name is needed")),
        };
        let value = match row.cells.get(value_col) {
            Some(Cell::Number(x)) if x.fract() == 0.0 => *x as i64,
            _ => return Err(InputError::invalid(at("value"), format!("the value of {name} must be a whole number"))),
        };
        if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
            return Err(InputError::invalid(
                at("setting"),
                format!("{name} is given twice, in rows {first} and {}; give each setting once", row.number),
            ));
        }
        seen.push((name.clone(), row.number));
        settings.set(&name, value).map_err(|e| InputError::invalid(at("value"), e))?;
    }
    Ok(settings)
}
