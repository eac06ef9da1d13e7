//! GeoTIFF output: the rasters open in rasterio (GDAL) with the grid's CRS, cell size and
//! origin, one band per statistic named in the metadata, and every cell's values those of
//! the table by cell (NaN without data).

use threepg_batch::{BatchOptions, Month};
use threepg_core::Var;
use threepg_grid::sink::csv::CsvSink;
use threepg_grid::sink::geotiff::GeoTiffSink;
use threepg_grid::sink::Tee;
use threepg_grid::synthetic::{self, Synthetic};
use threepg_grid::{GridOptions, GridSink, Request};

#[test]
fn geotiffs_open_in_rasterio_with_the_grids_values_and_georeferencing() {
    let request = Request {
        variables: vec![Var::biom_stem, Var::dbh],
        months: vec![Month::Last],
        quantiles: vec![0.05, 0.5, 0.95],
        moments: true,
        every_draw: false,
    };
    let mut tiff = GeoTiffSink::default();
    let mut csv = CsvSink::new(Vec::new());
    let options =
        GridOptions { batch: BatchOptions { threads: 2, ..Default::default() }, block: 64, ..Default::default() };
    {
        let mut sinks = Tee(vec![&mut tiff as &mut dyn GridSink, &mut csv]);
        threepg_grid::run(
            &mut Synthetic::swiss(16),
            &synthetic::stand(),
            &synthetic::draws(4),
            &request,
            &options,
            &mut sinks,
        )
        .unwrap();
    }
    let files = tiff.files().unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
    assert_eq!(names, ["biom_stem_2027-12", "dbh_2027-12"]);
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in &files {
        std::fs::write(dir.path().join(format!("{name}.tif")), bytes).unwrap();
        assert!(bytes.starts_with(b"II*\0"));
    }
    std::fs::write(dir.path().join("table.csv"), csv.into_inner()).unwrap();
    let Some(python) =
        threepg_testkit::python::interpreter("opening the GeoTIFFs with rasterio (a Python with rasterio)")
    else {
        return;
    };
    let script = format!(
        r#"
import csv, math
import rasterio
d = r"{dir}"
rows = list(csv.DictReader(open(d + "/table.csv")))
for var in ["biom_stem", "dbh"]:
    with rasterio.open(d + "/" + var + "_2027-12.tif") as r:
        assert r.crs.to_epsg() == 2056, r.crs
        assert r.count == 5 and r.dtypes[0] == "float64", (r.count, r.dtypes)
        assert r.descriptions == ("q5", "q50", "q95", "mean", "sd"), r.descriptions
        t = r.transform
        assert (t.a, t.e) == (16000.0, -16000.0), t
        assert (t.c, t.f) == (2485500.0 - 8000.0, 1295500.0 + 8000.0), t
        bands = r.read()
        seen = set()
        for row in (x for x in rows if x["variable"] == var):
            i, j = r.index(float(row["x"]), float(row["y"]))
            seen.add((i, j))
            for b, s in enumerate(["q5", "q50", "q95", "mean", "sd"]):
                assert bands[b, i, j] == float(row[s]), (var, row["cell"], s)
        nan = [(i, j) for i in range(r.height) for j in range(r.width) if (i, j) not in seen]
        assert nan and all(math.isnan(bands[1, i, j]) for i, j in nan)
        assert r.nodata is None or math.isnan(r.nodata)
print("ok")
"#,
        dir = dir.path().display()
    );
    let out = std::process::Command::new(&python).arg("-c").arg(&script).output().unwrap();
    assert!(out.status.success(), "{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}

#[test]
fn geotiff_needs_a_regular_grid_with_an_epsg_code() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in threepg_io::example_tables() {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    std::fs::write(dir.path().join("cells.csv"), "cell,x,y,altitude\nA,1,2,500\n").unwrap();
    let mut grid = threepg_grid::source::tables::TableGrid::read(Some(&dir.path().join("cells.csv")), None).unwrap();
    let stand = threepg_grid::Stand::read(dir.path()).unwrap();
    let one = threepg_grid::DrawSet::stand_parameters();
    let request = Request {
        variables: vec![Var::biom_stem],
        months: vec![Month::Last],
        quantiles: vec![0.5],
        moments: false,
        every_draw: false,
    };
    let e = threepg_grid::run(&mut grid, &stand, &one, &request, &GridOptions::default(), &mut GeoTiffSink::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("GeoTIFF needs a regular y × x grid"), "{e}");
}
