//! Bootstrap confidence intervals, random streams and the sums they are built on.
//!
//! Confidence intervals are SALib's: the estimator is recomputed on `num_resamples` resamples
//! (drawn with replacement) of the trajectories (Morris), base rows (Sobol) or points (DGSM), and
//! the half-width of the interval is `z_{(1+c)/2} · sd(resampled estimates)` (sample standard
//! deviation, `ddof = 1`), a normal-approximation interval around the point estimate.
//!
//! Every random draw comes from its own ChaCha20 stream: the generator seeded with the `u64` seed
//! (`seed_from_u64`) on a stream number fixed per purpose (Morris trajectories, Morris bootstrap,
//! Sobol scrambling, Sobol bootstrap, DGSM points, DGSM bootstrap), so that a design and the
//! bootstrap of its analysis never share random numbers and no result depends on the order or
//! the threads in which anything else ran.

use crate::Error;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha20Rng;
use statrs::distribution::{ContinuousCDF, Normal};

/// Options of a bootstrap: SALib's `num_resamples`, `conf_level` and `seed`. The default of 1000
/// resamples is that of SALib's command line (its Python functions default to 100).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BootstrapOptions {
    /// Number of resamples (at least 2; default 1000).
    pub num_resamples: usize,
    /// Confidence level in (0, 1) (default 0.95).
    pub conf_level: f64,
    /// Seed of the resampling stream.
    pub seed: u64,
}

impl Default for BootstrapOptions {
    fn default() -> Self {
        Self { num_resamples: 1000, conf_level: 0.95, seed: 0 }
    }
}

/// What a random stream is used for; each purpose has its own ChaCha stream number.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Purpose {
    MorrisTrajectories = 1,
    MorrisBootstrap = 2,
    SobolScramble = 3,
    SobolBootstrap = 4,
    DgsmPoints = 5,
    DgsmBootstrap = 6,
}

/// The ChaCha20 stream of `seed` for `purpose`.
pub(crate) fn stream(seed: u64, purpose: Purpose) -> ChaCha20Rng {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    rng.set_stream(purpose as u64);
    rng
}

/// Resample indices: `count` resamples of `n` indices in `0..n`, drawn with replacement.
pub(crate) struct Resamples {
    n: usize,
    indices: Vec<usize>,
    z: f64,
}

impl Resamples {
    /// Draws the resamples of `n` units for `options` from the stream of `purpose`.
    pub(crate) fn draw(n: usize, options: &BootstrapOptions, purpose: Purpose) -> Result<Self, Error> {
        if options.num_resamples < 2 {
            return Err(Error::TooSmall {
                what: "number of bootstrap resamples",
                min: 2,
                value: options.num_resamples,
            });
        }
        let c = options.conf_level;
        if !(c > 0.0 && c < 1.0) {
            return Err(Error::InvalidConfLevel(c));
        }
        let z = Normal::standard().inverse_cdf(0.5 + c / 2.0);
        let mut rng = stream(options.seed, purpose);
        let indices = (0..options.num_resamples * n).map(|_| rng.random_range(0..n)).collect();
        Ok(Self { n, indices, z })
    }

    /// The resamples, each `n` indices.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &[usize]> {
        self.indices.chunks_exact(self.n)
    }

    /// The half-width `z · sd(estimates)` of the confidence interval from the estimates on the
    /// resamples.
    pub(crate) fn half_width(&self, estimates: &[f64]) -> f64 {
        self.z * sd_sample(estimates)
    }
}

/// `Σ a` in the order of NumPy's pairwise summation (`np.sum`/`np.mean` on a one-dimensional
/// array): blocks of up to 128 values summed in eight interleaved accumulators, larger arrays
/// split in halves (multiples of 8). Using NumPy's order makes estimates that cancel to nearly
/// zero agree with SALib's to the last digits, not only to rounding noise.
pub fn sum_pairwise(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        a.iter().fold(0.0, |s, &x| s + x)
    } else if n <= 128 {
        let mut r = [0.0; 8];
        r.copy_from_slice(&a[..8]);
        let blocks = n - n % 8;
        for chunk in a[8..blocks].chunks_exact(8) {
            for (acc, &x) in r.iter_mut().zip(chunk) {
                *acc += x;
            }
        }
        let head = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        a[blocks..].iter().fold(head, |s, &x| s + x)
    } else {
        let half = n / 2;
        let half = half - half % 8;
        sum_pairwise(&a[..half]) + sum_pairwise(&a[half..])
    }
}

/// Mean with NumPy's pairwise summation.
pub(crate) fn mean_pairwise(a: &[f64]) -> f64 {
    sum_pairwise(a) / a.len() as f64
}

/// Population variance (`np.var`, `ddof = 0`) with NumPy's pairwise summation.
pub(crate) fn var_pairwise(a: &[f64]) -> f64 {
    let m = mean_pairwise(a);
    let sq: Vec<f64> = a.iter().map(|&x| (x - m) * (x - m)).collect();
    sum_pairwise(&sq) / a.len() as f64
}

/// Sample standard deviation (`ddof = 1`) of the bootstrap estimates, with NumPy's pairwise
/// summation.
fn sd_sample(a: &[f64]) -> f64 {
    let m = mean_pairwise(a);
    let sq: Vec<f64> = a.iter().map(|&x| (x - m) * (x - m)).collect();
    (sum_pairwise(&sq) / (a.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_sum_is_exact_on_integers_and_splits_large_arrays() {
        for n in [0usize, 1, 7, 8, 9, 127, 128, 129, 1000, 4097] {
            let a: Vec<f64> = (1..=n).map(|i| i as f64).collect();
            assert_eq!(sum_pairwise(&a), (n * (n + 1) / 2) as f64, "n = {n}");
        }
        // An order-sensitive case: summed left to right, 1e16 + 1 + 1 rounds back to 1e16 twice;
        // NumPy's order adds the two ones in lane 1 first (a[1] + a[9]) and keeps them.
        let mut a = vec![0.0; 16];
        a[0] = 1e16;
        a[1] = 1.0;
        a[9] = 1.0;
        assert_eq!(sum_pairwise(&a), 1e16 + 2.0);
        assert_ne!(a.iter().sum::<f64>(), 1e16 + 2.0);
    }

    #[test]
    fn z_of_95_percent() {
        let r = Resamples::draw(3, &BootstrapOptions::default(), Purpose::MorrisBootstrap).unwrap();
        assert!((r.z - 1.959963984540054).abs() < 1e-12);
        assert_eq!(r.iter().count(), 1000);
        assert!(r.iter().flatten().all(|&i| i < 3));
        assert!(matches!(
            Resamples::draw(3, &BootstrapOptions { conf_level: 1.0, ..Default::default() }, Purpose::MorrisBootstrap),
            Err(Error::InvalidConfLevel(_))
        ));
    }
}
