//! `threepg sensitivity`: Morris, Sobol and DGSM analyses of a stand's outputs or
//! log-likelihood (`morris|sobol|dgsm INPUT`), and the same methods in separate steps on plain
//! CSV designs (`sample`, `analyze`) for objectives evaluated elsewhere. The numerics are
//! `threepg-sensitivity`'s, the evaluation on the stand `threepg-stand-sensitivity`'s (through
//! the problem layer); this module parses, calls and formats.

use crate::batch::{Math, Progress};
use crate::files::{write_stdout, Output, Outputs};
use crate::output::{csv_field, number};
use crate::sensitivity_plot::{self as figure, Bars, Kind, Panel};
use crate::{Failure, InputArgs};
use clap::{Args, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};
use threepg_problem::{Bulk, OutsideDefault, ParameterSpace};
use threepg_sensitivity::{dgsm, morris, sobol, BootstrapOptions, Factor, Matrix, Problem};
use threepg_stand_sensitivity::{Analysis, AnalysisError, AnalysisOptions, EvalOptions, ResultTable, StandProblem};

const OBJECTIVE_HELP: &str = "--objective (repeat it for several, all computed from the same runs):
  loglik                      the Gaussian log-likelihood of --observations (default with them)
  loglik:VARIABLE             its term for one observed variable; loglik:each = the total and every term
  NAME[:SPECIES]@WHEN         an output at a month: WHEN = last, first or YYYY-MM
  mean:NAME[:SPECIES]@MONTHS  its mean over months (sum: for the sum): MONTHS = FROM..TO[/STEP]
                              (e.g. 1990-12..2013-12/12 for year ends) or YYYY-MM,YYYY-MM,...
The standard deviations of the likelihood come from --sigma and from the err_VARIABLE rows of
the factor tables (their default), as in the r3PG vignette's error_solling.csv.

--factors tables have the columns param_name,default,min,max (the vignette's param_solling.csv):
a row with a range is a factor, uniform over [min, max]; a row without one is fixed at its default
(an empty default keeps the stand's value). Names: parameters (alphaCx, alphaCx:SPECIES),
size_dist:NAME, initial:biom_stem[:SPECIES], site:asw_i, err_VARIABLE or sigma:VARIABLE.";

/// The subcommands of `threepg sensitivity`.
#[derive(Subcommand)]
pub enum Command {
    /// Morris elementary effects (mu, mu*, sigma) of the objectives on a stand.
    #[command(after_help = format!("Example:
  threepg sensitivity morris solling/ --factors param_solling.csv,error_solling.csv \\
      --observations observ_solling.csv --trajectories 1000 --levels 20 --output morris.csv --plot morris.png

{OBJECTIVE_HELP}"))]
    Morris {
        #[command(flatten)]
        stand: StandArgs,
        #[command(flatten)]
        design: MorrisDesign,
        #[command(flatten)]
        report: Report,
    },
    /// Sobol first-order and total indices (Saltelli 2010, Jansen 1999) of the objectives.
    #[command(after_help = format!("Example:
  threepg sensitivity sobol solling/ --factors param_solling.csv,error_solling.csv \\
      --observations observ_solling.csv --n 4096 --math fast --output sobol.csv --plot sobol.png

{OBJECTIVE_HELP}"))]
    Sobol {
        #[command(flatten)]
        stand: StandArgs,
        #[command(flatten)]
        design: SobolDesign,
        #[command(flatten)]
        report: Report,
    },
    /// Derivative-based measures (nu = E[(df/dx)^2], the bound on the total index) from
    /// reverse-mode gradients, with the factors of no effect and why.
    #[command(after_help = format!("Example:
  threepg sensitivity dgsm solling/ --factors param_solling.csv,error_solling.csv \\
      --observations observ_solling.csv --n 1000 --output dgsm.csv --plot dgsm.png

{OBJECTIVE_HELP}"))]
    Dgsm {
        #[command(flatten)]
        stand: StandArgs,
        #[command(flatten)]
        design: DgsmDesign,
        #[command(flatten)]
        report: Report,
    },
    /// Write a design (CSV, one column per factor, one row per point) to evaluate elsewhere.
    #[command(after_help = "Example:
  threepg sensitivity sample morris --factors ranges.csv --trajectories 100 --output design.csv
  (evaluate every row, write values.csv with one column per objective, then)
  threepg sensitivity analyze morris --factors ranges.csv --design design.csv --values values.csv")]
    Sample {
        #[command(subcommand)]
        method: SampleMethod,
    },
    /// Analyse a design and the objective values at its rows (CSV, one column per objective).
    #[command(after_help = "Example:
  threepg sensitivity analyze sobol --factors ranges.csv --design design.csv --values values.csv --plot sobol.svg")]
    Analyze {
        #[command(subcommand)]
        method: AnalyzeMethod,
    },
}

/// The method of `sample`.
#[derive(Subcommand)]
pub enum SampleMethod {
    /// Morris trajectories.
    Morris {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        design: MorrisDesign,
        #[command(flatten)]
        out: DesignOut,
    },
    /// Saltelli's design on a scrambled Sobol sequence (SALib's row layout).
    Sobol {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        design: SobolDesign,
        #[command(flatten)]
        out: DesignOut,
    },
    /// Points for DGSM (evaluate the value and the gradient at each).
    Dgsm {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        design: DgsmDesign,
        #[command(flatten)]
        out: DesignOut,
    },
}

/// The method of `analyze`.
#[derive(Subcommand)]
pub enum AnalyzeMethod {
    /// Morris measures of a trajectory design (threepg's, SALib's or R's).
    Morris {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        data: Evaluated,
        #[command(flatten)]
        report: Report,
    },
    /// Sobol indices of a Saltelli design.
    Sobol {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        data: Evaluated,
        /// The design has SALib's second-order rows (BA_i), as `sample sobol --second-order` writes.
        #[arg(long)]
        second_order: bool,
        #[command(flatten)]
        report: Report,
    },
    /// DGSM measures from values and gradients.
    Dgsm {
        #[command(flatten)]
        factors: FactorArgs,
        #[command(flatten)]
        data: Evaluated,
        /// The gradients, one file per objective (in the order of the --values columns): one
        /// column per factor (its name as header), one row per design row.
        #[arg(long, value_name = "FILE", required = true)]
        gradients: Vec<PathBuf>,
        #[command(flatten)]
        report: Report,
    },
}

/// The factor tables.
#[derive(Args)]
pub struct FactorArgs {
    /// Factor tables `param_name,default,min,max`, comma-separated or repeated (joined in order).
    #[arg(long, value_name = "FILE,...", value_delimiter = ',', required = true)]
    factors: Vec<PathBuf>,
    /// Accept a factor whose default lies outside its range (a warning instead of an error):
    /// the methods sample the range and never use a factor's default. The r3PG vignette's
    /// param_solling.csv needs it (SLA0, SLA1 and k).
    #[arg(long)]
    allow_outside_defaults: bool,
}

/// The stand and what to compute of it.
#[derive(Args)]
pub struct StandArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    factors: FactorArgs,
    /// An objective (see below); repeat for several.
    #[arg(long, value_name = "SPEC")]
    objective: Vec<String>,
    /// Observations for the log-likelihood (date, optional species, one column per variable).
    #[arg(long, value_name = "FILE")]
    observations: Option<PathBuf>,
    /// Standard deviations of observed variables, VARIABLE=SD,... (besides err_ rows).
    #[arg(long, value_name = "VAR=SD,...")]
    sigma: Option<String>,
    /// `exact`: every run bit for bit as r3PG; `fast`: vector exp/log/pow in any case (the
    /// same bits where they agree with the C library, else within 1e-12; gradients are always
    /// exact).
    #[arg(long, value_enum, default_value = "exact")]
    math: Math,
    /// Fail (exit 2) when any point of the design gives a non-finite objective, instead of
    /// dropping it (a trajectory, a Saltelli block, a DGSM point) and saying how many.
    #[arg(long)]
    strict: bool,
}

/// Morris design options.
#[derive(Args)]
pub struct MorrisDesign {
    /// Trajectories r.
    #[arg(long, default_value_t = 1000)]
    trajectories: usize,
    /// Grid levels p.
    #[arg(long, default_value_t = 20)]
    levels: usize,
    /// Jump in grid steps (default levels/2: SALib's p/(2(p-1)) of the range).
    #[arg(long)]
    jump: Option<usize>,
    /// Draw this many trajectories and keep the --trajectories most dispersed (Campolongo 2007).
    #[arg(long, value_name = "M")]
    pool: Option<usize>,
}

/// Sobol design options.
#[derive(Args)]
pub struct SobolDesign {
    /// Base points N (a power of two; N (k+2) runs, N (2k+2) with --second-order).
    #[arg(long, default_value_t = 1024)]
    n: usize,
    /// Also the rows for second-order indices (SALib's calc_second_order).
    #[arg(long)]
    second_order: bool,
}

/// DGSM design options.
#[derive(Args)]
pub struct DgsmDesign {
    /// Points (one gradient each).
    #[arg(long, default_value_t = 1000)]
    n: usize,
    /// Point placement.
    #[arg(long, value_enum, default_value = "sobol")]
    sampling: Sampling,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Sampling {
    /// A scrambled Sobol sequence.
    Sobol,
    /// Independent uniform points.
    Uniform,
}

/// Where a sampled design goes.
#[derive(Args)]
pub struct DesignOut {
    /// The design (CSV); standard output when absent or `-`.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Seed of the design (the same seed gives the same design on any machine and thread count).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// A design and its values, for `analyze`.
#[derive(Args)]
pub struct Evaluated {
    /// The design: one column per factor (the factor names as header, any order).
    #[arg(long, value_name = "FILE")]
    design: PathBuf,
    /// The objective values: one column per objective (header = names), one row per design row;
    /// NaN, Inf or an empty cell marks a failed evaluation.
    #[arg(long, value_name = "FILE")]
    values: PathBuf,
}

/// The result table, the figure and the bootstrap.
#[derive(Args)]
pub struct Report {
    /// The table; standard output when absent or `-`.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Also draw the result to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Picture size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
    /// Seed of the design (model commands) and of the bootstrap.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Bootstrap resamples of the confidence intervals.
    #[arg(long, default_value_t = 1000)]
    resamples: usize,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    conf_level: f64,
}

/// Runs a `threepg sensitivity` subcommand.
pub fn execute(command: &Command) -> Result<(), Failure> {
    match command {
        Command::Morris { stand, design, report } => {
            let mut outs = Outputs::new();
            let files = report.prepare(&mut outs)?;
            let stand = Stand::load(stand)?;
            let options = design.options(report.seed);
            let a = stand.analyse(report, |p, o| threepg_stand_sensitivity::morris(p, &options, o))?;
            write_morris(&outs, &files, stand.problem.problem(), stand.problem.objective_names(), &a.result)?;
            outs.commit()
        }
        Command::Sobol { stand, design, report } => {
            let mut outs = Outputs::new();
            let files = report.prepare(&mut outs)?;
            let stand = Stand::load(stand)?;
            let options = design.options(report.seed);
            let a = stand.analyse(report, |p, o| threepg_stand_sensitivity::sobol(p, &options, o))?;
            write_sobol(&outs, &files, stand.problem.problem(), stand.problem.objective_names(), &a.result)?;
            outs.commit()
        }
        Command::Dgsm { stand, design, report } => {
            let mut outs = Outputs::new();
            let files = report.prepare(&mut outs)?;
            let stand = Stand::load(stand)?;
            let options = design.options(report.seed);
            let a = stand.analyse(report, |p, o| threepg_stand_sensitivity::dgsm(p, &options, o))?;
            write_dgsm(&outs, &files, stand.problem.problem(), stand.problem.objective_names(), &a.result)?;
            outs.commit()
        }
        Command::Sample { method } => {
            let (factors, out) = match method {
                SampleMethod::Morris { factors, out, .. }
                | SampleMethod::Sobol { factors, out, .. }
                | SampleMethod::Dgsm { factors, out, .. } => (factors, out),
            };
            let mut outs = Outputs::new();
            let table = crate::file_output(&out.output).map(|p| outs.add(p)).transpose()?;
            let problem = factors.problem()?;
            let x = match method {
                SampleMethod::Morris { design, .. } => morris::sample(&problem, &design.options(out.seed)),
                SampleMethod::Sobol { design, .. } => sobol::sample(&problem, &design.options(out.seed)).map(|d| {
                    warn_sobol(&d.warnings);
                    d.x
                }),
                SampleMethod::Dgsm { design, .. } => dgsm::sample(&problem, &design.options(out.seed)),
            }
            .map_err(Failure::input)?;
            let names: Vec<String> = problem.names().iter().map(|s| s.to_string()).collect();
            write_with(&outs, table, |w| write_matrix(w, &names, &x))?;
            outs.commit()
        }
        Command::Analyze { method } => analyze(method),
    }
}

fn analyze(method: &AnalyzeMethod) -> Result<(), Failure> {
    let (factors, data, report) = match method {
        AnalyzeMethod::Morris { factors, data, report }
        | AnalyzeMethod::Sobol { factors, data, report, .. }
        | AnalyzeMethod::Dgsm { factors, data, report, .. } => (factors, data, report),
    };
    let mut outs = Outputs::new();
    let files = report.prepare(&mut outs)?;
    let problem = factors.problem()?;
    let names: Vec<String> = problem.names().iter().map(|s| s.to_string()).collect();
    let x = read_matrix(&data.design, Columns::Exactly(&names), false)?.1;
    let (objectives, y) = read_matrix(&data.values, Columns::Any, true)?;
    if y.rows() != x.rows() {
        return Err(Failure::input(format!(
            "{}: {} rows of values for the {} rows of the design {}",
            data.values.display(),
            y.rows(),
            x.rows(),
            data.design.display()
        )));
    }
    let design_error = |e: threepg_sensitivity::Error| Failure::input(format!("{}: {e}", data.design.display()));
    let bootstrap = report.bootstrap()?;
    match method {
        AnalyzeMethod::Morris { .. } => {
            let result = morris::analyze(&problem, &x, &y, &bootstrap).map_err(design_error)?;
            for (name, o) in objectives.iter().zip(&result.objectives) {
                if o.trajectories_dropped > 0 {
                    eprintln!("note: {name}: {} trajectories dropped (a non-finite value)", o.trajectories_dropped);
                }
            }
            write_morris(&outs, &files, &problem, &objectives, &result)?;
        }
        AnalyzeMethod::Sobol { second_order, .. } => {
            let result = sobol::analyze(&problem, &x, &y, *second_order, &bootstrap).map_err(design_error)?;
            warn_sobol(&result.warnings);
            write_sobol(&outs, &files, &problem, &objectives, &result)?;
        }
        AnalyzeMethod::Dgsm { gradients, .. } => {
            if gradients.len() != objectives.len() {
                return Err(Failure::input(format!(
                    "--gradients: {} files for the {} objectives of {} (one per objective, in column order)",
                    gradients.len(),
                    objectives.len(),
                    data.values.display()
                )));
            }
            let g = gradients
                .iter()
                .map(|p| {
                    let g = read_matrix(p, Columns::Exactly(&names), true)?.1;
                    if g.rows() != x.rows() {
                        return Err(Failure::input(format!(
                            "{}: {} rows for the {} rows of the design",
                            p.display(),
                            g.rows(),
                            x.rows()
                        )));
                    }
                    Ok(g)
                })
                .collect::<Result<Vec<_>, _>>()?;
            let result = dgsm::analyze(&problem, &x, &y, &g, &bootstrap).map_err(design_error)?;
            write_dgsm(&outs, &files, &problem, &objectives, &result)?;
        }
    }
    outs.commit()
}

fn warn_sobol(warnings: &[sobol::Warning]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

impl FactorArgs {
    /// The joined tables as a parameter space.
    fn space(&self) -> Result<ParameterSpace, Failure> {
        read_space(&self.factors, self.allow_outside_defaults, "the sensitivity methods sample the range")
    }

    /// The factors alone (for `sample` and `analyze`, which run no model).
    fn problem(&self) -> Result<Problem, Failure> {
        let space = self.space()?;
        let factors = space.factors().iter().map(|f| Factor::new(f.name.clone(), f.lower, f.upper)).collect();
        Problem::new(factors).map_err(|e| Failure::input(format!("--factors: {e}")))
    }
}

impl MorrisDesign {
    fn options(&self, seed: u64) -> morris::MorrisOptions {
        morris::MorrisOptions {
            levels: self.levels,
            jump: self.jump,
            trajectories: self.trajectories,
            pool: self.pool,
            seed,
        }
    }
}

impl SobolDesign {
    fn options(&self, seed: u64) -> sobol::SobolOptions {
        sobol::SobolOptions { n: self.n, second_order: self.second_order, scramble: true, seed }
    }
}

impl DgsmDesign {
    fn options(&self, seed: u64) -> dgsm::DgsmOptions {
        let sampling = match self.sampling {
            Sampling::Sobol => dgsm::DgsmSampling::Sobol,
            Sampling::Uniform => dgsm::DgsmSampling::Uniform,
        };
        dgsm::DgsmOptions { n: self.n, sampling, seed }
    }
}

/// The outputs of a report, added before any work.
struct Files {
    table: Option<Output>,
    plot: Option<Output>,
    size: Option<String>,
}

impl Report {
    fn prepare(&self, outs: &mut Outputs) -> Result<Files, Failure> {
        if let Some(p) = &self.plot {
            crate::check_plot_path(p)?;
        }
        let table = crate::file_output(&self.output).map(|p| outs.add(p)).transpose()?;
        let plot = self.plot.as_deref().map(|p| outs.add(p)).transpose()?;
        Ok(Files { table, plot, size: self.size.clone() })
    }

    fn bootstrap(&self) -> Result<BootstrapOptions, Failure> {
        if !(self.conf_level > 0.0 && self.conf_level < 1.0) {
            return Err(Failure::input(format!("--conf-level: {} is not between 0 and 1", self.conf_level)));
        }
        Ok(BootstrapOptions { num_resamples: self.resamples, conf_level: self.conf_level, seed: self.seed })
    }
}

/// The factor or prior tables `paths`, joined in order. A default outside its range is an error
/// unless `allow` (then a warning saying that `use`, e.g. "the sensitivity methods sample the
/// range", so that the default is not used).
pub(crate) fn read_space(paths: &[PathBuf], allow: bool, why_unused: &str) -> Result<ParameterSpace, Failure> {
    let outside = if allow { OutsideDefault::Allow } else { OutsideDefault::Error };
    let mut space = ParameterSpace::default();
    for path in paths {
        let table = ParameterSpace::read_with(path, outside)
            .map_err(|e| Failure::input(e.with_outside_hint(why_unused, "--allow-outside-defaults")))?;
        space = space.join(table).map_err(Failure::input)?;
    }
    for w in space.outside_default_warnings() {
        eprintln!("warning: {w}");
    }
    Ok(space)
}

/// A stand with its factors and objectives, ready to evaluate designs.
struct Stand {
    problem: StandProblem,
    strict: bool,
}

impl Stand {
    fn load(args: &StandArgs) -> Result<Self, Failure> {
        let options = args.input.run_options()?;
        let inputs = crate::load(&args.input)?;
        let space = args.factors.space()?;
        let likelihood = match &args.observations {
            Some(path) => {
                let points = crate::observations(path, &inputs)?.points;
                Some(likelihood(points, args.sigma.as_deref(), &space)?)
            }
            None if args.sigma.is_some() => return Err(Failure::input("--sigma needs --observations")),
            None => None,
        };
        let named = threepg_stand_sensitivity::parse_objectives(&args.objective, &inputs, likelihood.as_ref())
            .map_err(|e| Failure::input(format!("--objective {e}")))?;
        let kernel = args.math.kernel();
        let problem = StandProblem::new(&inputs, &named, &space, options, kernel).map_err(Failure::input)?;
        Ok(Stand { problem, strict: args.strict })
    }

    /// Runs the analysis `method` with a progress bar, and shows its warnings and notes.
    fn analyse<R>(
        &self,
        report: &Report,
        method: impl FnOnce(&StandProblem, &AnalysisOptions) -> Result<Analysis<R>, AnalysisError>,
    ) -> Result<Analysis<R>, Failure> {
        let progress = Progress::new(0);
        let update = |done: usize, total: usize| progress.update_of(done, total);
        let eval = EvalOptions { bulk: Bulk::default(), chunk: 0, progress: Some(&update), blocks: None };
        let options = AnalysisOptions { eval, bootstrap: report.bootstrap()?, strict: self.strict };
        let a = method(&self.problem, &options).map_err(|e| match e {
            AnalysisError::NotFinite { .. } => Failure::input(format!("--strict: {e}")),
            e => Failure::input(e),
        });
        progress.finish();
        let a = a?;
        for w in &a.warnings {
            eprintln!("warning: {w}");
        }
        for n in &a.notes {
            eprintln!("note: {n}");
        }
        Ok(a)
    }
}

/// The log-likelihood of `points`, with the standard deviations of `--sigma` and of the
/// `err_VARIABLE` / `sigma:VARIABLE` rows of the factor tables (their defaults).
pub(crate) fn likelihood(
    points: Vec<threepg_core::Observation>,
    sigma: Option<&str>,
    space: &ParameterSpace,
) -> Result<threepg_diff::LogLikelihood, Failure> {
    let pairs = crate::gradient::sigma_pairs(sigma).map_err(Failure::input)?;
    let (ll, unused) = threepg_problem::likelihood::likelihood(points, &pairs, space)
        .map_err(|e| Failure::input(crate::gradient::sigma_error(e)))?;
    crate::gradient::note_unused(&unused);
    Ok(ll)
}

/// Which columns a CSV matrix must have.
enum Columns<'a> {
    /// These names (any order; the matrix comes back in this order).
    Exactly(&'a [String]),
    /// Any non-empty header.
    Any,
}

/// Reads a numeric CSV with a header: the column names and the values. `nonfinite`: NaN, Inf
/// and empty cells are accepted (as NaN or ±Inf); otherwise every value must be finite.
fn read_matrix(path: &Path, columns: Columns, nonfinite: bool) -> Result<(Vec<String>, Matrix), Failure> {
    let file = path.display();
    let text =
        std::fs::read_to_string(path).map_err(|e| Failure::input(format!("{file}: {}", crate::files::describe(&e))))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let header: Vec<String> = match lines.next() {
        Some((_, l)) => l.split(',').map(|h| h.trim().trim_matches('"').to_string()).collect(),
        None => return Err(Failure::input(format!("{file}: empty file (a header row is expected)"))),
    };
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() || header[..i].contains(h) {
            return Err(Failure::input(format!(
                "{file}, row 1, column {}: {}",
                i + 1,
                if h.is_empty() { "empty column name".to_string() } else { format!("`{h}` is used twice") }
            )));
        }
    }
    let order: Vec<usize> = match columns {
        Columns::Any => (0..header.len()).collect(),
        Columns::Exactly(names) => {
            if let Some(extra) = header.iter().find(|h| !names.contains(h)) {
                return Err(Failure::input(format!(
                    "{file}, row 1: column `{extra}` is not a factor of --factors ({})",
                    names.join(", ")
                )));
            }
            let missing: Vec<&str> = names.iter().filter(|n| !header.contains(n)).map(String::as_str).collect();
            if !missing.is_empty() {
                return Err(Failure::input(format!(
                    "{file}, row 1: no column for the factor{} {}",
                    if missing.len() == 1 { "" } else { "s" },
                    missing.join(", ")
                )));
            }
            names.iter().map(|n| header.iter().position(|h| h == n).unwrap_or(0)).collect()
        }
    };
    let mut data = Vec::new();
    let mut rows = 0;
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(|c| c.trim().trim_matches('"')).collect();
        if cells.len() != header.len() {
            return Err(Failure::input(format!(
                "{file}, row {}: {} cells for {} columns",
                i + 1,
                cells.len(),
                header.len()
            )));
        }
        for &c in &order {
            let cell = cells[c];
            let value = match cell {
                "" | "NA" | "NaN" | "nan" if nonfinite => f64::NAN,
                "Inf" | "inf" if nonfinite => f64::INFINITY,
                "-Inf" | "-inf" if nonfinite => f64::NEG_INFINITY,
                _ => cell.parse::<f64>().ok().filter(|v| v.is_finite() || nonfinite).ok_or_else(|| {
                    Failure::input(format!(
                        "{file}, row {}, column \"{}\": `{cell}` is not a {}number",
                        i + 1,
                        header[c],
                        if nonfinite { "" } else { "finite " }
                    ))
                })?,
            };
            data.push(value);
        }
        rows += 1;
    }
    let names = order.iter().map(|&c| header[c].clone()).collect();
    let matrix = Matrix::new(rows, order.len(), data).map_err(Failure::internal)?;
    Ok((names, matrix))
}

/// A header of names and one row per matrix row.
fn write_matrix(w: &mut dyn Write, names: &[String], x: &Matrix) -> std::io::Result<()> {
    writeln!(w, "{}", names.iter().map(|n| csv_field(n)).collect::<Vec<_>>().join(","))?;
    for row in x.iter_rows() {
        writeln!(w, "{}", row.iter().map(|&v| number(v)).collect::<Vec<_>>().join(","))?;
    }
    Ok(())
}

/// Writes `write` to output `table` of `outs`, or to standard output.
fn write_with(
    outs: &Outputs,
    table: Option<Output>,
    write: impl Fn(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Failure> {
    match table {
        Some(t) => outs.write(t, |w| write(w)),
        None => write_stdout(write),
    }
}

/// A result table: `objective` first when there are several, then `factor` and the result's
/// columns ([`ResultTable`]).
fn write_table<R: ResultTable>(
    outs: &Outputs,
    files: &Files,
    problem: &Problem,
    objectives: &[String],
    result: &R,
) -> Result<(), Failure> {
    let several = objectives.len() > 1;
    write_with(outs, files.table, |w| {
        writeln!(w, "{}factor,{}", if several { "objective," } else { "" }, R::COLUMNS.join(","))?;
        for (o, name) in objectives.iter().enumerate() {
            for (j, f) in problem.factors().iter().enumerate() {
                let cells: Vec<String> = result.row(o, j).into_iter().map(number).collect();
                let lead = if several { format!("{},", csv_field(name)) } else { String::new() };
                writeln!(w, "{lead}{},{}", csv_field(&f.name), cells.join(","))?;
            }
        }
        Ok(())
    })
}

/// Draws `panels` into the figure output, if any.
fn draw(outs: &Outputs, files: &Files, problem: &Problem, panels: Vec<Panel>, bars: bool) -> Result<(), Failure> {
    let Some(pic) = files.plot else { return Ok(()) };
    let size = match &files.size {
        Some(_) => crate::parse_size(files.size.as_deref(), 1)?,
        None => figure::default_size(panels.len(), bars),
    };
    let names: Vec<String> = problem.names().iter().map(|s| s.to_string()).collect();
    figure::draw(outs.path(pic), outs.shown(pic), &names, &panels, size).map_err(Failure::internal)
}

fn write_morris(
    outs: &Outputs,
    files: &Files,
    problem: &Problem,
    objectives: &[String],
    r: &morris::MorrisResult,
) -> Result<(), Failure> {
    write_table(outs, files, problem, objectives, r)?;
    let panels = objectives
        .iter()
        .zip(&r.objectives)
        .map(|(name, x)| Panel {
            title: format!("Morris: {name} ({} trajectories)", x.trajectories_used),
            kind: Kind::Plane { mu_star: x.stats.mu_star.clone(), sigma: x.stats.sigma.clone() },
        })
        .collect();
    draw(outs, files, problem, panels, false)
}

fn write_sobol(
    outs: &Outputs,
    files: &Files,
    problem: &Problem,
    objectives: &[String],
    r: &sobol::SobolResult,
) -> Result<(), Failure> {
    write_table(outs, files, problem, objectives, r)?;
    let panels = objectives
        .iter()
        .zip(&r.objectives)
        .map(|(name, x)| Panel {
            title: format!("Sobol: {name} (N = {})", x.base_rows_used),
            kind: Kind::Bars(vec![
                Bars { label: "ST", values: x.st.clone(), conf: x.st_conf.clone() },
                Bars { label: "S1", values: x.s1.clone(), conf: x.s1_conf.clone() },
            ]),
        })
        .collect();
    draw(outs, files, problem, panels, true)
}

fn write_dgsm(
    outs: &Outputs,
    files: &Files,
    problem: &Problem,
    objectives: &[String],
    r: &dgsm::DgsmResult,
) -> Result<(), Failure> {
    write_table(outs, files, problem, objectives, r)?;
    let panels = objectives
        .iter()
        .zip(&r.objectives)
        .map(|(name, x)| {
            // the interval of ST_upper: that of nu, scaled as nu is
            let conf = (0..x.nu.len())
                .map(|j| if x.nu[j] == 0.0 { 0.0 } else { x.nu_conf[j] * x.st_upper[j] / x.nu[j] })
                .collect();
            Panel {
                title: format!("DGSM: {name} ({} points)", x.points_used),
                kind: Kind::Bars(vec![Bars { label: "ST_upper", values: x.st_upper.clone(), conf }]),
            }
        })
        .collect();
    draw(outs, files, problem, panels, true)
}
