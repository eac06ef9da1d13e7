//! `threepg`: runs the 3-PG forest growth model on r3PG's input tables (a folder of CSV files
//! or an Excel workbook), writes chosen outputs as tables, and plots trajectories.
//!
//! Exit codes: 0 success, 2 bad input (the message names the file, sheet, row and column),
//! 1 internal error.

mod batch;
mod calibrate;
mod calibration_plot;
mod example;
mod files;
mod gradient;
mod grid;
mod grid_map;
mod output;
mod plot;
mod predict;
mod select;
mod sensitivity;
mod sensitivity_plot;
mod sites;

use batch::{Device, Math, Precision};
use clap::{Args, Parser, Subcommand};
use files::{is_stdout, write_stdout, Outputs};
use output::Format;
use select::Selection;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use threepg_core::{run, Corrections, FullOutput, Inputs, RunOptions, Settings, Var, OUTPUTS, PARAMETERS, SIZE_DIST};

#[derive(Parser)]
#[command(name = "threepg", version, about = "The 3-PG forest growth model, exactly as r3PG 0.1.7 computes it")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const INPUT_HELP: &str = "INPUT is a folder of CSV tables named after r3PG's arguments (site.csv, species.csv,
climate.csv, and optionally thinning.csv, parameters.csv, size_dist.csv, settings.csv) or an
.xlsx workbook with sheets site, species, climate and optionally thinning, parameters,
sizeDist (or size_dist) and settings, with r3PG's column names. Settings not given take
r3PG's defaults (1,1,1,1,0,0); --settings overrides a settings table.";

const CALIBRATE_HELP: &str = "Writes into --output-dir: estimate.csv and starts.csv (adam, lbfgs), or
draws.csv, summary.csv (as arviz.summary) and posterior.zarr (ArviZ InferenceData: groups
posterior, sample_stats, observed_data) for dezs and nuts. Prints the RMSE per observed variable.

Example (the r3PG vignette's Solling calibration):
  threepg calibrate solling/ --observations observ_solling.csv \\
      --priors param_solling.csv,error_solling.csv --allow-outside-defaults --method lbfgs";

const GRID_HELP: &str = "INPUT is the stand (as for `threepg run`; a folder may leave out climate.csv when
--climate gives every cell's): its settings, species, parameters and thinnings, and the values
that no cell gives. Each cell's runs are those of the stand with the cell's values written in.
Cells without data (mask 0, empty or NA values, no climate rows) are skipped.

Examples:
  threepg grid --example -o demo.csv                       # the synthetic Swiss-like demo grid
  threepg grid stand/ --sites sites.csv --climate climate.csv --draws cal/draws.csv -o grid.csv
  threepg grid stand/ --sites sites.csv --cells 0:5000 -o part-0.csv   # one task of many
  threepg grid merge -o all.csv part-0.csv part-1.csv                   # the tasks joined";

#[derive(Subcommand)]
enum Command {
    /// Run one stand and write its outputs (r3PG's long table by default).
    #[command(after_help = format!("Examples:
  threepg run --example --output example.csv --plot example.png
  threepg run my_stand/ --settings light_model=2,transp_model=2,phys_model=2 --output out.csv
  threepg run stand.xlsx --variables biom_stem,dbh --every year --format wide
  threepg run my_stand/ --parameter-sets sets.csv --variables biom_stem -o runs.csv
  threepg run my_stand/ --sites sites.csv --parameter-sets sets.csv --variables biom_stem,dbh -o runs.csv
  threepg run my_stand/ --sites sites.csv --climate climate_by_site.csv --variables biom_stem -o runs.csv

{INPUT_HELP}"), group(clap::ArgGroup::new("many").multiple(true)))]
    Run {
        #[command(flatten)]
        input: InputArgs,
        #[command(flatten)]
        selection: SelectionArgs,
        /// Output file; standard output when absent or `-`.
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Table layout (default: parquet for a .parquet file, else long).
        #[arg(long, value_enum)]
        format: Option<Format>,
        /// Also draw the chosen variables (or a default set) to this .png or .svg file.
        #[arg(long, value_name = "FILE", conflicts_with_all = ["parameter_sets", "sites"])]
        plot: Option<PathBuf>,
        /// Run once per parameter set: a CSV with a `run` id column, optionally `species`, and
        /// one column per parameter (r3PG names; `name:SPECIES` for one species). Writes
        /// `run,species,variable,date,value` for the chosen variables at the --at months.
        #[arg(long, value_name = "SETS.csv", group = "many")]
        parameter_sets: Option<PathBuf>,
        /// Run at many sites: a CSV (or .parquet) table with a `site` id column, optionally
        /// `climate` (the site's climate file, laid out as a stand's climate.csv, relative to
        /// this table's folder), and any of latitude, altitude, soil_class, asw_i, asw_min,
        /// asw_max, fertility, stems_n, biom_stem, biom_root, biom_foliage (each overrides the
        /// stand's). With --parameter-sets, see --pairing. Writes
        /// `site,[run,]species,variable,date,value`.
        #[arg(long, value_name = "SITES.csv", group = "many")]
        sites: Option<PathBuf>,
        /// With --sites: the sites' monthly climate as one long table with the columns site,
        /// year, month, tmp_min, tmp_max, prcp, srad, frost_days (optionally tmp_ave, vpd_day,
        /// co2, d13catm); without it (and without a `climate` column) every site takes the
        /// stand's climate.csv.
        #[arg(long, value_name = "CLIMATE.csv", requires = "sites")]
        climate: Option<PathBuf>,
        /// With --sites and --parameter-sets: `cross` runs every site at every parameter set
        /// (sites × sets runs, site by site); `zip` runs site i at parameter set i (as many sets
        /// as sites).
        #[arg(long, value_enum, default_value = "cross", requires = "sites")]
        pairing: sites::Pairs,
        /// With --parameter-sets or --sites: the months to keep, `last`, `first` or YYYY-MM,
        /// comma-separated.
        #[arg(long, value_name = "last|YYYY-MM,...", default_value = "last", requires = "many")]
        at: String,
        /// With --parameter-sets or --sites: `exact` computes every run bit for bit as r3PG (the C
        /// library's exp/log/pow, on the CPU's widest SIMD lanes where threepg's vector
        /// exp/log/pow give its bits: glibc on x86-64 with AVX2 + FMA); `fast` uses the vector
        /// exp/log/pow in any case (the same bits there, within 1e-12 of exact elsewhere).
        #[arg(long, value_enum, default_value = "exact", requires = "many")]
        math: Math,
        /// With --parameter-sets or --sites: where the runs are computed. `cpu`: the batch engine (SIMD
        /// lanes on every core); `cuda`: the first NVIDIA GPU, the model traced and compiled
        /// into a kernel at run time (needs the CUDA driver and NVRTC 12; within 1e-9 of
        /// exact); `cpu-kernel`: that same generated kernel compiled for this CPU by the C
        /// compiler (bit for bit exact; the GPU path checked without a GPU).
        #[arg(long, value_enum, default_value = "cpu", requires = "many")]
        device: Device,
        /// With --parameter-sets or --sites: the runs' numbers, `double` (the default) or
        /// `single` (float32: on the CPU twice the runs per SIMD vector, within about 3e-5 of
        /// double on r3PG's reference cases, --math does not apply; faster on GPUs; its error in
        /// docs/single-precision.md and docs/gpu.md).
        #[arg(long, value_enum, default_value = "double", requires = "many")]
        precision: Precision,
        #[command(flatten)]
        plot_args: PlotArgs,
    },
    /// Run one stand and draw trajectories: one panel per variable, one line per species.
    #[command(after_help = format!("Examples:
  threepg plot --example --variables biom_stem,dbh,height,stems_n --output spruce.png
  threepg plot solling/ --observations observ_solling.csv --variables biom_stem,dbh --output solling.svg

{INPUT_HELP}"))]
    Plot {
        #[command(flatten)]
        input: InputArgs,
        /// Variables to draw (default: stems_n, dbh, height, biom_stem, biom_foliage, lai).
        #[arg(long, value_name = "NAME,...")]
        variables: Option<String>,
        /// The picture, .png or .svg.
        #[arg(long, short)]
        output: PathBuf,
        #[command(flatten)]
        plot_args: PlotArgs,
    },
    /// Value and exact gradient of an objective with respect to parameters, initial state,
    /// site values or climate inputs.
    #[command(after_help = format!("Examples:
  threepg gradient --example --wrt alphaCx,pFS20,aWS --objective variable:biom_stem@last
  threepg gradient solling/ --wrt alphaCx,nWS,sigma:dbh --observations observ_solling.csv --sigma dbh=1,height=1.5 --mode reverse

--wrt names parameters (alphaCx, or alphaCx:SPECIES), or initial:biom_stem[:SPECIES],
site:asw_i, climate:tmp_ave:ROW (0 = first month), sigma:VARIABLE, size_dist:NAME[:SPECIES],
thinning:SPECIES:EVENT:FIELD. The gradient is exact (forward-mode dual numbers or a reverse-mode
tape through the same model); at kinks it is the one-sided derivative of docs/gradients.md.

{INPUT_HELP}"))]
    Gradient {
        #[command(flatten)]
        input: InputArgs,
        /// Inputs to differentiate with respect to, comma-separated.
        #[arg(long, value_name = "NAME,...")]
        wrt: String,
        /// One output: `variable:NAME[:SPECIES]@last`, `@first` or `@YYYY-MM`.
        #[arg(long, value_name = "SPEC", required_unless_present = "observations", conflicts_with = "observations")]
        objective: Option<String>,
        /// Observations for the Gaussian log-likelihood objective (date, optional species, one
        /// column per variable, as r3PG's observ_solling).
        #[arg(long, value_name = "FILE", requires = "sigma")]
        observations: Option<PathBuf>,
        /// Standard deviation of each observed variable, VARIABLE=VALUE,...
        #[arg(long, value_name = "VAR=SD,...")]
        sigma: Option<String>,
        /// forward (dual numbers, cost grows with the number of inputs) or reverse (tape, one
        /// sweep).
        #[arg(long, value_enum, default_value = "reverse")]
        mode: GradientMode,
        /// Output file (`-` or absent: standard output). CSV with columns input,species,value:
        /// the row `objective` holds the objective's value, then one row per --wrt input with
        /// its derivative (`species` empty for inputs of no species, e.g. site:asw_i).
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
    /// Calibrate parameters against observations: Adam or L-BFGS point estimates, DEzs or NUTS
    /// posterior draws with convergence diagnostics and an ArviZ-readable store.
    #[command(after_help = CALIBRATE_HELP)]
    Calibrate(calibrate::CalibrateArgs),
    /// Posterior predictive bands: the stand run at posterior draws, quantiles of outputs per
    /// month as a table and a figure with the observations.
    #[command(
        after_help = "Example:\n  threepg predict solling/ --draws cal-nuts/posterior.zarr --observations observ_solling.csv --plot bands.png -o bands.csv"
    )]
    Predict(predict::PredictArgs),
    /// Spatial runs: the stand over a grid of cells (each its own site and climate) at every
    /// parameter draw, and per cell the quantiles, mean and sd of outputs.
    #[command(after_help = GRID_HELP)]
    Grid(grid::GridCommand),
    /// Global sensitivity analysis of outputs or the log-likelihood: Morris, Sobol, DGSM (and
    /// their designs and analyses as separate steps).
    Sensitivity {
        #[command(subcommand)]
        command: sensitivity::Command,
    },
    /// Write the built-in example (a Norway spruce stand) as input tables to edit and rerun.
    #[command(after_help = "Example:\n  threepg example spruce/ && threepg run spruce/ --output spruce.csv")]
    Example {
        /// Folder to write the tables into (created; existing tables are not overwritten).
        dir: PathBuf,
    },
    /// List the output variables with their groups, units and descriptions.
    #[command(after_help = "Example:\n  threepg variables | grep stocks")]
    Variables,
    /// List the species parameters and size-distribution coefficients with defaults and units.
    #[command(after_help = "Example:\n  threepg parameters | grep -i height")]
    Parameters,
}

#[derive(Args, Clone)]
struct InputArgs {
    /// Input folder or .xlsx workbook.
    #[arg(required_unless_present = "example")]
    input: Option<PathBuf>,
    /// Use the built-in example (a Norway spruce stand) instead of INPUT.
    #[arg(long, conflicts_with = "input")]
    example: bool,
    /// Settings as name=value pairs: light_model, transp_model, phys_model (1 = 3-PGpjs,
    /// 2 = 3-PGmix), height_model (1, 2), correct_bias (0, 1), calculate_d13c (0, 1).
    #[arg(long, value_name = "NAME=VALUE,...")]
    settings: Option<String>,
    /// Reproduce the very first call of r3PG in an R session (an extra size correction in
    /// month 2, which matters with the bias correction or 3-PGmix).
    #[arg(long)]
    first_call: bool,
    /// Accept thinnings at ages already passed at the start of the simulation (or two at one
    /// age), which r3PG applies one a month from the first month (docs/r3pg-differences.md,
    /// D15); without it such a thinning table is an error.
    #[arg(long)]
    replay_past_thinnings: bool,
    /// Correct behaviours of r3PG 0.1.7 that look wrong (docs/r3pg-differences.md): `all`, or
    /// names comma-separated from D1, D3, D4, D7, D8, D10, D11, D12, D13, D15, D16. Without it
    /// the model is r3PG's bit for bit.
    #[arg(long, value_name = "all|D1,D3,...")]
    correct: Option<String>,
}

impl InputArgs {
    /// The run options of `--first-call` and `--correct`; says on standard error which
    /// corrections are on.
    fn run_options(&self) -> Result<RunOptions, Failure> {
        let corrections = match &self.correct {
            Some(text) => text.parse::<Corrections>().map_err(|e| Failure::input(format!("--correct: {e}")))?,
            None => Corrections::NONE,
        };
        if let Some(notice) = corrections.notice() {
            eprintln!("note: {notice}");
        }
        Ok(RunOptions { first_call: self.first_call, corrections })
    }
}

#[derive(Args)]
struct SelectionArgs {
    /// Output variables to keep, by r3PG name (see `threepg variables`).
    #[arg(long, value_name = "NAME,...")]
    variables: Option<String>,
    /// Output groups to keep: climate, stand, canopy, stocks, modifiers, production, water_use,
    /// mortality_management, wood_delta, weibull.
    #[arg(long, value_name = "GROUP,...")]
    groups: Option<String>,
    /// Keep every month (default) or one month a year (the start month and every 12th after).
    #[arg(long, value_name = "month|year")]
    every: Option<String>,
    /// Keep only these calendar months, e.g. 12 for year ends.
    #[arg(long, value_name = "M,...")]
    months: Option<String>,
}

#[derive(Args)]
struct PlotArgs {
    /// Observations to draw as points: a CSV with `date` (YYYY-MM), optionally `species`, and
    /// one column per variable (as r3PG's observ_solling).
    #[arg(long, value_name = "FILE")]
    observations: Option<PathBuf>,
    /// Picture size in pixels, WIDTHxHEIGHT (default: 500 × 350 per panel).
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum GradientMode {
    Forward,
    Reverse,
}

const DEFAULT_PLOT: &str = "stems_n,dbh,height,biom_stem,biom_foliage,lai";

/// An error with its exit code.
pub(crate) struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    /// Bad input, options or output paths (exit code 2).
    pub(crate) fn input(message: impl ToString) -> Self {
        Failure { code: 2, message: message.to_string() }
    }
    /// Anything else (exit code 1).
    pub(crate) fn internal(message: impl ToString) -> Self {
        Failure { code: 1, message: message.to_string() }
    }
    /// The reader of standard output went away (`threepg variables | head -1`): stop quietly,
    /// with the status a shell reports for a process ended by SIGPIPE (128 + 13), as Unix tools do.
    pub(crate) fn closed_pipe() -> Self {
        Failure { code: 141, message: String::new() }
    }
}

/// Parses `name=value,name=value` on top of `settings`.
fn apply_settings(mut settings: Settings, text: Option<&str>) -> Result<Settings, Failure> {
    let mut seen = Vec::new();
    for pair in text.unwrap_or("").split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = pair
            .split_once('=')
            .ok_or_else(|| Failure::input(format!("--settings: `{pair}` is not of the form name=value")))?;
        if seen.contains(&name.trim()) {
            return Err(Failure::input(format!("--settings: {} is given twice; give each setting once", name.trim())));
        }
        seen.push(name.trim());
        let value: i64 = value
            .trim()
            .parse()
            .map_err(|_| Failure::input(format!("--settings: {name} = `{value}` is not a whole number")))?;
        settings.set(name.trim(), value).map_err(|e| Failure::input(format!("--settings: {e}")))?;
    }
    Ok(settings)
}

/// The inputs of a run: the example or a folder/workbook, with the settings merged.
fn load(args: &InputArgs) -> Result<Inputs<f64>, Failure> {
    let Some(path) = args.input.as_deref().filter(|_| !args.example) else {
        let settings = apply_settings(Settings::default(), args.settings.as_deref())?;
        return Ok(Inputs { settings, ..threepg_core::example::inputs() });
    };
    let (tables, settings) = threepg_io::read_input(path).map_err(Failure::input)?;
    let settings = apply_settings(settings, args.settings.as_deref())?;
    let options = threepg_io::PrepareOptions { replay_past_thinnings: args.replay_past_thinnings };
    let prepared = threepg_io::prepare_with(&tables, settings, options).map_err(Failure::input)?;
    for w in &prepared.warnings {
        eprintln!("warning: {w}");
    }
    Ok(prepared.inputs)
}

fn simulate(args: &InputArgs, options: &RunOptions) -> Result<(Inputs<f64>, FullOutput), Failure> {
    let inputs = load(args)?;
    let mut result = FullOutput::with_capacity(inputs.n_months(), inputs.species.len());
    run(&inputs, options, &mut result);
    Ok((inputs, result))
}

fn parse_size(text: Option<&str>, panels: usize) -> Result<(u32, u32), Failure> {
    let cols = (panels as f64).sqrt().ceil().max(1.0) as u32;
    let rows = (panels as u32).div_ceil(cols);
    match text {
        None => Ok((500 * cols, 350 * rows)),
        Some(t) => t
            .split_once('x')
            .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)))
            .filter(|&(w, h): &(u32, u32)| (100..=20000).contains(&w) && (100..=20000).contains(&h))
            .ok_or_else(|| Failure::input(format!("--size: `{t}` is not WIDTHxHEIGHT (100 to 20000 pixels each)"))),
    }
}

/// Fails unless `path` names a picture threepg can draw (checked before any work).
fn check_plot_path(path: &Path) -> Result<(), Failure> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("png") || ext.eq_ignore_ascii_case("svg") {
        Ok(())
    } else {
        Err(Failure::input(format!("{}: plots are written as .png or .svg", path.display())))
    }
}

/// The observations of `--observations`, with a note on stderr for rows outside the simulated
/// period (they are not drawn nor compared).
fn observations(path: &Path, inputs: &Inputs<f64>) -> Result<plot::Observations, Failure> {
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let mut obs = plot::Observations::read(path, &names).map_err(Failure::input)?;
    let (first, last) = (inputs.date(0), inputs.date(inputs.n_months() - 1));
    let before = obs.points.len();
    obs.points.retain(|p| first <= p.date && p.date <= last);
    let outside = before - obs.points.len();
    if outside > 0 {
        eprintln!(
            "note: {}: {outside} observed value{} outside the simulated period {first} to {last}, left out",
            path.display(),
            if outside == 1 { " is" } else { "s are" }
        );
    }
    Ok(obs)
}

/// Draws `vars` into the temporary of output `pic`.
fn draw(
    outs: &Outputs,
    pic: files::Output,
    inputs: &Inputs<f64>,
    out: &FullOutput,
    vars: &[Var],
    args: &PlotArgs,
) -> Result<(), Failure> {
    let obs = match &args.observations {
        Some(p) => observations(p, inputs)?,
        None => plot::Observations::default(),
    };
    let size = parse_size(args.size.as_deref(), vars.len())?;
    let names: Vec<&str> = inputs.species.iter().map(|s| s.name.as_str()).collect();
    plot::draw(outs.path(pic), outs.shown(pic), out, &names, vars, &obs, size).map_err(Failure::internal)
}

/// `--output`: `None` or `-` is standard output.
fn file_output(output: &Option<PathBuf>) -> Option<&Path> {
    output.as_deref().filter(|p| !is_stdout(p))
}

/// Writes the table of one run into `table` (a file) or to standard output; a Parquet file gets
/// the metadata of `options` ([`output::run_metadata`]).
fn write_table(
    outs: &Outputs,
    table: Option<files::Output>,
    format: Format,
    (result, options): (&FullOutput, &RunOptions),
    names: &[&str],
    sel: &Selection,
) -> Result<(), Failure> {
    match table {
        Some(t) if format == Format::Parquet => {
            outs.write(t, |w| output::write_parquet(w, result, names, sel, &output::run_metadata(options)))
        }
        Some(t) => outs.write(t, |w| output::write_text(format, w, result, names, sel)),
        None => write_stdout(|w| output::write_text(format, w, result, names, sel)),
    }
}

/// The tidy gradient table: `input,species,value`, the objective's value in the row `objective`,
/// then one row per input (`species` empty for inputs that belong to no species).
fn write_gradient(
    w: &mut dyn std::io::Write,
    g: &threepg_diff::Gradient,
    wrt: &[threepg_diff::Wrt],
    inputs: &Inputs<f64>,
) -> std::io::Result<()> {
    writeln!(w, "input,species,value")?;
    writeln!(w, "objective,,{}", output::number(g.value))?;
    for (x, d) in wrt.iter().zip(&g.gradient) {
        let (input, species) = gradient::describe(x, inputs);
        writeln!(w, "{},{},{}", output::csv_field(&input), output::csv_field(&species), output::number(*d))?;
    }
    Ok(())
}

fn execute(command: &Command) -> Result<(), Failure> {
    match command {
        Command::Run {
            input,
            selection,
            output,
            format,
            plot: _,
            plot_args,
            parameter_sets,
            sites,
            climate,
            pairing,
            at,
            math,
            device,
            precision,
        } if parameter_sets.is_some() || sites.is_some() => {
            let option = if sites.is_some() { "--sites" } else { "--parameter-sets" };
            let sel = Selection::parse(selection.variables.as_deref(), selection.groups.as_deref(), None, None)
                .map_err(Failure::input)?;
            if selection.variables.is_none() && selection.groups.is_none() {
                return Err(Failure::input(format!(
                    "{option}: choose the outputs to keep with --variables or --groups"
                )));
            }
            if selection.every.is_some() || selection.months.is_some() {
                return Err(Failure::input(format!("{option} keeps the months of --at (last, first or YYYY-MM,...); --every and --months apply to single runs")));
            }
            if plot_args.observations.is_some() {
                return Err(Failure::input(format!("--observations is for plots and gradients, not for {option}")));
            }
            let path = file_output(output);
            let format = Format::for_path(*format, path).map_err(Failure::input)?;
            if format == Format::Wide {
                return Err(Failure::input(format!("{option} writes a long table ending in species,variable,date,value (CSV or Parquet); --format wide applies to single runs")));
            }
            let options = input.run_options()?;
            let mut outs = Outputs::new();
            let table = path.map(|p| outs.add(p)).transpose()?;
            let job = batch::BatchJob {
                variables: &sel.variables,
                at,
                run_options: options,
                engine: (*math, *device, *precision),
                outs: &outs,
                table,
                format,
            };
            match (sites, parameter_sets) {
                (Some(sites), sets) => {
                    let what = sites::SiteInputs {
                        sites,
                        climate: climate.as_deref(),
                        sets: sets.as_deref(),
                        pairing: *pairing,
                    };
                    sites::run_sites(input, &what, &job)?
                }
                (None, Some(sets)) => batch::run_sets(&load(input)?, sets, &job)?,
                (None, None) => unreachable!("the guard asks for one"),
            }
            outs.commit()
        }
        Command::Run { input, selection, output, format, plot, plot_args, .. } => {
            let sel = Selection::parse(
                selection.variables.as_deref(),
                selection.groups.as_deref(),
                selection.every.as_deref(),
                selection.months.as_deref(),
            )
            .map_err(Failure::input)?;
            let path = file_output(output);
            let format = Format::for_path(*format, path).map_err(Failure::input)?;
            if let Some(p) = plot {
                check_plot_path(p)?;
            } else if plot_args.observations.is_some() {
                eprintln!("note: --observations is only drawn with --plot; it is ignored here");
            }
            let mut outs = Outputs::new();
            let table = path.map(|p| outs.add(p)).transpose()?;
            let pic = plot.as_deref().map(|p| outs.add(p)).transpose()?;
            let options = input.run_options()?;
            let (inputs, result) = simulate(input, &options)?;
            let names: Vec<&str> = inputs.species.iter().map(|s| s.name.as_str()).collect();
            if let Some(pic) = pic {
                let vars = if selection.variables.is_none() && selection.groups.is_none() {
                    Selection::parse(Some(DEFAULT_PLOT), None, None, None).map_err(Failure::input)?.variables
                } else {
                    sel.variables.clone()
                };
                draw(&outs, pic, &inputs, &result, &vars, plot_args)?;
            }
            write_table(&outs, table, format, (&result, &options), &names, &sel)?;
            outs.commit()
        }
        Command::Plot { input, variables, output, plot_args } => {
            let vars = Selection::parse(Some(variables.as_deref().unwrap_or(DEFAULT_PLOT)), None, None, None)
                .map_err(Failure::input)?
                .variables;
            check_plot_path(output)?;
            let mut outs = Outputs::new();
            let pic = outs.add(output)?;
            let (inputs, result) = simulate(input, &input.run_options()?)?;
            draw(&outs, pic, &inputs, &result, &vars, plot_args)?;
            outs.commit()
        }
        Command::Gradient { input, wrt, objective, observations: obs_path, sigma, mode, output } => {
            let path = file_output(output);
            let options = input.run_options()?;
            let mut outs = Outputs::new();
            let table = path.map(|p| outs.add(p)).transpose()?;
            let inputs = load(input)?;
            let wrt = gradient::parse_wrt(wrt, &inputs).map_err(Failure::input)?;
            let objective = match (objective, obs_path) {
                (Some(o), _) => gradient::parse_output_objective(o, &inputs),
                (None, Some(obs)) => {
                    let points = observations(obs, &inputs)?.points;
                    gradient::likelihood(points, sigma.as_deref())
                }
                (None, None) => Err("give --objective or --observations".to_string()),
            }
            .map_err(Failure::input)?;
            let mode = match mode {
                GradientMode::Forward => threepg_diff::Mode::Forward,
                GradientMode::Reverse => threepg_diff::Mode::Reverse,
            };
            let g = threepg_diff::gradient_with(&inputs, &options, &wrt, &objective, mode).map_err(Failure::input)?;
            if g.value.is_nan() {
                // the library reports NaN derivatives for a NaN objective; say why
                eprintln!("note: {}", gradient::why_nan(&objective, &inputs));
            }
            match table {
                Some(t) => outs.write(t, |w| write_gradient(w, &g, &wrt, &inputs))?,
                None => write_stdout(|w| write_gradient(w, &g, &wrt, &inputs))?,
            }
            outs.commit()
        }
        Command::Sensitivity { command } => sensitivity::execute(command),
        Command::Calibrate(args) => calibrate::execute(args),
        Command::Predict(args) => predict::execute(args),
        Command::Grid(args) => grid::execute(args),
        Command::Example { dir } => example::write(dir),
        Command::Variables => write_stdout(|w| {
            writeln!(w, "group\tvariable\tunit\tdescription")?;
            for o in OUTPUTS {
                writeln!(w, "{}\t{}\t{}\t{}", o.group, o.name, o.unit, o.description)?;
            }
            Ok(())
        }),
        Command::Parameters => write_stdout(|w| {
            writeln!(w, "table\tparameter\tdefault\tunit\tdescription")?;
            for (table, list) in [("parameters", PARAMETERS), ("size_dist", SIZE_DIST)] {
                for p in list {
                    writeln!(w, "{table}\t{}\t{}\t{}\t{}", p.name, output::number(p.default), p.unit, p.description)?;
                }
            }
            Ok(())
        }),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(&cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.message.is_empty() {
                eprintln!("error: {}", f.message);
            }
            ExitCode::from(f.code)
        }
    }
}
