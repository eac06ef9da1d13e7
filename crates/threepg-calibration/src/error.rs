//! Errors of the calibration methods.

use threepg_problem::EvalError;

/// Why a calibration could not run or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The objective failed at the starting point (a non-finite log density or a bad point).
    #[error("at the start ({what}): {source}")]
    Start {
        /// Which start or chain.
        what: String,
        /// The failure.
        source: EvalError,
    },
    /// An unrecoverable failure of the objective during the run.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// Options that cannot work (e.g. zero chains), named.
    #[error("{0}")]
    Options(String),
    /// A checkpoint that cannot be read or belongs to another problem.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A file that cannot be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The failure.
        source: std::io::Error,
    },
    /// The sampler library failed (e.g. a start where the gradient is zero or not finite).
    #[error("sampler: {0}")]
    Sampler(String),
    /// A file of draws that cannot be read (the message names the file, row and column).
    #[error("{0}")]
    Draws(String),
    /// The optimiser library failed.
    #[error("optimiser: {0}")]
    Optimiser(String),
}
