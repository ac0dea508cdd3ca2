//! The human body region at the tip (ISO/TS 15066 Annex A two-body model): a point mass `m_H`
//! moving along y above the tip, coupled to it by a compression-only linear spring `K_H`. No
//! gravity acts on it (the Annex's model of a free body part). Its event indicator is the
//! compression `delta = y_tip − y_H`.

/// The body region's effective mass and contact stiffness, SI units.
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

    /// The contact force with the regime frozen (N): `K_H (y_tip − y_H)` at any sign when
    /// `in_contact`, continued smoothly past the switch, else 0. Equal to [`Contact::force`]
    /// where [`Contact::regime`] gives `in_contact`.
    #[inline]
    pub fn force_in(&self, in_contact: bool, y_tip: f64, y_h: f64) -> f64 {
        if in_contact {
            self.k_h * (y_tip - y_h)
        } else {
            0.0
        }
    }

    /// The regime at heights `y_tip`, `y_h` (m): compressed (`delta > 0`) or not.
    #[inline]
    pub fn regime(&self, y_tip: f64, y_h: f64) -> bool {
        y_tip - y_h > 0.0
    }

    /// The guard of the regime (m): `delta` in contact, `−delta` out of it; ≥ 0 while the regime
    /// holds.
    #[inline]
    pub fn guard(&self, in_contact: bool, y_tip: f64, y_h: f64) -> f64 {
        let delta = y_tip - y_h;
        if in_contact {
            delta
        } else {
            -delta
        }
    }

    /// Elastic energy of the contact spring, `½ K_H max(delta, 0)²` (J).
    pub fn spring_energy(&self, y_tip: f64, y_h: f64) -> f64 {
        let d = (y_tip - y_h).max(0.0);
        0.5 * self.k_h * d * d
    }

    /// The spring's bound for the stability analysis, as the cable's: `2 K_H` (N/m) on the tip
    /// node, or `2 K_H/m_H` (1/s²) on the body alone.
    pub fn stiffness_bound(&self) -> (f64, f64) {
        (2.0 * self.k_h, 2.0 * self.k_h / self.m_h)
    }
}
