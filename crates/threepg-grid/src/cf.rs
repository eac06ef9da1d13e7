//! CF conventions for the grid's NetCDF files: the calendar months of a time axis
//! (`units = "days since 1900-01-01"` with its `calendar`), and the units of the climate
//! variables checked against the model's, with the conversion named where one is known.

use threepg_core::YearMonth;

/// A CF calendar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Calendar {
    /// `standard`, `gregorian`, `proleptic_gregorian` (taken as proleptic Gregorian).
    Gregorian,
    /// `noleap`, `365_day`.
    NoLeap,
    /// `all_leap`, `366_day`.
    AllLeap,
    /// `360_day`.
    Day360,
}

impl Calendar {
    fn parse(name: Option<&str>) -> Result<Calendar, String> {
        match name.map(|s| s.trim().to_ascii_lowercase()).as_deref() {
            None | Some("standard" | "gregorian" | "proleptic_gregorian" | "") => Ok(Calendar::Gregorian),
            Some("noleap" | "365_day") => Ok(Calendar::NoLeap),
            Some("all_leap" | "366_day") => Ok(Calendar::AllLeap),
            Some("360_day") => Ok(Calendar::Day360),
            Some(other) => Err(format!(
                "calendar `{other}` is not one threepg reads (standard, gregorian, proleptic_gregorian, noleap, \
                 365_day, all_leap, 366_day, 360_day)"
            )),
        }
    }

    fn month_days(self, year: i64, month: u32) -> i64 {
        match self {
            Calendar::Day360 => 30,
            _ => {
                let leap = match self {
                    Calendar::Gregorian => (year % 4 == 0 && year % 100 != 0) || year % 400 == 0,
                    Calendar::AllLeap => true,
                    _ => false,
                };
                match month {
                    2 if leap => 29,
                    2 => 28,
                    4 | 6 | 9 | 11 => 30,
                    _ => 31,
                }
            }
        }
    }

    /// Days from 0000-01-01 to `y-m-d` in this calendar.
    fn days(self, y: i64, m: u32, d: u32) -> i64 {
        match self {
            Calendar::Gregorian => {
                // days_from_civil (H. Hinnant), shifted to 0000-03-01 based eras
                let y = if m <= 2 { y - 1 } else { y };
                let era = y.div_euclid(400);
                let yoe = y - era * 400;
                let mp = (m as i64 + 9) % 12;
                let doy = (153 * mp + 2) / 5 + d as i64 - 1;
                era * 146_097 + yoe * 365 + yoe / 4 - yoe / 100 + doy
            }
            Calendar::Day360 => y * 360 + (m as i64 - 1) * 30 + d as i64 - 1,
            _ => {
                let per_year = if self == Calendar::AllLeap { 366 } else { 365 };
                y * per_year + (1..m).map(|k| self.month_days(y, k)).sum::<i64>() + d as i64 - 1
            }
        }
    }

    /// The calendar month of day `n` (as [`Calendar::days`] counts).
    fn month_of(self, n: i64) -> YearMonth {
        match self {
            Calendar::Gregorian => {
                let era = n.div_euclid(146_097);
                let doe = n - era * 146_097;
                let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
                let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
                let mp = (5 * doy + 2) / 153;
                let m = if mp < 10 { mp + 3 } else { mp - 9 };
                let y = yoe + era * 400 + i64::from(m <= 2);
                YearMonth::new(y as i32, m as u32)
            }
            Calendar::Day360 => YearMonth::new(n.div_euclid(360) as i32, (n.rem_euclid(360) / 30 + 1) as u32),
            _ => {
                let per_year = if self == Calendar::AllLeap { 366 } else { 365 };
                let (y, mut rest) = (n.div_euclid(per_year), n.rem_euclid(per_year));
                let mut m = 1;
                while rest >= self.month_days(y, m) {
                    rest -= self.month_days(y, m);
                    m += 1;
                }
                YearMonth::new(y as i32, m)
            }
        }
    }
}

/// The calendar month of every value of a CF time axis with `units` (`days|hours|minutes|
/// seconds since YYYY-MM-DD[ HH:MM:SS]`) and `calendar`.
pub fn months(values: &[f64], units: &str, calendar: Option<&str>) -> Result<Vec<YearMonth>, String> {
    let calendar = Calendar::parse(calendar)?;
    let bad =
        || format!("time units `{units}` are not `days since YYYY-MM-DD` (or hours, minutes, seconds since a date)");
    let (unit, origin) = units.split_once(" since ").ok_or_else(bad)?;
    let per_day = match unit.trim().to_ascii_lowercase().as_str() {
        "days" | "day" | "d" => 1.0,
        "hours" | "hour" | "h" => 24.0,
        "minutes" | "minute" | "min" => 1440.0,
        "seconds" | "second" | "s" => 86_400.0,
        _ => return Err(bad()),
    };
    let origin = origin.trim();
    let date = origin.split([' ', 'T']).next().unwrap_or("");
    let parts: Vec<&str> = date.split('-').collect();
    let [y, m, d] = parts.as_slice() else { return Err(bad()) };
    let (y, m, d) = (
        y.parse::<i64>().map_err(|_| bad())?,
        m.parse::<u32>().map_err(|_| bad())?,
        d.parse::<u32>().map_err(|_| bad())?,
    );
    if !(1..=12).contains(&m) || d < 1 || i64::from(d) > calendar.month_days(y, m) {
        return Err(bad());
    }
    let clock = origin[date.len()..].trim_start_matches(['T', ' ']).trim();
    let offset_days = if clock.is_empty() {
        0.0
    } else {
        let hms: Vec<f64> = clock
            .trim_end_matches('Z')
            .split(':')
            .map(|p| p.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        (hms.first().unwrap_or(&0.0) * 3600.0 + hms.get(1).unwrap_or(&0.0) * 60.0 + hms.get(2).unwrap_or(&0.0))
            / 86_400.0
    };
    let start = calendar.days(y, m, d);
    values
        .iter()
        .map(|&v| {
            if !v.is_finite() {
                return Err(format!("a time value is {v}"));
            }
            Ok(calendar.month_of(start + (v / per_day + offset_days).floor() as i64))
        })
        .collect()
}

/// Normalised units: lower case, no spaces, `^` or `**`.
fn normal(units: &str) -> String {
    units.to_lowercase().replace("**", "").replace(['^', ' ', '·', '.'], "")
}

/// Spellings of units that the model does not take, and how to convert from them.
type Conversion = (&'static [&'static str], &'static str);

/// Checks that `units` are the model's units of climate variable `name`. `Err` says what the
/// model needs and, where the units are known, how to convert.
pub fn check_units(name: &str, units: &str) -> Result<(), String> {
    let u = normal(units);
    let (model, accepted, known): (&str, &[&str], &[Conversion]) = match name {
        "tmp_min" | "tmp_max" | "tmp_ave" => (
            "°C",
            &["degc", "°c", "deg_c", "degree_c", "degrees_c", "degreec", "degreesc", "celsius", "c"],
            &[(&["k", "kelvin", "degk", "deg_k", "degrees_k"], "subtract 273.15")],
        ),
        "prcp" => (
            "mm month-1",
            &["mm", "mm/month", "mmmonth-1", "mm/mon", "mmmon-1", "kgm-2", "kg/m2", "mmpermonth"],
            &[
                (&["kgm-2s-1", "kg/m2/s", "mm/s", "mms-1"], "multiply by the seconds of each month (86400 × its days)"),
                (
                    &["mm/day", "mm/d", "mmd-1", "mmday-1", "kgm-2d-1", "kg/m2/day"],
                    "multiply by the days of each month",
                ),
                (&["m", "m/month", "mmonth-1"], "multiply by 1000"),
            ],
        ),
        "srad" => (
            "MJ m-2 d-1",
            &["mjm-2d-1", "mj/m2/d", "mj/m2/day", "mjm-2day-1", "mjm-2"],
            &[
                (&["wm-2", "w/m2"], "multiply by 0.0864 (the MJ of one W m-2 over a day)"),
                (&["jm-2d-1", "j/m2/day", "j/m2/d"], "divide by 1e6"),
                (&["kjm-2d-1", "kj/m2/day", "kj/m2/d"], "divide by 1000"),
            ],
        ),
        "frost_days" => ("days month-1", &["days", "day", "d", "1", "days/month", "daymonth-1", "daysmonth-1"], &[]),
        "vpd_day" => {
            ("mbar", &["mbar", "hpa", "millibar", "mb"], &[(&["kpa"], "multiply by 10"), (&["pa"], "divide by 100")])
        }
        "co2" => ("ppm", &["ppm", "ppmv", "1e-6", "umol/mol", "µmol/mol", "μmol/mol", "umolmol-1"], &[]),
        "d13catm" => ("per mil", &["permil", "per_mil", "‰", "permille", "1e-3"], &[]),
        _ => return Ok(()),
    };
    if accepted.contains(&u.as_str()) {
        return Ok(());
    }
    for (spellings, how) in known {
        if spellings.contains(&u.as_str()) {
            return Err(format!("`{name}` is in {units}, but the model needs {model}: {how}"));
        }
    }
    Err(format!("`{name}` has units `{units}`, which are not the model's {model}; convert the variable"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_axes_in_every_calendar() {
        let ym = |y, m| YearMonth::new(y, m);
        // mid-month days since 1900-01-01, standard calendar
        let m = months(&[14.5, 45.0, 73.5], "days since 1900-01-01 00:00:00", Some("standard")).unwrap();
        assert_eq!(m, [ym(1900, 1), ym(1900, 2), ym(1900, 3)]);
        // hours, and a leap day
        let m = months(&[59.0 * 24.0, 60.0 * 24.0], "hours since 2000-01-01", None).unwrap();
        assert_eq!(m, [ym(2000, 2), ym(2000, 3)]);
        let m = months(&[59.0, 365.0], "days since 2000-01-01", Some("noleap")).unwrap();
        assert_eq!(m, [ym(2000, 3), ym(2001, 1)]);
        let m = months(&[29.0, 30.0, 359.0, 360.0], "days since 1950-01-01", Some("360_day")).unwrap();
        assert_eq!(m, [ym(1950, 1), ym(1950, 2), ym(1950, 12), ym(1951, 1)]);
        let m = months(&[59.0], "days since 2001-01-01", Some("all_leap")).unwrap();
        assert_eq!(m, [ym(2001, 2)]);
        // before the origin, and a clock time in the origin
        let m = months(&[-1.0, 0.6], "days since 2000-01-01T12:00:00Z", None).unwrap();
        assert_eq!(m, [ym(1999, 12), ym(2000, 1)]);
        assert!(months(&[0.0], "months since 2000-01", None).unwrap_err().contains("days since"));
        assert!(months(&[0.0], "days since 2000-01-01", Some("julian")).unwrap_err().contains("calendar `julian`"));
        // the Gregorian day count agrees with the core's month ends
        for (y, mo) in [(1970, 1), (1999, 12), (2000, 2), (2100, 2), (1601, 7)] {
            let end = YearMonth::new(y, mo).end_days();
            assert_eq!(months(&[end as f64], "days since 1970-01-01", None).unwrap(), [ym(y, mo)]);
            assert_eq!(months(&[end as f64 + 1.0], "days since 1970-01-01", None).unwrap(), [ym(y, mo).plus(1)]);
        }
    }

    #[test]
    fn units_are_the_models_or_named_with_their_conversion() {
        assert!(check_units("tmp_min", "degC").is_ok());
        assert!(check_units("tmp_max", "degrees_C").is_ok());
        assert!(check_units("prcp", "mm month-1").is_ok());
        assert!(check_units("srad", "MJ m-2 d-1").is_ok());
        assert!(check_units("srad", "MJ m^-2 day^-1").is_ok());
        let e = check_units("tmp_min", "K").unwrap_err();
        assert!(e.contains("`tmp_min` is in K, but the model needs °C: subtract 273.15"), "{e}");
        let e = check_units("prcp", "kg m-2 s-1").unwrap_err();
        assert!(e.contains("multiply by the seconds of each month"), "{e}");
        let e = check_units("srad", "W m-2").unwrap_err();
        assert!(e.contains("multiply by 0.0864"), "{e}");
        let e = check_units("prcp", "inches").unwrap_err();
        assert!(e.contains("units `inches`, which are not the model's mm month-1"), "{e}");
        assert!(check_units("vpd_day", "kPa").unwrap_err().contains("multiply by 10"));
    }
}
