//! Reading the input tables of r3PG (site, species, climate, thinning, parameters, size_dist)
//! and preparing them as r3PG 0.1.7's `prepare_input` does, into the model's [`Inputs`].
//!
//! The preparation reproduces r3PG's exactly (the climate of every simulated month, with
//! r3PG's derived `tmp_ave`, `vpd_day`, default `co2` and `d13catm`, capped frost days; the full
//! parameter tables with r3PG's defaults and its NA semantics; thinning events sorted by age).
//! Its checks are r3PG's, stricter where r3PG lets nonsense through silently (unknown columns,
//! species or parameters, gaps in the climate series, NA parameters the settings use, ...). Every
//! problem is an [`InputError`] naming the table, row and column (or parameter and species).
//!
//! ```no_run
//! use threepg_core::Settings;
//! let prepared = threepg_io::load_dir(std::path::Path::new("my_stand"), Settings::default())?;
//! for warning in &prepared.warnings {
//!     eprintln!("warning: {warning}");
//! }
//! # Ok::<(), threepg_io::InputError>(())
//! ```
#![warn(missing_docs)]

mod climate;
mod error;
mod example;
mod observations;
mod parameters;
mod settings;
mod site;
mod species;
mod table;
mod thinning;
mod workbook;

pub use error::{InputError, Location, Num};
pub use example::example_tables;
pub use observations::{observations, read_observations};
pub use parameters::parameter_use;
pub use settings::read_settings;
pub use table::{read_csv, read_dir, Cell, Column, Row, Table, Tables};
pub use workbook::read_workbook;

use parameters::{SpeciesValues, PARAMETER_TABLE, SIZE_DIST_TABLE};
use std::path::Path;
use threepg_core::{Inputs, Parameters, Settings, SizeDist};

/// Prepared inputs, with the warnings r3PG would give (implausible values) and ours.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// The model's inputs, ready to run.
    pub inputs: Inputs<f64>,
    /// One line each, naming the place: `"climate.csv, row 14, column \"srad\": ..."`.
    pub warnings: Vec<String>,
}

/// Choices in the preparation of the inputs that are not r3PG settings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PrepareOptions {
    /// Accept thinnings at ages already passed at the start (and several at one age), which r3PG
    /// replays one a month from the first month (docs/r3pg-differences.md, D15). Off by default:
    /// such events are errors naming their row.
    pub replay_past_thinnings: bool,
}

/// Checks and prepares the tables of one run for the model under `settings`, as r3PG's
/// `run_3PG(..., check_input = TRUE)` does before it calls the Fortran core.
pub fn prepare(tables: &Tables, settings: Settings) -> Result<Prepared, InputError> {
    prepare_with(tables, settings, PrepareOptions::default())
}

/// [`prepare`] with [`PrepareOptions`].
pub fn prepare_with(tables: &Tables, settings: Settings, options: PrepareOptions) -> Result<Prepared, InputError> {
    prepare_parts(tables, settings, options, None)
}

/// A climate table prepared once for the months `from ..= to` under some settings, to prepare
/// many stands that share it ([`prepare_with_climate`]): a grid's cells or a table of sites
/// that differ only in site and species values.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedClimate {
    from: threepg_core::YearMonth,
    to: threepg_core::YearMonth,
    settings: Settings,
    climate: std::sync::Arc<threepg_core::Climate<f64>>,
    warnings: Vec<String>,
}

/// Prepares the climate table `climate` for the months of the site table `site` under
/// `settings`, as [`prepare_with`] prepares it.
pub fn prepare_shared_climate(site: &Table, climate: &Table, settings: Settings) -> Result<SharedClimate, InputError> {
    let mut ignored = Vec::new();
    let (site, to) = site::prepare_site(site, &mut ignored)?;
    let mut warnings = Vec::new();
    let climate = climate::prepare_climate(climate, site.from, to, &settings, &mut warnings)?;
    Ok(SharedClimate { from: site.from, to, settings, climate: climate.into(), warnings })
}

/// [`prepare_with`] with the climate taken from `climate` (`tables.climate` is not read) where it
/// was prepared for the same months and settings, bit for bit what `prepare_with` gives with
/// that climate table; else `tables.climate` is prepared.
pub fn prepare_with_climate(
    tables: &Tables,
    climate: &SharedClimate,
    settings: Settings,
    options: PrepareOptions,
) -> Result<Prepared, InputError> {
    prepare_parts(tables, settings, options, Some(climate))
}

fn prepare_parts(
    tables: &Tables,
    settings: Settings,
    options: PrepareOptions,
    shared: Option<&SharedClimate>,
) -> Result<Prepared, InputError> {
    let mut warnings = Vec::new();
    let (site, to) = site::prepare_site(&tables.site, &mut warnings)?;
    let mut species = species::prepare_species(&tables.species, to, &mut warnings)?;
    let climate = match shared {
        Some(c) if (c.from, c.to, c.settings) == (site.from, to, settings) => {
            warnings.extend(c.warnings.iter().cloned());
            c.climate.clone()
        }
        _ => climate::prepare_climate(&tables.climate, site.from, to, &settings, &mut warnings)?.into(),
    };
    let names: Vec<String> = species.iter().map(|s| s.name.clone()).collect();

    if let Some(table) = &tables.thinning {
        // age (years) at the start, as the model counts it: 12·(years) + months since planting
        let start_age: Vec<f64> = species
            .iter()
            .map(|s| {
                (12.0 * (site.from.year - s.planted.year) as f64 + site.from.month as f64 - s.planted.month as f64)
                    / 12.0
            })
            .collect();
        let events = thinning::prepare_thinning(table, &names, &start_age, options.replay_past_thinnings)?;
        for (s, events) in species.iter_mut().zip(events) {
            s.thinning = events;
        }
    }
    if settings.correct_bias && tables.size_dist.is_none() {
        return Err(InputError::invalid(
            Location::table("settings").column("correct_bias"),
            "correct_bias = 1 needs a size_dist table (the Weibull size-distribution coefficients of each species); \
             give one, or set correct_bias = 0",
        ));
    }
    let parameters = SpeciesValues::read(&PARAMETER_TABLE, tables.parameters.as_ref(), &names, &mut warnings)?;
    let size_dist = SpeciesValues::read(&SIZE_DIST_TABLE, tables.size_dist.as_ref(), &names, &mut warnings)?;
    for (s, sp) in species.iter_mut().enumerate() {
        sp.parameters = Parameters::from_slice(&parameters.values[s]);
        sp.size_dist = SizeDist::from_slice(&size_dist.values[s]);
    }
    parameters::check(&species, &parameters, &size_dist, &settings, site.soil_class, &mut warnings)?;

    Ok(Prepared { inputs: Inputs { site, species, climate, settings }, warnings })
}

/// Reads the tables of a folder ([`read_dir`]) and prepares them ([`prepare`]).
pub fn load_dir(dir: &Path, settings: Settings) -> Result<Prepared, InputError> {
    prepare(&read_dir(dir)?, settings)
}

/// Reads the tables and the settings of one run from a folder of CSV files (with an optional
/// `settings.csv`) or from a workbook (`.xlsx`, `.xls`, `.ods`, with an optional `settings`
/// sheet). Settings not in a settings table take r3PG's defaults.
pub fn read_input(path: &Path) -> Result<(Tables, Settings), InputError> {
    let is_book = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["xlsx", "xlsm", "xls", "ods"].contains(&e.to_ascii_lowercase().as_str()));
    let (tables, settings) = if is_book {
        read_workbook(path)?
    } else if path.is_dir() {
        let settings = path.join("settings.csv");
        (read_dir(path)?, settings.is_file().then(|| read_csv(&settings)).transpose()?)
    } else {
        return Err(InputError::Read {
            path: path.display().to_string(),
            message: if path.exists() {
                "not a folder of CSV tables nor an .xlsx workbook".to_string()
            } else {
                "no such folder or workbook".to_string()
            },
        });
    };
    let settings = settings.as_ref().map(read_settings).transpose()?.unwrap_or_default();
    Ok((tables, settings))
}
