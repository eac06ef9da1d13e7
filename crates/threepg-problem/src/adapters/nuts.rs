//! nuts-rs: an [`Objective`] (a log density on unbounded coordinates, e.g. a
//! [`crate::Posterior`]) as a `CpuLogpFunc`. A recoverable failure (a non-finite stand) is a
//! divergence for the sampler, not the end of the run.

use crate::error::EvalError;
use crate::objective::Objective;
use crate::space::ParameterSpace;
use nuts_rs::{CpuLogpFunc, CpuMathError, HasDims, LogpError};
use std::collections::HashMap;

impl LogpError for EvalError {
    fn is_recoverable(&self) -> bool {
        EvalError::is_recoverable(self)
    }
}

/// A log density for nuts-rs; draws are stored in natural coordinates when a
/// [`ParameterSpace`] is given ([`NutsDensity::expanding`]).
pub struct NutsDensity<O> {
    objective: O,
    space: Option<ParameterSpace>,
}

impl<O: Objective> NutsDensity<O> {
    /// The density `exp(objective)` on the objective's coordinates.
    pub fn new(objective: O) -> Self {
        NutsDensity { objective, space: None }
    }

    /// Draws are expanded to the natural coordinates of `space` (the objective's coordinates
    /// being its unbounded ones).
    pub fn expanding(mut self, space: ParameterSpace) -> Self {
        self.space = Some(space);
        self
    }
}

impl<O: Objective> HasDims for NutsDensity<O> {
    fn dim_sizes(&self) -> HashMap<String, u64> {
        let n = self.objective.dim() as u64;
        HashMap::from([("unconstrained_parameter".to_string(), n), ("dim".to_string(), n)])
    }
}

impl<O: Objective> CpuLogpFunc for NutsDensity<O> {
    type LogpError = EvalError;
    type FlowParameters = ();
    type ExpandedVector = Vec<f64>;

    fn dim(&self) -> usize {
        self.objective.dim()
    }

    fn logp(&mut self, position: &[f64], gradient: &mut [f64]) -> Result<f64, EvalError> {
        self.objective.value_and_gradient(position, gradient)
    }

    fn expand_vector<R: nuts_rs::rand::Rng + ?Sized>(
        &mut self,
        _rng: &mut R,
        array: &[f64],
    ) -> Result<Vec<f64>, CpuMathError> {
        Ok(match &self.space {
            Some(space) => space.from_unbounded(array),
            None => array.to_vec(),
        })
    }
}
