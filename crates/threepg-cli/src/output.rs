//! Writing model output: r3PG's long data-frame layout, a wide table (one row per month and
//! species, one column per variable) or Parquet (long layout), to a file (written to a
//! temporary file beside it and renamed, so that a failure never leaves a half-written file) or
//! to stdout.

use crate::select::Selection;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::sync::Arc;
use threepg_core::{FullOutput, YearMonth};

/// Output table layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// `date,species,group,variable,value` (r3PG's `df_out = TRUE`).
    Long,
    /// `date,species,<variable>...`: one row per month and species.
    Wide,
    /// The long layout as an Apache Parquet file.
    Parquet,
}

impl Format {
    /// The format a file name implies (`.parquet` → Parquet), else `Long`.
    pub fn from_path(path: Option<&Path>) -> Format {
        match path.and_then(|p| p.extension()).and_then(|e| e.to_str()) {
            Some("parquet") => Format::Parquet,
            _ => Format::Long,
        }
    }
}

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

/// One kept cell of the long layout.
struct Cell<'a> {
    date: &'a str,
    species: &'a str,
    group: &'static str,
    variable: &'static str,
    value: f64,
}

/// Calls `f` for every kept (month, species, variable) cell in order; masked cells (cohort not
/// planted yet or without trees) are left out, as r3PG drops its NA rows.
fn for_each_cell(out: &FullOutput, species: &[&str], sel: &Selection, mut f: impl FnMut(Cell) -> io::Result<()>) -> io::Result<()> {
    for m in 0..out.n_months() {
        if !sel.keeps_month(m, out.dates[m]) {
            continue;
        }
        let date = month_end(out.dates[m]);
        for (s, name) in species.iter().enumerate() {
            for &v in &sel.variables {
                if let Some(value) = out.get(m, s, v) {
                    let info = v.info();
                    f(Cell { date: &date, species: name, group: info.group, variable: info.name, value })?;
                }
            }
        }
    }
    Ok(())
}

/// r3PG's long table `date,species,group,variable,value`.
pub fn write_long(w: &mut dyn Write, out: &FullOutput, species: &[&str], sel: &Selection) -> io::Result<()> {
    writeln!(w, "date,species,group,variable,value")?;
    for_each_cell(out, species, sel, |c| {
        writeln!(w, "{},{},{},{},{}", c.date, csv_field(c.species), c.group, c.variable, number(c.value))
    })
}

/// The wide table: `date,species` and one column per chosen variable.
pub fn write_wide(w: &mut dyn Write, out: &FullOutput, species: &[&str], sel: &Selection) -> io::Result<()> {
    write!(w, "date,species")?;
    for v in &sel.variables {
        write!(w, ",{}", v.name())?;
    }
    writeln!(w)?;
    for m in 0..out.n_months() {
        if !sel.keeps_month(m, out.dates[m]) {
            continue;
        }
        let date = month_end(out.dates[m]);
        for (s, name) in species.iter().enumerate() {
            if out.get(m, s, threepg_core::Var::stems_n).is_none() {
                continue; // masked cohort-month
            }
            write!(w, "{date},{}", csv_field(name))?;
            for &v in &sel.variables {
                write!(w, ",{}", out.get(m, s, v).map(number).unwrap_or_default())?;
            }
            writeln!(w)?;
        }
    }
    Ok(())
}

/// The long layout as Parquet: columns date, species, group, variable (UTF-8) and value
/// (double).
pub fn write_parquet(w: &mut dyn Write, out: &FullOutput, species: &[&str], sel: &Selection) -> io::Result<()> {
    let schema = Arc::new(
        parse_message_type(
            "message threepg_output {
                REQUIRED BYTE_ARRAY date (UTF8);
                REQUIRED BYTE_ARRAY species (UTF8);
                REQUIRED BYTE_ARRAY group (UTF8);
                REQUIRED BYTE_ARRAY variable (UTF8);
                REQUIRED DOUBLE value;
            }",
        )
        .map_err(io::Error::other)?,
    );
    let mut cols: [Vec<ByteArray>; 4] = Default::default();
    let mut values = Vec::new();
    for_each_cell(out, species, sel, |c| {
        for (col, s) in cols.iter_mut().zip([c.date, c.species, c.group, c.variable]) {
            col.push(ByteArray::from(s));
        }
        values.push(c.value);
        Ok(())
    })?;
    let props = Arc::new(WriterProperties::builder().build());
    let mut buffer = Vec::new();
    let mut writer = SerializedFileWriter::new(&mut buffer, schema, props).map_err(io::Error::other)?;
    let mut group = writer.next_row_group().map_err(io::Error::other)?;
    let mut text = cols.iter();
    while let Some(mut col) = group.next_column().map_err(io::Error::other)? {
        match text.next() {
            Some(strings) => col.typed::<ByteArrayType>().write_batch(strings, None, None),
            None => col.typed::<DoubleType>().write_batch(&values, None, None),
        }
        .map_err(io::Error::other)?;
        col.close().map_err(io::Error::other)?;
    }
    group.close().map_err(io::Error::other)?;
    writer.close().map_err(io::Error::other)?;
    w.write_all(&buffer)
}

/// Writes `out` in `format`.
pub fn write(format: Format, w: &mut dyn Write, out: &FullOutput, species: &[&str], sel: &Selection) -> io::Result<()> {
    match format {
        Format::Long => write_long(w, out, species, sel),
        Format::Wide => write_wide(w, out, species, sel),
        Format::Parquet => write_parquet(w, out, species, sel),
    }
}

/// Runs `write` into `path` (atomically: temporary file, then rename) or into stdout.
/// The folder `path` will be written into (the working folder for a bare file name).
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Fails unless the folder of `path` exists: checked before long work, so that a batch is not
/// computed only to be thrown away.
pub fn check_folder(path: Option<&Path>) -> Result<(), String> {
    match path {
        Some(path) if !folder_of(path).is_dir() => {
            Err(format!("writing {}: the folder {} does not exist", path.display(), folder_of(path).display()))
        }
        _ => Ok(()),
    }
}

pub fn write_to(path: Option<&Path>, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), String> {
    match path {
        None => {
            let stdout = io::stdout();
            let mut w = BufWriter::new(stdout.lock());
            write(&mut w).and_then(|_| w.flush()).map_err(|e| format!("writing to standard output: {e}"))
        }
        Some(path) => {
            let tmp = folder_of(path).join(format!(".{}.tmp", path.file_name().and_then(|n| n.to_str()).unwrap_or("threepg-output")));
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
