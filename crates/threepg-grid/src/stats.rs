//! What is kept of a cell's runs: for chosen outputs at chosen months, the quantiles (R's
//! type 7, numpy's default "linear"), the mean and the standard deviation (`n − 1`) over the
//! draws with a finite value, and optionally every draw.

use crate::GridError;
use threepg_batch::{Cell, Month, Reduced};
use threepg_core::{Inputs, Var};

/// The outputs and statistics of a grid run.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Output variables (of every species of the stand).
    pub variables: Vec<Var>,
    /// Output months.
    pub months: Vec<Month>,
    /// Quantiles as probabilities in [0, 1], increasing.
    pub quantiles: Vec<f64>,
    /// Whether to keep the mean and the standard deviation.
    pub moments: bool,
    /// Whether to keep every draw's value.
    pub every_draw: bool,
}

impl Request {
    /// Checks the request: at least one variable and month, quantiles in [0, 1] and increasing.
    pub fn check(&self) -> Result<(), GridError> {
        if self.variables.is_empty() {
            return Err(GridError::Input("no output variable requested".into()));
        }
        if self.months.is_empty() {
            return Err(GridError::Input("no output month requested".into()));
        }
        if let Some(q) = self.quantiles.iter().find(|q| !(0.0..=1.0).contains(*q)) {
            return Err(GridError::Input(format!("quantile {q} is not a probability in [0, 1]")));
        }
        if self.quantiles.windows(2).any(|w| w[0] >= w[1]) {
            return Err(GridError::Input("quantiles must increase, e.g. 0.05, 0.5, 0.95".into()));
        }
        if self.quantiles.is_empty() && !self.moments && !self.every_draw {
            return Err(GridError::Input("nothing to keep: ask for quantiles, the mean and sd, or every draw".into()));
        }
        Ok(())
    }

    /// The names of the statistics, in the order of [`CellStats::values`]: `q5`, `q50`, `q95`
    /// (percent), `mean`, `sd`.
    pub fn stat_names(&self) -> Vec<String> {
        let mut names: Vec<String> =
            self.quantiles.iter().map(|q| format!("q{}", threepg_io::Num(q * 100.0))).collect();
        if self.moments {
            names.push("mean".into());
            names.push("sd".into());
        }
        names
    }

    /// The kept outputs of every run, variable by variable, month by month, species by species
    /// (`((v · months) + t) · species + s`), with the months resolved for runs like `inputs`.
    pub(crate) fn cells(&self, inputs: &Inputs<f64>) -> Vec<Cell> {
        let mut out = Vec::new();
        for &var in &self.variables {
            for &month in &self.months {
                for species in 0..inputs.species.len() {
                    out.push(Cell { species, var, month });
                }
            }
        }
        out
    }
}

/// One cell's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct CellStats {
    /// Per output, the draws with a finite value.
    pub n: Vec<usize>,
    /// Per output, the statistics of [`Request::stat_names`] (NaN where no draw is finite, the
    /// sd where fewer than two are).
    pub values: Vec<f64>,
    /// Per output, every draw's value (NaN where the model gives none), if asked for.
    pub draws: Vec<f64>,
}

/// The statistics of the cells whose runs are `first + c · n_draws + d` of `reduced`.
pub(crate) fn reduce(request: &Request, reduced: &Reduced, cell: usize, n_draws: usize) -> CellStats {
    let n_out = reduced.cells.len();
    let n_stats = request.quantiles.len() + if request.moments { 2 } else { 0 };
    let mut stats = CellStats {
        n: Vec::with_capacity(n_out),
        values: Vec::with_capacity(n_out * n_stats),
        draws: Vec::with_capacity(if request.every_draw { n_out * n_draws } else { 0 }),
    };
    let mut finite = Vec::with_capacity(n_draws);
    for o in 0..n_out {
        finite.clear();
        for d in 0..n_draws {
            let v = reduced.get(cell * n_draws + d, o).unwrap_or(f64::NAN);
            if request.every_draw {
                stats.draws.push(v);
            }
            if v.is_finite() {
                finite.push(v);
            }
        }
        stats.n.push(finite.len());
        let n = finite.len() as f64;
        let (mean, sd) = if finite.is_empty() {
            (f64::NAN, f64::NAN)
        } else {
            let mean = finite.iter().sum::<f64>() / n;
            let ss: f64 = finite.iter().map(|x| (x - mean) * (x - mean)).sum();
            (mean, if finite.len() > 1 { (ss / (n - 1.0)).sqrt() } else { f64::NAN })
        };
        finite.sort_by(f64::total_cmp);
        for &q in &request.quantiles {
            stats.values.push(threepg_calibration::diagnostics::quantile_sorted(&finite, q));
        }
        if request.moments {
            stats.values.push(mean);
            stats.values.push(sd);
        }
    }
    stats
}
