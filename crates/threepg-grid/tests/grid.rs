//! Grid runs: each cell equals a run of that cell's inputs alone; results do not depend on
//! the block size, the threads or slicing; masked cells stay empty; bad tables are errors
//! naming the file, row, column and cell.

use std::io::Write;
use threepg_batch::{BatchOptions, Kernel, Month};
use threepg_core::{FullOutput, Inputs, RunOptions, Var, YearMonth};
use threepg_grid::sink::csv::CsvSink;
use threepg_grid::source::tables::TableGrid;
use threepg_grid::synthetic::{self, Synthetic};
use threepg_grid::{DrawSet, GridOptions, GridSource, Request, Stand};

fn run_with(inputs: &Inputs<f64>, options: &RunOptions) -> FullOutput {
    let mut out = FullOutput::default();
    threepg_core::run(inputs, options, &mut out);
    out
}

fn request() -> Request {
    Request {
        variables: vec![Var::biom_stem, Var::dbh],
        months: vec![Month::Date(YearMonth::new(2010, 6)), Month::Last],
        quantiles: vec![0.05, 0.5, 0.95],
        moments: true,
        every_draw: true,
    }
}

/// The CSV table of a grid run.
fn run_csv(source: &mut dyn GridSource, stand: &Stand, draws: &DrawSet, options: &GridOptions) -> String {
    let mut sink = CsvSink::new(Vec::new());
    threepg_grid::run(source, stand, draws, &request(), options, &mut sink).unwrap();
    String::from_utf8(sink.into_inner()).unwrap()
}

fn options(block: usize, threads: usize, kernel: Kernel) -> GridOptions<'static> {
    GridOptions { batch: BatchOptions { threads, kernel, ..BatchOptions::default() }, block, ..GridOptions::default() }
}

#[test]
fn every_cell_is_the_run_of_its_own_inputs_bit_for_bit() {
    // the demo grid's first rows: a few cells of different soil classes
    let mut grid = Synthetic::swiss(16);
    let stand = synthetic::stand();
    let draws = synthetic::draws(6);
    let cells = 0..120;
    let mut sink = CsvSink::new(Vec::new());
    let opts = GridOptions { cells: Some(cells.clone()), ..options(7, 2, Kernel::Libm) };
    let report = threepg_grid::run(&mut grid, &stand, &draws, &request(), &opts, &mut sink).unwrap();
    assert!(report.cells >= 10, "{report:?}");
    let table = String::from_utf8(sink.into_inner()).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..12], ["cell", "x", "y", "species", "variable", "date", "n", "q5", "q50", "q95", "mean", "sd"]);
    let data = grid.read(cells.clone()).unwrap();
    let DrawSet::Sets(sets) = &draws else { unreachable!() };
    let mut checked = 0;
    let mut soils = std::collections::BTreeSet::new();
    for (k, d) in data.iter().enumerate() {
        let Some(d) = d else {
            assert!(!rows.iter().any(|r| r[0] == k.to_string()), "masked cell {k} has rows");
            continue;
        };
        soils.insert(d.site[2] as i64);
        let (inputs, _) = stand.cell(grid.grid(), k, d).unwrap();
        for draw in 0..6 {
            let out = run_with(&sets.apply(&inputs, draw), &RunOptions::default());
            for (var, date, row) in [
                (Var::biom_stem, "2010-06-30", 125),
                (Var::biom_stem, "2027-12-31", inputs.n_months() - 1),
                (Var::dbh, "2027-12-31", inputs.n_months() - 1),
            ] {
                let line = rows
                    .iter()
                    .find(|r| r[0] == k.to_string() && r[4] == var.name() && r[5] == date)
                    .unwrap_or_else(|| panic!("cell {k} {} {date}", var.name()));
                let value: f64 = line[12 + draw].parse().unwrap();
                assert_eq!(value.to_bits(), out.get(row, 0, var).unwrap().to_bits(), "cell {k} draw {draw}");
            }
            checked += 1;
        }
    }
    assert!(checked >= 60 && soils.len() >= 2, "{checked} runs, soils {soils:?}");
}

#[test]
fn results_do_not_depend_on_blocks_threads_or_slices() {
    let stand = synthetic::stand();
    let draws = synthetic::draws(9);
    let cells = 0..300;
    let one = run_csv(
        &mut Synthetic::swiss(12),
        &stand,
        &draws,
        &GridOptions { cells: Some(cells.clone()), ..options(256, 1, Kernel::Libm) },
    );
    for (block, threads) in [(1, 2), (13, 2), (300, 2)] {
        let other = run_csv(
            &mut Synthetic::swiss(12),
            &stand,
            &draws,
            &GridOptions { cells: Some(cells.clone()), ..options(block, threads, Kernel::Libm) },
        );
        assert!(one == other, "block {block}, threads {threads}");
    }
    // slices joined: the same rows
    let mut joined = String::new();
    for (i, part) in [0..97, 97..250, 250..300].into_iter().enumerate() {
        let t = run_csv(
            &mut Synthetic::swiss(12),
            &stand,
            &draws,
            &GridOptions { cells: Some(part), ..options(32, 2, Kernel::Libm) },
        );
        joined.push_str(if i == 0 { &t } else { t.split_once('\n').unwrap().1 });
    }
    assert!(one == joined);
    // fast math: within 1e-12 relative
    let fast = run_csv(
        &mut Synthetic::swiss(12),
        &stand,
        &draws,
        &GridOptions { cells: Some(cells), ..options(64, 2, Kernel::Vector) },
    );
    assert_eq!(one.lines().count(), fast.lines().count());
    for (a, b) in one.lines().zip(fast.lines()).skip(1) {
        for (x, y) in a.split(',').zip(b.split(',')).skip(7) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
}

/// A float32 grid (`Precision::Single`): the same bytes whatever the block size and threads, the
/// same rows as double's, every statistic within 1e-4 of double's (relative, or absolute below
/// 1) and not all of them double's.
#[test]
fn single_precision_grids_do_not_depend_on_blocks_or_threads_and_are_near_double() {
    let stand = synthetic::stand();
    let draws = synthetic::draws(9);
    let cells = 0..200;
    let single = |block, threads| {
        let mut o = options(block, threads, Kernel::Libm);
        o.batch.precision = threepg_batch::Precision::Single;
        run_csv(&mut Synthetic::swiss(12), &stand, &draws, &GridOptions { cells: Some(cells.clone()), ..o })
    };
    let one = single(256, 1);
    for (block, threads) in [(1, 2), (13, 2)] {
        assert!(one == single(block, threads), "block {block}, threads {threads}");
    }
    let double = run_csv(
        &mut Synthetic::swiss(12),
        &stand,
        &draws,
        &GridOptions { cells: Some(cells.clone()), ..options(64, 2, Kernel::Libm) },
    );
    assert_eq!(one.lines().count(), double.lines().count());
    let mut differ = 0;
    for (a, b) in one.lines().zip(double.lines()).skip(1) {
        let (a, b): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
        assert_eq!(a[..7], b[..7]);
        for (x, y) in a.iter().zip(&b).skip(7) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 1e-4 * y.abs().max(1.0), "{x} vs double's {y}");
            differ += usize::from(x != y);
        }
    }
    assert!(differ > 0, "the float32 grid is double's");
}

#[test]
fn statistics_are_numpys_over_the_draws() {
    let mut grid = Synthetic::swiss(16);
    let table = run_csv(
        &mut grid,
        &synthetic::stand(),
        &synthetic::draws(11),
        &GridOptions { cells: Some(0..200), ..options(50, 2, Kernel::Libm) },
    );
    let line: Vec<f64> = table.lines().nth(1).unwrap().split(',').skip(6).map(|x| x.parse().unwrap()).collect();
    let (n, stats, draws) = (line[0], &line[1..6], &line[6..]);
    assert_eq!((n, draws.len()), (11.0, 11));
    let mut sorted = draws.to_vec();
    sorted.sort_by(f64::total_cmp);
    // numpy.quantile(x, [0.05, 0.5, 0.95]) with 11 values: positions 0.5, 5, 9.5
    assert_eq!(stats[1], sorted[5]);
    assert!((stats[0] - (sorted[0] + sorted[1]) / 2.0).abs() <= 1e-12 * stats[0]);
    assert!((stats[2] - (sorted[9] + sorted[10]) / 2.0).abs() <= 1e-12 * stats[2]);
    let mean = draws.iter().sum::<f64>() / 11.0;
    let sd = (draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 10.0).sqrt();
    assert_eq!((stats[3], stats[4]), (mean, sd));
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::File::create(&p).unwrap().write_all(text.as_bytes()).unwrap();
    p
}

/// A stand folder (the example without climate) and two cells with their own climate.
fn csv_grid(dir: &std::path::Path, climate_rows: impl Fn(&str, YearMonth) -> Option<String>) -> (Stand, TableGrid) {
    for (name, text) in threepg_io::example_tables() {
        if name != "climate.csv" {
            write(dir, name, &text);
        }
    }
    let cells = write(
        dir,
        "cells.csv",
        "cell,x,y,altitude,fertility,mask\nA,1,2,400,0.6,1\nB,3,4,900,0.5,1\nC,5,6,700,0.5,0\n",
    );
    let mut climate = String::from("cell,year,month,tmp_min,tmp_max,prcp,srad,frost_days\n");
    for cell in ["A", "B"] {
        for i in 0..360 {
            let m = YearMonth::new(2000, 1).plus(i);
            if let Some(r) = climate_rows(cell, m) {
                climate.push_str(&r);
            }
        }
    }
    let climate = write(dir, "climate_by_cell.csv", &climate);
    let stand = Stand::read(dir).unwrap();
    (stand, TableGrid::read(Some(&cells), Some(&climate)).map_err(|e| e.to_string()).unwrap())
}

fn normal_row(cell: &str, m: YearMonth) -> Option<String> {
    let c = threepg_core::example::CLIMATE_NORMAL;
    let i = m.month as usize - 1;
    let shift = if cell == "B" { -3.0 } else { 0.0 };
    Some(format!(
        "{cell},{},{},{},{},{},{},{}\n",
        m.year,
        m.month,
        c[0][i] + shift,
        c[1][i] + shift,
        c[3][i],
        c[4][i],
        c[5][i]
    ))
}

#[test]
fn csv_tables_by_cell_run_as_stand_folders() {
    let dir = tempfile::tempdir().unwrap();
    let (stand, mut grid) = csv_grid(dir.path(), normal_row);
    assert_eq!(grid.grid().n_cells(), 3);
    let one = DrawSet::stand_parameters();
    let mut sink = CsvSink::new(Vec::new());
    let req = Request { every_draw: false, ..request() };
    let report = threepg_grid::run(&mut grid, &stand, &one, &req, &options(2, 1, Kernel::Libm), &mut sink).unwrap();
    assert_eq!((report.cells, report.skipped), (2, 1));
    let table = String::from_utf8(sink.into_inner()).unwrap();
    // cell B as a stand folder of its own: site altitude 900, fertility 0.5, its climate
    let b = dir.path().join("b");
    std::fs::create_dir(&b).unwrap();
    for (name, text) in threepg_io::example_tables() {
        let text = match name {
            "site.csv" => text.replace(",508,", ",900,"),
            "species.csv" => text.replacen(",0.7,", ",0.5,", 1),
            _ => text,
        };
        write(&b, name, &text);
    }
    let mut climate = String::from("year,month,tmp_min,tmp_max,prcp,srad,frost_days\n");
    for i in 0..360 {
        climate.push_str(normal_row("B", YearMonth::new(2000, 1).plus(i)).unwrap().strip_prefix("B,").unwrap());
    }
    write(&b, "climate.csv", &climate);
    let site = std::fs::read_to_string(b.join("site.csv")).unwrap();
    assert!(site.contains(",900,"), "{site}");
    let inputs = threepg_io::load_dir(&b, Default::default()).unwrap().inputs;
    let out = run_with(&inputs, &RunOptions::default());
    let last = inputs.n_months() - 1;
    let row = table.lines().find(|l| l.starts_with("B,3,4,Picea abies,biom_stem,2029-12-31")).unwrap();
    let fields: Vec<&str> = row.split(',').collect();
    assert_eq!(fields[6], "1");
    assert_eq!(fields[8].parse::<f64>().unwrap().to_bits(), out.get(last, 0, Var::biom_stem).unwrap().to_bits());
    assert!(!table.lines().any(|l| l.starts_with("C,")));
}

#[test]
fn bad_tables_by_cell_are_errors_naming_the_place() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in threepg_io::example_tables() {
        if name != "climate.csv" {
            write(dir.path(), name, &text);
        }
    }
    let header = "cell,year,month,tmp_min,tmp_max,prcp,srad,frost_days\n";
    let row = |cell: &str, y: i32, m: u32| format!("{cell},{y},{m},1,10,80,10,2\n");
    let err = |cells: Option<&str>, climate: &str| {
        let c = cells.map(|t| write(dir.path(), "cells.csv", t));
        let k = write(dir.path(), "clim.csv", climate);
        TableGrid::read(c.as_deref(), Some(&k)).unwrap_err().to_string()
    };
    let gap = format!("{header}{}{}", row("A", 2000, 1), row("A", 2000, 3));
    let e = err(None, &gap);
    assert!(e.contains("clim.csv, row 3, column `year`") && e.contains("cell `A` has 2000-03 after 2000-01"), "{e}");
    let other = format!("{header}{}{}{}", row("A", 2000, 1), row("A", 2000, 2), row("B", 2000, 2));
    let e = err(None, &other);
    assert!(e.contains("cell `B` has climate from 2000-02 for 1 months, but cell `A` from 2000-01 for 2"), "{e}");
    let e = err(None, "cell,year,month,tmp_min,tmp_max,prcp,srad\nA,2000,1,1,2,3,4\n");
    assert!(e.contains("needs a column `frost_days`"), "{e}");
    let e = err(None, "cell,year,month,tmp_min,tmp_max,prcp,srad,frost_days,tmp_mean\nA,2000,1,1,2,3,4,5,6\n");
    assert!(e.contains("column 9: `tmp_mean` is not a climate variable"), "{e}");
    let e = err(Some("cell,altitude,fertilty\nA,1,2\n"), &format!("{header}{}", row("A", 2000, 1)));
    assert!(e.contains("cells.csv, column 3: `fertilty` is not a column of a cell table"), "{e}");
    let e = err(Some("cell,altitude\nA,1\n"), &format!("{header}{}", row("Z", 2000, 1)));
    assert!(e.contains("cell `Z` is not in the cell table"), "{e}");
    let e = err(None, &format!("{header}A,2000,1,1,x,3,4,5\n"));
    assert!(e.contains("row 2, column `tmp_max`: `x` is not a number"), "{e}");
    // a cell with some months missing is an error, one without any is skipped
    let partial = format!("{header}{}A,2000,2,,10,80,10,2\n", row("A", 2000, 1));
    let e = err(None, &partial);
    assert!(e.contains("cell `A`: `tmp_min` has no value in 2000-02"), "{e}");
    // a climate not covering the simulation: the cell's preparation names the cell
    let stand = Stand::read(dir.path()).unwrap();
    let short = write(dir.path(), "short.csv", &format!("{header}{}{}", row("A", 2000, 1), row("A", 2000, 2)));
    let mut grid = TableGrid::read(None, Some(&short)).unwrap();
    let one = DrawSet::stand_parameters();
    let e =
        threepg_grid::run(&mut grid, &stand, &one, &request(), &GridOptions::default(), &mut CsvSink::new(Vec::new()))
            .unwrap_err()
            .to_string();
    assert!(e.starts_with("cell `A`: climate of cell `A`"), "{e}");
}

#[test]
fn the_generated_kernel_gives_the_batch_engines_grid_bit_for_bit() {
    let stand = synthetic::stand();
    let draws = synthetic::draws(5);
    let cells = 0..200;
    let cpu = run_csv(
        &mut Synthetic::swiss(12),
        &stand,
        &draws,
        &GridOptions { cells: Some(cells.clone()), ..options(64, 2, Kernel::Libm) },
    );
    let kernel = Some((threepg_gpu::Device::Host, threepg_gpu::Precision::Double));
    let generated = run_csv(
        &mut Synthetic::swiss(12),
        &stand,
        &draws,
        &GridOptions { cells: Some(cells), kernel, ..options(64, 2, Kernel::Libm) },
    );
    assert!(cpu.lines().count() > 20);
    assert!(cpu == generated, "the grid on the generated kernel differs from the batch engine's");
}

#[test]
fn zipped_cells_run_their_own_draw_as_in_the_crossed_run() {
    // cells A and B with their own climate, C masked; three draws for three cells
    let dir = tempfile::tempdir().unwrap();
    let draws = synthetic::draws(3);
    let memory = |pairing| {
        let (stand, mut grid) = csv_grid(dir.path(), normal_row);
        let mut sink = threepg_grid::sink::memory::MemorySink::default();
        let opts = GridOptions { pairing, ..options(2, 2, Kernel::Libm) };
        threepg_grid::run(&mut grid, &stand, &draws, &request(), &opts, &mut sink).unwrap();
        sink
    };
    let (cross, zip) = (memory(threepg_grid::Pairing::Cross), memory(threepg_grid::Pairing::Zip));
    let layout = zip.layout.as_ref().unwrap();
    assert_eq!(layout.draws, ["paired"]);
    let outputs = layout.n_outputs();
    for k in 0..2 {
        for o in 0..outputs {
            let (z, c) = (zip.draws[k * outputs + o], cross.draws[(k * outputs + o) * 3 + k]);
            assert!(!z.is_nan() && z.to_bits() == c.to_bits(), "cell {k} output {o}: {z} vs {c}");
        }
    }
    // the two cells' draws differ, and so do their values
    assert_ne!(zip.draws[0], zip.draws[outputs]);
    // the masked cell stays empty, the statistics are those of the one draw
    assert!(zip.draws[2 * outputs..].iter().all(|v| v.is_nan()));
    assert_eq!(zip.n.iter().max(), Some(&1));
    // as many draws as cells, or an error
    let (stand, mut grid) = csv_grid(dir.path(), normal_row);
    let opts = GridOptions { pairing: threepg_grid::Pairing::Zip, ..options(2, 2, Kernel::Libm) };
    let e =
        threepg_grid::run(&mut grid, &stand, &synthetic::draws(4), &request(), &opts, &mut CsvSink::new(Vec::new()))
            .unwrap_err();
    assert!(e.to_string().contains("3 cells need as many draws, not 4"), "{e}");
}
