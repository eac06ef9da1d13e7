//! Parquet tables by cell: the output reads back with the values of the CSV table, and cell
//! and climate tables given as Parquet run as the same tables given as CSV.

use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::path::Path;
use std::sync::Arc;
use threepg_batch::{BatchOptions, Month};
use threepg_core::Var;
use threepg_grid::sink::csv::CsvSink;
use threepg_grid::sink::parquet::ParquetSink;
use threepg_grid::sink::Tee;
use threepg_grid::source::tables::{read_table, TableGrid};
use threepg_grid::synthetic::{self, Synthetic};
use threepg_grid::{DrawSet, GridOptions, GridSink, Request};
use threepg_io::{Cell, Num};

fn request() -> Request {
    Request {
        variables: vec![Var::biom_stem, Var::dbh],
        months: vec![Month::Last],
        quantiles: vec![0.025, 0.5, 0.975],
        moments: true,
        every_draw: true,
    }
}

fn text(c: &Cell) -> String {
    match c {
        Cell::Empty => String::new(),
        Cell::Number(x) => Num(*x).to_string(),
        Cell::Text(t) => t.clone(),
    }
}

#[test]
fn the_parquet_table_holds_the_csv_tables_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.parquet");
    let mut csv = CsvSink::new(Vec::new());
    let mut pq = ParquetSink::new(std::fs::File::create(&path).unwrap());
    let options =
        GridOptions { batch: BatchOptions { threads: 2, ..Default::default() }, block: 40, ..Default::default() };
    threepg_grid::run(
        &mut Synthetic::swiss(16),
        &synthetic::stand(),
        &synthetic::draws(4),
        &request(),
        &options,
        &mut Tee(vec![&mut csv as &mut dyn GridSink, &mut pq]),
    )
    .unwrap();
    let csv = String::from_utf8(csv.into_inner()).unwrap();
    let table = read_table(&path).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let renamed: Vec<String> = header.iter().map(|h| h.replace('.', "_")).collect();
    assert_eq!(table.headers, renamed);
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(table.rows.len(), rows.len());
    for (row, line) in table.rows.iter().zip(rows) {
        let cells: Vec<String> = row.cells.iter().map(text).collect();
        assert_eq!(cells.join(","), line);
    }
}

/// Writes a table as Parquet: `cell` as UTF-8, every other column as optional doubles (NaN:
/// missing).
fn write_parquet(path: &Path, csv: &str) {
    let mut lines = csv.lines();
    let headers: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let fields: String =
        headers
            .iter()
            .map(|h| {
                if *h == "cell" {
                    format!("REQUIRED BYTE_ARRAY {h} (UTF8); ")
                } else {
                    format!("OPTIONAL DOUBLE {h}; ")
                }
            })
            .collect();
    let schema = Arc::new(parse_message_type(&format!("message t {{ {fields}}}")).unwrap());
    let mut w = SerializedFileWriter::new(
        std::fs::File::create(path).unwrap(),
        schema,
        Arc::new(WriterProperties::builder().build()),
    )
    .unwrap();
    let mut group = w.next_row_group().unwrap();
    let mut c = 0;
    while let Some(mut col) = group.next_column().unwrap() {
        if headers[c] == "cell" {
            let v: Vec<ByteArray> = rows.iter().map(|r| ByteArray::from(r[c])).collect();
            col.typed::<ByteArrayType>().write_batch(&v, None, None).unwrap();
        } else {
            let present: Vec<i16> = rows.iter().map(|r| i16::from(!r[c].is_empty())).collect();
            let v: Vec<f64> = rows.iter().filter(|r| !r[c].is_empty()).map(|r| r[c].parse().unwrap()).collect();
            col.typed::<DoubleType>().write_batch(&v, Some(&present), None).unwrap();
        }
        col.close().unwrap();
        c += 1;
    }
    group.close().unwrap();
    w.close().unwrap();
}

#[test]
fn parquet_inputs_run_as_their_csv_tables() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in threepg_io::example_tables() {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let cells = "cell,x,y,altitude,fertility,mask\nA,1,2,400,0.6,1\nB,3,4,900,,1\nC,5,6,700,0.5,1\n";
    let c = threepg_core::example::CLIMATE_NORMAL;
    let mut climate = String::from("cell,year,month,tmp_min,tmp_max,prcp,srad,frost_days\n");
    for (cell, shift) in [("A", 0.0), ("C", -2.0)] {
        for i in 0..360 {
            let m = threepg_core::YearMonth::new(2000, 1).plus(i);
            let k = m.month as usize - 1;
            climate.push_str(&format!(
                "{cell},{},{},{},{},{},{},{}\n",
                m.year,
                m.month,
                c[0][k] + shift,
                c[1][k] + shift,
                c[3][k],
                c[4][k],
                c[5][k]
            ));
        }
    }
    let paths = |ext: &str| (dir.path().join(format!("cells.{ext}")), dir.path().join(format!("climate.{ext}")));
    let (cc, kc) = paths("csv");
    std::fs::write(&cc, cells).unwrap();
    std::fs::write(&kc, &climate).unwrap();
    let (cp, kp) = paths("parquet");
    write_parquet(&cp, cells);
    write_parquet(&kp, &climate);
    let stand = threepg_grid::Stand::read(dir.path()).unwrap();
    let draws =
        DrawSet::Sets(threepg_batch::ParameterTable::new(&["alphaCx"], None, vec![vec![0.05], vec![0.06]]).unwrap());
    let run = |cells: &Path, climate: &Path| {
        let mut grid = TableGrid::read(Some(cells), Some(climate)).unwrap();
        let mut sink = CsvSink::new(Vec::new());
        let report =
            threepg_grid::run(&mut grid, &stand, &draws, &request(), &GridOptions::default(), &mut sink).unwrap();
        assert_eq!((report.cells, report.skipped), (2, 1)); // B: no fertility and no climate
        String::from_utf8(sink.into_inner()).unwrap()
    };
    let (a, b) = (run(&cc, &kc), run(&cp, &kp));
    assert!(a == b);
    assert!(a.lines().any(|l| l.starts_with("C,5,6,")));
    let e = TableGrid::read(Some(&dir.path().join("stand.csv")), None).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("stand.csv"), "{e}");
    std::fs::write(dir.path().join("bad.parquet"), "not parquet").unwrap();
    let e = TableGrid::read(Some(&dir.path().join("bad.parquet")), None).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("bad.parquet: not a Parquet file"), "{e}");
}
