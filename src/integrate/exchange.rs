//! The Model Exchange view of a [`Simulation`]: the importer's solver integrates the beam, the
//! FMU gives it the right-hand side, the event indicators and the Jacobian, and switches the
//! mode at events. The third user of [`crate::model::rhs`], beside the two RK4s.
//!
//! The continuous states are the state vector without the three running maxima, in the same
//! order ([`crate::model::layout::Layout`]): `p_0 … p_N, v_0 … v_N, y_m, v_m, E_diss, W_ext,
//! y_H, v_H`, then the robot's `y_R, v_R, W_drive, v_cmd, c_R, t_R` (issue 18) —
//! `2 (N + 1) + 12` values. The maxima jump between steps, so an importer must not
//! integrate them: they are raised at every completed integrator step and at events (sampled
//! there, where Co-Simulation samples them at every RK4 substep). The mode (each piecewise
//! law's regime) is discrete state: it holds between events and changes only in
//! [`Simulation::update_mode`].

use super::Simulation;
use crate::model::chain::Layout;
use crate::model::jacobian;
use crate::model::loads::Loads;
use crate::model::maxima;
use crate::model::params::Params;

/// How close in time (s) to a switch an event's state may be and still take the regime the
/// motion enters rather than the one its sign test gives: an importer's root finder stops within
/// its tolerance of the root, on either side (CVode to about 1e-14 s here). 1 ns is far below
/// every time scale of the beam (its fastest mode is about 0.1 ms), so the regime chosen is the
/// one the state is in a nanosecond later.
pub const EVENT_TIME_TOLERANCE: f64 = 1e-9;

/// Number of running maxima at the end of the state vector, not exchanged.
const MAXIMA: usize = 3;

/// Number of continuous states of a beam of `n` links, `2 (n + 1) + 12`.
pub fn continuous_state_count(n: usize) -> usize {
    Layout { n }.dim() - MAXIMA
}

/// Where the running maxima sit in the state vector: the continuous states are the state
/// vector before them and after them.
fn maxima_start(n: usize) -> usize {
    Layout { n }.f_c_max()
}

/// Copies the continuous states (the state vector without the maxima) of `x` into `out`.
fn gather(n: usize, x: &[f64], out: &mut [f64]) {
    let (a, b) = (maxima_start(n), maxima_start(n) + MAXIMA);
    out[..a].copy_from_slice(&x[..a]);
    out[a..continuous_state_count(n)].copy_from_slice(&x[b..]);
}

/// The continuous states of the state vector `x` of a beam of `n` links (the state vector
/// without the maxima), as `fmi2GetContinuousStates` gives them.
pub fn exchanged(n: usize, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; continuous_state_count(n)];
    gather(n, x, &mut out);
    out
}

/// Writes the continuous states `xs` into the state vector `x`, the maxima untouched.
fn scatter(n: usize, xs: &[f64], x: &mut [f64]) {
    let (a, b) = (maxima_start(n), maxima_start(n) + MAXIMA);
    x[..a].copy_from_slice(&xs[..a]);
    x[b..].copy_from_slice(&xs[a..continuous_state_count(n)]);
}

/// Number of event indicators of a beam of `n` links, `n + 4` (see
/// [`crate::model::chain::Chain::event_indicators`]).
pub fn event_indicator_count(n: usize) -> usize {
    n + 4
}

/// The nominal magnitudes of the continuous states of a beam with parameters `p` into `out`
/// (see [`Simulation::nominals`]); needs no initial state, so an importer may ask before
/// initialisation.
pub fn nominals(p: &Params, out: &mut [f64]) {
    let n = p.n;
    let lay = Layout { n };
    let length = n as f64 * p.l;
    let speed = (2.0 * p.g.abs() * p.l).sqrt().max(1.0);
    let energy = (n as f64 * p.m * p.g.abs() * length).max(1.0);
    out[..=n].iter_mut().for_each(|v| *v = length);
    out[lay.v()..lay.v() + n + 1]
        .iter_mut()
        .for_each(|v| *v = speed);
    out[lay.y_m()] = (p.l_d + p.drop_height).max(length);
    out[lay.v_m()] = speed.max((2.0 * p.g.abs() * p.drop_height).sqrt());
    out[lay.e_diss()] = energy;
    out[lay.w_ext()] = energy;
    out[lay.y_h()] = length;
    out[lay.v_h()] = speed.max(p.v_h.abs());
    // the robot's block, in the exchange order (after the maxima's place)
    let r = maxima_start(n);
    out[r] = length;
    out[r + 1] = speed.max(p.v_r);
    out[r + 2] = energy;
    out[r + 3] = speed.max(p.v_r);
    out[r + 4] = 1.0;
    out[r + 5] = 1.0;
}

/// Why a continuous state from the importer was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum StateError {
    /// The vector has the wrong length.
    WrongLength {
        /// Expected number of states.
        expected: usize,
        /// Given number.
        got: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// Index of the first such state (0-based, in the exchange order).
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StateError::WrongLength { expected, got } => {
                write!(f, "expected {expected} continuous states, got {got}")
            }
            StateError::NonFinite { index, value } => {
                write!(f, "continuous state {index} = {value} is not finite")
            }
        }
    }
}

impl std::error::Error for StateError {}

impl Simulation {
    /// Number of continuous states, `2 (N + 1) + 12`.
    pub fn continuous_state_count(&self) -> usize {
        continuous_state_count(self.params.n)
    }

    /// The continuous states into `out` (m, m/s, J; [`continuous_state_count`] values).
    pub fn continuous_states(&self, out: &mut [f64]) {
        gather(self.params.n, &self.x, out);
    }

    /// Sets the continuous states from the importer, refusing a wrong length or a non-finite
    /// value (the state is then unchanged). The running maxima are kept.
    pub fn set_continuous_states(&mut self, xs: &[f64]) -> Result<(), StateError> {
        let m = self.continuous_state_count();
        if xs.len() != m {
            return Err(StateError::WrongLength {
                expected: m,
                got: xs.len(),
            });
        }
        if let Some((index, &value)) = xs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StateError::NonFinite { index, value });
        }
        scatter(self.params.n, xs, &mut self.x);
        Ok(())
    }

    /// The derivatives of the continuous states in the held mode into `out` (the same
    /// [`crate::model::chain::Chain::derivative_in`] the located RK4 integrates; where the mode
    /// is the laws' own, the very bits the plain RK4's [`crate::model::chain::Chain::derivative`]
    /// gives). Writes [`continuous_state_count`] values; `scratch` holds the full state's
    /// derivative (length `2 (N + 1) + 15`).
    pub fn continuous_derivatives(&self, scratch: &mut [f64], out: &mut [f64]) {
        self.chain
            .derivative_in(&self.x, self.loads, &self.regimes, scratch);
        gather(self.params.n, scratch, out);
    }

    /// The event indicators in the held mode into `out` ([`event_indicator_count`] values).
    pub fn event_indicators(&self, out: &mut [f64]) {
        self.chain
            .event_indicators_under(&self.x, self.loads, &self.regimes, out)
    }

    /// At an event: the mode the state is entering ([`crate::model::chain::Chain::regimes_entering`]
    /// within [`EVENT_TIME_TOLERANCE`] of a switch, the laws' own sign tests elsewhere), and the
    /// running maxima raised to the state. Returns whether the mode changed.
    pub fn update_mode(&mut self) -> bool {
        let old = self.regimes.clone();
        let mut dx = vec![0.0; self.x.len()];
        self.chain.derivative(&self.x, self.loads, &mut dx);
        self.chain.regimes_entering_under(
            &self.x,
            &dx,
            EVENT_TIME_TOLERANCE,
            self.loads,
            &mut self.regimes,
        );
        maxima::update(&self.chain, &mut self.x);
        old != self.regimes
    }

    /// After an accepted integrator step: raises the running maxima to the current state.
    pub fn completed_integrator_step(&mut self) {
        maxima::update(&self.chain, &mut self.x);
    }

    /// Nominal magnitudes of the continuous states (for the importer's error control): node
    /// heights and the body's height by the beam's length `N l` (m) — a tip deflection is a
    /// fraction of it —, the drop mass's height by `L_d + drop_height` (m), every velocity by
    /// the free-fall speed over one link, `sqrt(2 g l)`, or 1 m/s where that is smaller
    /// (m/s), and the energies by the links' weight over the beam's length, `N m g N l`, or
    /// 1 J where that is smaller (J).
    pub fn nominals(&self, out: &mut [f64]) {
        nominals(&self.params, out)
    }

    /// `J · (dx, du)` in the continuous states (`dx`, [`continuous_state_count`] values) and the
    /// inputs (`du`), in the held mode, into `out`; `scratch` holds two full states (length
    /// `2 (2 (N + 1) + 15)`). See [`jacobian::directional_derivative`].
    pub fn directional_derivative(
        &self,
        dx: &[f64],
        du: Loads,
        scratch: &mut [f64],
        out: &mut [f64],
    ) {
        let (n, dim) = (self.params.n, self.x.len());
        let (dir, res) = scratch.split_at_mut(dim);
        dir.iter_mut().for_each(|v| *v = 0.0);
        scatter(n, dx, dir);
        jacobian::directional_derivative(
            &self.chain,
            &self.x,
            self.loads,
            &self.regimes,
            dir,
            du,
            &mut res[..dim],
        );
        gather(n, &res[..dim], out);
    }

    /// `Jᵀ · w` for weights `w` on the continuous states' derivatives: the state part into
    /// `out` ([`continuous_state_count`] values) and the input part returned; `scratch` as for
    /// [`Simulation::directional_derivative`]. See [`jacobian::adjoint_derivative`].
    pub fn adjoint_derivative(&self, w: &[f64], scratch: &mut [f64], out: &mut [f64]) -> Loads {
        let (n, dim) = (self.params.n, self.x.len());
        let (weights, res) = scratch.split_at_mut(dim);
        weights.iter_mut().for_each(|v| *v = 0.0);
        scatter(n, w, weights);
        let du = jacobian::adjoint_derivative(
            &self.chain,
            &self.x,
            self.loads,
            &self.regimes,
            weights,
            &mut res[..dim],
        );
        gather(n, &res[..dim], out);
        du
    }
}
