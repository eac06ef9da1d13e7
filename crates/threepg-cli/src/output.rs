//! Writing model output: r3PG's long data-frame layout, a wide table (one row per month and
//! species, one column per variable) or Parquet (long layout). Where it goes (a file, written
//! as a transaction, or standard output) is `files`' job.

use crate::select::Selection;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::io::{self, Write};
use std::path::Path;
use std::sync::Arc;
use threepg_core::{FullOutput, RunOptions, YearMonth};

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
    /// The format of the table written to `path` (standard output when `None`): `chosen`, or
    /// the one the file name implies (`.parquet` → Parquet, else `Long`). A chosen format that
    /// the name contradicts (`--format wide -o x.parquet`, `--format parquet -o x.csv`) and
    /// Parquet on standard output are errors: one format is never written under another's name.
    pub fn for_path(chosen: Option<Format>, path: Option<&Path>) -> Result<Format, String> {
        let ext = path.and_then(|p| p.extension()).and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let implied = match ext.as_deref() {
            Some("parquet") => Some(Format::Parquet),
            Some("csv" | "txt" | "tsv") => Some(Format::Long),
            _ => None,
        };
        let format = chosen.or(implied).unwrap_or(Format::Long);
        let text = |f: Format| f != Format::Parquet;
        if let (Some(implied), Some(p)) = (implied, path) {
            if text(format) != text(implied) {
                return Err(format!(
                    "--format {}: {} is named as a {} file; give the file a matching extension or drop --format",
                    format.name(),
                    p.display(),
                    if text(implied) { "text (CSV)" } else { "Parquet" }
                ));
            }
        }
        if format == Format::Parquet && path.is_none() {
            return Err("--format parquet needs --output FILE (Parquet is binary)".into());
        }
        Ok(format)
    }

    fn name(self) -> &'static str {
        match self {
            Format::Long => "long",
            Format::Wide => "wide",
            Format::Parquet => "parquet",
        }
    }
}

/// Last day of a month, as r3PG's data-frame `date` column (`YYYY-MM-DD`).
pub fn month_end(d: YearMonth) -> String {
    d.end_date()
}

/// A number as R writes it in full precision: shortest round-trip decimal, `Inf`, `-Inf`, `NaN`.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "Inf".into()
        } else {
            "-Inf".into()
        }
    } else {
        // Rust's debug format is the shortest round-trip decimal, with an exponent for very
        // small or large numbers; R writes integers without ".0"
        let s = format!("{x:?}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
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
fn for_each_cell(
    out: &FullOutput,
    species: &[&str],
    sel: &Selection,
    mut f: impl FnMut(Cell) -> io::Result<()>,
) -> io::Result<()> {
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

/// Rows per Parquet row group: a group is written out when it fills, so memory stays bounded
/// (a few tens of MB) whatever the length of the table.
const ROW_GROUP: usize = 1 << 17;

/// The metadata of outputs that describe how the model ran: `threepg_corrections` (the names
/// of the corrections, `D1,D7`) where any correction of r3PG's behaviours is on; nothing for
/// r3PG's own model.
pub fn run_metadata(options: &RunOptions) -> Vec<(&'static str, String)> {
    if options.corrections.is_empty() {
        Vec::new()
    } else {
        vec![("threepg_corrections", options.corrections.to_string())]
    }
}

/// A Parquet table of text columns and one double column, written row group by row group.
pub struct ParquetTable<W: Write + Send> {
    writer: SerializedFileWriter<W>,
    text: Vec<Vec<ByteArray>>,
    values: Vec<f64>,
}

impl<W: Write + Send> ParquetTable<W> {
    /// A table with the UTF-8 columns `text` and the double column `value` (all required), and
    /// the file's key-value metadata `metadata` (see [`run_metadata`]).
    pub fn new(w: W, text: &[&str], value: &str, metadata: &[(&str, String)]) -> io::Result<Self> {
        let fields: String = text.iter().map(|c| format!("REQUIRED BYTE_ARRAY {c} (UTF8); ")).collect();
        let schema = parse_message_type(&format!("message threepg_output {{ {fields}REQUIRED DOUBLE {value}; }}"))
            .map_err(io::Error::other)?;
        let metadata: Vec<KeyValue> = metadata.iter().map(|(k, v)| KeyValue::new(k.to_string(), v.clone())).collect();
        let props = Arc::new(
            WriterProperties::builder().set_key_value_metadata((!metadata.is_empty()).then_some(metadata)).build(),
        );
        let writer = SerializedFileWriter::new(w, Arc::new(schema), props).map_err(io::Error::other)?;
        Ok(Self { writer, text: vec![Vec::new(); text.len()], values: Vec::new() })
    }

    /// Appends one row.
    pub fn push(&mut self, text: &[&str], value: f64) -> io::Result<()> {
        for (col, s) in self.text.iter_mut().zip(text) {
            col.push(ByteArray::from(*s));
        }
        self.values.push(value);
        if self.values.len() >= ROW_GROUP {
            self.flush_group()?;
        }
        Ok(())
    }

    fn flush_group(&mut self) -> io::Result<()> {
        let mut group = self.writer.next_row_group().map_err(io::Error::other)?;
        let mut text = self.text.iter();
        while let Some(mut col) = group.next_column().map_err(io::Error::other)? {
            match text.next() {
                Some(strings) => col.typed::<ByteArrayType>().write_batch(strings, None, None),
                None => col.typed::<DoubleType>().write_batch(&self.values, None, None),
            }
            .map_err(io::Error::other)?;
            col.close().map_err(io::Error::other)?;
        }
        group.close().map_err(io::Error::other)?;
        self.text.iter_mut().for_each(Vec::clear);
        self.values.clear();
        Ok(())
    }

    /// Writes the last row group and the footer.
    pub fn finish(mut self) -> io::Result<()> {
        if !self.values.is_empty() {
            self.flush_group()?;
        }
        self.writer.close().map_err(io::Error::other)?;
        Ok(())
    }
}

/// The long layout as Parquet: columns date, species, group, variable (UTF-8) and value
/// (double), written row group by row group, with the file metadata `metadata`.
pub fn write_parquet<W: Write + Send>(
    w: W,
    out: &FullOutput,
    species: &[&str],
    sel: &Selection,
    metadata: &[(&str, String)],
) -> io::Result<()> {
    let mut table = ParquetTable::new(w, &["date", "species", "group", "variable"], "value", metadata)?;
    for_each_cell(out, species, sel, |c| table.push(&[c.date, c.species, c.group, c.variable], c.value))?;
    table.finish()
}

/// Writes `out` as a text table (`Long` or `Wide`).
pub fn write_text(
    format: Format,
    w: &mut dyn Write,
    out: &FullOutput,
    species: &[&str],
    sel: &Selection,
) -> io::Result<()> {
    match format {
        Format::Long | Format::Parquet => write_long(w, out, species, sel),
        Format::Wide => write_wide(w, out, species, sel),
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
