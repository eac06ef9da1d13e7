//! Writing model output: r3PG's long data-frame layout, to a file (written to a temporary file
//! beside it and renamed, so that a failure never leaves a half-written file) or to stdout.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use threepg_core::{FullOutput, Var, YearMonth};

/// Last day of a month, as r3PG's data-frame `date` column (`YYYY-MM-DD`).
pub fn month_end(d: YearMonth) -> String {
    let leap = (d.year % 4 == 0 && d.year % 100 != 0) || d.year % 400 == 0;
    let day = match d.month {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    };
    format!("{:04}-{:02}-{:02}", d.year, d.month, day)
}

/// A number as R writes it in full precision: shortest round-trip decimal, `Inf`, `-Inf`, `NaN`.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "Inf".into() } else { "-Inf".into() }
    } else {
        // Rust's debug format is the shortest round-trip decimal, with an exponent for very
        // small or large numbers; R writes integers without ".0"
        let s = format!("{x:?}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// r3PG's long table `date,species,group,variable,value`, one row per month, species and
/// variable, ordered by month; masked cells (cohort not planted yet or without trees) are left
/// out, as r3PG drops its NA rows.
pub fn write_long(w: &mut dyn Write, out: &FullOutput, species: &[&str]) -> io::Result<()> {
    writeln!(w, "date,species,group,variable,value")?;
    let species: Vec<String> = species.iter().map(|s| csv_field(s)).collect();
    for m in 0..out.n_months() {
        let date = month_end(out.dates[m]);
        for (s, name) in species.iter().enumerate() {
            for &v in Var::ALL {
                if let Some(x) = out.get(m, s, v) {
                    let info = v.info();
                    writeln!(w, "{date},{name},{},{},{}", info.group, info.name, number(x))?;
                }
            }
        }
    }
    Ok(())
}

/// Runs `write` into `path` (atomically: temporary file, then rename) or into stdout.
pub fn write_to(path: Option<&Path>, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), String> {
    match path {
        None => {
            let stdout = io::stdout();
            let mut w = BufWriter::new(stdout.lock());
            write(&mut w).and_then(|_| w.flush()).map_err(|e| format!("writing to standard output: {e}"))
        }
        Some(path) => {
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
            let tmp = dir.join(format!(".{}.tmp", path.file_name().and_then(|n| n.to_str()).unwrap_or("threepg-output")));
            let result = (|| {
                let mut w = BufWriter::new(fs::File::create(&tmp)?);
                write(&mut w)?;
                w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
                fs::rename(&tmp, path)
            })();
            result.map_err(|e| {
                let _ = fs::remove_file(&tmp);
                format!("writing {}: {e}", path.display())
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_and_numbers_as_r_writes_them() {
        assert_eq!(month_end(YearMonth::new(2004, 2)), "2004-02-29");
        assert_eq!(month_end(YearMonth::new(1900, 2)), "1900-02-28");
        assert_eq!(month_end(YearMonth::new(2001, 11)), "2001-11-30");
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(f64::NEG_INFINITY), "-Inf");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(150.0), "150");
        assert_eq!(number(-0.25), "-0.25");
    }
}
