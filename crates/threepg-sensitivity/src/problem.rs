//! The factors of an analysis: names and uniform ranges, as SALib's `problem` dictionary
//! (`names`, `bounds`). Designs are built in the unit cube and scaled as SALib's
//! `scale_samples` does, `x = u (max - min) + min`.

use crate::{Error, Matrix};

/// One factor: a name and the range `[min, max]` over which it varies uniformly.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The factor's name.
    pub name: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

impl Factor {
    /// A factor ranging over `[min, max]`.
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> Self {
        Self { name: name.into(), min, max }
    }

    /// `max - min`.
    pub fn width(&self) -> f64 {
        self.max - self.min
    }
}

/// A checked list of factors: at least one, unique names, finite `min < max`.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    factors: Vec<Factor>,
}

impl Problem {
    /// Checks the factors.
    pub fn new(factors: Vec<Factor>) -> Result<Self, Error> {
        if factors.is_empty() {
            return Err(Error::NoFactors);
        }
        for (i, f) in factors.iter().enumerate() {
            if !(f.min.is_finite() && f.max.is_finite() && f.min < f.max) {
                return Err(Error::InvalidBounds { factor: f.name.clone(), min: f.min, max: f.max });
            }
            if factors[..i].iter().any(|g| g.name == f.name) {
                return Err(Error::DuplicateFactor { name: f.name.clone() });
            }
        }
        Ok(Self { factors })
    }

    /// The factors.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// Number of factors (at least one).
    pub fn dim(&self) -> usize {
        self.factors.len()
    }

    /// The factors' names.
    pub fn names(&self) -> Vec<&str> {
        self.factors.iter().map(|f| f.name.as_str()).collect()
    }

    /// Factor `j`'s value at the unit-cube coordinate `u`, as SALib scales: `u (max - min) + min`.
    pub(crate) fn scale(&self, j: usize, u: f64) -> f64 {
        let f = &self.factors[j];
        u * (f.max - f.min) + f.min
    }

    /// A unit-cube design scaled to the factors' ranges.
    pub(crate) fn scale_design(&self, unit: &Matrix) -> Matrix {
        let mut x = unit.clone();
        for i in 0..x.rows() {
            for j in 0..x.cols() {
                x.set(i, j, self.scale(j, unit.get(i, j)));
            }
        }
        x
    }

    /// Errors unless `design` has one column per factor.
    pub(crate) fn check_design(&self, design: &Matrix) -> Result<(), Error> {
        if design.cols() != self.dim() {
            return Err(Error::ShapeMismatch {
                what: "design columns (one per factor)",
                expected: self.dim(),
                found: design.cols(),
            });
        }
        Ok(())
    }
}

/// Errors unless `outputs` has one row per design row.
pub(crate) fn check_outputs(design: &Matrix, outputs: &Matrix) -> Result<(), Error> {
    if outputs.rows() != design.rows() {
        return Err(Error::ShapeMismatch {
            what: "output rows (one per design row)",
            expected: design.rows(),
            found: outputs.rows(),
        });
    }
    if outputs.cols() == 0 {
        return Err(Error::TooSmall { what: "number of objectives (output columns)", min: 1, value: 0 });
    }
    Ok(())
}
