//! The Laplace approximation of a log density at its mode (Gelman et al., *Bayesian Data
//! Analysis*, 3rd ed., §4.1; Tierney & Kadane 1986): the mode found by [`crate::lbfgs`], the
//! Hessian `H` there by central differences of the gradient (two gradients per coordinate), and
//! draws from the normal distribution `N(mode, (−H)⁻¹)`. Samplers start from such draws: near
//! the mode, yet spread by the density's own scales and correlations, instead of across the
//! whole prior box.
//!
//! Where `−H` is not positive definite (a kink of the model, a direction the data do not
//! inform), the draws fall back to independent coordinates with variance `1 / −H_ii`, or 1 in
//! the unbounded coordinates where `−H_ii ≤ 0`.

use crate::dezs::normal;
use crate::lbfgs::{self, LbfgsOptions};
use crate::optimise::Optimum;
use crate::CalibrationError;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{Mat, Par, Side};
use threepg_problem::{seed, Objective};

/// The Laplace approximation of a log density.
#[derive(Debug, Clone)]
pub struct Laplace {
    /// The optimisation that found the mode.
    pub optimum: Optimum,
    /// `−H`, the negative Hessian at the mode, symmetrised (row-major, `dim × dim`).
    pub precision: Vec<f64>,
    /// Whether `−H` was positive definite (else the draws use its diagonal only).
    pub positive_definite: bool,
    /// The lower Cholesky factor `L` of the precision used for the draws (`L Lᵀ = −H`, or its
    /// corrected diagonal).
    factor: Mat<f64>,
}

/// The relative step of the central differences, times `max(1, |z_i|)`.
const STEP: f64 = 1e-5;

impl Laplace {
    /// The approximation of `objective` at the mode L-BFGS reaches from `start` with `options`.
    ///
    /// # Errors
    /// Those of [`lbfgs::maximize`]; a gradient that cannot be evaluated next to the mode.
    pub fn at_mode<O: Objective + ?Sized>(
        objective: &O,
        start: &[f64],
        options: &LbfgsOptions,
    ) -> Result<Laplace, CalibrationError> {
        let optimum = lbfgs::maximize(objective, start, options)?;
        let n = optimum.x.len();
        let mut hessian = vec![0.0; n * n];
        let (mut up, mut down) = (vec![0.0; n], vec![0.0; n]);
        let mut z = optimum.x.clone();
        for i in 0..n {
            let h = STEP * z[i].abs().max(1.0);
            let zi = z[i];
            z[i] = zi + h;
            objective.value_and_gradient(&z, &mut up)?;
            z[i] = zi - h;
            objective.value_and_gradient(&z, &mut down)?;
            z[i] = zi;
            for j in 0..n {
                hessian[j * n + i] = (up[j] - down[j]) / (2.0 * h);
            }
        }
        let precision: Vec<f64> = (0..n * n).map(|k| -0.5 * (hessian[k] + hessian[(k % n) * n + k / n])).collect();
        let finite = precision.iter().all(|p| p.is_finite());
        let llt = Mat::from_fn(n, n, |i, j| precision[i * n + j]).llt(Side::Lower).ok().filter(|_| finite);
        let (factor, positive_definite) = match llt {
            Some(llt) => (llt.L().to_owned(), true),
            None => {
                let diagonal = |i: usize| match precision[i * n + i] {
                    p if p > 0.0 && p.is_finite() => p.sqrt(),
                    _ => 1.0,
                };
                (Mat::from_fn(n, n, |i, j| if i == j { diagonal(i) } else { 0.0 }), false)
            }
        };
        Ok(Laplace { optimum, precision, positive_definite, factor })
    }

    /// The mode.
    pub fn mode(&self) -> &[f64] {
        &self.optimum.x
    }

    /// `n` draws from `N(mode, (L Lᵀ)⁻¹)`, from random stream `stream` of `seed`: `mode + L⁻ᵀ e`
    /// with `e` standard normal.
    pub fn draws(&self, n: usize, seed: u64, stream: u64) -> Vec<Vec<f64>> {
        let d = self.optimum.x.len();
        let mut rng = seed::stream(seed, stream);
        (0..n)
            .map(|_| {
                let mut y = Mat::from_fn(d, 1, |_, _| normal(&mut rng));
                solve_upper_triangular_in_place(self.factor.transpose(), y.as_mut(), Par::Seq);
                self.optimum.x.iter().enumerate().map(|(i, m)| m + y[(i, 0)]).collect()
            })
            .collect()
    }
}
