//! The species table (r3PG's `prepare_species`).

use crate::error::{InputError, Location, Num};
use crate::table::Table;
use threepg_core::{Parameters, SizeDist, Species, YearMonth};

/// The species columns, in r3PG's order (any order is accepted here, but all are required).
/// More stems per hectare than any stand holds (a nursery bed has about 10^6 seedlings per ha).
const MAX_PLAUSIBLE_STEMS: f64 = 1e6;

const COLUMNS: [&str; 7] = ["species", "planted", "fertility", "stems_n", "biom_stem", "biom_root", "biom_foliage"];

/// One species per row, with r3PG's default parameters and size distribution and no thinning
/// (the other tables fill those in). `to` is the last simulated month.
pub(crate) fn prepare_species(
    table: &Table,
    to: YearMonth,
    warnings: &mut Vec<String>,
) -> Result<Vec<Species<f64>>, InputError> {
    table.check_columns(&COLUMNS, &[])?;
    if table.rows.is_empty() {
        return Err(InputError::invalid(Location::table(&table.source), "the species table has no data row"));
    }
    let col = |name| table.column(name);
    let (name_col, planted_col, fertility_col, stems_col) =
        (col("species")?, col("planted")?, col("fertility")?, col("stems_n")?);
    let biomass_cols = [col("biom_stem")?, col("biom_root")?, col("biom_foliage")?];

    let mut species: Vec<Species<f64>> = Vec::with_capacity(table.rows.len());
    for row in 0..table.rows.len() {
        let name = table.required_text(row, name_col)?;
        if let Some(first) = species.iter().position(|s| s.name == name) {
            return Err(InputError::invalid(
                table.at(row, name_col),
                format!(
                    "species `{name}` is already named in row {}; every species or cohort needs its own name",
                    table.rows[first].number
                ),
            ));
        }
        let planted = table.year_month(row, planted_col)?;
        if planted > to {
            return Err(InputError::invalid(
                table.at(row, planted_col),
                format!("planted ({planted}) is after the end of the simulation (to = {to}), so the cohort would never grow"),
            ));
        }
        let fertility = table.required_number(row, fertility_col)?;
        if !(0.0..=1.0).contains(&fertility) {
            return Err(InputError::invalid(
                table.at(row, fertility_col),
                format!("fertility {fertility} is outside [0, 1]", fertility = Num(fertility)),
            ));
        }
        let stems_n = table.required_number(row, stems_col)?;
        if stems_n < 0.0 {
            return Err(InputError::invalid(
                table.at(row, stems_col),
                format!("stems_n is {stems_n}; it must be >= 0", stems_n = Num(stems_n)),
            ));
        }
        let mut biomass = [0.0; 3];
        for (value, &c) in biomass.iter_mut().zip(&biomass_cols) {
            *value = table.required_number(row, c)?;
            if *value < 0.0 {
                return Err(InputError::invalid(
                    table.at(row, c),
                    format!("{} is {value}; it must be >= 0 t/ha", table.headers[c], value = Num(*value)),
                ));
            }
        }
        if stems_n == 0.0 {
            return Err(InputError::invalid(
                table.at(row, stems_col),
                "stems_n is 0: the model divides by it (mean tree mass = biomass / stems), which gives NaN or Inf \
                 that spreads to every species through the stand's competition index; give the stems of the cohort",
            ));
        }
        if stems_n > MAX_PLAUSIBLE_STEMS {
            warnings.push(format!(
                "{}: stems_n {} trees/ha is greater than {MAX_PLAUSIBLE_STEMS:e}, an implausible value",
                table.at(row, stems_col),
                table.text(row, stems_col)
            ));
        }
        let [biom_stem, biom_root, biom_foliage] = biomass;
        if biom_stem > 10000.0 {
            warnings.push(format!(
                "{}: biom_stem {} t/ha is greater than 10000, an implausible value",
                table.at(row, biomass_cols[0]),
                table.text(row, biomass_cols[0])
            ));
        }
        species.push(Species {
            name,
            planted,
            fertility,
            stems_n,
            biom_stem,
            biom_root,
            biom_foliage,
            parameters: Parameters::defaults(),
            size_dist: SizeDist::defaults(),
            thinning: Vec::new(),
        });
    }
    Ok(species)
}
