//! The one interface between a model and the methods: an [`Objective`] on parameter vectors.
//!
//! In the spirit of nuts-rs' `CpuLogpFunc::logp(&mut self, x, grad) -> Result<f64, E>` and
//! argmin's `CostFunction`/`Gradient`/`bulk_cost`, but taking `&self` (so that one objective
//! serves many threads) and returning [`EvalError`], which says whether a failure is
//! recoverable. Sensitivity methods, optimisers and samplers see only this trait; adapters for
//! argmin and nuts-rs live in [`crate::adapters`].

use crate::error::{finite, EvalError};
use crate::space::ParameterSpace;
use rayon::prelude::*;

/// How a bulk evaluation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bulk {
    /// Worker threads; 0 = rayon's global pool (all cores, or `RAYON_NUM_THREADS`).
    pub threads: usize,
}

impl Bulk {
    /// Runs `f` on this many threads (a pool of its own unless `threads` is 0).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        if self.threads == 0 {
            return f();
        }
        match rayon::ThreadPoolBuilder::new().num_threads(self.threads).build() {
            Ok(pool) => pool.install(f),
            // a pool that cannot be built (no threads left): the calling thread's pool
            Err(_) => f(),
        }
    }
}

/// A scalar function of a parameter vector, with its gradient and a bulk form.
///
/// Contract: the value at a point does not depend on what else is evaluated, in which order,
/// in which bulk, or on how many threads (implementations are deterministic). A non-finite
/// value is `Err(EvalError::NonFinite)` (recoverable), with NaN in every gradient entry.
pub trait Objective: Sync {
    /// The number of coordinates of a point.
    fn dim(&self) -> usize;

    /// The value at `x`.
    fn value(&self, x: &[f64]) -> Result<f64, EvalError>;

    /// The value at `x`, and its gradient written into `grad` (`dim()` entries; NaN entries
    /// on error).
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError>;

    /// The values at many points, in order. The default evaluates them one by one on the
    /// threads of `bulk`; the 3-PG objective runs them on the batch engine's lanes.
    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        bulk.install(|| points.par_iter().map(|x| self.value(x)).collect())
    }
}

/// A reference to an objective is the objective (so that many starts or chains share one).
impl<O: Objective + ?Sized> Objective for &O {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        (**self).value(x)
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        (**self).value_and_gradient(x, grad)
    }
    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        (**self).values(points, bulk)
    }
}

/// Checks that `x` has `dim` coordinates.
pub fn check_dim(dim: usize, x: &[f64]) -> Result<(), EvalError> {
    if x.len() == dim {
        Ok(())
    } else {
        Err(EvalError::Dimension { expected: dim, got: x.len() })
    }
}

/// An [`Objective`] from a plain function `f(x, grad) -> value` that writes its gradient (for
/// analytic test problems and quick experiments).
pub struct FnObjective<F> {
    dim: usize,
    f: F,
}

impl<F: Fn(&[f64], &mut [f64]) -> f64 + Sync> FnObjective<F> {
    /// The objective of `f` on points of `dim` coordinates.
    pub fn new(dim: usize, f: F) -> Self {
        FnObjective { dim, f }
    }
}

impl<F: Fn(&[f64], &mut [f64]) -> f64 + Sync> Objective for FnObjective<F> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        let mut grad = vec![0.0; self.dim];
        self.value_and_gradient(x, &mut grad)
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.dim, x)?;
        let v = (self.f)(x, grad);
        finite(v).inspect_err(|_| grad.fill(f64::NAN))
    }
}

/// The log posterior density on the unbounded coordinates of a [`ParameterSpace`]:
/// `log p(z) = L(x(z)) + log prior(x(z)) + log|dx/dz|`, where `L` is a log-likelihood on the
/// natural coordinates (the space's factors in order). What a sampler such as NUTS needs.
pub struct Posterior<'a, L> {
    space: &'a ParameterSpace,
    likelihood: L,
}

impl<'a, L: Objective> Posterior<'a, L> {
    /// The posterior of `likelihood` (on the natural coordinates of `space`) and the priors of
    /// `space`.
    pub fn new(space: &'a ParameterSpace, likelihood: L) -> Self {
        Posterior { space, likelihood }
    }

    /// The parameter space.
    pub fn space(&self) -> &ParameterSpace {
        self.space
    }

    /// The likelihood.
    pub fn likelihood(&self) -> &L {
        &self.likelihood
    }
}

impl<L: Objective> Objective for Posterior<'_, L> {
    fn dim(&self) -> usize {
        self.space.dim()
    }

    fn value(&self, z: &[f64]) -> Result<f64, EvalError> {
        check_dim(self.dim(), z)?;
        let x = self.space.from_unbounded(z);
        let l = self.likelihood.value(&x)?;
        finite(l + self.space.log_prior(&x) + self.space.log_jacobian(z))
    }

    fn value_and_gradient(&self, z: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.dim(), z)?;
        let x = self.space.from_unbounded(z);
        let l = match self.likelihood.value_and_gradient(&x, grad) {
            Ok(l) => l,
            Err(e) => {
                grad.fill(f64::NAN);
                return Err(e);
            }
        };
        for (i, f) in self.space.factors().iter().enumerate() {
            let (_, dxdz) = f.from_unbounded(z[i]);
            let (_, dlp) = f.log_prior(x[i]);
            let (_, dlj) = f.log_jacobian(z[i]);
            grad[i] = (grad[i] + dlp) * dxdz + dlj;
        }
        // summed as in `value`, so that both give the same bits
        finite(l + self.space.log_prior(&x) + self.space.log_jacobian(z)).inspect_err(|_| grad.fill(f64::NAN))
    }

    fn values(&self, zs: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        let xs: Vec<Vec<f64>> = zs.iter().map(|z| self.space.from_unbounded(z)).collect();
        let ls = self.likelihood.values(&xs, bulk);
        ls.into_iter()
            .zip(zs.iter().zip(&xs))
            .map(|(l, (z, x))| {
                check_dim(self.dim(), z)?;
                finite(l? + self.space.log_prior(x) + self.space.log_jacobian(z))
            })
            .collect()
    }
}
