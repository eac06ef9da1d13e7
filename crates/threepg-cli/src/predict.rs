//! `threepg predict INPUT --draws DRAWS`: the stand run at posterior draws (those `threepg
//! calibrate` wrote, as `draws.csv` or `posterior.zarr`) on the batch engine, and per month the
//! quantiles of chosen outputs, as a table and a figure with the observations.

use crate::batch::Math;
use crate::calibration_plot::{self as figure, BandPanel};
use crate::files::{write_stdout, Outputs};
use crate::output::{csv_field, month_end, number};
use crate::{Failure, InputArgs};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use threepg_batch::BatchOptions;
use threepg_calibration::predictive::{self, Band};
use threepg_calibration::{arviz, Draws};
use threepg_core::{Inputs, Var};
use threepg_diff::Objective as Target;
use threepg_problem::StandObjective;

/// `threepg predict`'s arguments.
#[derive(Args)]
pub struct PredictArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Posterior draws: the `draws.csv` or `posterior.zarr` of `threepg calibrate` (error sigma
    /// columns, err_ or sigma:, are not model inputs and are left aside).
    #[arg(long, value_name = "FILE")]
    draws: PathBuf,
    /// Draws to run, evenly spaced over the chains one after the other (all if there are fewer).
    #[arg(long, default_value_t = 500)]
    n: usize,
    /// Outputs, NAME or NAME:SPECIES, comma-separated.
    #[arg(long, value_name = "NAME,...", default_value = "biom_stem,biom_foliage,biom_root")]
    variables: String,
    /// Quantiles in percent, comma-separated (the first and last bound the band in the figure,
    /// the middle one is its line).
    #[arg(long, value_name = "P,...", default_value = "2.5,50,97.5")]
    quantiles: String,
    /// Observations to draw as points (date, optionally species, one column per variable).
    #[arg(long, value_name = "FILE")]
    observations: Option<PathBuf>,
    /// The table `date,species,variable,q...,draws` (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// A figure of the bands (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// `exact`: every run bit for bit as r3PG; `fast`: vector exp/log/pow in any case (the
    /// same bits where they agree with the C library, else within 1e-12).
    #[arg(long, value_enum, default_value = "exact")]
    math: Math,
}

/// Reads draws from a `draws.csv` or a `.zarr` store.
pub(crate) fn read_draws(path: &Path) -> Result<Draws, Failure> {
    if path.is_dir() {
        return arviz::read_zarr(path).map_err(Failure::input);
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{}: {}", path.display(), crate::files::describe(&e))))?;
    Draws::from_csv(&text, &path.display().to_string()).map_err(Failure::input)
}

fn parse_outputs(text: &str, inputs: &Inputs<f64>) -> Result<Vec<(usize, Var)>, Failure> {
    let mut out = Vec::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, species) = item.split_once(':').unwrap_or((item, ""));
        let var = Var::from_name(name.trim()).ok_or_else(|| {
            Failure::input(format!("--variables: `{name}` is not an output variable (see `threepg variables`)"))
        })?;
        let s = if species.is_empty() {
            0
        } else {
            inputs.species.iter().position(|s| s.name == species.trim()).ok_or_else(|| {
                let names: Vec<&str> = inputs.species.iter().map(|s| s.name.as_str()).collect();
                Failure::input(format!("--variables: no species `{species}` (the stand has {})", names.join(", ")))
            })?
        };
        out.push((s, var));
    }
    if out.is_empty() {
        return Err(Failure::input("--variables: no output named"));
    }
    Ok(out)
}

fn parse_quantiles(text: &str) -> Result<Vec<f64>, Failure> {
    let q: Vec<f64> = text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s.parse::<f64>() {
            Ok(p) if (0.0..=100.0).contains(&p) => Ok(p),
            _ => Err(Failure::input(format!("--quantiles: `{s}` is not a percentage between 0 and 100"))),
        })
        .collect::<Result<_, _>>()?;
    if q.is_empty() || q.windows(2).any(|w| w[0] >= w[1]) {
        return Err(Failure::input("--quantiles: give increasing percentages, e.g. 2.5,50,97.5"));
    }
    Ok(q)
}

/// Runs `threepg predict`.
pub fn execute(args: &PredictArgs) -> Result<(), Failure> {
    if let Some(p) = &args.plot {
        crate::check_plot_path(p)?;
    }
    let run_options = args.input.run_options()?;
    let mut outs = Outputs::new();
    let table = crate::file_output(&args.output).map(|p| outs.add(p)).transpose()?;
    let picture = args.plot.as_deref().map(|p| outs.add(p)).transpose()?;
    let inputs = crate::load(&args.input)?;
    let outputs = parse_outputs(&args.variables, &inputs)?;
    let percent = parse_quantiles(&args.quantiles)?;
    let observed = match &args.observations {
        Some(p) => crate::observations(p, &inputs)?.points,
        None => Vec::new(),
    };
    let draws = read_draws(&args.draws)?;
    // the model inputs among the draws' quantities
    let target = Target::Output { species: 0, variable: Var::biom_stem, month: 0 };
    let keep: Vec<usize> =
        (0..draws.dim()).filter(|&q| !threepg_problem::likelihood::is_sigma(&draws.names[q])).collect();
    let wrt = keep
        .iter()
        .map(|&q| {
            threepg_problem::stand::resolve(&draws.names[q], &inputs, &target)
                .map_err(|e| Failure::input(format!("{}: column `{}`: {e}", args.draws.display(), draws.names[q])))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let stand = StandObjective::with_wrt(&inputs, &target, wrt).map_err(Failure::input)?;
    let all = draws.points();
    let points: Vec<Vec<f64>> =
        predictive::thin(all.len(), args.n).into_iter().map(|i| keep.iter().map(|&q| all[i][q]).collect()).collect();
    let options = BatchOptions { kernel: args.math.kernel(), run_options, ..BatchOptions::default() };
    let probabilities: Vec<f64> = percent.iter().map(|p| p / 100.0).collect();
    let bands = predictive::bands(&stand, &points, &outputs, &probabilities, &options).map_err(Failure::input)?;
    let names: Vec<String> = percent.iter().map(|p| format!("q{}", number(*p))).collect();
    let write = |w: &mut dyn Write| write_bands(w, &bands, &names, &inputs);
    match table {
        Some(t) => outs.write(t, |w| write(w))?,
        None => write_stdout(write)?,
    }
    if let Some(pic) = picture {
        let panels: Vec<BandPanel> = bands
            .iter()
            .map(|b| BandPanel {
                title: format!("{} ({})", b.variable.name(), inputs.species[b.species].name),
                unit: b.variable.info().unit,
                band: b,
                dates: b.months.iter().map(|&m| inputs.date(m)).collect(),
                observed: observed.iter().filter(|o| o.variable == b.variable && o.species == b.species).collect(),
            })
            .collect();
        let outer = format!("{}-{} %", number(percent[0]), number(percent[percent.len() - 1]));
        let middle = format!("{} %", number(percent[percent.len() / 2]));
        figure::bands(outs.path(pic), outs.shown(pic), &panels, (&outer, &middle)).map_err(Failure::internal)?;
    }
    eprintln!("{} draws of {} run", points.len(), all.len());
    outs.commit()
}

fn write_bands(w: &mut dyn Write, bands: &[Band], names: &[String], inputs: &Inputs<f64>) -> std::io::Result<()> {
    writeln!(w, "date,species,variable,{},draws", names.join(","))?;
    for b in bands {
        let species = csv_field(&inputs.species[b.species].name);
        for (k, &m) in b.months.iter().enumerate() {
            write!(w, "{},{species},{}", month_end(inputs.date(m)), b.variable.name())?;
            for v in &b.values[k] {
                write!(w, ",{}", number(*v))?;
            }
            writeln!(w, ",{}", b.finite[k])?;
        }
    }
    Ok(())
}
