//! Helpers shared by the `tests/model_*.rs` integration tests: a small deterministic PRNG and
//! state constructors. No extra crate: the tests must be reproducible bit for bit.
#![allow(dead_code)]

use sstruct::model::chain::Chain;
use sstruct::model::dense::{nodes_from_q, q_from_nodes};

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit state, full period, good enough to scatter test
/// states; deterministic so a failure is reproducible.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// Next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `+1` or `−1` with equal probability.
    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 {
            1.0
        } else {
            -1.0
        }
    }
}

/// Coordinates `q = (y_l, theta_1, alpha_1 …)` of state `x` (m, rad).
pub fn q_of(chain: &Chain, x: &[f64]) -> Vec<f64> {
    q_from_nodes(&x[..=chain.links()], chain.l())
}

/// Coordinate rates `q̇` of state `x` (m/s, rad/s).
pub fn q_dot_of(chain: &Chain, x: &[f64]) -> Vec<f64> {
    let lay = chain.layout();
    q_from_nodes(&x[lay.v()..lay.v() + chain.links() + 1], chain.l())
}

/// A full state vector for `chain` from coordinates `q`, rates `q_dot` and the drop mass
/// `(y_m, v_m)`; the energy accumulators start at zero.
pub fn state_from_q(chain: &Chain, q: &[f64], q_dot: &[f64], y_m: f64, v_m: f64) -> Vec<f64> {
    let lay = chain.layout();
    let n = chain.links();
    let mut x = vec![0.0; lay.dim()];
    x[..=n].copy_from_slice(&nodes_from_q(q, chain.l()));
    x[lay.v()..lay.v() + n + 1].copy_from_slice(&nodes_from_q(q_dot, chain.l()));
    x[lay.y_m()] = y_m;
    x[lay.v_m()] = v_m;
    x
}

/// Euclidean norm.
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Largest absolute difference of two equally long slices.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}
