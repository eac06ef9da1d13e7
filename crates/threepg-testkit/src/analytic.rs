//! Functions with known answers, for testing methods on something other than 3-PG.

/// The Rosenbrock function `Σ (1 − xᵢ)² + 100 (xᵢ₊₁ − xᵢ²)²` (minimum 0 at `(1, …, 1)`), and its
/// gradient written into `grad`.
pub fn rosenbrock(x: &[f64], grad: &mut [f64]) -> f64 {
    grad.fill(0.0);
    let mut f = 0.0;
    for i in 0..x.len().saturating_sub(1) {
        let (a, b) = (1.0 - x[i], x[i + 1] - x[i] * x[i]);
        f += a * a + 100.0 * b * b;
        grad[i] += -2.0 * a - 400.0 * x[i] * b;
        grad[i + 1] += 200.0 * b;
    }
    f
}

/// The log-density of independent normals `N(meanᵢ, sdᵢ²)` at `x` (normalised), and its
/// gradient written into `grad`.
pub fn gaussian_logp(mean: &[f64], sd: &[f64], x: &[f64], grad: &mut [f64]) -> f64 {
    let ln_sqrt_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    let mut f = 0.0;
    for i in 0..x.len() {
        let z = (x[i] - mean[i]) / sd[i];
        f -= ln_sqrt_2pi + sd[i].ln() + 0.5 * z * z;
        grad[i] = -z / sd[i];
    }
    f
}

/// A bivariate normal with means `mean`, standard deviations `sd` and correlation `rho`: its
/// log-density at `x` (normalised) and gradient (`-Σ⁻¹(x − μ)`), for samplers' known answers.
pub fn correlated_gaussian_logp(mean: [f64; 2], sd: [f64; 2], rho: f64, x: &[f64], grad: &mut [f64]) -> f64 {
    let (u, v) = ((x[0] - mean[0]) / sd[0], (x[1] - mean[1]) / sd[1]);
    let k = 1.0 - rho * rho;
    let q = (u * u - 2.0 * rho * u * v + v * v) / k;
    grad[0] = -(u - rho * v) / (k * sd[0]);
    grad[1] = -(v - rho * u) / (k * sd[1]);
    -(2.0 * std::f64::consts::PI).ln() - sd[0].ln() - sd[1].ln() - 0.5 * k.ln() - 0.5 * q
}

/// Central finite differences of `f` at `x` with relative step `h` (absolute where |xᵢ| < 1).
pub fn finite_differences(f: &mut dyn FnMut(&[f64]) -> f64, x: &[f64], h: f64) -> Vec<f64> {
    let mut p = x.to_vec();
    (0..x.len())
        .map(|i| {
            let step = h * x[i].abs().max(1.0);
            p[i] = x[i] + step;
            let up = f(&p);
            p[i] = x[i] - step;
            let down = f(&p);
            p[i] = x[i];
            (up - down) / (2.0 * step)
        })
        .collect()
}
