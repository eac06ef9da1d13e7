//! `threepg grid`: a stand run over a grid of cells (each its own site values and climate) at
//! every parameter draw, and per cell the quantiles, mean and sd of chosen outputs
//! (`threepg-grid`); `--example` runs the synthetic Swiss-like demo grid.

use crate::batch::{kernel_target, Device, Math, Precision, Progress};
use crate::files::{write_stdout, Outputs};
use crate::grid_map::MapCollector;
use crate::{apply_settings, Failure, InputArgs};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use threepg_batch::{BatchOptions, Month};
use threepg_core::Var;
use threepg_grid::sink::csv::CsvSink;
use threepg_grid::sink::geotiff::GeoTiffSink;
use threepg_grid::sink::parquet::ParquetSink;
use threepg_grid::sink::Tee;
use threepg_grid::source::tables::TableGrid;
use threepg_grid::{synthetic, DrawSet, GridOptions, GridSink, GridSource, Request, Stand};

/// `threepg grid`: a run, or `threepg grid merge`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct GridCommand {
    #[command(subcommand)]
    command: Option<GridSub>,
    #[command(flatten)]
    run: GridArgs,
}

#[derive(clap::Subcommand)]
enum GridSub {
    /// Join the outputs of `threepg grid --cells START:END` runs (NetCDF, in any order; or tables by
    /// cell, in the order of their slices) into the output of one run.
    Merge {
        /// The joined file (.nc or .csv, as the parts).
        #[arg(long, short)]
        output: PathBuf,
        /// The parts.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
    },
}

/// `threepg grid`'s arguments.
#[derive(Args)]
pub struct GridArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Per-cell site and species values: a CSV (or .parquet) table with a `cell` column (the
    /// id; or `site`), optionally `x`, `y` and `mask` (0: skip the cell), `climate` (the cell's
    /// own climate file, laid out as a stand's climate.csv, relative to this table's folder),
    /// and any of latitude, altitude, soil_class, asw_i, asw_min, asw_max, fertility, stems_n,
    /// biom_stem, biom_root, biom_foliage.
    #[arg(long, value_name = "FILE")]
    sites: Option<PathBuf>,
    /// Per-cell monthly climate: a CSV (or .parquet) table with the columns cell, year, month,
    /// tmp_min, tmp_max, prcp, srad, frost_days (optionally tmp_ave, vpd_day, co2, d13catm).
    /// Without it (and without a `climate` column in --sites) every cell takes the stand's
    /// climate.csv.
    #[arg(long, value_name = "FILE")]
    climate: Option<PathBuf>,
    /// The grid as CF NetCDF (repeatable: the variables of several files are joined): climate
    /// `(time, y, x)` or `(time, cell)`, site and species values `(y, x)` or `(cell)`, an
    /// optional `mask`, named as r3PG's columns. Needs a threepg built with `--features netcdf`.
    #[arg(long = "grid", value_name = "FILE.nc")]
    grid: Vec<PathBuf>,
    /// Write the grid's inputs (the synthetic grid with --example, or the tables by cell) as a
    /// NetCDF file that --grid reads, and stop.
    #[arg(long, value_name = "FILE.nc")]
    write_grid: Option<PathBuf>,
    /// Parameter draws: the draws.csv of `threepg calibrate`, or a parameter-set table as
    /// `threepg run --parameter-sets` reads it. Without it, each cell runs once, with the
    /// stand's parameters (the synthetic grid's illustrative draws with --example).
    #[arg(long, value_name = "FILE")]
    draws: Option<PathBuf>,
    /// Posterior draws to run, evenly spaced over the chains (all if there are fewer).
    #[arg(long, default_value_t = 500)]
    n: usize,
    /// Output variables, comma-separated (of every species).
    #[arg(long, value_name = "NAME,...", default_value = "biom_stem")]
    variables: String,
    /// Output months: `last`, `first` or `YYYY-MM`, comma-separated.
    #[arg(long, value_name = "MONTH,...", default_value = "last")]
    at: String,
    /// Quantiles in percent, comma-separated (empty: none).
    #[arg(long, value_name = "P,...", default_value = "5,50,95")]
    quantiles: String,
    /// Leave out the mean and standard deviation over the draws.
    #[arg(long)]
    no_moments: bool,
    /// Keep every draw's value too.
    #[arg(long)]
    every_draw: bool,
    /// Run only the cells START:END (0-based, END excluded), e.g. one task of a Slurm array.
    #[arg(long = "cells", value_name = "START:END")]
    slice: Option<String>,
    /// Cells read and run together (memory is bounded by one block).
    #[arg(long, default_value_t = 256)]
    block: usize,
    /// The results: a `.nc` file (CF NetCDF on the grid: VAR(time, species, quantile, y, x),
    /// VAR_mean, VAR_sd, VAR_n, VAR_draws), `.tif` (GeoTIFF rasters of a regular grid with an
    /// EPSG code, a band per statistic; with several outputs one file each, FILE_VAR_YYYY-MM.tif),
    /// `.parquet` (the table by cell as Parquet), or else the table by cell
    /// `cell,x,y,species,variable,date,n,q5,q50,q95,mean,sd` (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// A map (.png or .svg) of the first variable, species and month: the median over the draws
    /// and the width of the interval between the first and last quantiles.
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// With --example: the full synthetic grid (18,745 forest cells) instead of every 8th row
    /// and column of it.
    #[arg(long, requires = "example")]
    full: bool,
    /// With --example and no --draws: the number of illustrative draws.
    #[arg(long, default_value_t = 20)]
    example_draws: usize,
    /// `exact`: every run bit for bit as r3PG; `fast`: vector exp/log/pow in any case (the
    /// same bits where they agree with the C library, else within 1e-12).
    #[arg(long, value_enum, default_value = "exact")]
    math: Math,
    /// Where the runs are computed: `cpu` (the batch engine), `cuda` (the first NVIDIA GPU,
    /// the generated kernel; docs/gpu.md) or `cpu-kernel` (that kernel compiled for this CPU).
    #[arg(long, value_enum, default_value = "cpu")]
    device: Device,
    /// `double` or `single` (float32: on the CPU twice the runs per SIMD vector, --math does not
    /// apply; docs/single-precision.md).
    #[arg(long, value_enum, default_value = "double")]
    precision: Precision,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

pub(crate) fn parse_months(text: &str) -> Result<Vec<Month>, Failure> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            Month::parse(s)
                .ok_or_else(|| Failure::input(format!("--at: `{s}` is not `last`, `first` or a month YYYY-MM")))
        })
        .collect()
}

fn parse_variables(text: &str) -> Result<Vec<Var>, Failure> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            Var::from_name(s).ok_or_else(|| {
                Failure::input(format!("--variables: `{s}` is not an output variable (see `threepg variables`)"))
            })
        })
        .collect()
}

fn parse_quantiles(text: &str) -> Result<Vec<f64>, Failure> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s.parse::<f64>() {
            Ok(p) if (0.0..=100.0).contains(&p) => Ok(p / 100.0),
            _ => Err(Failure::input(format!("--quantiles: `{s}` is not a percentage between 0 and 100"))),
        })
        .collect()
}

pub(crate) fn grid_error(e: threepg_grid::GridError) -> Failure {
    match e {
        threepg_grid::GridError::Input(m) => Failure::input(m),
        threepg_grid::GridError::Device(e @ threepg_gpu::GpuError::NoDevice(_)) => {
            crate::batch::device_failure(threepg_gpu::Device::Cuda, e)
        }
        other => Failure::internal(other),
    }
}

#[cfg(feature = "netcdf")]
fn open_netcdf(paths: &[PathBuf]) -> Result<Box<dyn GridSource>, Failure> {
    let paths: Vec<&std::path::Path> = paths.iter().map(PathBuf::as_path).collect();
    Ok(Box::new(threepg_grid::source::netcdf::NetcdfGrid::open(&paths).map_err(grid_error)?))
}

#[cfg(feature = "netcdf")]
fn netcdf_sink(path: &std::path::Path) -> Result<Box<dyn GridSink>, Failure> {
    Ok(Box::new(threepg_grid::sink::netcdf::NetcdfSink::new(path)))
}

#[cfg(feature = "netcdf")]
fn write_netcdf_grid(source: &mut dyn GridSource, path: &std::path::Path, mut outs: Outputs) -> Result<(), Failure> {
    let out = outs.add(path)?;
    threepg_grid::source::netcdf::write_grid(source, outs.path(out)).map_err(grid_error)?;
    eprintln!("written: {} ({} cells)", path.display(), source.grid().n_cells());
    outs.commit()
}

#[cfg(not(feature = "netcdf"))]
const NO_NETCDF: &str = "this threepg was built without NetCDF: build it with `cargo build --release -p threepg-cli \
    --features netcdf` (needs the netCDF-C library; Debian: apt-get install libnetcdf-dev)";

#[cfg(not(feature = "netcdf"))]
fn open_netcdf(_: &[PathBuf]) -> Result<Box<dyn GridSource>, Failure> {
    Err(Failure::input(format!("--grid: {NO_NETCDF}")))
}

#[cfg(not(feature = "netcdf"))]
fn netcdf_sink(_: &std::path::Path) -> Result<Box<dyn GridSink>, Failure> {
    Err(Failure::input(format!("--output .nc: {NO_NETCDF}")))
}

#[cfg(not(feature = "netcdf"))]
fn write_netcdf_grid(_: &mut dyn GridSource, _: &std::path::Path, _: Outputs) -> Result<(), Failure> {
    Err(Failure::input(format!("--write-grid: {NO_NETCDF}")))
}

/// Runs `threepg grid` or `threepg grid merge`.
pub fn execute(command: &GridCommand) -> Result<(), Failure> {
    match &command.command {
        Some(GridSub::Merge { output, parts }) => merge(output, parts),
        None => run_grid(&command.run),
    }
}

fn merge(output: &std::path::Path, parts: &[PathBuf]) -> Result<(), Failure> {
    let mut outs = Outputs::new();
    let out = outs.add(output)?;
    if output.extension().is_some_and(|e| e == "nc") {
        merge_netcdf(parts, outs.path(out))?;
    } else {
        let texts = parts
            .iter()
            .map(|p| {
                std::fs::read_to_string(p)
                    .map(|t| (p.display().to_string(), t))
                    .map_err(|e| Failure::input(format!("{}: {}", p.display(), crate::files::describe(&e))))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let joined = threepg_grid::sink::csv::merge(&texts).map_err(grid_error)?;
        outs.write(out, |w| w.write_all(joined.as_bytes()))?;
    }
    eprintln!("written: {} ({} parts)", output.display(), parts.len());
    outs.commit()
}

#[cfg(feature = "netcdf")]
fn merge_netcdf(parts: &[PathBuf], out: &std::path::Path) -> Result<(), Failure> {
    let parts: Vec<&std::path::Path> = parts.iter().map(PathBuf::as_path).collect();
    threepg_grid::sink::netcdf::merge(&parts, out).map_err(grid_error)
}

#[cfg(not(feature = "netcdf"))]
fn merge_netcdf(_: &[PathBuf], _: &std::path::Path) -> Result<(), Failure> {
    Err(Failure::input(format!("merge .nc: {NO_NETCDF}")))
}

fn run_grid(args: &GridArgs) -> Result<(), Failure> {
    let run_options = args.input.run_options()?;
    let request = Request {
        variables: parse_variables(&args.variables)?,
        months: parse_months(&args.at)?,
        quantiles: parse_quantiles(&args.quantiles)?,
        moments: !args.no_moments,
        every_draw: args.every_draw,
    };
    request.check().map_err(grid_error)?;
    let mut outs = Outputs::new();
    let files = !args.grid.is_empty() || args.sites.is_some() || args.climate.is_some();
    if !args.grid.is_empty() && (args.sites.is_some() || args.climate.is_some()) {
        return Err(Failure::input(
            "give the grid as NetCDF (--grid) or as tables by cell (--sites, --climate), not both",
        ));
    }
    let mut source: Box<dyn GridSource> = if !args.grid.is_empty() {
        open_netcdf(&args.grid)?
    } else if files {
        Box::new(TableGrid::read(args.sites.as_deref(), args.climate.as_deref()).map_err(grid_error)?)
    } else if args.input.example {
        Box::new(synthetic::Synthetic::swiss(if args.full { 1 } else { 8 }))
    } else {
        return Err(Failure::input(
            "give the grid: --grid FILE.nc, or --sites (site values by cell) and/or --climate (climate by cell)",
        ));
    };
    if let Some(path) = &args.write_grid {
        return write_netcdf_grid(source.as_mut(), path, outs);
    }
    if let Some(p) = &args.map {
        crate::check_plot_path(p)?;
    }
    let geotiff = args.output.as_deref().filter(|p| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
    });
    let table = crate::file_output(&args.output).filter(|_| geotiff.is_none()).map(|p| outs.add(p)).transpose()?;
    let picture = args.map.as_deref().map(|p| outs.add(p)).transpose()?;
    let mut map = picture.map(|_| MapCollector::default());
    let (mut stand, draws) = if args.input.example {
        let draws = match &args.draws {
            Some(p) => DrawSet::read(p, args.n).map_err(grid_error)?,
            None => synthetic::draws(args.example_draws),
        };
        (synthetic::stand(), draws)
    } else {
        let Some(path) = args.input.input.as_deref() else {
            return Err(Failure::input("give the stand folder or workbook (INPUT), or --example"));
        };
        let stand = Stand::read(path).map_err(grid_error)?;
        let draws = match &args.draws {
            Some(p) => DrawSet::read(p, args.n).map_err(grid_error)?,
            None => DrawSet::stand_parameters(),
        };
        (stand, draws)
    };
    stand.settings = apply_settings(stand.settings, args.input.settings.as_deref())?;
    stand.prepare.replay_past_thinnings = args.input.replay_past_thinnings;
    let slice = args
        .slice
        .as_deref()
        .map(|s| threepg_grid::parse_cells(s, source.grid().n_cells()))
        .transpose()
        .map_err(grid_error)?;
    let batch = BatchOptions {
        kernel: args.math.kernel(),
        precision: args.precision.into(),
        threads: args.threads,
        run_options,
        ..BatchOptions::default()
    };
    let started = Instant::now();
    let bar = Progress::counting(0, "cells");
    let progress = |p: threepg_grid::GridProgress| {
        bar.update_of(p.cells_done, p.cells);
        bar.message(format!("{:.0} runs/s", p.runs_done as f64 / started.elapsed().as_secs_f64().max(1e-9)));
    };
    let kernel = kernel_target(args.device, args.precision, args.math)?;
    let options = GridOptions {
        batch,
        block: args.block,
        cells: slice,
        progress: Some(&progress),
        kernel,
        ..GridOptions::default()
    };
    let netcdf = args.output.as_deref().is_some_and(|p| p.extension().is_some_and(|e| e == "nc"));
    let mut run = |sink: &mut dyn GridSink| -> Result<threepg_grid::Report, Failure> {
        let mut sinks: Vec<&mut dyn GridSink> = vec![sink];
        if let Some(m) = map.as_mut() {
            sinks.push(m);
        }
        threepg_grid::run(source.as_mut(), &stand, &draws, &request, &options, &mut Tee(sinks)).map_err(grid_error)
    };
    let mut rasters = GeoTiffSink::default();
    let report = match table {
        None if geotiff.is_some() => run(&mut rasters)?,
        Some(t) if netcdf => run(netcdf_sink(outs.path(t))?.as_mut())?,
        Some(t) => {
            let file = std::fs::File::create(outs.path(t))
                .map_err(|e| Failure::input(format!("{}: {}", outs.shown(t).display(), crate::files::describe(&e))))?;
            let file = std::io::BufWriter::new(file);
            if args.output.as_deref().is_some_and(|p| p.extension().is_some_and(|e| e == "parquet")) {
                run(&mut ParquetSink::new(file))?
            } else {
                run(&mut CsvSink::new(file))?
            }
        }
        None => {
            // into memory first, so that a closed pipe is told apart from a failed run
            let mut sink = CsvSink::new(Vec::new());
            let report = run(&mut sink)?;
            write_stdout(|w| w.write_all(&sink.into_inner()))?;
            report
        }
    };
    if let Some(path) = geotiff {
        // one file per output: PATH itself for one, else PATH's stem and the output's name
        let files = rasters.files().map_err(grid_error)?;
        let single = files.len() == 1;
        for (name, bytes) in files {
            let target = if single {
                path.to_path_buf()
            } else {
                let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("grid");
                path.with_file_name(format!("{stem}_{name}.tif"))
            };
            let out = outs.add(&target)?;
            outs.write(out, |w| w.write_all(&bytes))?;
        }
    }
    if let (Some(pic), Some(map)) = (picture, &map) {
        map.draw(outs.path(pic), outs.shown(pic)).map_err(Failure::input)?;
    }
    bar.finish();
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let seconds = started.elapsed().as_secs_f64();
    eprintln!(
        "{} cells x {} draws = {} runs in {seconds:.1} s ({:.0} runs/s); {} cells without data skipped",
        report.cells,
        draws.len(),
        report.runs,
        report.runs as f64 / seconds.max(1e-9),
        report.skipped
    );
    outs.commit()
}
