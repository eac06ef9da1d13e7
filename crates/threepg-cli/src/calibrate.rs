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
use threepg_batch::Kernel;
use threepg_calibration::adam::AdamOptions;
use threepg_calibration::arviz::{write_zarr, Observed};
use threepg_calibration::dezs::{self, DezsOptions, DezsState};
use threepg_calibration::lbfgs::LbfgsOptions;
use threepg_calibration::nuts::{self, NutsOptions};
use threepg_calibration::optimise::{self, Estimate, Method as Optimiser, MultiStart, Stopping};
use threepg_calibration::summary::Summary;
use threepg_calibration::{prior, Chain, Draws};
use threepg_core::{Inputs, Observation};
use threepg_diff::Objective as Target;
use threepg_problem::joint::split;
use threepg_problem::{Bulk, Joint, Objective, ParameterSpace, Part, Posterior, StandObjective};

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
    /// Iterations: optimiser steps (adam 10000, lbfgs 500) or DEzs generations (10000).
    #[arg(long)]
    iterations: Option<u64>,
    /// Adam's learning rate (a step length in the logit coordinates of the ranges).
    #[arg(long, default_value_t = 1e-3)]
    learning_rate: f64,
    /// Optimisers: stop when the gradient norm (logit coordinates) is at most this.
    #[arg(long, default_value_t = 1e-6)]
    gradient_tolerance: f64,
    /// Optimisers: stop when a step changes the objective by at most this, relative.
    #[arg(long, default_value_t = 0.0)]
    relative_tolerance: f64,
    /// Samplers: chains (dezs 3, nuts 4).
    #[arg(long)]
    chains: Option<usize>,
    /// NUTS: tuning draws per chain.
    #[arg(long, default_value_t = 1000)]
    tune: u64,
    /// NUTS: draws kept per chain.
    #[arg(long, default_value_t = 1000)]
    draws: u64,
    /// DEzs: generations not kept (default: the first half, or the burn-in of the checkpoint
    /// resumed).
    #[arg(long)]
    burnin: Option<u64>,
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
    /// (within 1e-12; gradients are always exact).
    #[arg(long, value_enum, default_value = "exact")]
    math: Math,
}

/// One calibrated stand: its label, inputs, observations and log-likelihood on its own
/// coordinates.
struct Stand {
    label: String,
    inputs: Inputs<f64>,
    observations: Vec<Observation>,
}

/// The stands, their observations and the calibrated (joint) space.
struct Problem {
    stands: Vec<Stand>,
    space: ParameterSpace,
    likelihood: Joint<StandObjective>,
}

/// A stand's label: its folder or file name.
fn label_of(input: &Path) -> String {
    let name = input.file_stem().or(input.file_name()).map(|n| n.to_string_lossy().into_owned());
    name.filter(|n| !n.is_empty() && n != ".").unwrap_or_else(|| input.display().to_string())
}

impl Problem {
    fn load(args: &CalibrateArgs) -> Result<Self, Failure> {
        let options = args.input.run_options()?;
        let space = crate::sensitivity::read_space(&args.priors, args.allow_outside_defaults, "calibration")?;
        let space = if args.parameters.is_empty() {
            space
        } else {
            space.select(&args.parameters).map_err(|e| Failure::input(format!("--parameters: {e}")))?
        };
        if space.dim() == 0 {
            return Err(Failure::input("--priors: no row has a range (min and max): nothing to calibrate"));
        }
        for f in space.factors() {
            if is_sigma(&f.name) && f.lower <= 0.0 {
                let at = f.origin.as_ref().map(|o| format!("{o}, column \"min\": ")).unwrap_or_default();
                return Err(Failure::input(format!(
                    "{at}the error sigma `{}` has range [{}, {}], which reaches 0 or below (the likelihood is not finite there)",
                    f.name, f.lower, f.upper
                )));
            }
        }
        // the first stand (INPUT or --example with --observations), then every --stand
        let first_label =
            args.input.input.as_deref().filter(|_| !args.input.example).map_or("example".into(), label_of);
        let mut given = vec![(first_label, args.input.clone(), args.observations.clone())];
        for spec in &args.stands {
            let Some((input, obs)) = spec.split_once('=').filter(|(i, o)| !i.is_empty() && !o.is_empty()) else {
                return Err(Failure::input(format!("--stand `{spec}`: expected INPUT=OBSERVATIONS")));
            };
            let input = PathBuf::from(input);
            let stand_args = InputArgs { input: Some(input.clone()), example: false, ..args.input.clone() };
            given.push((label_of(&input), stand_args, PathBuf::from(obs)));
        }
        for (k, (label, ..)) in given.iter().enumerate() {
            if given[..k].iter().any(|(l, ..)| l == label) {
                return Err(Failure::input(format!(
                    "--stand: two stands are labelled `{label}` (labels are the folder or file names); give them distinct names"
                )));
            }
        }
        let labels: Vec<String> = given.iter().map(|(l, ..)| l.clone()).collect();
        let per_stand = args.sigmas == SigmaSharing::PerStand && given.len() > 1;
        let (joint, locals) = split(&space, &labels, |f| per_stand && is_sigma(&f.name))
            .map_err(|e| Failure::input(format!("--priors: {e}")))?;
        let kernel = match args.math {
            Math::Exact => Kernel::Libm,
            Math::Fast => Kernel::Vector,
        };
        let mut stands = Vec::new();
        let mut parts = Vec::new();
        for ((label, input_args, obs), (local, coordinates)) in given.into_iter().zip(locals) {
            let inputs = crate::load(&input_args)?;
            let observations = read_observations(&obs, &inputs, args.ignore_outside)?;
            let ll = crate::sensitivity::likelihood(observations.clone(), args.sigma.as_deref(), &local)?;
            let objective = StandObjective::new(&inputs, &Target::LogLikelihood(ll), &local)
                .map_err(|e| {
                    Failure::input(if labels.len() > 1 { format!("stand {label}: {e}") } else { e.to_string() })
                })?
                .with_options(options)
                .with_kernel(kernel);
            parts.push(Part { objective, coordinates });
            stands.push(Stand { label, inputs, observations });
        }
        let likelihood = Joint::new(joint.dim(), parts).map_err(Failure::internal)?;
        Ok(Problem { stands, space: joint, likelihood })
    }

    fn names(&self) -> Vec<String> {
        self.space.factors().iter().map(|f| f.name.clone()).collect()
    }

    /// Root mean square error per stand and observed variable of the model at the natural
    /// point `x` (the variable's name, prefixed by the stand's label when there are several).
    fn rmse(&self, x: &[f64]) -> Result<Vec<(String, f64, usize)>, Failure> {
        let mut per: Vec<(String, f64, usize)> = Vec::new();
        for (stand, part) in self.stands.iter().zip(self.likelihood.parts()) {
            let local: Vec<f64> = part.coordinates.iter().map(|&i| x[i]).collect();
            let (inputs, _) = part.objective.at(&local).map_err(Failure::input)?;
            let mut out = threepg_core::FullOutput::new();
            threepg_core::run(&inputs, part.objective.options(), &mut out);
            let from = inputs.site.from.index();
            for o in &stand.observations {
                let m = (o.date.index() - from) as usize;
                let sim = out.get(m, o.species, o.variable).unwrap_or(f64::NAN);
                let name = self.labelled(stand, o.variable.name());
                match per.iter_mut().find(|p| p.0 == name) {
                    Some(p) => {
                        p.1 += (sim - o.value).powi(2);
                        p.2 += 1;
                    }
                    None => per.push((name, (sim - o.value).powi(2), 1)),
                }
            }
        }
        Ok(per.into_iter().map(|(n, s, k)| (n, (s / k as f64).sqrt(), k)).collect())
    }

    /// `name`, prefixed by the stand's label when there are several stands.
    fn labelled(&self, stand: &Stand, name: &str) -> String {
        if self.stands.len() > 1 {
            format!("{}: {name}", stand.label)
        } else {
            name.to_string()
        }
    }

    /// The coordinates whose likelihood gradient is exactly zero at every point of `at`
    /// (natural coordinates): not identified by the observations there.
    fn not_identified(&self, at: &[&[f64]]) -> Vec<String> {
        let mut zero = vec![true; self.space.dim()];
        for x in at {
            let mut g = vec![0.0; self.space.dim()];
            if self.likelihood.value_and_gradient(x, &mut g).is_ok() {
                zero.iter_mut().zip(&g).for_each(|(z, g)| *z &= *g == 0.0);
            }
        }
        self.names().into_iter().zip(zero).filter(|(_, z)| *z).map(|(n, _)| n).collect()
    }

    /// The observed values by variable, each labelled by its month and species (and stand).
    fn observed_variables(&self) -> Vec<(String, Vec<(String, f64)>)> {
        let mut out: Vec<(String, Vec<(String, f64)>)> = Vec::new();
        for stand in &self.stands {
            for o in &stand.observations {
                let label = self.labelled(stand, &format!("{} {}", o.date, stand.inputs.species[o.species].name));
                let name = o.variable.name().to_string();
                match out.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, v)) => v.push((label, o.value)),
                    None => out.push((name, vec![(label, o.value)])),
                }
            }
        }
        out
    }
}

/// Whether a prior row is an error sigma.
fn is_sigma(name: &str) -> bool {
    name.starts_with("err_") || name.starts_with("sigma:")
}

/// The observations, all inside the simulated months: one outside is an error, or with
/// `ignore_outside` left out with a note.
fn read_observations(path: &Path, inputs: &Inputs<f64>, ignore_outside: bool) -> Result<Vec<Observation>, Failure> {
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let mut points = threepg_io::read_observations(path, &names).map_err(Failure::input)?;
    let (first, last) = (inputs.date(0), inputs.date(inputs.n_months() - 1));
    let inside = |p: &Observation| first <= p.date && p.date <= last;
    if let Some(o) = points.iter().find(|p| !inside(p)) {
        if !ignore_outside {
            return Err(Failure::input(format!(
                "{}: the observation of {} at {} lies outside the simulated months {first} to {last} \
                 (--ignore-outside leaves such observations out)",
                path.display(),
                o.variable.name(),
                o.date
            )));
        }
        let before = points.len();
        points.retain(inside);
        eprintln!(
            "note: {}: {} observations outside {first} to {last} left out",
            path.display(),
            before - points.len()
        );
    }
    if points.is_empty() {
        return Err(Failure::input(format!("{}: no observations", path.display())));
    }
    Ok(points)
}

/// True at most once a second (to recompute a running R-hat for a progress bar).
#[derive(Default)]
struct Throttle(Mutex<Option<std::time::Instant>>);

impl Throttle {
    fn due(&self) -> bool {
        let mut last = lock(&self.0);
        let now = std::time::Instant::now();
        let due = !matches!(*last, Some(t) if now.duration_since(t).as_secs_f64() < 1.0);
        if due {
            *last = Some(now);
        }
        due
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
    if args.starts == 0 {
        return Err(Failure::input("--starts must be at least 1"));
    }
    std::fs::create_dir_all(&args.output_dir)
        .map_err(|e| Failure::input(format!("{}: {}", args.output_dir.display(), crate::files::describe(&e))))?;
    let problem = Problem::load(args)?;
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

/// The optimisers' starting points in natural coordinates.
fn optimiser_starts(args: &CalibrateArgs, space: &ParameterSpace) -> Result<Vec<Vec<f64>>, Failure> {
    let first = match args.start {
        StartAt::Centre => space.factors().iter().map(|f| 0.5 * (f.lower + f.upper)).collect(),
        StartAt::Defaults => {
            if let Some(f) = space.factors().iter().find(|f| !(f.lower < f.default && f.default < f.upper)) {
                return Err(Failure::input(format!(
                    "--start defaults: the default of `{}` ({}) is not inside its range ({}, {})",
                    f.name, f.default, f.lower, f.upper
                )));
            }
            space.defaults()
        }
    };
    let mut starts = vec![first];
    starts.extend(prior::draws(space, args.starts - 1, args.seed, 0));
    Ok(starts)
}

fn optimise_and_write(
    args: &CalibrateArgs,
    problem: &Problem,
    outs: &mut Outputs,
    started: std::time::Instant,
) -> Result<(), Failure> {
    let space = &problem.space;
    let stopping = |default: u64| Stopping {
        max_iterations: args.iterations.unwrap_or(default) as usize,
        max_evaluations: 0,
        gradient_norm: args.gradient_tolerance,
        relative_change: args.relative_tolerance,
    };
    let method = match args.method {
        Method::Adam => Optimiser::Adam(AdamOptions {
            learning_rate: args.learning_rate,
            stopping: stopping(10_000),
            ..Default::default()
        }),
        _ => Optimiser::Lbfgs(LbfgsOptions { stopping: stopping(500), ..Default::default() }),
    };
    let starts = optimiser_starts(args, space)?;
    let z: Vec<Vec<f64>> = starts.iter().map(|x| space.to_unbounded(x)).collect();
    let estimate = match args.estimate {
        EstimateKind::Map => Estimate::posterior(space, &problem.likelihood),
        EstimateKind::Mle => Estimate::likelihood(space, &problem.likelihood),
    };
    let table = outs.add(&args.output_dir.join("estimate.csv"))?;
    let runs = outs.add(&args.output_dir.join("starts.csv"))?;
    let result: MultiStart = optimise::maximize(&estimate, &z, &method, &Bulk::default());
    let (best_start, best) = match result.best() {
        Some(b) => b,
        None => {
            let e = result.runs.into_iter().find_map(Result::err).map(|e| e.to_string()).unwrap_or_default();
            return Err(Failure::input(format!("no start could be optimised: {e}")));
        }
    };
    let x = space.from_unbounded(&best.x);
    let mut grad = vec![0.0; space.dim()];
    let loglik = problem.likelihood.value_and_gradient(&x, &mut grad).map_err(Failure::input)?;
    let flat = problem.not_identified(&[&starts[best_start], &x]);
    outs.write(table, |w| {
        writeln!(w, "parameter,estimate,start,min,max,loglik_gradient")?;
        for (i, f) in space.factors().iter().enumerate() {
            let start = starts[best_start][i];
            writeln!(
                w,
                "{},{},{},{},{},{}",
                csv_field(&f.name),
                number(x[i]),
                number(start),
                number(f.lower),
                number(f.upper),
                number(grad[i])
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
        for (i, r) in result.runs.iter().enumerate() {
            match r {
                Ok(o) => {
                    let xi = space.from_unbounded(&o.x);
                    let ll = problem.likelihood.value(&xi).unwrap_or(f64::NAN);
                    write!(w, "{i},{},{},{},{},{}", number(o.value), number(ll), o.iterations, o.evaluations, o.stop)?;
                    for v in xi {
                        write!(w, ",{}", number(v))?;
                    }
                }
                Err(e) => write!(w, "{i},NaN,NaN,0,0,{}", csv_field(&e.to_string()))?,
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    let value = match args.estimate {
        EstimateKind::Map => format!("log posterior {:.6}, log-likelihood {loglik:.6}", best.value),
        EstimateKind::Mle => format!("log-likelihood {loglik:.6}"),
    };
    println!(
        "{:?}: best of {} start{} (start {best_start}): {value}, {} iterations, stopped by {}",
        args.method,
        starts.len(),
        if starts.len() == 1 { "" } else { "s" },
        best.iterations,
        best.stop
    );
    println!("{} evaluations of value and gradient in {:.2} s", result.evaluations(), started.elapsed().as_secs_f64());
    report_rmse(problem, &x, &starts[0])?;
    report_flat(&flat);
    println!("written: {}", args.output_dir.join("estimate.csv").display());
    Ok(())
}

fn report_rmse(problem: &Problem, x: &[f64], start: &[f64]) -> Result<(), Failure> {
    let (at_start, at_x) = (problem.rmse(start)?, problem.rmse(x)?);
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
    problem: &Problem,
    outs: &mut Outputs,
    started: std::time::Instant,
) -> Result<bool, Failure> {
    let space = &problem.space;
    let posterior = Posterior::new(space, &problem.likelihood);
    let names = problem.names();
    let draws_file = outs.add(&args.output_dir.join("draws.csv"))?;
    let picture = args.plot.as_deref().map(|p| outs.add(p)).transpose()?;
    let summary_file = outs.add(&args.output_dir.join("summary.csv"))?;
    let (draws, evaluations, extra) = match args.method {
        Method::Nuts => run_nuts(args, space, &posterior, &names)?,
        _ => run_dezs(args, space, &posterior, &names)?,
    };
    if draws.draws() == 0 {
        // a DEzs run stopped within its burn-in, to be resumed from its checkpoint
        eprintln!("note: no draws yet (every generation so far is in the burn-in): the checkpoint is written; resume with more --iterations");
        return Ok(false);
    }
    // the draws in the model's coordinates
    let natural = Draws {
        names: draws.names.clone(),
        chains: draws
            .chains
            .iter()
            .map(|c| {
                let mut c = c.clone();
                let d = space.dim();
                for k in 0..c.values.len() / d {
                    let x = space.from_unbounded(&c.values[k * d..(k + 1) * d]);
                    c.values[k * d..(k + 1) * d].copy_from_slice(&x);
                }
                c
            })
            .collect(),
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
    attributes.extend(crate::output::run_metadata(problem.likelihood.parts()[0].objective.options()));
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
    let best = best_draw(&natural);
    let centre: Vec<f64> = space.factors().iter().map(|f| 0.5 * (f.lower + f.upper)).collect();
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

/// The draw with the highest log density.
fn best_draw(draws: &Draws) -> Vec<f64> {
    let d = draws.dim();
    let mut best = (f64::NEG_INFINITY, vec![f64::NAN; d]);
    for c in &draws.chains {
        for (k, &lp) in c.log_density.iter().enumerate() {
            if lp > best.0 {
                best = (lp, c.values[k * d..(k + 1) * d].to_vec());
            }
        }
    }
    best.1
}

type Sampled = (Draws, u64, String);

fn run_nuts<O: Objective>(
    args: &CalibrateArgs,
    space: &ParameterSpace,
    posterior: &O,
    names: &[String],
) -> Result<Sampled, Failure> {
    let options = NutsOptions {
        chains: args.chains.unwrap_or(4),
        tune: args.tune,
        draws: args.draws,
        seed: args.seed,
        ..NutsOptions::default()
    };
    // away from the edges of the box, as nutpie starts in (-2, 2) on the unbounded scale: the
    // middle half of every range
    let starts: Vec<Vec<f64>> =
        prior::around_centre(space, options.chains, 0.5, args.seed, 1).iter().map(|x| space.to_unbounded(x)).collect();
    let total = options.chains as u64 * (options.tune + options.draws);
    let bar = bar(total, "draws");
    let divergences = Mutex::new(vec![0usize; options.chains]);
    // the draws so far in the model's coordinates, for the running R-hat
    let so_far = Mutex::new(Draws { names: names.to_vec(), chains: vec![Chain::default(); options.chains] });
    let (every, r_hat) = (Throttle::default(), Mutex::new(f64::NAN));
    let progress = |p: nuts::NutsProgress| {
        bar.inc(1);
        let mut draws = lock(&so_far);
        if let Some(z) = p.draw {
            draws.chains[p.chain].values.extend(space.from_unbounded(z));
        }
        let mut r = lock(&r_hat);
        if p.draw.is_some() && every.due() {
            *r = Summary::max_r_hat(&draws);
        }
        let mut d = lock(&divergences);
        d[p.chain] = p.divergences;
        bar.set_message(format!("{} divergences, R-hat {}", d.iter().sum::<usize>(), shown(*r)));
    };
    let run =
        nuts::sample(posterior, names, &starts, &options, &Bulk::default(), &progress).map_err(calibration_error)?;
    bar.finish_and_clear();
    let total_div: usize = run.divergences.iter().sum();
    if total_div > 0 {
        eprintln!("warning: {total_div} divergent transitions after tuning (per chain {:?})", run.divergences);
    }
    Ok((run.draws, run.evaluations as u64, format!(", {total_div} divergences")))
}

fn run_dezs<O: Objective>(
    args: &CalibrateArgs,
    space: &ParameterSpace,
    posterior: &O,
    names: &[String],
) -> Result<Sampled, Failure> {
    let iterations = args.iterations.unwrap_or(10_000);
    // the burn-in: given, or that of the checkpoint being resumed, or half the generations
    let resumed = args.checkpoint.as_deref().filter(|p| p.exists());
    let burnin = match (args.burnin, resumed) {
        (Some(b), _) => b,
        (None, Some(p)) => DezsState::options_of(p).map_err(calibration_error)?.burnin,
        (None, None) => iterations / 2,
    };
    let options = DezsOptions { chains: args.chains.unwrap_or(3), burnin, seed: args.seed, ..DezsOptions::default() };
    // (a run that a checkpoint continues may stop before its burn-in ends)
    if options.burnin >= iterations && args.checkpoint.is_none() {
        return Err(Failure::input(format!("--burnin {} leaves none of the {iterations} generations", options.burnin)));
    }
    // the chains' starts and the archive (10 d points, as BayesianTools) drawn from the prior
    let d = names.len();
    let draws: Vec<Vec<f64>> =
        prior::draws(space, options.chains + 10 * d, args.seed, 2).iter().map(|x| space.to_unbounded(x)).collect();
    let start = dezs::Start { chains: draws[..options.chains].to_vec(), archive: draws[options.chains..].to_vec() };
    let bulk = Bulk::default();
    let mut state = match &args.checkpoint {
        Some(path) if path.exists() => {
            let s = DezsState::load(path, posterior, &options, &start, &bulk).map_err(calibration_error)?;
            eprintln!("note: resuming {} at generation {}", path.display(), s.iteration());
            s
        }
        _ => DezsState::new(posterior, &options, &start, &bulk).map_err(calibration_error)?,
    };
    let remaining = iterations.saturating_sub(state.iteration());
    let bar = bar(iterations, "generations");
    bar.set_position(state.iteration());
    let mut saved: Result<(), Failure> = Ok(());
    let (every, mut r_hat) = (Throttle::default(), f64::NAN);
    state
        .run(posterior, remaining, &bulk, |p| {
            bar.set_position(p.iteration);
            if every.due() {
                r_hat = p
                    .state
                    .draws(names.to_vec(), |z| space.from_unbounded(z))
                    .map_or(f64::NAN, |d| Summary::max_r_hat(&d));
            }
            bar.set_message(format!("acceptance {:.3}, R-hat {}", p.acceptance_rate, shown(r_hat)));
            if let Some(path) = &args.checkpoint {
                if p.iteration % args.checkpoint_every == 0 && saved.is_ok() {
                    saved = p.state.save(path).map_err(calibration_error);
                }
            }
        })
        .map_err(calibration_error)?;
    saved?;
    bar.finish_and_clear();
    if let Some(path) = &args.checkpoint {
        state.save(path).map_err(calibration_error)?;
    }
    let draws = state.draws(names.to_vec(), |z| z.to_vec()).map_err(calibration_error)?;
    Ok((draws, state.evaluations(), format!(", acceptance rate {:.3}", state.acceptance_rate())))
}
