//! The preloaded joint law, Eq. 1 of the paper with MODEL.md's correction.
//!
//! A joint of preload `M0` (N m), linear stiffness `k` (N m/rad) and approximation factor `f`
//! (1/rad) produces, at relative angle `alpha` (rad, counter-clockwise positive), the torque
//!
//! ```text
//! M(alpha) = (2 M0 / pi) atan(f alpha) + k alpha            (Eq. 1, corrected)
//! ```
//!
//! The paper prints `M0^2/pi`, which has the wrong units; its rule for `f` and its statement that
//! `M0` is the preload torque both require `2 M0 / pi`: for `|f alpha| >> 1` the law tends to
//! `±M0 + k alpha`, the split elastic field of Fig. 3i.
//!
//! [`JointLaw`] is one joint's law; [`Joints`] holds every joint's coefficients and evaluates the
//! same law for a block of joints at once, its arctangents in SIMD lanes ([`atan_lanes`]).

use super::atan::{atan, atan_lanes};
use std::f64::consts::{FRAC_2_PI, PI};

/// One preloaded joint: `M0` in N m, `k` in N m/rad, `f` in 1/rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLaw {
    /// Preload torque `M0_i` (N m, ≥ 0).
    pub m0: f64,
    /// Linear stiffness `k_i` past the preload (N m/rad, > 0).
    pub k: f64,
    /// Approximation factor `f_i` of the atan (1/rad, > 0).
    pub f: f64,
}

impl JointLaw {
    /// Torque `M(alpha)` in N m, Eq. 1 (corrected); odd in `alpha`.
    #[inline]
    pub fn torque(&self, alpha: f64) -> f64 {
        FRAC_2_PI * self.m0 * atan(self.f * alpha) + self.k * alpha
    }

    /// Tangent stiffness `dM/dalpha` in N m/rad; its maximum, at `alpha = 0`, is `2 M0 f/pi + k`.
    #[inline]
    pub fn stiffness(&self, alpha: f64) -> f64 {
        let fa = self.f * alpha;
        FRAC_2_PI * self.m0 * self.f / (1.0 + fa * fa) + self.k
    }

    /// Elastic potential `V(alpha)` in J, with `V(0) = 0` and `dV/dalpha = M(alpha)`:
    /// `V = (2 M0/pi)(alpha atan(f alpha) − ln(1 + f² alpha²)/(2 f)) + k alpha²/2`.
    #[inline]
    pub fn potential(&self, alpha: f64) -> f64 {
        let fa = self.f * alpha;
        FRAC_2_PI * self.m0 * (alpha * atan(fa) - libm::log1p(fa * fa) / (2.0 * self.f))
            + 0.5 * self.k * alpha * alpha
    }

    /// The stiffest the joint gets, `2 M0 f/pi + k` (N m/rad), reached at `alpha = 0`.
    pub fn max_stiffness(&self) -> f64 {
        self.stiffness(0.0)
    }

    /// Relative angle (rad) at which the torque equals a given `torque` (N m): the inverse of
    /// Eq. 1, which is strictly increasing. Solved by safeguarded Newton to full precision.
    pub fn angle_at(&self, torque: f64) -> f64 {
        if torque == 0.0 {
            return 0.0;
        }
        // Bracket: |M(alpha)| ≥ k |alpha| gives |alpha| ≤ |torque|/k; M(alpha) has the sign of
        // alpha, so the root lies between 0 and torque/k.
        let (mut lo, mut hi) = if torque > 0.0 {
            (0.0, torque / self.k)
        } else {
            (torque / self.k, 0.0)
        };
        let mut alpha = 0.5 * (lo + hi);
        for _ in 0..200 {
            let r = self.torque(alpha) - torque;
            if r == 0.0 {
                return alpha;
            }
            if r > 0.0 {
                hi = alpha;
            } else {
                lo = alpha;
            }
            let step = alpha - r / self.stiffness(alpha);
            let next = if step > lo && step < hi {
                step
            } else {
                0.5 * (lo + hi)
            };
            if next == alpha || hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()) {
                return next;
            }
            alpha = next;
        }
        alpha
    }
}

/// Every joint's coefficients, joint 1 (at the clamp) first, and the law of Eq. 1 evaluated for
/// a block of joints at a time: eight (or six) arctangents as SIMD pairs whose divisions overlap,
/// and a block of joints at tiny angles costs almost nothing ([`atan_lanes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Joints {
    /// `2 M0_i / pi` (N m), per joint: the atan's gain.
    atan_gain: Vec<f64>,
    /// `f_i` (1/rad), per joint.
    f: Vec<f64>,
    /// `k_i` (N m/rad), per joint.
    k: Vec<f64>,
}

impl Joints {
    /// The joints of preloads `m0` (N m), factors `f` (1/rad) and stiffnesses `k` (N m/rad).
    pub fn new(m0: &[f64], f: &[f64], k: &[f64]) -> Joints {
        Joints {
            atan_gain: m0.iter().map(|m0| FRAC_2_PI * m0).collect(),
            f: f.to_vec(),
            k: k.to_vec(),
        }
    }

    /// Law of joint `i` (0-based, joint 1 of the paper at `i = 0`).
    pub fn law(&self, i: usize) -> JointLaw {
        JointLaw {
            m0: self.atan_gain[i] / FRAC_2_PI,
            k: self.k[i],
            f: self.f[i],
        }
    }

    /// Eq. 1 for the `L` joints `i … i + L − 1` (1-based, `i + L ≤ N`) of a beam of node heights
    /// `p` (m) and `inv_l = 1/l` (1/m): `q[j] ← (M_j(alpha_j) + q[j])/l` with `q[j]` holding
    /// `c0 alpha_dot_j` (N m), `alpha_j = (p_{j+1} − 2 p_j + p_{j−1})/l` (Eq. 7). Fixed-size
    /// windows of `p`, `q` and the coefficients, so the lanes need no bounds checks.
    #[inline(always)]
    pub fn laws<const L: usize>(&self, i: usize, p: &[f64], inv_l: f64, q: &mut [f64]) {
        let p = &p[i - 1..i + L + 1];
        let q = &mut q[i..i + L];
        let (gain, f, k) = (
            &self.atan_gain[i - 1..i - 1 + L],
            &self.f[i - 1..i - 1 + L],
            &self.k[i - 1..i - 1 + L],
        );
        let (mut alpha, mut u) = ([0.0; L], [0.0; L]);
        for j in 0..L {
            alpha[j] = (p[j + 2] - 2.0 * p[j + 1] + p[j]) * inv_l;
            u[j] = f[j] * alpha[j];
        }
        let t = atan_lanes(u);
        for j in 0..L {
            q[j] = (gain[j] * t[j] + k[j] * alpha[j] + q[j]) * inv_l;
        }
    }

    /// Eq. 1 for the `count ≤ L` joints `i … i + count − 1` (0-based) at angles `alpha` (rad)
    /// given directly — the exact chain's `theta_{i+2} − theta_{i+1}` ([`super::exact`]):
    /// `M_{i+j}(alpha[j])` (N m) in lane `j`, the arctangents in SIMD lanes as in [`Joints::laws`].
    #[inline(always)]
    pub fn torques<const L: usize>(&self, i: usize, count: usize, alpha: &[f64; L]) -> [f64; L] {
        let mut u = [0.0; L];
        for j in 0..count {
            u[j] = self.f[i + j] * alpha[j];
        }
        let t = atan_lanes(u);
        let mut out = [0.0; L];
        for j in 0..count {
            out[j] = self.atan_gain[i + j] * t[j] + self.k[i + j] * alpha[j];
        }
        out
    }

    /// [`Joints::laws`] for the last joints `i … N − 1` (1-based, fewer than `L` of them) of a
    /// beam of `n = N` links, in `L` lanes of which the first `N − i` are used.
    #[inline(always)]
    pub fn laws_partial<const L: usize>(
        &self,
        i: usize,
        n: usize,
        p: &[f64],
        inv_l: f64,
        q: &mut [f64],
    ) {
        let (gain, f, k) = (&self.atan_gain[..n - 1], &self.f[..n - 1], &self.k[..n - 1]);
        let lanes = n - i;
        let (mut alpha, mut u) = ([0.0; L], [0.0; L]);
        for j in 0..lanes {
            let ij = i + j;
            alpha[j] = (p[ij + 1] - 2.0 * p[ij] + p[ij - 1]) * inv_l;
            u[j] = f[ij - 1] * alpha[j];
        }
        let t = atan_lanes(u);
        for j in 0..lanes {
            let ij = i + j;
            q[ij] = (gain[ij - 1] * t[j] + k[ij - 1] * alpha[j] + q[ij]) * inv_l;
        }
    }
}

/// Section 3.1's rule for the approximation factor: `f = tan(pi (1 − eps_rel)/2) / alpha_ref`
/// (1/rad), so that the atan law is within `eps_rel` of the ideal preloaded law at `alpha_ref`
/// (rad). The paper prints it as `f = −tan(pi (eps_rel − 1)/2)/alpha`, the same number.
pub fn f_from_tolerance(eps_rel: f64, alpha_ref: f64) -> f64 {
    libm::tan(PI * (1.0 - eps_rel) / 2.0) / alpha_ref
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: JointLaw = JointLaw {
        m0: 1.32,
        k: 9.1875,
        f: 6365.67,
    };

    #[test]
    fn default_f_matches_model_md() {
        let f = f_from_tolerance(0.01, 0.01);
        assert!((f - 6365.67).abs() < 0.01, "f = {f}");
        // and the rule's meaning: the atan part reaches (1 − eps) of the preload at alpha_ref.
        let frac = FRAC_2_PI * (f * 0.01).atan();
        assert!((frac - 0.99).abs() < 1e-12);
    }

    #[test]
    fn torque_is_odd_and_tends_to_preload_plus_linear() {
        for &a in &[1e-5, 1e-3, 0.05, 0.3] {
            assert_eq!(LAW.torque(-a), -LAW.torque(a));
        }
        // far past the stiff zone the law is M0 + k alpha − (2 M0/pi)/(f alpha) + O((f alpha)^-3)
        let a = 0.2;
        let asym = LAW.m0 + LAW.k * a - FRAC_2_PI * LAW.m0 / (LAW.f * a);
        assert!((LAW.torque(a) - asym).abs() < 1e-9);
    }

    #[test]
    fn stiffness_and_potential_are_consistent_derivatives() {
        // central differences: error O(h^2 * third derivative); checked in and out of the stiff zone
        for &a in &[-0.1, -1e-3, -2e-5, 0.0, 3e-5, 1e-4, 5e-3, 0.15] {
            let h = 1e-8;
            let dm = (LAW.torque(a + h) - LAW.torque(a - h)) / (2.0 * h);
            let dv = (LAW.potential(a + h) - LAW.potential(a - h)) / (2.0 * h);
            assert!(
                (dm - LAW.stiffness(a)).abs() <= 1e-5 * LAW.max_stiffness(),
                "a = {a}"
            );
            assert!(
                (dv - LAW.torque(a)).abs() <= 1e-6,
                "a = {a}: {dv} vs {}",
                LAW.torque(a)
            );
        }
        assert_eq!(LAW.potential(0.0), 0.0);
    }

    #[test]
    fn angle_at_inverts_torque() {
        for &m in &[-5.0, -1.32, -0.3, 1e-9, 0.7, 1.31, 1.33, 4.0] {
            let a = LAW.angle_at(m);
            assert!((LAW.torque(a) - m).abs() <= 4.0 * f64::EPSILON * m.abs().max(1.0));
        }
    }
}
