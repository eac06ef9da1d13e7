//! The climate table (r3PG's `prepare_climate` and its range checks `clim_range`).
//!
//! The result has one entry per simulated month, `from` to `to` inclusive. Entry 0 is the
//! initial-state month: the model never uses its climate, but r3PG checks it like the others.

use crate::error::{InputError, Location, Num};
use crate::table::Table;
use threepg_core::{Climate, Settings, SubModel, YearMonth};

const REQUIRED: [&str; 5] = ["tmp_min", "tmp_max", "prcp", "srad", "frost_days"];
const OPTIONAL: [&str; 6] = ["year", "month", "tmp_ave", "vpd_day", "co2", "d13catm"];

/// Days of each calendar month; February has 28 (the model knows no leap years).
const DAYS_IN_MONTH: [f64; 12] = [31.0, 28.0, 31.0, 30.0, 31.0, 30.0, 31.0, 31.0, 30.0, 31.0, 30.0, 31.0];

/// r3PG's default atmospheric CO2 (ppm) and δ13C of atmospheric CO2 (‰) when the table has none.
const DEFAULT_CO2: f64 = 350.0;
const DEFAULT_D13CATM: f64 = -7.1;

/// Mean daytime vapour pressure deficit (mbar) from the daily minimum and maximum temperature,
/// as r3PG's `get_vpd`, with its operation order: half the difference of the saturation vapour
/// pressures `6.1078 · exp(17.269 · T / (237.3 + T))`.
fn vpd_from_temperatures(tmp_min: f64, tmp_max: f64) -> f64 {
    let saturation = |t: f64| 6.10780 * (17.2690 * t / (237.30 + t)).exp();
    (saturation(tmp_max) - saturation(tmp_min)) / 2.0
}

/// One simulated month: its calendar month and the table row (0-based) that gives its climate.
#[derive(Clone, Copy)]
struct Month {
    date: YearMonth,
    row: usize,
}

/// The climate of every simulated month, `from` to `to`.
pub(crate) fn prepare_climate(
    table: &Table,
    from: YearMonth,
    to: YearMonth,
    settings: &Settings,
    warnings: &mut Vec<String>,
) -> Result<Climate<f64>, InputError> {
    table.check_columns(&REQUIRED, &OPTIONAL)?;
    if settings.calculate_d13c {
        let missing: Vec<&str> = ["co2", "d13catm"].into_iter().filter(|c| table.column_index(c).is_none()).collect();
        if !missing.is_empty() {
            return Err(InputError::invalid(
                Location::table(&table.source),
                format!(
                    "calculate_d13c = 1 needs the columns co2 and d13catm, but {} {} missing",
                    missing.join(" and "),
                    if missing.len() > 1 { "are" } else { "is" }
                ),
            ));
        }
    }
    // Every cell of every column must be a number (r3PG checks the five required columns for NA
    // in every row; we check all columns the same way).
    let column = |name: &str| -> Result<Option<Vec<f64>>, InputError> {
        table
            .column_index(name)
            .map(|c| (0..table.rows.len()).map(|r| table.required_number(r, c)).collect())
            .transpose()
    };
    let required = |name: &str| {
        column(name)?
            .ok_or_else(|| InputError::invalid(Location::table(&table.source), format!("missing column {name}")))
    };
    let (tmp_min, tmp_max, prcp, srad, frost_days) =
        (required("tmp_min")?, required("tmp_max")?, required("prcp")?, required("srad")?, required("frost_days")?);
    let (tmp_ave, vpd_day, co2, d13catm) = (column("tmp_ave")?, column("vpd_day")?, column("co2")?, column("d13catm")?);

    let months = if table.rows.len() == 12 {
        mean_year_months(table, from, to, warnings)?
    } else {
        series_months(table, from, to)?
    };

    let mut climate = Climate::default();
    let mut capped = Vec::new();
    for m in &months {
        let r = m.row;
        let days = DAYS_IN_MONTH[m.date.month as usize - 1];
        if frost_days[r] > days {
            capped.push(*m);
        }
        climate.tmp_min.push(tmp_min[r]);
        climate.tmp_max.push(tmp_max[r]);
        climate.tmp_ave.push(tmp_ave.as_ref().map_or((tmp_min[r] + tmp_max[r]) / 2.0, |t| t[r]));
        climate.prcp.push(prcp[r]);
        climate.srad.push(srad[r]);
        climate.frost_days.push(frost_days[r].min(days));
        climate.vpd_day.push(vpd_day.as_ref().map_or_else(|| vpd_from_temperatures(tmp_min[r], tmp_max[r]), |v| v[r]));
        climate.co2.push(co2.as_ref().map_or(DEFAULT_CO2, |c| c[r]));
        climate.d13catm.push(d13catm.as_ref().map_or(DEFAULT_D13CATM, |d| d[r]));
    }
    if let Some(first) = capped.first() {
        warnings.push(format!(
            "{}: frost_days {} exceeds the days of {}; capped at the days of the month (as r3PG){}",
            table.at(first.row, table.column("frost_days")?),
            frost_days[first.row],
            first.date,
            also_in(capped.len())
        ));
    }
    check_ranges(table, &months, &climate, tmp_ave.is_some(), settings, warnings)?;
    Ok(climate)
}

/// A 12-row table is a mean year, January to December in row order, repeated over the simulated
/// years (as r3PG does, whatever its `year` and `month` columns say; we require its `month`
/// column, if any, to read 1 to 12).
fn mean_year_months(
    table: &Table,
    from: YearMonth,
    to: YearMonth,
    warnings: &mut Vec<String>,
) -> Result<Vec<Month>, InputError> {
    let dates = table_dates(table)?;
    if let Some(c) = table.column_index("month") {
        for r in 0..12 {
            let month = table.required_number(r, c)?;
            if month != (r + 1) as f64 {
                return Err(InputError::invalid(
                    table.at(r, c),
                    format!(
                        "month is {month}, but a climate table of exactly 12 rows is read as a mean year, January to \
                         December in row order (as r3PG does), so this row must be month {}",
                        r + 1
                    ),
                ));
            }
        }
    }
    let months: Vec<Month> = (0..=to.index() - from.index())
        .map(|k| {
            let date = from.plus(k);
            Month { date, row: date.month as usize - 1 }
        })
        .collect();
    let simulated: Vec<YearMonth> = months.iter().map(|m| m.date).collect();
    if table.column_index("year").is_some() && dates.map_or(true, |d| d != simulated) {
        warnings.push(format!(
            "{}: the table has exactly 12 rows, so it is read as a mean year and repeated for every simulated \
             month from {from} to {to} (as r3PG does); its year column is ignored",
            table.source
        ));
    }
    Ok(months)
}

/// A table that is not a 12-row mean year is a monthly series with year and month columns; the
/// simulated months are its rows from `from` to `to`, which must appear exactly once each and in
/// order (r3PG checks only that the series reaches both ends).
fn series_months(table: &Table, from: YearMonth, to: YearMonth) -> Result<Vec<Month>, InputError> {
    let Some(dates) = table_dates(table)? else {
        return Err(InputError::invalid(
            Location::table(&table.source),
            format!(
                "the table has {} rows; a climate table that is not a 12-month mean year needs year and month \
                 columns to find the simulated months in",
                table.rows.len()
            ),
        ));
    };
    let (first, last) = match (dates.iter().min(), dates.iter().max()) {
        (Some(&first), Some(&last)) => (first, last),
        _ => return Err(InputError::invalid(Location::table(&table.source), "the climate table has no data row")),
    };
    if from < first || to > last {
        return Err(InputError::invalid(
            Location::table(&table.source),
            format!("the table covers {first} to {last}, but the simulation runs from {from} to {to}"),
        ));
    }
    // A month given twice anywhere in the table is an error, also outside the simulated period
    // (a repeated last row would otherwise add a month past `to`).
    let mut seen = std::collections::HashMap::with_capacity(dates.len());
    for (row, &date) in dates.iter().enumerate() {
        if let Some(earlier) = seen.insert(date, row) {
            return Err(InputError::invalid(
                table.at(row, table.column("month")?),
                format!(
                    "month {date} appears twice, in rows {} and {}",
                    table.rows[earlier].number, table.rows[row].number
                ),
            ));
        }
    }
    let selected: Vec<Month> = dates
        .iter()
        .enumerate()
        .filter(|(_, &d)| from <= d && d <= to)
        .map(|(row, &date)| Month { date, row })
        .collect();
    let month_col = table.column("month")?;
    let n = (to.index() - from.index() + 1) as usize;
    for k in 0..n {
        let expected = from.plus(k as i64);
        let Some(m) = selected.get(k) else {
            let after = match k.checked_sub(1) {
                Some(previous) => {
                    format!(" (the simulated months up to row {} are there)", table.rows[selected[previous].row].number)
                }
                None => String::new(),
            };
            return Err(InputError::invalid(
                Location::table(&table.source),
                format!("month {expected} is missing{after}"),
            ));
        };
        if m.date == expected {
            continue;
        }
        let at = table.at(m.row, month_col);
        let message = if let Some(later) = selected[k..].iter().find(|l| l.date == expected) {
            format!(
                "the months are out of order: {} comes before {} (row {}); the rows must be in calendar order",
                m.date, expected, table.rows[later.row].number
            )
        } else {
            format!("month {expected} is missing (this row holds {})", m.date)
        };
        return Err(InputError::invalid(at, message));
    }
    Ok(selected)
}

/// The calendar month of every row, from the year and month columns (`None` without them).
fn table_dates(table: &Table) -> Result<Option<Vec<YearMonth>>, InputError> {
    let (Some(year_col), Some(month_col)) = (table.column_index("year"), table.column_index("month")) else {
        return Ok(None);
    };
    (0..table.rows.len())
        .map(|r| {
            let year = table.required_number(r, year_col)?;
            let month = table.required_number(r, month_col)?;
            if year.fract() != 0.0 || !(1.0..=9999.0).contains(&year) {
                return Err(InputError::invalid(
                    table.at(r, year_col),
                    format!("year {year} is not a year", year = Num(year)),
                ));
            }
            if !(1..=12).map(f64::from).any(|m| m == month) {
                return Err(InputError::invalid(
                    table.at(r, month_col),
                    format!("month {month} is not a month 1 to 12", month = Num(month)),
                ));
            }
            Ok(YearMonth::new(year as i32, month as u32))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// `""`, or `" (N months in all)"` when a warning concerns several months.
fn also_in(n: usize) -> String {
    if n > 1 {
        format!(" ({n} months in all)")
    } else {
        String::new()
    }
}

/// r3PG's `clim_range` on the simulated months (errors, and warnings for implausible values),
/// plus srad = 0 under the 3-PGmix light model, where the absorbed fraction becomes 0/0.
fn check_ranges(
    table: &Table,
    months: &[Month],
    c: &Climate<f64>,
    tmp_ave_given: bool,
    settings: &Settings,
    warnings: &mut Vec<String>,
) -> Result<(), InputError> {
    // The cell of simulated month `k` in `column` (the row only, for a column r3PG derived).
    let at = |k: usize, column: &str| {
        let row = Location::table(&table.source).row(table.rows[months[k].row].number);
        match table.column_index(column) {
            Some(_) => row.column(column),
            None => row,
        }
    };
    let error = |k: usize, column: &str, message: String| {
        InputError::invalid(at(k, column), format!("{}: {message}", months[k].date))
    };
    let mut warn = |column: &str, values: &[f64], implausible: &dyn Fn(f64) -> bool, range: &str| {
        let hits: Vec<usize> = (0..months.len()).filter(|&k| implausible(values[k])).collect();
        if let Some(&k) = hits.first() {
            warnings.push(format!(
                "{}: {}: {column} {} is outside the plausible range {range}{}",
                at(k, column),
                months[k].date,
                values[k],
                also_in(hits.len())
            ));
        }
    };

    let outside_50 = |t: f64| t.abs() > 50.0;
    warn("tmp_min", &c.tmp_min, &outside_50, "-50 to 50 deg C");
    warn("tmp_max", &c.tmp_max, &outside_50, "-50 to 50 deg C");
    if tmp_ave_given {
        warn("tmp_ave", &c.tmp_ave, &outside_50, "-50 to 50 deg C");
    }
    warn("prcp", &c.prcp, &|x| x > 10000.0, "0 to 10000 mm");
    warn("srad", &c.srad, &|x| x > 100.0, "0 to 100 MJ m-2 d-1");
    warn("vpd_day", &c.vpd_day, &|x| x > 40.0, "0 to 40 mbar");

    let derived = if tmp_ave_given { "" } else { " (tmp_ave = (tmp_min + tmp_max) / 2, so tmp_min is above tmp_max)" };
    for k in 0..months.len() {
        if c.tmp_max[k] < c.tmp_ave[k] {
            return Err(error(
                k,
                "tmp_max",
                format!("tmp_max {} is below tmp_ave {}{derived}", c.tmp_max[k], c.tmp_ave[k]),
            ));
        }
        if c.tmp_ave[k] < c.tmp_min[k] {
            return Err(error(
                k,
                "tmp_ave",
                format!("tmp_ave {} is below tmp_min {}{derived}", c.tmp_ave[k], c.tmp_min[k]),
            ));
        }
        for (column, value, unit) in [
            ("prcp", c.prcp[k], "mm"),
            ("srad", c.srad[k], "MJ m-2 d-1"),
            ("frost_days", c.frost_days[k], "days"),
            ("vpd_day", c.vpd_day[k], "mbar"),
        ] {
            if value < 0.0 {
                return Err(error(k, column, format!("{column} is {value} {unit}; it must be >= 0")));
            }
        }
        if k > 0 && c.srad[k] == 0.0 && settings.light_model == SubModel::Mix {
            return Err(error(
                k,
                "srad",
                "srad is 0: with light_model 2 (3-PGmix) the fraction of light each species absorbs is then 0/0 = NaN"
                    .to_string(),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vpd_is_zero_for_equal_temperatures_and_grows_with_the_range() {
        assert_eq!(vpd_from_temperatures(10.0, 10.0), 0.0);
        assert!(vpd_from_temperatures(0.0, 20.0) > vpd_from_temperatures(5.0, 15.0));
    }
}
