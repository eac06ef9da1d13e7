//! `threepg run INPUT --sites SITES.csv`: the stand run at many sites, each with its own site
//! values and climate, once each or at every parameter set (crossed) or at its own (zipped);
//! the chosen variables at the chosen months of every run as one long table.
//!
//! The sites are a table by site of `threepg-grid` (the same reader and the same preparation
//! per site as `threepg grid`), and the runs go through the grid runner, so that a site's run
//! is bit for bit `threepg run` of a stand folder with that site's values written in.

use crate::batch::{device_failure, kernel_target, BatchJob, Progress};
use crate::files::write_stdout;
use crate::grid::{grid_error, parse_months};
use crate::output::{csv_field, month_end, number, Format, ParquetTable};
use crate::{apply_settings, Failure, InputArgs};
use std::io::Write;
use std::path::Path;
use threepg_batch::{BatchOptions, ParameterTable};
use threepg_grid::source::tables::{read_table, TableGrid};
use threepg_grid::{
    CellStats, DrawSet, GridError, GridOptions, GridSink, GridSource, Layout, OutputLayout, Pairing, Request, Stand,
    SITE_VALUES, SPECIES_VALUES,
};
use threepg_io::Cell as Field;

/// How sites meet parameter sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Pairs {
    /// Every site at every parameter set (sites × sets runs).
    Cross,
    /// Site `i` at parameter set `i` (as many sets as sites).
    Zip,
}

/// What `run --sites` reads: the table of sites, an optional long climate table by site, and
/// optional parameter sets with their pairing.
pub struct SiteInputs<'a> {
    /// The table of sites.
    pub sites: &'a Path,
    /// The long climate table by site.
    pub climate: Option<&'a Path>,
    /// The parameter sets.
    pub sets: Option<&'a Path>,
    /// How sites meet parameter sets.
    pub pairing: Pairs,
}

/// Reads the table of sites, checking what a grid's cell table would let pass: the id column
/// is `site`, and every site has every value of the table (an empty field is an error naming
/// its row and column, not a site skipped).
fn read_sites(path: &Path) -> Result<threepg_io::Table, Failure> {
    let t = read_table(path).map_err(grid_error)?;
    let shown = path.display();
    if t.column_index("site").is_none() {
        return Err(Failure::input(format!(
            "{shown}: the table of sites needs a column `site` (each site's id), then any of `climate` (the site's \
             climate file, as a stand's climate.csv) and the site values {} or the species values {}",
            SITE_VALUES.join(", "),
            SPECIES_VALUES.join(", ")
        )));
    }
    for (c, h) in t.headers.iter().enumerate() {
        if ["cell", "x", "y", "mask"].contains(&h.as_str()) {
            return Err(Failure::input(format!(
                "{shown}, column {}: `{h}` is a grid's column (threepg grid --sites); a table of sites has `site`, \
                 `climate` and site or species values",
                c + 1
            )));
        }
    }
    if t.rows.is_empty() {
        return Err(Failure::input(format!("{shown}: no sites (the table has no rows)")));
    }
    for row in &t.rows {
        for (c, h) in t.headers.iter().enumerate() {
            let value = SITE_VALUES.contains(&h.as_str()) || SPECIES_VALUES.contains(&h.as_str());
            if value && matches!(row.cells[c], Field::Empty) {
                return Err(Failure::input(format!(
                    "{shown}, row {}, column `{h}`: no value (give every site a value, or leave the column out to \
                     keep the stand's)",
                    row.number
                )));
            }
        }
    }
    Ok(t)
}

/// Runs the stand of `input` at every site of `what.sites` and writes `site,run,species,
/// variable,date,value` (`run` only with parameter sets) as `job` says.
pub fn run_sites(input: &InputArgs, what: &SiteInputs, job: &BatchJob) -> Result<(), Failure> {
    let BatchJob { variables, at, run_options, engine: (math, device, precision), outs, table: table_out, format } =
        *job;
    let sites = read_sites(what.sites)?;
    let climate = what.climate.map(read_table).transpose().map_err(grid_error)?;
    if let Some(t) = &climate {
        if t.column_index("site").is_none() {
            return Err(Failure::input(format!(
                "{}: the climate table by site needs a column `site` (the ids of the table of sites)",
                t.source
            )));
        }
    }
    let mut source = TableGrid::from_tables(Some(&sites), climate.as_ref()).map_err(grid_error)?;
    if let Some(k) = source.without_data().next() {
        return Err(Failure::input(format!(
            "{}: {} has no rows (every site needs its climate)",
            what.climate.map(|p| p.display().to_string()).unwrap_or_default(),
            source.grid().describe(k)
        )));
    }
    let mut stand = match input.input.as_deref().filter(|_| !input.example) {
        Some(path) => Stand::read(path).map_err(grid_error)?,
        None => Stand::example(),
    };
    stand.settings = apply_settings(stand.settings, input.settings.as_deref())?;
    stand.prepare.replay_past_thinnings = input.replay_past_thinnings;

    // the parameter sets, checked against the first site's runs
    let draws = match what.sets {
        Some(path) => {
            let table = ParameterTable::from_csv_path(path).map_err(Failure::input)?;
            let data = source.read(0..1).map_err(grid_error)?;
            let data = data[0].as_ref().expect("every site has data (checked above)");
            let (first, _) = stand.cell(source.grid(), 0, data).map_err(grid_error)?;
            table.check(&first).map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
            DrawSet::Sets(table)
        }
        None => DrawSet::stand_parameters(),
    };
    let n_sites = source.grid().n_cells();
    let pairing = match (what.pairing, what.sets) {
        (Pairs::Cross, _) => Pairing::Cross,
        (Pairs::Zip, None) => {
            return Err(Failure::input("--pairing zip pairs each site with a parameter set: give --parameter-sets"))
        }
        (Pairs::Zip, Some(sets)) if draws.len() != n_sites => {
            return Err(Failure::input(format!(
                "--pairing zip runs site i at parameter set i: {} has {n_sites} sites, {} {} parameter sets",
                what.sites.display(),
                sets.display(),
                draws.len()
            )))
        }
        (Pairs::Zip, Some(_)) => Pairing::Zip,
    };
    let request = Request {
        variables: variables.to_vec(),
        months: parse_months(at)?,
        quantiles: vec![],
        moments: false,
        every_draw: true,
    };
    let per_site = if pairing == Pairing::Zip { 1 } else { draws.len() };
    let n_runs = n_sites * per_site;
    let bar = Progress::new(n_runs);
    let progress = |p: threepg_grid::GridProgress| bar.update(p.runs_done);
    let batch =
        BatchOptions { kernel: math.kernel(), precision: precision.into(), run_options, ..BatchOptions::default() };
    let kernel = kernel_target(device, precision, math)?;
    // blocks of about 32768 runs (at most 1024 sites, or 128 with climate files of their own:
    // a block's inputs and climate tables are in memory together)
    let most = if source.has_climate_files() { 128 } else { 1024 };
    let block = (32768 / per_site).clamp(1, most);
    let options = GridOptions { batch, block, cells: None, progress: Some(&progress), kernel, pairing };
    let ids: Vec<String> = (0..draws.len()).map(|k| draws.id(k)).collect();
    let runs = RunIds { ids: what.sets.map(|_| ids), zipped: pairing == Pairing::Zip };
    let header = runs.header();
    let mut run = |rows: &mut dyn RowSink| -> Result<(), Failure> {
        let mut sink = RunSink { rows, runs: &runs, layout: None };
        let report =
            threepg_grid::run(&mut source, &stand, &draws, &request, &options, &mut sink).map_err(|e| match e {
                GridError::Device(e) => device_failure(kernel.map(|k| k.0).unwrap_or(threepg_gpu::Device::Cuda), e),
                e => grid_error(e),
            })?;
        for w in &report.warnings {
            eprintln!("warning: {w}");
        }
        Ok(())
    };
    let failed = |e: std::io::Error| Failure::input(crate::files::describe(&e));
    match table_out {
        Some(t) => {
            let shown = outs.shown(t).display().to_string();
            let file = std::fs::File::create(outs.path(t))
                .map_err(|e| Failure::input(format!("{shown}: {}", crate::files::describe(&e))))?;
            let file = std::io::BufWriter::new(file);
            let failed = |e: std::io::Error| Failure::input(format!("{shown}: {}", crate::files::describe(&e)));
            if format == Format::Parquet {
                let meta = crate::output::run_metadata(&run_options);
                let mut rows = ParquetTable::new(file, &header, "value", &meta).map_err(failed)?;
                run(&mut rows)?;
                rows.finish().map_err(failed)?;
            } else {
                let mut rows = CsvRows::new(file, &header).map_err(failed)?;
                run(&mut rows)?;
                rows.0.flush().map_err(failed)?;
            }
        }
        None => {
            // into memory first, so that a closed pipe is told apart from a failed run
            let mut rows = CsvRows::new(Vec::new(), &header).map_err(failed)?;
            run(&mut rows)?;
            write_stdout(|w| w.write_all(&rows.0))?;
        }
    }
    bar.finish();
    Ok(())
}

/// The `run` column: the parameter sets' ids (none without parameter sets), by the draw of a
/// site's run (crossed) or by the site (zipped).
struct RunIds {
    ids: Option<Vec<String>>,
    zipped: bool,
}

impl RunIds {
    fn header(&self) -> Vec<&'static str> {
        let mut h = vec!["site"];
        if self.ids.is_some() {
            h.push("run");
        }
        h.extend(["species", "variable", "date"]);
        h
    }

    /// The id of site `k`'s `d`-th run.
    fn id(&self, k: usize, d: usize) -> Option<&str> {
        self.ids.as_ref().map(|ids| ids[if self.zipped { k } else { d }].as_str())
    }
}

/// Where the rows go: one row of text fields and a value at a time.
trait RowSink {
    fn push(&mut self, text: &[&str], value: f64) -> std::io::Result<()>;
}

/// CSV rows, into a file or memory.
struct CsvRows<W: Write>(W);

impl<W: Write> CsvRows<W> {
    fn new(mut out: W, header: &[&str]) -> std::io::Result<Self> {
        writeln!(out, "{},value", header.join(","))?;
        Ok(CsvRows(out))
    }
}

impl<W: Write> RowSink for CsvRows<W> {
    fn push(&mut self, text: &[&str], value: f64) -> std::io::Result<()> {
        for t in text {
            write!(self.0, "{},", csv_field(t))?;
        }
        writeln!(self.0, "{}", number(value))
    }
}

impl<W: Write + Send> RowSink for ParquetTable<W> {
    fn push(&mut self, text: &[&str], value: f64) -> std::io::Result<()> {
        ParquetTable::push(self, text, value)
    }
}

/// The grid runner's sink for `run --sites`: every run's kept values as rows, site by site, run
/// by run, then month, species and variable as `run --parameter-sets` orders them. Values the
/// model does not give (a species not yet planted) are left out, as there.
struct RunSink<'a> {
    rows: &'a mut dyn RowSink,
    runs: &'a RunIds,
    layout: Option<OutputLayout>,
}

impl GridSink for RunSink<'_> {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("write before begin".into()))?;
        let Layout::List { ids, .. } = &layout.grid.layout else {
            return Err(GridError::Output("a table of sites is a list of sites".into()));
        };
        let n_draws = layout.draws.len();
        let dates: Vec<String> = layout.months.iter().map(|&m| month_end(m)).collect();
        let failed = |e: std::io::Error| GridError::Output(crate::files::describe(&e));
        for (i, stats) in cells.iter().enumerate() {
            let Some(stats) = stats else { continue };
            let k = first + i;
            for d in 0..n_draws {
                for (t, date) in dates.iter().enumerate() {
                    for (s, species) in layout.species.iter().enumerate() {
                        for (v, var) in layout.variables.iter().enumerate() {
                            let value = stats.draws[layout.output(v, t, s) * n_draws + d];
                            if value.is_nan() {
                                continue;
                            }
                            let mut text: Vec<&str> = vec![ids[k].as_str()];
                            text.extend(self.runs.id(k, d));
                            text.extend([species.as_str(), var.name(), date.as_str()]);
                            self.rows.push(&text, value).map_err(failed)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        Ok(())
    }
}
