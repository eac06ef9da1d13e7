//! Observation tables (as the r3PG vignette's `observ_solling`): a `date` column (`YYYY-MM`, or
//! a full date whose day is dropped), an optional `species` column, and one column per output
//! variable by r3PG name; read with the same CSV reader as the input tables (byte-order mark,
//! quoting, blank lines).

use crate::error::{did_you_mean, InputError, Location};
use crate::table::{read_csv, Table};
use std::path::Path;
use threepg_core::{Observation, Var};

/// Reads the observations of `path` for a stand with `species` (names in table order). Empty and
/// `NA` cells are missing values. Without a `species` column every row belongs to the first
/// species.
pub fn read_observations(path: &Path, species: &[String]) -> Result<Vec<Observation>, InputError> {
    observations(&read_csv(path)?, species)
}

/// The observations of a table (see [`read_observations`]).
pub fn observations(table: &Table, species: &[String]) -> Result<Vec<Observation>, InputError> {
    let date_col = table.column_index("date").ok_or_else(|| {
        InputError::invalid(
            Location::table(&table.source),
            "no `date` column: an observation table has a date column (YYYY-MM), optionally species, and one \
             column per output variable",
        )
    })?;
    let species_col = table.column_index("species");
    let mut vars = Vec::new();
    for (c, h) in table.headers.iter().enumerate() {
        if c == date_col || Some(c) == species_col {
            continue;
        }
        if let Some(j) = table.headers[..c].iter().position(|g| g == h) {
            return Err(InputError::invalid(
                Location::table(&table.source).column(h),
                format!("the column appears twice (columns {} and {})", j + 1, c + 1),
            ));
        }
        let v = Var::from_name(h).ok_or_else(|| {
            InputError::invalid(
                Location::table(&table.source).column(h),
                format!(
                    "`{h}` is not an output variable{} (`threepg variables` lists them)",
                    did_you_mean(h, Var::ALL.iter().map(|v| v.name()))
                ),
            )
        })?;
        vars.push((c, v));
    }
    let mut out = Vec::new();
    for row in 0..table.rows.len() {
        let date = table.year_month(row, date_col)?;
        let s = match species_col {
            None => 0,
            Some(c) => {
                let name = table.required_text(row, c)?;
                species.iter().position(|n| *n == name).ok_or_else(|| {
                    InputError::invalid(
                        table.at(row, c),
                        format!(
                            "unknown species `{name}`{}; the species are {}",
                            did_you_mean(&name, species.iter().map(String::as_str)),
                            species.join(", ")
                        ),
                    )
                })?
            }
        };
        for &(c, variable) in &vars {
            if let Some(value) = table.number(row, c)? {
                out.push(Observation { date, species: s, variable, value });
            }
        }
    }
    Ok(out)
}
