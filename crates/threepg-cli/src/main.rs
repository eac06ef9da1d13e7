//! `threepg`: runs the 3-PG forest growth model on r3PG's input tables.
//!
//! Exit codes: 0 success, 2 bad input (the message names the file, row and column),
//! 1 internal error.

mod output;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use threepg_core::{run, FullOutput, RunOptions, Settings};

#[derive(Parser)]
#[command(name = "threepg", version, about = "The 3-PG forest growth model, exactly as r3PG 0.1.7 computes it")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one stand and write r3PG's long output table (date, species, group, variable, value).
    #[command(after_help = "Examples:\n  threepg run --example --output example.csv\n  threepg run my_stand/ --settings light_model=2,transp_model=2,phys_model=2 --output out.csv\n\n\
DIR holds site.csv, species.csv, climate.csv and optionally thinning.csv, parameters.csv and\n\
size_dist.csv, with r3PG's column names. Settings not given take r3PG's defaults (1,1,1,1,0,0).")]
    Run {
        /// Folder with the input tables.
        #[arg(required_unless_present = "example")]
        dir: Option<PathBuf>,
        /// Run the built-in example (a Norway spruce stand) instead of a folder.
        #[arg(long, conflicts_with = "dir")]
        example: bool,
        /// Settings as name=value pairs: light_model, transp_model, phys_model (1 = 3-PGpjs,
        /// 2 = 3-PGmix), height_model (1, 2), correct_bias (0, 1), calculate_d13c (0, 1).
        #[arg(long, value_name = "NAME=VALUE,...")]
        settings: Option<String>,
        /// Output file (CSV); standard output when absent.
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Reproduce the very first call of r3PG in an R session (an extra size correction in
        /// month 2, which matters with the bias correction or 3-PGmix).
        #[arg(long)]
        first_call: bool,
    },
}

/// An error with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(message: impl ToString) -> Self {
        Failure { code: 2, message: message.to_string() }
    }
    fn internal(message: impl ToString) -> Self {
        Failure { code: 1, message: message.to_string() }
    }
}

/// Parses `name=value,name=value` into settings on top of r3PG's defaults.
fn parse_settings(text: Option<&str>) -> Result<Settings, Failure> {
    let mut settings = Settings::default();
    for pair in text.unwrap_or("").split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = pair
            .split_once('=')
            .ok_or_else(|| Failure::input(format!("--settings: `{pair}` is not of the form name=value")))?;
        let value: i64 = value
            .trim()
            .parse()
            .map_err(|_| Failure::input(format!("--settings: {name} = `{value}` is not a whole number")))?;
        settings.set(name.trim(), value).map_err(|e| Failure::input(format!("--settings: {e}")))?;
    }
    Ok(settings)
}

fn run_command(dir: Option<&Path>, settings: Option<&str>, out: Option<&Path>, first_call: bool) -> Result<(), Failure> {
    let settings = parse_settings(settings)?;
    let inputs = match dir {
        Some(dir) => {
            let prepared = threepg_io::load_dir(dir, settings).map_err(Failure::input)?;
            for w in &prepared.warnings {
                eprintln!("warning: {w}");
            }
            prepared.inputs
        }
        None => threepg_core::Inputs { settings, ..threepg_core::example::inputs() },
    };
    let mut result = FullOutput::new();
    run(&inputs, &RunOptions { first_call }, &mut result);
    let names: Vec<&str> = inputs.species.iter().map(|s| s.name.as_str()).collect();
    output::write_to(out, |w| output::write_long(w, &result, &names)).map_err(Failure::internal)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run { dir, example: _, settings, output, first_call } => {
            run_command(dir.as_deref(), settings.as_deref(), output.as_deref(), *first_call)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
