//! Convergence diagnostics of MCMC draws: rank-normalised split R-hat, bulk and tail effective
//! sample sizes, Monte Carlo standard errors and the highest-density interval, as in Vehtari,
//! Gelman, Simpson, Carpenter & Bürkner (2021), "Rank-normalization, folding, and localization:
//! an improved R-hat for assessing convergence of MCMC", *Bayesian Analysis* 16(2), 667–718,
//! computed step for step as ArviZ 0.23 does (`arviz/stats/diagnostics.py`: `_rhat_rank`,
//! `_ess_bulk`, `_ess_tail`, `_ess_mean`, `_mcse_mean`, `_mcse_sd`; `arviz/stats/stats.py`:
//! `_hdi`), so that the values agree with `az.rhat`, `az.ess`, `az.mcse` and `az.hdi` on the
//! same draws to rounding (the integration test `tests/diagnostics.rs` measures it).
//!
//! Every function takes one quantity as chains: `chains[c][d]` is draw `d` of chain `c`, all
//! chains of the same length. Sums are numpy's pairwise sums, variances numpy's two-pass ones.
//!
//! # The steps
//!
//! - **Split**: each chain of `n` draws becomes two of `⌊n/2⌋` (its first and its last half; the
//!   middle draw of an odd chain is dropped), the first halves of all chains before the second.
//! - **Rank normalisation** (`z`): the ranks `r` of all draws together (ties get their average
//!   rank), `z = Φ⁻¹((r − 3/8) / (S − 2·3/8 + 1))` with `S` the number of draws (Blom 1958).
//! - **Folding**: `|θ − median(θ)|`, for the tails.
//! - **R-hat** of `M` chains of `N` draws with chain means `θ̄ₘ` and variances `sₘ²`:
//!   `B = N·var(θ̄ₘ)`, `W = mean(sₘ²)`, `R̂ = √((B/W + N − 1)/N)` (both variances with `ddof = 1`).
//! - **ESS** of `M` chains of `N` draws: the autocovariances of each chain (the biased estimate
//!   `γₘ(t) = Σ_{d < N−t} (θ_d − θ̄ₘ)(θ_{d+t} − θ̄ₘ)/N`, by FFT), `W = mean(γₘ(0))·N/(N−1)`,
//!   `var⁺ = W·(N−1)/N + var(θ̄ₘ)`, `ρ̂(t) = 1 − (W − mean(γₘ(t)))/var⁺`; the sums
//!   `ρ̂(2k) + ρ̂(2k+1)` are kept while positive (Geyer's initial positive sequence), made
//!   monotone (Geyer's initial monotone sequence), and `ESS = MN/τ̂` with
//!   `τ̂ = max(−1 + 2 Σ_{t ≤ T} ρ̂(t) + ρ̂(T+1), 1/log₁₀(MN))`. Draws whose range is below
//!   `1e-15` (numpy's `finfo(float).resolution`) count as independent: `ESS = MN`.
//!
//! Degenerate input gives NaN, as in ArviZ, and never a panic: no chains, chains of unequal
//! length, fewer than 4 draws per chain, any NaN draw (and for R-hat a single chain). Constant
//! chains give what ArviZ gives: R-hat NaN (`0/0`), bulk and tail ESS the number of draws,
//! `mcse_mean` 0 and `mcse_sd` NaN. Infinite draws are ranked like any other value (so R-hat and
//! bulk ESS stay finite, as in ArviZ) and make the moments NaN.

/// Blom's (1958) offset in the rank normalisation `(r − c)/(S − 2c + 1)`.
const BLOM: f64 = 3.0 / 8.0;
/// The fewest draws per chain the diagnostics accept (ArviZ's `min_draws`).
const MIN_DRAWS: usize = 4;
/// Draws whose range is below this count as constant in the ESS (numpy's
/// `np.finfo(float).resolution`, an absolute threshold in ArviZ's `_ess`).
const RESOLUTION: f64 = 1e-15;

/// One quantity as a chain-major matrix: `rows` chains of `cols` draws.
#[derive(Debug, Clone)]
struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Matrix {
    /// The chains as a matrix, where they are valid input: at least `min_chains` chains, all of
    /// the same length of at least [`MIN_DRAWS`], and no NaN (ArviZ's `_not_valid`).
    fn checked(chains: &[Vec<f64>], min_chains: usize) -> Option<Matrix> {
        let cols = chains.first()?.len();
        if chains.len() < min_chains
            || cols < MIN_DRAWS
            || chains.iter().any(|c| c.len() != cols || c.iter().any(|v| v.is_nan()))
        {
            return None;
        }
        Some(Matrix { rows: chains.len(), cols, data: chains.concat() })
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    fn map(&self, f: impl Fn(f64) -> f64) -> Matrix {
        Matrix { rows: self.rows, cols: self.cols, data: self.data.iter().map(|&v| f(v)).collect() }
    }

    /// ArviZ's `_split_chains`: the first halves of every chain, then the last halves.
    fn split(&self) -> Matrix {
        let half = self.cols / 2;
        let mut data = Vec::with_capacity(2 * self.rows * half);
        for i in 0..self.rows {
            data.extend_from_slice(&self.row(i)[..half]);
        }
        for i in 0..self.rows {
            data.extend_from_slice(&self.row(i)[self.cols - half..]);
        }
        Matrix { rows: 2 * self.rows, cols: half, data }
    }

    /// ArviZ's `_z_scale`: the normal scores of the ranks of all the draws together.
    fn z_scale(&self) -> Matrix {
        let size = self.data.len();
        let mut order: Vec<usize> = (0..size).collect();
        order.sort_by(|&a, &b| self.data[a].total_cmp(&self.data[b]));
        let mut data = vec![0.0; size];
        let denominator = size as f64 - 2.0 * BLOM + 1.0;
        let mut start = 0;
        while start < size {
            let value = self.data[order[start]];
            let mut end = start + 1;
            while end < size && self.data[order[end]] == value {
                end += 1;
            }
            // positions start..end (0-based) share the average of the ranks start+1..=end
            let rank = (start + 1 + end) as f64 / 2.0;
            let z = normal_quantile((rank - BLOM) / denominator);
            for &i in &order[start..end] {
                data[i] = z;
            }
            start = end;
        }
        Matrix { rows: self.rows, cols: self.cols, data }
    }

    /// `|θ − median(θ)|` over all the draws.
    fn fold(&self) -> Matrix {
        let median = median(&self.data);
        self.map(|v| (v - median).abs())
    }
}

/// numpy's sum of a contiguous array (pairwise, as `threepg-sensitivity` sums for SALib), so
/// that the sums here round as ArviZ's do.
fn sum(x: &[f64]) -> f64 {
    threepg_sensitivity::bootstrap::sum_pairwise(x)
}

/// numpy's mean (NaN for no values).
fn mean(x: &[f64]) -> f64 {
    sum(x) / x.len() as f64
}

/// numpy's two-pass variance with `ddof` degrees of freedom taken off the count.
fn var(x: &[f64], ddof: usize) -> f64 {
    let m = mean(x);
    let squares: Vec<f64> = x.iter().map(|&v| (v - m) * (v - m)).collect();
    sum(&squares) / x.len().saturating_sub(ddof) as f64
}

/// The mean and the standard deviation (`ddof = 1`) of values, as numpy rounds them (for
/// [`crate::summary`]; NaN for no values).
pub(crate) fn moments(values: &[f64]) -> (f64, f64) {
    (mean(values), var(values, 1).sqrt())
}

/// numpy's median: the middle value, or the mean of the two middle values.
fn median(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    }
}

/// The quantile `prob` of sorted values as ArviZ takes it (`scipy.stats.mstats.mquantiles` with
/// `alphap = betap = 1`, R's type 7, numpy's default "linear"): with `h = n·p + (1 − p)`,
/// `k = ⌊clip(h, 1, n − 1)⌋` and `g = clip(h − k, 0, 1)`, `(1 − g)·x₍ₖ₎ + g·x₍ₖ₊₁₎` (1-based).
pub fn quantile_sorted(sorted: &[f64], prob: f64) -> f64 {
    let n = sorted.len();
    match n {
        0 => f64::NAN,
        1 => sorted[0],
        _ => {
            // mquantiles' m = alphap + p (1 − alphap − betap) = 1 − p, exactly
            let aleph = n as f64 * prob + (1.0 - prob);
            let k = aleph.clamp(1.0, (n - 1) as f64).floor();
            let gamma = (aleph - k).clamp(0.0, 1.0);
            let k = k as usize;
            (1.0 - gamma) * sorted[k - 1] + gamma * sorted[k]
        }
    }
}

/// ArviZ's `_rhat` of (already split and transformed) chains: `√((B/W + N − 1)/N)`.
fn rhat_of(m: &Matrix) -> f64 {
    let n = m.cols as f64;
    let chain_mean: Vec<f64> = (0..m.rows).map(|i| mean(m.row(i))).collect();
    let chain_var: Vec<f64> = (0..m.rows).map(|i| var(m.row(i), 1)).collect();
    let between = n * var(&chain_mean, 1);
    let within = mean(&chain_var);
    ((between / within + n - 1.0) / n).sqrt()
}

/// ArviZ's `_ess` of (already split and transformed) chains: the effective sample size from the
/// autocorrelations combined over chains, truncated by Geyer's initial monotone sequence.
fn ess_of(m: &Matrix) -> f64 {
    if m.data.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let size = m.data.len() as f64;
    let (lo, hi) = m.data.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if hi - lo < RESOLUTION {
        return size;
    }
    let n = m.cols;
    if n < 2 {
        return f64::NAN;
    }
    let acov: Vec<Vec<f64>> = (0..m.rows).map(|i| autocovariance(m.row(i))).collect();
    let chain_mean: Vec<f64> = (0..m.rows).map(|i| mean(m.row(i))).collect();
    let mean_acov = |t: usize| mean(&acov.iter().map(|a| a[t]).collect::<Vec<f64>>());
    let nf = n as f64;
    let mean_var = mean_acov(0) * nf / (nf - 1.0);
    let mut var_plus = mean_var * (nf - 1.0) / nf;
    if m.rows > 1 {
        var_plus += var(&chain_mean, 1);
    }
    let rho_at = |t: usize| 1.0 - (mean_var - mean_acov(t)) / var_plus;

    let mut rho = vec![0.0; n];
    let mut rho_even = 1.0;
    let mut rho_odd = rho_at(1);
    rho[0] = rho_even;
    rho[1] = rho_odd;
    // Geyer's initial positive sequence
    let mut t = 1;
    while t + 3 < n && rho_even + rho_odd > 0.0 {
        rho_even = rho_at(t + 1);
        rho_odd = rho_at(t + 2);
        if rho_even + rho_odd >= 0.0 {
            rho[t + 1] = rho_even;
            rho[t + 2] = rho_odd;
        }
        t += 2;
    }
    // ArviZ's max_t = t - 2 (which may be -1): `last` is max_t + 1
    let last = t - 1;
    if rho_even > 0.0 {
        rho[last] = rho_even;
    }
    // Geyer's initial monotone sequence
    let mut t = 1;
    while t + 3 <= last {
        if rho[t + 1] + rho[t + 2] > rho[t - 1] + rho[t] {
            rho[t + 1] = (rho[t - 1] + rho[t]) / 2.0;
            rho[t + 2] = rho[t + 1];
        }
        t += 2;
    }
    let tau = -1.0 + 2.0 * sum(&rho[..last]) + sum(&rho[last..(last + 1).min(n)]);
    let floor = 1.0 / size.log10();
    let tau = if floor > tau { floor } else { tau };
    if rho.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    size / tau
}

/// Rank-normalised split R-hat (ArviZ's `az.rhat(method="rank")`): the larger of the R-hat of
/// the rank-normalised split chains (bulk) and that of the rank-normalised folded split chains
/// (tails, folded about the median of the split chains). Values above 1.01 signal chains that
/// have not mixed. NaN for fewer than 2 chains or invalid input (see the module's notes).
pub fn rhat(chains: &[Vec<f64>]) -> f64 {
    let Some(m) = Matrix::checked(chains, 2) else { return f64::NAN };
    let split = m.split();
    let bulk = rhat_of(&split.z_scale());
    let tail = rhat_of(&split.fold().z_scale());
    if tail > bulk {
        tail
    } else {
        bulk
    }
}

/// R-hat as `arviz.summary` computes it (`_multichain_statistics`): as [`rhat`] but with the
/// chains folded about the median of all the draws before they are split. The two differ only
/// for chains of odd length, whose middle draws the split drops.
pub(crate) fn rhat_as_summary(chains: &[Vec<f64>]) -> f64 {
    let Some(m) = Matrix::checked(chains, 2) else { return f64::NAN };
    let bulk = rhat_of(&m.split().z_scale());
    let tail = rhat_of(&m.fold().split().z_scale());
    if tail > bulk {
        tail
    } else {
        bulk
    }
}

/// Bulk effective sample size (ArviZ's `az.ess(method="bulk")`): the ESS of the rank-normalised
/// split chains, a measure of how well the centre of the distribution is sampled.
pub fn ess_bulk(chains: &[Vec<f64>]) -> f64 {
    Matrix::checked(chains, 1).map_or(f64::NAN, |m| ess_of(&m.split().z_scale()))
}

/// Tail effective sample size (ArviZ's `az.ess(method="tail")`): the smaller of the ESS of the
/// 5 % and 95 % quantiles ([`ess_quantile`]).
pub fn ess_tail(chains: &[Vec<f64>]) -> f64 {
    if Matrix::checked(chains, 1).is_none() {
        return f64::NAN;
    }
    let (low, high) = (ess_quantile(chains, 0.05), ess_quantile(chains, 0.95));
    if high < low {
        high
    } else {
        low
    }
}

/// Effective sample size of the quantile `prob` (ArviZ's `az.ess(method="quantile", prob=p)`):
/// the ESS of the split chains of the indicator `θ ≤ q`, with `q` the quantile of all the draws
/// (numpy's default linear interpolation, R's type 7).
pub fn ess_quantile(chains: &[Vec<f64>], prob: f64) -> f64 {
    let Some(m) = Matrix::checked(chains, 1) else { return f64::NAN };
    let mut sorted = m.data.clone();
    sorted.sort_by(f64::total_cmp);
    let q = quantile_sorted(&sorted, prob);
    ess_of(&m.map(|v| if v <= q { 1.0 } else { 0.0 }).split())
}

/// Effective sample size of the mean (ArviZ's `az.ess(method="mean")`): the ESS of the split
/// chains themselves, not rank-normalised (it needs a finite variance).
pub fn ess_mean(chains: &[Vec<f64>]) -> f64 {
    Matrix::checked(chains, 1).map_or(f64::NAN, |m| ess_of(&m.split()))
}

/// Monte Carlo standard error of the mean (ArviZ's `az.mcse(method="mean")`):
/// `sd(θ) / √ESS_mean`, with the standard deviation of all the draws (`ddof = 1`).
pub fn mcse_mean(chains: &[Vec<f64>]) -> f64 {
    let Some(m) = Matrix::checked(chains, 1) else { return f64::NAN };
    var(&m.data, 1).sqrt() / ess_mean(chains).sqrt()
}

/// Monte Carlo standard error of the standard deviation (ArviZ 0.23's `az.mcse(method="sd")`):
/// with `s = (θ − θ̄)²` over all the draws, `E = mean(s)` and the variance of the variance
/// estimate `(mean(s²) − E²) / ESS_mean(s)`, the delta method gives
/// `√((mean(s²) − E²) / ESS_mean(s) / E / 4)`. (Older ArviZ versions used the ESS of the folded
/// draws instead; this is the definition of ArviZ 0.14 onwards and of the posterior R package.)
pub fn mcse_sd(chains: &[Vec<f64>]) -> f64 {
    let Some(m) = Matrix::checked(chains, 1) else { return f64::NAN };
    let centre = mean(&m.data);
    let sims_c2 = m.map(|v| (v - centre) * (v - centre));
    let rows: Vec<Vec<f64>> = (0..sims_c2.rows).map(|i| sims_c2.row(i).to_vec()).collect();
    let ess = ess_mean(&rows);
    let evar = mean(&sims_c2.data);
    let fourth: Vec<f64> = sims_c2.data.iter().map(|&v| v * v).collect();
    let varvar = (mean(&fourth) - evar * evar) / ess;
    (varvar / evar / 4.0).sqrt()
}

/// The highest-density interval `(lower, upper)` of a unimodal sample holding the fraction `prob`
/// of the draws (ArviZ's `az.hdi(multimodal=False)`): with the `n` values sorted and
/// `k = ⌊prob·n⌋`, the shortest of the intervals `[x₍ᵢ₎, x₍ᵢ₊ₖ₎]` (the first where several are
/// as short). Pool the chains first for a posterior. `(NaN, NaN)` where ArviZ raises (`prob`
/// outside `(0, 1]`, `k = n`, no values) and for NaN values (where ArviZ's answer has no
/// meaning).
pub fn hdi(values: &[f64], prob: f64) -> (f64, f64) {
    let nan = (f64::NAN, f64::NAN);
    if !(prob > 0.0 && prob <= 1.0) || values.iter().any(|v| v.is_nan()) {
        return nan;
    }
    let n = values.len();
    let inc = (prob * n as f64).floor() as usize;
    if inc >= n {
        return nan;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    // numpy's argmin: the first minimum, or the first NaN (∞ − ∞) where there is one
    let mut best = 0;
    let mut best_width = sorted[inc] - sorted[0];
    for i in 1..n - inc {
        if best_width.is_nan() {
            break;
        }
        let width = sorted[i + inc] - sorted[i];
        if width < best_width || width.is_nan() {
            best = i;
            best_width = width;
        }
    }
    (sorted[best], sorted[best + inc])
}

/// The autocovariances of one chain at every lag `t = 0..n` (ArviZ's `autocov`): the biased
/// estimate `γ(t) = Σ_{d < n−t} (θ_d − θ̄)(θ_{d+t} − θ̄) / n`, computed by FFT (zero-padded to a
/// power of two of at least `2n`, so the circular correlation is the plain one).
pub fn autocovariance(chain: &[f64]) -> Vec<f64> {
    let n = chain.len();
    if n == 0 {
        return Vec::new();
    }
    let centre = mean(chain);
    let size = (2 * n).next_power_of_two();
    let mut re = vec![0.0; size];
    let mut im = vec![0.0; size];
    for (r, &v) in re.iter_mut().zip(chain) {
        *r = v - centre;
    }
    fft(&mut re, &mut im);
    for (r, i) in re.iter_mut().zip(im.iter_mut()) {
        *r = *r * *r + *i * *i;
        *i = 0.0;
    }
    // the power spectrum is real and even, so its inverse transform is its forward one / size
    fft(&mut re, &mut im);
    re.truncate(n);
    let scale = size as f64 * n as f64;
    re.iter().map(|&v| v / scale).collect()
}

/// The autocorrelations of one chain at every lag (ArviZ's `autocorr`): [`autocovariance`]
/// divided by the variance at lag 0 (NaN throughout for a constant chain).
pub fn autocorrelation(chain: &[f64]) -> Vec<f64> {
    let acov = autocovariance(chain);
    let Some(&var0) = acov.first() else { return acov };
    acov.iter().map(|&v| v / var0).collect()
}

/// In-place radix-2 decimation-in-time FFT `X_k = Σ_j x_j e^{−2πi jk/m}` of a power-of-two
/// length `m`, the twiddle factors each from one `sin_cos` (no recurrence, so errors stay at
/// `O(ε log m)`).
fn fft(re: &mut [f64], im: &mut [f64]) {
    let m = re.len();
    debug_assert!(m.is_power_of_two() && im.len() == m);
    let bits = m.trailing_zeros();
    if bits == 0 {
        return;
    }
    for i in 0..m {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let twiddles: Vec<(f64, f64)> =
        (0..m / 2).map(|k| (-2.0 * std::f64::consts::PI * k as f64 / m as f64).sin_cos()).collect();
    let mut len = 2;
    while len <= m {
        let step = m / len;
        for start in (0..m).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = twiddles[k * step];
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * c - im[b] * s;
                let ti = re[b] * s + im[b] * c;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len *= 2;
    }
}

/// The standard normal quantile function `Φ⁻¹(p)` by Wichura's (1988) algorithm AS 241
/// (`PPND16`, *Applied Statistics* 37(3), 477–484): rational approximations in three ranges,
/// accurate to about 1e-16 relative. `−∞` at 0, `+∞` at 1, NaN outside `[0, 1]`.
#[allow(clippy::excessive_precision)] // the coefficients as Wichura published them
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 8] = [
        3.387_132_872_796_366_608,
        1.331_416_678_917_843_774_5e2,
        1.971_590_950_306_551_442_7e3,
        1.373_169_376_550_946_112_5e4,
        4.592_195_393_154_987_145_7e4,
        6.726_577_092_700_870_085_3e4,
        3.343_057_558_358_812_810_5e4,
        2.509_080_928_730_122_672_7e3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.231_333_070_160_091_125_2e1,
        6.871_870_074_920_579_083e2,
        5.394_196_021_424_751_107_7e3,
        2.121_379_430_158_659_586_7e4,
        3.930_789_580_009_271_061e4,
        2.872_908_573_572_194_267_4e4,
        5.226_495_278_852_854_561e3,
    ];
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        2.417_807_251_774_506_117_7e-1,
        2.272_384_498_926_918_458_33e-2,
        7.745_450_142_783_414_076_4e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        6.897_673_349_851_000_045_5e-1,
        1.481_039_764_274_800_745_9e-1,
        1.519_866_656_361_645_719_66e-2,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        2.965_605_718_285_048_912_3e-1,
        2.653_218_952_657_612_309_3e-2,
        1.242_660_947_388_078_438_6e-3,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.998_322_065_558_879_376_9e-1,
        1.369_298_809_227_358_053_1e-1,
        1.487_536_129_085_061_485_25e-2,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    fn ratio(num: &[f64; 8], den: &[f64; 8], x: f64) -> f64 {
        let horner = |c: &[f64; 8]| c.iter().rev().fold(0.0, |acc, &k| acc * x + k);
        horner(num) / horner(den)
    }
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        return q * ratio(&A, &B, 0.180625 - q * q);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    if tail == 0.0 {
        return if q < 0.0 { f64::NEG_INFINITY } else { f64::INFINITY };
    }
    let r = (-tail.ln()).sqrt();
    let value = if r <= 5.0 { ratio(&C, &D, r - 1.6) } else { ratio(&E, &F, r - 5.0) };
    if q < 0.0 {
        -value
    } else {
        value
    }
}
