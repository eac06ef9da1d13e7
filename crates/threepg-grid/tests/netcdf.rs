//! NetCDF grids (the `netcdf` feature): a grid written as NetCDF reads back to the same runs
//! bit for bit; the output file opens in xarray with the values, coordinates and CRS of the
//! table by cell, masked cells and cells outside a slice NaN; bad files are errors naming the
//! file, variable and what to do.
#![cfg(feature = "netcdf")]

use std::path::Path;
use threepg_batch::{BatchOptions, Month};
use threepg_core::Var;
use threepg_grid::sink::csv::CsvSink;
use threepg_grid::sink::netcdf::NetcdfSink;
use threepg_grid::source::netcdf::{write_grid, NetcdfGrid};
use threepg_grid::synthetic::{self, Synthetic};
use threepg_grid::{GridOptions, GridSink, GridSource, Layout, Request};

fn request() -> Request {
    Request {
        variables: vec![Var::biom_stem, Var::lai],
        months: vec![Month::Date(threepg_core::YearMonth::new(2012, 12)), Month::Last],
        quantiles: vec![0.05, 0.5, 0.95],
        moments: true,
        every_draw: true,
    }
}

fn run(source: &mut dyn GridSource, sink: &mut dyn GridSink, cells: Option<std::ops::Range<usize>>) {
    let options = GridOptions {
        batch: BatchOptions { threads: 2, ..Default::default() },
        block: 50,
        cells,
        ..Default::default()
    };
    threepg_grid::run(source, &synthetic::stand(), &synthetic::draws(5), &request(), &options, sink).unwrap();
}

fn table(source: &mut dyn GridSource) -> String {
    let mut sink = CsvSink::new(Vec::new());
    run(source, &mut sink, None);
    String::from_utf8(sink.into_inner()).unwrap()
}

/// One test, so that every netCDF-C call comes from one thread: Debian's HDF5 keeps its
/// "print errors" switch per thread, and netCDF-C turns it off for the first thread only (other
/// threads print harmless HDF5-DIAG lines). The CLI makes its NetCDF calls from its main thread.
#[test]
fn netcdf_grids() {
    a_grid_written_as_netcdf_reads_back_to_the_same_runs();
    the_output_opens_in_xarray_with_the_tables_values();
    bad_netcdf_grids_are_errors_naming_the_file_and_variable();
    merged_slices_are_the_one_run_bit_for_bit();
}

/// Every variable of a file, as (name, dimensions, values as bits; strings as bytes).
fn contents(path: &Path) -> Vec<(String, Vec<String>, Vec<u64>)> {
    let f = netcdf::open(path).unwrap();
    let mut out: Vec<_> = f
        .variables()
        .map(|v| {
            let dims = v.dimensions().iter().map(|d| format!("{}={}", d.name(), d.len())).collect();
            let values = match v.vartype() {
                netcdf::types::NcVariableType::String => {
                    (0..v.len()).flat_map(|i| v.get_string(i).unwrap().into_bytes()).map(u64::from).collect()
                }
                _ if v.dimensions().is_empty() => vec![],
                _ => v.get_values::<f64, _>(..).unwrap().into_iter().map(f64::to_bits).collect(),
            };
            (v.name(), dims, values)
        })
        .collect();
    out.sort();
    out
}

fn merged_slices_are_the_one_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.nc");
    run(&mut Synthetic::swiss(16), &mut NetcdfSink::new(&whole), Some(30..300));
    let mut parts = Vec::new();
    for (i, cells) in [(30..111), (111..250), (250..300)].into_iter().enumerate() {
        let p = dir.path().join(format!("part{i}.nc"));
        run(&mut Synthetic::swiss(16), &mut NetcdfSink::new(&p), Some(cells));
        parts.push(p);
    }
    let merged = dir.path().join("merged.nc");
    // in any order
    let order: Vec<&Path> = vec![&parts[2], &parts[0], &parts[1]];
    threepg_grid::sink::netcdf::merge(&order, &merged).unwrap();
    let (a, b) = (contents(&whole), contents(&merged));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y, "variable {} differs", x.0);
    }
    let f = netcdf::open(&merged).unwrap();
    assert_eq!(f.attribute("threepg_cells").unwrap().value().unwrap(), netcdf::AttributeValue::Str("30:300".into()));
    drop(f);
    // a gap, and an overlap
    let e = threepg_grid::sink::netcdf::merge(&[&parts[0], &parts[2]], &merged).unwrap_err().to_string();
    assert!(
        e.contains("has cells 30:111") && e.contains("cells 250:300") && e.contains("without gaps or overlaps"),
        "{e}"
    );
    let e = threepg_grid::sink::netcdf::merge(&[&parts[0], &parts[0]], &merged).unwrap_err().to_string();
    assert!(e.contains("without gaps or overlaps"), "{e}");
}

fn a_grid_written_as_netcdf_reads_back_to_the_same_runs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.nc");
    write_grid(&mut Synthetic::swiss(16), &path).unwrap();
    let mut read = NetcdfGrid::open(&[&path]).unwrap();
    let original = Synthetic::swiss(16);
    assert_eq!(read.grid().layout, original.grid().layout);
    assert_eq!(read.grid().months, original.grid().months);
    assert_eq!(read.grid().crs.as_ref().and_then(|c| c.epsg), Some(2056));
    assert_eq!(read.grid().climate, original.grid().climate);
    let n = read.grid().n_cells();
    assert_eq!(read.read(0..n).unwrap(), Synthetic::swiss(16).read(0..n).unwrap());
    assert!(table(&mut read) == table(&mut Synthetic::swiss(16)));
}

fn the_output_opens_in_xarray_with_the_tables_values() {
    let Some(python) = threepg_testkit::python::interpreter(
        "opening the grid's NetCDF output with xarray (a Python with xarray, h5netcdf)",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let nc = dir.path().join("out.nc");
    let part = dir.path().join("part.nc");
    let csv = dir.path().join("out.csv");
    std::fs::write(&csv, table(&mut Synthetic::swiss(16))).unwrap();
    let mut sink = NetcdfSink::new(&nc);
    run(&mut Synthetic::swiss(16), &mut sink, None);
    let mut sink = NetcdfSink::new(&part);
    run(&mut Synthetic::swiss(16), &mut sink, Some(100..200));
    let demo = Synthetic::swiss(16);
    let Layout::Regular { x, .. } = &demo.grid().layout else { unreachable!() };
    let script = format!(
        r#"
import csv, math, sys
import numpy as np, xarray as xr
ds = xr.open_dataset(r"{nc}", engine="h5netcdf")
part = xr.open_dataset(r"{part}", engine="h5netcdf")
nx = {nx}
assert ds.biom_stem.dims == ("time", "species", "quantile", "y", "x"), ds.biom_stem.dims
assert list(ds["quantile"].values) == [0.05, 0.5, 0.95]
assert str(ds.time.values[-1])[:10] == "2027-12-31", ds.time.values
assert ds.biom_stem.attrs["units"] == "Mg/ha" or ds.biom_stem.attrs["units"], ds.biom_stem.attrs
assert ds.crs.attrs["epsg_code"] == "EPSG:2056"
assert ds.biom_stem.attrs["grid_mapping"] == "crs"
assert ds.attrs["threepg_math"] == "exact"
rows = list(csv.DictReader(open(r"{csv}")))
seen = set()
for r in rows:
    k = int(r["cell"]); seen.add(k)
    iy, ix = divmod(k, nx)
    assert ds.x.values[ix] == float(r["x"]) and ds.y.values[iy] == float(r["y"])
    t = [str(v)[:10] for v in ds.time.values].index(r["date"])
    v = ds[r["variable"]]
    for j, q in enumerate(["q5", "q50", "q95"]):
        assert v.values[t, 0, j, iy, ix] == float(r[q]), (k, q)
    assert ds[r["variable"] + "_mean"].values[t, 0, iy, ix] == float(r["mean"])
    assert ds[r["variable"] + "_sd"].values[t, 0, iy, ix] == float(r["sd"])
    assert ds[r["variable"] + "_n"].values[t, 0, iy, ix] == int(r["n"])
    for d, name in enumerate(ds.draw.values):
        assert ds[r["variable"] + "_draws"].values[t, 0, d, iy, ix] == float(r["draw_" + name])
    inside = 100 <= k < 200
    assert (part.biom_stem.values[t, 0, 1, iy, ix] == v.values[t, 0, 1, iy, ix]) if inside and r["variable"] == "biom_stem" else True
# masked cells and cells outside the slice are NaN
flat = ds.biom_stem.values[-1, 0, 1].reshape(-1)
assert all(math.isnan(flat[k]) for k in range(flat.size) if k not in seen)
assert all(not math.isnan(flat[k]) for k in seen)
pflat = part.biom_stem.values[-1, 0, 1].reshape(-1)
assert all(math.isnan(pflat[k]) for k in range(pflat.size) if not 100 <= k < 200)
# the count's fill value -1 reads as missing
assert np.isnan(ds.biom_stem_n.values[-1, 0].reshape(-1)[[k for k in range(flat.size) if k not in seen]]).all()
assert ds.biom_stem_n.encoding["_FillValue"] == -1
print("ok", len(rows))
"#,
        nc = nc.display(),
        part = part.display(),
        csv = csv.display(),
        nx = x.values.len()
    );
    let out = std::process::Command::new(&python).arg("-c").arg(&script).output().unwrap();
    assert!(out.status.success(), "{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("ok "));
}

/// A 2 × 2 grid of the example's climate normal for 2000–2029 as `(time, y, x)`; `edit` may
/// change a variable's name or units, or the time values.
fn small(path: &Path, edit: impl Fn(&str, &mut String, &mut Option<String>), times: impl Fn(usize) -> f64) {
    let mut f = netcdf::create(path).unwrap();
    let nt = 360;
    f.add_dimension("time", nt).unwrap();
    f.add_dimension("y", 2).unwrap();
    f.add_dimension("x", 2).unwrap();
    let mut t = f.add_variable::<f64>("time", &["time"]).unwrap();
    t.put_attribute("units", "days since 2000-01-01").unwrap();
    t.put_values(&(0..nt).map(&times).collect::<Vec<_>>(), ..).unwrap();
    let c = threepg_core::example::CLIMATE_NORMAL;
    for (name, row, units) in [
        ("tmp_min", 0, "degC"),
        ("tmp_max", 1, "degC"),
        ("prcp", 3, "mm month-1"),
        ("srad", 4, "MJ m-2 d-1"),
        ("frost_days", 5, "days"),
    ] {
        let (mut name, mut units) = (name.to_string(), Some(units.to_string()));
        edit(&name.clone(), &mut name, &mut units);
        if name.is_empty() {
            continue;
        }
        let mut v = f.add_variable::<f64>(&name, &["time", "y", "x"]).unwrap();
        if let Some(u) = units {
            v.put_attribute("units", u).unwrap();
        }
        let values: Vec<f64> = (0..nt).flat_map(|i| [c[row][i % 12]; 4]).collect();
        v.put_values(&values, ..).unwrap();
    }
    f.close().unwrap();
}

fn first_day(i: usize) -> f64 {
    let m = threepg_core::YearMonth::new(2000, 1).plus(i as i64);
    (m.plus(-1).end_days() + 1 - threepg_core::YearMonth::new(1999, 12).end_days() - 1) as f64
}

fn bad_netcdf_grids_are_errors_naming_the_file_and_variable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.nc");
    let open = || NetcdfGrid::open(&[&path]).map(|_| ()).unwrap_err().to_string();
    small(&path, |_, _, _| {}, first_day);
    let ok = NetcdfGrid::open(&[&path]).unwrap();
    assert_eq!(ok.grid().n_cells(), 4);
    assert_eq!(ok.grid().months, Some((threepg_core::YearMonth::new(2000, 1), 360)));
    drop(ok);
    // a missing climate variable
    small(
        &path,
        |n, name, _| {
            if n == "frost_days" {
                name.clear()
            }
        },
        first_day,
    );
    let e = open();
    assert!(e.contains("small.nc: the climate variable `frost_days` is missing"), "{e}");
    // Kelvin and precipitation flux, with the conversion named
    small(
        &path,
        |n, _, u| {
            if n == "tmp_min" {
                *u = Some("K".into())
            }
        },
        first_day,
    );
    let e = open();
    assert!(
        e.contains("small.nc: variable `tmp_min`: `tmp_min` is in K, but the model needs °C: subtract 273.15"),
        "{e}"
    );
    small(
        &path,
        |n, _, u| {
            if n == "prcp" {
                *u = Some("kg m-2 s-1".into())
            }
        },
        first_day,
    );
    let e = open();
    assert!(e.contains("variable `prcp`") && e.contains("multiply by the seconds of each month"), "{e}");
    // a gap in the time axis
    small(&path, |_, _, _| {}, |i| first_day(if i >= 5 { i + 1 } else { i }));
    let e = open();
    assert!(e.contains("small.nc: time coordinate `time`: step 6 is in 2000-07 after 2000-05"), "{e}");
    // a time axis that does not cover the simulation: the cell's preparation says so
    small(&path, |_, _, _| {}, |i| first_day(i) + 3650.0);
    let mut grid = NetcdfGrid::open(&[&path]).unwrap();
    let mut stand = synthetic::stand();
    stand.tables.site = threepg_io::Table::from_csv(
        "site.csv",
        "latitude,altitude,soil_class,asw_i,asw_min,asw_max,from,to\n50,500,3,150,0,150,2000-01,2020-12\n",
    )
    .unwrap();
    let one = threepg_grid::DrawSet::stand_parameters();
    let e =
        threepg_grid::run(&mut grid, &stand, &one, &request(), &GridOptions::default(), &mut CsvSink::new(Vec::new()))
            .unwrap_err()
            .to_string();
    assert!(e.starts_with("cell 0 (y = 0, x = 0): climate of cell 0"), "{e}");
    drop(grid);
    assert!(!Path::new(&dir.path().join("missing.nc")).exists());
    let e = NetcdfGrid::open(&[&dir.path().join("missing.nc")]).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("missing.nc: cannot open as NetCDF"), "{e}");
}
