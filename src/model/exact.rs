//! The geometrically exact chain (issue 17, `kinematics = exact`): the same links, joints and
//! laws as the paper's model, with exact planar kinematics, and its equations of motion in O(N)
//! by a tip-to-clamp recursion (the articulated-body algorithm, reduced to a planar chain of
//! pins).
//!
//! **Coordinates.** The state keeps the small-angle layout ([`super::layout`]): its position
//! slots `x[0..=N]` hold `q = (y_l, theta_1 … theta_N)` — the clamp node's height on its spring
//! (m) and the **absolute** link angles (rad, counter-clockwise from +x) — and its velocity slots
//! their rates `(ẏ_l, omega_1 … omega_N)`. Angles are a global chart (node heights would
//! degenerate where a link turns vertical), and the clamp springs act on two of them directly.
//! Node `k` sits at `x_k = l Σ_{j≤k} cos theta_j`, `y_k = y_l + l Σ_{j≤k} sin theta_j`; link `k`'s
//! barycentre halfway along it; joint `i` bends by `alpha_i = theta_{i+1} − theta_i`.
//!
//! **The recursion.** Link `k` (mass `m`, inertia `J` about its barycentre) is pushed at its
//! proximal node by the force `F_k` of link `k−1` (of the clamp's slider for `k = 1`) and pulls
//! on link `k+1` with `F_{k+1}`. With `e_k = (cos, sin)`, `u_k = (−sin, cos)` and `a_{k−1}` the
//! acceleration of node `k−1`, Newton–Euler for link `k` is
//!
//! ```text
//! m a_G = F_k − F_{k+1} + w,  w = (0, −m g)
//! J θ̈_k = −(l/2) u_kᵀ (F_k + F_{k+1}) + τ_k
//! a_G = a_{k−1} + (l/2)(θ̈_k u_k − ω_k² e_k),  a_k = a_{k−1} + l (θ̈_k u_k − ω_k² e_k)
//! ```
//!
//! Going from the tip (`F_{N+1} = (0, T_tip)`, the tip's downward loads) to the clamp, the force a
//! link needs is affine in its proximal node's acceleration, `F_k = A_k a_{k−1} + b_k`, with the
//! 2×2 articulated mass `A_k` and the bias `b_k`:
//!
//! ```text
//! P = (m l/2) I + l A_{k+1},  D_k = J + m l²/4 + l² uᵀ A_{k+1} u
//! θ̈_k = g_k − h_kᵀ a_{k−1},  h_k = P u / D_k,
//! g_k = (τ_k − (l/2)(uᵀ(2 b_{k+1} − w) − 2 l ω² uᵀ A_{k+1} e)) / D_k
//! A_k = m I + A_{k+1} − (P u)(P u)ᵀ / D_k,  b_k = (P u) g_k − ω² P e + b_{k+1} − w
//! ```
//!
//! The clamp's slider is massless and holds `x` rigidly: `a_0 = (0, ÿ_l)` and its spring balances
//! `F_1`'s vertical part, `ÿ_l = (F_s − b_1,y)/A_1,yy`, `F_s = −k_gnd_l (y_l − y_base)`; then
//! the accelerations follow from the clamp to the tip. Six numbers per link are kept between
//! the passes; one evaluation costs one `sincos` ([`super::sincos`], SIMD pairs) and one
//! joint law per link and allocates nothing (a stack buffer for `N ≤ 8`, else a buffer per
//! thread, grown once).
//!
//! **Passes.** The links' directions first, two at a time ([`super::sincos`]), which also give
//! the tip's height and so its loads; then one pass from the tip to the clamp in which each
//! link's proximal joint moment is computed a pair of links ahead of the recursion
//! (`proximal_moments`), so that its work fills the recursion's idle issue slots; then the
//! pass from the clamp to the tip.
//!
//! **Cost** (`cargo bench --bench exact`, one interleaved run): ≈ 2.3× the small-angle RK4 step
//! at N = 6 and 2.9× at N = 600 (derivative ≈ 163 ns and 15–16 µs, ≈ 25 ns per link). Earlier
//! versions: 2.6× and 3.0× with the directions inside the pass from the tip (the tip's load
//! then carried as `b⁰ + T beta`, a pair of extra recursions); 2.95× and 3.16× with libm's
//! `sincos`; 3.4× and 4.15× before the passes were written for latency. Measured on their own (a
//! micro-benchmark of the recursion at N = 600): the tip-to-clamp recursion ≈ 35 cycles per
//! link, the clamp-to-tip pass ≈ 12 (both chains of dependent operations: each `D_k`, a
//! division, waits on `A_{k+1}`; each `a_k` on `a_{k−1}`), the directions and joint laws the
//! rest (≈ 30 cycles per link); fused, these add up rather than overlap: the loop is bound by
//! its operation count and by its chain together (fewer operations at the price of a longer
//! chain measured slower). Tried and not kept: blocks of eight links ahead (slower), a copy
//! compiled per small `N` (5 % at N = 6, but 60 kB more FMU, past its 1.5 MB budget). The small-angle chain's constant mass matrix has no such chain at run time.
//! Against Pinocchio's `aba` through its Python binding: ≈ 0.07–0.08× its time per evaluation.
//!
//! **Generalized torques** `τ_k = S_k − S_{k−1}` with the joint moments
//! `S_i = M_i(alpha_i) + stop_i(alpha_i) + c0 alpha_dot_i` (Eq. 1, end stops, damping; `S_0 = S_N
//! = 0`), plus `−k_gnd_r (theta_1 − theta_base)` on link 1 and `−M_r` on link N (Eq. 15, 12).
//!
//! **Loads at the tip act along y** (a modelling choice): `T_r`, the impactor's cable and the
//! body region push on the tip node along −y whatever the tip's horizontal position — the
//! cable hangs vertically under gravity and the body approaches along −y, so a tip displaced
//! horizontally by a few centimetres changes their lines of action by its angle over the cable
//! (0.3 m), which is not modelled; their elongations read the exact tip height.
//!
//! **Fold-back.** The chain is refused where a link turns beyond the vertical, `|theta_k| ≥
//! pi/2` relative to the clamp ([`FOLD_BACK`]): there the S-structure is folded onto itself.

use super::cable::CableRegime;
use super::chain::{Chain, Energies, Layout, Loads, Regimes};
use super::scalar::{Dual, Scalar};
use super::sincos::{sincos, sincos2};
use super::stops::StopRegime;
use std::cell::RefCell;

/// The largest link angle `|theta_k|` (rad) of the exact model: a link beyond the vertical folds
/// the S-structure back on itself; a state reaching it is refused. The FMU's `theta_valid` in
/// `exact`.
pub const FOLD_BACK: f64 = std::f64::consts::FRAC_PI_2;

/// Numbers kept per link between the passes: `sin`, `cos`, `h_x`, `h_y`, `g`, and the moment
/// `S_{k−1}` of the joint it hangs from.
const PER_LINK: usize = 6;
/// The largest `N` whose work buffer lives on the stack.
const STACK_N: usize = 8;

thread_local! {
    static WORK_F64: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
    static WORK_DUAL: RefCell<Vec<Dual>> = const { RefCell::new(Vec::new()) };
}

/// The inputs of [`Loads`] as scalars (a direction of them for the Jacobian).
#[derive(Clone, Copy, Debug)]
pub struct Inputs<S> {
    /// `T_r` (N, positive down).
    pub t_r: S,
    /// `M_r` (N m, positive clockwise).
    pub m_r: S,
    /// The clamp springs' anchor height `y_base` (m).
    pub y_base: S,
    /// The anchor's angle `theta_base` (rad).
    pub theta_base: S,
}

impl Inputs<f64> {
    /// The held loads.
    pub fn of(l: Loads) -> Inputs<f64> {
        Inputs {
            t_r: l.t_r,
            m_r: l.m_r,
            y_base: l.y_base,
            theta_base: l.theta_base,
        }
    }
}

/// The tip height `y_tip = y_l + l Σ sin theta_k` (m) at generalized coordinates `q`.
#[inline]
pub fn tip_height(l: f64, q: &[f64]) -> f64 {
    let n = q.len() - 1;
    let s: f64 = q[1..=n].iter().map(|&t| sincos(t).0).sum();
    q[0] + l * s
}

/// The tip's vertical velocity `ẏ_l + l Σ cos theta_k omega_k` (m/s).
#[inline]
pub fn tip_velocity(l: f64, q: &[f64], w: &[f64]) -> f64 {
    let n = q.len() - 1;
    let s: f64 = (1..=n).map(|k| sincos(q[k]).1 * w[k]).sum();
    w[0] + l * s
}

/// The tip's vertical acceleration `ÿ_l + l Σ (cos theta_k θ̈_k − sin theta_k omega_k²)` (m/s²)
/// at coordinates `q`, rates `w` and their derivatives `wd`.
pub fn tip_acceleration(l: f64, q: &[f64], w: &[f64], wd: &[f64]) -> f64 {
    let n = q.len() - 1;
    let s: f64 = (1..=n)
        .map(|k| {
            let (sn, cs) = sincos(q[k]);
            cs * wd[k] - sn * w[k] * w[k]
        })
        .sum();
    wd[0] + l * s
}

/// `ẋ` of the exact chain at `x` under `loads` (the laws' sign tests when `regimes` is `None`,
/// else frozen), into `dx`; see the module's equations.
pub fn derivative(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: Option<&Regimes>,
    dx: &mut [f64],
) {
    let n = chain.links();
    // the robot carries the clamp springs' anchor (issue 18): y_base + y_R
    let u = Inputs::of(chain.anchored(x, loads));
    if n <= STACK_N {
        let mut work = [0.0; PER_LINK * STACK_N];
        derivative_generic(chain, x, u, regimes, dx, &mut work);
    } else {
        WORK_F64.with(|w| {
            let mut w = w.borrow_mut();
            if w.len() < PER_LINK * n {
                w.resize(PER_LINK * n, 0.0);
            }
            derivative_generic(chain, x, u, regimes, dx, &mut w);
        })
    }
    let lay = Layout { n };
    chain.robot_rates(x, loads, regimes, &mut dx[lay.y_r()..lay.dim()]);
}

/// The scalar operations of the recursion that differ between `f64` and [`Dual`]: two links'
/// directions and two joints' moments at a time (SIMD pairs for `f64`).
trait Lanes: Scalar {
    /// `(sin, cos)` of two angles (rad), lane by lane.
    fn sin_cos2(a: [Self; 2]) -> ([Self; 2], [Self; 2]);

    /// The joint moments `S_j = M_j + stop_j + c0 alpha_dot_j` (N m) of the `count ≤ BLOCK`
    /// joints `i0 + 1 …` (1-based; joint `j` bends links `j`, `j + 1`) in lanes `0 … count`,
    /// and their dampers' power `c0 Σ alpha_dot_j²` (W).
    fn joint_moments(
        chain: &Chain,
        q: &[Self],
        w: &[Self],
        regimes: Option<&Regimes>,
        i0: usize,
        count: usize,
    ) -> ([Self; BLOCK], Self);
}

/// The regime of joint `i`'s stop: frozen, or its sign test at `alpha`.
#[inline(always)]
fn stop_regime(chain: &Chain, regimes: Option<&Regimes>, i: usize, alpha: f64) -> StopRegime {
    match regimes {
        Some(r) => r.stops[i],
        None => chain.stops().regime(i, alpha),
    }
}

impl Lanes for f64 {
    #[inline(always)]
    fn sin_cos2(a: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        sincos2(a)
    }

    #[inline(always)]
    fn joint_moments(
        chain: &Chain,
        q: &[f64],
        w: &[f64],
        regimes: Option<&Regimes>,
        i0: usize,
        count: usize,
    ) -> ([f64; BLOCK], f64) {
        let (stops, c0) = (chain.stops(), chain.c0());
        let mut alpha = [0.0; BLOCK];
        for j in 0..count {
            alpha[j] = q[i0 + j + 2] - q[i0 + j + 1];
        }
        let m = chain.joints().torques::<BLOCK>(i0, count, &alpha);
        let (mut out, mut power) = ([0.0; BLOCK], 0.0);
        for j in 0..count {
            let i = i0 + j;
            let alpha_dot = w[i + 2] - w[i + 1];
            let damping = c0 * alpha_dot;
            power += damping * alpha_dot;
            out[j] = m[j] + damping;
            if stops.any() {
                out[j] += stops.torque_in(stop_regime(chain, regimes, i, alpha[j]), i, alpha[j]);
            }
        }
        (out, power)
    }
}

impl Lanes for Dual {
    #[inline(always)]
    fn sin_cos2(a: [Dual; 2]) -> ([Dual; 2], [Dual; 2]) {
        let (s0, c0) = a[0].sin_cos();
        let (s1, c1) = a[1].sin_cos();
        ([s0, s1], [c0, c1])
    }

    fn joint_moments(
        chain: &Chain,
        q: &[Dual],
        w: &[Dual],
        regimes: Option<&Regimes>,
        i0: usize,
        count: usize,
    ) -> ([Dual; BLOCK], Dual) {
        let (stops, c0) = (chain.stops(), Dual::c(chain.c0()));
        let (mut out, mut power) = ([Dual::c(0.0); BLOCK], Dual::c(0.0));
        for (j, o) in out.iter_mut().enumerate().take(count) {
            let i = i0 + j;
            let alpha = q[i + 2] - q[i + 1];
            let alpha_dot = w[i + 2] - w[i + 1];
            let law = chain.joint(i);
            let mut s = alpha.apply(law.torque(alpha.v), law.stiffness(alpha.v));
            if stops.any() {
                let r = stop_regime(chain, regimes, i, alpha.v);
                let slope = match r {
                    StopRegime::Free => 0.0,
                    _ => stops.stiffness(i, f64::INFINITY),
                };
                s = s + alpha.apply(stops.torque_in(r, i, alpha.v), slope);
            }
            let damping = c0 * alpha_dot;
            power = power + damping * alpha_dot;
            *o = s + damping;
        }
        (out, power)
    }
}

/// Links per block of `proximal_moments`: a SIMD pair of joint laws (blocks of eight, their
/// arctangents as four pairs, measured slower: the recursion then waits longer for its first
/// block).
const BLOCK: usize = 2;

/// The moments of the joints links `lo … hi` hang from (`hi − lo < BLOCK`; joint `k − 1` for
/// link `k`, and for link 1 the clamp's spring, `S_0 = −tau_gnd`) into their last slot of
/// `work`; returns their dampers' power (W).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn proximal_moments<S: Lanes>(
    chain: &Chain,
    q: &[S],
    w: &[S],
    regimes: Option<&Regimes>,
    tau_gnd: S,
    lo: usize,
    hi: usize,
    work: &mut [S],
) -> S {
    let mut power = S::c(0.0);
    // joints lo − 1 … hi − 1 (1-based), those that exist: 0-based from i0
    let first = lo.max(2);
    if first <= hi {
        let i0 = first - 2;
        let (m, p) = S::joint_moments(chain, q, w, regimes, i0, hi + 1 - first);
        for (j, mj) in m.iter().enumerate().take(hi + 1 - first) {
            work[PER_LINK * (first + j - 1) + 5] = *mj;
        }
        power = p;
    }
    if lo == 1 {
        work[5] = -tau_gnd;
    }
    power
}

/// The tip-to-clamp recursion's running values at node `k − 1`: the articulated mass `A_k`
/// (kg, symmetric 2×2) and the bias `b_k` (N).
struct Articulated<S> {
    axx: S,
    axy: S,
    ayy: S,
    bx: S,
    by: S,
}

/// The constants of a link: `l`, `m`, `(m l/2)`, `J + m l²/4` and the weight `−m g`.
#[derive(Clone, Copy)]
struct Link {
    l: f64,
    m: f64,
    ml2: f64,
    d0: f64,
    wy: f64,
}

impl<S: Scalar> Articulated<S> {
    /// From link `k` (direction `(s, co)`, rate `om`, generalized torque `tau`) to node
    /// `k − 1`: `A_k`, `b_k`, and into `out` the link's `h_k` and `g_k`.
    ///
    /// The pass's critical path runs through `A` alone: each term is written with as few
    /// dependent operations on `A` as the algebra allows, the direction's own products off it.
    /// `u = (−s, c)`, `e = (c, s)`.
    #[inline(always)]
    fn link(&mut self, k: &Link, s: S, co: S, om: S, tau: S, out: &mut [S]) {
        let c = S::c;
        let Articulated {
            axx,
            axy,
            ayy,
            bx,
            by,
        } = *self;
        let l = k.l;
        let om2 = om * om;
        let (ls, lc) = (c(l) * s, c(l) * co);
        let (l2ss, l2cc, l2sc2) = (ls * ls, lc * lc, c(2.0) * ls * lc);
        // P u with P = (m l/2) I + l A
        let pux = (axy * lc - axx * ls) - c(k.ml2) * s;
        let puy = (ayy * lc - axy * ls) + c(k.ml2) * co;
        // D_k = J + m l²/4 + l² uᵀA u, uᵀA u = axx s² − 2 axy s c + ayy c²
        let d = (c(k.d0) + axx * l2ss) + (ayy * l2cc - axy * l2sc2);
        // uᵀA e and P e
        let uae = (axy * co - axx * s) * co + (ayy * co - axy * s) * s;
        let pex = (axx * lc + axy * ls) + c(k.ml2) * co;
        let pey = (axy * lc + ayy * ls) + c(k.ml2) * s;
        // g_k D_k = τ − (l/2)(uᵀ(2 b − w) − 2 l ω² uᵀA e), uᵀ(2 b − w) = −2 s bx + 2 c by − c wy
        let g_num = (tau + c(0.5 * l * k.wy) * co + c(l * l) * om2 * uae) + (ls * bx - lc * by);
        // one division per link (its latency is on the critical path; the products it
        // scales are ready before it is)
        let inv_d = c(1.0) / d;
        let (qxx, qxy, qyy) = (pux * pux, pux * puy, puy * puy);
        let g0 = g_num * inv_d;
        out[2] = pux * inv_d;
        out[3] = puy * inv_d;
        out[4] = g0;
        // A_k = m I + A_{k+1} − (P u)(P u)ᵀ / D_k,  b_k = (P u) g_k − ω² P e + b_{k+1} − w
        self.axx = (c(k.m) + axx) - qxx * inv_d;
        self.axy = axy - qxy * inv_d;
        self.ayy = (c(k.m) + ayy) - qyy * inv_d;
        self.bx = (bx - om2 * pex) + pux * g0;
        self.by = (by - (om2 * pey + c(k.wy))) + puy * g0;
    }
}

/// The exact right-hand side over any [`Scalar`]: `x`, the inputs `u`, the regimes (frozen, or
/// the sign tests at the values), `dx` written whole; `work` holds `PER_LINK N` scalars.
#[allow(private_bounds)]
#[inline(always)]
pub fn derivative_generic<S: Lanes>(
    chain: &Chain,
    x: &[S],
    u: Inputs<S>,
    regimes: Option<&Regimes>,
    dx: &mut [S],
    work: &mut [S],
) {
    let n = chain.links();
    let lay = Layout { n };
    let c = S::c;
    let (l, m, j, g) = (chain.l(), chain.m(), chain.j(), chain.g());
    let link = Link {
        l,
        m,
        ml2: 0.5 * m * l,
        d0: j + 0.25 * m * l * l,
        wy: -m * g,
    };
    let q = &x[..=n];
    let w = &x[lay.v()..lay.v() + n + 1];
    // the clamp's springs about the anchor (Eq. 15), through the clamp's own law
    let (f_s, tau_gnd) = chain
        .ground_springs()
        .clamp_forces(q[0], q[1], u.y_base, u.theta_base);
    // (1) the links' directions, two at a time, and the tip's height and velocity
    let (mut sum_s, mut sum_cw) = (c(0.0), c(0.0));
    let mut k = 1;
    while k <= n {
        let pair = k < n;
        let (sn, cs) = S::sin_cos2([q[k], q[if pair { k + 1 } else { k }]]);
        for j in 0..1 + usize::from(pair) {
            let b = PER_LINK * (k + j - 1);
            (work[b], work[b + 1]) = (sn[j], cs[j]);
            sum_s = sum_s + sn[j];
            sum_cw = sum_cw + cs[j] * w[k + j];
        }
        k += 2;
    }
    let y_tip = q[0] + c(l) * sum_s;
    let v_tip = w[0] + c(l) * sum_cw;
    // (2) the tip's downward loads: T_r, the cable (Eq. 14), the body region (along −y)
    let mut t_tip = u.t_r;
    let (mut dv_m, mut dissipation) = (c(0.0), c(0.0));
    let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
    if let Some(imp) = chain.impactor() {
        let e = y_tip - y_m - c(imp.l_d);
        let e_dot = v_tip - v_m;
        let regime = match regimes {
            Some(r) => r.cable,
            None => imp.regime(e.v(), e_dot.v()),
        };
        let (f_d, stored) = match regime {
            CableRegime::Slack => (c(0.0), c(0.0)),
            CableRegime::Pulling => (c(imp.k_d) * e + c(imp.c_d) * e_dot, c(imp.k_d) * e),
            CableRegime::Clipped => (c(0.0), c(imp.k_d) * e),
        };
        t_tip = t_tip + f_d;
        dv_m = f_d / c(imp.m_d) - c(g);
        dissipation = (f_d - stored) * e_dot;
    }
    let (y_h, v_h) = (x[lay.y_h()], x[lay.v_h()]);
    let (mut dy_h, mut dv_h) = (c(0.0), c(0.0));
    if let Some(ct) = chain.contact() {
        let delta = y_tip - y_h;
        let in_contact = match regimes {
            Some(r) => r.contact,
            None => ct.regime(y_tip.v(), y_h.v()),
        };
        let f_c = if in_contact {
            c(ct.k_h) * delta
        } else {
            c(0.0)
        };
        t_tip = t_tip + f_c;
        // backed by a wall (issue 18), the body does not move
        if !chain.clamped() {
            dy_h = v_h;
            dv_h = f_c / c(ct.m_h);
        }
    }
    // (3) from the tip to the clamp: F_k = A_k a_{k−1} + b_k, the moments of the joints
    // (Eq. 1, end stops, damping) a pair of links ahead of the recursion: they wait on
    // nothing, so their work fills the recursion's idle issue slots
    let mut art = Articulated {
        axx: c(0.0),
        axy: c(0.0),
        ayy: c(0.0),
        bx: c(0.0),
        by: t_tip,
    };
    let blocks = n.div_ceil(BLOCK);
    let block = |b: usize| (n.saturating_sub(BLOCK * (b + 1)) + 1, n - BLOCK * b);
    let (lo, hi) = block(0);
    let mut power = proximal_moments(chain, q, w, regimes, tau_gnd, lo, hi, work);
    // τ_k = S_k − S_{k−1}: S_N is −M_r (Eq. 12)
    let mut s_distal = -u.m_r;
    for b in 0..blocks {
        if b + 1 < blocks {
            let (lo, hi) = block(b + 1);
            power = power + proximal_moments(chain, q, w, regimes, tau_gnd, lo, hi, work);
        }
        let (lo, hi) = block(b);
        for k in (lo..=hi).rev() {
            let base = PER_LINK * (k - 1);
            let (s, co, s_prox) = (work[base], work[base + 1], work[base + 5]);
            art.link(
                &link,
                s,
                co,
                w[k],
                s_distal - s_prox,
                &mut work[base..base + PER_LINK],
            );
            s_distal = s_prox;
        }
    }
    // (4) the clamp's slider: massless, x held, its spring balancing F_1,y
    let yl_dd = (f_s - art.by) / art.ayy;
    let (dpv, dext) = dx.split_at_mut(lay.y_m());
    let (dq, acc) = dpv.split_at_mut(n + 1);
    dq.copy_from_slice(w);
    acc[0] = yl_dd;
    // (5) from the clamp to the tip: θ̈_k = g_k − h_kᵀ a_{k−1}
    let (mut ax, mut ay) = (c(0.0), yl_dd);
    for k in 1..=n {
        let base = PER_LINK * (k - 1);
        let (s, co, hx, hy) = (work[base], work[base + 1], work[base + 2], work[base + 3]);
        let gk = work[base + 4];
        acc[k] = gk - (hx * ax + hy * ay);
        // a_k = a_{k−1} + l (θ̈_k u_k − ω_k² e_k) with θ̈_k substituted: a 2×2 affine map of
        // a_{k−1} whose coefficients wait on nothing, so the pass's dependent chain per link
        // is one product and two sums (θ̈_k itself, above, is off it)
        let (ls, lc) = (c(l) * s, c(l) * co);
        let om2 = w[k] * w[k];
        let (cx, cy) = (-(ls * gk) - c(l) * om2 * co, lc * gk - c(l) * om2 * s);
        let (txx, txy) = (c(1.0) + ls * hx, ls * hy);
        let (tyx, tyy) = (-(lc * hx), c(1.0) - lc * hy);
        (ax, ay) = ((txx * ax + txy * ay) + cx, (tyx * ax + tyy * ay) + cy);
    }
    // (6) the bodies on the tip and the energy budget's quadratures
    dext[0] = if chain.impactor().is_some() {
        v_m
    } else {
        c(0.0)
    };
    dext[1] = dv_m;
    dext[2] = power + dissipation;
    dext[3] = -(u.t_r * v_tip) - u.m_r * w[n];
    dext[4] = dy_h;
    dext[5] = dv_h;
    for d in &mut dext[6..9] {
        *d = c(0.0);
    }
}

/// `J · (dx, du)` by one dual evaluation: `out` gets the tangents when given, and the
/// returned value is `⟨w, J · (dx, du)⟩` when `w` is given (0 otherwise).
#[allow(clippy::too_many_arguments)]
fn dual_evaluation(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: &Regimes,
    dx: &dyn Fn(usize) -> f64,
    du: Loads,
    out: Option<&mut [f64]>,
    w: Option<&[f64]>,
) -> f64 {
    let n = chain.links();
    WORK_DUAL.with(|cell| {
        let mut cell = cell.borrow_mut();
        let dim = Layout { n }.dim();
        let need = PER_LINK * n + 2 * dim;
        if cell.len() < need {
            cell.resize(need, Dual::default());
        }
        let (work, rest) = cell.split_at_mut(PER_LINK * n);
        let (xd, fd) = rest.split_at_mut(dim);
        for (i, v) in xd.iter_mut().enumerate() {
            *v = Dual::new(x[i], dx(i));
        }
        // the robot carries the clamp springs' anchor (issue 18): y_base + y_R
        let lay = Layout { n };
        let (y_r, dy_r) = match chain.robot() {
            Some(_) => (x[lay.y_r()], dx(lay.y_r())),
            None => (0.0, 0.0),
        };
        let u = Inputs {
            t_r: Dual::new(loads.t_r, du.t_r),
            m_r: Dual::new(loads.m_r, du.m_r),
            y_base: Dual::new(loads.y_base + y_r, du.y_base + dy_r),
            theta_base: Dual::new(loads.theta_base, du.theta_base),
        };
        derivative_generic(chain, xd, u, Some(regimes), &mut fd[..dim], work);
        // the robot's own rates, whose tangent is the small-angle chain's
        let robot = super::jacobian::robot_tangent(chain, x, regimes, dx, du.y_base);
        for (f, t) in fd[lay.y_r()..dim].iter_mut().zip(robot) {
            *f = Dual::new(0.0, t);
        }
        if let Some(out) = out {
            for (o, f) in out.iter_mut().zip(fd.iter()) {
                *o = f.d;
            }
        }
        w.map_or(0.0, |w| w.iter().zip(fd.iter()).map(|(w, f)| w * f.d).sum())
    })
}

/// `out = J · (dx, du)`: the exact directional derivative of [`derivative`] with `regimes`
/// frozen, by the dual numbers of [`Dual`] through the same recursion (O(N), exact to
/// rounding; no allocation after a thread's first call).
pub fn directional_derivative(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: &Regimes,
    dx: &[f64],
    du: Loads,
    out: &mut [f64],
) {
    dual_evaluation(chain, x, loads, regimes, &|i| dx[i], du, Some(out), None);
}

/// The adjoint of [`directional_derivative`]: `dx = Jᵀ w` (the state part) and the input part
/// `(∂f/∂u)ᵀ w`, returned. Assembled entry by entry, `(Jᵀ w)_i = ⟨w, J e_i⟩`, one dual
/// evaluation per state and per input: O(N) each, **O(N²) for the whole adjoint** (reverse mode
/// through the recursion would be O(N); this is exact, shares the recursion, and an importer
/// asks for adjoints rarely).
pub fn adjoint_derivative(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: &Regimes,
    w: &[f64],
    dx: &mut [f64],
) -> Loads {
    for (i, d) in dx.iter_mut().enumerate().take(x.len()) {
        let e = |k: usize| if k == i { 1.0 } else { 0.0 };
        *d = dual_evaluation(
            chain,
            x,
            loads,
            regimes,
            &e,
            Loads::default(),
            None,
            Some(w),
        );
    }
    let mut du = [0.0; 4];
    for (k, d) in du.iter_mut().enumerate() {
        let mut e = [0.0; 4];
        e[k] = 1.0;
        let zero = |_: usize| 0.0;
        *d = dual_evaluation(
            chain,
            x,
            loads,
            regimes,
            &zero,
            Loads::from_values(e),
            None,
            Some(w),
        );
    }
    Loads::from_values(du)
}

/// Energies of the exact chain at state `x`, the clamp springs about the base of `loads` (J):
/// kinetic `Σ ½ m |v_G,k|² + ½ J omega_k²` in both directions, gravity `Σ m g y_G,k` exact, each
/// law's own potential.
pub fn energies_at(chain: &Chain, x: &[f64], loads: Loads) -> Energies {
    let n = chain.links();
    let lay = chain.layout();
    let (l, m, j, g) = (chain.l(), chain.m(), chain.j(), chain.g());
    let (q, w) = (&x[..=n], &x[lay.v()..=lay.v() + n]);
    let (mut kinetic, mut gravity) = (0.0, 0.0);
    let (mut vx, mut vy, mut y) = (0.0, w[0], q[0]);
    for k in 1..=n {
        let (s, c) = sincos(q[k]);
        let (gx, gy) = (vx - 0.5 * l * w[k] * s, vy + 0.5 * l * w[k] * c);
        kinetic += 0.5 * (m * (gx * gx + gy * gy) + j * w[k] * w[k]);
        gravity += m * g * (y + 0.5 * l * s);
        vx -= l * w[k] * s;
        vy += l * w[k] * c;
        y += l * s;
    }
    let joints = (0..n - 1)
        .map(|i| {
            let alpha = q[i + 2] - q[i + 1];
            chain.joint(i).potential(alpha) + chain.stop_potential(i, alpha)
        })
        .sum();
    let ground = chain
        .ground_springs()
        .potential(q[0], q[1], chain.anchored(x, loads));
    let (y_tip, _) = chain.tip(x);
    let impactor = match chain.impactor() {
        Some(imp) => {
            let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
            kinetic += 0.5 * imp.m_d * v_m * v_m;
            imp.potential(chain.cable(x).e, y_m, g)
        }
        None => 0.0,
    };
    // the robot (issue 18): its kinetic energy, its brakes' share, the drive's work
    let (robot_kinetic, brake, drive_work) = chain.robot_energies(x, loads);
    kinetic += robot_kinetic;
    let (contact_spring, contact_kinetic) = match chain.contact() {
        Some(c) => {
            let v_h = x[lay.v_h()];
            let ke = 0.5 * c.m_h * v_h * v_h;
            kinetic += ke;
            (c.spring_energy(y_tip, x[lay.y_h()]), ke)
        }
        None => (0.0, 0.0),
    };
    Energies {
        kinetic,
        joints,
        ground,
        gravity,
        impactor,
        contact_spring,
        contact_kinetic,
        dissipated: x[lay.e_diss()],
        external_work: x[lay.w_ext()],
        drive_work,
        brake,
    }
}

/// Raises the running maxima in `x` (`F_c_max`, `theta_max = max |theta_k|`, `alpha_max =
/// max |theta_{k+1} − theta_k|`) to their values at `x` (the exact chain's
/// [`super::maxima::update`]).
pub fn update_maxima(chain: &Chain, x: &mut [f64]) {
    let n = chain.links();
    let lay = chain.layout();
    let q = &x[..=n];
    let theta = q[1..=n].iter().fold(0.0f64, |a, t| a.max(t.abs()));
    let alpha = (1..n).fold(0.0f64, |a, k| a.max((q[k + 1] - q[k]).abs()));
    if let Some(c) = chain.contact() {
        let f_c = c.force(chain.tip(x).0, x[lay.y_h()]);
        x[lay.f_c_max()] = x[lay.f_c_max()].max(f_c);
    }
    x[lay.theta_max()] = x[lay.theta_max()].max(theta);
    x[lay.alpha_max()] = x[lay.alpha_max()].max(alpha);
}

/// The exact chain's generalized coordinates `(y_l, theta_1 … theta_N)` from the start
/// coordinates `q_start = (y_l, theta_1, alpha_1 … alpha_{N−1})` (m, rad):
/// `theta_{i+1} = theta_i + alpha_i`.
pub fn coordinates_from_q(q_start: &[f64]) -> Vec<f64> {
    let mut q = q_start.to_vec();
    for k in 2..q.len() {
        q[k] = q[k - 1] + q_start[k];
    }
    q
}

/// The horizontal positions measured from the clamp (m): each link's barycentre
/// `x_k = l Σ_{j<k} cos theta_j + (l/2) cos theta_k` and the tip `l Σ cos theta_k`.
pub fn horizontal(l: f64, q: &[f64]) -> (Vec<f64>, f64) {
    let mut xs = Vec::with_capacity(q.len() - 1);
    let mut x = 0.0;
    for &t in &q[1..] {
        let c = sincos(t).1;
        xs.push(x + 0.5 * l * c);
        x += l * c;
    }
    (xs, x)
}
