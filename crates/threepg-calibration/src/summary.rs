//! `arviz.summary` of a sampler's draws: per quantity the mean, the standard deviation, the
//! highest-density interval and the convergence diagnostics of [`crate::diagnostics`], with
//! ArviZ's column names, as ArviZ 0.23 computes them (`arviz/stats/stats.py`: `summary` with
//! `kind="all"`, `stat_focus="mean"`, `round_to="none"`; the diagnostics from
//! `_multichain_statistics`).
//!
//! - `mean`: the mean of all the draws;
//! - `sd`: their standard deviation, `n − 1` in the denominator (ArviZ's `std(ddof=1)`);
//! - `hdi_3%`, `hdi_97%`: [`diagnostics::hdi`] of all the draws (named after `hdi_prob`, 0.94
//!   by default);
//! - `mcse_mean`, `mcse_sd`: [`diagnostics::mcse_mean`], [`diagnostics::mcse_sd`];
//! - `ess_bulk`, `ess_tail`: [`diagnostics::ess_bulk`], [`diagnostics::ess_tail`];
//! - `r_hat`: [`diagnostics::rhat`], but with the tails folded about the median of all the draws
//!   before the chains are split, as `arviz.summary` does (the same unless the chains have an
//!   odd length).
//!
//! As in ArviZ, fewer than 4 draws per chain (or a NaN draw) leave the diagnostics NaN, and a
//! single chain leaves R-hat NaN.

use crate::diagnostics;
use crate::draws::Draws;
use rayon::prelude::*;

/// ArviZ's default probability of the highest-density interval (`rcParams["stats.ci_prob"]`).
pub const DEFAULT_HDI_PROB: f64 = 0.94;

/// The summary of one quantity: a row of `arviz.summary`'s table.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// The quantity.
    pub name: String,
    /// The mean of all the draws.
    pub mean: f64,
    /// The standard deviation of all the draws (`n − 1` in the denominator).
    pub sd: f64,
    /// The lower end of the highest-density interval.
    pub hdi_lower: f64,
    /// The upper end of the highest-density interval.
    pub hdi_upper: f64,
    /// The Monte Carlo standard error of the mean.
    pub mcse_mean: f64,
    /// The Monte Carlo standard error of the standard deviation.
    pub mcse_sd: f64,
    /// The bulk effective sample size.
    pub ess_bulk: f64,
    /// The tail effective sample size.
    pub ess_tail: f64,
    /// The rank-normalised split R-hat (NaN for a single chain).
    pub r_hat: f64,
}

impl SummaryRow {
    /// The row of one quantity given as chains (`chains[c][d]`: draw `d` of chain `c`), with
    /// the highest-density interval of probability `hdi_prob`.
    pub fn of(name: &str, chains: &[Vec<f64>], hdi_prob: f64) -> SummaryRow {
        let pooled = chains.concat();
        let (mean, sd) = diagnostics::moments(&pooled);
        let (hdi_lower, hdi_upper) = diagnostics::hdi(&pooled, hdi_prob);
        SummaryRow {
            name: name.to_owned(),
            mean,
            sd,
            hdi_lower,
            hdi_upper,
            mcse_mean: diagnostics::mcse_mean(chains),
            mcse_sd: diagnostics::mcse_sd(chains),
            ess_bulk: diagnostics::ess_bulk(chains),
            ess_tail: diagnostics::ess_tail(chains),
            r_hat: diagnostics::rhat_as_summary(chains),
        }
    }

    /// The values in the order of [`Summary::columns`].
    pub fn values(&self) -> [f64; 9] {
        [
            self.mean,
            self.sd,
            self.hdi_lower,
            self.hdi_upper,
            self.mcse_mean,
            self.mcse_sd,
            self.ess_bulk,
            self.ess_tail,
            self.r_hat,
        ]
    }
}

/// `arviz.summary` of a run's draws: one row per quantity, in the order of [`Draws::names`].
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The probability of the highest-density intervals.
    pub hdi_prob: f64,
    /// One row per quantity.
    pub rows: Vec<SummaryRow>,
}

impl Summary {
    /// The summary with ArviZ's default interval, [`DEFAULT_HDI_PROB`] (`hdi_3%`, `hdi_97%`).
    pub fn new(draws: &Draws) -> Summary {
        Summary::with_hdi_prob(draws, DEFAULT_HDI_PROB)
    }

    /// The summary with highest-density intervals of probability `hdi_prob` (in `(0, 1)`; the
    /// intervals are NaN otherwise, where ArviZ raises an error). The quantities are summarised
    /// in parallel.
    pub fn with_hdi_prob(draws: &Draws, hdi_prob: f64) -> Summary {
        let rows = (0..draws.dim())
            .into_par_iter()
            .map(|q| SummaryRow::of(&draws.names[q], &draws.quantity(q), hdi_prob))
            .collect();
        Summary { hdi_prob, rows }
    }

    /// The largest R-hat of the table, without computing the rest of it (for a running
    /// R-hat during sampling): NaN when any quantity's is NaN (fewer than 4 draws per chain, a
    /// single chain, a NaN draw).
    pub fn max_r_hat(draws: &Draws) -> f64 {
        (0..draws.dim()).map(|q| diagnostics::rhat_as_summary(&draws.quantity(q))).fold(f64::NEG_INFINITY, |a, r| {
            if a.is_nan() || r.is_nan() {
                f64::NAN
            } else {
                a.max(r)
            }
        })
    }

    /// The row of the quantity `name`.
    pub fn row(&self, name: &str) -> Option<&SummaryRow> {
        self.rows.iter().find(|r| r.name == name)
    }

    /// ArviZ's column names: `mean, sd, hdi_3%, hdi_97%, mcse_mean, mcse_sd, ess_bulk,
    /// ess_tail, r_hat`, the interval's named as ArviZ names them (`hdi_{100·α/2:g}%` and
    /// `hdi_{100·(1 − α/2):g}%` with `α = 1 − hdi_prob`, Python's `g` format).
    pub fn columns(&self) -> [String; 9] {
        let alpha = 1.0 - self.hdi_prob;
        let lower = format!("hdi_{}%", python_g(100.0 * alpha / 2.0));
        let upper = format!("hdi_{}%", python_g(100.0 * (1.0 - alpha / 2.0)));
        ["mean", "sd", &lower, &upper, "mcse_mean", "mcse_sd", "ess_bulk", "ess_tail", "r_hat"].map(str::to_owned)
    }

    /// The table as CSV, as pandas writes `arviz.summary(...).to_csv()`: a header with an empty
    /// first cell (the index) and [`Summary::columns`], then one line per quantity with its
    /// name; numbers in Python's shortest round-trip form (`repr`), NaN as an empty cell.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for c in self.columns() {
            out.push(',');
            out.push_str(&c);
        }
        out.push('\n');
        for row in &self.rows {
            out.push_str(&csv_field(&row.name));
            for v in row.values() {
                out.push(',');
                out.push_str(&python_repr(v));
            }
            out.push('\n');
        }
        out
    }
}

/// A CSV field quoted as Python's `csv.QUOTE_MINIMAL` quotes it.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Python's `repr` of a float (the shortest digits that read back as the same number, fixed
/// notation for decimal exponents in `-4..16`, else `1.5e-05`), with NaN as an empty cell (as
/// pandas writes it).
fn python_repr(x: f64) -> String {
    if x.is_nan() {
        return String::new();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_owned();
    }
    let sci = format!("{x:e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..16).contains(&exponent) {
        let fixed = format!("{x}");
        if fixed.contains('.') {
            fixed
        } else {
            fixed + ".0"
        }
    } else {
        format!("{mantissa}e{}{:02}", if exponent < 0 { '-' } else { '+' }, exponent.abs())
    }
}

/// Python's `format(x, "g")`: 6 significant digits, trailing zeros dropped, scientific notation
/// for decimal exponents outside `-4..6`.
fn python_g(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_owned();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_owned();
    }
    let strip = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s.to_owned()
        }
    };
    let sci = format!("{x:.5e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..6).contains(&exponent) {
        strip(&format!("{x:.*}", (5 - exponent) as usize))
    } else {
        format!("{}e{}{:02}", strip(mantissa), if exponent < 0 { '-' } else { '+' }, exponent.abs())
    }
}
