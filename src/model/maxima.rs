//! The running maxima, an observer of the motion: after every accepted step (an RK4 substep of
//! Co-Simulation, a completed integrator step of Model Exchange) the integrator raises
//! `F_c_max`, `theta_max` and `alpha_max` in the state (see [`super::layout`]) to their values
//! at the step's end. They are sampled at steps, not integrated: their derivative is zero.

use super::chain::Chain;
use super::layout::Layout;

/// Raises the running maxima in `x` (`F_c_max`, `theta_max`, `alpha_max`) to the values at the
/// state `x` itself; O(N). `theta_k = Δp_k/l`, `alpha_i = Δ²p_i/l` (Eq. 7, 9): the largest
/// differences are found first and scaled once (rounding is monotone, so this is the largest of
/// the scaled values exactly).
#[inline]
pub fn update(chain: &Chain, x: &mut [f64]) {
    if chain.is_exact() {
        return super::exact::update_maxima(chain, x);
    }
    // a copy compiled for each small N, as in Chain::derivative
    match chain.links() {
        2 => update_n(chain, 2, x),
        3 => update_n(chain, 3, x),
        4 => update_n(chain, 4, x),
        5 => update_n(chain, 5, x),
        6 => update_n(chain, 6, x),
        7 => update_n(chain, 7, x),
        8 => update_n(chain, 8, x),
        n => update_n(chain, n, x),
    }
}

/// [`update`] compiled for `N` links (`N = 0`: any number), for an integrator that picks `N`
/// once per interval ([`super::rhs::SizedChain`]). `N` must be 0 or the chain's `N`.
#[inline(always)]
pub(crate) fn update_for<const N: usize>(chain: &Chain, x: &mut [f64]) {
    debug_assert!(N == 0 || N == chain.links());
    if chain.is_exact() {
        return super::exact::update_maxima(chain, x);
    }
    update_n(chain, if N == 0 { chain.links() } else { N }, x)
}

/// [`update`] for `n = N` given by the caller.
#[inline(always)]
fn update_n(chain: &Chain, n: usize, x: &mut [f64]) {
    const LANES: usize = 4;
    let lay = Layout { n };
    let p = &x[..=n];
    // Four independent running maxima (lanes) rather than one: a single accumulator is a
    // loop-carried dependency (one `maxsd` latency per link); four lanes break it and let
    // LLVM pair them into `maxpd`. Max is exact and order-independent for the finite
    // states this is called on, so the result is the same bits. `if d > m { m = d }` is
    // `f64::max` without its NaN handling (a plain maxsd), and a NaN would keep the old
    // maximum either way.
    let (mut d_max, mut d2_max) = ([(p[1] - p[0]).abs(); LANES], [0.0f64; LANES]);
    let mut k = 2;
    while k + LANES <= n + 1 {
        for j in 0..LANES {
            let kk = k + j;
            let d = (p[kk] - p[kk - 1]).abs();
            // alpha_{k−1}·l as the stencil of Eq. 7 computes it
            let d2 = (p[kk] - 2.0 * p[kk - 1] + p[kk - 2]).abs();
            if d > d_max[j] {
                d_max[j] = d;
            }
            if d2 > d2_max[j] {
                d2_max[j] = d2;
            }
        }
        k += LANES;
    }
    for kk in k..=n {
        let d = (p[kk] - p[kk - 1]).abs();
        let d2 = (p[kk] - 2.0 * p[kk - 1] + p[kk - 2]).abs();
        if d > d_max[0] {
            d_max[0] = d;
        }
        if d2 > d2_max[0] {
            d2_max[0] = d2;
        }
    }
    let lanes_max = |m: [f64; LANES]| m.into_iter().fold(m[0], |a, b| if b > a { b } else { a });
    let (d_max, d2_max) = (lanes_max(d_max), lanes_max(d2_max));
    if let Some(c) = chain.contact() {
        let f_c = c.force(p[n], x[lay.y_h()]);
        x[lay.f_c_max()] = x[lay.f_c_max()].max(f_c);
    }
    let inv_l = chain.inv_l();
    x[lay.theta_max()] = x[lay.theta_max()].max(d_max * inv_l);
    x[lay.alpha_max()] = x[lay.alpha_max()].max(d2_max * inv_l);
}
