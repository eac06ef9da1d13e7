//! `threepg grid`: the synthetic demo grid writes its table by cell (the same with a slice of
//! the cells, and on standard output), posterior draws are read, and bad input exits 2.

mod common;
use common::{assert_input_error, s, stderr, stdout, threepg};

use std::fs;

#[test]
fn the_demo_grid_writes_a_table_by_cell_and_slices_join_to_it() {
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all.csv");
    let o = threepg(&["grid", "--example", "--example-draws", "4", "--at", "2015-12,last", "-o", s(&all)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("cells x 4 draws"), "{}", stderr(&o));
    let table = fs::read_to_string(&all).unwrap();
    assert!(table.starts_with("cell,x,y,species,variable,date,n,q5,q50,q95,mean,sd\n"), "{table}");
    assert!(table.lines().nth(1).unwrap().contains(",Picea abies,biom_stem,2015-12-31,4,"), "{table}");
    assert!(table.lines().count() > 400);
    let mut joined = String::new();
    for (i, slice) in ["0:500", "500:"].iter().enumerate() {
        let o = threepg(&["grid", "--example", "--example-draws", "4", "--at", "2015-12,last", "--cells", slice]);
        assert!(o.status.success(), "{}", stderr(&o));
        let t = stdout(&o);
        joined.push_str(if i == 0 { &t } else { t.split_once('\n').unwrap().1 });
    }
    assert!(joined == table);
}

#[test]
fn posterior_draws_and_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    let draws = dir.path().join("draws.csv");
    fs::write(
        &draws,
        "chain,draw,alphaCx,err_biom_stem,lp\n0,0,0.06,1,-1\n0,1,0.07,1,-1\n1,0,0.08,1,-1\n1,1,0.065,1,-1\n",
    )
    .unwrap();
    let o = threepg(&["grid", "--example", "--draws", s(&draws), "--every-draw", "--cells", "0:300"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = stdout(&o);
    assert!(t.lines().next().unwrap().ends_with(",mean,sd,draw_0.0,draw_0.1,draw_1.0,draw_1.1"), "{t}");
    let o = threepg(&["grid", "--example", "--variables", "biomstem"]);
    assert_input_error(&o, &["--variables: `biomstem` is not an output variable"]);
    let o = threepg(&["grid", "--example", "--cells", "0:99999"]);
    assert_input_error(&o, &["--cells `0:99999`", "cells (0 to"]);
    let o = threepg(&["grid", "--example", "--at", "2040-01"]);
    assert_input_error(&o, &["output month 2040-01: the runs' output months are 2000-01 to 2027-12"]);
    let o = threepg(&["grid", "--example", "--quantiles", "5,150"]);
    assert_input_error(&o, &["--quantiles: `150` is not a percentage"]);
    fs::write(&draws, "chain,draw,alphaCy,lp\n0,0,0.06,-1\n").unwrap();
    let o = threepg(&["grid", "--example", "--draws", s(&draws)]);
    assert_input_error(&o, &["--draws: column `alphaCy`"]);
    let o = threepg(&["grid", "--example", "-o", "/nonexistent/dir/x.csv"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// NetCDF through the command line: the demo grid written with --write-grid and read back with
/// --grid gives the in-memory grid's table byte for byte, and a .nc output is written.
#[cfg(feature = "netcdf")]
#[test]
fn netcdf_grids_round_trip_through_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let nc = dir.path().join("demo.nc");
    let o = threepg(&["grid", "--example", "--write-grid", s(&nc)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let args = ["grid", "--example", "--example-draws", "3", "--cells", "200:700"];
    let memory = threepg(&args);
    let mut from_file = args.to_vec();
    from_file.extend(["--grid", s(&nc)]);
    let file = threepg(&from_file);
    assert!(file.status.success(), "{}", stderr(&file));
    assert!(stdout(&memory) == stdout(&file));
    let out = dir.path().join("out.nc");
    let mut to_nc = from_file.clone();
    to_nc.extend(["-o", s(&out)]);
    let o = threepg(&to_nc);
    assert!(o.status.success() && out.is_file(), "{}", stderr(&o));
    // slices as NetCDF, merged
    let mut parts = Vec::new();
    for (i, slice) in ["200:450", "450:700"].iter().enumerate() {
        let p = dir.path().join(format!("p{i}.nc"));
        let o = threepg(&["grid", "--example", "--example-draws", "3", "--cells", slice, "-o", s(&p)]);
        assert!(o.status.success(), "{}", stderr(&o));
        parts.push(p);
    }
    let merged = dir.path().join("merged.nc");
    let o = threepg(&["grid", "merge", "-o", s(&merged), s(&parts[1]), s(&parts[0])]);
    assert!(o.status.success() && merged.is_file(), "{}", stderr(&o));
    let o = threepg(&["grid", "--example", "--grid", s(&dir.path().join("none.nc"))]);
    assert_input_error(&o, &["none.nc: cannot open as NetCDF"]);
}

#[cfg(not(feature = "netcdf"))]
#[test]
fn without_the_netcdf_feature_netcdf_is_a_clear_error() {
    let o = threepg(&["grid", "--example", "-o", "x.nc"]);
    assert_input_error(&o, &["built without NetCDF", "--features netcdf", "libnetcdf-dev"]);
    assert!(!std::path::Path::new("x.nc").exists());
}

#[test]
fn the_map_colours_the_cells_from_the_lowest_to_the_highest_value() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("map.png");
    let o =
        threepg(&["grid", "--example", "--example-draws", "5", "--map", s(&png), "-o", s(&dir.path().join("t.csv"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    // each panel: the colours of viridis' ends (the lowest and the highest cell, and the bar)
    for panel in 0..2 {
        let near = |target: [u8; 3]| {
            (panel * w / 2..(panel + 1) * w / 2)
                .flat_map(|x| (0..h).map(move |y| (x, y)))
                .filter(|&(x, y)| {
                    let p = img.get_pixel(x, y).0;
                    p.iter().zip(target).all(|(&a, b)| (a as i32 - b as i32).abs() < 30)
                })
                .count()
        };
        let (dark, yellow, teal) = (near([68, 1, 84]), near([253, 231, 37]), near([33, 145, 140]));
        assert!(
            dark > 50 && yellow > 50 && teal > 50,
            "panel {panel}: {dark} dark, {yellow} yellow, {teal} teal pixels"
        );
    }
    let svg = dir.path().join("map.svg");
    let o = threepg(&["grid", "--example", "--example-draws", "3", "--map", s(&svg), "--cells", "0:400"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let o = threepg(&["grid", "--example", "--map", s(&dir.path().join("map.jpg"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn merge_joins_slices_into_the_one_run_table() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["grid", "--example", "--example-draws", "3", "--at", "2010-12,last"];
    let mut whole = args.to_vec();
    let all = dir.path().join("all.csv");
    whole.extend(["-o", s(&all)]);
    assert!(threepg(&whole).status.success());
    let mut parts = Vec::new();
    for (i, slice) in ["0:300", "300:900", "900:"].iter().enumerate() {
        let p = dir.path().join(format!("part{i}.csv"));
        let mut a = args.to_vec();
        a.extend(["--cells", slice, "-o", s(&p)]);
        assert!(threepg(&a).status.success());
        parts.push(p);
    }
    let merged = dir.path().join("merged.csv");
    let o = threepg(&["grid", "merge", "-o", s(&merged), s(&parts[0]), s(&parts[1]), s(&parts[2])]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read(&merged).unwrap() == fs::read(&all).unwrap());
    let o = threepg(&["grid", "merge", "-o", s(&merged), s(&parts[0]), s(&parts[0])]);
    assert_input_error(&o, &["the slices overlap"]);
}

#[test]
fn geotiff_output_writes_one_file_per_output() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("median.tif");
    let o = threepg(&["grid", "--example", "--example-draws", "3", "-o", s(&one)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read(&one).unwrap().starts_with(b"II*\0"));
    let many = dir.path().join("g.tif");
    let o = threepg(&[
        "grid",
        "--example",
        "--example-draws",
        "3",
        "--variables",
        "biom_stem,dbh",
        "--at",
        "2010-12,last",
        "-o",
        s(&many),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["g_biom_stem_2010-12.tif", "g_biom_stem_2027-12.tif", "g_dbh_2010-12.tif", "g_dbh_2027-12.tif"] {
        assert!(dir.path().join(name).is_file(), "{name}");
    }
    assert!(!many.exists());
    let pq = dir.path().join("g.parquet");
    let o = threepg(&["grid", "--example", "--example-draws", "3", "-o", s(&pq)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read(&pq).unwrap().starts_with(b"PAR1"));
}

#[test]
fn ctrl_c_during_a_grid_run_leaves_no_file_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("grid.csv");
    let map = dir.path().join("map.png");
    let mut child = std::process::Command::new(common::BIN)
        .args(["grid", "--example", "--full", "-o", s(&out), "--map", s(&map)])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while fs::read_dir(dir.path()).unwrap().count() == 0 {
        assert!(start.elapsed().as_secs() < 30, "no temporary appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "{left:?}");
}
