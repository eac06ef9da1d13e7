//! The thinning table (r3PG's `prepare_thinning`).

use crate::error::{did_you_mean, InputError, Num};
use crate::table::Table;
use threepg_core::Thinning;

/// The thinning columns, in r3PG's order (any order is accepted here, but all are required).
const COLUMNS: [&str; 6] = ["species", "age", "stems_n", "stem", "root", "foliage"];

/// The thinning events of each species (in `species` order), sorted by age; events at the same
/// age keep their table order.
///
/// An event is applied in the first simulated month in which the cohort's age (years) reaches
/// the event's age. Unless `replay_past` is set, events that could never be applied as written
/// are errors: an age at or before planting (0 or less), an age the cohort has already reached
/// at the start of the simulation (`start_age[s]`, years; r3PG would apply such events in the
/// first months, one a month: docs/r3pg-differences.md, D15), and two events of one species at
/// the same age (r3PG applies the second a month later).
pub(crate) fn prepare_thinning(
    table: &Table,
    species: &[String],
    start_age: &[f64],
    replay_past: bool,
) -> Result<Vec<Vec<Thinning<f64>>>, InputError> {
    table.check_columns(&COLUMNS, &[])?;
    let col = |name| table.column(name);
    let (species_col, age_col, stems_col) = (col("species")?, col("age")?, col("stems_n")?);
    let ratio_cols = [col("stem")?, col("root")?, col("foliage")?];

    let mut events = vec![Vec::new(); species.len()];
    let mut rows_of: Vec<Vec<(f64, usize)>> = vec![Vec::new(); species.len()];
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
        if !replay_past {
            check_age(table, row, age_col, age, start_age[s], &name)?;
            if let Some(&(_, first)) = rows_of[s].iter().find(|&&(a, _)| a == age) {
                return Err(InputError::invalid(
                    table.at(row, age_col),
                    format!(
                        "{name} has two thinnings at age {age}, in rows {} and {}; r3PG applies at most one thinning \
                         a month, so the second would happen a month later: merge them into one event",
                        table.rows[first].number, table.rows[row].number
                    ),
                ));
            }
            rows_of[s].push((age, row));
        }
        let stems_n = table.required_number(row, stems_col)?;
        if stems_n < 0.0 {
            return Err(InputError::invalid(
                table.at(row, stems_col),
                format!(
                    "stems_n (the stems left after thinning) is {stems_n}; it must be >= 0",
                    stems_n = Num(stems_n)
                ),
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
                        table.headers[c],
                        ratio = Num(*ratio)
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

/// An event's age must be one the simulation reaches after its start (see [`prepare_thinning`]).
fn check_age(table: &Table, row: usize, col: usize, age: f64, start_age: f64, name: &str) -> Result<(), InputError> {
    let replay = "(use --replay-past-thinnings for r3PG's replay of past events, docs/r3pg-differences.md D15)";
    if age <= 0.0 {
        return Err(InputError::invalid(
            table.at(row, col),
            format!(
                "age {age} is at or before the planting of {name}, so this thinning can never be applied",
                age = Num(age)
            ),
        ));
    }
    if age <= start_age {
        return Err(InputError::invalid(
            table.at(row, col),
            format!(
                "age {age} is already passed at the start of the simulation ({name} is {} years old then): the \
                 initial stand should already reflect this thinning; remove the row {replay}",
                (start_age * 1000.0).round() / 1000.0
            ),
        ));
    }
    Ok(())
}
