//! Draws from the prior of a [`ParameterSpace`] (the factors independent: uniform on their
//! range, or a normal truncated to it), for multi-start optimisation and samplers' starts.

use rand::RngExt;
use statrs::distribution::{ContinuousCDF, Normal};
use threepg_problem::{seed, ParameterSpace, Prior};

/// `n` prior draws in natural coordinates from random stream `stream` of `seed`. A truncated
/// normal is drawn by inversion of its distribution function restricted to the range.
pub fn draws(space: &ParameterSpace, n: usize, seed: u64, stream: u64) -> Vec<Vec<f64>> {
    let mut rng = seed::stream(seed, stream);
    let normal = Normal::standard();
    (0..n)
        .map(|_| {
            space
                .factors()
                .iter()
                .map(|f| {
                    let u: f64 = rng.random();
                    let x = match f.prior {
                        Prior::Uniform => f.lower + (f.upper - f.lower) * u,
                        Prior::TruncatedNormal { mean, sd } => {
                            let (a, b) = (normal.cdf((f.lower - mean) / sd), normal.cdf((f.upper - mean) / sd));
                            mean + sd * normal.inverse_cdf(a + (b - a) * u)
                        }
                    };
                    // strictly inside, so that the unbounded coordinate is finite
                    x.clamp(f.lower + 1e-12 * (f.upper - f.lower), f.upper - 1e-12 * (f.upper - f.lower))
                })
                .collect()
        })
        .collect()
}

/// `n` points drawn uniformly from the middle `spread` fraction of every range (`0 < spread
/// <= 1`; 1 is the whole box), in natural coordinates, from stream `stream` of `seed`: starts
/// for samplers that should begin away from the edges of the box, where a model may fail (as
/// nutpie starts in (−2, 2) on the unbounded scale).
pub fn around_centre(space: &ParameterSpace, n: usize, spread: f64, seed: u64, stream: u64) -> Vec<Vec<f64>> {
    let mut rng = seed::stream(seed, stream);
    (0..n)
        .map(|_| {
            space
                .factors()
                .iter()
                .map(|f| {
                    let u: f64 = rng.random();
                    f.lower + (f.upper - f.lower) * (0.5 + spread * (u - 0.5))
                })
                .collect()
        })
        .collect()
}
