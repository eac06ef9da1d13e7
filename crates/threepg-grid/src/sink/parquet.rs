//! The statistics as a Parquet table by cell, with the columns of [`super::csv`]: `cell`,
//! `species`, `variable` and `date` (UTF-8), `x` and `y` where the grid has coordinates, `n`
//! (INT64), the statistics and the draws (DOUBLE), one row group per block, and the run's
//! metadata as the file's key-value metadata.

use super::{GridSink, OutputLayout};
use crate::{CellStats, GridError};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::io::Write;
use std::sync::Arc;

/// A Parquet table by cell written to `W`.
pub struct ParquetSink<W: Write + Send> {
    out: Option<W>,
    writer: Option<SerializedFileWriter<W>>,
    layout: Option<OutputLayout>,
}

impl<W: Write + Send> ParquetSink<W> {
    /// A sink writing to `out`.
    pub fn new(out: W) -> Self {
        ParquetSink { out: Some(out), writer: None, layout: None }
    }
}

fn error(e: impl std::fmt::Display) -> GridError {
    GridError::Output(format!("Parquet: {e}"))
}

/// A column name Parquet's schema parser takes (`q2.5` → `q2_5`, `draw_0.1` → `draw_0_1`).
fn column(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

impl<W: Write + Send> GridSink for ParquetSink<W> {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        let mut fields = String::from("REQUIRED BYTE_ARRAY cell (UTF8); ");
        if layout.grid.has_coordinates() {
            fields.push_str("REQUIRED DOUBLE x; REQUIRED DOUBLE y; ");
        }
        fields.push_str(
            "REQUIRED BYTE_ARRAY species (UTF8); REQUIRED BYTE_ARRAY variable (UTF8); REQUIRED BYTE_ARRAY date (UTF8); \
             REQUIRED INT64 n; ",
        );
        let names = layout.stats.iter().cloned().chain(layout.draws.iter().map(|d| format!("draw_{d}")));
        for s in names {
            fields.push_str(&format!("REQUIRED DOUBLE {}; ", column(&s)));
        }
        let schema = parse_message_type(&format!("message threepg_grid {{ {fields}}}")).map_err(error)?;
        let metadata: Vec<KeyValue> =
            layout.metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
        let props = Arc::new(WriterProperties::builder().set_key_value_metadata(Some(metadata)).build());
        let out = self.out.take().ok_or_else(|| error("begin called twice"))?;
        self.writer = Some(SerializedFileWriter::new(out, Arc::new(schema), props).map_err(error)?);
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let (Some(writer), Some(layout)) = (self.writer.as_mut(), self.layout.as_ref()) else {
            return Err(error("write before begin"));
        };
        let coords = layout.grid.has_coordinates();
        let (mut text, mut xy, mut n) = (vec![Vec::new(); 4], vec![Vec::new(); 2], Vec::new());
        let mut numbers: Vec<Vec<f64>> = vec![Vec::new(); layout.stats.len() + layout.draws.len()];
        super::for_each_row(layout, first, cells, |row| -> Result<(), GridError> {
            text[0].push(ByteArray::from(row.cell.as_str()));
            if let Some((x, y)) = row.xy {
                xy[0].push(x);
                xy[1].push(y);
            }
            text[1].push(ByteArray::from(row.species));
            text[2].push(ByteArray::from(row.variable));
            text[3].push(ByteArray::from(row.date.as_str()));
            n.push(row.n as i64);
            for (col, v) in numbers.iter_mut().zip(row.stats.iter().chain(row.draws)) {
                col.push(*v);
            }
            Ok(())
        })?;
        if n.is_empty() {
            return Ok(());
        }
        let mut group = writer.next_row_group().map_err(error)?;
        let mut k = 0;
        while let Some(mut col) = group.next_column().map_err(error)? {
            // the schema's order: cell, [x, y,] species, variable, date, n, numbers
            let written = match (k, coords) {
                (0, _) => col.typed::<ByteArrayType>().write_batch(&text[0], None, None),
                (1 | 2, true) => col.typed::<DoubleType>().write_batch(&xy[k - 1], None, None),
                (j, c) => {
                    let j = if c { j - 2 } else { j };
                    match j {
                        1..=3 => col.typed::<ByteArrayType>().write_batch(&text[j], None, None),
                        4 => col.typed::<Int64Type>().write_batch(&n, None, None),
                        _ => col.typed::<DoubleType>().write_batch(&numbers[j - 5], None, None),
                    }
                }
            };
            written.map_err(error)?;
            col.close().map_err(error)?;
            k += 1;
        }
        group.close().map_err(error)?;
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        if let Some(w) = self.writer.take() {
            w.close().map_err(error)?;
        }
        Ok(())
    }
}
