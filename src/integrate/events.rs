//! RK4 with located switches (`locate_events`): the mode of a [`SwitchedSystem`] frozen over
//! each smooth piece, each switch located by Illinois' regula falsi on the guard that turned.

use super::rk4::Rk4;
use crate::model::rhs::{OdeSystem, SwitchedSystem};

/// A [`SwitchedSystem`] frozen in one mode: a smooth [`OdeSystem`] for RK4.
pub(crate) struct InMode<'a, S: SwitchedSystem> {
    pub(crate) sys: &'a S,
    pub(crate) mode: &'a S::Mode,
}

impl<S: SwitchedSystem> OdeSystem for InMode<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    #[inline]
    fn derivative(&self, x: &[f64], dx: &mut [f64]) {
        self.sys.derivative_in(x, self.mode, dx)
    }
}

/// Most switches located within one substep; past it, a switch is integrated across (the plain
/// scheme's first-order behaviour) instead of looping on a chattering law.
pub const MAX_EVENTS_PER_SUBSTEP: u32 = 8;
/// Most root-finding iterations per located switch (Illinois converges in about 6–10).
pub const MAX_EVENT_ITERATIONS: u32 = 60;

/// RK4 with located switches for a [`SwitchedSystem`] (`locate_events`): within a substep the
/// mode is frozen; if a guard is negative at the end, the switch time `tau*` is the root of
/// `tau ↦ g(RK4(x, tau))` (each evaluation one RK4 step from the substep's start, Illinois'
/// regula falsi), bracketed to a few ulps of the time; the state steps to the bracket's far side,
/// where the guard has turned, the mode becomes that of the laws there, and the substep goes on
/// to its end. RK4 then never integrates across a kink or a jump, and the scheme keeps its
/// fourth order. Workspace allocated once.
#[derive(Clone, Debug)]
pub struct EventRk4 {
    /// State at the start of the current piece.
    x0: Vec<f64>,
    /// Trial state (RK4 from `x0`).
    trial: Vec<f64>,
    /// Trial state at the bracket's far side.
    far: Vec<f64>,
    /// Guards at the start of the piece, at the bracket's near side, at the trial.
    g0: Vec<f64>,
    g_near: Vec<f64>,
    g_trial: Vec<f64>,
    /// Switches located so far (a statistic).
    located: u64,
}

impl EventRk4 {
    /// Workspace for states of length `dim` and `guards` guards.
    pub fn new(dim: usize, guards: usize) -> EventRk4 {
        EventRk4 {
            x0: vec![0.0; dim],
            trial: vec![0.0; dim],
            far: vec![0.0; dim],
            g0: vec![0.0; guards],
            g_near: vec![0.0; guards],
            g_trial: vec![0.0; guards],
            located: 0,
        }
    }

    /// Number of switches located since the workspace was made.
    pub fn located(&self) -> u64 {
        self.located
    }

    /// One substep of size `h` (s) from time `t` (s) of `sys` in `mode` (updated at each switch).
    /// As [`Rk4::step`]: `x` is replaced only if every state met on the way is finite, else it is
    /// left as it was and `false` is returned.
    pub fn step<S: SwitchedSystem>(
        &mut self,
        rk4: &mut Rk4,
        sys: &S,
        mode: &mut S::Mode,
        x: &mut Vec<f64>,
        t: f64,
        h: f64,
    ) -> bool {
        let ng = self.g0.len();
        // the time resolution: a few ulps of the clock, and never below that of the substep
        let tol = 4.0 * f64::EPSILON * (t.abs() + h);
        // the common case first, in place: no guard turns over the whole substep
        if !rk4.step(&InMode { sys, mode }, x, h) {
            return false;
        }
        sys.guards(x, mode, &mut self.g_trial);
        if self.g_trial.iter().all(|&g| g >= 0.0) {
            return true;
        }
        // a switch: start over from the substep's start, which the step kept
        self.trial.copy_from_slice(x);
        self.x0.copy_from_slice(rk4.previous());
        let mut left = h;
        let mut events = 0;
        loop {
            // here `trial` is RK4 from `x0` over `left`, and some guard is negative there
            sys.guards(&self.x0, mode, &mut self.g0);
            let (tau, ok) = self.locate(rk4, sys, mode, left, tol, ng);
            if !ok {
                return false;
            }
            // continue from the far side of the switch, in the laws' mode there
            std::mem::swap(&mut self.x0, &mut self.far);
            sys.mode_at(&self.x0, mode);
            self.located += 1;
            events += 1;
            left -= tau;
            if left <= 0.0 {
                x.copy_from_slice(&self.x0);
                return true;
            }
            self.trial.copy_from_slice(&self.x0);
            if !rk4.step(&InMode { sys, mode }, &mut self.trial, left) {
                return false;
            }
            sys.guards(&self.trial, mode, &mut self.g_trial);
            let crossed = self.g_trial.iter().any(|&g| g < 0.0);
            if !crossed || events == MAX_EVENTS_PER_SUBSTEP {
                if crossed {
                    sys.mode_at(&self.trial, mode);
                }
                std::mem::swap(x, &mut self.trial);
                return true;
            }
        }
    }

    /// Brackets the first switch in `(0, span]` from `x0` (guards `g0` ≥ 0 there, some guard of
    /// `g_trial` < 0 at `span`) by Illinois' regula falsi on the guard that turned, switching to
    /// another guard whenever that one is found to turn first. Leaves the state at the far side
    /// in `far` and returns its `tau` (s), and whether every trial state was finite.
    fn locate<S: SwitchedSystem>(
        &mut self,
        rk4: &mut Rk4,
        sys: &S,
        mode: &S::Mode,
        span: f64,
        tol: f64,
        ng: usize,
    ) -> (f64, bool) {
        self.g_near.copy_from_slice(&self.g0);
        std::mem::swap(&mut self.far, &mut self.trial);
        // near side a (every guard ≥ 0), far side b (guard `i` < 0); fa, fb: guard i's values,
        // the retained one halved by Illinois when the same side moves twice in a row
        let first_turned = |g_near: &[f64], g: &[f64]| {
            // the guard whose linear interpolation turns first
            let mut best = (f64::INFINITY, 0);
            for j in 0..ng {
                if g[j] < 0.0 {
                    let s = g_near[j] / (g_near[j] - g[j]);
                    if s < best.0 {
                        best = (s, j);
                    }
                }
            }
            best.1
        };
        let mut i = first_turned(&self.g_near, &self.g_trial);
        let (mut a, mut b) = (0.0, span);
        let (mut fa, mut fb) = (self.g_near[i], self.g_trial[i]);
        let mut side = 0i8;
        for _ in 0..MAX_EVENT_ITERATIONS {
            if b - a <= tol {
                break;
            }
            let mut tau = (a * fb - b * fa) / (fb - fa);
            if !(tau > a && tau < b) {
                tau = 0.5 * (a + b);
            }
            self.trial.copy_from_slice(&self.x0);
            if !rk4.step(&InMode { sys, mode }, &mut self.trial, tau) {
                return (b, false);
            }
            sys.guards(&self.trial, mode, &mut self.g_trial);
            if self.g_trial.iter().any(|&g| g < 0.0) {
                // a guard has turned by tau: the new far side (maybe another guard's)
                let j = first_turned(&self.g_near, &self.g_trial);
                b = tau;
                fb = self.g_trial[j];
                std::mem::swap(&mut self.far, &mut self.trial);
                if j != i {
                    i = j;
                    fa = self.g_near[i];
                    side = 0;
                } else {
                    if side == -1 {
                        fa *= 0.5;
                    }
                    side = -1;
                }
            } else {
                a = tau;
                self.g_near.copy_from_slice(&self.g_trial);
                fa = self.g_near[i];
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        (b, true)
    }
}
