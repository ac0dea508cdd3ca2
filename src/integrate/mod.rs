//! Time integration: classic fixed-step RK4 (the paper's scheme, Section 3.1) and the
//! [`Simulation`] that owns one beam's state, its time and its inputs.
//!
//! Advancing over a communication interval `H` takes `ceil(H/h_int − ε)` equal substeps, so the
//! last one lands exactly on the end point; inputs are held over the interval. Substep times are
//! `t0 + k h`, never accumulated, and the end time is set to the requested end exactly.

pub mod events;
pub mod exchange;
pub mod rk4;

pub use crate::model::rhs::{LoadedChain, OdeSystem, SizedChain, StepObserver, SwitchedSystem};
pub use events::{EventRk4, MAX_EVENTS_PER_SUBSTEP, MAX_EVENT_ITERATIONS};
pub use rk4::Rk4;

use crate::model::chain::{Chain, Regimes};
use crate::model::loads::Loads;
use crate::model::maxima;
use crate::model::outputs::Outputs;
use crate::model::params::{ParamError, Params};
use crate::model::stability::rk4_stability_limit;
use crate::model::statics::{self, StaticsError};
use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// Number of equal RK4 substeps for an interval `h` (s) with largest substep `h_max` (s):
/// `ceil(h/h_max − 1e-9)`, at least 1, so that `h = 1e-3`, `h_max = 1e-5` gives exactly 100.
pub fn substeps(h: f64, h_max: f64) -> u64 {
    let r = h / h_max - 1e-9;
    if r <= 1.0 {
        1
    } else {
        r.ceil() as u64
    }
}

/// Length of [`Simulation::saved_state`] for `params`: the state vector's, plus `N` (`F_hold`
/// and the `N − 1` joint angles at t = 0) with the robot on.
pub fn saved_state_len(params: &Params) -> usize {
    let dim = crate::model::layout::Layout { n: params.n }.dim();
    if params.robot {
        dim + params.n
    } else {
        dim
    }
}

/// Longest interval (s) within [`MAX_STEP_WORK`] for `nodes` nodes and substep `h_int` (s).
pub fn max_interval(nodes: u64, h_int: f64) -> f64 {
    (MAX_STEP_WORK / nodes.max(1)) as f64 * h_int
}

/// Largest joint or link angle (rad) a state may reach before it counts as diverged: at `pi/2`
/// a link stands vertical, far outside the small-angle model (valid for `|theta| ≤ 0.2 rad`).
pub const ANGLE_LIMIT: f64 = FRAC_PI_2;

/// Most work one advance may take, in RK4 substeps times nodes `N + 1` (the O(N) chain's cost
/// per substep is proportional to `N + 1`): 2^28 ≈ 2.7e8, the one bound on the work of a
/// communication step for every caller (FMI 2.0, FMI 3.0, the C API, [`Simulation::advance_to`]
/// itself). Measured through FMPy on the 2-core build machine, a substep costs about 1.3 µs at
/// N = 6 and 14 µs at N = 50 (≈ 0.2-0.3 µs per node), so the bound is about a minute of
/// computation: an interval of up to ~380 s at N = 6 and h_int = 1e-5 s. An absurd interval
/// (1e7 s: 1e12 substeps, days) is refused at once ([`StepError::TooMuchWork`]) instead of hanging
/// the host.
pub const MAX_STEP_WORK: u64 = 1 << 28;

/// Why a simulation could not be set up.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError {
    /// A parameter is invalid (named in the error).
    Param(ParamError),
    /// The static equilibrium could not be found.
    Statics(StaticsError),
    /// A start load is not finite.
    NonFiniteInput(&'static str, f64),
}

impl fmt::Display for InitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InitError::Param(e) => write!(f, "{e}"),
            InitError::Statics(e) => write!(f, "{e}"),
            InitError::NonFiniteInput(name, v) => write!(f, "input {name} = {v} is not finite"),
        }
    }
}

impl std::error::Error for InitError {}

impl From<ParamError> for InitError {
    fn from(e: ParamError) -> Self {
        InitError::Param(e)
    }
}

impl From<StaticsError> for InitError {
    fn from(e: StaticsError) -> Self {
        InitError::Statics(e)
    }
}

/// Why an advance was refused or failed. After a failure the state is that of the interval's
/// start, `t_last_good`, and every output stays finite.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// A held input is not finite.
    NonFiniteInput(&'static str, f64),
    /// The end time is not after the current time, or not finite.
    BadInterval {
        /// Current time (s).
        t: f64,
        /// Requested end time (s).
        t_end: f64,
    },
    /// The interval would take more than [`MAX_STEP_WORK`] node-substeps; refused before any
    /// work, the state untouched. The message names the largest interval allowed.
    TooMuchWork {
        /// Requested interval (s).
        interval: f64,
        /// RK4 substeps it would take.
        substeps: u64,
        /// Nodes `N + 1` of the beam.
        nodes: u64,
        /// Largest substep `h_int` (s).
        h_int: f64,
    },
    /// The state became non-finite or left the model's meaningful range.
    Diverged {
        /// Time of the last good state, now restored (s).
        t_last_good: f64,
        /// What went wrong.
        reason: String,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NonFiniteInput(name, v) => write!(f, "input {name} = {v} is not finite"),
            StepError::BadInterval { t, t_end } => write!(
                f,
                "cannot advance from t = {t} s to t = {t_end} s: the end must be finite and \
                 after the current time"
            ),
            StepError::TooMuchWork {
                interval,
                substeps,
                nodes,
                h_int,
            } => write!(
                f,
                "an interval of {interval:e} s needs {substeps} RK4 substeps of at most h_int = \
                 {h_int:e} s; with N + 1 = {nodes} nodes that is more than the {MAX_STEP_WORK} \
                 node-substeps one step may take (about a minute; the host would hang): use \
                 intervals of at most {:.3e} s",
                max_interval(*nodes, *h_int)
            ),
            StepError::Diverged {
                t_last_good,
                reason,
            } => write!(
                f,
                "{reason}; the state was restored to the last good time t = {t_last_good} s"
            ),
        }
    }
}

impl std::error::Error for StepError {}

/// One beam in time: parameters, O(N) operators, state vector, held inputs, time.
#[derive(Clone, Debug)]
pub struct Simulation {
    params: Params,
    chain: Chain,
    x: Vec<f64>,
    loads: Loads,
    time: f64,
    rk4: Rk4,
    x_start: Vec<f64>,
    /// Switch location (`locate_events`) and the laws' regimes it tracks within an advance.
    events: EventRk4,
    regimes: Regimes,
}

impl Simulation {
    /// Validates `params` (including the RK4 stability limit of `h_int`) and sets up the
    /// initial state at `t_start` (s): the static equilibrium under gravity and `loads` when
    /// `init_static`, else `q_start` at rest. The drop mass starts at rest, its cable slack by
    /// `drop_height`.
    pub fn new(params: Params, loads: Loads, t_start: f64) -> Result<Simulation, InitError> {
        for (name, v) in loads.named().into_iter().chain([("time", t_start)]) {
            if !v.is_finite() {
                return Err(InitError::NonFiniteInput(name, v));
            }
        }
        let mut chain = Chain::new(&params)?;
        let limit = rk4_stability_limit(&chain);
        if params.h_int > limit {
            return Err(ParamError::StepTooLarge {
                h_int: params.h_int,
                limit,
            }
            .into());
        }
        let n = params.n;
        let lay = chain.layout();
        let p = if params.init_static {
            statics::equilibrium(&chain, loads, None)?.p
        } else if chain.is_exact() {
            crate::model::exact::coordinates_from_q(&params.q_start)
        } else {
            crate::model::dense::nodes_from_q(&params.q_start, params.l)
        };
        let mut x = vec![0.0; lay.dim()];
        x[..=n].copy_from_slice(&p);
        let y_tip = chain.tip(&x).0;
        x[lay.y_m()] = y_tip - params.l_d + params.drop_height;
        // the body region starts d_H above the tip, approaching at v_H (at rest when off, and
        // when backed by a wall)
        x[lay.y_h()] = y_tip + params.d_h;
        x[lay.v_h()] = if params.contact && !chain.clamped() {
            -params.v_h
        } else {
            0.0
        };
        if params.robot {
            // the robot and the link move together at v_R (issue 18), the joints at their
            // equilibrium: every node at v_R in the small-angle chain, the clamp node at v_R
            // and the links not turning in the exact one; the sensors' reference is this state
            let translating = if chain.is_exact() { 1 } else { n + 1 };
            x[lay.v()..lay.v() + translating]
                .iter_mut()
                .for_each(|v| *v = params.v_r);
            x[lay.v_r()] = params.v_r;
            x[lay.v_cmd()] = params.v_r;
            x[lay.t_r()] = t_start;
            chain.set_reference(crate::model::robot::Reference {
                f_hold: chain.base_reaction(&x, loads).0,
                alpha0: (0..n - 1).map(|i| chain.alpha(&x, i)).collect(),
            });
        }
        maxima::update(&chain, &mut x);
        let dim = lay.dim();
        Ok(Simulation {
            params,
            x,
            loads,
            time: t_start,
            rk4: Rk4::new(dim),
            x_start: vec![0.0; dim],
            events: EventRk4::new(dim, chain.guard_count()),
            regimes: Regimes::default(),
            chain,
        }
        .with_regimes_sized())
    }

    /// Rebuilds a simulation from a saved state ([`Simulation::saved_state`]), time and inputs
    /// (FMU state restore); the operators are rebuilt from `params`, the state is taken as is.
    pub fn restore(
        params: Params,
        mut x: Vec<f64>,
        time: f64,
        loads: Loads,
    ) -> Result<Simulation, InitError> {
        let mut chain = Chain::new(&params)?;
        let dim = chain.layout().dim();
        let saved = saved_state_len(&params);
        if x.len() != saved || !x.iter().all(|v| v.is_finite()) || !time.is_finite() {
            return Err(InitError::Param(ParamError::WrongLength {
                name: "state",
                expected: saved,
                got: x.len(),
            }));
        }
        if params.robot {
            // the robot's reference follows the state vector: F_hold, then alpha_i(0)
            let reference = x.split_off(dim);
            chain.set_reference(crate::model::robot::Reference {
                f_hold: reference[0],
                alpha0: reference[1..].to_vec(),
            });
        }
        Ok(Simulation {
            params,
            x,
            loads,
            time,
            rk4: Rk4::new(dim),
            x_start: vec![0.0; dim],
            events: EventRk4::new(dim, chain.guard_count()),
            regimes: Regimes::default(),
            chain,
        }
        .with_regimes_sized())
    }

    /// Everything [`Simulation::restore`] needs besides the parameters, time and inputs: the
    /// state vector, and with the robot on its reference (`F_hold`, then `alpha_i(0)`), which
    /// is fixed at the start and not a state ([`saved_state_len`] values).
    pub fn saved_state(&self) -> Vec<f64> {
        let mut s = self.x.clone();
        if self.params.robot {
            let r = self.chain.reference();
            s.push(r.f_hold);
            s.extend_from_slice(&r.alpha0);
        }
        s
    }

    /// Sizes the regimes once (the end stops' vector), so that no advance allocates.
    fn with_regimes_sized(mut self) -> Simulation {
        self.chain
            .regimes_under(&self.x, self.loads, &mut self.regimes);
        self
    }

    /// The parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The O(N) operators.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Re-anchors the current time (s) to the master's communication point.
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }
    /// The state vector (layout in [`Chain`]).
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    /// The held inputs.
    pub fn loads(&self) -> Loads {
        self.loads
    }
    /// Sets the held inputs (checked for finiteness when advancing).
    pub fn set_loads(&mut self, loads: Loads) {
        self.loads = loads;
    }

    /// Advances by `dt` (s) to `time + dt`.
    pub fn advance(&mut self, dt: f64) -> Result<u64, StepError> {
        self.advance_to(self.time + dt)
    }

    /// Advances to `t_end` (s) in `ceil((t_end − t)/h_int − ε)` equal RK4 substeps; returns the
    /// number of substeps. An interval that is not positive and finite, or that needs more than
    /// [`MAX_STEP_WORK`] node-substeps, is refused before the inputs are checked. On failure the
    /// state and time are those of the call's start.
    pub fn advance_to(&mut self, t_end: f64) -> Result<u64, StepError> {
        // the interval first, so that a refused interval is refused whatever the inputs
        let t0 = self.time;
        let interval = t_end - t0;
        if !(interval.is_finite() && interval > 0.0) {
            return Err(StepError::BadInterval { t: t0, t_end });
        }
        let h_int = self.params.h_int;
        let n_sub = substeps(interval, h_int);
        let nodes = self.params.n as u64 + 1;
        if n_sub.saturating_mul(nodes) > MAX_STEP_WORK {
            return Err(StepError::TooMuchWork {
                interval,
                substeps: n_sub,
                nodes,
                h_int,
            });
        }
        for (name, v) in self.loads.named() {
            if !v.is_finite() {
                return Err(StepError::NonFiniteInput(name, v));
            }
        }
        let h = interval / n_sub as f64;
        self.x_start.copy_from_slice(&self.x);
        // the running maxima follow every substep, so they do not depend on the communication
        // grid (O(N) per substep, ≈ 1/20 of one derivative evaluation; benches/rk4.rs)
        if self.params.locate_events {
            // a copy of the substep loop compiled for each small N, as the plain one below
            let failed = match self.params.n {
                2 => self.located_substeps::<2>(t0, n_sub, h),
                3 => self.located_substeps::<3>(t0, n_sub, h),
                4 => self.located_substeps::<4>(t0, n_sub, h),
                5 => self.located_substeps::<5>(t0, n_sub, h),
                6 => self.located_substeps::<6>(t0, n_sub, h),
                7 => self.located_substeps::<7>(t0, n_sub, h),
                8 => self.located_substeps::<8>(t0, n_sub, h),
                _ => self.located_substeps::<0>(t0, n_sub, h),
            };
            if let Some(k) = failed {
                let t_bad = t0 + (k + 1) as f64 * h;
                return Err(self.roll_back(format!("the state became non-finite by t = {t_bad} s")));
            }
        } else {
            // a copy of the substep loop compiled for each small N (see Chain::derivative)
            let failed = match self.params.n {
                2 => self.plain_substeps::<2>(n_sub, h),
                3 => self.plain_substeps::<3>(n_sub, h),
                4 => self.plain_substeps::<4>(n_sub, h),
                5 => self.plain_substeps::<5>(n_sub, h),
                6 => self.plain_substeps::<6>(n_sub, h),
                7 => self.plain_substeps::<7>(n_sub, h),
                8 => self.plain_substeps::<8>(n_sub, h),
                _ => self.plain_substeps::<0>(n_sub, h),
            };
            if let Some(k) = failed {
                let t_bad = t0 + (k + 1) as f64 * h;
                return Err(self.roll_back(format!("the state became non-finite at t = {t_bad} s")));
            }
        }
        if let Some(reason) = self.angle_out_of_range() {
            return Err(self.roll_back(reason));
        }
        // the mode a reader of the state derivatives (the `der(...)` variables) sees: the laws'
        // own at the state reached (the plain scheme keeps none, the located one that of its
        // last piece); the next advance starts from the same either way
        self.chain
            .regimes_under(&self.x, self.loads, &mut self.regimes);
        self.time = t_end;
        Ok(n_sub)
    }

    /// `n_sub` plain RK4 substeps of `h` (s) for a beam of `N` links known at compile time
    /// (`N = 0`: any number), each followed by the running maxima; returns the index of the
    /// substep whose result was not finite (the state is then that substep's start).
    #[inline(always)]
    fn plain_substeps<const N: usize>(&mut self, n_sub: u64, h: f64) -> Option<u64> {
        let sys = SizedChain::<N> {
            chain: &self.chain,
            loads: self.loads,
        };
        for k in 0..n_sub {
            if !self.rk4.step(&sys, &mut self.x, h) {
                return Some(k);
            }
            sys.after_step(&mut self.x);
        }
        None
    }

    /// `n_sub` substeps of `h` (s) from `t0` (s) with located switches ([`EventRk4`]) for a
    /// beam of `N` links known at compile time (`N = 0`: any number), each followed by the
    /// running maxima; returns the index of the substep that met a non-finite state.
    #[inline(always)]
    fn located_substeps<const N: usize>(&mut self, t0: f64, n_sub: u64, h: f64) -> Option<u64> {
        let sys = SizedChain::<N> {
            chain: &self.chain,
            loads: self.loads,
        };
        // the regimes are not state: they are those of the laws at the interval's start
        sys.mode_at(&self.x, &mut self.regimes);
        for k in 0..n_sub {
            let t = t0 + k as f64 * h;
            if !self
                .events
                .step(&mut self.rk4, &sys, &mut self.regimes, &mut self.x, t, h)
            {
                return Some(k);
            }
            sys.after_step(&mut self.x);
        }
        None
    }

    fn roll_back(&mut self, reason: String) -> StepError {
        self.x.copy_from_slice(&self.x_start);
        StepError::Diverged {
            t_last_good: self.time,
            reason,
        }
    }

    /// Why the state has left the model (a link or joint angle beyond pi/2), if it has.
    pub fn angle_out_of_range(&self) -> Option<String> {
        let n = self.params.n;
        let l = self.params.l;
        let p = &self.x[..=n];
        if self.chain.is_exact() {
            // the exact chain: only a fold-back is refused, a link beyond the vertical at any
            // substep (the running maximum of |theta_k| follows every substep)
            let theta_max = self.x[self.chain.layout().theta_max()];
            if theta_max >= crate::model::exact::FOLD_BACK || theta_max.is_nan() {
                let k = (1..=n)
                    .max_by(|&a, &b| p[a].abs().total_cmp(&p[b].abs()))
                    .unwrap_or(1);
                return Some(format!(
                    "the chain folded back: |theta| reached {theta_max:.4} rad, beyond pi/2 \
                     (link {k} now at {:.4} rad); kinematics = exact refuses a link beyond the \
                     vertical",
                    p[k]
                ));
            }
            return None;
        }
        let mut theta_prev = 0.0;
        for k in 1..=n {
            let theta = (p[k] - p[k - 1]) / l;
            if theta.abs() > ANGLE_LIMIT {
                return Some(format!(
                    "the state diverged: link {k} angle theta = {theta:.4} rad exceeds pi/2"
                ));
            }
            if k > 1 && (theta - theta_prev).abs() > ANGLE_LIMIT {
                return Some(format!(
                    "the state diverged: joint {} angle alpha = {:.4} rad exceeds pi/2",
                    k - 1,
                    theta - theta_prev
                ));
            }
            theta_prev = theta;
        }
        None
    }

    /// Number of switches located since the simulation was made or restored (`locate_events`).
    pub fn located_events(&self) -> u64 {
        self.events.located()
    }

    /// Every output at the current state and inputs.
    pub fn outputs(&self) -> Outputs {
        Outputs::compute(&self.chain, &self.x, self.loads)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::events::InMode;

    /// `ẋ = SLOPES[m]` in mode `m`, the mode `m` holding for `x` in
    /// `(BOUNDS[m−1], BOUNDS[m]]`: a piecewise-linear exact solution with kinks where `x` crosses
    /// a bound, which RK4 integrates exactly on each piece.
    struct Ramps;
    const BOUNDS: [f64; 2] = [0.5, 0.6];
    const SLOPES: [f64; 3] = [1.0, 3.0, 5.0];

    impl SwitchedSystem for Ramps {
        type Mode = usize;
        fn dim(&self) -> usize {
            1
        }
        fn guard_count(&self) -> usize {
            2
        }
        fn mode_at(&self, x: &[f64], mode: &mut usize) {
            *mode = BOUNDS.iter().filter(|&&b| x[0] > b).count();
        }
        fn guards(&self, x: &[f64], mode: &usize, g: &mut [f64]) {
            let lower = if *mode > 0 {
                x[0] - BOUNDS[*mode - 1]
            } else {
                1.0
            };
            let upper = if *mode < 2 { BOUNDS[*mode] - x[0] } else { 1.0 };
            g.copy_from_slice(&[lower, upper]);
        }
        fn derivative_in(&self, _x: &[f64], mode: &usize, dx: &mut [f64]) {
            dx[0] = SLOPES[*mode];
        }
    }

    /// The exact solution from `x(0) = 0`.
    fn exact(t: f64) -> f64 {
        let t1 = BOUNDS[0] / SLOPES[0];
        let t2 = t1 + (BOUNDS[1] - BOUNDS[0]) / SLOPES[1];
        if t <= t1 {
            SLOPES[0] * t
        } else if t <= t2 {
            BOUNDS[0] + SLOPES[1] * (t - t1)
        } else {
            BOUNDS[1] + SLOPES[2] * (t - t2)
        }
    }

    /// Both switches fall inside one substep of 0.3: each is located to a few ulps and the
    /// result is exact to round-off, where integrating across them with the sign test at each
    /// stage would be off by O(h).
    #[test]
    fn switches_inside_a_substep_are_located_to_round_off() {
        let (mut rk4, mut ev) = (Rk4::new(1), EventRk4::new(1, 2));
        let (mut x, mut mode) = (vec![0.0], 0);
        let h = 0.3;
        for k in 0..4 {
            let t = k as f64 * h;
            assert!(ev.step(&mut rk4, &Ramps, &mut mode, &mut x, t, h));
            let t_end = (k + 1) as f64 * h;
            assert!(
                (x[0] - exact(t_end)).abs() <= 1e-14,
                "t = {t_end}: {} vs {}",
                x[0],
                exact(t_end)
            );
        }
        assert_eq!((mode, ev.located()), (2, 2));
    }

    /// A step keeps the state it started from: the event locator restarts a substep from it.
    #[test]
    fn a_step_keeps_the_previous_state() {
        let mut rk4 = Rk4::new(1);
        let mut x = vec![0.25];
        assert!(rk4.step(
            &InMode {
                sys: &Ramps,
                mode: &0
            },
            &mut x,
            0.1
        ));
        assert_eq!((x[0], rk4.previous()), (0.35, &[0.25][..]));
    }
}
