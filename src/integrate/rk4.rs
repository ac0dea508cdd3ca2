//! The classic 4-stage Runge–Kutta method (the paper's scheme, Section 3.1), fixed step, its
//! workspace allocated once.

use crate::model::rhs::OdeSystem;

/// Workspace of the classic 4-stage Runge–Kutta method; allocated once, reused every step.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k: Vec<f64>,
    acc: Vec<f64>,
    stage: Vec<f64>,
    next: Vec<f64>,
}

impl Rk4 {
    /// Workspace for states of length `dim`.
    pub fn new(dim: usize) -> Rk4 {
        Rk4 {
            k: vec![0.0; dim],
            acc: vec![0.0; dim],
            stage: vec![0.0; dim],
            next: vec![0.0; dim],
        }
    }

    /// One RK4 step of size `h` (s). The new state replaces `x` only if every entry is finite;
    /// otherwise `x` is left as it was and `false` is returned.
    #[inline]
    pub fn step<S: OdeSystem>(&mut self, sys: &S, x: &mut Vec<f64>, h: f64) -> bool {
        // the system's length, a constant for a compile-time N (SizedChain)
        let d = sys.dim();
        assert_eq!(
            x.len(),
            d,
            "state length differs from the system's dimension"
        );
        let (k, acc, stage, next) = (
            &mut self.k[..d],
            &mut self.acc[..d],
            &mut self.stage[..d],
            &mut self.next[..d],
        );
        let half = 0.5 * h;
        sys.derivative(x, acc); // k1, written straight into the weighted sum
        stage_first(stage, x, acc, half);
        sys.derivative(stage, k); // k2
        stage_next(acc, stage, x, k, half);
        sys.derivative(stage, k); // k3
        stage_next(acc, stage, x, k, h);
        sys.derivative(stage, k); // k4
        let bad = combine(next, x, acc, k, h / 6.0);
        if !bad {
            std::mem::swap(x, &mut self.next);
            true
        } else {
            false
        }
    }

    /// The state before the last successful [`Rk4::step`], which keeps it (its buffer is swapped
    /// with the new state's).
    pub fn previous(&self) -> &[f64] {
        &self.next
    }
}

// The stage updates take their vectors as arguments, not as fields of `Rk4`: only then does
// LLVM know that they do not overlap, and vectorise the loops. Same arithmetic either way.

/// After `k1`: `stage = x + c k1`.
#[inline]
fn stage_first(stage: &mut [f64], x: &[f64], k: &[f64], c: f64) {
    let d = x.len();
    let (stage, k) = (&mut stage[..d], &k[..d]);
    for i in 0..d {
        stage[i] = x[i] + c * k[i];
    }
}

/// After `k2`, `k3`: `acc += 2 k`, `stage = x + c k`.
#[inline]
fn stage_next(acc: &mut [f64], stage: &mut [f64], x: &[f64], k: &[f64], c: f64) {
    let d = x.len();
    let (acc, stage, k) = (&mut acc[..d], &mut stage[..d], &k[..d]);
    for i in 0..d {
        acc[i] += 2.0 * k[i];
        stage[i] = x[i] + c * k[i];
    }
}

/// After `k4`: `next = x + sixth (acc + k4)`; returns whether an entry is not finite (an OR of
/// flags, an integer reduction that vectorises, unlike a float sum).
#[inline]
fn combine(next: &mut [f64], x: &[f64], acc: &[f64], k: &[f64], sixth: f64) -> bool {
    let d = x.len();
    let (next, acc, k) = (&mut next[..d], &acc[..d], &k[..d]);
    let mut bad = false;
    for i in 0..d {
        let v = x[i] + sixth * (acc[i] + k[i]);
        next[i] = v;
        bad |= !v.is_finite();
    }
    bad
}
