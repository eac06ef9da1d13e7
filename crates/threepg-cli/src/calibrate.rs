//! `threepg calibrate INPUT --observations OBS [--stand INPUT=OBS ...] --priors TABLES --method
//! adam|lbfgs|dezs|nuts`: point estimates (from one or many starts) or posterior draws of the
//! parameters in the prior tables, against the Gaussian log-likelihood of the observations of
//! one stand or of several sharing the parameters (their sigmas shared or per stand). The methods are
//! `threepg-calibration`'s, the log density the problem layer's 3-PG objective; this module
//! parses, calls and writes.

use crate::batch::Math;
use crate::files::Outputs;
use crate::output::{csv_field, number};
use crate::{Failure, InputArgs};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use threepg_calibration::adam::AdamOptions;
use threepg_calibration::arviz::{write_zarr, Observed};
use threepg_calibration::lbfgs::LbfgsOptions;
use threepg_calibration::nuts::{MassMatrix, NutsOptions, NutsProgress};
use threepg_calibration::optimise::{Method as Optimiser, Stopping};
use threepg_calibration::summary::Summary;
use threepg_calibration::{Chain, Draws};
use threepg_core::{Inputs, Observation};
use threepg_problem::Bulk;
use threepg_stand_calibration::sample::{self, Checkpoint, Dezs, DezsRun, Init, Sampled};
use threepg_stand_calibration::{
    estimate, CalibrationProblem, Error, EstimateOptions, FirstStart, Kind, SigmaSharing as Sharing, Stand,
};

/// The calibration methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Adam gradient ascent (a point estimate).
    Adam,
    /// L-BFGS with a Moré–Thuente line search (a point estimate).
    Lbfgs,
    /// Differential-evolution MCMC with a past-states archive and snooker updates (posterior
    /// draws, no gradient).
    Dezs,
    /// The no-U-turn sampler (posterior draws, with the gradient).
    Nuts,
}

/// What a point estimate maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimateKind {
    /// Maximum a posteriori: likelihood times prior.
    Map,
    /// Maximum likelihood within the prior ranges.
    Mle,
}

/// Whether several stands share their error sigmas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SigmaSharing {
    /// One sigma per observed variable for all stands.
    Shared,
    /// Every stand its own sigmas: the err_ rows are copied per stand as err_VARIABLE@STAND.
    PerStand,
}

/// Where the first start (optimisers) lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StartAt {
    /// The centre of every range.
    Centre,
    /// The `default` column of the prior tables.
    Defaults,
}

/// Where the samplers' chains start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InitArg {
    /// Prior draws (DEzs) or the middle half of every range (NUTS).
    Prior,
    /// Draws of the Laplace approximation at the posterior's mode (found by L-BFGS).
    Laplace,
}

/// The samplers' start of the arguments.
fn init(args: &CalibrateArgs) -> Init {
    match args.init {
        InitArg::Prior => Init::Prior,
        InitArg::Laplace => Init::Laplace,
    }
}

/// The mass matrix NUTS adapts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MassMatrixArg {
    /// One scale per coordinate.
    Diag,
    /// Diagonal plus the low-rank directions of strongest correlation (nutpie's low-rank).
    LowRank,
}

/// `threepg calibrate`'s arguments.
#[derive(Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Observations: a `date` column (YYYY-MM), optionally `species`, one column per output
    /// variable (the r3PG vignette's observ_solling.csv).
    #[arg(long, value_name = "FILE")]
    observations: PathBuf,
    /// Prior tables `param_name,default,min,max[,mean,sd]`, comma-separated or repeated: a row
    /// with a range is calibrated (uniform prior, or a normal truncated to the range with mean
    /// and sd), a row without one is fixed. err_VARIABLE rows are the error sigmas.
    #[arg(long, value_name = "FILE,...", value_delimiter = ',', required = true)]
    priors: Vec<PathBuf>,
    /// Accept a prior whose default lies outside its range (a warning; such a default cannot be
    /// a start).
    #[arg(long)]
    allow_outside_defaults: bool,
    /// Calibrate only these rows of the tables (default: every row with a range); the others
    /// are fixed at their defaults.
    #[arg(long, value_name = "NAME,...", value_delimiter = ',')]
    parameters: Vec<String>,
    /// Another stand calibrated with the same parameters, INPUT=OBSERVATIONS (its input folder
    /// or workbook, and its observations); repeat for more stands. --settings and the other input
    /// options apply to every stand. The stands are labelled by their folder or file names.
    #[arg(long = "stand", value_name = "INPUT=OBSERVATIONS")]
    stands: Vec<String>,
    /// With several stands: one error sigma per observed variable for all of them, or one per
    /// stand.
    #[arg(long, value_enum, default_value = "shared")]
    sigmas: SigmaSharing,
    /// Leave out observations outside the simulated months (with a note) instead of failing.
    #[arg(long)]
    ignore_outside: bool,
    /// Standard deviations of observed variables without an err_ row, VARIABLE=SD,....
    #[arg(long, value_name = "VAR=SD,...")]
    sigma: Option<String>,
    /// The method.
    #[arg(long, value_enum)]
    method: Method,
    /// Optimisers: maximum a posteriori or maximum likelihood.
    #[arg(long, value_enum, default_value = "map")]
    estimate: EstimateKind,
    /// Optimisers: starts, the first at --start and the others drawn from the prior, run in
    /// parallel.
    #[arg(long, default_value_t = 1)]
    starts: usize,
    /// Optimisers: the first start.
    #[arg(long, value_enum, default_value = "centre")]
    start: StartAt,
    /// Iterations: optimiser steps (adam 10000, lbfgs 2000) or DEzs generations (10000).
    #[arg(long)]
    iterations: Option<u64>,
    /// Adam's learning rate (a step length in the logit coordinates of the ranges).
    #[arg(long, default_value_t = 1e-3)]
    learning_rate: f64,
    /// L-BFGS: past steps kept to approximate the inverse Hessian.
    #[arg(long, default_value_t = LbfgsOptions::default().memory)]
    memory: usize,
    /// Optimisers: stop when the gradient norm (logit coordinates) is at most this.
    #[arg(long, default_value_t = 1e-6)]
    gradient_tolerance: f64,
    /// Optimisers: stop when the objective (L-BFGS: the best so far) changed by at most this,
    /// relative, over each of the last --window iterations (0: never; default: lbfgs 1e-8, adam
    /// never).
    #[arg(long)]
    relative_tolerance: Option<f64>,
    /// Optimisers: the iterations over which --relative-tolerance is measured.
    #[arg(long, default_value_t = Stopping::default().window)]
    window: usize,
    /// Samplers: chains (dezs 3, nuts 4).
    #[arg(long)]
    chains: Option<usize>,
    /// NUTS: tuning draws per chain.
    #[arg(long, default_value_t = 1000)]
    tune: u64,
    /// NUTS: draws kept per chain.
    #[arg(long, default_value_t = 1000)]
    draws: u64,
    /// Samplers: where the chains (and DEzs's archive) start.
    #[arg(long, value_enum, default_value = "prior")]
    init: InitArg,
    /// NUTS: the mass matrix adapted in tuning.
    #[arg(long, value_enum, default_value = "diag")]
    mass_matrix: MassMatrixArg,
    /// DEzs: generations not kept (default: the first half, or the burn-in of the checkpoint
    /// resumed).
    #[arg(long)]
    burnin: Option<u64>,
    /// DEzs: keep the draws of every --thin-th generation after the burn-in.
    #[arg(long, default_value_t = 1)]
    thin: u64,
    /// The seed of every random stream.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// DEzs: write the sampler's state to FILE every --checkpoint-every generations, and resume
    /// from it when it exists (the draws are those of an uninterrupted run).
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// DEzs: generations between checkpoints.
    #[arg(long, default_value_t = 1000)]
    checkpoint_every: u64,
    /// Samplers: a figure of every chain's trace and the marginal histograms (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// The folder of the results (created).
    #[arg(long, short, default_value = "calibration")]
    output_dir: PathBuf,
    /// `exact`: every run bit for bit as r3PG; `fast`: vector exp/log/pow for DEzs's batches
    /// in any case (the same bits where they agree with the C library, else within 1e-12;
    /// gradients are always exact).
    #[arg(long, value_enum, default_value = "exact")]
    math: Math,
}

/// A stand's label: its folder or file name.
fn label_of(input: &Path) -> String {
    let name = input.file_stem().or(input.file_name()).map(|n| n.to_string_lossy().into_owned());
    name.filter(|n| !n.is_empty() && n != ".").unwrap_or_else(|| input.display().to_string())
}

/// The stands (INPUT or --example with --observations, then every --stand), their
/// observations and the calibrated space of the prior tables.
fn load(args: &CalibrateArgs) -> Result<CalibrationProblem, Failure> {
    let options = args.input.run_options()?;
    let space = crate::sensitivity::read_space(
        &args.priors,
        args.allow_outside_defaults,
        "the calibration methods start from the centre or from prior draws",
    )?;
    let space = if args.parameters.is_empty() {
        space
    } else {
        space.select(&args.parameters).map_err(|e| Failure::input(format!("--parameters: {e}")))?
    };
    let first_label = args.input.input.as_deref().filter(|_| !args.input.example).map_or("example".into(), label_of);
    let mut given = vec![(first_label, args.input.clone(), args.observations.clone())];
    for spec in &args.stands {
        let Some((input, obs)) = spec.split_once('=').filter(|(i, o)| !i.is_empty() && !o.is_empty()) else {
            return Err(Failure::input(format!("--stand `{spec}`: expected INPUT=OBSERVATIONS")));
        };
        let input = PathBuf::from(input);
        let stand_args = InputArgs { input: Some(input.clone()), example: false, ..args.input.clone() };
        given.push((label_of(&input), stand_args, PathBuf::from(obs)));
    }
    let mut stands = Vec::with_capacity(given.len());
    for (label, input_args, obs) in given {
        let inputs = crate::load(&input_args)?;
        let observations = read_observations(&obs, &inputs, args.ignore_outside)?;
        stands.push(Stand { label, inputs, observations });
    }
    let sigmas = crate::gradient::sigma_pairs(args.sigma.as_deref()).map_err(Failure::input)?;
    let sharing = match args.sigmas {
        SigmaSharing::Shared => Sharing::Shared,
        SigmaSharing::PerStand => Sharing::PerStand,
    };
    let kernel = args.math.kernel();
    let problem = CalibrationProblem::new(stands, space, &sigmas, sharing, options, kernel).map_err(failure)?;
    crate::gradient::note_unused(problem.unused());
    Ok(problem)
}

/// A calibration error as the command line reports it: with the option it concerns.
fn failure(e: Error) -> Failure {
    match e {
        Error::NothingToCalibrate | Error::Priors(_) => Failure::input(format!("--priors: {e}")),
        Error::SameLabel(_) => Failure::input(format!("--stand: {e} (labels are the folder or file names)")),
        Error::Sigma(m) => Failure::input(crate::gradient::sigma_error(m)),
        Error::DefaultStart { .. } => Failure::input(format!("--start defaults: {e}")),
        Error::Burnin { .. } => Failure::input(format!("--burnin: {e}")),
        Error::Method(e) => calibration_error(e),
        Error::Eval(e) if !e.is_recoverable() => Failure::internal(e),
        e => Failure::input(e),
    }
}

/// The observations, all inside the simulated months: one outside is an error, or with
/// `ignore_outside` left out with a note.
fn read_observations(path: &Path, inputs: &Inputs<f64>, ignore_outside: bool) -> Result<Vec<Observation>, Failure> {
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let points = threepg_io::read_observations(path, &names).map_err(Failure::input)?;
    let kept = threepg_stand_calibration::simulated(points, inputs, ignore_outside).map_err(|e| {
        let hint =
            if matches!(e, Error::Outside { .. }) { " (--ignore-outside leaves such observations out)" } else { "" };
        Failure::input(format!("{}: {e}{hint}", path.display()))
    })?;
    if kept.left_out > 0 {
        eprintln!(
            "note: {}: {} observations outside {} to {} left out",
            path.display(),
            kept.left_out,
            kept.first,
            kept.last
        );
    }
    Ok(kept.observations)
}

/// When to recompute a running R-hat for a progress bar. It ranks every draw so far, so it
/// runs only for a visible bar, and at most once a second or, as the draws grow, once per 20
/// times its own last cost (≤ 5 % of the run).
struct Throttle {
    visible: bool,
    next: Mutex<Option<std::time::Instant>>,
}

impl Throttle {
    fn new(bar: &ProgressBar) -> Self {
        Throttle { visible: !bar.is_hidden(), next: Mutex::new(None) }
    }

    /// Runs `f` if it is due, and times it.
    fn run(&self, f: impl FnOnce()) {
        if !self.visible {
            return;
        }
        let mut next = lock(&self.next);
        let start = std::time::Instant::now();
        if matches!(*next, Some(t) if start < t) {
            return;
        }
        f();
        *next = Some(std::time::Instant::now() + (20 * start.elapsed()).max(std::time::Duration::from_secs(1)));
    }
}

/// The lock's value, also after a panic elsewhere (a progress display has nothing to protect).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A running R-hat as a progress bar shows it (`–` until there are 4 draws per chain).
fn shown(r_hat: f64) -> String {
    if r_hat.is_nan() {
        "–".into()
    } else {
        format!("{r_hat:.3}")
    }
}

/// A progress bar on standard error when it is a terminal.
fn bar(total: u64, unit: &str) -> ProgressBar {
    let target =
        if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    let template = format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left) {{msg}}");
    bar.set_style(ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar
}

fn calibration_error(e: threepg_calibration::CalibrationError) -> Failure {
    use threepg_calibration::CalibrationError as E;
    match e {
        E::Eval(e) if !e.is_recoverable() => Failure::internal(e),
        E::Optimiser(_) | E::Sampler(_) => Failure::internal(e),
        e => Failure::input(e),
    }
}

/// Runs `threepg calibrate`.
pub fn execute(args: &CalibrateArgs) -> Result<(), Failure> {
    if args.checkpoint.is_some() && args.method != Method::Dezs {
        return Err(Failure::input("--checkpoint: only the DEzs sampler writes checkpoints (the long runs)"));
    }
    if let Some(p) = &args.plot {
        if matches!(args.method, Method::Adam | Method::Lbfgs) {
            return Err(Failure::input("--plot: the trace figure is for the samplers (dezs, nuts)"));
        }
        crate::check_plot_path(p)?;
    }
    let counts = [
        ("--starts", args.starts as u64),
        ("--memory", args.memory as u64),
        ("--window", args.window as u64),
        ("--thin", args.thin),
    ];
    for (option, value) in counts {
        if value == 0 {
            return Err(Failure::input(format!("{option} must be at least 1")));
        }
    }
    std::fs::create_dir_all(&args.output_dir)
        .map_err(|e| Failure::input(format!("{}: {}", args.output_dir.display(), crate::files::describe(&e))))?;
    let problem = load(args)?;
    let mut outs = Outputs::new();
    let started = std::time::Instant::now();
    let written = match args.method {
        Method::Adam | Method::Lbfgs => optimise_and_write(args, &problem, &mut outs, started).map(|()| true)?,
        Method::Dezs | Method::Nuts => sample_and_write(args, &problem, &mut outs, started)?,
    };
    // (without results the prepared outputs are dropped, which removes them)
    if written {
        outs.commit()
    } else {
        Ok(())
    }
}

/// The point estimate's settings of the arguments.
fn estimate_options(args: &CalibrateArgs) -> EstimateOptions {
    let stopping = |default: Stopping| Stopping {
        max_iterations: args.iterations.map_or(default.max_iterations, |i| i as usize),
        max_evaluations: 0,
        gradient_norm: args.gradient_tolerance,
        relative_change: args.relative_tolerance.unwrap_or(default.relative_change),
        window: args.window,
    };
    let method = match args.method {
        Method::Adam => Optimiser::Adam(AdamOptions {
            learning_rate: args.learning_rate,
            stopping: stopping(AdamOptions::default().stopping),
            ..Default::default()
        }),
        _ => {
            Optimiser::Lbfgs(LbfgsOptions { memory: args.memory, stopping: stopping(LbfgsOptions::default().stopping) })
        }
    };
    EstimateOptions {
        kind: match args.estimate {
            EstimateKind::Map => Kind::Map,
            EstimateKind::Mle => Kind::Mle,
        },
        method,
        first: match args.start {
            StartAt::Centre => FirstStart::Centre,
            StartAt::Defaults => FirstStart::Defaults,
        },
        starts: args.starts,
        seed: args.seed,
        bulk: Bulk::default(),
    }
}

fn optimise_and_write(
    args: &CalibrateArgs,
    problem: &CalibrationProblem,
    outs: &mut Outputs,
    started: std::time::Instant,
) -> Result<(), Failure> {
    let space = problem.space();
    let table = outs.add(&args.output_dir.join("estimate.csv"))?;
    let runs = outs.add(&args.output_dir.join("starts.csv"))?;
    let result = estimate(problem, &estimate_options(args)).map_err(failure)?;
    let (best, x) = (result.best(), &result.x);
    outs.write(table, |w| {
        writeln!(w, "parameter,estimate,start,min,max,loglik_gradient")?;
        for (i, f) in space.factors().iter().enumerate() {
            let start = result.starts[result.best_start][i];
            writeln!(
                w,
                "{},{},{},{},{},{}",
                csv_field(&f.name),
                number(x[i]),
                number(start),
                number(f.lower),
                number(f.upper),
                number(result.gradient[i])
            )?;
        }
        Ok(())
    })?;
    outs.write(runs, |w| {
        write!(w, "start,objective,loglik,iterations,evaluations,stop")?;
        for f in space.factors() {
            write!(w, ",{}", csv_field(&f.name))?;
        }
        writeln!(w)?;
        for (i, r) in result.per_start(problem).enumerate() {
            match r {
                Ok((o, xi, ll)) => {
                    write!(w, "{i},{},{},{},{},{}", number(o.value), number(ll), o.iterations, o.evaluations, o.stop)?;
                    for v in xi {
                        write!(w, ",{}", number(v))?;
                    }
                }
                Err(e) => write!(w, "{i},NaN,NaN,0,0,{}", csv_field(&e))?,
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    let loglik = result.loglik;
    let value = match args.estimate {
        EstimateKind::Map => format!("log posterior {:.6}, log-likelihood {loglik:.6}", result.value),
        EstimateKind::Mle => format!("log-likelihood {loglik:.6}"),
    };
    let n = result.starts.len();
    println!(
        "{:?}: best of {n} start{} (start {}): {value}, {} iterations, stopped by {}",
        args.method,
        if n == 1 { "" } else { "s" },
        result.best_start,
        best.iterations,
        best.stop
    );
    println!(
        "{} evaluations of value and gradient in {:.2} s",
        result.runs.evaluations(),
        started.elapsed().as_secs_f64()
    );
    report_rmse(problem, x, &result.starts[0])?;
    report_flat(&result.not_identified);
    println!("written: {}", args.output_dir.join("estimate.csv").display());
    Ok(())
}

fn report_rmse(problem: &CalibrationProblem, x: &[f64], start: &[f64]) -> Result<(), Failure> {
    let (at_start, at_x) = (problem.rmse(start).map_err(failure)?, problem.rmse(x).map_err(failure)?);
    println!("RMSE against the observations (variable: first start -> estimate, n):");
    for ((name, s, n), (_, e, _)) in at_start.iter().zip(&at_x) {
        println!("  {name}: {s:.4} -> {e:.4} ({n})");
    }
    Ok(())
}

fn report_flat(flat: &[String]) {
    if !flat.is_empty() {
        eprintln!(
            "note: not identified by the observations (zero likelihood gradient at the start and at the estimate): {}",
            flat.join(", ")
        );
    }
}

/// Samples and writes the results; `false` when there are no draws to write yet.
fn sample_and_write(
    args: &CalibrateArgs,
    problem: &CalibrationProblem,
    outs: &mut Outputs,
    started: std::time::Instant,
) -> Result<bool, Failure> {
    let draws_file = outs.add(&args.output_dir.join("draws.csv"))?;
    let picture = args.plot.as_deref().map(|p| outs.add(p)).transpose()?;
    let summary_file = outs.add(&args.output_dir.join("summary.csv"))?;
    let sampled = match args.method {
        Method::Nuts => Some(run_nuts(args, problem)?),
        _ => run_dezs(args, problem)?,
    };
    let Some((Sampled { draws: natural, evaluations }, extra)) = sampled else {
        // a DEzs run stopped within its burn-in, to be resumed from its checkpoint
        eprintln!("note: no draws yet (every generation so far is in the burn-in): the checkpoint is written; resume with more --iterations");
        return Ok(false);
    };
    let table = Summary::new(&natural);
    if let Some(pic) = picture {
        crate::calibration_plot::traces(outs.path(pic), outs.shown(pic), &natural).map_err(Failure::internal)?;
    }
    outs.write(draws_file, |w| w.write_all(natural.to_csv().as_bytes()))?;
    outs.write(summary_file, |w| w.write_all(table.to_csv().as_bytes()))?;
    let observed = Observed { variables: problem.observed_variables() };
    let store = args.output_dir.join("posterior.zarr");
    let mut attributes = vec![
        ("inference_library", "threepg".to_string()),
        ("inference_library_version", env!("CARGO_PKG_VERSION").to_string()),
        ("sampling_method", format!("{:?}", args.method).to_lowercase()),
        ("seed", args.seed.to_string()),
    ];
    attributes.extend(crate::output::run_metadata(problem.options()));
    write_zarr(&store, &natural, Some(&observed), &attributes).map_err(calibration_error)?;
    crate::files::write_stdout(|w| print_summary(w, &table))?;
    println!(
        "{:?}: {} chains x {} draws, {evaluations} evaluations in {:.1} s{extra}",
        args.method,
        natural.chains.len(),
        natural.draws(),
        started.elapsed().as_secs_f64()
    );
    let worst = table.rows.iter().map(|r| r.r_hat).fold(f64::NAN, f64::max);
    let least = table.rows.iter().map(|r| r.ess_bulk).fold(f64::NAN, f64::min);
    println!("max R-hat {worst:.4}, min bulk ESS {least:.0}");
    if worst.is_nan() || worst > 1.01 {
        eprintln!("warning: R-hat above 1.01: the chains have not converged (run longer)");
    }
    let best = sample::best_draw(&natural);
    let centre = problem.space().centre();
    report_rmse(problem, &best, &centre)?;
    report_flat(&problem.not_identified(&[&centre, &best]));
    println!("written: {} (draws.csv, summary.csv, posterior.zarr)", args.output_dir.display());
    Ok(true)
}

/// The summary as an aligned table (as `arviz.summary` prints it).
fn print_summary(w: &mut dyn Write, table: &Summary) -> std::io::Result<()> {
    let width = table.rows.iter().map(|r| r.name.len()).max().unwrap_or(0).max(9);
    write!(w, "{:width$}", "")?;
    for c in table.columns() {
        write!(w, " {c:>10}")?;
    }
    writeln!(w)?;
    for r in &table.rows {
        write!(w, "{:width$}", r.name)?;
        for v in r.values() {
            write!(w, " {:>10}", format!("{v:.4}"))?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// NUTS with a progress bar (divergences and a running R-hat); the draws with a line on the
/// divergences.
fn run_nuts(args: &CalibrateArgs, problem: &CalibrationProblem) -> Result<(Sampled, String), Failure> {
    let options = NutsOptions {
        chains: args.chains.unwrap_or(4),
        tune: args.tune,
        draws: args.draws,
        mass_matrix: match args.mass_matrix {
            MassMatrixArg::Diag => MassMatrix::Diag,
            MassMatrixArg::LowRank => MassMatrix::LowRank,
        },
        seed: args.seed,
        ..NutsOptions::default()
    };
    let space = problem.space();
    let total = options.chains as u64 * (options.tune + options.draws);
    let bar = bar(total, "draws");
    let divergences = Mutex::new(vec![0usize; options.chains]);
    // the draws so far in the model's coordinates, for the running R-hat
    let so_far = Mutex::new(Draws { names: problem.names(), chains: vec![Chain::default(); options.chains] });
    let (every, r_hat) = (Throttle::new(&bar), Mutex::new(f64::NAN));
    let progress = |p: NutsProgress| {
        bar.inc(1);
        let mut draws = lock(&so_far);
        if let Some(z) = p.draw {
            draws.chains[p.chain].values.extend(space.from_unbounded(z));
        }
        let mut r = lock(&r_hat);
        if p.draw.is_some() {
            every.run(|| *r = Summary::max_r_hat(&draws));
        }
        let mut d = lock(&divergences);
        d[p.chain] = p.divergences;
        bar.set_message(format!("{} divergences, R-hat {}", d.iter().sum::<usize>(), shown(*r)));
    };
    let run = sample::nuts(problem, &options, init(args), &Bulk::default(), &progress).map_err(failure)?;
    bar.finish_and_clear();
    let total_div: usize = run.divergences.iter().sum();
    if total_div > 0 {
        eprintln!("warning: {total_div} divergent transitions after tuning (per chain {:?})", run.divergences);
    }
    Ok((run.sampled, format!(", {total_div} divergences")))
}

/// DEzs with a progress bar (acceptance and a running R-hat) and the checkpoint; the draws
/// with a line on the acceptance rate, or `None` within the burn-in.
fn run_dezs(args: &CalibrateArgs, problem: &CalibrationProblem) -> Result<Option<(Sampled, String)>, Failure> {
    let run = DezsRun {
        chains: args.chains.unwrap_or(3),
        iterations: args.iterations.unwrap_or(10_000),
        burnin: args.burnin,
        thin: args.thin,
        init: init(args),
        seed: args.seed,
        checkpoint: args.checkpoint.clone().map(|path| Checkpoint { path, every: args.checkpoint_every }),
    };
    let sampler = Dezs::new(problem, &run, &Bulk::default()).map_err(failure)?;
    if let (Some(at), Some(c)) = (sampler.resumed_at(), &run.checkpoint) {
        eprintln!("note: resuming {} at generation {at}", c.path.display());
    }
    let bar = bar(run.iterations, "generations");
    bar.set_position(sampler.state().iteration());
    let (names, space) = (problem.names(), problem.space());
    let (every, mut r_hat) = (Throttle::new(&bar), f64::NAN);
    let sampled = sampler
        .run(|p| {
            bar.set_position(p.iteration);
            every.run(|| {
                r_hat = p
                    .state
                    .draws(names.clone(), |z| space.from_unbounded(z))
                    .map_or(f64::NAN, |d| Summary::max_r_hat(&d));
            });
            bar.set_message(format!("acceptance {:.3}, R-hat {}", p.acceptance_rate, shown(r_hat)));
        })
        .map_err(failure)?;
    bar.finish_and_clear();
    Ok(sampled.map(|(s, rate)| (s, format!(", acceptance rate {rate:.3}"))))
}
