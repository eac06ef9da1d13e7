//! Standard test functions with known sensitivity indices, to check the methods (and any
//! glue around them) against exact answers.

use std::f64::consts::PI;

/// The Ishigami function `sin x1 + a sin^2 x2 + b x3^4 sin x1` (Ishigami & Homma 1990), for
/// `x_i` uniform on `[-π, π]`; SALib's test uses `a = 7`, `b = 0.1`.
pub fn ishigami(x: &[f64], a: f64, b: f64) -> f64 {
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// The gradient of [`ishigami`].
pub fn ishigami_gradient(x: &[f64], a: f64, b: f64) -> [f64; 3] {
    [x[0].cos() * (1.0 + b * x[2].powi(4)), 2.0 * a * x[1].sin() * x[1].cos(), 4.0 * b * x[2].powi(3) * x[0].sin()]
}

/// Exact first-order and total Sobol indices of [`ishigami`] on `[-π, π]^3`:
/// `V_1 = (1 + b π^4 / 5)^2 / 2`, `V_2 = a^2 / 8`, `V_13 = b^2 π^8 (1/18 - 1/50)`,
/// `V = V_1 + V_2 + V_13` (Sobol' & Levitan 1999; Saltelli et al. 2000).
pub fn ishigami_indices(a: f64, b: f64) -> ([f64; 3], [f64; 3]) {
    let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

/// Exact `ν_i = E[(∂f/∂x_i)^2]` of [`ishigami`] on `[-π, π]^3`, from `E[cos^2 x] = E[sin^2 x] = 1/2`
/// and `E[x^{2m}] = π^{2m} / (2m + 1)`: `ν_1 = (1 + 2 b π^4 / 5 + b^2 π^8 / 9) / 2`,
/// `ν_2 = a^2 / 2`, `ν_3 = 8 b^2 π^6 / 7`.
pub fn ishigami_nu(a: f64, b: f64) -> [f64; 3] {
    [0.5 * (1.0 + 2.0 * b * PI.powi(4) / 5.0 + b * b * PI.powi(8) / 9.0), a * a / 2.0, 8.0 * b * b * PI.powi(6) / 7.0]
}

/// The Sobol G function `Π (|4 x_i - 2| + a_i) / (1 + a_i)` on `[0, 1]^k` (Saltelli & Sobol'
/// 1995): small `a_i` make a factor important, large ones unimportant.
pub fn sobol_g(x: &[f64], a: &[f64]) -> f64 {
    x.iter().zip(a).map(|(x, a)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a)).product()
}

/// Exact first-order and total Sobol indices of [`sobol_g`]: with `V_i = 1 / (3 (1 + a_i)^2)`,
/// `V = Π (1 + V_i) - 1`, `S_i = V_i / V` and `S_Ti = V_i Π_{j≠i} (1 + V_j) / V`.
pub fn sobol_g_indices(a: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let vi: Vec<f64> = a.iter().map(|a| 1.0 / (3.0 * (1.0 + a).powi(2))).collect();
    let all: f64 = vi.iter().map(|v| 1.0 + v).product();
    let v = all - 1.0;
    (vi.iter().map(|x| x / v).collect(), vi.iter().map(|x| x * all / (1.0 + x) / v).collect())
}
