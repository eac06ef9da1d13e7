//! Explicit seeds: every random stream of a method comes from a `u64` seed chosen by the user
//! (0 is a seed like any other, never "none") and a stream index (a chain, a worker, a
//! trajectory), so that results do not depend on thread count or scheduling.

use rand::SeedableRng;
pub use rand_chacha::ChaCha8Rng;

/// The random stream `stream` of `seed`: ChaCha8 keyed by the seed, on its own ChaCha stream
/// (2⁶⁴ independent streams of 2⁶⁸ bytes each).
pub fn stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}
