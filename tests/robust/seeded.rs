//! A proptest runner with a fixed seed, for the fuzzers that also assert coverage.
//!
//! With proptest's default (a fresh OS-random seed every run) a run of 100 000 sequences now
//! and then missed a rare (function, state) pair and failed the coverage check: a red CI from
//! chance, not from a bug. A fixed seed makes every run the same run; `ROBUST_FUZZ_SEED` (any
//! u64) explores others, and the seed is printed so that a failure can be replayed.

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// The seed the fuzzers use unless `ROBUST_FUZZ_SEED` names another.
pub const DEFAULT_SEED: u64 = 0x557c_0b07;

/// The seed in use: `ROBUST_FUZZ_SEED` or [`DEFAULT_SEED`].
pub fn seed() -> u64 {
    match std::env::var("ROBUST_FUZZ_SEED") {
        Ok(s) => s
            .parse()
            .unwrap_or_else(|_| panic!("ROBUST_FUZZ_SEED={s:?} is not a decimal u64")),
        Err(_) => DEFAULT_SEED,
    }
}

/// A runner for `config` drawing from ChaCha seeded with [`seed`].
pub fn runner(config: Config) -> TestRunner {
    let mut key = [0u8; 32];
    for (k, chunk) in key.chunks_exact_mut(8).enumerate() {
        chunk.copy_from_slice(
            &(seed() ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)).to_le_bytes(),
        );
    }
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key))
}
