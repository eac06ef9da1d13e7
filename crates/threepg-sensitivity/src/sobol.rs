//! Sobol indices by Saltelli's scheme: the sampler [`sample`] and the analyser [`analyze`].
//!
//! **Indices.** For a model `Y = f(X_1, …, X_k)` with independent uniform factors, the
//! first-order index `S_i = Var(E[Y | X_i]) / Var(Y)` is the share of the output variance that
//! `X_i` explains alone; the total index `S_Ti = E[Var(Y | X_~i)] / Var(Y)` the share it takes part
//! in, alone or in interactions (Homma & Saltelli 1996); `S_Ti - S_i` measures interactions and
//! `S_Ti = 0` means the factor can be fixed anywhere in its range. The second-order index `S_ij`
//! is the share of the interaction of `X_i` and `X_j` alone.
//!
//! **Design** (Saltelli 2002, 2010). From `N` points of a `2k`-dimensional scrambled Sobol
//! sequence, `A` is the first `k` columns and `B` the last `k`; `AB_i` is `A` with column `i`
//! taken from `B` and `BA_i` is `B` with column `i` taken from `A`. Each base point `n` gives the
//! block of rows `A_n, AB_1,n, …, AB_k,n, [BA_1,n, …, BA_k,n,] B_n` — SALib's layout, so that a
//! design or its outputs can be exchanged with `SALib.sample.sobol` / `SALib.analyze.sobol`:
//! `N (k + 2)` rows, or `N (2k + 2)` with second-order indices.
//!
//! **Estimators**, on outputs centred and scaled by their mean and standard deviation over all
//! rows (as SALib does), with `V = Var([f(A), f(B)])` (population variance of the `2N` values):
//! - first order (Saltelli et al. 2010, table 2 (b)): `S_i = mean(f(B) (f(AB_i) - f(A))) / V`;
//! - total (Jansen 1999; Saltelli et al. 2010, table 2 (f)): `S_Ti = mean((f(A) - f(AB_i))^2) / (2 V)`;
//! - second order (Saltelli 2002): `S_ij = mean(f(BA_i) f(AB_j) - f(A) f(B)) / V - S_i - S_j`.
//!
//! When the values entering an estimator are all equal, the estimate is 0 (SALib's convention).
//!
//! **Sequence and scrambling.** The points are the Sobol sequence with Joe & Kuo's D6 direction
//! numbers (`new-joe-kuo-6`, from the [`sobol`] crate, the numbers SciPy uses), 32 bits per
//! coordinate, in Gray-code order from index 0, scrambled as `scipy.stats.qmc.Sobol`
//! scrambles (the sampler of SALib ≥ 1.4): a random linear matrix scramble (Matoušek 1998; each
//! bit XOR-ed with a random combination of the more significant bits) followed by a random digital
//! shift, both drawn per dimension from the seed. The random draws are not SciPy's, so the points
//! differ from SALib's for the same seed; they have the same distribution and the same
//! (t, m, s)-net properties, and `N` that is a power of two keeps the balance of the net (hence
//! the warning otherwise).
//!
//! **Non-finite outputs.** A base point whose block contains a non-finite output is dropped with
//! its whole block (the estimators need all of `f(A_n), f(AB_i,n), f(B_n)`); the analysis counts
//! the non-finite values and the dropped base points per objective.
//!
//! References: Saltelli, A. (2002) Making best use of model evaluations to compute sensitivity
//! indices, Comput. Phys. Commun. 145, 280–297. Saltelli, A., Annoni, P., Azzini, I., Campolongo,
//! F., Ratto, M., Tarantola, S. (2010) Variance based sensitivity analysis of model output,
//! Comput. Phys. Commun. 181, 259–270. Jansen, M. J. W. (1999) Analysis of variance designs for
//! model output, Comput. Phys. Commun. 117, 35–43. Matoušek, J. (1998) On the L2-discrepancy for
//! anchored boxes, J. Complexity 14, 527–556.

use crate::bootstrap::{mean_pairwise, stream, var_pairwise, BootstrapOptions, Purpose, Resamples};
use crate::{problem::check_outputs, Error, Matrix, Problem};
use rand::RngExt;
use rand_chacha::ChaCha20Rng;
use rayon::prelude::*;
use sobol::params::JoeKuoD6;
use sobol::{Sobol, SobolParams};

/// Options of the Saltelli sampler: SALib's `N`, `calc_second_order`, `scramble` and `seed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolOptions {
    /// Number of base points `N` (ideally a power of two).
    pub n: usize,
    /// Also build the `BA_i` rows for second-order indices (SALib's default: true).
    pub second_order: bool,
    /// Scramble the Sobol sequence (SALib's default: true).
    pub scramble: bool,
    /// Seed of the scrambling.
    pub seed: u64,
}

impl Default for SobolOptions {
    fn default() -> Self {
        Self { n: 1024, second_order: true, scramble: true, seed: 0 }
    }
}

/// Something a caller should know that does not stop the computation.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// `N` is not a power of two: the Sobol points lose the balance of a (t, m, s)-net, and the
    /// estimates converge more slowly (SALib and SciPy warn likewise).
    NotPowerOfTwo {
        /// The number of base points.
        n: usize,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::NotPowerOfTwo { n } => write!(
                f,
                "N = {n} is not a power of two; the Sobol points lose their balance and the indices converge more \
                 slowly (as SALib warns)"
            ),
        }
    }
}

/// A Saltelli design in the factors' units, with what the analysis needs to read it.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolDesign {
    /// The design: `N (k + 2)` or `N (2k + 2)` rows, one column per factor.
    pub x: Matrix,
    /// Whether it has the `BA_i` rows.
    pub second_order: bool,
    /// Warnings (a sample size that is not a power of two).
    pub warnings: Vec<Warning>,
}

/// Sobol indices of one objective.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// First-order indices `S_i`, one per factor.
    pub s1: Vec<f64>,
    /// Half-widths of their bootstrap confidence intervals.
    pub s1_conf: Vec<f64>,
    /// Total indices `S_Ti`.
    pub st: Vec<f64>,
    /// Half-widths of their bootstrap confidence intervals.
    pub st_conf: Vec<f64>,
    /// Second-order indices `S_ij` in the upper triangle (`i < j`), NaN elsewhere (as SALib).
    pub s2: Option<Matrix>,
    /// Half-widths of their confidence intervals, laid out as `s2`.
    pub s2_conf: Option<Matrix>,
    /// Base points used.
    pub base_rows_used: usize,
    /// Base points dropped because their block had a non-finite output.
    pub base_rows_dropped: usize,
    /// Non-finite output values.
    pub nonfinite_outputs: usize,
}

/// The analysis of every objective of a Saltelli design.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolResult {
    /// One entry per objective (output column).
    pub objectives: Vec<SobolIndices>,
    /// Warnings (a number of base points that is not a power of two).
    pub warnings: Vec<Warning>,
}

/// The Saltelli design of `options` for `problem`.
pub fn sample(problem: &Problem, options: &SobolOptions) -> Result<SobolDesign, Error> {
    let k = problem.dim();
    let n = options.n;
    if n < 2 {
        return Err(Error::TooSmall { what: "number of Sobol base points N", min: 2, value: n });
    }
    let mut scramble = options.scramble.then(|| stream(options.seed, Purpose::SobolScramble));
    let base = sobol_points(n, 2 * k, scramble.as_mut())?;
    let step = block_size(k, options.second_order);
    let mut unit = Matrix::zeros(n * step, k);
    for p in 0..n {
        let (a, b) = base.row(p).split_at(k);
        let first = p * step;
        for j in 0..k {
            unit.set(first, j, a[j]);
            unit.set(first + step - 1, j, b[j]);
            for i in 0..k {
                unit.set(first + 1 + i, j, if i == j { b[j] } else { a[j] });
                if options.second_order {
                    unit.set(first + 1 + k + i, j, if i == j { a[j] } else { b[j] });
                }
            }
        }
    }
    Ok(SobolDesign { x: problem.scale_design(&unit), second_order: options.second_order, warnings: size_warnings(n) })
}

/// Sobol indices of every column of `outputs`, evaluated at the rows of the Saltelli `design`
/// (SALib's layout; `second_order` says whether it has the `BA_i` rows).
pub fn analyze(
    problem: &Problem,
    design: &Matrix,
    outputs: &Matrix,
    second_order: bool,
    bootstrap: &BootstrapOptions,
) -> Result<SobolResult, Error> {
    problem.check_design(design)?;
    check_outputs(design, outputs)?;
    let k = problem.dim();
    let step = block_size(k, second_order);
    if design.rows() % step != 0 {
        return Err(Error::ShapeMismatch {
            what: "design rows: a multiple of the Saltelli block size",
            expected: step * (design.rows() / step + 1),
            found: design.rows(),
        });
    }
    let n = design.rows() / step;
    check_layout(design, k, step, second_order)?;
    let objectives = (0..outputs.cols())
        .map(|o| analyze_objective(o, &outputs.column(o), k, step, second_order, bootstrap))
        .collect::<Result<_, _>>()?;
    Ok(SobolResult { objectives, warnings: size_warnings(n) })
}

/// Rows per base point.
fn block_size(k: usize, second_order: bool) -> usize {
    if second_order {
        2 * k + 2
    } else {
        k + 2
    }
}

fn size_warnings(n: usize) -> Vec<Warning> {
    if n.is_power_of_two() {
        Vec::new()
    } else {
        vec![Warning::NotPowerOfTwo { n }]
    }
}

/// Errors unless every block is `A, AB_i, [BA_i,] B`: `AB_i` equal to `A` except in column `i`,
/// which is `B`'s (and `BA_i` the other way round).
fn check_layout(design: &Matrix, k: usize, step: usize, second_order: bool) -> Result<(), Error> {
    let mixed = |row: usize, from: &[f64], other: &[f64], i: usize| {
        design.row(row).iter().enumerate().all(|(j, &x)| x == if j == i { other[j] } else { from[j] })
    };
    for p in 0..design.rows() / step {
        let first = p * step;
        let (a, b) = (design.row(first), design.row(first + step - 1));
        for i in 0..k {
            let ok = mixed(first + 1 + i, a, b, i) && (!second_order || mixed(first + 1 + k + i, b, a, i));
            if !ok {
                return Err(Error::NotASaltelliBlock { base_row: p, factor: i });
            }
        }
    }
    Ok(())
}

/// The outputs of one block, split as the estimators use them.
struct Blocks {
    a: Vec<f64>,
    b: Vec<f64>,
    /// `ab[i][n]` = f(AB_i) at base point `n`.
    ab: Vec<Vec<f64>>,
    /// `ba[i][n]` = f(BA_i) at base point `n` (empty without second order).
    ba: Vec<Vec<f64>>,
}

impl Blocks {
    /// The blocks of `y` (`n` blocks of `step` values) listed in `rows`.
    fn gather(y: &[f64], rows: &[usize], k: usize, step: usize, second_order: bool) -> Self {
        let column = |offset: usize| rows.iter().map(|&p| y[p * step + offset]).collect::<Vec<_>>();
        Self {
            a: column(0),
            b: column(step - 1),
            ab: (0..k).map(|i| column(1 + i)).collect(),
            ba: if second_order { (0..k).map(|i| column(1 + k + i)).collect() } else { Vec::new() },
        }
    }

    /// `V = Var([f(A), f(B)])`, or `None` when those values are all equal.
    fn variance(&self) -> Option<f64> {
        let y: Vec<f64> = self.a.iter().chain(&self.b).copied().collect();
        let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        (hi > lo).then(|| var_pairwise(&y))
    }

    fn first_order(&self, i: usize, v: Option<f64>) -> f64 {
        v.map_or(0.0, |v| {
            let t: Vec<f64> = self.b.iter().zip(&self.ab[i]).zip(&self.a).map(|((b, ab), a)| b * (ab - a)).collect();
            mean_pairwise(&t) / v
        })
    }

    fn total(&self, i: usize, v: Option<f64>) -> f64 {
        v.map_or(0.0, |v| {
            let t: Vec<f64> = self.a.iter().zip(&self.ab[i]).map(|(a, ab)| (a - ab).powi(2)).collect();
            0.5 * mean_pairwise(&t) / v
        })
    }

    /// `S_ij` given `S_i` and `S_j`.
    fn second_order(&self, i: usize, j: usize, v: Option<f64>, s1_i: f64, s1_j: f64) -> f64 {
        v.map_or(0.0, |v| {
            let t: Vec<f64> =
                (0..self.a.len()).map(|n| self.ba[i][n] * self.ab[j][n] - self.a[n] * self.b[n]).collect();
            mean_pairwise(&t) / v - s1_i - s1_j
        })
    }

    /// All estimates: `S_1 … S_k`, `S_T1 … S_Tk`, then `S_ij` for the pairs `i < j` in order.
    fn estimates(&self, k: usize, second_order: bool) -> Vec<f64> {
        let v = self.variance();
        let mut e: Vec<f64> = (0..k).map(|i| self.first_order(i, v)).collect();
        e.extend((0..k).map(|i| self.total(i, v)));
        if second_order {
            for i in 0..k {
                for j in i + 1..k {
                    e.push(self.second_order(i, j, v, e[i], e[j]));
                }
            }
        }
        e
    }
}

fn analyze_objective(
    objective: usize,
    y: &[f64],
    k: usize,
    step: usize,
    second_order: bool,
    bootstrap: &BootstrapOptions,
) -> Result<SobolIndices, Error> {
    let n = y.len() / step;
    let nonfinite_outputs = y.iter().filter(|v| !v.is_finite()).count();
    let kept: Vec<usize> = (0..n).filter(|&p| y[p * step..(p + 1) * step].iter().all(|v| v.is_finite())).collect();
    if kept.len() < 2 {
        return Err(Error::TooFewValid { objective, valid: kept.len(), unit: "base rows", min: 2 });
    }
    // Centre and scale as SALib does, over all the rows used.
    let used: Vec<f64> = kept.iter().flat_map(|&p| y[p * step..(p + 1) * step].iter().copied()).collect();
    let (mean, sd) = (mean_pairwise(&used), var_pairwise(&used).sqrt());
    let normalised: Vec<f64> = if sd > 0.0 { used.iter().map(|v| (v - mean) / sd).collect() } else { used };
    let all: Vec<usize> = (0..kept.len()).collect();
    let point = Blocks::gather(&normalised, &all, k, step, second_order).estimates(k, second_order);

    // The resamples are analysed in parallel and collected in order: the result does not
    // depend on the number of threads.
    let resamples = Resamples::draw(kept.len(), bootstrap, Purpose::SobolBootstrap)?;
    let draws: Vec<&[usize]> = resamples.iter().collect();
    let boot: Vec<Vec<f64>> = draws
        .par_iter()
        .map(|r| Blocks::gather(&normalised, r, k, step, second_order).estimates(k, second_order))
        .collect();
    let conf: Vec<f64> =
        (0..point.len()).map(|e| resamples.half_width(&boot.iter().map(|b| b[e]).collect::<Vec<_>>())).collect();

    let (s2, s2_conf) = if second_order {
        let mut s2 = Matrix::new(k, k, vec![f64::NAN; k * k])?;
        let mut s2_conf = s2.clone();
        let mut e = 2 * k;
        for i in 0..k {
            for j in i + 1..k {
                s2.set(i, j, point[e]);
                s2_conf.set(i, j, conf[e]);
                e += 1;
            }
        }
        (Some(s2), Some(s2_conf))
    } else {
        (None, None)
    };
    Ok(SobolIndices {
        s1: point[..k].to_vec(),
        s1_conf: conf[..k].to_vec(),
        st: point[k..2 * k].to_vec(),
        st_conf: conf[k..2 * k].to_vec(),
        s2,
        s2_conf,
        base_rows_used: kept.len(),
        base_rows_dropped: n - kept.len(),
        nonfinite_outputs,
    })
}

/// `n` points of the `dims`-dimensional Sobol sequence in `[0, 1)`, from index 0 in Gray-code
/// order, scrambled (linear matrix scramble and digital shift) when `scramble` gives a stream.
pub(crate) fn sobol_points(n: usize, dims: usize, scramble: Option<&mut ChaCha20Rng>) -> Result<Matrix, Error> {
    if n as u64 > 1 << 32 {
        return Err(Error::SequenceExhausted(n as u64));
    }
    let params = if dims < 1000 { JoeKuoD6::standard() } else { JoeKuoD6::extended() };
    if dims > params.max_dims() {
        return Err(Error::TooManyDimensions { dims, max: params.max_dims() });
    }
    let mut directions = Sobol::<u32>::init_direction_vals::<u32>(dims, 32, &params);
    let mut shift = vec![0u32; dims];
    if let Some(rng) = scramble {
        for (d, s) in directions.iter_mut().zip(&mut shift) {
            let rows = lower_triangular(rng);
            for v in d.iter_mut() {
                *v = apply(&rows, *v);
            }
            *s = rng.random();
        }
    }
    let mut point = vec![0u32; dims];
    let mut x = Matrix::zeros(n, dims);
    for i in 0..n {
        if i > 0 {
            let c = i.trailing_zeros() as usize;
            for (p, d) in point.iter_mut().zip(&directions) {
                *p ^= d[c];
            }
        }
        for (j, (&p, &s)) in point.iter().zip(&shift).enumerate() {
            x.set(i, j, f64::from(p ^ s) / 4_294_967_296.0);
        }
    }
    Ok(x)
}

/// A random lower-triangular binary matrix with unit diagonal, in the bit order of a 32-bit
/// fraction: row `b` (the output bit of weight `2^b`) has bit `b` set and random bits of higher
/// weight, so each output bit is its input bit XOR a random combination of more significant ones.
fn lower_triangular(rng: &mut ChaCha20Rng) -> [u32; 32] {
    let mut rows = [0u32; 32];
    for (b, row) in rows.iter_mut().enumerate() {
        let above = if b == 31 { 0 } else { !0u32 << (b + 1) };
        *row = (1 << b) | (rng.random::<u32>() & above);
    }
    rows
}

/// The matrix-vector product over GF(2).
fn apply(rows: &[u32; 32], v: u32) -> u32 {
    rows.iter().enumerate().fold(0, |y, (b, row)| y | (((row & v).count_ones() & 1) << b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unscrambled_points_are_the_sobol_sequence() {
        let x = sobol_points(8, 2, None).unwrap();
        let expected = [
            [0.0, 0.0],
            [0.5, 0.5],
            [0.75, 0.25],
            [0.25, 0.75],
            [0.375, 0.375],
            [0.875, 0.875],
            [0.625, 0.125],
            [0.125, 0.625],
        ];
        for (i, e) in expected.iter().enumerate() {
            assert_eq!(x.row(i), e, "point {i}");
        }
    }

    #[test]
    fn scrambled_points_keep_the_net_balance() {
        // 2^m scrambled points of a digital net put exactly one point in every elementary
        // interval of length 2^-m in each dimension (the scramble is a bijection of intervals).
        let mut rng = stream(7, Purpose::SobolScramble);
        let x = sobol_points(256, 5, Some(&mut rng)).unwrap();
        for j in 0..5 {
            let mut seen = [false; 256];
            for i in 0..256 {
                seen[(x.get(i, j) * 256.0) as usize] = true;
            }
            assert!(seen.iter().all(|&s| s), "dimension {j}");
        }
        assert_ne!(x.row(0), &[0.0; 5]);
    }
}
