//! Morris elementary effects: the trajectory sampler [`sample`] and the analyser [`analyze`].
//!
//! **Design** (Morris 1991). Each factor's range is cut into a grid of `p` levels
//! `0, 1/(p-1), …, 1` (in units of the range). A trajectory starts at a random grid point and
//! moves one factor at a time, each factor once, in random order, by a jump of `Δ` up or down
//! (random direction per factor), so it has `k + 1` points. The jump is `jump` grid steps,
//! `Δ = jump / (p - 1)`; the default `jump = p / 2` gives SALib's `Δ = p / (2 (p - 1))` for even
//! `p` (and R's `grid.jump = p / 2`). Starting levels are drawn uniformly from those that leave
//! room for the jump, `0 … p - 1 - jump`, so every point lies on the grid; for the default jump
//! this is SALib's choice of the lower half of the grid. Trajectory `t` occupies rows
//! `t (k + 1) … t (k + 1) + k` of the design.
//!
//! **Optional selection** (Campolongo et al. 2007). Out of a pool of `M` random trajectories, keep
//! the `r` whose spread `sqrt(Σ_{pairs} d(m, l)^2)` is largest, where `d(m, l)` is the sum of the
//! Euclidean distances (in unit-cube coordinates) between all points of trajectory `m` and all
//! points of trajectory `l` (0 for identical trajectories, as SALib). Campolongo's exact search
//! over all `C(M, r)` subsets is intractable beyond toy sizes (SALib's brute force refuses
//! `r > 10`), so this crate maximises `Σ d^2` by a greedy construction (start from the most
//! distant pair, add the trajectory that adds most) followed by exchange steps (swap one selected
//! trajectory for one of the pool while the best swap increases the objective). The result is a
//! local optimum under single exchanges: no swap of one trajectory improves it. Cost: `M (M-1)/2`
//! trajectory distances of `(k+1)^2` point distances each (`O(k^2)` work per pair; in parallel,
//! deterministic), then
//! `O(r M)` per exchange step; memory `M^2` numbers. SALib's default local variant (Ruano et al.
//! 2012) is another heuristic for the same objective.
//!
//! **Elementary effects.** For the step of trajectory `t` that moves factor `i` from `x` to
//! `x + Δx_i e_i`, `EE_i = (f(x + Δx_i e_i) - f(x)) / (Δx_i / (max_i - min_i))`: the output change
//! per fraction of the factor's range. This is what `SALib.analyze.morris.analyze` computes (it
//! divides by `Δ` of the unit grid while `X` is in the factors' units) and what R's
//! `sensitivity::morris(..., scale = TRUE)` computes (it rescales the design to `[0, 1]` first);
//! [`MorrisIndices::per_unit`] gives the effects in the factors' own units, `Δy / Δx_i`, as R's
//! `scale = FALSE`. The analysis reads `Δx_i` from the design, so any grid and jump work.
//!
//! **Statistics** over the `r` trajectories (Morris 1991; Campolongo et al. 2007): `μ_i` the mean
//! of `EE_i`, `μ*_i` the mean of `|EE_i|` (the importance of the factor), `σ_i` their standard
//! deviation with `ddof = 1` (non-linearity or interactions; `σ` large against `μ*` means the
//! effect depends on where in the box it is measured). The confidence interval of `μ*` is SALib's
//! bootstrap over trajectories (see [`crate::bootstrap`]). Sums run left to right, as NumPy's do
//! on SALib's (column-major) array of effects, so that the point estimates agree with SALib's to
//! rounding.
//!
//! **Non-finite outputs.** A trajectory with a non-finite output anywhere is dropped whole (its
//! effects are not comparable with the others' otherwise) and counted.
//!
//! References: Morris, M. D. (1991) Factorial sampling plans for preliminary computational
//! experiments, Technometrics 33, 161–174. Campolongo, F., Cariboni, J., Saltelli, A. (2007) An
//! effective screening design for sensitivity analysis of large models, Environ. Model. Softw. 22,
//! 1509–1518. Ruano, M. V., Ribes, J., Seco, A., Ferrer, J. (2012) An improved sampling strategy
//! based on trajectory design for application of the Morris method to systems with many input
//! factors, Environ. Model. Softw. 37, 103–109.

use crate::bootstrap::{stream, BootstrapOptions, Purpose, Resamples};
use crate::{problem::check_outputs, Error, Matrix, Problem};
use rand::RngExt;
use rand_chacha::ChaCha20Rng;
use rayon::prelude::*;

/// Options of the Morris sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorrisOptions {
    /// Number of grid levels `p` (at least 2; default 20).
    pub levels: usize,
    /// The jump in grid steps (default `levels / 2`, SALib's and R's choice).
    pub jump: Option<usize>,
    /// Number of trajectories `r` in the design (at least 2; default 1000).
    pub trajectories: usize,
    /// Draw this many candidate trajectories and keep the `trajectories` most dispersed ones
    /// (Campolongo et al. 2007); `None`: no selection. The selection holds the `pool^2` squared
    /// distances (8 bytes each: 200 MB for a pool of 5000).
    pub pool: Option<usize>,
    /// Seed of the trajectories.
    pub seed: u64,
}

impl Default for MorrisOptions {
    fn default() -> Self {
        Self { levels: 20, jump: None, trajectories: 1000, pool: None, seed: 0 }
    }
}

/// Mean, mean absolute value and standard deviation of the elementary effects, per factor.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisStats {
    /// `μ`: mean effect.
    pub mu: Vec<f64>,
    /// `μ*`: mean absolute effect.
    pub mu_star: Vec<f64>,
    /// `σ`: standard deviation of the effects (`ddof = 1`).
    pub sigma: Vec<f64>,
}

/// The Morris measures of one objective.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisIndices {
    /// Effects per fraction of the factors' ranges (SALib; R with `scale = TRUE`).
    pub stats: MorrisStats,
    /// Half-width of the bootstrap confidence interval of `μ*` (SALib's `mu_star_conf`).
    pub mu_star_conf: Vec<f64>,
    /// Effects per unit of each factor (R with `scale = FALSE`).
    pub per_unit: MorrisStats,
    /// The elementary effects per fraction of range: one row per trajectory used, one column
    /// per factor.
    pub effects: Matrix,
    /// Trajectories used.
    pub trajectories_used: usize,
    /// Trajectories dropped because one of their outputs was not finite.
    pub trajectories_dropped: usize,
}

/// The analysis of every objective of a Morris design.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisResult {
    /// One entry per objective (output column).
    pub objectives: Vec<MorrisIndices>,
}

/// The Morris design of `options` for `problem`: `r (k + 1)` rows, one column per factor.
pub fn sample(problem: &Problem, options: &MorrisOptions) -> Result<Matrix, Error> {
    let k = problem.dim();
    let p = options.levels;
    if p < 2 {
        return Err(Error::TooSmall { what: "number of Morris levels", min: 2, value: p });
    }
    let jump = options.jump.unwrap_or(p / 2);
    if jump < 1 || jump >= p {
        return Err(Error::InvalidJump { jump, levels: p });
    }
    let r = options.trajectories;
    if r < 2 {
        return Err(Error::TooSmall { what: "number of Morris trajectories", min: 2, value: r });
    }
    let pool = options.pool.unwrap_or(r);
    if pool < r {
        return Err(Error::PoolTooSmall { pool, select: r });
    }
    let mut rng = stream(options.seed, Purpose::MorrisTrajectories);
    let candidates: Vec<Trajectory> = (0..pool).map(|_| Trajectory::random(k, p, jump, &mut rng)).collect();
    let chosen: Vec<usize> = if options.pool.is_some() { select_dispersed(&candidates, r) } else { (0..r).collect() };
    let rows: Vec<&[f64]> = chosen.iter().flat_map(|&t| candidates[t].points.chunks_exact(k)).collect();
    Ok(problem.scale_design(&Matrix::from_rows(&rows)?))
}

/// A trajectory in unit-cube coordinates.
struct Trajectory {
    /// `k + 1` points of `k` values, row by row.
    points: Vec<f64>,
    /// The factor that step `s` (from point `s` to `s + 1`) moves.
    moved: Vec<usize>,
}

impl Trajectory {
    /// A random trajectory on the `p`-level grid with a jump of `jump` steps.
    fn random(k: usize, p: usize, jump: usize, rng: &mut ChaCha20Rng) -> Self {
        let mut order: Vec<usize> = (0..k).collect();
        for i in (1..k).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        let up: Vec<bool> = (0..k).map(|_| rng.random()).collect();
        let mut level: Vec<usize> = (0..k)
            .map(|i| {
                let base = rng.random_range(0..p - jump);
                if up[i] {
                    base
                } else {
                    base + jump
                }
            })
            .collect();
        let grid = (p - 1) as f64;
        let mut points = Vec::with_capacity((k + 1) * k);
        points.extend(level.iter().map(|&l| l as f64 / grid));
        for &i in &order {
            level[i] = if up[i] { level[i] + jump } else { level[i] - jump };
            points.extend(level.iter().map(|&l| l as f64 / grid));
        }
        Self { points, moved: order }
    }

    fn point(&self, i: usize) -> &[f64] {
        let k = self.moved.len();
        &self.points[i * k..(i + 1) * k]
    }

    /// Campolongo's distance to `other`: the sum of the distances between all their points; 0
    /// for identical trajectories. The squared distances are updated along each trajectory one
    /// coordinate at a time (consecutive points differ in one factor), `O(k^2)` instead of
    /// `O(k^3)`.
    fn distance(&self, other: &Trajectory) -> f64 {
        if self.points == other.points {
            return 0.0;
        }
        let k = self.moved.len();
        let sq = |a: f64, b: f64| (a - b) * (a - b);
        // d2_i0 = |self_i - other_0|^2
        let mut d2_i0: f64 = self.point(0).iter().zip(other.point(0)).map(|(a, b)| sq(*a, *b)).sum();
        let mut total = 0.0;
        for i in 0..=k {
            if i > 0 {
                let c = self.moved[i - 1];
                d2_i0 += sq(self.point(i)[c], other.point(0)[c]) - sq(self.point(i - 1)[c], other.point(0)[c]);
            }
            let a = self.point(i);
            let mut d2 = d2_i0;
            total += d2.max(0.0).sqrt();
            for j in 1..=k {
                let c = other.moved[j - 1];
                d2 += sq(a[c], other.point(j)[c]) - sq(a[c], other.point(j - 1)[c]);
                total += d2.max(0.0).sqrt();
            }
        }
        total
    }
}

/// The spread `sqrt(Σ_{pairs} d^2)` of the trajectories of a Morris `design` (in the factors'
/// units; distances are taken in unit-cube coordinates), Campolongo et al.'s (2007) measure of
/// how well a design covers the box.
pub fn spread(problem: &Problem, design: &Matrix) -> Result<f64, Error> {
    let (k, r) = trajectory_shape(problem, design)?;
    let steps = steps(design, k, r)?;
    let trajectories: Vec<Trajectory> = (0..r)
        .map(|t| Trajectory {
            points: (t * (k + 1)..(t + 1) * (k + 1))
                .flat_map(|i| design.row(i).iter().zip(problem.factors()).map(|(x, f)| (x - f.min) / f.width()))
                .collect(),
            moved: steps[t].iter().map(|s| s.factor).collect(),
        })
        .collect();
    let d2 = squared_distances(&trajectories);
    Ok((d2.iter().sum::<f64>() / 2.0).sqrt())
}

/// `d(m, l)^2` for all pairs, as a full `M x M` row-major matrix.
fn squared_distances(trajectories: &[Trajectory]) -> Vec<f64> {
    let m = trajectories.len();
    let upper: Vec<Vec<f64>> = (0..m)
        .into_par_iter()
        .map(|a| (a + 1..m).map(|b| trajectories[a].distance(&trajectories[b]).powi(2)).collect())
        .collect();
    let mut d2 = vec![0.0; m * m];
    for (a, row) in upper.iter().enumerate() {
        for (offset, &v) in row.iter().enumerate() {
            let b = a + 1 + offset;
            d2[a * m + b] = v;
            d2[b * m + a] = v;
        }
    }
    d2
}

/// The indices (ascending) of `r` of the `trajectories` with a large `Σ_{pairs} d^2`: greedy
/// construction, then single exchanges until none improves (see the module documentation).
fn select_dispersed(trajectories: &[Trajectory], r: usize) -> Vec<usize> {
    let m = trajectories.len();
    let d2 = squared_distances(trajectories);
    let at = |a: usize, b: usize| d2[a * m + b];
    // The most distant pair.
    let (mut first, mut second) = (0, 1);
    for a in 0..m {
        for b in a + 1..m {
            if at(a, b) > at(first, second) {
                (first, second) = (a, b);
            }
        }
    }
    let mut chosen = vec![first, second];
    let mut in_set = vec![false; m];
    in_set[first] = true;
    in_set[second] = true;
    // contribution[x] = Σ_{s chosen} d(x, s)^2
    let mut contribution: Vec<f64> = (0..m).map(|x| at(x, first) + at(x, second)).collect();
    let best_outside = |contribution: &[f64], in_set: &[bool]| {
        (0..m).filter(|&x| !in_set[x]).fold(None, |best: Option<usize>, x| match best {
            Some(b) if contribution[b] >= contribution[x] => Some(b),
            _ => Some(x),
        })
    };
    while chosen.len() < r {
        let c = best_outside(&contribution, &in_set).expect("the pool holds at least r trajectories");
        chosen.push(c);
        in_set[c] = true;
        for (x, cx) in contribution.iter_mut().enumerate() {
            *cx += at(x, c);
        }
    }
    // Exchanges: replacing s by c changes the objective by contribution[c] - d(c, s)^2 - contribution[s].
    let total: f64 = chosen.iter().map(|&s| contribution[s]).sum::<f64>() / 2.0;
    let tolerance = 1e-12 * total;
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (pos, &s) in chosen.iter().enumerate() {
            for c in (0..m).filter(|&c| !in_set[c]) {
                let gain = contribution[c] - at(c, s) - contribution[s];
                if gain > tolerance && best.map_or(true, |(g, _, _)| gain > g) {
                    best = Some((gain, pos, c));
                }
            }
        }
        let Some((_, pos, c)) = best else { break };
        let s = chosen[pos];
        chosen[pos] = c;
        in_set[s] = false;
        in_set[c] = true;
        for (x, cx) in contribution.iter_mut().enumerate() {
            *cx += at(x, c) - at(x, s);
        }
    }
    chosen.sort_unstable();
    chosen
}

/// `(k, r)` of a Morris design, checking its columns and that its rows form whole trajectories.
fn trajectory_shape(problem: &Problem, design: &Matrix) -> Result<(usize, usize), Error> {
    problem.check_design(design)?;
    let k = problem.dim();
    if design.rows() % (k + 1) != 0 {
        return Err(Error::ShapeMismatch {
            what: "design rows: a multiple of the trajectory length k + 1",
            expected: (k + 1) * (design.rows() / (k + 1) + 1),
            found: design.rows(),
        });
    }
    let r = design.rows() / (k + 1);
    if r < 2 {
        return Err(Error::TooSmall { what: "number of Morris trajectories", min: 2, value: r });
    }
    Ok((k, r))
}

/// One step of a trajectory: the factor it moves and by how much (in its units).
struct Step {
    factor: usize,
    dx: f64,
}

/// The steps of every trajectory, checking that each moves exactly one factor and each factor
/// once per trajectory.
fn steps(design: &Matrix, k: usize, r: usize) -> Result<Vec<Vec<Step>>, Error> {
    (0..r)
        .map(|t| {
            let mut moved = vec![false; k];
            (1..=k)
                .map(|s| {
                    let (before, after) = (design.row(t * (k + 1) + s - 1), design.row(t * (k + 1) + s));
                    let mut changed = (0..k).filter(|&j| after[j] != before[j]);
                    let bad = |reason| Error::NotATrajectory { trajectory: t, step: s, reason };
                    let factor = changed.next().ok_or_else(|| bad("no factor changes"))?;
                    if changed.next().is_some() {
                        return Err(bad("more than one factor changes"));
                    }
                    if std::mem::replace(&mut moved[factor], true) {
                        return Err(bad("a factor changes a second time"));
                    }
                    Ok(Step { factor, dx: after[factor] - before[factor] })
                })
                .collect()
        })
        .collect()
}

/// Morris measures of every column of `outputs`, evaluated at the rows of the trajectory
/// `design` (any one-at-a-time design: SALib's, R's or [`sample`]'s).
pub fn analyze(
    problem: &Problem,
    design: &Matrix,
    outputs: &Matrix,
    bootstrap: &BootstrapOptions,
) -> Result<MorrisResult, Error> {
    let (k, r) = trajectory_shape(problem, design)?;
    check_outputs(design, outputs)?;
    let steps = steps(design, k, r)?;
    let objectives = (0..outputs.cols())
        .map(|o| {
            let y = outputs.column(o);
            let kept: Vec<usize> =
                (0..r).filter(|&t| y[t * (k + 1)..(t + 1) * (k + 1)].iter().all(|v| v.is_finite())).collect();
            if kept.len() < 2 {
                return Err(Error::TooFewValid { objective: o, valid: kept.len(), unit: "trajectories", min: 2 });
            }
            let mut effects = Matrix::zeros(kept.len(), k);
            let mut per_unit = Matrix::zeros(kept.len(), k);
            for (row, &t) in kept.iter().enumerate() {
                for (s, step) in steps[t].iter().enumerate() {
                    let dy = y[t * (k + 1) + s + 1] - y[t * (k + 1) + s];
                    let width = problem.factors()[step.factor].width();
                    effects.set(row, step.factor, dy / (step.dx / width));
                    per_unit.set(row, step.factor, dy / step.dx);
                }
            }
            let resamples = Resamples::draw(kept.len(), bootstrap, Purpose::MorrisBootstrap)?;
            let mu_star_conf = (0..k)
                .map(|j| {
                    let ee = effects.column(j);
                    let boot: Vec<f64> = resamples.iter().map(|idx| mean(idx.iter().map(|&i| ee[i].abs()))).collect();
                    resamples.half_width(&boot)
                })
                .collect();
            Ok(MorrisIndices {
                stats: stats(&effects),
                mu_star_conf,
                per_unit: stats(&per_unit),
                effects,
                trajectories_used: kept.len(),
                trajectories_dropped: r - kept.len(),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(MorrisResult { objectives })
}

/// Mean summed left to right.
fn mean(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len() as f64;
    values.fold(0.0, |s, v| s + v) / n
}

/// `μ`, `μ*` and `σ` of each column of `effects`.
fn stats(effects: &Matrix) -> MorrisStats {
    let n = effects.rows();
    let columns: Vec<Vec<f64>> = (0..effects.cols()).map(|j| effects.column(j)).collect();
    let mu: Vec<f64> = columns.iter().map(|e| mean(e.iter().copied())).collect();
    MorrisStats {
        mu_star: columns.iter().map(|e| mean(e.iter().map(|v| v.abs()))).collect(),
        sigma: columns
            .iter()
            .zip(&mu)
            .map(|(e, m)| (e.iter().fold(0.0, |s, v| s + (v - m) * (v - m)) / (n - 1) as f64).sqrt())
            .collect(),
        mu,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incremental_distance_equals_the_sum_of_point_distances() {
        let mut rng = stream(1, Purpose::MorrisTrajectories);
        let k = 7;
        let ts: Vec<Trajectory> = (0..6).map(|_| Trajectory::random(k, 6, 3, &mut rng)).collect();
        for m in &ts {
            for l in &ts {
                let direct: f64 = (0..=k)
                    .flat_map(|i| (0..=k).map(move |j| (i, j)))
                    .map(|(i, j)| m.point(i).iter().zip(l.point(j)).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt())
                    .sum();
                let expected = if m.points == l.points { 0.0 } else { direct };
                assert!((m.distance(l) - expected).abs() <= 1e-12 * direct, "{} vs {expected}", m.distance(l));
            }
        }
    }
}
