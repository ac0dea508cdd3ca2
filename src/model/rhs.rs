//! The model as a right-hand side: `ẋ = f(x; u, mode)` with the inputs `u` ([`Loads`]) held, its
//! discrete modes and their event indicators (guards), and the observer an integrator calls
//! after each accepted step. The integrators ([`crate::integrate`]: the Co-Simulation RK4, the
//! located RK4, and the importer's own solver through Model Exchange) know the model only
//! through these traits. The model is autonomous: time enters only through the inputs.

use super::chain::{Chain, Layout, Loads, Regimes};
use super::maxima;
use std::fmt;

/// A first-order system `ẋ = F(x)` for the integrator.
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes `F(x)` into `dx`.
    fn derivative(&self, x: &[f64], dx: &mut [f64]);
}

/// A piecewise-smooth system `ẋ = F_m(x)`: in each discrete mode `m` the right-hand side is
/// smooth (each piece continued smoothly past its bounds), and the mode holds while every guard
/// `g_i(x; m) ≥ 0`. A guard turning negative is a switch, after which [`SwitchedSystem::mode_at`]
/// (the law's own sign tests) gives the new mode. The guards must be exactly the inequalities of
/// those sign tests, so that `mode_at` never returns a mode whose guards are negative.
pub trait SwitchedSystem {
    /// The discrete mode (which piece of each piecewise law applies).
    type Mode: Clone + PartialEq + fmt::Debug;
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Number of guards.
    fn guard_count(&self) -> usize;
    /// The mode the laws give at `x`, into `mode`.
    fn mode_at(&self, x: &[f64], mode: &mut Self::Mode);
    /// The guards of `mode` at `x`, into `g` (`guard_count` values).
    fn guards(&self, x: &[f64], mode: &Self::Mode, g: &mut [f64]);
    /// `F_mode(x)` into `dx`, with `mode` frozen (no sign test).
    fn derivative_in(&self, x: &[f64], mode: &Self::Mode, dx: &mut [f64]);
}

/// What an integrator calls after every accepted step: quantities sampled at steps rather than
/// integrated (the running maxima, [`maxima`]).
pub trait StepObserver {
    /// Updates the observed entries of `x` at the end of an accepted step.
    fn after_step(&self, x: &mut [f64]);
}

/// The beam under held loads, as an [`OdeSystem`] (and a [`SwitchedSystem`]) for a beam of `N`
/// links known at compile time: the state's length is then a constant too, so the RK4 stage
/// loops unroll. `N = 0` ([`LoadedChain`]) takes any number of links and dispatches each
/// evaluation at run time to the copy compiled for the beam's `N` (see [`Chain::derivative`]).
pub struct SizedChain<'a, const N: usize> {
    /// The beam's operators.
    pub chain: &'a Chain,
    /// Loads held over the step.
    pub loads: Loads,
}

/// The beam under held loads, any number of links.
pub type LoadedChain<'a> = SizedChain<'a, 0>;

impl<const N: usize> OdeSystem for SizedChain<'_, N> {
    #[inline]
    fn dim(&self) -> usize {
        let n = if N == 0 { self.chain.links() } else { N };
        Layout { n }.dim()
    }
    #[inline]
    fn derivative(&self, x: &[f64], dx: &mut [f64]) {
        if N == 0 {
            self.chain.derivative(x, self.loads, dx)
        } else {
            self.chain.derivative_for::<N>(x, self.loads, dx)
        }
    }
}

impl<const N: usize> SwitchedSystem for SizedChain<'_, N> {
    type Mode = Regimes;
    #[inline]
    fn dim(&self) -> usize {
        OdeSystem::dim(self)
    }
    fn guard_count(&self) -> usize {
        self.chain.guard_count()
    }
    fn mode_at(&self, x: &[f64], mode: &mut Regimes) {
        self.chain.regimes_under(x, self.loads, mode)
    }
    #[inline]
    fn guards(&self, x: &[f64], mode: &Regimes, g: &mut [f64]) {
        self.chain.guards_under(x, self.loads, mode, g)
    }
    #[inline]
    fn derivative_in(&self, x: &[f64], mode: &Regimes, dx: &mut [f64]) {
        if N == 0 {
            self.chain.derivative_in(x, self.loads, mode, dx)
        } else {
            self.chain.derivative_in_for::<N>(x, self.loads, mode, dx)
        }
    }
}

impl<const N: usize> StepObserver for SizedChain<'_, N> {
    #[inline]
    fn after_step(&self, x: &mut [f64]) {
        maxima::update_for::<N>(self.chain, x)
    }
}
