//! Statics: the equilibrium under any tip loads, its closed forms, the yield loads and the static
//! stiffness curve of Fig. 11.
//!
//! The general solver is Newton's method on `∂V/∂p = 0` in node heights with the analytic,
//! pentadiagonal tangent stiffness, factored by banded Cholesky (O(N) per iteration). `V` is
//! strictly convex (every joint law is strictly increasing), so the equilibrium is unique; a
//! backtracking line search on `V` guards the iteration. The force evaluated is exactly the one
//! the dynamics use ([`Chain::forces`] at zero velocity), so a static solution is an equilibrium
//! of the integrated equations to rounding. The impactor's cable is slack at release and carries
//! no load in statics.
//!
//! Convergence: Newton is affine invariant and the equations decouple in `q`, so the iterates
//! are those of one scalar Newton iteration per joint on `M_i(alpha) = −Mb_i`. Started at the
//! straight beam (`alpha = 0`), each follows a law that is concave on the side of its root, so
//! it converges monotonically for any load. Started on the far compliant branch of a joint (a
//! warm start across a sign change of the load), the tangent `k` throws the iterate to the
//! other branch and Newton can cycle; a warm start that does not converge quickly is therefore
//! abandoned for the straight-beam start.
//!
//! Closed forms (MODEL.md): in the linear model the static equations decouple; joint `i` obeys
//! `M_i(alpha_i) = −Mb_i` with the bending moment
//! `Mb_i = T_r (N−i) l + m g l (N−i)²/2 + M_r`, and `y_l = −(N m g + T_r)/k_gnd_l`,
//! `theta_1 = −(T_r N l + m g l N²/2 + M_r)/k_gnd_r`.

use super::banded::Pentadiagonal;
use super::chain::Chain;
use super::loads::Loads;
use super::params::Params;
use std::fmt;

/// Result of the Newton solve.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolution {
    /// Node heights at equilibrium (m); for the exact chain its coordinates `(y_l, theta_1 …
    /// theta_N)` (m, rad).
    pub p: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest remaining generalised force at the solution (N).
    pub residual: f64,
}

/// Why the static solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StaticsError {
    /// Newton did not converge in the iteration budget.
    NoConvergence {
        /// Iterations used.
        iterations: usize,
        /// Remaining generalised force (N).
        residual: f64,
    },
    /// The loads or the iterate became non-finite.
    NotFinite,
}

impl fmt::Display for StaticsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaticsError::NoConvergence {
                iterations,
                residual,
            } => write!(
                f,
                "static equilibrium: Newton did not converge in {iterations} iterations \
                 (residual force {residual:e} N)"
            ),
            StaticsError::NotFinite => write!(f, "static equilibrium: non-finite loads or state"),
        }
    }
}

impl std::error::Error for StaticsError {}

const MAX_ITERATIONS: usize = 200;
/// Iterations a warm start gets before the solver falls back to the straight beam.
const WARM_ITERATIONS: usize = 30;

/// Whether a residual (N, or N m in the exact chain's coordinates) is at rounding level
/// against `scale`, the size of the applied forces: the convergence test of both Newtons where
/// their steps no longer decide it (a stalled line search, a spent budget).
#[inline]
fn at_rounding_level(residual: f64, scale: f64) -> bool {
    residual <= 1e-9 * scale
}

/// Total potential energy at node heights `p` under `loads` (J), including the loads' potential
/// `T_r y_tip + M_r theta_tip`, the end stops and the ground springs about the base's anchor;
/// `−∂V/∂p` is [`Chain::forces`] at zero velocity plus [`Chain::add_base_forces`].
pub fn potential(chain: &Chain, p: &[f64], loads: Loads) -> f64 {
    let n = chain.links();
    let l = chain.l();
    let mut v = 0.0;
    for i in 1..n {
        let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) / l;
        v += chain.joint(i - 1).potential(alpha) + chain.stop_potential(i - 1, alpha);
    }
    let (k_gnd_l, k_gnd_r) = chain.ground();
    let (dy, dt) = (p[0] - loads.y_base, (p[1] - p[0]) / l - loads.theta_base);
    v += 0.5 * k_gnd_l * dy * dy + 0.5 * k_gnd_r * dt * dt;
    v += chain.m() * chain.g() * (1..=n).map(|k| 0.5 * (p[k - 1] + p[k])).sum::<f64>();
    v + loads.t_r * p[n] + loads.m_r * (p[n] - p[n - 1]) / l
}

/// Equilibrium node heights under `loads`, by Newton from `guess` (or from the straight beam);
/// a guess that does not converge within a few iterations is replaced by the straight beam.
pub fn equilibrium(
    chain: &Chain,
    loads: Loads,
    guess: Option<&[f64]>,
) -> Result<StaticSolution, StaticsError> {
    if ![loads.t_r, loads.m_r, loads.y_base, loads.theta_base]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(StaticsError::NotFinite);
    }
    let n = chain.links();
    if chain.is_exact() {
        return exact_equilibrium(chain, loads);
    }
    if let Some(g) = guess.filter(|g| g.len() == n + 1) {
        if let Ok(sol) = newton(chain, loads, g.to_vec(), WARM_ITERATIONS) {
            return Ok(sol);
        }
    }
    newton(chain, loads, vec![0.0; n + 1], MAX_ITERATIONS)
}

/// Newton with backtracking from `p`, at most `max_iterations` iterations.
fn newton(
    chain: &Chain,
    loads: Loads,
    mut p: Vec<f64>,
    max_iterations: usize,
) -> Result<StaticSolution, StaticsError> {
    let n = chain.links();
    let zero = vec![0.0; n + 1];
    let mut q = vec![0.0; n + 1];
    let mut trial = vec![0.0; n + 1];
    let mut band = Pentadiagonal::zeros(n + 1);
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    // the scale of the applied forces (N), against which a residual is at rounding level
    let scale = n as f64 * (chain.m() * chain.g()).abs()
        + loads.t_r.abs()
        + loads.m_r.abs() / chain.l()
        + chain.ground().0 * loads.y_base.abs()
        + chain.ground().1 * loads.theta_base.abs() / chain.l()
        + 1.0;
    chain.forces(&p, &zero, loads.t_r, loads.m_r, &mut q);
    chain.add_base_forces(loads, &mut q);
    let mut polish = 0;
    for it in 1..=max_iterations {
        tangent_stiffness(chain, &p, &mut band);
        let mut delta = q.clone();
        band.factor_and_solve(&mut delta);
        // Backtracking on V; a step that lowers the residual is accepted too, because near the
        // solution V's changes are below its rounding.
        let v0 = potential(chain, &p, loads);
        let slope: f64 = -q.iter().zip(&delta).map(|(a, b)| a * b).sum::<f64>();
        let r0 = norm(&q);
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..60 {
            for kk in 0..=n {
                trial[kk] = p[kk] + t * delta[kk];
            }
            let mut q_trial = vec![0.0; n + 1];
            chain.forces(&trial, &zero, loads.t_r, loads.m_r, &mut q_trial);
            chain.add_base_forces(loads, &mut q_trial);
            let v1 = potential(chain, &trial, loads);
            if v1 <= v0 + 1e-4 * t * slope || norm(&q_trial) < r0 {
                q = q_trial;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            // No step improves V or the residual: that happens only at rounding level, which
            // the residual must confirm against the scale of the applied forces.
            if at_rounding_level(r0, scale) {
                return Ok(StaticSolution {
                    p,
                    iterations: it,
                    residual: r0,
                });
            }
            break;
        }
        std::mem::swap(&mut p, &mut trial);
        if !p.iter().all(|x| x.is_finite()) {
            return Err(StaticsError::NotFinite);
        }
        let step = t * norm(&delta);
        if step <= 8.0 * f64::EPSILON * (norm(&p) + 1e-3 * chain.l()) {
            polish += 1;
            if polish == 2 {
                return Ok(StaticSolution {
                    p,
                    iterations: it,
                    residual: norm(&q),
                });
            }
        }
    }
    // The budget spent with the residual at rounding level: steps that each lower the residual
    // by a rounding error (so are accepted) but never shrink below the polish test, seen with
    // stiff, strongly preloaded joints (residual 5e-12 N against a 1e-9 × 7 N threshold).
    // Converged by the same test as above.
    let r = norm(&q);
    if at_rounding_level(r, scale) {
        return Ok(StaticSolution {
            p,
            iterations: max_iterations,
            residual: r,
        });
    }
    Err(StaticsError::NoConvergence {
        iterations: max_iterations,
        residual: r,
    })
}

/// The exact chain's potential in its coordinates `q = (y_l, theta_1 … theta_N)` (J): joints,
/// stops, clamp springs, gravity `Σ m g y_G,k` and the tip loads `T_r y_tip + M_r theta_N`.
pub fn exact_potential(chain: &Chain, q: &[f64], loads: Loads) -> f64 {
    let n = chain.links();
    let (l, m, g) = (chain.l(), chain.m(), chain.g());
    let mut v = chain.ground_springs().potential(q[0], q[1], loads);
    v += (n as f64 * m * g + loads.t_r) * q[0];
    for (k, &theta) in q.iter().enumerate().skip(1) {
        v += l * super::sincos::sincos(theta).0 * load_beyond(chain, k, loads);
    }
    for i in 0..n - 1 {
        let alpha = q[i + 2] - q[i + 1];
        v += chain.joint(i).potential(alpha) + chain.stop_potential(i, alpha);
    }
    v + loads.m_r * q[n]
}

/// The downward load whose height rises with `l sin theta_k` (N): the weight of the links
/// beyond link `k`, half of link `k`'s, and `T_r`.
fn load_beyond(chain: &Chain, k: usize, loads: Loads) -> f64 {
    chain.m() * chain.g() * ((chain.links() - k) as f64 + 0.5) + loads.t_r
}

/// `∂V/∂theta_k` into `grad[k]` (`k = 1 … N`; N m) and the tridiagonal `∂²V/∂theta²` (its diagonal
/// and its off-diagonal `off[k]` between `k` and `k + 1`).
fn exact_gradient(
    chain: &Chain,
    q: &[f64],
    loads: Loads,
    grad: &mut [f64],
    diag: &mut [f64],
    off: &mut [f64],
) {
    let n = chain.links();
    let l = chain.l();
    let (_, k_gnd_r) = chain.ground();
    grad.iter_mut().for_each(|v| *v = 0.0);
    diag.iter_mut().for_each(|v| *v = 0.0);
    off.iter_mut().for_each(|v| *v = 0.0);
    for k in 1..=n {
        let (s, c) = super::sincos::sincos(q[k]);
        let w = load_beyond(chain, k, loads);
        grad[k] += l * c * w;
        diag[k] -= l * s * w;
    }
    for i in 0..n - 1 {
        let alpha = q[i + 2] - q[i + 1];
        let t = chain.joint(i).torque(alpha) + chain.stop_torque(i, alpha);
        let kt = chain.joint(i).stiffness(alpha) + chain.stop_stiffness(i, alpha);
        grad[i + 2] += t;
        grad[i + 1] -= t;
        diag[i + 1] += kt;
        diag[i + 2] += kt;
        off[i + 1] -= kt;
    }
    grad[1] += k_gnd_r * (q[1] - loads.theta_base);
    diag[1] += k_gnd_r;
    grad[n] += loads.m_r;
}

/// The exact chain's equilibrium: `y_l = y_base − (N m g + T_r)/k_gnd_l` in closed form (the
/// slider carries the whole weight and `T_r`), the angles by Newton on `∂V/∂theta = 0` with the
/// tridiagonal tangent (Thomas, O(N)) and backtracking on `V`, from the straight beam. The
/// gravity and tip-load terms `−l sin theta_k (…)` stiffen the tangent on the side the beam
/// deflects to, so it stays positive definite along the iteration as in the small-angle case.
fn exact_equilibrium(chain: &Chain, loads: Loads) -> Result<StaticSolution, StaticsError> {
    let n = chain.links();
    let (k_gnd_l, _) = chain.ground();
    let mut q = vec![0.0; n + 1];
    q[0] = loads.y_base - (n as f64 * chain.m() * chain.g() + loads.t_r) / k_gnd_l;
    let (mut grad, mut diag, mut off) = (vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]);
    let (mut delta, mut trial) = (vec![0.0; n + 1], q.clone());
    let norm = |v: &[f64]| v[1..].iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let scale = n as f64 * chain.l() * ((n as f64 * chain.m() * chain.g()).abs() + loads.t_r.abs())
        + loads.m_r.abs()
        + chain.ground().1 * loads.theta_base.abs()
        + 1.0;
    for it in 1..=MAX_ITERATIONS {
        exact_gradient(chain, &q, loads, &mut grad, &mut diag, &mut off);
        let r0 = norm(&grad);
        // Thomas on H delta = −grad over k = 1 … N
        let mut c_prime = vec![0.0; n + 1];
        let mut beta = diag[1];
        delta[1] = -grad[1] / beta;
        for k in 2..=n {
            c_prime[k - 1] = off[k - 1] / beta;
            beta = diag[k] - off[k - 1] * c_prime[k - 1];
            delta[k] = (-grad[k] - off[k - 1] * delta[k - 1]) / beta;
        }
        for k in (1..n).rev() {
            delta[k] -= c_prime[k] * delta[k + 1];
        }
        let v0 = exact_potential(chain, &q, loads);
        let slope: f64 = (1..=n).map(|k| grad[k] * delta[k]).sum();
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..60 {
            for k in 1..=n {
                trial[k] = q[k] + t * delta[k];
            }
            trial[0] = q[0];
            let v1 = exact_potential(chain, &trial, loads);
            exact_gradient(chain, &trial, loads, &mut grad, &mut diag, &mut off);
            if v1 <= v0 + 1e-4 * t * slope || norm(&grad) < r0 {
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            if at_rounding_level(r0, scale) {
                return Ok(StaticSolution {
                    p: q,
                    iterations: it,
                    residual: r0,
                });
            }
            break;
        }
        std::mem::swap(&mut q, &mut trial);
        if !q.iter().all(|x| x.is_finite()) {
            return Err(StaticsError::NotFinite);
        }
        if t * norm(&delta) <= 8.0 * f64::EPSILON * (norm(&q) + 1e-3) {
            exact_gradient(chain, &q, loads, &mut grad, &mut diag, &mut off);
            return Ok(StaticSolution {
                p: q,
                iterations: it,
                residual: norm(&grad),
            });
        }
    }
    exact_gradient(chain, &q, loads, &mut grad, &mut diag, &mut off);
    // the budget spent at rounding level: converged by the stalled line search's test, as in
    // the small-angle Newton above
    let r = norm(&grad);
    if at_rounding_level(r, scale) {
        return Ok(StaticSolution {
            p: q,
            iterations: MAX_ITERATIONS,
            residual: r,
        });
    }
    Err(StaticsError::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual: r,
    })
}

/// The analytic tangent stiffness `∂²V/∂p²` at `p` (pentadiagonal, N/m).
fn tangent_stiffness(chain: &Chain, p: &[f64], k: &mut Pentadiagonal) {
    let n = chain.links();
    let il2 = 1.0 / (chain.l() * chain.l());
    k.clear();
    for i in 1..n {
        let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) / chain.l();
        let s = (chain.joint(i - 1).stiffness(alpha) + chain.stop_stiffness(i - 1, alpha)) * il2;
        k.add_stencil(i, s);
    }
    let (k_gnd_l, k_gnd_r) = chain.ground();
    k.add_ground(k_gnd_l, k_gnd_r, il2);
}

/// Bending moment `Mb_i` at joint `i` (1-based) under `loads` (N m):
/// `T_r (N−i) l + m g l (N−i)²/2 + M_r`.
pub fn bending_moment(params: &Params, i: usize, loads: Loads) -> f64 {
    let d = (params.n - i) as f64;
    loads.t_r * d * params.l + params.m * params.g * params.l * d * d / 2.0 + loads.m_r
}

/// The closed-form equilibrium `q = (y_l, theta_1, alpha_1 … alpha_{N−1})` (m, rad).
pub fn closed_form(params: &Params, loads: Loads) -> Vec<f64> {
    let n = params.n as f64;
    let (l, w) = (params.l, params.m * params.g);
    let mut q = Vec::with_capacity(params.n + 1);
    q.push(-(n * w + loads.t_r) / params.k_gnd_l);
    q.push(-(loads.t_r * n * l + w * l * n * n / 2.0 + loads.m_r) / params.k_gnd_r);
    for i in 1..params.n {
        q.push(
            params
                .joint(i - 1)
                .angle_at(-bending_moment(params, i, loads)),
        );
    }
    q
}

/// The tip loads at which a joint reaches its preload, `|Mb_i| = M0_i` (N), with `M_r` held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YieldLoad {
    /// Joint number, 1-based from the clamp.
    pub joint: usize,
    /// Downward tip load `T_r > 0` side: `Mb_i = +M0_i` (N).
    pub down: f64,
    /// Upward side: `Mb_i = −M0_i` (N, negative unless gravity or `M_r` dominate).
    pub up: f64,
}

/// The analytic yield loads of every joint under a held tip torque `m_r` (N m).
pub fn yield_loads(params: &Params, m_r: f64) -> Vec<YieldLoad> {
    (1..params.n)
        .map(|i| {
            let d = (params.n - i) as f64 * params.l;
            let rest = bending_moment(params, i, Loads::tip(0.0, m_r));
            let m0 = params.m0[i - 1];
            YieldLoad {
                joint: i,
                down: (m0 - rest) / d,
                up: (-m0 - rest) / d,
            }
        })
        .collect()
}

/// One point of the static stiffness curve (Fig. 11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Tip load `T_r` (N), positive down.
    pub t_r: f64,
    /// Tip height `y_tip = p_N` at equilibrium (m).
    pub y_tip: f64,
    /// Tip deflection from the unloaded (gravity-only) equilibrium, `y_tip(T_r) − y_tip(0)` (m).
    pub deflection: f64,
}

/// Static stiffness curve: the equilibrium tip height for each tip load in `t_r` (N), with `M_r`
/// held at `m_r`; each solve starts from its neighbour's solution (continuation).
pub fn stiffness_curve(
    chain: &Chain,
    t_r: &[f64],
    m_r: f64,
) -> Result<Vec<CurvePoint>, StaticsError> {
    let n = chain.links();
    // the tip height: the last node's, or the exact chain's y_l + l Σ sin theta_k
    let tip = |p: &[f64]| {
        if chain.is_exact() {
            super::exact::tip_height(chain.l(), p)
        } else {
            p[n]
        }
    };
    let reference = equilibrium(chain, Loads::tip(0.0, m_r), None)?;
    let y0 = tip(&reference.p);
    let mut guess = reference.p;
    let mut out = Vec::with_capacity(t_r.len());
    for &t in t_r {
        let sol = equilibrium(chain, Loads::tip(t, m_r), Some(&guess))?;
        let y_tip = tip(&sol.p);
        out.push(CurvePoint {
            t_r: t,
            y_tip,
            deflection: y_tip - y0,
        });
        guess = sol.p;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warm_start_across_a_load_reversal_converges() {
        // From 5 N down (every joint on its compliant branch) to 2 N up: a plain Newton warm
        // start cycles between the two compliant branches; the solver must still converge.
        let params = Params::defaults(6);
        let chain = Chain::new(&params).unwrap();
        let down = equilibrium(&chain, Loads::tip(5.0, 0.0), None).unwrap();
        let up = Loads::tip(-2.0, 0.0);
        let warm = equilibrium(&chain, up, Some(&down.p)).unwrap();
        let cold = equilibrium(&chain, up, None).unwrap();
        for (a, b) in warm.p.iter().zip(&cold.p) {
            assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
        }
        let curve = stiffness_curve(&chain, &[5.0, -2.0, 4.0, -5.0], 0.0).unwrap();
        assert_eq!(curve.len(), 4);
    }
}
