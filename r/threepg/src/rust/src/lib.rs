//! The R package's glue: R objects in, threepg's own types through the crates' functions, R
//! objects out. Conversions only: every check and every computation is in the crates below
//! (threepg-io's tables and `prepare`, threepg-batch, threepg-diff), so R gets the command
//! line's behaviour and messages.
//!
//! The R wrappers (R/*.R) hand every data frame over as a list of columns, each already a
//! double vector (numbers, logicals) or a character vector (text, factors, dates), with its
//! names. A panic is caught here (and by extendr's wrappers) and becomes an R error.
//!
//! Everything is behind the `r` feature, which the package's Makevars turns on: the crate is a
//! member of the project's workspace, whose builds run without R.
#![cfg(feature = "r")]

use extendr_api::prelude::*;
use extendr_api::Error;

type Result<T> = std::result::Result<T, Error>;
use std::panic::{catch_unwind, AssertUnwindSafe};
use threepg_batch::{run_parameter_sets, BatchOptions, Cell as OutCell, Month, ParameterTable};
use threepg_core::catalogue::{GROUPS, OUTPUTS};
use threepg_core::{run, FullOutput, Inputs, RunOptions, Var};
use threepg_io::{Cell, Row, Table, Tables};

/// r3PG's output array: 10 groups of 15 slots.
const N_GROUPS: usize = 10;
const N_SLOTS: usize = 15;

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
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(fail(format!("internal error in threepg (please report it): {what}")))
        }
    };
    match result {
        Ok(v) => list!(ok = v.into()).into(),
        Err(Error::Other(m)) => list!(error = m).into(),
        Err(e) => list!(error = e.to_string()).into(),
    }
}

/// Columns that hold text or months, whose numbers messages quote as written.
const TEXT_COLUMNS: &[&str] = &["from", "to", "planted", "species", "parameter", "setting", "value", "date", "run"];

/// A number as it is shown in messages (shortest round-trip form).
fn shown(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The table `source` from a data frame given as a named list of double or character columns.
/// Rows are numbered as R numbers them (the first data row is row 1).
fn table(source: &str, df: &Robj) -> Result<Table> {
    let columns = df.as_list().ok_or_else(|| fail(format!("{source}: expected a data frame")))?;
    let headers: Vec<String> = match df.names() {
        Some(n) => n.map(|s| s.trim().to_string()).collect(),
        None => vec![String::new(); columns.len()],
    };
    let mut cols: Vec<Vec<(Cell, String)>> = Vec::with_capacity(columns.len());
    for (name, col) in headers.iter().zip(columns.values()) {
        let cells: Vec<(Cell, String)> = if let Some(x) = col.as_real_slice() {
            // messages quote a number as written only where it is not finite, implausibly
            // large, or not expected (a month such as `from`): formatting every climate cell
            // would double the call's time
            x.iter()
                .map(|&v| {
                    if v.is_nan() {
                        (Cell::Empty, String::new())
                    } else if v.is_finite() && v.abs() < 1e4 && !TEXT_COLUMNS.contains(&name.as_str()) {
                        (Cell::Number(v), String::new())
                    } else {
                        (Cell::Number(v), shown(v))
                    }
                })
                .collect()
        } else if let Some(s) = col.as_str_iter() {
            s.map(|t| {
                let t = t.trim();
                (Cell::from_field(t), t.to_string())
            })
            .collect()
        } else {
            return Err(fail(format!("{source}, column \"{name}\": expected numbers or text")));
        };
        cols.push(cells);
    }
    let n = cols.first().map_or(0, Vec::len);
    let rows = (0..n)
        .map(|i| {
            let (cells, texts) = cols.iter().map(|c| c[i].clone()).unzip();
            Row { number: i + 1, cells, texts }
        })
        .collect();
    Ok(Table { source: source.to_string(), headers, rows })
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

fn run_options(first_call: bool) -> RunOptions {
    RunOptions { first_call, ..RunOptions::default() }
}

/// Days since 1970-01-01 of the last day of month `m` of `year` (R's Date).
fn month_end_days(year: i32, month: u32) -> f64 {
    // the first day of the next month, minus one (days_from_civil, H. Hinnant)
    let (y, m) = if month == 12 { (year + 1, 1) } else { (year, month + 1) };
    let y = if m <= 2 { y - 1 } else { y } as i64;
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m as i64 + 9) % 12;
    let doy = (153 * mp + 2) / 5;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    (era * 146097 + doe - 719468 - 1) as f64
}

fn dates(inputs: &Inputs<f64>) -> Vec<f64> {
    (0..inputs.n_months()).map(|i| inputs.date(i)).map(|d| month_end_days(d.year, d.month)).collect()
}

/// The output catalogue in r3PG's array order: the 10 group names and the 150 variable names
/// (`[group, slot]`, column-major), the unused slots named as r3PG names them.
#[extendr]
fn threepg_catalogue() -> List {
    let mut names: Vec<String> = Vec::with_capacity(N_GROUPS * N_SLOTS);
    for v in 1..=N_SLOTS {
        for g in 1..=N_GROUPS {
            let name = OUTPUTS
                .iter()
                .find(|o| o.group_id as usize == g && o.variable_id as usize == v)
                .map(|o| o.name.to_string())
                .unwrap_or_else(|| if (g, v) == (8, 6) { "volume_extracted".into() } else { format!("var_{g}_{v}") });
            names.push(name);
        }
    }
    list!(groups = GROUPS.iter().map(|s| s.to_string()).collect::<Vec<_>>(), variables = names)
}

/// One run: the 4-D array `[month, species, group, slot]` as r3PG fills it (masked cohort-months
/// NA, unused slots 0), the month-end dates, the species names and the preparation's warnings.
#[extendr]
fn threepg_run(tables: List, first_call: bool) -> Robj {
    guarded(|| {
        let (inputs, warnings) = prepare(&tables)?;
        let mut out = FullOutput::new();
        run(&inputs, &run_options(first_call), &mut out);
        let (n_m, n_s) = (out.n_months(), inputs.species.len());
        let mut array = vec![0.0; n_m * n_s * N_GROUPS * N_SLOTS];
        let at = |m: usize, s: usize, g: usize, v: usize| m + n_m * (s + n_s * (g + N_GROUPS * v));
        for var in Var::ALL {
            let info = var.info();
            let (g, v) = (info.group_id as usize - 1, info.variable_id as usize - 1);
            for s in 0..n_s {
                for m in 0..n_m {
                    array[at(m, s, g, v)] = out.get(m, s, *var).unwrap_or(f64::NAN);
                }
            }
        }
        // r3PG blanks every slot of a species in a month where it is masked
        for s in 0..n_s {
            for m in 0..n_m {
                if out.get(m, s, Var::stems_n).is_none() {
                    for g in 0..N_GROUPS {
                        for v in 0..N_SLOTS {
                            array[at(m, s, g, v)] = na_real();
                        }
                    }
                }
            }
        }
        let species: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
        Ok(list!(
            array = array,
            dim = vec![n_m as i32, n_s as i32, N_GROUPS as i32, N_SLOTS as i32],
            dates = dates(&inputs),
            species = species,
            warnings = warnings
        ))
    })
}

/// CSV text of a data frame, numbers in their shortest round-trip form, so that the batch
/// crate's own parameter-table reader (its checks and messages) reads exactly these values.
fn csv_text(df: &Robj) -> Result<String> {
    let t = table("parameter_sets", df)?;
    let field = |s: &str| {
        if s.contains([',', '"', '\n', '\r']) || s != s.trim() {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let mut text = t.headers.iter().map(|h| field(h)).collect::<Vec<_>>().join(",");
    text.push('\n');
    for row in &t.rows {
        let cells: Vec<String> = row
            .cells
            .iter()
            .zip(&row.texts)
            .map(|(c, s)| match c {
                Cell::Empty => String::new(),
                Cell::Number(x) => shown(*x),
                Cell::Text(_) => field(s),
            })
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    Ok(text)
}

/// Many runs: the parameter sets applied to the stand, the chosen variables kept at the chosen
/// months (`last`, `first`, `YYYY-MM`), computed bit for bit as single runs.
#[extendr]
fn threepg_batch(
    tables: List,
    parameter_sets: Robj,
    variables: Vec<String>,
    at: Vec<String>,
    first_call: bool,
) -> Robj {
    guarded(|| {
        let (inputs, warnings) = prepare(&tables)?;
        let sets = ParameterTable::from_csv(csv_text(&parameter_sets)?.as_bytes()).map_err(fail)?;
        let vars = variables
            .iter()
            .map(|v| Var::from_name(v).ok_or_else(|| fail(format!("variables: unknown output variable `{v}`"))))
            .collect::<Result<Vec<_>>>()?;
        let months = at
            .iter()
            .map(|a| inputs.output_row(a).map_err(|e| fail(format!("at: {e}"))))
            .collect::<Result<Vec<_>>>()?;
        let mut cells: Vec<OutCell> = Vec::new();
        for &m in &months {
            for s in 0..inputs.species.len() {
                for &var in &vars {
                    cells.push(OutCell { species: s, var, month: Month::Index(m) });
                }
            }
        }
        let opts = BatchOptions { run_options: run_options(first_call), ..BatchOptions::default() };
        let reduced = run_parameter_sets(&inputs, &sets, &cells, &opts).map_err(fail)?;
        let day = dates(&inputs);
        let (mut run_id, mut species, mut variable, mut date, mut value) = (vec![], vec![], vec![], vec![], vec![]);
        for r in 0..reduced.n_runs() {
            for (k, cell) in reduced.cells.iter().enumerate() {
                let Some(v) = reduced.get(r, k) else { continue };
                let Month::Index(m) = cell.month else { continue };
                run_id.push(sets.run_id(r).to_string());
                species.push(inputs.species[cell.species].name.clone());
                variable.push(cell.var.name().to_string());
                date.push(day[m]);
                value.push(v);
            }
        }
        Ok(list!(run = run_id, species = species, variable = variable, date = date, value = value, warnings = warnings))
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
) -> Robj {
    guarded(|| {
        let (mut inputs, warnings) = prepare(&tables)?;
        let wrt = threepg_diff::spec::parse_wrt(wrt.iter().map(String::as_str), &inputs)
            .map_err(|e| fail(format!("wrt: {e}")))?;
        let mut unused: Vec<&str> = Vec::new();
        let mut objective = if let Some(text) = objective.as_str() {
            threepg_diff::spec::parse_output_objective(text, &inputs).map_err(|e| fail(format!("objective: {e}")))?
        } else {
            let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
            let obs = threepg_io::observations(&table("observations", &observations)?, &names).map_err(fail)?;
            let sigmas = threepg_diff::spec::parse_sigmas(
                sigma_names.iter().map(String::as_str).zip(sigma_values.iter().copied()),
            )
            .map_err(|e| fail(format!("sigma: {e}")))?;
            let (o, u) = threepg_diff::spec::likelihood(obs, sigmas);
            unused = u;
            o
        };
        if !values.is_empty() && values.len() != wrt.len() {
            return Err(fail(format!("values: {} values for {} inputs in wrt", values.len(), wrt.len())));
        }
        for (w, &v) in wrt.iter().zip(&values) {
            if !v.is_nan() {
                threepg_diff::set(&mut inputs, &mut objective, w, v).map_err(|e| fail(format!("values: {e}")))?;
            }
        }
        let start = wrt
            .iter()
            .map(|w| threepg_diff::get(&inputs, &objective, w))
            .collect::<std::result::Result<Vec<f64>, String>>()
            .map_err(fail)?;
        let mode = if reverse { threepg_diff::Mode::Reverse } else { threepg_diff::Mode::Forward };
        let mut g =
            threepg_diff::gradient_with(&inputs, &run_options(first_call), &wrt, &objective, mode).map_err(fail)?;
        if g.value.is_nan() {
            g.gradient.iter_mut().for_each(|d| *d = f64::NAN);
        }
        let (input, species): (Vec<String>, Vec<String>) =
            wrt.iter().map(|w| threepg_diff::spec::describe(w, &inputs)).unzip();
        let unused: Vec<String> = unused.into_iter().map(str::to_string).collect();
        Ok(list!(
            value = g.value,
            input = input,
            species = species,
            gradient = g.gradient,
            start = start,
            unused = unused,
            warnings = warnings
        ))
    })
}

/// A table as a named list of columns for R: numbers as doubles (empty = NA), text otherwise.
fn table_to_r(t: &Table) -> Result<Robj> {
    let values: Vec<Robj> = (0..t.headers.len())
        .map(|c| {
            let cells: Vec<&Cell> = t.rows.iter().map(|r| r.cells.get(c).unwrap_or(&Cell::Empty)).collect();
            if cells.iter().all(|x| matches!(x, Cell::Number(_) | Cell::Empty)) {
                let v: Vec<f64> = cells.iter().map(|x| if let Cell::Number(v) = x { *v } else { na_real() }).collect();
                Robj::from(v)
            } else {
                let v: Vec<String> = t.rows.iter().map(|r| r.texts.get(c).cloned().unwrap_or_default()).collect();
                Robj::from(v)
            }
        })
        .collect();
    Ok(List::from_names_and_values(t.headers.clone(), values)?.into())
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

extendr_module! {
    mod threepg;
    fn threepg_catalogue;
    fn threepg_run;
    fn threepg_batch;
    fn threepg_gradient;
    fn threepg_example;
    fn threepg_read_csv;
}
