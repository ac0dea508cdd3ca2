//! The assembler: the beam's O(N) formulation, the same Lagrangian as Eq. 13 written in node
//! heights, with every law of its own room ([`super::joint`], [`super::stops`],
//! [`super::loads`], [`super::cable`], [`super::contact`]) put together into one right-hand
//! side, its modes and its event indicators.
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
//! The state vector is laid out by [`Layout`]. Beyond the paper (issue 11): the ground springs'
//! anchor moves with the robot (`y_base`, `theta_base`, [`Loads`]); a human body region
//! ([`Contact`]) can hit the tip; each joint can have an end stop ([`EndStops`]).
//!
//! Above this module, not in it: the RK4 stability analysis and the default step
//! ([`super::stability`]), the running maxima ([`super::maxima`]), the right-hand-side traits
//! the integrators use ([`super::rhs`]).

use super::cable::{Cable, CableRegime};
use super::exact;
use super::joint::{JointLaw, Joints};
use super::params::{Kinematics, ParamError, Params};
use super::robot::{Reference, Robot, RobotRegime, RobotState};
use super::tridiag::MassSolver;

pub use super::cable::Impactor;
pub use super::contact::Contact;
pub use super::energy::Energies;
pub use super::layout::Layout;
pub use super::loads::{Ground, Loads};
pub use super::mode::{Regimes, Switch};
pub use super::stops::{EndStops, StopRegime};

/// The largest `N` with its own compiled copy of the derivative ([`Chain::derivative`]).
const SMALL_N_MAX: usize = 8;

/// The beam's precomputed O(N) operators and the laws acting on it.
#[derive(Clone, Debug)]
pub struct Chain {
    n: usize,
    l: f64,
    inv_l: f64,
    m: f64,
    j: f64,
    c0: f64,
    g: f64,
    /// The clamp's ground springs (Eq. 15).
    ground: Ground,
    /// The joints' laws (Eq. 1).
    joints: Joints,
    /// Off-diagonal of the node mass matrix, `m/4 − J/l²` (kg).
    mass_off: f64,
    /// Diagonal of the node mass matrix (kg).
    mass_diag: Vec<f64>,
    /// The mass matrix's solver (its inverse for a small beam, else factored from both ends).
    mass_factors: MassSolver,
    impactor: Option<Impactor>,
    contact: Option<Contact>,
    /// The joints' end stops.
    stops: EndStops,
    /// The body region backed by a rigid wall (`clamped`, issue 18): `y_H` does not move.
    clamped: bool,
    /// The robot at the clamp (issue 18), and what its sensors compare with.
    robot: Option<Robot>,
    reference: Reference,
    /// The kinematics (issue 17): the paper's small-angle chain, or the exact one
    /// ([`super::exact`]), whose state slots `x[0..=N]` hold `(y_l, theta_1 … theta_N)`.
    kinematics: Kinematics,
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
            ground: Ground {
                k_gnd_l: p.k_gnd_l,
                k_gnd_r: p.k_gnd_r,
            },
            joints: Joints::new(&p.m0, &p.f, &p.k),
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
            stops: EndStops::new(&p.alpha_stop, p.k_stop),
            clamped: p.contact && p.clamped,
            robot: p.robot.then_some(Robot {
                m_r: p.m_r,
                v_r: p.v_r,
                omega_r: p.omega_r,
                f_r_max: p.f_r_max,
                f_detect: p.f_detect,
                alpha_detect: p.alpha_detect,
                t_react: p.t_react,
                a_brake: p.a_brake,
            }),
            reference: Reference {
                f_hold: 0.0,
                alpha0: vec![0.0; n - 1],
            },
            kinematics: p.kinematics,
        })
    }

    /// The robot at the clamp, if switched on (issue 18).
    pub fn robot(&self) -> Option<&Robot> {
        self.robot.as_ref()
    }

    /// What the robot's sensors compare with (`F_base(0)`, `alpha_i(0)`).
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// Fixes the robot's reference: `F_hold = F_base(0)` (N) and the joint angles at t = 0
    /// (rad); set by the simulation at its start (and restored with a saved state).
    pub fn set_reference(&mut self, reference: Reference) {
        self.reference = reference;
    }

    /// Whether the body region is backed by a rigid wall (`clamped` with the contact on).
    pub fn clamped(&self) -> bool {
        self.clamped
    }

    /// The inputs with the ground springs' anchor where the robot has taken it: `y_base + y_R`
    /// (m) with the robot on, `loads` unchanged otherwise (issue 18; the one coupling of the
    /// robot to the link besides the reaction `F_base`).
    #[inline]
    pub fn anchored(&self, x: &[f64], loads: Loads) -> Loads {
        match self.robot {
            Some(_) => Loads {
                y_base: loads.y_base + x[self.layout().y_r()],
                ..loads
            },
            None => loads,
        }
    }

    /// The robot's continuous states at `x`.
    #[inline]
    pub fn robot_state(&self, x: &[f64]) -> RobotState {
        let lay = self.layout();
        RobotState {
            y_r: x[lay.y_r()],
            v_r: x[lay.v_r()],
            v_cmd: x[lay.v_cmd()],
            c_r: x[lay.c_r()],
        }
    }

    /// The robot's detection margin at `x` (see [`Robot::detection_margin`]); −1 without it.
    #[inline]
    pub fn detection_margin(&self, x: &[f64], loads: Loads) -> f64 {
        match &self.robot {
            Some(r) => {
                let f_base = self.base_reaction(x, loads).0;
                let alphas = (0..self.n - 1).map(|i| self.alpha(x, i));
                r.detection_margin(f_base, alphas, &self.reference)
            }
            None => -1.0,
        }
    }

    /// The robot's regimes at `x` by its sign tests (default without the robot).
    #[inline]
    pub fn robot_regime(&self, x: &[f64], loads: Loads) -> RobotRegime {
        match &self.robot {
            Some(r) => r.regime(&self.robot_state(x), self.detection_margin(x, loads)),
            None => RobotRegime::default(),
        }
    }

    /// Number of links `N`.
    pub fn links(&self) -> usize {
        self.n
    }

    /// The kinematics in use.
    pub fn kinematics(&self) -> Kinematics {
        self.kinematics
    }

    /// Whether the chain is the exact one ([`super::exact`]).
    #[inline(always)]
    pub fn is_exact(&self) -> bool {
        self.kinematics == Kinematics::Exact
    }

    /// The tip's height and vertical velocity `(y_tip, v_tip)` (m, m/s) at state `x`: the last
    /// node's in the small-angle chain, `y_l + l Σ sin theta_k` and its rate in the exact one.
    #[inline(always)]
    pub fn tip(&self, x: &[f64]) -> (f64, f64) {
        let (n, v) = (self.n, self.layout().v());
        if self.is_exact() {
            let (q, w) = (&x[..=n], &x[v..=v + n]);
            (
                exact::tip_height(self.l, q),
                exact::tip_velocity(self.l, q, w),
            )
        } else {
            (x[n], x[v + n])
        }
    }

    /// The tip's vertical acceleration (m/s²) at state `x` whose time derivative is `dx`.
    pub fn tip_acceleration(&self, x: &[f64], dx: &[f64]) -> f64 {
        let (n, v) = (self.n, self.layout().v());
        if self.is_exact() {
            exact::tip_acceleration(self.l, &x[..=n], &x[v..=v + n], &dx[v..=v + n])
        } else {
            dx[v + n]
        }
    }

    /// The first link's angle `theta_1` (rad) at state `x`.
    #[inline]
    pub fn theta_1(&self, x: &[f64]) -> f64 {
        if self.is_exact() {
            x[1]
        } else {
            (x[1] - x[0]) * self.inv_l
        }
    }

    /// The joints' laws, for the exact chain's kernel.
    pub(crate) fn joints(&self) -> &Joints {
        &self.joints
    }

    /// Link inertia `J` about its barycentre (kg m²).
    pub fn j(&self) -> f64 {
        self.j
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

    /// The joints' end stops.
    pub fn stops(&self) -> &EndStops {
        &self.stops
    }

    /// Whether any joint has an end stop.
    pub fn has_stops(&self) -> bool {
        self.stops.any()
    }

    /// End-stop torque of joint `i` (0-based) at angle `alpha` (N m); see [`EndStops::torque`].
    #[inline]
    pub fn stop_torque(&self, i: usize, alpha: f64) -> f64 {
        self.stops.torque(i, alpha)
    }

    /// Potential of joint `i`'s end stop at `alpha` (J); see [`EndStops::potential`].
    pub fn stop_potential(&self, i: usize, alpha: f64) -> f64 {
        self.stops.potential(i, alpha)
    }

    /// Tangent stiffness of joint `i`'s end stop at `alpha` (N m/rad); see
    /// [`EndStops::stiffness`].
    pub fn stop_stiffness(&self, i: usize, alpha: f64) -> f64 {
        self.stops.stiffness(i, alpha)
    }

    /// Joint angle `alpha_i` (rad) of joint `i` (0-based) at node heights `p` (Eq. 7), or at
    /// the exact chain's angles, `theta_{i+2} − theta_{i+1}` (a rate for rates).
    #[inline(always)]
    pub fn alpha(&self, p: &[f64], i: usize) -> f64 {
        if self.is_exact() {
            p[i + 2] - p[i + 1]
        } else {
            (p[i + 2] - 2.0 * p[i + 1] + p[i]) * self.inv_l
        }
    }

    /// The model's switching functions, in order: the contact spring (if `contact` is on), then
    /// the end stop of every joint that has one, by joint number.
    pub fn switches(&self) -> Vec<Switch> {
        let contact = self.contact.map(|_| Switch::Contact);
        let stops = (0..self.n - 1)
            .filter(|&i| self.stops.has(i))
            .map(Switch::Stop);
        contact.into_iter().chain(stops).collect()
    }

    /// Value of switching function `s` at state `x` (see [`Switch`]): `y_tip − y_H` (m) for
    /// the contact, `|alpha_i| − alpha_stop_i` (rad) for a stop.
    pub fn switching_value(&self, s: Switch, x: &[f64]) -> f64 {
        match s {
            Switch::Contact => self.tip(x).0 - x[self.layout().y_h()],
            Switch::Stop(i) => self.stops.switching_value(i, self.alpha(x, i)),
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
        self.joints.law(i)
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

    /// The node mass matrix's bands: its diagonal and its constant off-diagonal `m/4 − J/l²`
    /// (kg).
    pub fn mass_bands(&self) -> (&[f64], f64) {
        (&self.mass_diag, self.mass_off)
    }

    /// Solves `M_p x = b` in place with the precomputed `MassSolver` (O(N), no allocation).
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
        // time (Joints::laws)
        let mut i = 1;
        while i + 8 <= n {
            self.joints.laws::<8>(i, p, inv_l, q);
            i += 8;
        }
        if i < n {
            // the last, partial block, as many lanes used as joints are left: six lanes (three
            // SIMD pairs) when they suffice, as for the paper's 5 joints, else eight (at a
            // run-time N a branch here made N = 6 slower; a compile-time N folds it away)
            if n - i <= 6 {
                self.joints.laws_partial::<6>(i, n, p, inv_l, q);
            } else {
                self.joints.laws_partial::<8>(i, n, p, inv_l, q);
            }
        }
        // (2b) end stops (issue 11): k_stop (|alpha_i| − alpha_stop_i) sign(alpha_i) adds to
        // M_i beyond a stop; skipped entirely when no joint has one
        if self.stops.any() {
            for i in 1..n {
                let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * inv_l;
                let stop = match regimes {
                    None => self.stops.torque(i - 1, alpha),
                    Some(r) => self.stops.torque_in(r.stops[i - 1], i - 1, alpha),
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
        self.ground.add_forces(p[0], p[1], inv_l, q);
        // Tip loads (Eq. 12, 14): potential T y_tip + M_r theta_tip, theta_tip = (p_N − p_{N−1})/l.
        let mr = m_r * inv_l;
        q[n] -= t_tip + mr;
        q[n - 1] += mr;
        power
    }

    /// Adds the pull of the ground springs' moved anchor to the node forces `q` (N); see
    /// [`Ground::add_base_forces`].
    #[inline]
    pub fn add_base_forces(&self, loads: Loads, q: &mut [f64]) {
        self.ground.add_base_forces(loads, self.inv_l, q)
    }

    /// The reaction the link puts on the robot through the ground springs at state `x`:
    /// `(F_base, M_base)` (N, N m; see [`Ground::reaction`]). At rest: `N m g + T_r` and the
    /// bending moment at the clamp.
    pub fn base_reaction(&self, x: &[f64], loads: Loads) -> (f64, f64) {
        self.ground
            .reaction(x[0], self.theta_1(x), self.anchored(x, loads))
    }

    /// Contact force `F_c` (N, ≥ 0) at state `x`; 0 without the body region.
    pub fn contact_force(&self, x: &[f64]) -> f64 {
        match &self.contact {
            Some(c) => c.force(self.tip(x).0, x[self.layout().y_h()]),
            None => 0.0,
        }
    }

    /// Time derivative of the state `x` under `loads` (see [`Layout`]).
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

    /// Time derivative of `x` under `loads` with every piecewise law frozen in `regimes`
    /// (each continued smoothly past its switches; see [`Impactor::cable_in`],
    /// [`EndStops::torque_in`], [`Contact::force_in`]).
    #[inline]
    pub fn derivative_in(&self, x: &[f64], loads: Loads, regimes: &Regimes, dx: &mut [f64]) {
        self.derivative_sized(x, loads, Some(regimes), dx)
    }

    /// The regimes the laws give at state `x` (their sign tests); sizes `regimes.stops` once.
    /// The robot's force sensor reads `F_base` with the base input at 0; see
    /// [`Chain::regimes_under`].
    pub fn regimes_at(&self, x: &[f64], regimes: &mut Regimes) {
        self.regimes_under(x, Loads::default(), regimes)
    }

    /// [`Chain::regimes_at`] under the inputs `loads` (the robot's force sensor reads `F_base`,
    /// which the base input `y_base` moves).
    pub fn regimes_under(&self, x: &[f64], loads: Loads, regimes: &mut Regimes) {
        let (n, lay) = (self.n, self.layout());
        regimes.robot = self.robot_regime(x, loads);
        regimes.cable = match &self.impactor {
            Some(imp) => {
                let c = self.cable(x);
                imp.regime(c.e, c.e_dot)
            }
            None => CableRegime::Slack,
        };
        regimes.contact = match &self.contact {
            Some(c) => c.regime(self.tip(x).0, x[lay.y_h()]),
            None => false,
        };
        if self.stops.any() {
            regimes.stops.resize(n - 1, StopRegime::Free);
            for i in 0..n - 1 {
                regimes.stops[i] = self.stops.regime(i, self.alpha(x, i));
            }
        }
    }

    /// The regimes at `x` that the motion `dx` (the state's time derivative there) is entering:
    /// [`Chain::regimes_at`], except that a law within `dt` (s) of one of its switches — its
    /// switching value `s` with `|s| ≤ |ṡ| dt` — takes the regime on the side `ṡ` points to.
    /// What an event needs: an importer's root finder stops within its time tolerance of a
    /// switch, on either side, and the mode must be the one the state is about to be in, else
    /// the guard it has just crossed reads ≥ 0 again and the switch is lost. Away from every
    /// switch (the state more than `dt` from it) it is exactly `regimes_at`.
    pub fn regimes_entering(&self, x: &[f64], dx: &[f64], dt: f64, regimes: &mut Regimes) {
        self.regimes_entering_under(x, dx, dt, Loads::default(), regimes)
    }

    /// [`Chain::regimes_entering`] under the inputs `loads` (see [`Chain::regimes_under`]).
    pub fn regimes_entering_under(
        &self,
        x: &[f64],
        dx: &[f64],
        dt: f64,
        loads: Loads,
        regimes: &mut Regimes,
    ) {
        self.regimes_under(x, loads, regimes);
        // the side a switching value s is on, or heading to when it is within dt of zero
        let side = |s: f64, s_dot: f64| {
            if s.abs() <= s_dot.abs() * dt {
                s_dot > 0.0
            } else {
                s > 0.0
            }
        };
        let (n, lay) = (self.n, self.layout());
        let (y_tip, v_tip) = self.tip(x);
        if let Some(imp) = &self.impactor {
            let e = y_tip - x[lay.y_m()] - imp.l_d;
            let e_dot = v_tip - x[lay.v_m()];
            let e_ddot = self.tip_acceleration(x, dx) - dx[lay.v_m()];
            let pull = imp.k_d * e + imp.c_d * e_dot;
            let pull_dot = imp.k_d * e_dot + imp.c_d * e_ddot;
            regimes.cable = if !side(e, e_dot) {
                CableRegime::Slack
            } else if side(pull, pull_dot) {
                CableRegime::Pulling
            } else {
                CableRegime::Clipped
            };
        }
        if self.contact.is_some() {
            let delta = y_tip - x[lay.y_h()];
            let delta_dot = v_tip - x[lay.v_h()];
            regimes.contact = side(delta, delta_dot);
        }
        if self.stops.any() {
            let v = &x[lay.v()..lay.v() + n + 1];
            for i in 0..n - 1 {
                if !self.stops.has(i) {
                    continue;
                }
                let alpha = self.alpha(x, i);
                let alpha_dot = self.alpha(v, i);
                let s = self.stops.switching_value(i, alpha);
                let s_dot = if alpha >= 0.0 { alpha_dot } else { -alpha_dot };
                regimes.stops[i] = if !side(s, s_dot) {
                    StopRegime::Free
                } else if alpha > 0.0 || (alpha == 0.0 && alpha_dot > 0.0) {
                    StopRegime::Upper
                } else {
                    StopRegime::Lower
                };
            }
        }
        // the robot: its phase guard and its clip's, each a switching value, taken forward by
        // dt along the motion (a first-order step of the state is enough to pick the side)
        if let Some(r) = &self.robot {
            let ahead: Vec<f64> = x.iter().zip(dx).map(|(&xi, &di)| xi + di * dt).collect();
            let now = regimes.robot;
            let guards_at =
                |y: &[f64]| r.guards(now, &self.robot_state(y), self.detection_margin(y, loads));
            let (g_now, g_ahead) = (guards_at(x), guards_at(&ahead));
            // within dt of a switch whose guard falls: the regime a dt later
            if g_now
                .iter()
                .zip(&g_ahead)
                .any(|(&a, &b)| a >= 0.0 && b < 0.0)
            {
                regimes.robot = self.robot_regime(&ahead, loads);
            }
        }
    }

    /// Number of guards [`Chain::guards`] writes: 2 for the impactor's cable, 1 for the contact,
    /// 1 per joint when any joint has an end stop, 2 for the robot (its phase, its clip).
    pub fn guard_count(&self) -> usize {
        let stops = if self.stops.any() { self.n - 1 } else { 0 };
        2 * usize::from(self.impactor.is_some())
            + usize::from(self.contact.is_some())
            + stops
            + 2 * usize::from(self.robot.is_some())
    }

    /// The guards of `regimes` at state `x` into `g` ([`Chain::guard_count`] values, cable,
    /// contact, stops in that order): each ≥ 0 while its law stays in its regime, the exact
    /// inequality of its sign test; one turning negative is a switch. See
    /// [`Impactor::guards`], [`Contact::guard`], [`EndStops::guard`].
    #[inline]
    pub fn guards(&self, x: &[f64], regimes: &Regimes, g: &mut [f64]) {
        self.guards_under(x, Loads::default(), regimes, g)
    }

    /// [`Chain::guards`] under the inputs `loads` (see [`Chain::regimes_under`]); the robot's
    /// two guards ([`Robot::guards`]) last.
    #[inline]
    pub fn guards_under(&self, x: &[f64], loads: Loads, regimes: &Regimes, g: &mut [f64]) {
        let (n, lay) = (self.n, self.layout());
        let mut at = 0;
        let (y_tip, v_tip) = self.tip(x);
        if let Some(imp) = &self.impactor {
            let e = y_tip - x[lay.y_m()] - imp.l_d;
            let e_dot = v_tip - x[lay.v_m()];
            g[..2].copy_from_slice(&imp.guards(regimes.cable, e, e_dot));
            at = 2;
        }
        if let Some(c) = &self.contact {
            g[at] = c.guard(regimes.contact, y_tip, x[lay.y_h()]);
            at += 1;
        }
        if self.stops.any() {
            for i in 0..n - 1 {
                g[at + i] = self.stops.guard(regimes.stops[i], i, self.alpha(x, i));
            }
            at += n - 1;
        }
        if let Some(r) = &self.robot {
            let margin = self.detection_margin(x, loads);
            g[at..at + 2].copy_from_slice(&r.guards(regimes.robot, &self.robot_state(x), margin));
        }
    }

    /// Number of event indicators for an importer's root finder (Model Exchange): a fixed
    /// `N + 4` whatever laws are on — the cable's two, the contact's, one per joint's stop, the
    /// robot's two.
    pub fn event_indicator_count(&self) -> usize {
        self.n + 4
    }

    /// The event indicators at `x` in `regimes` into `z` ([`Chain::event_indicator_count`]
    /// values): the guards of [`Chain::guards`] in a fixed layout — `z[0..2]` the cable's,
    /// `z[2]` the contact's, `z[3 + i]` joint `i + 1`'s stop — with 1 for a law that is off. Each
    /// is ≥ 0 while the mode holds; one turning negative is an event, after which the mode is
    /// that of the laws there ([`Chain::regimes_at`]) and the indicators are ≥ 0 again.
    pub fn event_indicators(&self, x: &[f64], regimes: &Regimes, z: &mut [f64]) {
        self.event_indicators_under(x, Loads::default(), regimes, z)
    }

    /// [`Chain::event_indicators`] under the inputs `loads` (see [`Chain::regimes_under`]):
    /// `z[N + 2..N + 4]` the robot's phase and clip guards.
    pub fn event_indicators_under(
        &self,
        x: &[f64],
        loads: Loads,
        regimes: &Regimes,
        z: &mut [f64],
    ) {
        let (n, lay) = (self.n, self.layout());
        z[..n + 4].iter_mut().for_each(|v| *v = 1.0);
        if let Some(r) = &self.robot {
            let margin = self.detection_margin(x, loads);
            z[n + 2..n + 4].copy_from_slice(&r.guards(regimes.robot, &self.robot_state(x), margin));
        }
        let (y_tip, v_tip) = self.tip(x);
        if let Some(imp) = &self.impactor {
            let e = y_tip - x[lay.y_m()] - imp.l_d;
            let e_dot = v_tip - x[lay.v_m()];
            z[..2].copy_from_slice(&imp.guards(regimes.cable, e, e_dot));
        }
        if let Some(c) = &self.contact {
            z[2] = c.guard(regimes.contact, y_tip, x[lay.y_h()]);
        }
        if self.stops.any() {
            for i in 0..n - 1 {
                z[3 + i] = self.stops.guard(regimes.stops[i], i, self.alpha(x, i));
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
        if self.is_exact() {
            return exact::derivative(self, x, loads, regimes, dx);
        }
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
                    Some(r) => c.force_in(r.contact, p[n], y_h),
                };
                t_tip += f_c;
                // backed by a wall (issue 18), the body does not move
                if self.clamped {
                    (0.0, 0.0)
                } else {
                    (v_h, f_c / c.m_h)
                }
            }
            None => (0.0, 0.0),
        };
        // the robot carries the ground springs' anchor (issue 18): y_base + y_R
        let loads_in = loads;
        let loads = self.anchored(x, loads);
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
        // the energy budget's quadratures, integrated with the motion (they are states of
        // the ODE, so every integrator, Model Exchange's included, integrates them too)
        dext[2] = joint_power + cable.dissipation;
        dext[3] = -loads.t_r * v[n] - loads.m_r * omega_tip;
        dext[4] = dy_h;
        dext[5] = dv_h;
        // the running maxima change only between steps (super::maxima, an observer)
        dext[6..9].iter_mut().for_each(|d| *d = 0.0);
        self.robot_rates(x, loads_in, regimes, &mut dext[9..15]);
    }

    /// The robot block's rates `[dy_R, dv_R, dW_drive, dv_cmd, dc_R, dt_R]` at state `x` under
    /// the inputs `loads` (the regimes frozen, or its sign tests when `None`) into `out`; zeros
    /// without the robot. The robot is pushed by `F_base = −k_gnd_l (y_l − y_R − y_base)`, the
    /// same in both kinematics (`x[0]` is `y_l` in both).
    #[inline]
    pub fn robot_rates(&self, x: &[f64], loads: Loads, regimes: Option<&Regimes>, out: &mut [f64]) {
        match &self.robot {
            Some(r) => {
                let regime = match regimes {
                    None => self.robot_regime(x, loads),
                    Some(m) => m.robot,
                };
                let anchor = self.anchored(x, loads).y_base;
                let f_base = -self.ground.k_gnd_l * (x[0] - anchor);
                let s = self.robot_state(x);
                out.copy_from_slice(&r.rates_in(regime, &s, f_base, self.reference.f_hold));
            }
            None => out.iter_mut().for_each(|d| *d = 0.0),
        }
    }

    /// The robot's share of the energies at state `x` under `loads` (J): its kinetic energy
    /// while it moves, what its brakes took when it stopped, the drive's work so far; zeros
    /// without the robot.
    pub fn robot_energies(&self, x: &[f64], loads: Loads) -> (f64, f64, f64) {
        match &self.robot {
            Some(r) => {
                let (ke, absorbed) =
                    r.energies(self.robot_regime(x, loads).phase, &self.robot_state(x));
                (ke, absorbed, x[self.layout().w_drive()])
            }
            None => (0.0, 0.0, 0.0),
        }
    }

    /// The drive force `F_drive` (N, +y) at state `x` under `loads` (0 without the robot); see
    /// [`Robot::force_in`].
    pub fn drive_force(&self, x: &[f64], loads: Loads) -> f64 {
        match &self.robot {
            Some(r) => {
                let regime = self.robot_regime(x, loads);
                r.force_in(regime, &self.robot_state(x), self.reference.f_hold)
            }
            None => 0.0,
        }
    }

    /// The cable at state `x` (slack and zero when the impactor is off).
    pub fn cable(&self, x: &[f64]) -> Cable {
        let lay = self.layout();
        match &self.impactor {
            Some(imp) => {
                let (y_tip, v_tip) = self.tip(x);
                imp.cable(y_tip, v_tip, x[lay.y_m()], x[lay.v_m()])
            }
            None => Cable::default(),
        }
    }

    /// Energies at state `x` with the base at 0 (J); see [`Energies`].
    pub fn energies(&self, x: &[f64]) -> Energies {
        self.energies_at(x, Loads::default())
    }

    /// Energies at state `x` with the ground springs anchored at the base of `loads` (J): each
    /// law's own potential, summed.
    pub fn energies_at(&self, x: &[f64], loads: Loads) -> Energies {
        if self.is_exact() {
            return exact::energies_at(self, x, loads);
        }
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
                let alpha = self.alpha(p, i - 1);
                self.joint(i - 1).potential(alpha) + self.stops.potential(i - 1, alpha)
            })
            .sum();
        let theta_1 = (p[1] - p[0]) * self.inv_l;
        let ground = self
            .ground
            .potential(p[0], theta_1, self.anchored(x, loads));
        let impactor = match &self.impactor {
            Some(imp) => {
                let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
                kinetic += 0.5 * imp.m_d * v_m * v_m;
                imp.potential(self.cable(x).e, y_m, self.g)
            }
            None => 0.0,
        };
        // the robot (issue 18): its kinetic energy while it moves, what its brakes took when it
        // stopped, the drive's work
        let (robot_kinetic, brake, drive_work) = self.robot_energies(x, loads);
        kinetic += robot_kinetic;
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
            drive_work,
            brake,
        }
    }

    /// Link length `l` (m).
    pub fn l(&self) -> f64 {
        self.l
    }
    /// `1/l` (1/m), as every stencil of the model scales by it.
    pub fn inv_l(&self) -> f64 {
        self.inv_l
    }
    /// Link mass `m` (kg).
    pub fn m(&self) -> f64 {
        self.m
    }
    /// Joint damping `c0` (N m s/rad).
    pub fn c0(&self) -> f64 {
        self.c0
    }
    /// Gravity `g` (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }
    /// Ground springs `(k_gnd_l, k_gnd_r)` (N/m, N m/rad).
    pub fn ground(&self) -> (f64, f64) {
        (self.ground.k_gnd_l, self.ground.k_gnd_r)
    }
    /// The clamp's ground springs.
    pub fn ground_springs(&self) -> &Ground {
        &self.ground
    }
}
