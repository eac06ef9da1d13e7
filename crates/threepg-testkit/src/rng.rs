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
