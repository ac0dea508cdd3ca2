//! The built-in impactor of Eq. 14 (MODEL.md's corrected form): a drop mass `m_d` hanging from
//! the tip by a pull-only cable of stiffness `k_d`, damping `c_d` and rest length `L_d`.
//!
//! The cable's law has three smooth pieces ([`CableRegime`]); its event indicators (guards) are
//! the elongation `e` and, while taut, the damper force `k_d e + c_d ė`.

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

    /// Potential energy of the impactor (J): the cable's elastic energy `½ k_d max(e, 0)²` at
    /// elongation `e` (m) plus the drop mass's weight `m_d g y_m` at height `y_m` (m).
    pub fn potential(&self, e: f64, y_m: f64, g: f64) -> f64 {
        let e = e.max(0.0);
        0.5 * self.k_d * e * e + self.m_d * g * y_m
    }

    /// The cable's bound for the stability analysis: `k_d |x_tip − x_m|² ≤ 2 k_d (|x_tip|² +
    /// |x_m|²)`, so its share is at most `(2 k_d, 2 c_d)` (N/m, N s/m) on the tip node, or
    /// `(2 k_d/m_d, 2 c_d/m_d)` (1/s², 1/s) on the drop mass alone.
    pub fn stiffness_bound(&self) -> ((f64, f64), (f64, f64)) {
        (
            (2.0 * self.k_d, 2.0 * self.c_d),
            (2.0 * self.k_d / self.m_d, 2.0 * self.c_d / self.m_d),
        )
    }
}
