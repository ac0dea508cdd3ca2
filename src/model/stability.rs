//! The RK4 stability analysis and the default step: a room above the chain (it reads the
//! assembled beam, [`Chain`], and the laws' stiffness bounds; nothing below imports it).
//!
//! [`rk4_stability_limit`] bounds the largest stable RK4 step of a beam in every state;
//! [`Params::defaults`] uses it to choose the default `h_int` of a long beam, and
//! [`crate::integrate::Simulation`] to refuse a step beyond it.

use super::chain::Chain;
use super::params::{step_below, Params, PAPER_STEP_STABLE_UP_TO};

impl Params {
    /// MODEL.md's defaults for `n` links: Table 1 for `n = 6`; otherwise every joint yields at the
    /// same tip load `T* = 2.977 N`: `M0_i = T* d_i + m g d_i²/(2 l)`, `d_i = (n − i) l`.
    /// `h_int` is the paper's 1e-5 s wherever RK4 is stable with it; the rule's preloads grow as
    /// `d_i²`, so beyond about 96 links 1e-5 s exceeds the stability limit of the stiffest mode,
    /// and the default is then the largest 1-2-5 step below that limit (MODEL.md keeps 1e-5 s for
    /// every `N`, which would make the defaults refuse to run).
    /// `n` is not checked here; [`Params::validate`] does.
    pub fn defaults(n: usize) -> Params {
        let mut p = Params::defaults_at_step(n, 1e-5);
        // the stability analysis costs milliseconds, and every fmi2Instantiate, fmi2Reset and
        // fmi2DeSerializeFMUstate builds the defaults: skip it where 1e-5 s is known stable
        if n <= PAPER_STEP_STABLE_UP_TO {
            return p;
        }
        if let Ok(chain) = Chain::new(&p) {
            let limit = rk4_stability_limit(&chain);
            if p.h_int > limit {
                p.h_int = step_below(limit);
            }
        }
        p
    }
}

/// Largest stable RK4 step (s) for the beam linearised where every joint is stiffest
/// (`alpha = 0`, tangent stiffness `2 M0 f/pi + k`, plus `k_stop` on a joint with an end
/// stop: the stop engages only where the atan is softer, so the sum bounds the tangent
/// stiffness everywhere), with the joint dampers, the ground springs and, when on, the
/// impactor's taut cable and the body region's compressed contact spring.
///
/// Every eigenvalue `lambda` of the linearised `M ẍ + S ẋ + K x = 0` solves
/// `lambda² + s lambda + w = 0` with the Rayleigh quotients `s = x*Sx/x*Mx` and
/// `w = x*Kx/x*Mx` of its own eigenvector, so `s ∈ [0, sigma_max]`, `w ∈ [0, omega2_max]`,
/// the top eigenvalues of `M⁻¹S` and `M⁻¹K` (power iteration). [`rk4_limit_bounded`] keeps
/// every root of that box inside the RK4 region. Because a joint's tangent stiffness is
/// largest at `alpha = 0`, the bound holds in every state. Both extremes matter: with the
/// default preloads the stiff joints' zig-zag mode limits the step; with small preloads the
/// overdamped joint modes (`lambda ≈ −sigma_max`) do.
pub fn rk4_stability_limit(chain: &Chain) -> f64 {
    // The cable couples the tip and the drop mass; `k_d |x_tip − x_m|² ≤ 2 k_d (|x_tip|² +
    // |x_m|²)` bounds its share by 2 k_d on the tip node or 2 k_d/m_d on the drop mass alone.
    let ((mut k_tip, c_tip), drop_mode) = match chain.impactor() {
        Some(imp) => imp.stiffness_bound(),
        None => ((0.0, 0.0), (0.0, 0.0)),
    };
    // the contact spring likewise: 2 K_H on the tip node, or 2 K_H/m_H on the body alone
    let body_mode = match chain.contact() {
        Some(c) => {
            let (on_tip, alone) = c.stiffness_bound();
            k_tip += on_tip;
            alone
        }
        None => 0.0,
    };
    let omega2 = top_eigenvalue(chain, |x, y| stiffness_times(chain, x, k_tip, y))
        .max(drop_mode.0)
        .max(body_mode);
    let sigma = top_eigenvalue(chain, |x, y| damping_times(chain, x, c_tip, y)).max(drop_mode.1);
    rk4_limit_bounded(omega2, sigma)
}

/// Largest eigenvalue of `M⁻¹ A` for a symmetric positive semidefinite `A` given as the
/// product `apply(x, y): y = A x`, by power iteration (Rayleigh quotient, 1/s² or 1/s).
fn top_eigenvalue(chain: &Chain, apply: impl Fn(&[f64], &mut [f64])) -> f64 {
    let n = chain.links();
    // a zig-zag (the stencils' top mode) with an irregular envelope, so that no mode of
    // either end is orthogonal to the start
    let mut x: Vec<f64> = (0..=n)
        .map(|kk| {
            let sign = if kk % 2 == 0 { 1.0 } else { -1.0 };
            sign * (1.0 + 0.25 * (kk % 3) as f64)
        })
        .collect();
    let mut ax = vec![0.0; n + 1];
    let mut mx = vec![0.0; n + 1];
    let mut top = 0.0;
    for _ in 0..500 {
        apply(&x, &mut ax);
        chain.mass_times(&x, &mut mx);
        let rq = dot(&x, &ax) / dot(&x, &mx);
        // next iterate: M⁻¹ A x, normalised to unit max-norm
        chain.solve_mass(&mut ax);
        let norm = ax.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if !(norm > 0.0 && norm.is_finite()) {
            return if norm == 0.0 {
                rq.max(0.0)
            } else {
                f64::INFINITY
            };
        }
        x.iter_mut().zip(&ax).for_each(|(xi, yi)| *xi = yi / norm);
        let converged = (rq - top).abs() <= 1e-10 * rq;
        top = rq;
        if converged {
            break;
        }
    }
    top
}

/// `y = K x`, the tangent stiffness at `alpha = 0` (joints, ground) plus `k_tip` on the tip
/// node (N/m · units of x).
fn stiffness_times(chain: &Chain, x: &[f64], k_tip: f64, y: &mut [f64]) {
    let n = chain.links();
    y[..=n].iter_mut().for_each(|v| *v = 0.0);
    let il2 = chain.inv_l() * chain.inv_l();
    for i in 1..n {
        let kmax =
            chain.joint(i - 1).max_stiffness() + chain.stops().stiffness(i - 1, f64::INFINITY);
        let s = kmax * (x[i + 1] - 2.0 * x[i] + x[i - 1]) * il2;
        y[i - 1] += s;
        y[i] -= 2.0 * s;
        y[i + 1] += s;
    }
    chain.ground_springs().add_stiffness_times(x, il2, y);
    y[n] += k_tip * x[n];
}

/// `y = S x`, the joint dampers `c0 EᵀE` in node heights plus `c_tip` on the tip node
/// (N s/m · units of x).
fn damping_times(chain: &Chain, x: &[f64], c_tip: f64, y: &mut [f64]) {
    let n = chain.links();
    y[..=n].iter_mut().for_each(|v| *v = 0.0);
    let s0 = chain.c0() * chain.inv_l() * chain.inv_l();
    for i in 1..n {
        let s = s0 * (x[i + 1] - 2.0 * x[i] + x[i - 1]);
        y[i - 1] += s;
        y[i] -= 2.0 * s;
        y[i + 1] += s;
    }
    y[n] += c_tip * x[n];
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest `h` (s) with `|R(h lambda)| ≤ 1` for the mode `lambda² + sigma lambda + omega2 = 0`,
/// `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24` the RK4 amplification factor.
pub fn rk4_limit(omega2: f64, sigma: f64) -> f64 {
    let disc = omega2 - 0.25 * sigma * sigma;
    // lambda = re + i im (take the root of largest modulus for an overdamped mode)
    let (re, im) = if disc >= 0.0 {
        (-0.5 * sigma, disc.sqrt())
    } else {
        (-0.5 * sigma - (-disc).sqrt(), 0.0)
    };
    let amp = |h: f64| {
        let (zr, zi) = (h * re, h * im);
        // Horner in complex arithmetic: 1 + z(1 + z/2(1 + z/3(1 + z/4)))
        let mut ar = 1.0;
        let mut ai = 0.0;
        for d in [4.0, 3.0, 2.0, 1.0] {
            let (mr, mi) = ((ar * zr - ai * zi) / d, (ar * zi + ai * zr) / d);
            ar = 1.0 + mr;
            ai = mi;
        }
        (ar * ar + ai * ai).sqrt()
    };
    let modulus = (re * re + im * im).sqrt();
    // |z| ≤ 2.5 is inside the RK4 region in every direction of the left half plane; beyond
    // 3.0 it is outside on every direction: bisect between the two on this mode's ray.
    let (mut lo, mut hi) = (2.5 / modulus, 3.0 / modulus);
    if amp(hi) <= 1.0 {
        return hi;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if amp(mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// First exit of the RK4 region along the ray `z = r e^{i theta}` of the left half plane
/// (`theta ∈ [pi/2, pi]`): the largest `r` with `|R(z)| ≤ 1`, `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`.
/// It lies between 2.615 (at theta ≈ 122°) and 2.943 (≈ 101°); 2√2 on the imaginary axis,
/// 2.785 on the negative real axis.
pub fn rk4_boundary_radius(theta: f64) -> f64 {
    let (c, s) = (libm::cos(theta), libm::sin(theta));
    let amp = |r: f64| {
        let (zr, zi) = (r * c, r * s);
        // Horner in complex arithmetic: 1 + z(1 + z/2(1 + z/3(1 + z/4)))
        let (mut ar, mut ai) = (1.0, 0.0);
        for d in [4.0, 3.0, 2.0, 1.0] {
            let (mr, mi) = ((ar * zr - ai * zi) / d, (ar * zi + ai * zr) / d);
            ar = 1.0 + mr;
            ai = mi;
        }
        ar * ar + ai * ai
    };
    // |z| ≤ 2.5 is inside the region in every direction of the left half plane, 3.0 outside
    let (mut lo, mut hi) = (2.5, 3.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if amp(mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest `h` (s) keeping `h lambda` inside the RK4 region for every root `lambda` of
/// `lambda² + s lambda + w = 0` with `s ∈ [0, sigma_max]` (1/s), `w ∈ [0, omega2_max]` (1/s²).
///
/// Complex roots have modulus `sqrt(w) ≤ omega` and make the angle `phi` with the negative real
/// axis where `cos phi = s/(2 sqrt(w))`, so at angle `phi` their modulus is at most
/// `min(omega, sigma_max/(2 cos phi))`; real roots lie in `[−sigma_max, 0]`. The limit is the
/// smallest ratio of the region's radius to that modulus, scanned over `phi` (with the kink of
/// the `min` as an extra sample, so the scan is accurate to second order in its spacing).
pub fn rk4_limit_bounded(omega2_max: f64, sigma_max: f64) -> f64 {
    use std::f64::consts::PI;
    let omega = omega2_max.max(0.0).sqrt();
    let sigma = sigma_max.max(0.0);
    let radii = rk4_scan_radii();
    let mut h = f64::INFINITY;
    if sigma > 0.0 {
        h = radii.real_axis / sigma; // real roots
    }
    if omega > 0.0 {
        h = h.min(radii.imaginary_axis / omega); // s = 0: imaginary roots
    }
    let rho = |phi: f64| omega.min(0.5 * sigma / libm::cos(phi));
    for (j, &radius) in radii.scan.iter().enumerate() {
        let r = rho(scan_angle(j + 1));
        if r > 0.0 {
            h = h.min(radius / r);
        }
    }
    let kink = if sigma < 2.0 * omega {
        libm::acos(0.5 * sigma / omega)
    } else {
        0.0
    };
    let r = rho(kink);
    if r > 0.0 {
        h = h.min(rk4_boundary_radius(PI - kink) / r);
    }
    h
}

/// Number of angle intervals over `phi ∈ [0, pi/2]` in [`rk4_limit_bounded`]'s scan.
pub const SCAN_ANGLES: usize = 1024;

/// The scan angle `phi_j = (pi/2) j / SCAN_ANGLES` (rad), measured from the negative real axis.
pub fn scan_angle(j: usize) -> f64 {
    std::f64::consts::FRAC_PI_2 * j as f64 / SCAN_ANGLES as f64
}

/// The RK4 region's radii that [`rk4_limit_bounded`] needs whatever the beam: they depend on
/// nothing but the method, so they are bisected once per process (≈ 1.4 ms) and reused.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanRadii {
    /// `rk4_boundary_radius(pi)`, on the negative real axis.
    pub real_axis: f64,
    /// `rk4_boundary_radius(pi/2)`, on the imaginary axis.
    pub imaginary_axis: f64,
    /// `rk4_boundary_radius(pi − phi_j)` for `j = 1 … SCAN_ANGLES − 1` ([`scan_angle`]).
    /// An array, not a `Vec`: the process's copy lives in a static, and a heap block there
    /// would leak each time an importer unloads the library.
    pub scan: [f64; SCAN_ANGLES - 1],
}

impl ScanRadii {
    /// Bisects every radius of the scan ([`rk4_boundary_radius`]).
    pub fn compute() -> ScanRadii {
        use std::f64::consts::{FRAC_PI_2, PI};
        ScanRadii {
            real_axis: rk4_boundary_radius(PI),
            imaginary_axis: rk4_boundary_radius(FRAC_PI_2),
            scan: std::array::from_fn(|j| rk4_boundary_radius(PI - scan_angle(j + 1))),
        }
    }
}

/// The process's [`ScanRadii`], computed at the first call.
pub fn rk4_scan_radii() -> &'static ScanRadii {
    static RADII: std::sync::OnceLock<ScanRadii> = std::sync::OnceLock::new();
    RADII.get_or_init(ScanRadii::compute)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_step_is_the_papers_where_stable_and_stable_everywhere() {
        assert_eq!(Params::defaults(6).h_int, 1e-5);
        assert_eq!(Params::defaults(50).h_int, 1e-5);
        for n in [100, 600, 3000] {
            let p = Params::defaults(n);
            let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
            assert!(
                p.h_int <= limit && p.h_int > 0.4 * limit,
                "N = {n}: {} vs {limit}",
                p.h_int
            );
        }
        assert_eq!(step_below(1.56e-6), 1e-6);
        assert_eq!(step_below(2.5e-6), 2e-6);
        assert_eq!(step_below(7e-6), 5e-6);
    }

    #[test]
    fn the_papers_step_is_stable_for_every_size_where_the_analysis_is_skipped() {
        for n in 2..=PAPER_STEP_STABLE_UP_TO {
            let p = Params::defaults(n);
            let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
            assert!(p.h_int == 1e-5 && 1e-5 <= limit, "N = {n}: limit {limit}");
        }
    }
}
