//! The robot at the clamp (issue 18): a mass `m_R` moving along y that carries the clamp's
//! ground springs (their anchor is `y_R + y_base`, [`super::loads::Ground`]), driven toward the
//! body region at `v_R` by a velocity servo, with collision detection, a reaction time and a
//! controlled stop (IEC 60204-1 category 1/2) that ends with the brakes holding it.
//!
//! The law, with `F_base` the link's reaction on the robot (positive down, [`super::loads`]):
//!
//! ```text
//! m_R dv_R/dt = F_drive − F_base,       dy_R/dt = v_R
//! F_drive     = F_hold + clip(m_R omega_R (v_cmd − v_R), ±F_R_max)
//! dv_cmd/dt   = −a_brake while braking, else 0
//! ```
//!
//! `F_hold` is `F_base` at t = 0 (the robot carries the link's weight); the robot's own weight
//! is its controller's business and not modelled. `omega_R = 0` is a free mass (the TS's
//! assumption during an impact): `F_drive = F_hold`, no stop is possible.
//!
//! The phase (moving → reacting → braking → stopped) is a mode, derived from the state like
//! every other regime of the model: detection is latched by the clock `c_R` (time since
//! detection, which runs from the detection on), the stop's start is `c_R = t_react`, its end
//! `v_cmd = 0`. So the model stays autonomous, every integrator locates the three as events of
//! their guards, and a serialized state carries the phase in its continuous states.
//! What the sensors compare with at t = 0 (`F_base(0)` and the joint angles `alpha_i(0)`) is
//! the robot's [`Reference`], fixed when the simulation starts.

/// The robot's parameters (SI units), as [`super::params::Params`] holds them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    /// Effective mass at the clamp `m_R` (kg, > 0; ISO/TS 15066's estimate `M/2 + m_L`).
    pub m_r: f64,
    /// Commanded speed toward the body, along +y (m/s, ≥ 0).
    pub v_r: f64,
    /// Bandwidth of the velocity servo `omega_R` (rad/s, ≥ 0; 0 = a free mass).
    pub omega_r: f64,
    /// The drive's force limit at the clamp `F_R_max` (N, > 0).
    pub f_r_max: f64,
    /// Force-sensor threshold on `|F_base − F_base(0)|` (N, 0 = off).
    pub f_detect: f64,
    /// Yield-switch threshold on `max_i |alpha_i − alpha_i(0)|` (rad, 0 = off).
    pub alpha_detect: f64,
    /// Reaction time from detection to the stop's start `t_react` (s, ≥ 0).
    pub t_react: f64,
    /// Deceleration of the commanded speed during the stop `a_brake` (m/s², > 0).
    pub a_brake: f64,
}

/// The values the sensors compare with: `F_base(0)` (N, = `F_hold`) and `alpha_i(0)` (rad).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reference {
    /// The link's reaction on the robot at t = 0, `F_hold` (N, positive down).
    pub f_hold: f64,
    /// Every joint's angle at t = 0 (rad), joint 1 first.
    pub alpha0: Vec<f64>,
}

/// Where the robot is in its stop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phase {
    /// No contact detected: the servo tracks `v_R`.
    #[default]
    Moving,
    /// Detected, the reaction time running (and, for a free mass, for good).
    Reacting,
    /// The controlled stop: `v_cmd` ramps down at `a_brake`.
    Braking,
    /// The ramp has reached 0: the brakes hold `y_R`.
    Stopped,
}

/// The drive force's clip: linear, or saturated at `+F_R_max` / `−F_R_max`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Drive {
    /// `|m_R omega_R (v_cmd − v_R)| ≤ F_R_max`.
    #[default]
    Linear,
    /// Saturated at `+F_R_max`.
    High,
    /// Saturated at `−F_R_max`.
    Low,
}

/// The robot's regimes: its phase and its drive's clip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RobotRegime {
    /// Phase of the stop.
    pub phase: Phase,
    /// The drive's clip (`Linear` while stopped).
    pub drive: Drive,
}

/// The robot's continuous states, read from the state vector
/// ([`super::layout::Layout::y_r`] …).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotState {
    /// Position of the robot `y_R` (m, +y, 0 at t = 0).
    pub y_r: f64,
    /// Its velocity `v_R_now` (m/s, +y).
    pub v_r: f64,
    /// The commanded speed `v_cmd` (m/s).
    pub v_cmd: f64,
    /// Time since detection `c_R` (s, 0 before).
    pub c_r: f64,
}

/// The robot block's time derivatives: `[dy_R, dv_R, dW_drive, dv_cmd, dc_R, dt_R]`.
pub type RobotRates = [f64; 6];

impl Robot {
    /// Whether a stop is possible at all (a servo to command it: `omega_R > 0`).
    #[inline]
    pub fn can_stop(&self) -> bool {
        self.omega_r > 0.0
    }

    /// The detection sensors' margin (≤ 0 while nothing is detected; > 0 detected): the larger
    /// of `|F_base − F_hold| − F_detect` (N, over 1 N) and `max_i |alpha_i − alpha_i(0)| −
    /// alpha_detect` (rad, over 1 rad) for the sensors that are on; −1 with both off.
    /// `alphas` yields the current joint angles, joint 1 first.
    #[inline]
    pub fn detection_margin(
        &self,
        f_base: f64,
        alphas: impl Iterator<Item = f64>,
        reference: &Reference,
    ) -> f64 {
        let mut margin = -1.0f64;
        if self.f_detect > 0.0 {
            margin = margin.max((f_base - reference.f_hold).abs() - self.f_detect);
        }
        if self.alpha_detect > 0.0 {
            let turned = alphas
                .zip(&reference.alpha0)
                .fold(0.0f64, |m, (a, a0)| m.max((a - a0).abs()));
            margin = margin.max(turned - self.alpha_detect);
        }
        margin
    }

    /// The phase the law gives at state `s` with detection margin `margin` (its sign tests):
    /// detected once `c_R > 0` (the latch) or the margin is positive; braking from
    /// `c_R ≥ t_react` while `v_cmd > 0`; stopped from `v_cmd ≤ 0`. A free mass stays reacting.
    #[inline]
    pub fn phase(&self, s: &RobotState, margin: f64) -> Phase {
        if !(s.c_r > 0.0 || margin > 0.0) {
            Phase::Moving
        } else if !self.can_stop() || s.c_r < self.t_react {
            Phase::Reacting
        } else if s.v_cmd > 0.0 {
            Phase::Braking
        } else {
            Phase::Stopped
        }
    }

    /// The servo's demand `m_R omega_R (v_cmd − v_R)` (N), before the clip.
    #[inline]
    pub fn demand(&self, s: &RobotState) -> f64 {
        self.m_r * self.omega_r * (s.v_cmd - s.v_r)
    }

    /// The clip's regime for the demand `u` (N).
    #[inline]
    pub fn drive(&self, u: f64) -> Drive {
        if u > self.f_r_max {
            Drive::High
        } else if u < -self.f_r_max {
            Drive::Low
        } else {
            Drive::Linear
        }
    }

    /// The regimes at state `s` with detection margin `margin`.
    #[inline]
    pub fn regime(&self, s: &RobotState, margin: f64) -> RobotRegime {
        let phase = self.phase(s, margin);
        let drive = if phase == Phase::Stopped {
            Drive::Linear
        } else {
            self.drive(self.demand(s))
        };
        RobotRegime { phase, drive }
    }

    /// The guards of `r` (each ≥ 0 while the regime holds): the phase's — the detection margin
    /// negated while moving, `t_react − c_R` while reacting (1 for a free mass), `v_cmd` while
    /// braking, 1 when stopped — and the clip's, `F_R_max − |u|` linear, `u − F_R_max` high,
    /// `−F_R_max − u` low (1 when stopped).
    #[inline]
    pub fn guards(&self, r: RobotRegime, s: &RobotState, margin: f64) -> [f64; 2] {
        let phase = match r.phase {
            Phase::Moving => -margin,
            Phase::Reacting if self.can_stop() => self.t_react - s.c_r,
            Phase::Reacting => 1.0,
            Phase::Braking => s.v_cmd,
            Phase::Stopped => 1.0,
        };
        let u = self.demand(s);
        let drive = match (r.phase, r.drive) {
            (Phase::Stopped, _) => 1.0,
            (_, Drive::Linear) => self.f_r_max - u.abs(),
            (_, Drive::High) => u - self.f_r_max,
            (_, Drive::Low) => -self.f_r_max - u,
        };
        [phase, drive]
    }

    /// The drive force `F_drive` (N, +y) in regimes `r`, the clip frozen (continued past its
    /// switches): `F_hold + clip(u)`; 0 once stopped (the brakes hold the robot, the drive is
    /// off).
    #[inline]
    pub fn force_in(&self, r: RobotRegime, s: &RobotState, f_hold: f64) -> f64 {
        match (r.phase, r.drive) {
            (Phase::Stopped, _) => 0.0,
            (_, Drive::Linear) => f_hold + self.demand(s),
            (_, Drive::High) => f_hold + self.f_r_max,
            (_, Drive::Low) => f_hold - self.f_r_max,
        }
    }

    /// The robot block's derivatives in regimes `r` under the link's reaction `f_base` (N):
    /// `[v_R, (F_drive − F_base)/m_R, F_drive v_R, −a_brake | 0, 1 | 0, 1]`; frozen (zero rates
    /// but the clocks' and the ramp's) while stopped.
    #[inline]
    pub fn rates_in(&self, r: RobotRegime, s: &RobotState, f_base: f64, f_hold: f64) -> RobotRates {
        let clock = if r.phase == Phase::Moving { 0.0 } else { 1.0 };
        if r.phase == Phase::Stopped {
            // the ramp goes on below 0, unused: it takes the state away from the stop's switch
            // (`v_cmd = 0`), so that no rounding of the state can undo the stop
            return [0.0, 0.0, 0.0, -self.a_brake, clock, 1.0];
        }
        let f_drive = self.force_in(r, s, f_hold);
        let ramp = if r.phase == Phase::Braking {
            -self.a_brake
        } else {
            0.0
        };
        [
            s.v_r,
            (f_drive - f_base) / self.m_r,
            f_drive * s.v_r,
            ramp,
            clock,
            1.0,
        ]
    }

    /// The robot's kinetic energy `½ m_R v_R²` (J) while it moves, 0 once stopped, and the
    /// energy its brakes took at the stop, `½ m_R v_R²` at that instant (J; the state's
    /// velocity is frozen from then on).
    pub fn energies(&self, phase: Phase, s: &RobotState) -> (f64, f64) {
        let e = 0.5 * self.m_r * s.v_r * s.v_r;
        if phase == Phase::Stopped {
            (0.0, e)
        } else {
            (e, 0.0)
        }
    }

    /// The servo's stiffness bound for the RK4 stability analysis (1/s): the velocity loop
    /// `dv_R/dt = −omega_R v_R + …` has its eigenvalue at `−omega_R`.
    pub fn rate_bound(&self) -> f64 {
        self.omega_r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> Robot {
        Robot {
            m_r: 20.0,
            v_r: 0.5,
            omega_r: 100.0,
            f_r_max: 1000.0,
            f_detect: 10.0,
            alpha_detect: 0.0,
            t_react: 0.02,
            a_brake: 5.0,
        }
    }

    /// The phase's sign tests and guards agree: a guard is ≥ 0 in the regime the tests give,
    /// across each of the three switches.
    #[test]
    fn guards_hold_in_the_regime_the_tests_give() {
        let r = robot();
        let reference = Reference {
            f_hold: 1.0,
            alpha0: vec![],
        };
        let states = [
            (
                RobotState {
                    v_r: 0.5,
                    v_cmd: 0.5,
                    ..Default::default()
                },
                5.0,
            ),
            (
                RobotState {
                    v_r: 0.5,
                    v_cmd: 0.5,
                    ..Default::default()
                },
                12.0,
            ),
            (
                RobotState {
                    v_r: 0.5,
                    v_cmd: 0.5,
                    c_r: 0.01,
                    ..Default::default()
                },
                0.0,
            ),
            (
                RobotState {
                    v_r: 0.4,
                    v_cmd: 0.3,
                    c_r: 0.03,
                    ..Default::default()
                },
                0.0,
            ),
            (
                RobotState {
                    v_r: 0.1,
                    v_cmd: -1e-9,
                    c_r: 0.2,
                    ..Default::default()
                },
                0.0,
            ),
        ];
        let expected = [
            Phase::Moving,
            Phase::Reacting,
            Phase::Reacting,
            Phase::Braking,
            Phase::Stopped,
        ];
        for ((s, f_base), want) in states.iter().zip(expected) {
            let m = r.detection_margin(*f_base, std::iter::empty(), &reference);
            let regime = r.regime(s, m);
            assert_eq!(regime.phase, want, "{s:?} at F_base = {f_base}");
            assert!(r.guards(regime, s, m).iter().all(|&g| g >= 0.0));
        }
    }
}
