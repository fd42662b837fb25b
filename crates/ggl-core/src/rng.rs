//! Seeded, portable random numbers: the same seed gives the same stream on every machine.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random number generator of ggl (ChaCha8: fast, and portable across platforms).
pub type GglRng = ChaCha8Rng;

/// A generator seeded with `seed`.
pub fn seeded(seed: u64) -> GglRng {
    GglRng::seed_from_u64(seed)
}

/// A seed for a sub-task, derived from a base seed and a label (a file name, an index), so
/// that each sub-task's stream does not depend on the order in which tasks run.
pub fn derive_seed(base: u64, label: &str) -> u64 {
    // FNV-1a over the label, mixed with the base seed by splitmix64.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    let mut x = base ^ h.rotate_left(17);
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}
