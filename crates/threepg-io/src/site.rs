//! The site table (r3PG's `prepare_site`).

use crate::error::{InputError, Location, Num};
use crate::table::Table;
use threepg_core::{Site, YearMonth};

/// The site columns, in r3PG's order (any order is accepted here, but all are required).
const COLUMNS: [&str; 8] = ["latitude", "altitude", "soil_class", "asw_i", "asw_min", "asw_max", "from", "to"];

/// The site, and the last simulated month (`to`).
pub(crate) fn prepare_site(table: &Table, warnings: &mut Vec<String>) -> Result<(Site<f64>, YearMonth), InputError> {
    table.check_columns(&COLUMNS, &[])?;
    if table.rows.len() != 1 {
        return Err(InputError::invalid(
            Location::table(&table.source),
            format!("the site table must have exactly one data row, not {}", table.rows.len()),
        ));
    }
    let number = |name: &str| -> Result<(f64, Location), InputError> {
        let col = table.column(name)?;
        Ok((table.required_number(0, col)?, table.at(0, col)))
    };
    let month = |name: &str| table.year_month(0, table.column(name)?);
    let (latitude, latitude_at) = number("latitude")?;
    let (altitude, altitude_at) = number("altitude")?;
    let (soil_class, soil_class_at) = number("soil_class")?;
    let (asw_i, asw_i_at) = number("asw_i")?;
    let (asw_min, asw_min_at) = number("asw_min")?;
    let (asw_max, asw_max_at) = number("asw_max")?;
    let from = month("from")?;
    let to = month("to")?;

    if from >= to {
        return Err(InputError::invalid(
            Location::table(&table.source).row(table.rows[0].number).column("to"),
            format!("the simulation must end after it starts, but from = {from} and to = {to}"),
        ));
    }
    if !(-90.0..=90.0).contains(&latitude) {
        return Err(InputError::invalid(
            latitude_at,
            format!("latitude {latitude} is outside [-90, 90]", latitude = Num(latitude)),
        ));
    }
    let day_length = threepg_core::solar::day_length_fraction(latitude, threepg_core::Corrections::NONE);
    if let Some(m) = day_length.iter().position(|&d| d <= 0.0) {
        return Err(InputError::invalid(
            latitude_at,
            format!(
                "at latitude {latitude} month {} has no daylight (polar night); 3-PG's transpiration divides by \
                 the day length, so such sites cannot be simulated",
                m + 1
            ),
        ));
    }
    if !(0.0..=4000.0).contains(&altitude) {
        return Err(InputError::invalid(
            altitude_at,
            format!("altitude {altitude} is outside [0, 4000] m", altitude = Num(altitude)),
        ));
    }
    let soil_class = match soil_class {
        c if [-1.0, 0.0, 1.0, 2.0, 3.0, 4.0].contains(&c) => c as i32,
        c => {
            return Err(InputError::invalid(
                soil_class_at,
                format!(
                "soil_class {c} is not one of -1 (use the SWconst and SWpower parameters), 0 (no soil water effect), \
                     1 (sand), 2 (sandy loam), 3 (clay loam), 4 (clay)"
            ),
            ))
        }
    };
    for (name, value, at) in [("asw_i", asw_i, &asw_i_at), ("asw_min", asw_min, &asw_min_at)] {
        if value < 0.0 {
            return Err(InputError::invalid(
                at.clone(),
                format!("{name} is {value}; it must be >= 0 mm", value = Num(value)),
            ));
        }
    }
    if asw_max <= 0.0 {
        return Err(InputError::invalid(
            asw_max_at,
            format!(
                "asw_max is {asw_max}; it must be > 0 mm (the soil water modifier divides by it)",
                asw_max = Num(asw_max)
            ),
        ));
    }
    if asw_min > asw_max {
        return Err(InputError::invalid(
            asw_min_at,
            format!(
                "asw_min ({asw_min}) is greater than asw_max ({asw_max})",
                asw_max = Num(asw_max),
                asw_min = Num(asw_min)
            ),
        ));
    }
    if !(asw_min..=asw_max).contains(&asw_i) {
        warnings.push(format!(
            "{asw_i_at}: asw_i ({asw_i}) lies outside [asw_min, asw_max] = [{asw_min}, {asw_max}]; \
             the model starts from {} mm (as r3PG)",
            asw_i.clamp(asw_min, asw_max)
        ));
    }
    Ok((Site { latitude, altitude, soil_class, asw_i, asw_min, asw_max, from }, to))
}
