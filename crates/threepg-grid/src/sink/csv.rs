//! The statistics as a CSV table by cell: one row per cell with data, output variable,
//! species and month: `cell[,x,y],species,variable,date,n,<statistics>[,draw_<id>...]`.
//! Cells without data have no rows. Numbers are shortest round-trip decimals (R reads them
//! back exactly).

use super::{GridSink, OutputLayout};
use crate::{CellStats, GridError};
use std::io::Write;
use threepg_io::Num;

/// A CSV table by cell written to `W`.
pub struct CsvSink<W: Write> {
    out: W,
    layout: Option<OutputLayout>,
}

impl<W: Write> CsvSink<W> {
    /// A sink writing to `out`.
    pub fn new(out: W) -> Self {
        CsvSink { out, layout: None }
    }

    /// The writer back (after [`GridSink::finish`]).
    pub fn into_inner(self) -> W {
        self.out
    }
}

fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn io(e: std::io::Error) -> GridError {
    GridError::Output(e.to_string())
}

impl<W: Write> GridSink for CsvSink<W> {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        let mut header = String::from("cell");
        if layout.grid.has_coordinates() {
            header.push_str(",x,y");
        }
        header.push_str(",species,variable,date,n");
        for s in &layout.stats {
            header.push(',');
            header.push_str(s);
        }
        for d in &layout.draws {
            header.push_str(&format!(",{}", field(&format!("draw_{d}"))));
        }
        writeln!(self.out, "{header}").map_err(io)?;
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("write before begin".into()))?;
        let out = &mut self.out;
        let mut line = String::new();
        super::for_each_row(layout, first, cells, |row| {
            line.clear();
            line.push_str(&field(&row.cell));
            if let Some((x, y)) = row.xy {
                line.push_str(&format!(",{},{}", Num(x), Num(y)));
            }
            line.push_str(&format!(",{},{},{},{}", field(row.species), row.variable, row.date, row.n));
            for x in row.stats.iter().chain(row.draws) {
                line.push_str(&format!(",{}", Num(*x)));
            }
            writeln!(out, "{line}").map_err(io)
        })
    }

    fn finish(&mut self) -> Result<(), GridError> {
        self.out.flush().map_err(io)
    }
}

/// Joins tables by cell of `threepg grid --cells` runs (`(name, text)`, in the order of their
/// slices): the same header, each row once (a cell, species, variable and date in two parts is
/// an error naming both), the rows one part after the other.
pub fn merge(parts: &[(String, String)]) -> Result<String, GridError> {
    let Some((first_name, first)) = parts.first() else {
        return Err(GridError::Input("no tables to merge".into()));
    };
    let header = first.lines().next().unwrap_or_default();
    if !header.starts_with("cell,") {
        return Err(GridError::Input(format!("{first_name}: not a table of `threepg grid` (its header: `{header}`)")));
    }
    let key_columns = header.split(',').position(|c| c == "date").map_or(0, |d| d + 1);
    let mut seen: std::collections::HashMap<String, &str> = std::collections::HashMap::new();
    let mut out = format!("{header}\n");
    for (name, text) in parts {
        let mut lines = text.lines();
        if lines.next() != Some(header) {
            return Err(GridError::Input(format!(
                "{name}: its header differs from {first_name}'s: the tables are not slices of one grid run"
            )));
        }
        for line in lines.filter(|l| !l.is_empty()) {
            let key: String = line.splitn(key_columns + 1, ',').take(key_columns).collect::<Vec<_>>().join(",");
            if let Some(other) = seen.insert(key.clone(), name) {
                return Err(GridError::Input(format!(
                    "the row of `{key}` is in {other} and in {name}: the slices overlap"
                )));
            }
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}
