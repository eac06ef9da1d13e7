//! What the language bindings share (the R package's glue in `r/threepg/src/rust`, the Python
//! package's in `python/src`): the conversions between threepg's values and r3PG's objects that
//! do not depend on the language, so that each binding only moves values across its boundary.
//!
//! - [`run_options`]: r3PG's first-call behaviour and the corrections named as the command
//!   line's `--correct` takes them;
//! - [`r3pg_array`] and [`slot_names`]: r3PG's 4-D output array `[month, species, group, slot]`
//!   and the names of its slots;
//! - [`long_cells`]: the rows of r3PG's long table of that array;
//! - [`month_end_days`]: the date of an output month as days since 1970-01-01 (R's `Date`,
//!   numpy's `datetime64[D]`);
//! - [`batch_cells`], [`csv_text`] and [`batch_rows`]: the outputs a batch keeps, from
//!   variable names and months, a parameter-set table as the batch crate's own reader reads it,
//!   and the kept values as rows;
//! - [`panic_message`]: what a binding reports for a panic, which must not cross into R or
//!   Python;
//! - [`columns`]: a table (the example's, one read from a file) as typed columns for a data
//!   frame;
//! - [`gradient_at`]: the value and gradient of an output or of the log-likelihood, the inputs
//!   set to given values first;
//! - [`kernel`] and [`parameter_space`]: the `math` option, and a range or prior table as the
//!   problem layer's parameter space;
//! - [`sensitivity`]: Morris, Sobol or DGSM of a stand from the packages' options;
//! - [`calibration`]: a calibration problem from the stands and options, its point estimate or
//!   its posterior, the messages worded with the packages' arguments.

pub mod calibration;
pub mod sensitivity;

use threepg_batch::{Cell, Kernel, Month, ParameterTable, Reduced};
use threepg_core::catalogue::OUTPUTS;
use threepg_core::{Corrections, FullOutput, Inputs, RunOptions, Var};
use threepg_io::{Num, Table};
use threepg_problem::space::{OutsideDefault, ParameterSpace};

/// The elementary-function kernel of the `math` option: `exact` (the C library, every run
/// bit for bit as r3PG) or `fast` (vector kernels, within 1e-12).
pub fn kernel(math: &str) -> Result<Kernel, String> {
    match math {
        "exact" => Ok(Kernel::Libm),
        "fast" => Ok(Kernel::Vector),
        m => Err(format!("math: `{m}` is not exact or fast")),
    }
}

/// The range or prior table `t` (the argument `source`: `param_name,default,min,max[,mean,sd]`)
/// as a parameter space, with the problem layer's checks. A default outside its range is an
/// error unless `allow_outside` (then a warning, returned); `methods` says why the methods never
/// use such a default and `option` how the package allows it (`allow_outside_defaults = TRUE`).
pub fn parameter_space(
    t: &Table,
    source: &str,
    allow_outside: bool,
    methods: &str,
    option: &str,
) -> Result<(ParameterSpace, Vec<String>), String> {
    let outside = if allow_outside { OutsideDefault::Allow } else { OutsideDefault::Error };
    let space = ParameterSpace::from_csv_with(&csv_text(t), source, outside)
        .map_err(|e| e.with_outside_hint(methods, option))?;
    let warnings = space.outside_default_warnings();
    Ok((space, warnings))
}

/// r3PG's output array: 10 groups of 15 slots.
pub const N_GROUPS: usize = 10;
/// Slots per group of r3PG's output array.
pub const N_SLOTS: usize = 15;

/// The run options: r3PG's first-call behaviour and the corrections that `correct` names
/// (`D1,D7` or `all`, as the command line's `--correct`; empty for none), with the notice to
/// show when any is on. Errors name the option (`correct: ...`).
pub fn run_options(first_call: bool, correct: &str) -> Result<(RunOptions, Vec<String>), String> {
    let corrections = match correct.trim() {
        "" => Corrections::NONE,
        text => text.parse::<Corrections>().map_err(|e| format!("correct: {e}"))?,
    };
    Ok((RunOptions { first_call, corrections }, corrections.notice().into_iter().collect()))
}

/// The output variable of each slot of r3PG's array (`group + 10 * slot`, 0-based), `None` for
/// the slots r3PG leaves unused.
fn slot_vars() -> [Option<Var>; N_GROUPS * N_SLOTS] {
    let mut slot_var: [Option<Var>; N_GROUPS * N_SLOTS] = [None; N_GROUPS * N_SLOTS];
    for var in Var::ALL {
        let info = var.info();
        slot_var[info.group_id as usize - 1 + N_GROUPS * (info.variable_id as usize - 1)] = Some(*var);
    }
    slot_var
}

/// r3PG's output array of one run, `[month, species, group, slot]` column-major, written into
/// `array` (`n_months * n_species * 150` cells): masked cohort-months `missing` in every slot
/// (r3PG blanks them; R's `NA_real_`, NaN in Python), unused slots 0. The months go in blocks
/// whose cells of one slot share cache lines, so that the transpose from the run's month-major
/// rows reads and writes memory in order.
///
/// # Panics
/// If `array` does not have that many cells.
pub fn r3pg_array(out: &FullOutput, missing: f64, array: &mut [f64]) {
    let slot_var = slot_vars();
    let (n_m, n_s) = (out.n_months(), out.n_species);
    assert_eq!(array.len(), n_m * n_s * N_GROUPS * N_SLOTS, "the output array's size");
    const BLOCK: usize = 8;
    for m0 in (0..n_m).step_by(BLOCK) {
        for s in 0..n_s {
            for m in m0..(m0 + BLOCK).min(n_m) {
                let row = out.row(m, s);
                for (gv, var) in slot_var.iter().enumerate() {
                    array[m + n_m * (s + n_s * gv)] = match (row, var) {
                        (None, _) => missing,
                        (Some(_), None) => 0.0,
                        (Some(r), Some(v)) => r[*v as usize],
                    };
                }
            }
        }
    }
}

/// A defined cell of r3PG's output array, as r3PG's long table (`df_out = TRUE`) lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongCell {
    /// The cell's position in the flattened array (0-based; r3PG's row name is this + 1).
    pub at: usize,
    /// Output month (0-based).
    pub month: usize,
    /// Species (0-based).
    pub species: usize,
    /// Slot of the array, `group + 10 * slot` (0-based): the index into [`slot_names`], the
    /// group being `slot % 10`.
    pub slot: usize,
    /// The value.
    pub value: f64,
}

/// The rows of r3PG's long table of the run's output `out`: every cell of its array
/// ([`r3pg_array`]) that is not NA (a masked cohort-month) or NaN (an output left undefined),
/// months fastest, then species, groups and slots, given to `row` in that order; the number of
/// rows is at most `n_months * n_species * 150`. Read from the run's rows directly, without
/// the array.
pub fn long_cells(out: &FullOutput, mut row: impl FnMut(LongCell)) {
    let (n_months, n_species) = (out.n_months(), out.n_species);
    let rows: Vec<Option<&[f64]>> =
        (0..n_species).flat_map(|s| (0..n_months).map(move |m| (m, s))).map(|(m, s)| out.row(m, s)).collect();
    let mut at = 0;
    for (slot, var) in slot_vars().iter().enumerate() {
        for (i, r) in rows.iter().enumerate() {
            if let Some(r) = r {
                let value = var.map_or(0.0, |v| r[v as usize]);
                if !value.is_nan() {
                    row(LongCell { at: at + i, month: i % n_months, species: i / n_months, slot, value });
                }
            }
        }
        at += rows.len();
    }
}

/// The names of the 150 slots of r3PG's output array in its order (`[group, slot]`,
/// column-major): each output's name, the unused slots named as r3PG names them (`var_G_V`,
/// and `volume_extracted` for group 8, slot 6).
pub fn slot_names() -> Vec<String> {
    let mut names = Vec::with_capacity(N_GROUPS * N_SLOTS);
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
    names
}

/// Days since 1970-01-01 of the last day of month `month` (1–12) of `year`: the date r3PG gives
/// an output month.
pub fn month_end_days(year: i32, month: u32) -> i64 {
    threepg_core::YearMonth::new(year, month).end_days()
}

/// The month-end date of every output month of `inputs`, as [`month_end_days`].
pub fn output_dates(inputs: &Inputs<f64>) -> Vec<i64> {
    (0..inputs.n_months()).map(|i| inputs.date(i)).map(|d| month_end_days(d.year, d.month)).collect()
}

/// The cells a batch keeps: every variable of `variables` (r3PG's output names) of every
/// species at every month of `at` (`last`, `first` or `YYYY-MM`), months outermost. Errors name
/// the option (`variables: ...`, `at: ...`).
pub fn batch_cells(inputs: &Inputs<f64>, variables: &[String], at: &[String]) -> Result<Vec<Cell>, String> {
    let vars = variables
        .iter()
        .map(|v| Var::from_name(v).ok_or_else(|| format!("variables: unknown output variable `{v}`")))
        .collect::<Result<Vec<_>, _>>()?;
    let months =
        at.iter().map(|a| inputs.output_row(a).map_err(|e| format!("at: {e}"))).collect::<Result<Vec<_>, _>>()?;
    let mut cells = Vec::with_capacity(months.len() * inputs.species.len() * vars.len());
    for &m in &months {
        for s in 0..inputs.species.len() {
            for &var in &vars {
                cells.push(Cell { species: s, var, month: Month::Index(m) });
            }
        }
    }
    Ok(cells)
}

/// One column of a table for a data frame: numbers (an empty cell is the binding's missing
/// value), or the cells as written when any cell of the column is text.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Every cell a number or empty.
    Numbers(Vec<f64>),
    /// Some cell text: every cell as written.
    Texts(Vec<String>),
}

/// The columns of `t` by name, an empty cell of a number column being `missing`.
pub fn columns(t: &Table, missing: f64) -> Vec<(String, Values)> {
    use threepg_io::Cell as C;
    (0..t.headers.len())
        .map(|c| {
            let cells: Vec<&C> = t.rows.iter().map(|r| r.cells.get(c).unwrap_or(&C::Empty)).collect();
            let values = if cells.iter().all(|x| matches!(x, C::Number(_) | C::Empty)) {
                Values::Numbers(cells.iter().map(|x| if let C::Number(v) = x { *v } else { missing }).collect())
            } else {
                Values::Texts(t.rows.iter().map(|r| r.texts.get(c).cloned().unwrap_or_default()).collect())
            };
            (t.headers[c].clone(), values)
        })
        .collect()
}

/// One kept value of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchRow<'a> {
    /// The run's id in the parameter-set table.
    pub run: &'a str,
    /// Species (0-based).
    pub species: usize,
    /// The output variable.
    pub var: Var,
    /// Output month (0-based).
    pub month: usize,
    /// The value.
    pub value: f64,
}

/// The kept values of `reduced`, a batch of the parameter sets `sets` keeping the cells of
/// [`batch_cells`], run by run in cell order; masked cells (a cohort not planted yet, or
/// without trees) are left out.
pub fn batch_rows<'a>(reduced: &Reduced, sets: &'a ParameterTable, mut row: impl FnMut(BatchRow<'a>)) {
    for r in 0..reduced.n_runs() {
        for (k, cell) in reduced.cells.iter().enumerate() {
            let (Some(value), Month::Index(month)) = (reduced.get(r, k), cell.month) else { continue };
            row(BatchRow { run: sets.run_id(r), species: cell.species, var: cell.var, month, value });
        }
    }
}

/// The message a binding gives for the panic `payload` (caught at its boundary): an internal
/// error, with the panic's text.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".into());
    format!("internal error in threepg (please report it): {what}")
}

/// CSV text of a table, numbers in their shortest round-trip form, so that the batch crate's own
/// parameter-table reader (its checks and messages) reads exactly these values.
pub fn csv_text(t: &Table) -> String {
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
                threepg_io::Cell::Empty => String::new(),
                threepg_io::Cell::Number(x) => Num(*x).to_string(),
                threepg_io::Cell::Text(_) => field(s),
            })
            .collect();
        let line = cells.join(",");
        // a blank line is no row to a CSV reader: a row of empty cells starts with a quoted one
        text.push_str(if line.is_empty() { "\"\"" } else { &line });
        text.push('\n');
    }
    text
}

/// What a gradient is of: an output objective (`variable:NAME[:SPECIES]@last|@first|@YYYY-MM`),
/// or the Gaussian log-likelihood of observations (a table as threepg-io reads it) with standard
/// deviations by variable name.
pub enum Target<'a> {
    /// An output at a month.
    Output(&'a str),
    /// The log-likelihood of `observations` with the standard deviations `sigmas`.
    LogLikelihood {
        /// The observation table.
        observations: &'a Table,
        /// Standard deviation by observed variable's name.
        sigmas: &'a [(String, f64)],
    },
}

/// The value and gradient of a target at given input values.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientAt {
    /// The target's value (NaN where the model's value is not finite; then every derivative is
    /// NaN too).
    pub value: f64,
    /// Each input's name and species (empty for inputs of no species), as the command line's
    /// gradient table names them.
    pub input: Vec<(String, String)>,
    /// The derivative of the value with respect to each input.
    pub gradient: Vec<f64>,
    /// Each input's value where the gradient was taken.
    pub at: Vec<f64>,
    /// Observed variables without a standard deviation, left out of the likelihood.
    pub unused: Vec<String>,
}

/// The value of `target` and its gradient with respect to the inputs `wrt` (threepg-diff's
/// names: `alphaCx`, `alphaCx:SPECIES`, `initial:biom_stem`, `site:asw_i`, `sigma:dbh`, ...),
/// each first set to its value in `values` where one is given and not NaN (empty `values`: the
/// stand's own), in reverse mode (a tape) or forward mode (dual numbers). Errors name the
/// option (`wrt: ...`, `objective: ...`, `sigma: ...`, `values: ...`).
pub fn gradient_at(
    mut inputs: Inputs<f64>,
    options: &RunOptions,
    wrt: &[String],
    values: &[f64],
    target: Target<'_>,
    reverse: bool,
) -> Result<GradientAt, String> {
    let wrt =
        threepg_diff::spec::parse_wrt(wrt.iter().map(String::as_str), &inputs).map_err(|e| format!("wrt: {e}"))?;
    let (mut objective, unused) = match target {
        Target::Output(text) => {
            (threepg_diff::spec::parse_output_objective(text, &inputs).map_err(|e| format!("objective: {e}"))?, vec![])
        }
        Target::LogLikelihood { observations, sigmas } => {
            let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
            let obs = threepg_io::observations(observations, &names).map_err(|e| e.to_string())?;
            let sigmas = threepg_diff::spec::parse_sigmas(sigmas.iter().map(|(n, v)| (n.as_str(), *v)))
                .map_err(|e| format!("sigma: {e}"))?;
            threepg_diff::spec::likelihood(obs, sigmas)
        }
    };
    if !values.is_empty() && values.len() != wrt.len() {
        return Err(format!("values: {} values for {} inputs in wrt", values.len(), wrt.len()));
    }
    for (w, &v) in wrt.iter().zip(values) {
        if !v.is_nan() {
            threepg_diff::set(&mut inputs, &mut objective, w, v).map_err(|e| format!("values: {e}"))?;
        }
    }
    let at = wrt.iter().map(|w| threepg_diff::get(&inputs, &objective, w)).collect::<Result<Vec<f64>, String>>()?;
    let mode = if reverse { threepg_diff::Mode::Reverse } else { threepg_diff::Mode::Forward };
    let mut g = threepg_diff::gradient_with(&inputs, options, &wrt, &objective, mode)?;
    if g.value.is_nan() {
        g.gradient.iter_mut().for_each(|d| *d = f64::NAN);
    }
    Ok(GradientAt {
        value: g.value,
        input: wrt.iter().map(|w| threepg_diff::spec::describe(w, &inputs)).collect(),
        gradient: g.gradient,
        at,
        unused: unused.into_iter().map(str::to_string).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn month_ends_are_r_dates() {
        // as.numeric(as.Date("1970-01-31")), as.Date("2000-02-29"), as.Date("1969-12-31")
        assert_eq!(month_end_days(1970, 1), 30);
        assert_eq!(month_end_days(2000, 2), 11_016);
        assert_eq!(month_end_days(1969, 12), -1);
        assert_eq!(month_end_days(1900, 2), -25_509); // 1900 is not a leap year
    }

    #[test]
    fn slots_hold_every_output_once_in_r3pg_order() {
        let names = slot_names();
        assert_eq!(names.len(), N_GROUPS * N_SLOTS);
        for o in OUTPUTS {
            let at = o.group_id as usize - 1 + N_GROUPS * (o.variable_id as usize - 1);
            assert_eq!(names[at], o.name);
        }
        assert_eq!(names.iter().filter(|n| n.starts_with("var_")).count(), N_GROUPS * N_SLOTS - OUTPUTS.len() - 1);
        assert_eq!(names[7 + N_GROUPS * 5], "volume_extracted");
    }

    #[test]
    fn the_array_of_the_example_holds_each_output_at_its_slot() {
        let inputs = threepg_core::example::inputs();
        let mut out = FullOutput::new();
        threepg_core::run(&inputs, &RunOptions::default(), &mut out);
        let (n_m, n_s) = (out.n_months(), out.n_species);
        let mut a = vec![f64::NAN; n_m * n_s * N_GROUPS * N_SLOTS];
        r3pg_array(&out, -1.0, &mut a);
        for m in 0..n_m {
            for s in 0..n_s {
                for var in Var::ALL {
                    let i = var.info();
                    let at = m + n_m * (s + n_s * (i.group_id as usize - 1 + N_GROUPS * (i.variable_id as usize - 1)));
                    let want = out.row(m, s).map_or(-1.0, |r| r[*var as usize]);
                    assert_eq!(a[at].to_bits(), want.to_bits(), "{} month {m}", var.name());
                }
            }
        }
        // an unused slot (group 8, slot 6: r3PG's volume_extracted) is 0 in unmasked months
        let unused = 7 + N_GROUPS * 5;
        for m in 0..n_m {
            let want = if out.row(m, 0).is_some() { 0.0 } else { -1.0 };
            assert_eq!(a[m + n_m * n_s * unused], want, "month {m}");
        }
    }

    #[test]
    fn cells_and_options_name_what_is_wrong() {
        let inputs = threepg_core::example::inputs();
        let c = batch_cells(&inputs, &["biom_stem".into(), "dbh".into()], &["last".into(), "first".into()]).unwrap();
        assert_eq!(c.len(), 4);
        assert_eq!(c[0].month, Month::Index(inputs.n_months() - 1));
        let e = batch_cells(&inputs, &["biom_stm".into()], &["last".into()]).unwrap_err();
        assert!(e.starts_with("variables: unknown output variable `biom_stm`"), "{e}");
        assert!(batch_cells(&inputs, &["dbh".into()], &["1800-01".into()]).unwrap_err().starts_with("at: "));
        assert!(run_options(false, "D99").unwrap_err().starts_with("correct: "));
        let (o, notes) = run_options(true, "D1").unwrap();
        assert!(o.first_call && !notes.is_empty());
        assert!(run_options(false, "").unwrap().1.is_empty());
    }

    #[test]
    fn gradient_at_sets_the_values_first_and_is_threepg_diffs_gradient() {
        let inputs = threepg_core::example::inputs();
        let opt = RunOptions::default();
        let wrt = ["alphaCx".to_string(), "initial:biom_stem".to_string()];
        let target = Target::Output("variable:biom_stem@last");
        let g = gradient_at(inputs.clone(), &opt, &wrt, &[0.045, f64::NAN], target, true).unwrap();
        let mut set = inputs.clone();
        set.species[0].parameters.alphaCx = 0.045;
        let parsed = threepg_diff::spec::parse_wrt(wrt.iter().map(String::as_str), &set).unwrap();
        let objective = threepg_diff::spec::parse_output_objective("variable:biom_stem@last", &set).unwrap();
        let want = threepg_diff::gradient_with(&set, &opt, &parsed, &objective, threepg_diff::Mode::Reverse).unwrap();
        assert_eq!(g.value.to_bits(), want.value.to_bits());
        assert_eq!(g.gradient, want.gradient);
        assert_eq!(g.at, vec![0.045, inputs.species[0].biom_stem]);
        assert_eq!(g.input[0], ("alphaCx".to_string(), inputs.species[0].name.clone()));
        let e = gradient_at(inputs.clone(), &opt, &wrt, &[1.0], Target::Output("variable:dbh@last"), true);
        assert_eq!(e.unwrap_err(), "values: 1 values for 2 inputs in wrt");
        let e = gradient_at(inputs, &opt, &["alphaCy".into()], &[], Target::Output("variable:dbh@last"), true);
        assert!(e.unwrap_err().starts_with("wrt: "));
    }

    #[test]
    fn csv_text_gives_back_the_same_numbers() {
        let x = [0.1 + 0.2, 1e-300, 12345.678901234567, f64::NAN];
        let names = ["run", "alphaCx"].map(String::from);
        let runs = ["a,b", " c"];
        let t = Table::from_columns(
            "sets",
            &names,
            &[threepg_io::Column::Texts(&runs[..]), threepg_io::Column::Numbers(&x[..1])],
        );
        assert_eq!(t.unwrap_err().to_string(), "sets, column \"alphaCx\": 1 values for 2 rows");
        let t = Table::from_columns("sets", &names[1..], &[threepg_io::Column::Numbers(&x)]).unwrap();
        let back = Table::from_csv("sets.csv", &csv_text(&t)).unwrap();
        assert_eq!(back.headers, t.headers);
        assert_eq!(
            back.rows.iter().map(|r| r.cells.clone()).collect::<Vec<_>>(),
            t.rows.iter().map(|r| r.cells.clone()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn columns_are_numbers_unless_a_cell_is_text() {
        let t = Table::from_csv("t.csv", "a,b,c\n1,x,\n2.5,3,NA\n").unwrap();
        let c = columns(&t, -9.0);
        assert_eq!(c[0], ("a".into(), Values::Numbers(vec![1.0, 2.5])));
        assert_eq!(c[1], ("b".into(), Values::Texts(vec!["x".into(), "3".into()])));
        assert_eq!(c[2], ("c".into(), Values::Numbers(vec![-9.0, -9.0])));
    }

    #[test]
    fn long_cells_are_the_defined_cells_of_the_array_in_its_order() {
        // a mixture with a cohort planted later (masked months) and outputs left undefined (NaN)
        let inputs = threepg_core::example::inputs();
        let mut out = FullOutput::new();
        threepg_core::run(&inputs, &RunOptions::default(), &mut out);
        let mut two = FullOutput::new();
        for m in 0..out.n_months() {
            two.push_month(out.dates[m], 2);
            let row = out.row(m, 0).unwrap();
            two.push_species(false, row.iter().copied());
            let mut other = row.to_vec();
            other[Var::biom_stem as usize] = f64::NAN;
            two.push_species(m < 5, other);
        }
        let (n_m, n_s) = (two.n_months(), 2);
        let mut a = vec![0.0; n_m * n_s * N_GROUPS * N_SLOTS];
        r3pg_array(&two, f64::NAN, &mut a);
        let want: Vec<LongCell> = a
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.is_nan())
            .map(|(at, &value)| {
                let (month, species, slot) = (at % n_m, (at / n_m) % n_s, at / (n_m * n_s));
                LongCell { at, month, species, slot, value }
            })
            .collect();
        let mut rows = Vec::new();
        long_cells(&two, |c| rows.push(c));
        assert_eq!(rows.len(), want.len());
        assert!(rows.iter().zip(&want).all(|(a, b)| a.at == b.at
            && (a.month, a.species, a.slot) == (b.month, b.species, b.slot)
            && a.value.to_bits() == b.value.to_bits()));
        assert!(rows.len() < a.len() - 5 * N_GROUPS * N_SLOTS, "the masked months and the NaN are left out");
        assert!(rows.iter().any(|c| c.value == 0.0 && c.slot == 7 + N_GROUPS * 5), "unused slots are 0");
    }

    #[test]
    fn batch_rows_are_the_kept_values_run_by_run() {
        let inputs = threepg_core::example::inputs();
        let sets = ParameterTable::from_csv("run,alphaCx\na,0.04\nb,0.06\n".as_bytes()).unwrap();
        let cells = batch_cells(&inputs, &["biom_stem".into(), "dbh".into()], &["last".into()]).unwrap();
        let reduced = threepg_batch::run_parameter_sets(&inputs, &sets, &cells, &Default::default()).unwrap();
        let mut rows = Vec::new();
        batch_rows(&reduced, &sets, |r| rows.push(r));
        assert_eq!(rows.len(), 4);
        assert_eq!((rows[0].run, rows[0].var, rows[0].month), ("a", Var::biom_stem, inputs.n_months() - 1));
        assert_eq!((rows[3].run, rows[3].var), ("b", Var::dbh));
        assert_eq!(rows[2].value.to_bits(), reduced.get(1, 0).unwrap().to_bits());
        let message = panic_message(&"boom");
        assert_eq!(message, "internal error in threepg (please report it): boom");
        assert!(panic_message(&String::from("x")).ends_with(": x"));
    }
}
