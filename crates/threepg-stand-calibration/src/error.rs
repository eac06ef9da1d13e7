//! What can go wrong: the problem as given (the faces add their option's name), or a method.

use threepg_calibration::CalibrationError;
use threepg_core::YearMonth;

/// A calibration that cannot be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The prior table gives nothing to calibrate.
    #[error("no row has a range (min and max): nothing to calibrate")]
    NothingToCalibrate,
    /// An error sigma's range reaches 0.
    #[error("{at}the error sigma `{name}` has range [{lower}, {upper}], which reaches 0 or below (the likelihood is not finite there)")]
    SigmaAtZero {
        /// Where the row is (`FILE, row N, column "min": `), or empty.
        at: String,
        /// The row's name.
        name: String,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// An observation outside the simulated months ([`crate::simulated`]).
    #[error("the observation of {variable} at {date} lies outside the simulated months {first} to {last}")]
    Outside {
        /// The observed variable.
        variable: &'static str,
        /// Its month.
        date: YearMonth,
        /// The first simulated month.
        first: YearMonth,
        /// The last simulated month.
        last: YearMonth,
    },
    /// No observations (left inside the simulated months).
    #[error("no observations")]
    NoObservations,
    /// Two stands with one label.
    #[error("two stands are labelled `{0}`; give them distinct names")]
    SameLabel(String),
    /// The prior table does not split into the stands' spaces.
    #[error("{0}")]
    Priors(threepg_problem::SpaceError),
    /// The standard deviations: threepg-diff's message.
    #[error("{0}")]
    Sigma(String),
    /// A stand's inputs do not take the calibrated parameters (with the stand's label when
    /// there are several).
    #[error("{0}")]
    Stand(String),
    /// The first start at the defaults, with a default not inside its range.
    #[error("the default of `{name}` ({default}) is not inside its range ({lower}, {upper})")]
    DefaultStart {
        /// The parameter.
        name: String,
        /// Its default.
        default: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// No optimiser start could be run (with the first start's error).
    #[error("no start could be optimised: {0}")]
    NoStart(String),
    /// A DEzs burn-in as long as the run.
    #[error("a burn-in of {burnin} leaves none of the {iterations} generations")]
    Burnin {
        /// The burn-in.
        burnin: u64,
        /// The generations.
        iterations: u64,
    },
    /// The model failed at the estimate or at a draw.
    #[error("{0}")]
    Eval(threepg_problem::EvalError),
    /// A method failed.
    #[error(transparent)]
    Method(#[from] CalibrationError),
}
