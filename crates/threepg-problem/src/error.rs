//! What can go wrong: building a parameter space ([`SpaceError`]: a table's file, row and
//! column) and evaluating an objective ([`EvalError`], which says whether the failure is
//! recoverable).

use std::path::PathBuf;

/// Where a factor was defined: a table's file and row (as a spreadsheet numbers them, the
/// header is row 1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// The file (or the label given for a text).
    pub file: String,
    /// The row, 1-based with the header as row 1.
    pub row: usize,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}, row {}", self.file, self.row)
    }
}

/// A parameter space that cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum SpaceError {
    /// The file cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The table has no header or misses a required column.
    #[error("{file}: no `{column}` column (the columns are param_name,default,min,max[,mean,sd])")]
    MissingColumn {
        /// The file.
        file: String,
        /// The missing column.
        column: &'static str,
    },
    /// A cell that should hold a number does not.
    #[error("{at}, column \"{column}\": `{text}` is not a number")]
    NotANumber {
        /// The file and row.
        at: Origin,
        /// The column.
        column: &'static str,
        /// The cell.
        text: String,
    },
    /// A range given by one bound only, or a prior without its range.
    #[error("{at}, column \"{column}\": `{name}` needs {what}")]
    Incomplete {
        /// The file and row.
        at: Origin,
        /// The column that is empty.
        column: &'static str,
        /// The factor.
        name: String,
        /// What is missing.
        what: &'static str,
    },
    /// `min >= max`.
    #[error("{at}, column \"max\": `{name}` has min {min} >= max {max}")]
    EmptyRange {
        /// The file and row.
        at: Origin,
        /// The factor.
        name: String,
        /// The lower bound.
        min: f64,
        /// The upper bound.
        max: f64,
    },
    /// The default lies outside `[min, max]`.
    #[error("{at}, column \"default\": `{name}` = {default} lies outside its range [{min}, {max}]")]
    DefaultOutside {
        /// The file and row.
        at: Origin,
        /// The factor.
        name: String,
        /// The default.
        default: f64,
        /// The lower bound.
        min: f64,
        /// The upper bound.
        max: f64,
    },
    /// A truncated normal prior with a standard deviation that is not positive and finite.
    #[error("{at}, column \"sd\": `{name}` has prior sd {sd}; it must be positive")]
    BadPriorSd {
        /// The file and row.
        at: Origin,
        /// The factor.
        name: String,
        /// The standard deviation.
        sd: f64,
    },
    /// A factor named twice.
    #[error("{at}, column \"param_name\": `{name}` is defined again (first at {first})")]
    Duplicate {
        /// The file and row of the repetition.
        at: Origin,
        /// The factor.
        name: String,
        /// The first definition.
        first: Origin,
    },
    /// A name chosen from the tables that is not one of their factors (rows with a range).
    #[error("`{name}` is not a row with a range in the tables{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    NotAFactor {
        /// The name as given.
        name: String,
        /// The closest factor's name, if one is close.
        suggestion: Option<String>,
    },
    /// A name that the model does not know.
    #[error("{at}, column \"param_name\": unknown factor `{name}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownName {
        /// The file and row.
        at: Origin,
        /// The name as written.
        name: String,
        /// The closest known name, if one is close.
        suggestion: Option<String>,
        /// Why it is not known (which part failed).
        reason: String,
    },
}

impl SpaceError {
    /// The message, with a hint where a default lies outside its range: that `methods` (such as
    /// "the sensitivity methods sample the range") never use such a default, and that `option`
    /// (the face's switch, such as `--allow-outside-defaults`) accepts the table.
    pub fn with_outside_hint(&self, methods: &str, option: &str) -> String {
        match self {
            SpaceError::DefaultOutside { .. } => {
                format!("{self} ({methods} and never use such a default: {option} accepts the table)")
            }
            e => e.to_string(),
        }
    }
}

/// An evaluation of an objective that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The objective is NaN or infinite at this point, e.g. a stand whose state became
    /// non-finite (r3PG's D4). Recoverable: a sampler counts it as a divergence or a rejected
    /// proposal, an optimiser as a failed step.
    #[error("the objective is {value} at this point")]
    NonFinite {
        /// The value computed.
        value: f64,
    },
    /// A point with the wrong number of coordinates.
    #[error("a point has {got} coordinates, the objective takes {expected}")]
    Dimension {
        /// The objective's dimension.
        expected: usize,
        /// The point's length.
        got: usize,
    },
    /// A coordinate that cannot be applied to the model's inputs.
    #[error("coordinate {index} (`{factor}`): {reason}")]
    Factor {
        /// The coordinate.
        index: usize,
        /// The factor's name.
        factor: String,
        /// Why.
        reason: String,
    },
    /// The runs of a bulk evaluation cannot share the batch engine's lanes.
    #[error("bulk evaluation: {0}")]
    Batch(#[from] threepg_batch::BatchError),
}

impl EvalError {
    /// Whether the caller may go on (reject the point) rather than stop: true for non-finite
    /// values only.
    pub fn is_recoverable(&self) -> bool {
        matches!(self, EvalError::NonFinite { .. })
    }
}

/// `Ok(value)` where finite, else the recoverable [`EvalError::NonFinite`].
pub fn finite(value: f64) -> Result<f64, EvalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvalError::NonFinite { value })
    }
}
