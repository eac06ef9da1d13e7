//! The error type of input reading and preparation, and where in the input a problem lies.

use std::fmt;
use thiserror::Error;

/// Where in the input tables a problem lies.
///
/// Rows are numbered as the user sees them: the header is row 1, so the first data row is row 2.
/// For a CSV file that is its line number (the line where the record starts); for a spreadsheet
/// it is the row number the spreadsheet shows.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// The table: a file (`"site.csv"`), a workbook sheet (`"input.xlsx:site"`), or, for a
    /// parameter value that no table gave, `"parameters (default)"`.
    pub table: String,
    /// The row, if the problem lies in one row.
    pub row: Option<usize>,
    /// The parameter, for the parameter and size-distribution tables (whose rows are parameters).
    pub parameter: Option<String>,
    /// The column (for the parameter tables: the species), if the problem lies in one column.
    pub column: Option<String>,
}

impl Location {
    /// The whole of table `table`.
    pub fn table(table: impl Into<String>) -> Self {
        Self { table: table.into(), ..Self::default() }
    }

    /// The same place, narrowed to row `row` (as the user sees it, header = row 1).
    pub fn row(mut self, row: usize) -> Self {
        self.row = Some(row);
        self
    }

    /// The same place, narrowed to column `column`.
    pub fn column(mut self, column: impl Into<String>) -> Self {
        self.column = Some(column.into());
        self
    }

    /// The same place, naming parameter `parameter`.
    pub fn parameter(mut self, parameter: impl Into<String>) -> Self {
        self.parameter = Some(parameter.into());
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.table)?;
        if let Some(row) = self.row {
            write!(f, ", row {row}")?;
        }
        if let Some(parameter) = &self.parameter {
            write!(f, ", parameter {parameter}")?;
        }
        if let Some(column) = &self.column {
            write!(f, ", column \"{column}\"")?;
        }
        Ok(())
    }
}

/// Why the input could not be read or prepared.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InputError {
    /// A table file is missing or unreadable, or it is not well-formed CSV.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A table, row, column or value that r3PG's input preparation rejects, or that one of our
    /// stricter checks rejects because the model would compute nonsense (NaN, Inf) from it.
    #[error("{location}: {message}")]
    Invalid {
        /// Table, row, column or parameter of the problem.
        location: Location,
        /// What is wrong.
        message: String,
    },
}

impl InputError {
    /// An [`InputError::Invalid`] at `location`.
    pub fn invalid(location: Location, message: impl Into<String>) -> Self {
        Self::Invalid { location, message: message.into() }
    }

    /// The same error, its location naming parameter `name` (for the parameter tables).
    pub(crate) fn with_parameter(self, name: &str) -> Self {
        match self {
            Self::Invalid { location, message } => Self::Invalid { location: location.parameter(name), message },
            read => read,
        }
    }

    /// Where the problem lies, for an [`InputError::Invalid`].
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Read { .. } => None,
            Self::Invalid { location, .. } => Some(location),
        }
    }
}

pub(crate) use threepg_core::catalogue::did_you_mean;

/// A number in a message as a person writes it: the shortest decimal that reads back as the
/// same value, with an exponent for very large or small ones (`1e308`, not 309 digits), and no
/// `.0` on whole numbers.
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = format!("{:?}", self.0);
        f.write_str(s.strip_suffix(".0").unwrap_or(&s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_are_close_and_case_insensitive() {
        let names = ["SWconst", "SWpower", "aWS", "nWS"];
        assert_eq!(did_you_mean("swconst", names), " (did you mean `SWconst`?)");
        assert_eq!(did_you_mean("SWconts", names), " (did you mean `SWconst`?)");
        assert_eq!(did_you_mean("xyz", names), "");
    }

    #[test]
    fn numbers_in_messages_read_as_written() {
        assert_eq!(Num(1e308).to_string(), "1e308");
        assert_eq!(Num(800.0).to_string(), "800");
        assert_eq!(Num(-0.25).to_string(), "-0.25");
        assert_eq!(Num(1e-7).to_string(), "1e-7");
    }

    #[test]
    fn locations_display_every_part() {
        let l = Location::table("parameters.csv").row(19).parameter("SWconst").column("piab");
        assert_eq!(l.to_string(), "parameters.csv, row 19, parameter SWconst, column \"piab\"");
        assert_eq!(Location::table("site.csv").to_string(), "site.csv");
    }
}
