//! The functions of `threepg._threepg` (see the crate's documentation).

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};
use threepg_batch::{BatchOptions, ParameterTable};
use threepg_bindings::{
    batch_cells, batch_rows, columns, gradient_at, long_cells, output_dates, panic_message, r3pg_array, slot_names,
    Target, Values, N_GROUPS, N_SLOTS,
};
use threepg_core::catalogue::{GROUPS, OUTPUTS};
use threepg_core::{run, FullOutput, Inputs, RunOptions, Settings};
use threepg_io::{Column, Table, Tables};

/// Runs `f` without the GIL, a panic turned into a `RuntimeError` and an error message into a
/// `ValueError`.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T, String> + Send) -> PyResult<T> {
    let result = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match result {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(message)) => Err(PyValueError::new_err(message)),
        Err(p) => Err(PyRuntimeError::new_err(panic_message(p.as_ref()))),
    }
}

/// One column as Python hands it over: a float64 numpy array, or a list of strings.
enum PyColumn<'py> {
    Numbers(PyReadonlyArray1<'py, f64>),
    Texts(Vec<String>),
}

/// The table `source` from a dict of columns (`None`: no table).
fn table(source: &str, columns: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Table>> {
    let Some(columns) = columns.filter(|c| !c.is_none()) else { return Ok(None) };
    let dict = columns
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err(format!("{source}: expected a table (a DataFrame or a dict of columns)")))?;
    let mut headers = Vec::with_capacity(dict.len());
    let mut held = Vec::with_capacity(dict.len());
    for (name, column) in dict.iter() {
        let name: String = name.extract()?;
        let column = if let Ok(x) = column.extract::<PyReadonlyArray1<'_, f64>>() {
            PyColumn::Numbers(x)
        } else if let Ok(t) = column.extract::<Vec<String>>() {
            PyColumn::Texts(t)
        } else {
            return Err(PyValueError::new_err(format!("{source}, column \"{name}\": expected numbers or text")));
        };
        headers.push(name);
        held.push(column);
    }
    let texts: Vec<Vec<&str>> = held
        .iter()
        .map(|c| match c {
            PyColumn::Texts(t) => t.iter().map(String::as_str).collect(),
            PyColumn::Numbers(_) => Vec::new(),
        })
        .collect();
    let mut cols = Vec::with_capacity(held.len());
    for (c, t) in held.iter().zip(&texts) {
        cols.push(match c {
            PyColumn::Numbers(x) => Column::Numbers(x.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?),
            PyColumn::Texts(_) => Column::Texts(t),
        });
    }
    Table::from_columns(source, &headers, &cols).map(Some).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The tables and settings of one run: `stand` is a folder of CSV tables or a workbook (a
/// path, read as the command line reads it), or a dict of tables (keys `site`, `species`,
/// `climate`, `thinning`, `parameters`, `size_dist`, `settings`; each a dict of columns).
fn stand(stand: &Bound<'_, PyAny>) -> PyResult<(Tables, Settings)> {
    stand_tables(stand, true)
}

/// [`stand`], its climate table optional where `climate` is false (a grid gives each cell's).
fn stand_tables(stand: &Bound<'_, PyAny>, climate: bool) -> PyResult<(Tables, Settings)> {
    if let Ok(path) = stand.extract::<std::path::PathBuf>() {
        if !climate {
            let s = threepg_grid::Stand::read(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
            return Ok((s.tables, s.settings));
        }
        return threepg_io::read_input(&path).map_err(|e| PyValueError::new_err(e.to_string()));
    }
    let tables = stand
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("stand: expected a folder or workbook path, or a dict of tables"))?;
    let get = |name: &str| -> PyResult<Option<Table>> { table(name, tables.get_item(name)?.as_ref()) };
    let required = |name: &str| -> PyResult<Table> {
        get(name)?.ok_or_else(|| PyValueError::new_err(format!("{name}: the table is required")))
    };
    let t = Tables {
        site: required("site")?,
        species: required("species")?,
        climate: match get("climate")? {
            Some(t) => t,
            None if !climate => Table { source: "climate".into(), headers: vec![], rows: vec![] },
            None => return Err(PyValueError::new_err("climate: the table is required")),
        },
        thinning: get("thinning")?,
        parameters: get("parameters")?,
        size_dist: get("size_dist")?,
    };
    let settings = match get("settings")? {
        Some(s) => threepg_io::read_settings(&s).map_err(|e| PyValueError::new_err(e.to_string()))?,
        None => Settings::default(),
    };
    Ok((t, settings))
}

/// The prepared inputs of the tables (threepg-io's checks and messages) and its warnings.
fn prepare(t: &Tables, settings: Settings) -> Result<(Inputs<f64>, Vec<String>), String> {
    let prepared = threepg_io::prepare(t, settings).map_err(|e| e.to_string())?;
    Ok((prepared.inputs, prepared.warnings))
}

/// A table as a dict of columns: numbers as a float64 array (empty = NaN), text as a list.
fn table_to_py<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values) in columns(t, f64::NAN) {
        match values {
            Values::Numbers(x) => d.set_item(name, x.into_pyarray(py))?,
            Values::Texts(t) => d.set_item(name, t)?,
        }
    }
    Ok(d)
}

/// The built-in example stand: its tables as dicts of columns (with its settings table).
#[pyfunction]
fn example(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for (file, text) in threepg_io::example_tables() {
        let name = file.trim_end_matches(".csv");
        let t = Table::from_csv(name, &text).map_err(|e| PyValueError::new_err(e.to_string()))?;
        out.set_item(name, table_to_py(py, &t)?)?;
    }
    Ok(out)
}

/// A CSV file read by threepg-io's reader (numbers correctly rounded), as a dict of columns.
#[pyfunction]
fn read_csv<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
    let t = threepg_io::read_csv(std::path::Path::new(path)).map_err(|e| PyValueError::new_err(e.to_string()))?;
    table_to_py(py, &t)
}

/// r3PG's output catalogue: per output, `(name, group, group_id, variable_id, unit,
/// description)`; and the 10 group names and 150 slot names of the output array.
#[pyfunction]
fn catalogue(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let outputs: Vec<(&str, &str, u8, u8, &str, &str)> =
        OUTPUTS.iter().map(|o| (o.name, o.group, o.group_id, o.variable_id, o.unit, o.description)).collect();
    d.set_item("outputs", outputs)?;
    d.set_item("groups", GROUPS.to_vec())?;
    d.set_item("slots", slot_names())?;
    Ok(d)
}

/// r3PG's long table as the columns of a pandas DataFrame: the month's last day as
/// `datetime64[ns]` values, the codes of the species (into `names`, the species' distinct
/// names: cohorts of one species share its name), of the group (into the catalogue's groups)
/// and of the variable (into its slot names), and the value.
struct LongRows {
    date: Vec<i64>,
    species: Vec<i32>,
    names: Vec<String>,
    group: Vec<i8>,
    variable: Vec<i16>,
    value: Vec<f64>,
}

impl LongRows {
    /// The long table of the run `out` of `inputs` (`dates`: its output months as days since
    /// 1970-01-01), in r3PG's order.
    fn of(out: &FullOutput, dates: &[i64], inputs: &Inputs<f64>) -> Self {
        const NS_PER_DAY: i64 = 86_400 * 1_000_000_000;
        let n = out.n_months() * out.n_species * N_GROUPS * N_SLOTS;
        let mut names: Vec<String> = Vec::new();
        let code: Vec<i32> = inputs
            .species
            .iter()
            .map(|s| match names.iter().position(|n| *n == s.name) {
                Some(i) => i as i32,
                None => {
                    names.push(s.name.clone());
                    names.len() as i32 - 1
                }
            })
            .collect();
        let mut r = LongRows {
            date: Vec::with_capacity(n),
            species: Vec::with_capacity(n),
            names,
            group: Vec::with_capacity(n),
            variable: Vec::with_capacity(n),
            value: Vec::with_capacity(n),
        };
        long_cells(out, |c| {
            r.date.push(dates[c.month] * NS_PER_DAY);
            r.species.push(code[c.species]);
            r.group.push((c.slot % N_GROUPS) as i8);
            r.variable.push(c.slot as i16);
            r.value.push(c.value);
        });
        r
    }
}

/// One run: r3PG's output array (`[month, species, group, slot]`, column-major, flattened;
/// masked cohort-months NaN), or with `long` the columns of r3PG's long table ([`LongRows`]);
/// its dimensions, the species, the month-end dates (days since 1970-01-01), the preparation's
/// warnings and the corrections' notice.
#[pyfunction]
#[pyo3(signature = (stand, long = false, first_call = false, correct = ""))]
fn run_stand<'py>(
    py: Python<'py>,
    stand: &Bound<'py, PyAny>,
    long: bool,
    first_call: bool,
    correct: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, settings) = self::stand(stand)?;
    let (array, rows, dims, species, dates, warnings, notes) = detached(py, || {
        let (inputs, warnings) = prepare(&t, settings)?;
        let (options, notes) = threepg_bindings::run_options(first_call, correct)?;
        let n_s = inputs.species.len();
        let mut out = FullOutput::with_capacity(inputs.n_months(), n_s);
        run(&inputs, &options, &mut out);
        let n_m = out.n_months();
        let dates = output_dates(&inputs);
        let (array, rows) = if long {
            (Vec::new(), Some(LongRows::of(&out, &dates, &inputs)))
        } else {
            let mut array = vec![0.0; n_m * n_s * N_GROUPS * N_SLOTS];
            r3pg_array(&out, f64::NAN, &mut array);
            (array, None)
        };
        let species: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
        Ok((array, rows, (n_m, n_s, N_GROUPS, N_SLOTS), species, dates, warnings, notes))
    })?;
    let d = PyDict::new(py);
    match rows {
        Some(r) => {
            d.set_item("date", r.date.into_pyarray(py))?;
            d.set_item("species_code", r.species.into_pyarray(py))?;
            d.set_item("species_names", r.names)?;
            d.set_item("group", r.group.into_pyarray(py))?;
            d.set_item("variable", r.variable.into_pyarray(py))?;
            d.set_item("value", r.value.into_pyarray(py))?;
        }
        None => d.set_item("array", array.into_pyarray(py))?,
    }
    d.set_item("dims", dims)?;
    d.set_item("species", species)?;
    d.set_item("dates", dates.into_pyarray(py))?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    Ok(d)
}

/// Many runs of one stand: the parameter sets (a table as `--parameter-sets` reads it) applied
/// to it, the variables kept at the months of `at`, on all cores (or `threads`) or on the
/// `device` of threepg-gpu's engines, with the GIL released. Returns the long columns `run,
/// species, variable, date, value`.
// One argument per option that `threepg.run_batch` hands over.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (stand, parameter_sets, variables, at, math = "exact", threads = 0, first_call = false, correct = "", device = "cpu", precision = "double"))]
fn run_batch<'py>(
    py: Python<'py>,
    stand: &Bound<'py, PyAny>,
    parameter_sets: &Bound<'py, PyAny>,
    variables: Vec<String>,
    at: Vec<String>,
    math: &str,
    threads: usize,
    first_call: bool,
    correct: &str,
    device: &str,
    precision: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, settings) = self::stand(stand)?;
    let sets = table("parameter_sets", Some(parameter_sets))?
        .ok_or_else(|| PyValueError::new_err("parameter_sets: a table of parameter sets is needed"))?;
    let kernel = threepg_bindings::kernel(math).map_err(PyValueError::new_err)?;
    type Columns = (Vec<String>, Vec<String>, Vec<String>, Vec<i64>, Vec<f64>, Vec<String>, Vec<String>);
    let (run_id, species, variable, date, value, warnings, notes): Columns = detached(py, || {
        let (inputs, warnings) = prepare(&t, settings)?;
        let (options, notes) = threepg_bindings::run_options(first_call, correct)?;
        let sets = ParameterTable::from_csv(threepg_bindings::csv_text(&sets).as_bytes()).map_err(|e| e.to_string())?;
        let cells = batch_cells(&inputs, &variables, &at)?;
        let opts = BatchOptions { run_options: options, kernel, threads, ..BatchOptions::default() };
        let engine = threepg_gpu::Engine::parse(device, precision, opts)?;
        let reduced = engine.run_parameter_sets(&inputs, &sets, &cells).map_err(|e| e.to_string())?;
        let day = output_dates(&inputs);
        let mut c: Columns = Default::default();
        batch_rows(&reduced, &sets, |r| {
            c.0.push(r.run.to_string());
            c.1.push(inputs.species[r.species].name.clone());
            c.2.push(r.var.name().to_string());
            c.3.push(day[r.month]);
            c.4.push(r.value);
        });
        c.5 = warnings;
        c.6 = notes;
        Ok(c)
    })?;
    let d = PyDict::new(py);
    d.set_item("run", run_id)?;
    d.set_item("species", species)?;
    d.set_item("variable", variable)?;
    d.set_item("date", date.into_pyarray(py))?;
    d.set_item("value", value.into_pyarray(py))?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    Ok(d)
}

/// The value of an output objective (`objective`) or of the log-likelihood of `observations`
/// (with the standard deviations `sigma`, a dict by variable) and its exact gradient with
/// respect to `wrt`, the inputs first set to `values` where given (NaN keeps the stand's).
// One argument per option that `threepg.gradient` and `threepg.log_likelihood` hand over.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (stand, wrt, values, objective, observations, sigma, reverse = true, first_call = false, correct = ""))]
fn gradient<'py>(
    py: Python<'py>,
    stand: &Bound<'py, PyAny>,
    wrt: Vec<String>,
    values: Vec<f64>,
    objective: Option<String>,
    observations: Option<Bound<'py, PyAny>>,
    sigma: Vec<(String, f64)>,
    reverse: bool,
    first_call: bool,
    correct: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, settings) = self::stand(stand)?;
    let observations = match &objective {
        Some(_) => None,
        None => Some(
            table("observations", observations.as_ref())?
                .ok_or_else(|| PyValueError::new_err("observations: a table of observations is needed"))?,
        ),
    };
    let (g, warnings, notes) = detached(py, || {
        let (inputs, warnings) = prepare(&t, settings)?;
        let (options, notes): (RunOptions, Vec<String>) = threepg_bindings::run_options(first_call, correct)?;
        let target = match (&objective, &observations) {
            (None, Some(observations)) => Target::LogLikelihood { observations, sigmas: &sigma },
            (text, _) => Target::Output(text.as_deref().unwrap_or_default()),
        };
        Ok((gradient_at(inputs, &options, &wrt, &values, target, reverse)?, warnings, notes))
    })?;
    let (input, species): (Vec<String>, Vec<String>) = g.input.into_iter().unzip();
    let d = PyDict::new(py);
    d.set_item("value", g.value)?;
    d.set_item("input", input)?;
    d.set_item("species", species)?;
    d.set_item("gradient", g.gradient.into_pyarray(py))?;
    d.set_item("at", g.at.into_pyarray(py))?;
    d.set_item("unused", g.unused)?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    Ok(d)
}

/// A grid run: `n` cells with their site and species `values` (a dict of float64 arrays over
/// the cells) and `climate` (a dict of float64 arrays of `n × len(months)` values, cell after
/// cell; `months` as `YYYY-MM`), each run at every parameter set of `draws` (a table as
/// `--parameter-sets` reads it, or `None`: the stand's parameters), reduced per cell. Returns
/// the arrays of `threepg_grid::sink::memory::MemorySink` and the layout's labels.
// One argument per option that `threepg.xarray.run_grid` hands over.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (stand, n, values, climate, months, draws, variables, at, quantiles, moments = true,
    every_draw = false, math = "exact", threads = 0, first_call = false, correct = ""))]
fn grid<'py>(
    py: Python<'py>,
    stand: &Bound<'py, PyAny>,
    n: usize,
    values: Vec<(String, PyReadonlyArray1<'py, f64>)>,
    climate: Vec<(String, PyReadonlyArray1<'py, f64>)>,
    months: Vec<String>,
    draws: Option<Bound<'py, PyAny>>,
    variables: Vec<String>,
    at: Vec<String>,
    quantiles: Vec<f64>,
    moments: bool,
    every_draw: bool,
    math: &str,
    threads: usize,
    first_call: bool,
    correct: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (tables, settings) = stand_tables(stand, false)?;
    let draws = match &draws {
        Some(d) if !d.is_none() => Some(
            table("draws", Some(d))?
                .ok_or_else(|| PyValueError::new_err("draws: a table of parameter sets is needed"))?,
        ),
        _ => None,
    };
    let kernel = threepg_bindings::kernel(math).map_err(PyValueError::new_err)?;
    let owned = |list: Vec<(String, PyReadonlyArray1<'py, f64>)>| -> PyResult<Vec<(String, Vec<f64>)>> {
        list.into_iter()
            .map(|(k, v)| Ok((k, v.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?.to_vec())))
            .collect()
    };
    let (values, climate) = (owned(values)?, owned(climate)?);
    let sink = detached(py, || {
        let months = months
            .iter()
            .map(|m| threepg_core::YearMonth::parse(m).ok_or_else(|| format!("months: `{m}` is not a month YYYY-MM")))
            .collect::<Result<Vec<_>, _>>()?;
        let mut source =
            threepg_grid::source::arrays::ArrayGrid::new(n, values, climate, &months).map_err(|e| e.to_string())?;
        let (run_options, notes) = threepg_bindings::run_options(first_call, correct)?;
        let draws = match &draws {
            Some(t) => threepg_grid::DrawSet::Sets(
                ParameterTable::from_csv(threepg_bindings::csv_text(t).as_bytes())
                    .map_err(|e| format!("draws: {e}"))?,
            ),
            None => threepg_grid::DrawSet::stand_parameters(),
        };
        let request = threepg_grid::Request {
            variables: variables
                .iter()
                .map(|v| {
                    threepg_core::Var::from_name(v).ok_or_else(|| format!("variables: `{v}` is not an output variable"))
                })
                .collect::<Result<_, _>>()?,
            months: at
                .iter()
                .map(|a| {
                    threepg_batch::Month::parse(a)
                        .ok_or_else(|| format!("at: `{a}` is not `last`, `first` or a month YYYY-MM"))
                })
                .collect::<Result<_, _>>()?,
            quantiles,
            moments,
            every_draw,
        };
        let stand = threepg_grid::Stand { tables, settings, prepare: Default::default() };
        let options = threepg_grid::GridOptions {
            batch: BatchOptions { kernel, threads, run_options, ..BatchOptions::default() },
            ..Default::default()
        };
        let mut sink = threepg_grid::sink::memory::MemorySink::default();
        let report =
            threepg_grid::run(&mut source, &stand, &draws, &request, &options, &mut sink).map_err(|e| e.to_string())?;
        Ok((sink, report.warnings, notes))
    })?;
    let (sink, warnings, notes) = sink;
    let layout = sink.layout.expect("the run began");
    let d = PyDict::new(py);
    d.set_item("values", sink.values.into_pyarray(py))?;
    d.set_item("n", sink.n.into_iter().map(|x| x as i64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("draws", sink.draws.into_pyarray(py))?;
    d.set_item("variables", layout.variables.iter().map(|v| v.name()).collect::<Vec<_>>())?;
    d.set_item("months", layout.months.iter().map(|m| m.end_days()).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("species", layout.species)?;
    d.set_item("stats", layout.stats)?;
    d.set_item("draw_ids", layout.draws)?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    Ok(d)
}

/// A parameter-range table (`param_name,default,min,max[,mean,sd]`, as `threepg sensitivity
/// --ranges` and `threepg calibrate --priors` read it) as its factors (names, bounds, defaults)
/// and fixed values, with the problem layer's checks and messages.
#[pyfunction]
#[pyo3(signature = (ranges, allow_outside_defaults = true))]
fn parameter_space<'py>(
    py: Python<'py>,
    ranges: &Bound<'py, PyAny>,
    allow_outside_defaults: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let t = table("ranges", Some(ranges))?.ok_or_else(|| PyValueError::new_err("ranges: a table is needed"))?;
    let (space, warnings) = threepg_bindings::parameter_space(
        &t,
        "ranges",
        allow_outside_defaults,
        "Morris, Sobol and DGSM only sample the ranges",
        "allow_outside_defaults=True",
    )
    .map_err(PyValueError::new_err)?;
    let f = space.factors();
    let d = PyDict::new(py);
    d.set_item("names", f.iter().map(|f| f.name.clone()).collect::<Vec<_>>())?;
    d.set_item("lower", f.iter().map(|f| f.lower).collect::<Vec<_>>())?;
    d.set_item("upper", f.iter().map(|f| f.upper).collect::<Vec<_>>())?;
    d.set_item("default", f.iter().map(|f| f.default).collect::<Vec<_>>())?;
    let fixed: Vec<(String, f64)> = space.fixed().iter().filter_map(|x| x.value.map(|v| (x.name.clone(), v))).collect();
    d.set_item("fixed", fixed)?;
    d.set_item("warnings", warnings)?;
    Ok(d)
}

/// Morris, Sobol or DGSM (`method`) of the stand's `objective`s on the factors of `factors` (a
/// table `param_name,default,min,max`), as `threepg sensitivity` runs it (threepg-bindings'
/// sensitivity, which R's `sensitivity_3PG` uses too). Returns the columns `objective`,
/// `factor` and the method's (SALib's names), with the warnings and notes.
// One argument per option that `threepg.sensitivity` hands over.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (stand, factors, method = "morris".to_string(), objective = vec!["loglik".to_string()], observations = None,
    sigma = vec![], trajectories = 1000, levels = 20, jump = None, pool = None, n = None, second_order = false,
    sampling = "sobol".to_string(), seed = 0, resamples = 1000, conf_level = 0.95, math = "exact", strict = false,
    allow_outside_defaults = false, first_call = false, correct = ""))]
fn sensitivity<'py>(
    py: Python<'py>,
    stand: &Bound<'py, PyAny>,
    factors: &Bound<'py, PyAny>,
    method: String,
    objective: Vec<String>,
    observations: Option<Bound<'py, PyAny>>,
    sigma: Vec<(String, f64)>,
    trajectories: usize,
    levels: usize,
    jump: Option<usize>,
    pool: Option<usize>,
    n: Option<usize>,
    second_order: bool,
    sampling: String,
    seed: u64,
    resamples: usize,
    conf_level: f64,
    math: &str,
    strict: bool,
    allow_outside_defaults: bool,
    first_call: bool,
    correct: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use threepg_bindings::sensitivity::{analyse, Design, Request};
    let (t, settings) = self::stand(stand)?;
    let factors =
        table("factors", Some(factors))?.ok_or_else(|| PyValueError::new_err("factors: a table is needed"))?;
    let observations = table("observations", observations.as_ref())?;
    let kernel = threepg_bindings::kernel(math).map_err(PyValueError::new_err)?;
    let (outcome, mut warnings, mut notes) = detached(py, || {
        let (inputs, mut warnings) = prepare(&t, settings)?;
        let (run_options, notes) = threepg_bindings::run_options(first_call, correct)?;
        let (space, w) = threepg_bindings::parameter_space(
            &factors,
            "factors",
            allow_outside_defaults,
            "the sensitivity methods sample the range",
            "allow_outside_defaults=True",
        )?;
        warnings.extend(w);
        let design = Design { method, trajectories, levels, jump, pool, n, second_order, sampling, seed };
        let request = Request {
            objectives: &objective,
            observations: observations.as_ref(),
            sigmas: &sigma,
            design,
            resamples,
            conf_level,
            strict,
            run_options,
            kernel,
        };
        Ok((analyse(&inputs, &space, &request)?, warnings, notes))
    })?;
    warnings.extend(outcome.warnings);
    notes.extend(outcome.notes);
    let columns = PyDict::new(py);
    columns.set_item("objective", outcome.objective)?;
    columns.set_item("factor", outcome.factor)?;
    for (name, v) in outcome.columns {
        columns.set_item(name, v.into_pyarray(py))?;
    }
    let d = PyDict::new(py);
    d.set_item("table", columns)?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    Ok(d)
}

/// The stands' parameters (`stands`: a list of `(label, stand, observations)`) calibrated under
/// the prior table `priors` by `method`, as `threepg calibrate` calibrates them
/// (threepg-bindings' calibration, which R's `calibrate_3PG` uses too): a point estimate
/// (`lbfgs`, `adam`: the estimate, every start, the fit) or a posterior (`nuts`, `dezs`: the
/// draws per chain as `values[chain][draw][quantity]`, `lp`, the sampler's statistics, ArviZ's
/// summary as threepg computes it, the sampler's report; `None` for the draws while a DEzs run is
/// within its burn-in).
// One argument per option that `threepg.calibrate` hands over.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (stands, priors, method = "nuts", calibrate = vec![], sigma = vec![], sigmas = "shared",
    ignore_outside = false, allow_outside_defaults = false, chains = None, tune = 1000, draws = 1000,
    mass_matrix = "diag", init = "prior", iterations = None, burnin = None, thin = 1, seed = 0, checkpoint = None,
    checkpoint_every = 1000, estimate = "map", start = "centre", starts = 1, learning_rate = 1e-3,
    gradient_tolerance = 1e-6, relative_tolerance = None, math = "exact", first_call = false, correct = ""))]
fn calibrate<'py>(
    py: Python<'py>,
    stands: Vec<(String, Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    priors: &Bound<'py, PyAny>,
    method: &str,
    calibrate: Vec<String>,
    sigma: Vec<(String, f64)>,
    sigmas: &str,
    ignore_outside: bool,
    allow_outside_defaults: bool,
    chains: Option<usize>,
    tune: u64,
    draws: u64,
    mass_matrix: &str,
    init: &str,
    iterations: Option<u64>,
    burnin: Option<u64>,
    thin: u64,
    seed: u64,
    checkpoint: Option<std::path::PathBuf>,
    checkpoint_every: u64,
    estimate: &str,
    start: &str,
    starts: usize,
    learning_rate: f64,
    gradient_tolerance: f64,
    relative_tolerance: Option<f64>,
    math: &str,
    first_call: bool,
    correct: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use threepg_bindings::calibration::{self as cal, GivenStand, Optimising, Sampling, Setup};
    let priors = table("priors", Some(priors))?.ok_or_else(|| PyValueError::new_err("priors: a table is needed"))?;
    let mut given = Vec::with_capacity(stands.len());
    for (label, stand, observations) in &stands {
        let (t, settings) = self::stand(stand)?;
        let observations = table("observations", Some(observations))?
            .ok_or_else(|| PyValueError::new_err("observations: a table of observations is needed"))?;
        given.push((label.clone(), t, settings, observations));
    }
    let kernel = threepg_bindings::kernel(math).map_err(PyValueError::new_err)?;
    if !["lbfgs", "adam", "nuts", "dezs"].contains(&method) {
        return Err(PyValueError::new_err(format!("method: `{method}` is not lbfgs, adam, nuts or dezs")));
    }
    let method = method.to_string();
    /// What came out: a point estimate or a posterior (none while in a DEzs burn-in).
    enum Found {
        Estimate(cal::PointEstimate, Vec<(f64, f64)>),
        Posterior(Option<cal::Posterior>),
    }
    type Out = (Found, Vec<String>, Vec<String>, Vec<String>);
    let (found, names, warnings, notes): Out = detached(py, || {
        let (run_options, mut notes) = threepg_bindings::run_options(first_call, correct)?;
        let (space, mut warnings) = threepg_bindings::parameter_space(
            &priors,
            "priors",
            allow_outside_defaults,
            "the calibration methods start from the centre or from prior draws",
            "allow_outside_defaults=True",
        )?;
        let several = given.len() > 1;
        let mut stands = Vec::with_capacity(given.len());
        for (label, t, settings, observations) in &given {
            let at = |m: String| if several { format!("stand {label}: {m}") } else { m };
            let (inputs, w) = prepare(t, *settings).map_err(at)?;
            warnings.extend(w.into_iter().map(at));
            stands.push(GivenStand { label: label.clone(), inputs, observations: observations.clone() });
        }
        let setup = Setup {
            space,
            calibrate: &calibrate,
            ignore_outside,
            ignore_outside_option: "ignore_outside=True",
            sigmas: &sigma,
            sharing: sigmas,
            run_options,
            kernel,
        };
        let (problem, n) = cal::problem(stands, setup)?;
        notes.extend(n);
        let found = if method == "lbfgs" || method == "adam" {
            let optimising = Optimising {
                method: method.clone(),
                iterations: iterations.map(|i| i as usize),
                gradient_tolerance,
                relative_tolerance,
                learning_rate,
                estimate: estimate.to_string(),
                start: start.to_string(),
                starts,
                seed,
            };
            let p = cal::point_estimate(&problem, &optimising)?;
            let bounds = problem.space().factors().iter().map(|f| (f.lower, f.upper)).collect();
            Found::Estimate(p, bounds)
        } else {
            let sampling = Sampling {
                method: method.clone(),
                chains,
                tune,
                draws,
                mass_matrix: mass_matrix.to_string(),
                init: init.to_string(),
                iterations,
                burnin,
                thin,
                seed,
                checkpoint: checkpoint.map(|p| (p, checkpoint_every)),
            };
            let posterior = cal::posterior(&problem, &sampling, &mut warnings, &mut notes)?;
            if let Some(p) = &posterior {
                warnings.extend(cal::convergence_warning(&threepg_calibration::summary::Summary::new(&p.draws)));
            }
            Found::Posterior(posterior)
        };
        Ok((found, problem.names(), warnings, notes))
    })?;
    let d = PyDict::new(py);
    d.set_item("names", names)?;
    d.set_item("warnings", warnings)?;
    d.set_item("notes", notes)?;
    match found {
        Found::Estimate(p, bounds) => estimate_to_py(py, &d, &p, &bounds)?,
        Found::Posterior(Some(p)) => posterior_to_py(py, &d, &p)?,
        Found::Posterior(None) => d.set_item("values", py.None())?,
    }
    Ok(d)
}

/// A point estimate into `d`: the estimate's columns, every start's, the fit and the report.
fn estimate_to_py<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    p: &threepg_bindings::calibration::PointEstimate,
    bounds: &[(f64, f64)],
) -> PyResult<()> {
    let e = &p.estimated;
    let best = e.best();
    d.set_item("method", p.method)?;
    d.set_item("estimate", e.x.clone().into_pyarray(py))?;
    d.set_item("start", e.starts[e.best_start].clone().into_pyarray(py))?;
    d.set_item("lower", bounds.iter().map(|b| b.0).collect::<Vec<f64>>().into_pyarray(py))?;
    d.set_item("upper", bounds.iter().map(|b| b.1).collect::<Vec<f64>>().into_pyarray(py))?;
    d.set_item("loglik_gradient", e.gradient.clone().into_pyarray(py))?;
    let starts = PyDict::new(py);
    starts.set_item("objective", p.starts.iter().map(|r| r.objective).collect::<Vec<f64>>().into_pyarray(py))?;
    starts.set_item("loglik", p.starts.iter().map(|r| r.loglik).collect::<Vec<f64>>().into_pyarray(py))?;
    starts
        .set_item("iterations", p.starts.iter().map(|r| r.iterations as i64).collect::<Vec<i64>>().into_pyarray(py))?;
    starts.set_item(
        "evaluations",
        p.starts.iter().map(|r| r.evaluations as i64).collect::<Vec<i64>>().into_pyarray(py),
    )?;
    starts.set_item("stop", p.starts.iter().map(|r| r.stop.clone()).collect::<Vec<String>>())?;
    starts.set_item("x", p.starts.iter().map(|r| r.x.clone()).collect::<Vec<Vec<f64>>>())?;
    d.set_item("starts", starts)?;
    d.set_item("best_start", e.best_start)?;
    d.set_item("value", e.value)?;
    d.set_item("loglik", e.loglik)?;
    d.set_item("iterations", best.iterations)?;
    d.set_item("stop", best.stop.to_string())?;
    d.set_item("evaluations", e.runs.evaluations())?;
    d.set_item("rmse", p.rmse.clone())?;
    d.set_item("not_identified", e.not_identified.clone())?;
    Ok(())
}

/// A posterior into `d`: the draws per chain, `lp`, the sampler's statistics, the summary and
/// the sampler's report.
fn posterior_to_py<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    p: &threepg_bindings::calibration::Posterior,
) -> PyResult<()> {
    let (dim, n) = (p.draws.dim(), p.draws.draws());
    let values: Vec<f64> = p.draws.chains.iter().flat_map(|c| c.values[..n * dim].iter().copied()).collect();
    let lp: Vec<f64> = p.draws.chains.iter().flat_map(|c| c.log_density[..n].iter().copied()).collect();
    let stats = PyDict::new(py);
    let stat_names: Vec<String> =
        p.draws.chains.first().map(|c| c.stats.iter().map(|(s, _)| s.clone()).collect()).unwrap_or_default();
    for name in &stat_names {
        let v: Vec<f64> =
            p.draws.chains.iter().flat_map(|c| c.stat(name).map(|v| v[..n].to_vec()).unwrap_or_default()).collect();
        stats.set_item(name, v.into_pyarray(py))?;
    }
    let summary = threepg_calibration::summary::Summary::new(&p.draws);
    let columns = PyDict::new(py);
    columns.set_item("parameter", summary.rows.iter().map(|r| r.name.clone()).collect::<Vec<_>>())?;
    for (c, name) in summary.columns().iter().enumerate() {
        columns.set_item(name, summary.rows.iter().map(|r| r.values()[c]).collect::<Vec<f64>>().into_pyarray(py))?;
    }
    d.set_item("chains", p.draws.chains.len())?;
    d.set_item("draws", n)?;
    d.set_item("quantities", p.draws.names.clone())?;
    d.set_item("values", values.into_pyarray(py))?;
    d.set_item("lp", lp.into_pyarray(py))?;
    d.set_item("stats", stats)?;
    d.set_item("summary", columns)?;
    d.set_item("evaluations", p.evaluations)?;
    d.set_item("divergences", p.divergences.clone())?;
    d.set_item("acceptance_rate", p.acceptance_rate)?;
    Ok(())
}

#[pymodule]
fn _threepg(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(example, m)?)?;
    m.add_function(wrap_pyfunction!(read_csv, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue, m)?)?;
    m.add_function(wrap_pyfunction!(run_stand, m)?)?;
    m.add_function(wrap_pyfunction!(run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(gradient, m)?)?;
    m.add_function(wrap_pyfunction!(grid, m)?)?;
    m.add_function(wrap_pyfunction!(parameter_space, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    Ok(())
}
