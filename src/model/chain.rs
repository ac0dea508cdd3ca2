//! The O(N) formulation: the same Lagrangian as Eq. 13, written in node heights.
//!
//! With node heights `p = (p_0 … p_N)` (m) — `p_0 = y_l`, `p_k = p_{k−1} + l theta_k` (Eq. 6,
//! linearised) — every quantity of the model is local:
//!
//! ```text
//! theta_k = (p_k − p_{k−1}) / l                  link angle            (Eq. 9)
//! y_k     = (p_{k−1} + p_k) / 2                  barycenter height     (Eq. 6)
//! alpha_i = (p_{i+1} − 2 p_i + p_{i−1}) / l      joint angle, at node i (Eq. 7)
//! ```
//!
//! so the kinetic energy `½ m Σ ẏ_k² + ½ J Σ theta_dot_k²` (Eq. 10) has a constant
//! **tridiagonal** mass matrix, factored once, and the joint forces `Eᵀ M̄(E q) + c0 EᵀE q̇` are a
//! 3-point stencil. One evaluation of the accelerations costs O(N) and allocates nothing.
//!
//! State vector `x` (see [`Layout`]): `[p_0 … p_N, v_0 … v_N, y_m, v_m, E_diss, W_ext, y_H, v_H,
//! F_c_max, theta_max, alpha_max]` — node heights and velocities (m, m/s), the drop mass height
//! and velocity (m, m/s), the energy dissipated so far (J) and the work done on the beam by the
//! external inputs so far (J), integrated with the motion so the energy balance is checked to
//! integration error; the body region's height and velocity (m, m/s); and the running maxima of the
//! contact force (N), of `|theta_k|` and of `|alpha_i|` (rad), which have zero derivative and are
//! updated after every RK4 substep ([`Chain::update_maxima`]).
//!
//! Beyond the paper (issue 11): the ground springs' anchor moves with the robot
//! (`y_base`, `theta_base`, [`Loads`]); a human body region (ISO/TS 15066 Annex A two-body model,
//! [`Contact`]) can hit the tip; each joint can have an end stop ([`Chain::stop_torque`]).

use super::atan::atan_lanes;
use super::joint::JointLaw;
use super::params::{ParamError, Params};
use super::tridiag::MassSolver;
use std::f64::consts::FRAC_2_PI;

/// The inputs, held constant over a communication step: the external loads at the tip (paper's
/// signs, Eq. 4) and the position of the robot that carries the clamp.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// Tip force `T_r` (N); **positive pushes the tip down** (−y), potential `+T_r y_tip`.
    pub t_r: f64,
    /// Tip torque `M_r` (N m); **positive turns the last link clockwise**, potential `+M_r theta_tip`.
    pub m_r: f64,
    /// Height of the anchor of the ground spring `k_gnd_l` (m, +y up): it acts on `y_l − y_base`.
    pub y_base: f64,
    /// Angle of the anchor of the ground spring `k_gnd_r` (rad, counter-clockwise): it acts on
    /// `theta_1 − theta_base`.
    pub theta_base: f64,
}

impl Loads {
    /// Tip loads `T_r` (N), `M_r` (N m) on a base at rest at 0.
    pub fn tip(t_r: f64, m_r: f64) -> Loads {
        Loads {
            t_r,
            m_r,
            ..Loads::default()
        }
    }

    /// Whether the base is displaced (`y_base` or `theta_base` non-zero).
    #[inline]
    pub fn base_moved(&self) -> bool {
        self.y_base != 0.0 || self.theta_base != 0.0
    }
}

/// Positions of the blocks of the state vector for `n` links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of links `N`.
    pub n: usize,
}

impl Layout {
    /// Number of nodes, `N + 1`.
    pub const fn nodes(&self) -> usize {
        self.n + 1
    }
    /// Length of the state vector, `2 (N + 1) + 9`.
    pub const fn dim(&self) -> usize {
        2 * (self.n + 1) + 9
    }
    /// Index of the first node velocity `v_0`.
    pub const fn v(&self) -> usize {
        self.n + 1
    }
    /// Index of the drop-mass height `y_m`.
    pub const fn y_m(&self) -> usize {
        2 * (self.n + 1)
    }
    /// Index of the drop-mass velocity `v_m`.
    pub const fn v_m(&self) -> usize {
        self.y_m() + 1
    }
    /// Index of the dissipated energy `E_diss`.
    pub const fn e_diss(&self) -> usize {
        self.y_m() + 2
    }
    /// Index of the external work `W_ext`.
    pub const fn w_ext(&self) -> usize {
        self.y_m() + 3
    }
    /// Index of the body region's height `y_H` (after the first release's layout, unchanged).
    pub const fn y_h(&self) -> usize {
        self.y_m() + 4
    }
    /// Index of the body region's velocity `v_H` (signed, +y up).
    pub const fn v_h(&self) -> usize {
        self.y_m() + 5
    }
    /// Index of the running maximum of the contact force `F_c` (N).
    pub const fn f_c_max(&self) -> usize {
        self.y_m() + 6
    }
    /// Index of the running maximum of `|theta_k|` over the links (rad).
    pub const fn theta_max(&self) -> usize {
        self.y_m() + 7
    }
    /// Index of the running maximum of `|alpha_i|` over the joints (rad).
    pub const fn alpha_max(&self) -> usize {
        self.y_m() + 8
    }
}

/// The human body region at the tip (ISO/TS 15066 Annex A two-body model), SI units: a point
/// mass moving along y, above the tip, coupled to it by a compression-only linear spring. No
/// gravity acts on it (the Annex's model of a free body part).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Effective mass of the body region `m_H` (kg).
    pub m_h: f64,
    /// Contact stiffness `K_H` (N/m).
    pub k_h: f64,
}

impl Contact {
    /// Contact force `F_c = K_H max(delta, 0)` (N, ≥ 0), `delta = y_tip − y_H` the compression
    /// (m); it pushes the tip down (like `T_r > 0`) and the body up.
    #[inline]
    pub fn force(&self, y_tip: f64, y_h: f64) -> f64 {
        self.k_h * (y_tip - y_h).max(0.0)
    }

    /// Elastic energy of the contact spring, `½ K_H max(delta, 0)²` (J).
    pub fn spring_energy(&self, y_tip: f64, y_h: f64) -> f64 {
        let d = (y_tip - y_h).max(0.0);
        0.5 * self.k_h * d * d
    }
}

/// A switching function of the model: where the right-hand side has a kink, for an event
/// locator. The model switches where its value crosses zero; it is smooth near that root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// The body region's contact spring: `delta = y_tip − y_H` (m); in contact for `delta > 0`.
    Contact,
    /// The end stop of joint `i` (0-based, joint 1 at the clamp): `|alpha_i| − alpha_stop_i`
    /// (rad); engaged for positive values. Smooth near its root because `alpha_stop_i > 0`.
    Stop(usize),
}

/// The built-in impactor of Eq. 14 (MODEL.md's corrected form), SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impactor {
    /// Drop mass `m_d` (kg).
    pub m_d: f64,
    /// Cable stiffness `k_d` (N/m).
    pub k_d: f64,
    /// Cable damping `c_d` (N s/m).
    pub c_d: f64,
    /// Cable rest length `L_d` (m).
    pub l_d: f64,
}

/// Cable state at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cable {
    /// Elongation `e = (y_tip − y_m) − L_d` (m); the cable is slack for `e ≤ 0`.
    pub e: f64,
    /// Elongation rate `ė` (m/s).
    pub e_dot: f64,
    /// Cable force `F_d = max(0, k_d e + c_d ė)` for `e > 0`, else 0 (N); it pulls the tip down.
    pub f_d: f64,
    /// Power dissipated in the cable, `(F_d − k_d max(e, 0)) ė` (W, ≥ 0).
    pub dissipation: f64,
}

/// Regime of the pull-only cable: which smooth piece of its law (Eq. 14 corrected) applies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CableRegime {
    /// `e ≤ 0`: no force.
    #[default]
    Slack,
    /// `e > 0` and `k_d e + c_d ė > 0`: the force `k_d e + c_d ė` pulls the tip down.
    Pulling,
    /// `e > 0` but `k_d e + c_d ė ≤ 0`: the damper would push, the cable cannot; no force.
    Clipped,
}

/// The regimes of every piecewise law of the model, the discrete mode that event location
/// freezes over each smooth piece ([`crate::integrate::SwitchedSystem`]).
///
/// **Extension point.** A new piecewise element adds, in the same way as the cable: a field
/// here (for a compression-only contact at the tip, in contact or not; for joint end stops, one
/// regime per joint, free / beyond the upper stop / beyond the lower one, in a `Vec` sized once
/// by the [`crate::integrate::Simulation`]); its sign test to [`Chain::regimes_at`]; its
/// guards, the exact inequalities of that sign test, to [`Chain::guards`] and
/// [`Chain::guard_count`] (contact: `δ` in contact, `−δ` out of it; a stop: `α_stop − |α|` free,
/// `α − α_stop` or `−α − α_stop` engaged); and its law with the regime frozen, continued smoothly
/// past the switch (`K δ` in contact even at `δ < 0`), to [`Chain::derivative_in`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Regimes {
    /// The impactor's cable (`Slack` without the impactor).
    pub cable: CableRegime,
    /// The body region's contact spring: compressed (`y_tip − y_H > 0`) or not.
    pub contact: bool,
    /// Each joint's end stop (empty when no joint has one), joint 1 first.
    pub stops: Vec<StopRegime>,
}

/// Regime of a joint's end stop (issue 11): which piece of `k_stop (|alpha| − alpha_stop)
/// sign(alpha)` applies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StopRegime {
    /// `|alpha| ≤ alpha_stop` (or no stop): no torque.
    #[default]
    Free,
    /// `alpha > alpha_stop`: `k_stop (alpha − alpha_stop)`.
    Upper,
    /// `alpha < −alpha_stop`: `k_stop (alpha + alpha_stop)`.
    Lower,
}

impl Impactor {
    /// The regime the cable law gives at elongation `e` (m) and rate `e_dot` (m/s).
    #[inline]
    pub fn regime(&self, e: f64, e_dot: f64) -> CableRegime {
        if e <= 0.0 {
            CableRegime::Slack
        } else if self.k_d * e + self.c_d * e_dot > 0.0 {
            CableRegime::Pulling
        } else {
            CableRegime::Clipped
        }
    }

    /// The two guards of `regime` at elongation `e` (m) and rate `e_dot` (m/s): both ≥ 0 exactly
    /// while [`Impactor::regime`] gives `regime` (up to the boundary itself), so a guard turning
    /// negative is a switch. Slack: `−e` (and a constant 1); pulling: `e`, `k_d e + c_d ė`;
    /// clipped: `e`, `−(k_d e + c_d ė)` (m and N).
    #[inline]
    pub fn guards(&self, regime: CableRegime, e: f64, e_dot: f64) -> [f64; 2] {
        let pull = self.k_d * e + self.c_d * e_dot;
        match regime {
            CableRegime::Slack => [-e, 1.0],
            CableRegime::Pulling => [e, pull],
            CableRegime::Clipped => [e, -pull],
        }
    }

    /// The cable law within `regime`, continued smoothly past the regime's bounds (no sign test):
    /// what a frozen regime integrates, so that an RK4 stage overshooting a switch stays on one
    /// smooth piece. Equal to [`Impactor::cable`] wherever [`Impactor::regime`] gives `regime`.
    #[inline]
    pub fn cable_in(
        &self,
        regime: CableRegime,
        y_tip: f64,
        v_tip: f64,
        y_m: f64,
        v_m: f64,
    ) -> Cable {
        let e = y_tip - y_m - self.l_d;
        let e_dot = v_tip - v_m;
        let (f_d, stored) = match regime {
            CableRegime::Slack => (0.0, 0.0),
            CableRegime::Pulling => (self.k_d * e + self.c_d * e_dot, self.k_d * e),
            CableRegime::Clipped => (0.0, self.k_d * e),
        };
        Cable {
            e,
            e_dot,
            f_d,
            dissipation: (f_d - stored) * e_dot,
        }
    }

    /// The pull-only cable law (Eq. 14 corrected: the cable only pulls, `c_d` included).
    #[inline]
    pub fn cable(&self, y_tip: f64, v_tip: f64, y_m: f64, v_m: f64) -> Cable {
        let e = y_tip - y_m - self.l_d;
        let e_dot = v_tip - v_m;
        let f_d = if e > 0.0 {
            (self.k_d * e + self.c_d * e_dot).max(0.0)
        } else {
            0.0
        };
        let stored = self.k_d * e.max(0.0);
        Cable {
            e,
            e_dot,
            f_d,
            dissipation: (f_d - stored) * e_dot,
        }
    }
}

/// The largest `N` with its own compiled copy of the derivative ([`Chain::derivative`]).
const SMALL_N_MAX: usize = 8;

/// The beam's precomputed O(N) operators: joint coefficients and the factored mass matrix.
#[derive(Clone, Debug)]
pub struct Chain {
    n: usize,
    l: f64,
    inv_l: f64,
    m: f64,
    j: f64,
    c0: f64,
    g: f64,
    k_gnd_l: f64,
    k_gnd_r: f64,
    /// `2 M0_i / pi` (N m), per joint.
    atan_gain: Vec<f64>,
    /// `f_i` (1/rad), per joint.
    f: Vec<f64>,
    /// `k_i` (N m/rad), per joint.
    k: Vec<f64>,
    /// Off-diagonal of the node mass matrix, `m/4 − J/l²` (kg).
    mass_off: f64,
    /// Diagonal of the node mass matrix (kg).
    mass_diag: Vec<f64>,
    /// The mass matrix's solver (its inverse for a small beam, else factored from both ends).
    mass_factors: MassSolver,
    impactor: Option<Impactor>,
    contact: Option<Contact>,
    /// `alpha_stop_i` (rad), per joint; 0 = no stop.
    alpha_stop: Vec<f64>,
    /// `k_stop` (N m/rad).
    k_stop: f64,
    /// Whether any joint has a stop (so the stop pass of [`Chain::forces`] runs).
    has_stops: bool,
}

impl Chain {
    /// Builds the operators from validated parameters; refuses invalid ones.
    pub fn new(p: &Params) -> Result<Chain, ParamError> {
        p.validate()?;
        let n = p.n;
        let a = 0.25 * p.m;
        let b = p.j / (p.l * p.l);
        // Each link k (nodes k−1, k) adds [[a+b, a−b], [a−b, a+b]] to the node mass matrix.
        let mut mass_diag = vec![2.0 * (a + b); n + 1];
        mass_diag[0] = a + b;
        mass_diag[n] = a + b;
        let mass_off = a - b;
        // positive definite for every m, J > 0 in exact arithmetic (see NotPositiveDefinite),
        // but in double precision a term can overflow or swamp the other
        let mass_factors =
            MassSolver::new(&mass_diag, mass_off).map_err(|_| ParamError::MassSingular {
                // the parameter of the term that overflows or swamps the other
                name: if b <= a {
                    "m"
                } else if (p.l * p.l).is_normal() {
                    "J"
                } else {
                    "l"
                },
                m: p.m,
                j: p.j,
                l: p.l,
            })?;
        Ok(Chain {
            n,
            l: p.l,
            inv_l: 1.0 / p.l,
            m: p.m,
            j: p.j,
            c0: p.c0,
            g: p.g,
            k_gnd_l: p.k_gnd_l,
            k_gnd_r: p.k_gnd_r,
            atan_gain: p.m0.iter().map(|m0| FRAC_2_PI * m0).collect(),
            f: p.f.clone(),
            k: p.k.clone(),
            mass_off,
            mass_diag,
            mass_factors,
            impactor: p.impactor.then_some(Impactor {
                m_d: p.m_d,
                k_d: p.k_d,
                c_d: p.c_d,
                l_d: p.l_d,
            }),
            contact: p.contact.then_some(Contact {
                m_h: p.m_h,
                k_h: p.k_h,
            }),
            alpha_stop: p.alpha_stop.clone(),
            k_stop: p.k_stop,
            has_stops: p.has_stops(),
        })
    }

    /// Number of links `N`.
    pub fn links(&self) -> usize {
        self.n
    }

    /// Layout of the state vector.
    pub fn layout(&self) -> Layout {
        Layout { n: self.n }
    }

    /// The impactor, if switched on.
    pub fn impactor(&self) -> Option<&Impactor> {
        self.impactor.as_ref()
    }

    /// The body region at the tip, if switched on.
    pub fn contact(&self) -> Option<&Contact> {
        self.contact.as_ref()
    }

    /// Whether any joint has an end stop.
    pub fn has_stops(&self) -> bool {
        self.has_stops
    }

    /// End-stop torque of joint `i` (0-based) at angle `alpha` (N m), same sign as `alpha`:
    /// `k_stop (|alpha| − alpha_stop_i) sign(alpha)` beyond the stop, else 0 (also without a
    /// stop). It adds to `M_i(alpha)` of Eq. 1; potential [`Chain::stop_potential`].
    #[inline]
    pub fn stop_torque(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        let excess = alpha.abs() - stop;
        if stop > 0.0 && excess > 0.0 {
            self.k_stop * excess.copysign(alpha)
        } else {
            0.0
        }
    }

    /// End-stop torque of joint `i` in `regime`, continued past the stop (N m): what a frozen
    /// regime integrates; equal to [`Chain::stop_torque`] where the sign test gives `regime`.
    #[inline]
    pub fn stop_torque_in(&self, regime: StopRegime, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        match regime {
            StopRegime::Free => 0.0,
            StopRegime::Upper => self.k_stop * (alpha - stop),
            StopRegime::Lower => self.k_stop * (alpha + stop),
        }
    }

    /// The regime of joint `i`'s end stop at `alpha` (its sign test).
    pub fn stop_regime(&self, i: usize, alpha: f64) -> StopRegime {
        let stop = self.alpha_stop[i];
        if stop > 0.0 && alpha.abs() - stop > 0.0 {
            if alpha > 0.0 {
                StopRegime::Upper
            } else {
                StopRegime::Lower
            }
        } else {
            StopRegime::Free
        }
    }

    /// Potential of joint `i`'s end stop, `½ k_stop (|alpha| − alpha_stop_i)²` beyond it (J).
    pub fn stop_potential(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        let excess = alpha.abs() - stop;
        if stop > 0.0 && excess > 0.0 {
            0.5 * self.k_stop * excess * excess
        } else {
            0.0
        }
    }

    /// Tangent stiffness of joint `i`'s end stop at `alpha` (N m/rad): `k_stop` beyond it, else 0.
    pub fn stop_stiffness(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        if stop > 0.0 && alpha.abs() > stop {
            self.k_stop
        } else {
            0.0
        }
    }

    /// The model's switching functions, in order: the contact spring (if `contact` is on), then
    /// the end stop of every joint that has one, by joint number.
    pub fn switches(&self) -> Vec<Switch> {
        let contact = self.contact.map(|_| Switch::Contact);
        let stops = (0..self.n - 1)
            .filter(|&i| self.alpha_stop[i] > 0.0)
            .map(Switch::Stop);
        contact.into_iter().chain(stops).collect()
    }

    /// Value of switching function `s` at state `x` (see [`Switch`]): `y_tip − y_H` (m) for
    /// the contact, `|alpha_i| − alpha_stop_i` (rad) for a stop.
    pub fn switching_value(&self, s: Switch, x: &[f64]) -> f64 {
        let n = self.n;
        match s {
            Switch::Contact => x[n] - x[self.layout().y_h()],
            Switch::Stop(i) => {
                let alpha = (x[i + 2] - 2.0 * x[i + 1] + x[i]) * self.inv_l;
                alpha.abs() - self.alpha_stop[i]
            }
        }
    }

    /// Writes the value of every switching function of [`Chain::switches`] at `x` into `out`.
    pub fn switching_values(&self, x: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.switches()
                .into_iter()
                .map(|s| self.switching_value(s, x)),
        );
    }

    /// Law of joint `i` (0-based, joint 1 of the paper at `i = 0`).
    pub fn joint(&self, i: usize) -> JointLaw {
        JointLaw {
            m0: self.atan_gain[i] / FRAC_2_PI,
            k: self.k[i],
            f: self.f[i],
        }
    }

    /// Node mass matrix times a vector, `y = M_p x` (tridiagonal, kg · units of x).
    pub fn mass_times(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n;
        for kk in 0..=n {
            let mut s = self.mass_diag[kk] * x[kk];
            if kk > 0 {
                s += self.mass_off * x[kk - 1];
            }
            if kk < n {
                s += self.mass_off * x[kk + 1];
            }
            y[kk] = s;
        }
    }

    /// Solves `M_p x = b` in place with the precomputed [`MassSolver`] (O(N), no allocation).
    #[inline]
    pub fn solve_mass(&self, b: &mut [f64]) {
        self.solve_mass_n(self.n, b)
    }

    /// [`Chain::solve_mass`] for `n = N` given by the caller, so that a constant `n` unrolls.
    #[inline(always)]
    fn solve_mass_n(&self, n: usize, b: &mut [f64]) {
        self.mass_factors.solve(n, b)
    }

    /// Generalised forces on the nodes, `Q = −∂V/∂p − ∂R/∂ṗ` (N), for node heights `p`,
    /// velocities `v`, a total downward tip force `t_tip` (N) and tip torque `m_r` (N m).
    /// Returns the power dissipated in the joint dampers, `c0 Σ alpha_dot_i²` (W).
    #[inline]
    pub fn forces(&self, p: &[f64], v: &[f64], t_tip: f64, m_r: f64, q: &mut [f64]) -> f64 {
        self.forces_in(self.n, p, v, t_tip, m_r, q, None)
    }

    /// [`Chain::forces`] for `n = N` given by the caller (so that a constant `n` unrolls), with
    /// the end stops' sign tests (`regimes = None`) or their regimes frozen (see
    /// [`Chain::derivative_in`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn forces_in(
        &self,
        n: usize,
        p: &[f64],
        v: &[f64],
        t_tip: f64,
        m_r: f64,
        q: &mut [f64],
        regimes: Option<&Regimes>,
    ) -> f64 {
        let (p, v, q) = (&p[..=n], &v[..=n], &mut q[..=n]);
        let inv_l = self.inv_l;
        let c0 = self.c0;
        // Gravity (Eq. 13's (AB)ᵀ mu g): each link's weight m g splits half to each of its nodes.
        let w = self.m * self.g;
        // Joint i (1-based) sits at node i; s_i = (M_i(alpha_i) + c0 alpha_dot_i)/l enters
        // nodes i−1, i, i+1 with weights −1, +2, −1 (Eq. 13's Eᵀ M̄(E q) + S q̇). Three passes
        // with q[i] holding joint i's partial results: a single fused loop invites LLVM to
        // pair the alpha and alpha_dot stencils into 2-lane vectors, whose shuffles and spills
        // around the atan call cost ≈ 15 % at N = 6 (benches/rk4.rs). Same arithmetic either way.
        // (1) dampers, c0 alpha_dot_i, and their power
        // The power is summed in four lanes, joint i into lane (i − 1) mod 4: one running sum
        // is a loop-carried chain of additions (one add latency per joint, ≈ 20 % of an RK4
        // step at N = 600); four let them overlap. A fixed order, so the same bits every run.
        const POWER_LANES: usize = 4;
        let mut power = [0.0f64; POWER_LANES];
        let dampers = &mut q[1..n];
        let mut blocks = dampers.chunks_exact_mut(POWER_LANES);
        let mut first = 0; // joint first + 1 is the block's first
        for block in &mut blocks {
            // v3 windows of the block: v_{i−1} … v_{i+4}
            let v6 = &v[first..first + POWER_LANES + 2];
            for (j, q_i) in block.iter_mut().enumerate() {
                let alpha_dot = (v6[j + 2] - 2.0 * v6[j + 1] + v6[j]) * inv_l;
                let damping = c0 * alpha_dot;
                power[j] += damping * alpha_dot;
                *q_i = damping;
            }
            first += POWER_LANES;
        }
        let tail = blocks.into_remainder();
        for ((j, q_i), v3) in tail.iter_mut().enumerate().zip(v[first..].windows(3)) {
            let alpha_dot = (v3[2] - 2.0 * v3[1] + v3[0]) * inv_l;
            let damping = c0 * alpha_dot;
            power[j] += damping * alpha_dot;
            *q_i = damping;
        }
        let power = (power[0] + power[1]) + (power[2] + power[3]);
        // (2) joint laws, Eq. 1: s_i = (M_i(alpha_i) + c0 alpha_dot_i)/l, eight joints at a
        // time so that their arctangents run as four SIMD pairs whose divisions overlap
        // (model::atan), and a block of joints at tiny angles costs almost nothing
        let mut i = 1;
        while i + 8 <= n {
            self.joint_laws::<8>(i, p, q);
            i += 8;
        }
        if i < n {
            // the last, partial block, as many lanes used as joints are left: six lanes (three
            // SIMD pairs) when they suffice, as for the paper's 5 joints, else eight (at a
            // run-time N a branch here made N = 6 slower; a compile-time N folds it away)
            if n - i <= 6 {
                self.joint_laws_partial::<6>(i, n, p, q);
            } else {
                self.joint_laws_partial::<8>(i, n, p, q);
            }
        }
        // (2b) end stops (issue 11): k_stop (|alpha_i| − alpha_stop_i) sign(alpha_i) adds to
        // M_i beyond a stop; skipped entirely when no joint has one
        if self.has_stops {
            for i in 1..n {
                let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * inv_l;
                let stop = match regimes {
                    None => self.stop_torque(i - 1, alpha),
                    Some(r) => self.stop_torque_in(r.stops[i - 1], i - 1, alpha),
                };
                if stop != 0.0 {
                    q[i] += stop * inv_l;
                }
            }
        }
        // (3) the stencil Eᵀ, in place, plus each link's weight halved onto its two nodes
        let mut s_prev = 0.0; // s_{i−1}
        let mut s_cur = 0.0; // s_i, for the node being assembled
        let (q_0, joints) = q.split_first_mut().expect("N + 1 nodes");
        // `node` is node i−1 while q_i (joint i's s_i) is read: references rather than
        // indices, so the general (run-time N) copy has no bounds checks. Node i−1 is written
        // whole once s_i is known, its own weight `weight` plus the stencil: no store is read
        // back (a read-modify-write of node i−1 right after storing it waits on
        // store-to-load forwarding every joint)
        let mut weight = -0.5 * w; // node i−1's share of the links' weight
        let mut node = q_0;
        for q_i in &mut joints[..n - 1] {
            let s = *q_i;
            *node = weight + (2.0 * s_cur - s_prev - s);
            s_prev = s_cur;
            s_cur = s;
            weight = -w;
            node = q_i;
        }
        *node = weight + (2.0 * s_cur - s_prev);
        q[n] = -0.5 * w - s_cur;
        // Ground springs (Eq. 15): k_gnd_l on y_l = p_0, k_gnd_r on theta_1 = (p_1 − p_0)/l.
        let r = self.k_gnd_r * (p[1] - p[0]) * inv_l * inv_l;
        q[0] += r - self.k_gnd_l * p[0];
        q[1] -= r;
        // Tip loads (Eq. 12, 14): potential T y_tip + M_r theta_tip, theta_tip = (p_N − p_{N−1})/l.
        let mr = m_r * inv_l;
        q[n] -= t_tip + mr;
        q[n - 1] += mr;
        power
    }

    /// Step (2) of [`Chain::forces`] for the `L` joints `i … i + L − 1` (1-based, `i + L ≤ N`):
    /// `q[j] ← (M_j(alpha_j) + q[j])/l` with `q[j]` holding `c0 alpha_dot_j` (Eq. 1). Fixed-size
    /// windows of `p`, `q` and the joint coefficients, so the lanes need no bounds checks.
    #[inline(always)]
    fn joint_laws<const L: usize>(&self, i: usize, p: &[f64], q: &mut [f64]) {
        let inv_l = self.inv_l;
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

    /// Step (2) of [`Chain::forces`] for the last joints `i … N − 1` (1-based, fewer than `L`
    /// of them), in `L` lanes of which the first `N − i` are used.
    #[inline(always)]
    fn joint_laws_partial<const L: usize>(&self, i: usize, n: usize, p: &[f64], q: &mut [f64]) {
        let inv_l = self.inv_l;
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

    /// Adds the pull of the ground springs' moved anchor (Eq. 15 with `k_gnd_l` on
    /// `y_l − y_base`, `k_gnd_r` on `theta_1 − theta_base`) to the node forces `q` (N); nothing
    /// when the base is at 0, so a fixed clamp computes exactly what it did before.
    #[inline]
    pub fn add_base_forces(&self, loads: Loads, q: &mut [f64]) {
        if loads.base_moved() {
            let r = self.k_gnd_r * loads.theta_base * self.inv_l;
            q[0] += self.k_gnd_l * loads.y_base - r;
            q[1] += r;
        }
    }

    /// The reaction the link puts on the robot through the ground springs at state `x`:
    /// `(F_base, M_base)` with `F_base = −k_gnd_l (y_l − y_base)` (N, **positive pushes the
    /// robot down**, like `T_r`) and `M_base = −k_gnd_r (theta_1 − theta_base)` (N m,
    /// **positive turns the robot clockwise**, like `M_r`). At rest: `N m g + T_r` and the
    /// bending moment at the clamp.
    pub fn base_reaction(&self, x: &[f64], loads: Loads) -> (f64, f64) {
        let theta_1 = (x[1] - x[0]) * self.inv_l;
        (
            -self.k_gnd_l * (x[0] - loads.y_base),
            -self.k_gnd_r * (theta_1 - loads.theta_base),
        )
    }

    /// Contact force `F_c` (N, ≥ 0) at state `x`; 0 without the body region.
    pub fn contact_force(&self, x: &[f64]) -> f64 {
        match &self.contact {
            Some(c) => c.force(x[self.n], x[self.layout().y_h()]),
            None => 0.0,
        }
    }

    /// Time derivative of the state `x` under `loads` (see the module doc for the layout).
    ///
    /// Small beams (`N ≤ 8`, the paper's rig among them) run a copy of the evaluation compiled
    /// for their `N`: every loop has a known trip count, so LLVM unrolls it and drops the
    /// bounds checks. The arithmetic, and so every bit of the result, is the same for all `N`.
    #[inline]
    pub fn derivative(&self, x: &[f64], loads: Loads, dx: &mut [f64]) {
        self.derivative_sized(x, loads, None, dx)
    }

    /// [`Chain::derivative_with`] for this beam's `N`: a copy compiled for each `N ≤ 8`.
    #[inline(always)]
    fn derivative_sized(&self, x: &[f64], loads: Loads, regimes: Option<&Regimes>, dx: &mut [f64]) {
        match self.n {
            2 => self.derivative_with::<2>(x, loads, regimes, dx),
            3 => self.derivative_with::<3>(x, loads, regimes, dx),
            4 => self.derivative_with::<4>(x, loads, regimes, dx),
            5 => self.derivative_with::<5>(x, loads, regimes, dx),
            6 => self.derivative_with::<6>(x, loads, regimes, dx),
            7 => self.derivative_with::<7>(x, loads, regimes, dx),
            8 => self.derivative_with::<8>(x, loads, regimes, dx),
            _ => self.derivative_with::<0>(x, loads, regimes, dx),
        }
    }

    /// [`Chain::derivative`] compiled for `N` links (`N = 0`: any number), for an integrator
    /// that picks `N` once per interval rather than once per evaluation. `N` must be 0 or `N`.
    #[inline(always)]
    pub(crate) fn derivative_for<const N: usize>(&self, x: &[f64], loads: Loads, dx: &mut [f64]) {
        debug_assert!(N == 0 || N == self.n);
        self.derivative_with::<N>(x, loads, None, dx)
    }

    /// [`Chain::derivative_in`] compiled for `N` links (`N = 0`: any number), as
    /// [`Chain::derivative_for`].
    #[inline(always)]
    pub(crate) fn derivative_in_for<const N: usize>(
        &self,
        x: &[f64],
        loads: Loads,
        regimes: &Regimes,
        dx: &mut [f64],
    ) {
        debug_assert!(N == 0 || N == self.n);
        self.derivative_with::<N>(x, loads, Some(regimes), dx)
    }

    /// [`Chain::update_maxima`] compiled for `N` links (`N = 0`: any number), as
    /// [`Chain::derivative_for`].
    #[inline(always)]
    pub(crate) fn update_maxima_for<const N: usize>(&self, x: &mut [f64]) {
        debug_assert!(N == 0 || N == self.n);
        self.update_maxima_n(if N == 0 { self.n } else { N }, x)
    }

    /// Time derivative of `x` under `loads` with every piecewise law frozen in `regimes`
    /// (each continued smoothly past its switches; see [`Impactor::cable_in`],
    /// [`Chain::stop_torque_in`]; a frozen contact pushes `K_H (y_tip − y_H)` at any sign).
    #[inline]
    pub fn derivative_in(&self, x: &[f64], loads: Loads, regimes: &Regimes, dx: &mut [f64]) {
        self.derivative_sized(x, loads, Some(regimes), dx)
    }

    /// The regimes the laws give at state `x` (their sign tests); sizes `regimes.stops` once.
    pub fn regimes_at(&self, x: &[f64], regimes: &mut Regimes) {
        let (n, lay) = (self.n, self.layout());
        regimes.cable = match &self.impactor {
            Some(imp) => {
                let c = self.cable(x);
                imp.regime(c.e, c.e_dot)
            }
            None => CableRegime::Slack,
        };
        regimes.contact = self.contact.is_some() && x[n] - x[lay.y_h()] > 0.0;
        if self.has_stops {
            regimes.stops.resize(n - 1, StopRegime::Free);
            for i in 0..n - 1 {
                let alpha = (x[i + 2] - 2.0 * x[i + 1] + x[i]) * self.inv_l;
                regimes.stops[i] = self.stop_regime(i, alpha);
            }
        }
    }

    /// Number of guards [`Chain::guards`] writes: 2 for the impactor's cable, 1 for the contact,
    /// 1 per joint when any joint has an end stop.
    pub fn guard_count(&self) -> usize {
        let stops = if self.has_stops { self.n - 1 } else { 0 };
        2 * usize::from(self.impactor.is_some()) + usize::from(self.contact.is_some()) + stops
    }

    /// The guards of `regimes` at state `x` into `g` ([`Chain::guard_count`] values, cable,
    /// contact, stops in that order): each ≥ 0 while its law stays in its regime, the exact
    /// inequality of its sign test; one turning negative is a switch. Cable: see
    /// [`Impactor::guards`]; contact: `δ = y_tip − y_H` compressed, `−δ` not (m); a stop:
    /// `alpha_stop − |alpha|` free (1 without a stop), `alpha − alpha_stop` upper,
    /// `−alpha − alpha_stop` lower (rad).
    #[inline]
    pub fn guards(&self, x: &[f64], regimes: &Regimes, g: &mut [f64]) {
        let (n, lay) = (self.n, self.layout());
        let mut at = 0;
        if let Some(imp) = &self.impactor {
            let e = x[n] - x[lay.y_m()] - imp.l_d;
            let e_dot = x[lay.v() + n] - x[lay.v_m()];
            g[..2].copy_from_slice(&imp.guards(regimes.cable, e, e_dot));
            at = 2;
        }
        if self.contact.is_some() {
            let delta = x[n] - x[lay.y_h()];
            g[at] = if regimes.contact { delta } else { -delta };
            at += 1;
        }
        if self.has_stops {
            for i in 0..n - 1 {
                let (stop, alpha) = (
                    self.alpha_stop[i],
                    (x[i + 2] - 2.0 * x[i + 1] + x[i]) * self.inv_l,
                );
                g[at + i] = match regimes.stops[i] {
                    StopRegime::Free if stop > 0.0 => stop - alpha.abs(),
                    StopRegime::Free => 1.0,
                    StopRegime::Upper => alpha - stop,
                    StopRegime::Lower => -alpha - stop,
                };
            }
        }
    }

    /// [`Chain::derivative`] with the laws' sign tests (`regimes = None`) or their regimes
    /// frozen, compiled for `N` links, or for any number of links when `N = 0`.
    #[inline(always)]
    fn derivative_with<const N: usize>(
        &self,
        x: &[f64],
        loads: Loads,
        regimes: Option<&Regimes>,
        dx: &mut [f64],
    ) {
        const { assert!(N <= SMALL_N_MAX, "a compiled copy only for small N") };
        let n = if N == 0 { self.n } else { N };
        let lay = Layout { n };
        let (pv, ext) = x.split_at(lay.y_m());
        let (p, v) = pv.split_at(n + 1);
        let (dpv, dext) = dx.split_at_mut(lay.y_m());
        let (dp, a) = dpv.split_at_mut(n + 1);
        dp.copy_from_slice(v);
        let (y_m, v_m, y_h, v_h) = (ext[0], ext[1], ext[4], ext[5]);
        let (cable, dv_m) = match &self.impactor {
            Some(imp) => {
                let c = match regimes {
                    None => imp.cable(p[n], v[n], y_m, v_m),
                    Some(r) => imp.cable_in(r.cable, p[n], v[n], y_m, v_m),
                };
                (c, c.f_d / imp.m_d - self.g)
            }
            None => (Cable::default(), 0.0),
        };
        let mut t_tip = loads.t_r + cable.f_d;
        // the body region (ISO/TS 15066 Annex A): F_c pushes the tip down and the body up
        let (dy_h, dv_h) = match &self.contact {
            Some(c) => {
                let f_c = match regimes {
                    None => c.force(p[n], y_h),
                    Some(r) if r.contact => c.k_h * (p[n] - y_h),
                    Some(_) => 0.0,
                };
                t_tip += f_c;
                (v_h, f_c / c.m_h)
            }
            None => (0.0, 0.0),
        };
        let joint_power = if N == 0 {
            let power = self.forces_in(n, p, v, t_tip, loads.m_r, a, regimes);
            self.add_base_forces(loads, a);
            self.solve_mass_n(n, a);
            power
        } else {
            // A small beam's forces and accelerations in a local array: every index is a
            // constant here, so the compiler keeps the whole evaluation in registers instead
            // of storing each pass's results into `a` and loading them back in the next
            // (store-to-load forwarding on the critical path of every pass). The same
            // operations, so the same bits.
            let mut q = [0.0; SMALL_N_MAX + 1];
            let q = &mut q[..=n];
            let power = self.forces_in(n, p, v, t_tip, loads.m_r, q, regimes);
            self.add_base_forces(loads, q);
            self.solve_mass_n(n, q);
            a.copy_from_slice(q);
            power
        };
        let omega_tip = (v[n] - v[n - 1]) * self.inv_l;
        dext[0] = if self.impactor.is_some() { v_m } else { 0.0 };
        dext[1] = dv_m;
        dext[2] = joint_power + cable.dissipation;
        dext[3] = -loads.t_r * v[n] - loads.m_r * omega_tip;
        dext[4] = dy_h;
        dext[5] = dv_h;
        // the running maxima change only between substeps (Chain::update_maxima)
        dext[6..9].iter_mut().for_each(|d| *d = 0.0);
    }

    /// Raises the running maxima in `x` (`F_c_max`, `theta_max`, `alpha_max`) to the values at
    /// the state `x` itself; O(N), called after every RK4 substep. `theta_k = Δp_k/l`,
    /// `alpha_i = Δ²p_i/l` (Eq. 7, 9): the largest differences are found first and scaled once
    /// (rounding is monotone, so this is the largest of the scaled values exactly).
    #[inline]
    pub fn update_maxima(&self, x: &mut [f64]) {
        // a copy compiled for each small N, as in Chain::derivative
        match self.n {
            2 => self.update_maxima_n(2, x),
            3 => self.update_maxima_n(3, x),
            4 => self.update_maxima_n(4, x),
            5 => self.update_maxima_n(5, x),
            6 => self.update_maxima_n(6, x),
            7 => self.update_maxima_n(7, x),
            8 => self.update_maxima_n(8, x),
            n => self.update_maxima_n(n, x),
        }
    }

    /// [`Chain::update_maxima`] for `n = N` given by the caller.
    #[inline(always)]
    fn update_maxima_n(&self, n: usize, x: &mut [f64]) {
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
        let lanes_max =
            |m: [f64; LANES]| m.into_iter().fold(m[0], |a, b| if b > a { b } else { a });
        let (d_max, d2_max) = (lanes_max(d_max), lanes_max(d2_max));
        if let Some(c) = &self.contact {
            let f_c = c.force(p[n], x[lay.y_h()]);
            x[lay.f_c_max()] = x[lay.f_c_max()].max(f_c);
        }
        x[lay.theta_max()] = x[lay.theta_max()].max(d_max * self.inv_l);
        x[lay.alpha_max()] = x[lay.alpha_max()].max(d2_max * self.inv_l);
    }

    /// The cable at state `x` (slack and zero when the impactor is off).
    pub fn cable(&self, x: &[f64]) -> Cable {
        let lay = self.layout();
        match &self.impactor {
            Some(imp) => imp.cable(x[self.n], x[lay.v() + self.n], x[lay.y_m()], x[lay.v_m()]),
            None => Cable::default(),
        }
    }

    /// Energies at state `x` with the base at 0 (J); see [`Energies`].
    pub fn energies(&self, x: &[f64]) -> Energies {
        self.energies_at(x, Loads::default())
    }

    /// Energies at state `x` with the ground springs anchored at the base of `loads` (J).
    pub fn energies_at(&self, x: &[f64], loads: Loads) -> Energies {
        let lay = self.layout();
        let n = self.n;
        let (p, v) = (&x[..=n], &x[lay.v()..lay.v() + n + 1]);
        let (mut kinetic, mut gravity) = (0.0, 0.0);
        for kk in 1..=n {
            let yd = 0.5 * (v[kk - 1] + v[kk]);
            let td = (v[kk] - v[kk - 1]) * self.inv_l;
            kinetic += 0.5 * (self.m * yd * yd + self.j * td * td);
            gravity += self.m * self.g * 0.5 * (p[kk - 1] + p[kk]);
        }
        let joints = (1..n)
            .map(|i| {
                let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * self.inv_l;
                self.joint(i - 1).potential(alpha) + self.stop_potential(i - 1, alpha)
            })
            .sum();
        let theta_1 = (p[1] - p[0]) * self.inv_l;
        let (dy, dt) = (p[0] - loads.y_base, theta_1 - loads.theta_base);
        let ground = 0.5 * self.k_gnd_l * dy * dy + 0.5 * self.k_gnd_r * dt * dt;
        let impactor = match &self.impactor {
            Some(imp) => {
                let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
                kinetic += 0.5 * imp.m_d * v_m * v_m;
                let e = self.cable(x).e.max(0.0);
                0.5 * imp.k_d * e * e + imp.m_d * self.g * y_m
            }
            None => 0.0,
        };
        let (contact_spring, contact_kinetic) = match &self.contact {
            Some(c) => {
                let v_h = x[lay.v_h()];
                let ke = 0.5 * c.m_h * v_h * v_h;
                kinetic += ke;
                (c.spring_energy(p[n], x[lay.y_h()]), ke)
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
    pub fn rk4_stability_limit(&self) -> f64 {
        // The cable couples the tip and the drop mass; `k_d |x_tip − x_m|² ≤ 2 k_d (|x_tip|² +
        // |x_m|²)` bounds its share by 2 k_d on the tip node or 2 k_d/m_d on the drop mass alone.
        let (mut k_tip, c_tip, drop_mode) = match &self.impactor {
            Some(imp) => (
                2.0 * imp.k_d,
                2.0 * imp.c_d,
                (2.0 * imp.k_d / imp.m_d, 2.0 * imp.c_d / imp.m_d),
            ),
            None => (0.0, 0.0, (0.0, 0.0)),
        };
        // the contact spring likewise: 2 K_H on the tip node, or 2 K_H/m_H on the body alone
        let body_mode = match &self.contact {
            Some(c) => {
                k_tip += 2.0 * c.k_h;
                2.0 * c.k_h / c.m_h
            }
            None => 0.0,
        };
        let omega2 = self
            .top_eigenvalue(|x, y| self.stiffness_times(x, k_tip, y))
            .max(drop_mode.0)
            .max(body_mode);
        let sigma = self
            .top_eigenvalue(|x, y| self.damping_times(x, c_tip, y))
            .max(drop_mode.1);
        rk4_limit_bounded(omega2, sigma)
    }

    /// Largest eigenvalue of `M⁻¹ A` for a symmetric positive semidefinite `A` given as the
    /// product `apply(x, y): y = A x`, by power iteration (Rayleigh quotient, 1/s² or 1/s).
    fn top_eigenvalue(&self, apply: impl Fn(&[f64], &mut [f64])) -> f64 {
        let n = self.n;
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
            self.mass_times(&x, &mut mx);
            let rq = dot(&x, &ax) / dot(&x, &mx);
            // next iterate: M⁻¹ A x, normalised to unit max-norm
            self.solve_mass(&mut ax);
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
    fn stiffness_times(&self, x: &[f64], k_tip: f64, y: &mut [f64]) {
        let n = self.n;
        y[..=n].iter_mut().for_each(|v| *v = 0.0);
        let il2 = self.inv_l * self.inv_l;
        for i in 1..n {
            let kmax =
                self.joint(i - 1).max_stiffness() + self.stop_stiffness(i - 1, f64::INFINITY);
            let s = kmax * (x[i + 1] - 2.0 * x[i] + x[i - 1]) * il2;
            y[i - 1] += s;
            y[i] -= 2.0 * s;
            y[i + 1] += s;
        }
        let r = self.k_gnd_r * (x[1] - x[0]) * il2;
        y[0] += self.k_gnd_l * x[0] - r;
        y[1] += r;
        y[n] += k_tip * x[n];
    }

    /// `y = S x`, the joint dampers `c0 EᵀE` in node heights plus `c_tip` on the tip node
    /// (N s/m · units of x).
    fn damping_times(&self, x: &[f64], c_tip: f64, y: &mut [f64]) {
        let n = self.n;
        y[..=n].iter_mut().for_each(|v| *v = 0.0);
        let s0 = self.c0 * self.inv_l * self.inv_l;
        for i in 1..n {
            let s = s0 * (x[i + 1] - 2.0 * x[i] + x[i - 1]);
            y[i - 1] += s;
            y[i] -= 2.0 * s;
            y[i + 1] += s;
        }
        y[n] += c_tip * x[n];
    }

    /// Link length `l` (m).
    pub fn l(&self) -> f64 {
        self.l
    }
    /// Link mass `m` (kg).
    pub fn m(&self) -> f64 {
        self.m
    }
    /// Gravity `g` (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }
    /// Ground springs `(k_gnd_l, k_gnd_r)` (N/m, N m/rad).
    pub fn ground(&self) -> (f64, f64) {
        (self.k_gnd_l, self.k_gnd_r)
    }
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

/// Energies of the beam and impactor at one state (J). With the inputs held, the balance
/// `kinetic + potential() + dissipated − external_work` is constant in time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Kinetic energy of the links (and of the drop mass when the impactor is on).
    pub kinetic: f64,
    /// Elastic energy of the joints, `Σ V_i(alpha_i)`.
    pub joints: f64,
    /// Elastic energy of the two ground springs.
    pub ground: f64,
    /// Gravitational energy of the links, `m g Σ y_k` (zero at y = 0).
    pub gravity: f64,
    /// Impactor: cable elastic energy plus the drop mass's gravitational energy.
    pub impactor: f64,
    /// Elastic energy of the body region's contact spring, `½ K_H max(delta, 0)²` (part of
    /// the potential).
    pub contact_spring: f64,
    /// Kinetic energy of the body region, `½ m_H v_H²` (already counted in `kinetic`).
    pub contact_kinetic: f64,
    /// Energy dissipated so far by joint and cable damping.
    pub dissipated: f64,
    /// Work done on the beam so far by the inputs `T_r`, `M_r`.
    pub external_work: f64,
}

impl Energies {
    /// All potential energy: joints (stops included) + ground + gravity + impactor + contact
    /// spring (J).
    pub fn potential(&self) -> f64 {
        self.joints + self.ground + self.gravity + self.impactor + self.contact_spring
    }
    /// The contact's energy: spring energy plus the body's kinetic energy (J).
    pub fn contact(&self) -> f64 {
        self.contact_spring + self.contact_kinetic
    }
    /// The conserved balance `E_kin + E_pot + E_diss − W_ext` (J).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.potential() + self.dissipated - self.external_work
    }
}
