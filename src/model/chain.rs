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
//! State vector `x` (see [`Layout`]): `[p_0 … p_N, v_0 … v_N, y_m, v_m, E_diss, W_ext]` — node
//! heights and velocities (m, m/s), the drop mass height and velocity (m, m/s), the energy
//! dissipated so far (J) and the work done on the beam by the external inputs so far (J). The last
//! two are integrated with the motion, so the energy balance is checked to integration error.

use super::joint::JointLaw;
use super::params::{ParamError, Params};
use std::f64::consts::FRAC_2_PI;

/// External loads at the tip, held constant over a communication step (paper's signs, Eq. 4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// Tip force `T_r` (N); **positive pushes the tip down** (−y), potential `+T_r y_tip`.
    pub t_r: f64,
    /// Tip torque `M_r` (N m); **positive turns the last link clockwise**, potential `+M_r theta_tip`.
    pub m_r: f64,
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
    /// Length of the state vector, `2 (N + 1) + 4`.
    pub const fn dim(&self) -> usize {
        2 * (self.n + 1) + 4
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

impl Impactor {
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
    /// Thomas factors: `c_k = e / w_k`, `inv_w_k = 1 / w_k`.
    thomas_c: Vec<f64>,
    thomas_inv_w: Vec<f64>,
    impactor: Option<Impactor>,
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
        let mut thomas_c = vec![0.0; n + 1];
        let mut thomas_inv_w = vec![0.0; n + 1];
        let mut c_prev = 0.0;
        for kk in 0..=n {
            let w = mass_diag[kk] - mass_off * c_prev;
            thomas_inv_w[kk] = 1.0 / w;
            c_prev = mass_off / w;
            thomas_c[kk] = c_prev;
        }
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
            thomas_c,
            thomas_inv_w,
            impactor: p.impactor.then_some(Impactor {
                m_d: p.m_d,
                k_d: p.k_d,
                c_d: p.c_d,
                l_d: p.l_d,
            }),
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

    /// Solves `M_p x = b` in place with the precomputed Thomas factors (O(N), no allocation).
    #[inline]
    pub fn solve_mass(&self, b: &mut [f64]) {
        let n = self.n;
        let e = self.mass_off;
        let (c, inv_w) = (&self.thomas_c[..=n], &self.thomas_inv_w[..=n]);
        let b = &mut b[..=n];
        let mut prev = 0.0;
        for kk in 0..=n {
            prev = (b[kk] - e * prev) * inv_w[kk];
            b[kk] = prev;
        }
        let mut next = b[n];
        for kk in (0..n).rev() {
            next = b[kk] - c[kk] * next;
            b[kk] = next;
        }
    }

    /// Generalised forces on the nodes, `Q = −∂V/∂p − ∂R/∂ṗ` (N), for node heights `p`,
    /// velocities `v`, a total downward tip force `t_tip` (N) and tip torque `m_r` (N m).
    /// Returns the power dissipated in the joint dampers, `c0 Σ alpha_dot_i²` (W).
    #[inline]
    pub fn forces(&self, p: &[f64], v: &[f64], t_tip: f64, m_r: f64, q: &mut [f64]) -> f64 {
        let n = self.n;
        let (p, v, q) = (&p[..=n], &v[..=n], &mut q[..=n]);
        let (gain, f, k) = (&self.atan_gain[..n - 1], &self.f[..n - 1], &self.k[..n - 1]);
        let inv_l = self.inv_l;
        let c0 = self.c0;
        // Gravity (Eq. 13's (AB)ᵀ mu g): each link's weight m g splits half to each of its nodes.
        let w = self.m * self.g;
        // Joint i (1-based) sits at node i; s_i = (M_i(alpha_i) + c0 alpha_dot_i)/l enters
        // nodes i−1, i, i+1 with weights −1, +2, −1 (Eq. 13's Eᵀ M̄(E q) + S q̇).
        let mut power = 0.0;
        let mut s_prev = 0.0; // s_{i−1}
        let mut s_cur = 0.0; // s_i, for the node being assembled
        q[0] = -0.5 * w;
        for i in 1..n {
            let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * inv_l;
            let alpha_dot = (v[i + 1] - 2.0 * v[i] + v[i - 1]) * inv_l;
            let damping = c0 * alpha_dot;
            power += damping * alpha_dot;
            let s = (gain[i - 1] * (f[i - 1] * alpha).atan() + k[i - 1] * alpha + damping) * inv_l;
            // node i−1 is complete once s_i is known
            q[i - 1] += 2.0 * s_cur - s_prev - s;
            s_prev = s_cur;
            s_cur = s;
            q[i] = -w;
        }
        q[n - 1] += 2.0 * s_cur - s_prev;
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

    /// Time derivative of the state `x` under `loads` (see the module doc for the layout).
    #[inline]
    pub fn derivative(&self, x: &[f64], loads: Loads, dx: &mut [f64]) {
        let lay = self.layout();
        let n = self.n;
        let (pv, ext) = x.split_at(lay.y_m());
        let (p, v) = pv.split_at(n + 1);
        let (dpv, dext) = dx.split_at_mut(lay.y_m());
        let (dp, a) = dpv.split_at_mut(n + 1);
        dp.copy_from_slice(v);
        let (y_m, v_m) = (ext[0], ext[1]);
        let (cable, dv_m) = match &self.impactor {
            Some(imp) => {
                let c = imp.cable(p[n], v[n], y_m, v_m);
                (c, c.f_d / imp.m_d - self.g)
            }
            None => (Cable::default(), 0.0),
        };
        let joint_power = self.forces(p, v, loads.t_r + cable.f_d, loads.m_r, a);
        self.solve_mass(a);
        let omega_tip = (v[n] - v[n - 1]) * self.inv_l;
        dext[0] = if self.impactor.is_some() { v_m } else { 0.0 };
        dext[1] = dv_m;
        dext[2] = joint_power + cable.dissipation;
        dext[3] = -loads.t_r * v[n] - loads.m_r * omega_tip;
    }

    /// The cable at state `x` (slack and zero when the impactor is off).
    pub fn cable(&self, x: &[f64]) -> Cable {
        let lay = self.layout();
        match &self.impactor {
            Some(imp) => imp.cable(x[self.n], x[lay.v() + self.n], x[lay.y_m()], x[lay.v_m()]),
            None => Cable::default(),
        }
    }

    /// Energies at state `x` (J); see [`Energies`].
    pub fn energies(&self, x: &[f64]) -> Energies {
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
                self.joint(i - 1).potential(alpha)
            })
            .sum();
        let theta_1 = (p[1] - p[0]) * self.inv_l;
        let ground = 0.5 * self.k_gnd_l * p[0] * p[0] + 0.5 * self.k_gnd_r * theta_1 * theta_1;
        let impactor = match &self.impactor {
            Some(imp) => {
                let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
                kinetic += 0.5 * imp.m_d * v_m * v_m;
                let e = self.cable(x).e.max(0.0);
                0.5 * imp.k_d * e * e + imp.m_d * self.g * y_m
            }
            None => 0.0,
        };
        Energies {
            kinetic,
            joints,
            ground,
            gravity,
            impactor,
            dissipated: x[lay.e_diss()],
            external_work: x[lay.w_ext()],
        }
    }

    /// Largest stable RK4 step (s) for the stiffest mode, linearised at `alpha = 0` where every
    /// joint is stiffest (`2 M0 f/pi + k`). The top eigenpair of `M⁻¹K` comes from power
    /// iteration started on the zig-zag mode; the joint damping enters through its Rayleigh
    /// quotient on that mode, and the step is the largest `h` with `|R(h lambda)| ≤ 1`, `R` the
    /// RK4 stability polynomial.
    pub fn rk4_stability_limit(&self) -> f64 {
        let n = self.n;
        let mut x: Vec<f64> = (0..=n)
            .map(|kk| if kk % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let mut kx = vec![0.0; n + 1];
        let mut mx = vec![0.0; n + 1];
        let zero = vec![0.0; n + 1];
        let mut omega2 = 0.0;
        for _ in 0..500 {
            self.stiffness_times(&x, &mut kx);
            self.mass_times(&x, &mut mx);
            let rq = dot(&x, &kx) / dot(&x, &mx);
            // next iterate: M⁻¹ K x, normalised to unit max-norm
            self.solve_mass(&mut kx);
            let norm = kx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            x.iter_mut().zip(&kx).for_each(|(xi, yi)| *xi = yi / norm);
            let converged = (rq - omega2).abs() <= 1e-10 * rq;
            omega2 = rq;
            if converged {
                break;
            }
        }
        // damping Rayleigh quotient on the mode: S x from the damping stencil
        let mut sx = vec![0.0; n + 1];
        self.clone_without_stiffness()
            .forces(&zero, &x, 0.0, 0.0, &mut sx);
        self.mass_times(&x, &mut mx);
        let sigma = -dot(&x, &sx) / dot(&x, &mx);
        rk4_limit(omega2, sigma)
    }

    /// `y = K x`, the tangent stiffness at `alpha = 0` (joints, ground, cable ignored), N/m · x.
    fn stiffness_times(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n;
        y[..=n].iter_mut().for_each(|v| *v = 0.0);
        let il2 = self.inv_l * self.inv_l;
        for i in 1..n {
            let kmax = self.joint(i - 1).max_stiffness();
            let s = kmax * (x[i + 1] - 2.0 * x[i] + x[i - 1]) * il2;
            y[i - 1] += s;
            y[i] -= 2.0 * s;
            y[i + 1] += s;
        }
        let r = self.k_gnd_r * (x[1] - x[0]) * il2;
        y[0] += self.k_gnd_l * x[0] - r;
        y[1] += r;
    }

    /// A copy with zero joint stiffness, zero ground springs and no gravity: its forces are the
    /// damping forces alone.
    fn clone_without_stiffness(&self) -> Chain {
        let mut c = self.clone();
        c.atan_gain.iter_mut().for_each(|v| *v = 0.0);
        c.k.iter_mut().for_each(|v| *v = 0.0);
        c.k_gnd_l = 0.0;
        c.k_gnd_r = 0.0;
        c.g = 0.0;
        c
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
    /// Energy dissipated so far by joint and cable damping.
    pub dissipated: f64,
    /// Work done on the beam so far by the inputs `T_r`, `M_r`.
    pub external_work: f64,
}

impl Energies {
    /// All potential energy: joints + ground + gravity + impactor (J).
    pub fn potential(&self) -> f64 {
        self.joints + self.ground + self.gravity + self.impactor
    }
    /// The conserved balance `E_kin + E_pot + E_diss − W_ext` (J).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.potential() + self.dissipated - self.external_work
    }
}
