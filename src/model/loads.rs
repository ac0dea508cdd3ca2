//! The inputs and the clamp: the tip loads `T_r`, `M_r` (Eq. 4, 12) and the two ground springs
//! of Eq. 15, whose anchor moves with the robot that carries the link (`y_base`, `theta_base`).

use super::scalar::Scalar;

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

    /// The four inputs with their names, in the order `T_r`, `M_r`, `y_base`, `theta_base`.
    pub fn named(self) -> [(&'static str, f64); 4] {
        [
            ("T_r", self.t_r),
            ("M_r", self.m_r),
            ("y_base", self.y_base),
            ("theta_base", self.theta_base),
        ]
    }

    /// The inputs from their values in the order of [`Loads::named`].
    pub fn from_values([t_r, m_r, y_base, theta_base]: [f64; 4]) -> Loads {
        Loads {
            t_r,
            m_r,
            y_base,
            theta_base,
        }
    }

    /// Whether the base is displaced (`y_base` or `theta_base` non-zero).
    #[inline]
    pub fn base_moved(&self) -> bool {
        self.y_base != 0.0 || self.theta_base != 0.0
    }
}

/// The clamp's two ground springs (Eq. 15): `k_gnd_l` (N/m) on the first node's height
/// `y_l = p_0`, `k_gnd_r` (N m/rad) on the first link's angle `theta_1 = (p_1 − p_0)/l`, both
/// measured from the base's anchor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// Linear ground spring `k_gnd_l` (N/m).
    pub k_gnd_l: f64,
    /// Rotational ground spring `k_gnd_r` (N m/rad).
    pub k_gnd_r: f64,
}

impl Ground {
    /// Adds the springs' forces about an anchor at 0 to the node forces `q` (N), for node
    /// heights `p_0`, `p_1` (m) and `inv_l = 1/l` (1/m).
    #[inline(always)]
    pub fn add_forces(&self, p_0: f64, p_1: f64, inv_l: f64, q: &mut [f64]) {
        let r = self.k_gnd_r * (p_1 - p_0) * inv_l * inv_l;
        q[0] += r - self.k_gnd_l * p_0;
        q[1] -= r;
    }

    /// Adds the pull of the moved anchor (`k_gnd_l` on `y_l − y_base`, `k_gnd_r` on
    /// `theta_1 − theta_base`) to the node forces `q` (N); nothing when the base is at 0, so a
    /// fixed clamp computes exactly what it did before.
    #[inline]
    pub fn add_base_forces(&self, loads: Loads, inv_l: f64, q: &mut [f64]) {
        if loads.base_moved() {
            let r = self.k_gnd_r * loads.theta_base * inv_l;
            q[0] += self.k_gnd_l * loads.y_base - r;
            q[1] += r;
        }
    }

    /// The reaction on the robot `(F_base, M_base)` at first-node height `y_l` (m) and first-link
    /// angle `theta_1` (rad): `F_base = −k_gnd_l (y_l − y_base)` (N, **positive pushes the robot
    /// down**, like `T_r`), `M_base = −k_gnd_r (theta_1 − theta_base)` (N m, **positive turns the
    /// robot clockwise**, like `M_r`).
    pub fn reaction(&self, y_l: f64, theta_1: f64, loads: Loads) -> (f64, f64) {
        (
            -self.k_gnd_l * (y_l - loads.y_base),
            -self.k_gnd_r * (theta_1 - loads.theta_base),
        )
    }

    /// The springs' pull on the exact chain's coordinates ([`super::exact`]): `(F_s, tau_1)`,
    /// `F_s = −k_gnd_l (y_l − y_anchor)` on the clamp node (N, +y up) and
    /// `tau_1 = −k_gnd_r (theta_1 − theta_anchor)` on the first link (N m, counter-clockwise),
    /// about the anchor `(y_anchor, theta_anchor)` (`y_base`, `theta_base` of [`Loads`]).
    #[inline(always)]
    pub fn clamp_forces<S: Scalar>(
        &self,
        y_l: S,
        theta_1: S,
        y_anchor: S,
        theta_anchor: S,
    ) -> (S, S) {
        (
            S::c(-self.k_gnd_l) * (y_l - y_anchor),
            S::c(-self.k_gnd_r) * (theta_1 - theta_anchor),
        )
    }

    /// Elastic energy of both springs (J) at `y_l` (m), `theta_1` (rad) about the base of `loads`.
    pub fn potential(&self, y_l: f64, theta_1: f64, loads: Loads) -> f64 {
        let (dy, dt) = (y_l - loads.y_base, theta_1 - loads.theta_base);
        0.5 * self.k_gnd_l * dy * dy + 0.5 * self.k_gnd_r * dt * dt
    }

    /// Adds the springs' stiffness `y += K_gnd x` in node heights (N/m · units of x), for
    /// `il2 = 1/l²`: the ground's share of the stability analysis' stiffness operator.
    pub fn add_stiffness_times(&self, x: &[f64], il2: f64, y: &mut [f64]) {
        let r = self.k_gnd_r * (x[1] - x[0]) * il2;
        y[0] += self.k_gnd_l * x[0] - r;
        y[1] += r;
    }
}
