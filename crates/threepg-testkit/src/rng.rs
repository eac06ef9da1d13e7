//! The seeded random number generator of the tests: ChaCha8 from an explicit `u64` seed, with
//! one independent stream per index (a chain, a worker, a test case).

use rand::SeedableRng;
pub use rand_chacha::ChaCha8Rng;

/// Stream `stream` of the generator seeded with `seed`; the same `(seed, stream)` gives the same
/// numbers on every machine and thread.
pub fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// A number in [0, 1) that is a function of `seed` alone (splitmix64): the perturbation of run
/// `i` of a batch as a formula of `i`, in closures that cannot carry a generator's state.
pub fn unit(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}
