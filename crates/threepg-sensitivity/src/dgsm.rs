//! Derivative-based global sensitivity measures (DGSM): the point sampler [`sample`] and the
//! analyser [`analyze`] of gradients.
//!
//! **Measure** (Sobol & Kucherenko 2009). `ν_i = E[(∂f/∂x_i)^2]` over the box, estimated by
//! the mean over the sample points of the squared derivative (in the factor's units). For a
//! factor uniform on `[a_i, b_i]`, the Poincaré inequality bounds its total-effect variance:
//! `D_i^tot ≤ (b_i - a_i)^2 / π^2 · ν_i` (Sobol & Kucherenko 2009, Lamboni et al. 2013), so
//! - `ν_scaled_i = (b_i - a_i)^2 / π^2 · ν_i` is in the output's squared units and comparable
//!   across factors of different units, and
//! - `S_Ti ≤ ST_upper_i = ν_scaled_i / Var(f)` bounds the total Sobol index, with `Var(f)` the
//!   sample variance (`ddof = 1`) of the values at the same points.
//!
//! The bound is tight for functions linear in `x_i` up to the factor `12 / π^2 ≈ 1.22`, and loose
//! for strongly non-linear ones; a small `ST_upper` proves a factor unimportant, a large one does
//! not prove it important. One gradient per point (reverse mode gives all factors at once) makes
//! DGSM much cheaper than Sobol indices.
//!
//! **Flat factors**: those whose derivative is exactly zero at every point used — the model does
//! not depend on them in the box (or not at the points sampled).
//!
//! **Non-finite values**: a point whose value or gradient has a non-finite entry is dropped and
//! counted.
//!
//! References: Sobol', I. M., Kucherenko, S. (2009) Derivative based global sensitivity measures
//! and their link with global sensitivity indices, Math. Comput. Simul. 79, 3009–3017. Lamboni, M.,
//! Iooss, B., Popelin, A.-L., Gamboa, F. (2013) Derivative-based global sensitivity measures:
//! general links with Sobol' indices and numerical tests, Math. Comput. Simul. 87, 45–54.

use crate::bootstrap::{stream, BootstrapOptions, Purpose, Resamples};
use crate::sobol::sobol_points;
use crate::{problem::check_outputs, Error, Matrix, Problem};
use rand::RngExt;
use std::f64::consts::PI;

/// How the points of a DGSM sample are placed in the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DgsmSampling {
    /// Independent uniform points.
    Uniform,
    /// A scrambled Sobol sequence (quasi-Monte Carlo; see [`crate::sobol`]).
    Sobol,
}

/// Options of the DGSM sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DgsmOptions {
    /// Number of points (at least 2).
    pub n: usize,
    /// Point placement.
    pub sampling: DgsmSampling,
    /// Seed of the points.
    pub seed: u64,
}

impl Default for DgsmOptions {
    fn default() -> Self {
        Self { n: 1000, sampling: DgsmSampling::Sobol, seed: 0 }
    }
}

/// DGSM measures of one objective.
#[derive(Debug, Clone, PartialEq)]
pub struct DgsmIndices {
    /// `ν_i = E[(∂f/∂x_i)^2]`, in the output's units over the factor's, squared.
    pub nu: Vec<f64>,
    /// Half-widths of the bootstrap confidence intervals of `ν_i`.
    pub nu_conf: Vec<f64>,
    /// `(b_i - a_i)^2 / π^2 · ν_i`, the Poincaré bound of the factor's total-effect variance.
    pub nu_scaled: Vec<f64>,
    /// `ν_scaled_i / Var(f)`, an upper bound of the total Sobol index (0 where `ν_i = 0`).
    pub st_upper: Vec<f64>,
    /// `Var(f)` over the points used (`ddof = 1`).
    pub variance: f64,
    /// Factors (0-based) whose derivative is zero at every point used.
    pub flat: Vec<usize>,
    /// Points used.
    pub points_used: usize,
    /// Points dropped for a non-finite value or derivative.
    pub points_dropped: usize,
}

/// The DGSM analysis of every objective.
#[derive(Debug, Clone, PartialEq)]
pub struct DgsmResult {
    /// One entry per objective.
    pub objectives: Vec<DgsmIndices>,
}

/// `options.n` points in the box of `problem`, one row each.
pub fn sample(problem: &Problem, options: &DgsmOptions) -> Result<Matrix, Error> {
    let (n, k) = (options.n, problem.dim());
    if n < 2 {
        return Err(Error::TooSmall { what: "number of DGSM points", min: 2, value: n });
    }
    let mut rng = stream(options.seed, Purpose::DgsmPoints);
    let unit = match options.sampling {
        DgsmSampling::Uniform => Matrix::new(n, k, (0..n * k).map(|_| rng.random::<f64>()).collect())?,
        DgsmSampling::Sobol => sobol_points(n, k, Some(&mut rng))?,
    };
    Ok(problem.scale_design(&unit))
}

/// DGSM measures from the `values` (one column per objective) and `gradients` (one matrix per
/// objective: one row per point, one column per factor) of the objectives at the rows of
/// `design`.
pub fn analyze(
    problem: &Problem,
    design: &Matrix,
    values: &Matrix,
    gradients: &[Matrix],
    bootstrap: &BootstrapOptions,
) -> Result<DgsmResult, Error> {
    problem.check_design(design)?;
    check_outputs(design, values)?;
    if gradients.len() != values.cols() {
        return Err(Error::ShapeMismatch {
            what: "gradient matrices (one per objective)",
            expected: values.cols(),
            found: gradients.len(),
        });
    }
    let k = problem.dim();
    let objectives = gradients
        .iter()
        .enumerate()
        .map(|(o, g)| {
            if g.rows() != design.rows() || g.cols() != k {
                return Err(Error::ShapeMismatch {
                    what: "gradient matrix size (points x factors)",
                    expected: design.rows() * k,
                    found: g.rows() * g.cols(),
                });
            }
            let kept: Vec<usize> = (0..design.rows())
                .filter(|&i| values.get(i, o).is_finite() && g.row(i).iter().all(|d| d.is_finite()))
                .collect();
            if kept.len() < 2 {
                return Err(Error::TooFewValid { objective: o, valid: kept.len(), unit: "points", min: 2 });
            }
            let y: Vec<f64> = kept.iter().map(|&i| values.get(i, o)).collect();
            let mean_y = mean(&y);
            let variance = y.iter().map(|v| (v - mean_y) * (v - mean_y)).sum::<f64>() / (y.len() - 1) as f64;
            let resamples = Resamples::draw(kept.len(), bootstrap, Purpose::DgsmBootstrap)?;
            let mut indices = DgsmIndices {
                nu: Vec::with_capacity(k),
                nu_conf: Vec::with_capacity(k),
                nu_scaled: Vec::with_capacity(k),
                st_upper: Vec::with_capacity(k),
                variance,
                flat: Vec::new(),
                points_used: kept.len(),
                points_dropped: design.rows() - kept.len(),
            };
            for (j, factor) in problem.factors().iter().enumerate() {
                let sq: Vec<f64> = kept.iter().map(|&i| g.get(i, j).powi(2)).collect();
                let nu = mean(&sq);
                let boot: Vec<f64> =
                    resamples.iter().map(|r| r.iter().map(|&i| sq[i]).sum::<f64>() / r.len() as f64).collect();
                let scaled = factor.width().powi(2) / (PI * PI) * nu;
                indices.nu.push(nu);
                indices.nu_conf.push(resamples.half_width(&boot));
                indices.nu_scaled.push(scaled);
                indices.st_upper.push(if nu == 0.0 { 0.0 } else { scaled / variance });
                if nu == 0.0 {
                    indices.flat.push(j);
                }
            }
            Ok(indices)
        })
        .collect::<Result<_, _>>()?;
    Ok(DgsmResult { objectives })
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}
