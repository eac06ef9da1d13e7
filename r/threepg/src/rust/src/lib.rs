//! The R package's glue: R objects in, threepg's own types through the crates' functions, R
//! objects out. Conversions only: every check and every computation is in the crates below
//! (threepg-io's tables and `prepare`, threepg-batch, and threepg-bindings, which R shares with
//! Python), so R gets the command line's behaviour and messages.
//!
//! The R wrappers (R/*.R) hand every data frame over as a list of columns, each already a
//! double vector (numbers, logicals) or a character vector (text, factors, dates), with its
//! names. A panic is caught here (and by extendr's wrappers) and becomes an R error.
//!
//! Everything is behind the `r` feature, which the package's Makevars turns on: the crate is a
//! member of the project's workspace, whose builds run without R.
#![cfg(feature = "r")]

use extendr_api::prelude::*;
use extendr_api::{single_threaded, Error, GetSexp, SEXP};

type Result<T> = std::result::Result<T, Error>;
use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use threepg_batch::{BatchOptions, Kernel, ParameterTable};
use threepg_bindings::{
    batch_cells, batch_rows, gradient_at, long_cells, output_dates, panic_message, r3pg_array, slot_names, Target,
    Values, N_GROUPS, N_SLOTS,
};
use threepg_core::catalogue::GROUPS;
use threepg_core::{run, FullOutput, Inputs, RunOptions};
use threepg_io::{Column, Table, Tables};
use threepg_problem::ParameterSpace;

/// R's NA_real_ (a NaN with payload 1954).
fn na_real() -> f64 {
    f64::from_bits(0x7FF0_0000_0000_07A2)
}

fn fail(message: impl ToString) -> Error {
    Error::Other(message.to_string())
}

/// Runs `f` and answers R with `list(ok = value)` or `list(error = message)`, which the R
/// wrapper turns into a `stop()`; a panic becomes such an error too (it must never unwind into
/// R). Errors are not returned as Rust `Err`s, which extendr would raise through a panic.
fn guarded<T: Into<Robj>>(f: impl FnOnce() -> Result<T>) -> Robj {
    let result = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(fail(panic_message(p.as_ref()))),
    };
    match result {
        Ok(v) => list!(ok = v.into()).into(),
        Err(Error::Other(m)) => list!(error = m).into(),
        Err(e) => list!(error = e.to_string()).into(),
    }
}

/// The table `source` from a data frame given as a named list of double or character columns.
/// Rows are numbered as R numbers them (the first data row is row 1).
fn table(source: &str, df: &Robj) -> Result<Table> {
    let columns = df.as_list().ok_or_else(|| fail(format!("{source}: expected a data frame")))?;
    let headers: Vec<String> = match df.names() {
        Some(n) => n.map(str::to_string).collect(),
        None => vec![String::new(); columns.len()],
    };
    let values: Vec<Robj> = columns.values().collect();
    let texts: Vec<Option<Vec<&str>>> = values
        .iter()
        .map(|c| if c.as_real_slice().is_some() { None } else { c.as_str_iter().map(|t| t.collect()) })
        .collect();
    let mut cols = Vec::with_capacity(values.len());
    for ((name, col), texts) in headers.iter().zip(&values).zip(&texts) {
        cols.push(match (col.as_real_slice(), texts) {
            (Some(x), _) => Column::Numbers(x),
            (None, Some(t)) => Column::Texts(t),
            (None, None) => return Err(fail(format!("{source}, column \"{name}\": expected numbers or text"))),
        });
    }
    Table::from_columns(source, &headers, &cols).map_err(|e| fail(e.to_string()))
}

fn optional_table(source: &str, df: &Robj) -> Result<Option<Table>> {
    if df.is_null() {
        Ok(None)
    } else {
        table(source, df).map(Some)
    }
}

/// The prepared inputs of one run: the tables through threepg-io's `prepare` (its checks and
/// messages), the settings through its settings reader. Warnings are returned for R to show.
fn prepare(tables: &List) -> Result<(Inputs<f64>, Vec<String>)> {
    let get = |name: &str| -> Robj { tables.dollar(name).unwrap_or_else(|_| r!(NULL)) };
    let t = Tables {
        site: table("site", &get("site"))?,
        species: table("species", &get("species"))?,
        climate: table("climate", &get("climate"))?,
        thinning: optional_table("thinning", &get("thinning"))?,
        parameters: optional_table("parameters", &get("parameters"))?,
        size_dist: optional_table("size_dist", &get("size_dist"))?,
    };
    let settings = threepg_io::read_settings(&table("settings", &get("settings"))?).map_err(fail)?;
    let prepared = threepg_io::prepare(&t, settings).map_err(fail)?;
    Ok((prepared.inputs, prepared.warnings))
}

/// The run options and their notice (threepg-bindings), errors as R errors.
fn run_options(first_call: bool, correct: &str) -> Result<(RunOptions, Vec<String>)> {
    threepg_bindings::run_options(first_call, correct).map_err(fail)
}

/// The month-end date of every output month, as R's Date numbers (days since 1970-01-01).
fn dates(inputs: &Inputs<f64>) -> Vec<f64> {
    output_dates(inputs).into_iter().map(|d| d as f64).collect()
}

/// The output catalogue in r3PG's array order: the 10 group names and the 150 slot names.
fn catalogue() -> (Vec<String>, Vec<String>) {
    (GROUPS.iter().map(|s| s.to_string()).collect(), slot_names())
}

extern "C" {
    /// coded_strings.c: a compact character vector, element i being `levels[codes[i]]` (the
    /// arguments and the result are SEXPs, opaque pointers here).
    fn threepg_coded_strings(codes: *mut c_void, levels: *mut c_void) -> *mut c_void;
}

/// A character vector whose element i is `levels[codes[i] - 1]`, kept as codes until R needs
/// the strings themselves (coded_strings.c); `codes` is an R integer vector of 1-based indices
/// into `levels`.
fn coded_strings(codes: Robj, levels: &[String]) -> Robj {
    debug_assert!(codes.as_integer_slice().is_some_and(|c| c.iter().all(|&c| c >= 1 && c as usize <= levels.len())));
    let levels = Robj::from(levels);
    // SAFETY: both arguments are protected by their Robjs for the call, of the types the C
    // constructor expects (an integer vector of valid codes, a character vector); the result is
    // a new R object, protected by the Robj made of it.
    single_threaded(|| unsafe {
        Robj::from_sexp(threepg_coded_strings(codes.get() as *mut c_void, levels.get() as *mut c_void) as SEXP)
    })
}

/// A new R vector of `len` elements of type `rtype`, not initialised: the caller writes every
/// element before R sees it (extendr's `Integers::new` and `Doubles::new` write each element
/// once more, which costs a tenth of the long table's time).
fn r_vector(rtype: Rtype, len: usize) -> Robj {
    Robj::alloc_vector(extendr_api::rtype_to_sxp(rtype), len)
}

/// r3PG's long table of the run `out`: every cell of its output array (as [`r3pg_array`]
/// writes it) that is not NA or NaN, months fastest, then species, groups and slots, with the
/// cells' array positions (1-based) as row names; `date` (Date), `species`, `group`,
/// `variable` (text), `value`.
fn long_table(out: &FullOutput, days: &[f64], species: &[String]) -> Result<Robj> {
    let mut n = 0;
    long_cells(out, |_| n += 1);
    // the columns are R vectors filled in place (no copy of 80,000-row columns)
    let ints = || r_vector(Rtype::Integers, n);
    let (mut row, mut sp, mut group, mut variable) = (ints(), ints(), ints(), ints());
    let (mut date, mut value) = (r_vector(Rtype::Doubles, n), r_vector(Rtype::Doubles, n));
    {
        let ints = "an integer vector just made";
        let (row_, sp_) = (row.as_integer_slice_mut().expect(ints), sp.as_integer_slice_mut().expect(ints));
        let (group_, variable_) =
            (group.as_integer_slice_mut().expect(ints), variable.as_integer_slice_mut().expect(ints));
        let reals = "a double vector just made";
        let (date_, value_) = (date.as_real_slice_mut().expect(reals), value.as_real_slice_mut().expect(reals));
        let mut i = 0;
        long_cells(out, |c| {
            row_[i] = c.at as i32 + 1;
            date_[i] = days[c.month];
            sp_[i] = c.species as i32 + 1;
            group_[i] = (c.slot % N_GROUPS) as i32 + 1;
            variable_[i] = c.slot as i32 + 1;
            value_[i] = c.value;
            i += 1;
        });
        assert_eq!(i, n);
    }
    let (groups, variables) = catalogue();
    date.set_class(&["Date"])?;
    let names = ["date", "species", "group", "variable", "value"];
    let columns =
        [date, coded_strings(sp, species), coded_strings(group, &groups), coded_strings(variable, &variables), value];
    let mut df: Robj = List::from_names_and_values(names, columns)?.into();
    df.set_attrib("row.names", row)?;
    df.set_class(&["data.frame"])?;
    Ok(df)
}

/// One run: with `df_out` r3PG's long data frame, else its 4-D array `[month, species, group,
/// slot]` (masked cohort-months NA, unused slots 0); with the preparation's warnings and the
/// corrections' note.
#[extendr]
fn threepg_run(tables: List, first_call: bool, correct: &str, df_out: bool) -> Robj {
    guarded(|| {
        let (inputs, warnings) = prepare(&tables)?;
        let (options, notes) = run_options(first_call, correct)?;
        let n_s = inputs.species.len();
        let mut out = FullOutput::with_capacity(inputs.n_months(), n_s);
        run(&inputs, &options, &mut out);
        let cells = out.n_months() * n_s * N_GROUPS * N_SLOTS;
        let result = if df_out {
            let species: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
            long_table(&out, &dates(&inputs), &species)?
        } else {
            let mut a = r_vector(Rtype::Doubles, cells);
            r3pg_array(&out, na_real(), a.as_real_slice_mut().expect("a double vector just made"));
            let dim = [out.n_months(), n_s, N_GROUPS, N_SLOTS];
            a.set_attrib("dim", dim.iter().map(|&d| d as i32).collect::<Vec<i32>>())?;
            a
        };
        Ok(list!(result = result, warnings = warnings, notes = notes))
    })
}

/// CSV text of a data frame (threepg-bindings' `csv_text`).
fn csv_text(source: &str, df: &Robj) -> Result<String> {
    Ok(threepg_bindings::csv_text(&table(source, df)?))
}

/// Many runs: the parameter sets applied to the stand, the chosen variables kept at the chosen
/// months (`last`, `first`, `YYYY-MM`), computed bit for bit as single runs (on the CPU batch
/// engine or the `device` of threepg-gpu's engines).
// One argument per value that run_3PG_batch hands over (R/run_3PG.R).
#[allow(clippy::too_many_arguments)]
#[extendr]
fn threepg_batch(
    tables: List,
    parameter_sets: Robj,
    variables: Vec<String>,
    at: Vec<String>,
    first_call: bool,
    correct: &str,
    device: &str,
    precision: &str,
) -> Robj {
    guarded(|| {
        let (inputs, warnings) = prepare(&tables)?;
        let (options, notes) = run_options(first_call, correct)?;
        let sets = ParameterTable::from_csv(csv_text("parameter_sets", &parameter_sets)?.as_bytes()).map_err(fail)?;
        let cells = batch_cells(&inputs, &variables, &at).map_err(fail)?;
        let opts = BatchOptions { run_options: options, ..BatchOptions::default() };
        let engine = threepg_gpu::Engine::parse(device, precision, opts).map_err(fail)?;
        let reduced = engine.run_parameter_sets(&inputs, &sets, &cells).map_err(fail)?;
        let day = dates(&inputs);
        let (mut run_id, mut species, mut variable, mut date, mut value) = (vec![], vec![], vec![], vec![], vec![]);
        batch_rows(&reduced, &sets, |r| {
            run_id.push(r.run.to_string());
            species.push(inputs.species[r.species].name.clone());
            variable.push(r.var.name().to_string());
            date.push(day[r.month]);
            value.push(r.value);
        });
        Ok(list!(
            run = run_id,
            species = species,
            variable = variable,
            date = date,
            value = value,
            warnings = warnings,
            notes = notes
        ))
    })
}

/// The value of an objective and its gradient with respect to `wrt`, the inputs first set to
/// `values` where given (NA keeps the stand's value). `objective` is an output objective
/// (`variable:NAME[:SPECIES]@last|@first|@YYYY-MM`), or NULL for the log-likelihood of
/// `observations` (a data frame as threepg-io reads it) with standard deviations `sigma`.
// One argument per value that grad_3PG and loglik_3PG hand over (R/run_3PG.R).
#[allow(clippy::too_many_arguments)]
#[extendr]
fn threepg_gradient(
    tables: List,
    wrt: Vec<String>,
    values: Vec<f64>,
    objective: Robj,
    observations: Robj,
    sigma_names: Vec<String>,
    sigma_values: Vec<f64>,
    reverse: bool,
    first_call: bool,
    correct: &str,
) -> Robj {
    guarded(|| {
        let (inputs, warnings) = prepare(&tables)?;
        let (options, notes) = run_options(first_call, correct)?;
        let observations = match objective.as_str() {
            Some(_) => None,
            None => Some(table("observations", &observations)?),
        };
        let sigmas: Vec<(String, f64)> = sigma_names.into_iter().zip(sigma_values).collect();
        let target = match (objective.as_str(), &observations) {
            (None, Some(observations)) => Target::LogLikelihood { observations, sigmas: &sigmas },
            (text, _) => Target::Output(text.unwrap_or_default()),
        };
        let g = gradient_at(inputs, &options, &wrt, &values, target, reverse).map_err(fail)?;
        let (input, species): (Vec<String>, Vec<String>) = g.input.into_iter().unzip();
        let (start, unused) = (g.at, g.unused);
        Ok(list!(
            value = g.value,
            input = input,
            species = species,
            gradient = g.gradient,
            start = start,
            unused = unused,
            warnings = warnings,
            notes = notes
        ))
    })
}

/// A table as a named list of columns for R: numbers as doubles (empty = NA), text otherwise.
fn table_to_r(t: &Table) -> Result<Robj> {
    let (names, values): (Vec<String>, Vec<Robj>) = threepg_bindings::columns(t, na_real())
        .into_iter()
        .map(|(name, v)| {
            let v = match v {
                Values::Numbers(x) => Robj::from(x),
                Values::Texts(t) => Robj::from(t),
            };
            (name, v)
        })
        .unzip();
    Ok(List::from_names_and_values(names, values)?.into())
}

/// The built-in example stand (threepg-io's example tables) as named tables for R.
#[extendr]
fn threepg_example() -> Robj {
    guarded(|| {
        let mut names = Vec::new();
        let mut values = Vec::new();
        for (file, text) in threepg_io::example_tables() {
            let name = file.trim_end_matches(".csv");
            let t = Table::from_csv(name, &text).map_err(fail)?;
            names.push(name.to_string());
            values.push(table_to_r(&t)?);
        }
        List::from_names_and_values(names, values)
    })
}

/// A CSV table read by threepg-io's reader (correctly rounded numbers: the doubles written as
/// shortest round-trip decimals come back exactly), as a named list of columns for R.
#[extendr]
fn threepg_read_csv(path: &str) -> Robj {
    guarded(|| table_to_r(&threepg_io::read_csv(std::path::Path::new(path)).map_err(fail)?))
}

/// The options list of `sensitivity_3PG`: a field, NULL when absent.
fn option(options: &List, name: &str) -> Robj {
    options.dollar(name).unwrap_or_else(|_| r!(NULL))
}

/// A whole number ≥ 0 of the options (`default` when NULL).
fn count(options: &List, name: &str, default: usize) -> Result<usize> {
    let v = option(options, name);
    if v.is_null() {
        return Ok(default);
    }
    match v.as_real() {
        Some(x) if x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 => Ok(x as usize),
        _ => Err(fail(format!("{name}: a whole number >= 0 is needed"))),
    }
}

/// A number of the options (`default` when NULL).
fn number_option(options: &List, name: &str, default: f64) -> Result<f64> {
    let v = option(options, name);
    if v.is_null() {
        return Ok(default);
    }
    v.as_real().ok_or_else(|| fail(format!("{name}: a number is needed")))
}

/// A number of the options, if given (not NULL).
fn optional_number(options: &List, name: &str) -> Result<Option<f64>> {
    if option(options, name).is_null() {
        Ok(None)
    } else {
        number_option(options, name, 0.0).map(Some)
    }
}

/// A text of the options (`default` when NULL).
fn text_option(options: &List, name: &str, default: &str) -> Result<String> {
    let v = option(options, name);
    if v.is_null() {
        return Ok(default.to_string());
    }
    v.as_str().map(str::to_string).ok_or_else(|| fail(format!("{name}: one text is needed")))
}

/// A whole number ≥ 0 of the options, `None` when NULL.
fn optional_count(options: &List, name: &str) -> Result<Option<usize>> {
    if option(options, name).is_null() {
        Ok(None)
    } else {
        count(options, name, 0).map(Some)
    }
}

/// The texts of the options (empty when NULL).
fn texts(options: &List, name: &str) -> Vec<String> {
    option(options, name).as_str_iter().map(|i| i.map(str::to_string).collect()).unwrap_or_default()
}

/// The run options of the options' `first_call` and `correct`, with the corrections' note.
fn options_run(options: &List) -> Result<(RunOptions, Vec<String>)> {
    run_options(option(options, "first_call").as_bool().unwrap_or(false), &text_option(options, "correct", "")?)
}

/// The factor or prior table `df` (the argument `source`) as a parameter space, a default
/// outside its range accepted with the options' `allow_outside_defaults` (and then a warning);
/// `methods` says why the methods never use such a default. With the warnings.
fn space_option(source: &str, df: &Robj, options: &List, methods: &str) -> Result<(ParameterSpace, Vec<String>)> {
    let allow = option(options, "allow_outside_defaults").as_bool().unwrap_or(false);
    threepg_bindings::parameter_space(&table(source, df)?, source, allow, methods, "allow_outside_defaults = TRUE")
        .map_err(fail)
}

/// The standard deviations of the options' `sigma_names` and `sigma_values`.
fn sigma_pairs(options: &List) -> Vec<(String, f64)> {
    let values: Vec<f64> = option(options, "sigma_values").as_real_vector().unwrap_or_default();
    texts(options, "sigma_names").into_iter().zip(values).collect()
}

/// The kernel of the options' `math`.
fn kernel_option(options: &List) -> Result<Kernel> {
    threepg_bindings::kernel(&text_option(options, "math", "exact")?).map_err(fail)
}

/// Global sensitivity analysis of the stand: `method` (`morris`, `sobol`, `dgsm`) of the
/// objectives on the factors of `factors` (a table `param_name,default,min,max`), through
/// threepg-bindings' sensitivity as `threepg sensitivity` runs it. `options` holds the
/// objectives, the standard deviations, the design, the bootstrap and the run options
/// (R/sensitivity.R).
#[extendr]
fn threepg_sensitivity(tables: List, factors: Robj, observations: Robj, options: List) -> Robj {
    use threepg_bindings::sensitivity::{analyse, Design, Request};
    guarded(|| {
        let (inputs, mut warnings) = prepare(&tables)?;
        let (run_options, mut notes) = options_run(&options)?;
        let (space, w) = space_option("factors", &factors, &options, "the sensitivity methods sample the range")?;
        warnings.extend(w);
        let observations = optional_table("observations", &observations)?;
        let nonzero = |name: &str| -> Result<Option<usize>> { Ok(Some(count(&options, name, 0)?).filter(|&j| j > 0)) };
        let request = Request {
            objectives: &texts(&options, "objective"),
            observations: observations.as_ref(),
            sigmas: &sigma_pairs(&options),
            design: Design {
                method: text_option(&options, "method", "morris")?,
                trajectories: count(&options, "trajectories", 1000)?,
                levels: count(&options, "levels", 20)?,
                jump: nonzero("jump")?,
                pool: nonzero("pool")?,
                n: optional_count(&options, "n")?,
                second_order: option(&options, "second_order").as_bool().unwrap_or(false),
                sampling: text_option(&options, "sampling", "sobol")?,
                seed: count(&options, "seed", 0)? as u64,
            },
            resamples: count(&options, "resamples", 1000)?,
            conf_level: number_option(&options, "conf_level", 0.95)?,
            strict: option(&options, "strict").as_bool().unwrap_or(false),
            run_options,
            kernel: kernel_option(&options)?,
        };
        let outcome = analyse(&inputs, &space, &request).map_err(fail)?;
        warnings.extend(outcome.warnings);
        notes.extend(outcome.notes);
        let mut names = vec!["objective".to_string(), "factor".to_string()];
        let mut values = vec![Robj::from(outcome.objective), Robj::from(outcome.factor)];
        for (name, v) in outcome.columns {
            names.push(name);
            values.push(v.into());
        }
        Ok(list!(table = columns(names, values)?, warnings = warnings, notes = notes))
    })
}

/// Named columns as an R list (a data frame once R wraps it).
fn columns(names: Vec<String>, values: Vec<Robj>) -> Result<Robj> {
    Ok(List::from_names_and_values(names, values)?.into())
}

/// The root mean square errors at two points as columns `variable, start, estimate, n`.
fn rmse_columns(rmse: &[(String, f64, f64, usize)]) -> Result<Robj> {
    let variable: Vec<String> = rmse.iter().map(|r| r.0.clone()).collect();
    let start: Vec<f64> = rmse.iter().map(|r| r.1).collect();
    let estimate: Vec<f64> = rmse.iter().map(|r| r.2).collect();
    let n: Vec<i32> = rmse.iter().map(|r| r.3 as i32).collect();
    columns(
        ["variable", "start", "estimate", "n"].map(String::from).to_vec(),
        vec![variable.into(), start.into(), estimate.into(), n.into()],
    )
}

/// Calibration of the stands' parameters against their observations, as `threepg calibrate`
/// runs it (threepg-stand-calibration): `stands` is a list of stands, each a list of `label`,
/// `tables` (as `threepg_run` takes them) and `observations`; `priors` the prior table
/// `param_name,default,min,max[,mean,sd]`; `options` the method and its settings
/// (R/calibrate.R). Returns the estimate (optimisers) or the draws and their summary
/// (samplers), with the RMSE of the fit and the parameters the observations do not identify.
#[extendr]
fn threepg_calibrate(stands: List, priors: Robj, options: List) -> Robj {
    use threepg_calibration::summary::Summary;
    use threepg_stand_calibration::sample;
    guarded(|| {
        let (run_opts, mut notes) = options_run(&options)?;
        let (space, mut warnings) = space_option(
            "priors",
            &priors,
            &options,
            "the calibration methods start from the centre or from prior draws",
        )?;
        let calibrate = texts(&options, "calibrate");
        let ignore_outside = option(&options, "ignore_outside").as_bool().unwrap_or(false);
        let mut given = Vec::with_capacity(stands.len());
        for stand in stands.values() {
            let stand = stand.as_list().ok_or_else(|| fail("stands: a list of stands is needed"))?;
            let label = stand.dollar("label").ok().and_then(|l| l.as_str().map(str::to_string)).unwrap_or_default();
            let tables = stand.dollar("tables").ok().and_then(|t| t.as_list()).ok_or_else(|| fail("stands: tables"))?;
            let at = |m: String| if stands.len() > 1 { format!("stand {label}: {m}") } else { m };
            let (inputs, w) = prepare(&tables).map_err(|e| fail(at(e.to_string())))?;
            warnings.extend(w.into_iter().map(at));
            let observations = stand.dollar("observations").unwrap_or_else(|_| r!(NULL));
            let observations = table("observations", &observations)?;
            given.push(threepg_bindings::calibration::GivenStand { label, inputs, observations });
        }
        let setup = threepg_bindings::calibration::Setup {
            space,
            calibrate: &calibrate,
            ignore_outside,
            ignore_outside_option: "ignore_outside = TRUE",
            sigmas: &sigma_pairs(&options),
            sharing: &text_option(&options, "sigmas", "shared")?,
            run_options: run_opts,
            kernel: kernel_option(&options)?,
        };
        let (problem, n) = threepg_bindings::calibration::problem(given, setup).map_err(fail)?;
        notes.extend(n);
        let seed = count(&options, "seed", 0)? as u64;
        let iterations = optional_count(&options, "iterations")?;
        let chains = optional_count(&options, "chains")?;
        let names = problem.names();
        let method = text_option(&options, "method", "lbfgs")?;
        let result: Robj = match method.as_str() {
            "adam" | "lbfgs" => {
                let optimising = threepg_bindings::calibration::Optimising {
                    method: method.clone(),
                    iterations,
                    gradient_tolerance: number_option(&options, "gradient_tolerance", 1e-6)?,
                    relative_tolerance: optional_number(&options, "relative_tolerance")?,
                    learning_rate: number_option(&options, "learning_rate", 1e-3)?,
                    estimate: text_option(&options, "estimate", "map")?,
                    start: text_option(&options, "start", "centre")?,
                    starts: count(&options, "starts", 1)?,
                    seed,
                };
                let p = threepg_bindings::calibration::point_estimate(&problem, &optimising).map_err(fail)?;
                let e = &p.estimated;
                let f = problem.space().factors();
                let estimate = columns(
                    ["parameter", "estimate", "start", "min", "max", "loglik_gradient"].map(String::from).to_vec(),
                    vec![
                        names.clone().into(),
                        e.x.clone().into(),
                        e.starts[e.best_start].clone().into(),
                        f.iter().map(|f| f.lower).collect::<Vec<f64>>().into(),
                        f.iter().map(|f| f.upper).collect::<Vec<f64>>().into(),
                        e.gradient.clone().into(),
                    ],
                )?;
                let mut start_names =
                    ["start", "objective", "loglik", "iterations", "evaluations", "stop"].map(String::from).to_vec();
                start_names.extend(names.iter().cloned());
                let mut start_cols: Vec<Robj> = vec![
                    (1..=p.starts.len() as i32).collect::<Vec<i32>>().into(),
                    p.starts.iter().map(|r| r.objective).collect::<Vec<f64>>().into(),
                    p.starts.iter().map(|r| r.loglik).collect::<Vec<f64>>().into(),
                    p.starts.iter().map(|r| r.iterations as i32).collect::<Vec<i32>>().into(),
                    p.starts.iter().map(|r| r.evaluations as i32).collect::<Vec<i32>>().into(),
                    p.starts.iter().map(|r| r.stop.clone()).collect::<Vec<String>>().into(),
                ];
                start_cols.extend(
                    (0..names.len()).map(|j| Robj::from(p.starts.iter().map(|r| r.x[j]).collect::<Vec<f64>>())),
                );
                let best = e.best();
                list!(
                    method = p.method,
                    estimate = estimate,
                    starts = columns(start_names, start_cols)?,
                    best_start = e.best_start as i32 + 1,
                    value = e.value,
                    loglik = e.loglik,
                    iterations = best.iterations as i32,
                    stop = best.stop.to_string(),
                    evaluations = e.runs.evaluations() as f64,
                    rmse = rmse_columns(&p.rmse)?,
                    not_identified = e.not_identified.clone()
                )
                .into()
            }
            "nuts" | "dezs" => {
                let sampling = threepg_bindings::calibration::Sampling {
                    method: method.clone(),
                    chains,
                    tune: count(&options, "tune", 1000)? as u64,
                    draws: count(&options, "draws", 1000)? as u64,
                    mass_matrix: text_option(&options, "mass_matrix", "diag")?,
                    init: text_option(&options, "init", "prior")?,
                    iterations: iterations.map(|i| i as u64),
                    burnin: optional_count(&options, "burnin")?.map(|b| b as u64),
                    thin: count(&options, "thin", 1)? as u64,
                    seed,
                    checkpoint: match option(&options, "checkpoint").as_str() {
                        Some(p) => Some((p.into(), count(&options, "checkpoint_every", 1000)? as u64)),
                        None => None,
                    },
                };
                let Some(sampled) =
                    threepg_bindings::calibration::posterior(&problem, &sampling, &mut warnings, &mut notes)
                        .map_err(fail)?
                else {
                    return Ok(list!(result = r!(NULL), warnings = warnings, notes = notes));
                };
                let (divergences, acceptance) = (sampled.divergences.clone(), sampled.acceptance_rate);
                let draws = &sampled.draws;
                let table = Summary::new(draws);
                warnings.extend(threepg_bindings::calibration::convergence_warning(&table));
                let mut summary_names = vec!["parameter".to_string()];
                summary_names.extend(table.columns());
                let mut summary_cols: Vec<Robj> =
                    vec![table.rows.iter().map(|r| r.name.clone()).collect::<Vec<_>>().into()];
                for c in 0..table.columns().len() {
                    summary_cols.push(table.rows.iter().map(|r| r.values()[c]).collect::<Vec<f64>>().into());
                }
                let best = sample::best_draw(draws);
                let centre = problem.space().centre();
                list!(
                    method = method.clone(),
                    draws = draw_columns(draws)?,
                    summary = columns(summary_names, summary_cols)?,
                    evaluations = sampled.evaluations as f64,
                    divergences = divergences
                        .map(|d| Robj::from(d.into_iter().map(|d| d as i32).collect::<Vec<i32>>()))
                        .unwrap_or_else(|| r!(NULL)),
                    acceptance_rate = acceptance.map(Robj::from).unwrap_or_else(|| r!(NULL)),
                    best = best.clone(),
                    rmse = rmse_columns(&threepg_bindings::calibration::rmse(&problem, &centre, &best).map_err(fail)?)?,
                    not_identified = problem.not_identified(&[&centre, &best])
                )
                .into()
            }
            m => return Err(fail(format!("method: `{m}` is not adam, lbfgs, dezs or nuts"))),
        };
        Ok(list!(result = result, warnings = warnings, notes = notes))
    })
}

/// Draws as columns `chain, draw` (1-based, as R counts), the quantities, `lp` and the
/// sampler's statistics.
fn draw_columns(draws: &threepg_calibration::Draws) -> Result<Robj> {
    let (d, n) = (draws.dim(), draws.draws());
    let (mut chain, mut draw) = (Vec::new(), Vec::new());
    let mut quantities: Vec<Vec<f64>> = vec![Vec::new(); d];
    let mut lp = Vec::new();
    let stat_names: Vec<String> =
        draws.chains.first().map(|c| c.stats.iter().map(|(s, _)| s.clone()).collect()).unwrap_or_default();
    let mut stats: Vec<Vec<f64>> = vec![Vec::new(); stat_names.len()];
    for (c, ch) in draws.chains.iter().enumerate() {
        for k in 0..n {
            chain.push(c as i32 + 1);
            draw.push(k as i32 + 1);
            for (j, q) in quantities.iter_mut().enumerate() {
                q.push(ch.values[k * d + j]);
            }
            lp.push(ch.log_density.get(k).copied().unwrap_or(f64::NAN));
            for (s, name) in stats.iter_mut().zip(&stat_names) {
                s.push(ch.stat(name).and_then(|v| v.get(k)).copied().unwrap_or(f64::NAN));
            }
        }
    }
    let mut names = vec!["chain".to_string(), "draw".to_string()];
    names.extend(draws.names.iter().cloned());
    names.push("lp".into());
    names.extend(stat_names);
    let mut values: Vec<Robj> = vec![chain.into(), draw.into()];
    values.extend(quantities.into_iter().map(Robj::from));
    values.push(lp.into());
    values.extend(stats.into_iter().map(Robj::from));
    columns(names, values)
}

extendr_module! {
    mod threepg;
    fn threepg_calibrate;
    fn threepg_sensitivity;
    fn threepg_run;
    fn threepg_batch;
    fn threepg_gradient;
    fn threepg_example;
    fn threepg_read_csv;
}
