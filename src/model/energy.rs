//! The energy budget (J): every store of energy of the model at one state, and the balance
//! `E_kin + E_pot + E_diss − W_ext` that is constant in time with the inputs held
//! ([`super::chain::Chain::energies_at`] fills it).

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
    /// Work done so far by the robot's drive, `W_drive` (issue 18; 0 without the robot).
    pub drive_work: f64,
    /// Energy the robot's brakes took when it stopped, its kinetic energy then (0 before and
    /// without the robot).
    pub brake: f64,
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
    /// The conserved balance `E_kin + E_pot + E_diss − W_ext` (J), with the robot on also
    /// `+ E_brake − W_drive`.
    pub fn balance(&self) -> f64 {
        self.kinetic + self.potential() + self.dissipated + self.brake
            - self.external_work
            - self.drive_work
    }
}
