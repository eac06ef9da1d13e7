//! The thinning table (r3PG's `prepare_thinning`).

use crate::error::{did_you_mean, InputError};
use crate::table::Table;
use threepg_core::Thinning;

/// The thinning columns, in r3PG's order (any order is accepted here, but all are required).
const COLUMNS: [&str; 6] = ["species", "age", "stems_n", "stem", "root", "foliage"];

/// The thinning events of each species (in `species` order), sorted by age; events at the same
/// age keep their table order.
pub(crate) fn prepare_thinning(table: &Table, species: &[String]) -> Result<Vec<Vec<Thinning<f64>>>, InputError> {
    table.check_columns(&COLUMNS, &[])?;
    let col = |name| table.column(name);
    let (species_col, age_col, stems_col) = (col("species")?, col("age")?, col("stems_n")?);
    let ratio_cols = [col("stem")?, col("root")?, col("foliage")?];

    let mut events = vec![Vec::new(); species.len()];
    for row in 0..table.rows.len() {
        let name = table.required_text(row, species_col)?;
        let Some(s) = species.iter().position(|n| *n == name) else {
            return Err(InputError::invalid(
                table.at(row, species_col),
                format!(
                    "`{name}` is not in the species table{} (r3PG would drop this row silently); the species are {}",
                    did_you_mean(&name, species.iter().map(String::as_str)),
                    species.join(", ")
                ),
            ));
        };
        let age = table.required_number(row, age_col)?;
        let stems_n = table.required_number(row, stems_col)?;
        if stems_n < 0.0 {
            return Err(InputError::invalid(
                table.at(row, stems_col),
                format!("stems_n (the stems left after thinning) is {stems_n}; it must be >= 0"),
            ));
        }
        let mut ratios = [0.0; 3];
        for (ratio, &c) in ratios.iter_mut().zip(&ratio_cols) {
            *ratio = table.required_number(row, c)?;
            if !(0.0..=5.0).contains(ratio) {
                return Err(InputError::invalid(
                    table.at(row, c),
                    format!(
                        "{} is {ratio}; the mass of a removed tree relative to the mean tree must be within [0, 5]",
                        table.headers[c]
                    ),
                ));
            }
        }
        let [stem, root, foliage] = ratios;
        events[s].push(Thinning { age, stems_n, stem, root, foliage });
    }
    for list in &mut events {
        list.sort_by(|a: &Thinning<f64>, b| a.age.total_cmp(&b.age));
    }
    Ok(events)
}
