//! The version-neutral part of an FMI instance: a [`crate::instance::Instance`] plus what every
//! FMI version adds — the state machine state, the copy of the importer's logger, the experiment
//! (start, stop, tolerance), the last successful time — in one [`Session`], with the safe methods
//! both faces ([`crate::fmi2::component`], [`crate::fmi3::component`]) call: the experiment, the
//! initialisation, the communication step, reading a variable, the FMU state. Every method
//! returns a `Result`; the `Err` text is logged by the caller and puts the instance in the Error
//! state.

use super::log::Logger;
use super::machine::{Function, MachineState};
use super::state::Snapshot;
use crate::instance::Instance;
use crate::integrate::StepError;
use crate::model::params::Params;
use crate::variables::{Causality, Family, Variability, Variable};

/// What a call achieved, when it did not fail.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// OK (`fmi2OK`, `fmi3OK`).
    Ok,
    /// Warning, with the message to log.
    Warning(String),
    /// Discard, with the message to log.
    Discard(String),
}

/// Result of a safe method: an [`Outcome`], or the reason of an Error (`fmi2Error`, `fmi3Error`).
pub type CallResult<T = Outcome> = Result<T, String>;

/// Relative tolerance on times (communication points, stop time). Importers accumulate
/// `t += h`, drifting by up to about one ulp per step (`0.1 + 2.8e-17` after one step of 0.1);
/// 1e-9 relative is about 4.5e6 ulp, which covers a million accumulated steps, yet a step that
/// short (below 1e-9 t) is not a distinct communication point for any master.
pub const TIME_RTOL: f64 = 1e-9;
/// Absolute tolerance on times (s), for times near 0.
pub const TIME_ATOL: f64 = 1e-12;

/// Whether two times (s) are the same communication point up to [`TIME_RTOL`], [`TIME_ATOL`].
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_ATOL + TIME_RTOL * a.abs().max(b.abs())
}

/// Start time, stop time and tolerance given by `fmi2SetupExperiment` or
/// `fmi3EnterInitializationMode`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Relative tolerance, if defined (unused: RK4 with a fixed substep `h_int`).
    pub tolerance: Option<f64>,
    /// Start time (s); the first `fmi2DoStep` must start here.
    pub start: f64,
    /// Stop time (s), if defined: no step may end after it.
    pub stop: Option<f64>,
}

impl Experiment {
    /// The experiment of `fmi2SetupExperiment` / `fmi3EnterInitializationMode`, checked: the
    /// times finite, the stop not before the start. The tolerance is not used (fixed-step RK4):
    /// a non-finite one is an error like a non-finite time, a non-positive one is dropped with
    /// a warning; what is stored is always finite, so every experiment serializes and restores.
    pub fn new(
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult<(Experiment, Outcome)> {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start}"
                ));
            }
        }
        let (tolerance, outcome) = match tolerance {
            Some(tol) if !tol.is_finite() => {
                return Err(format!("tolerance = {tol} is not finite"));
            }
            Some(tol) if tol <= 0.0 => (
                None,
                Outcome::Warning(format!(
                    "tolerance = {tol} is not positive; ignored (RK4 with a fixed substep does not use it)"
                )),
            ),
            t => (t, Outcome::Ok),
        };
        Ok((
            Experiment {
                tolerance,
                start,
                stop,
            },
            outcome,
        ))
    }
}

/// How a communication step ended, when it did not fail: see [`step`].
#[derive(Clone, Debug, PartialEq)]
pub enum Stepped {
    /// The beam reached the end of the step.
    Completed,
    /// The step was not completed; the beam stays at `t_last_good` (s).
    Discarded {
        /// Time (s) at which the beam stays.
        t_last_good: f64,
        /// Why, for the log; `last_time` names the importer's way to ask for the time.
        reason: String,
    },
}

/// One communication step of `inst` (experiment `experiment`) from the master's `t`
/// (s) over `h` (s), shared by `fmi2DoStep` and `fmi3DoStep`: `t` must match the beam's time up
/// to [`same_time`] (then the beam re-anchors to it), `h` must be positive and finite, `t + h`
/// must not pass a defined stop time, and the work must be at most
/// [`crate::integrate::MAX_STEP_WORK`] (the one check, [`Instance::advance`]'s). A non-finite input
/// or a diverging state gives [`Stepped::Discarded`] with the beam left at the last good time;
/// `last_time` names how the importer reads that time (`fmi2LastSuccessfulTime`, ...).
pub fn step(
    inst: &mut Instance,
    experiment: &Experiment,
    t: f64,
    h: f64,
    last_time: &str,
) -> CallResult<Stepped> {
    let now = inst.time();
    if !t.is_finite() || !same_time(t, now) {
        return Err(format!(
            "currentCommunicationPoint = {t} s does not match the FMU's time {now} s"
        ));
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(format!(
            "communicationStepSize = {h} s must be positive and finite"
        ));
    }
    let t_end = t + h;
    if let Some(stop) = experiment.stop {
        if t_end > stop && !same_time(t_end, stop) {
            return Err(format!(
                "a step from t = {t} s by h = {h} s ends at {t_end} s, after the stop time {stop} s"
            ));
        }
    }
    match inst.advance(t, t_end) {
        Ok(_) => Ok(Stepped::Completed),
        Err(StepError::NonFiniteInput(name, v)) => Ok(Stepped::Discarded {
            t_last_good: t,
            reason: format!(
                "input {name} = {v} is not finite; the step from t = {t} s was not taken \
                 ({last_time} = {t} s)"
            ),
        }),
        Err(StepError::Diverged {
            t_last_good,
            reason,
        }) => Ok(Stepped::Discarded {
            t_last_good,
            reason: format!(
                "{reason} during the step from t = {t} s to {t_end} s; the beam stays at \
                 t = {t_last_good} s ({last_time})"
            ),
        }),
        Err(e @ StepError::TooMuchWork { .. }) => {
            Err(format!("communicationStepSize = {h} s is too long: {e}"))
        }
        Err(e @ StepError::BadInterval { .. }) => Err(e.to_string()),
    }
}

impl Default for Experiment {
    fn default() -> Self {
        Experiment {
            tolerance: None,
            start: 0.0,
            stop: None,
        }
    }
}

/// An FMI instance's state apart from its version's extras (see the module doc), for the
/// machine `S` of that version.
#[derive(Debug)]
pub struct Session<S: MachineState> {
    /// The beam behind the variable table.
    pub(crate) inst: Instance,
    /// FMI state-machine state.
    pub(crate) state: S,
    /// The importer's logger (copied), instance name and debug-logging settings.
    pub(crate) log: Logger,
    /// `loggingOn` as given at instantiation, restored by a reset.
    logging_on_at_instantiate: bool,
    /// Structure size `N`.
    pub(crate) n: usize,
    /// The parameters' defaults for `N`, kept for a reset and for deserializing an FMU state.
    pub(crate) defaults: Params,
    /// Start, stop, tolerance.
    pub(crate) experiment: Experiment,
    /// Time (s) of the last successful step (or the start), reported after a Discard.
    pub(crate) last_successful_time: f64,
    /// Whether the last step was discarded: outputs that the inputs as set make non-finite
    /// then read at the last finite inputs ([`Session::read`]).
    discarded: bool,
    /// Whether that reading was already explained by a warning since the discard.
    warned: bool,
    /// The warning a read owes the caller, returned by [`Session::reads_done`].
    warning: Option<String>,
    /// Whether the instance was made for Model Exchange (else Co-Simulation).
    pub(crate) model_exchange: bool,
    /// Workspace of the Model Exchange evaluations ([`super::exchange`]), sized at first use.
    pub(crate) scratch: Vec<f64>,
}

impl<S: MachineState> Session<S> {
    /// A fresh session in state `state` for `n` links with parameters `defaults`.
    pub fn new(n: usize, defaults: Params, state: S, log: Logger) -> Self {
        let logging_on_at_instantiate = log.debug();
        Session {
            inst: Instance::from_defaults(defaults.clone()),
            state,
            log,
            logging_on_at_instantiate,
            n,
            defaults,
            experiment: Experiment::default(),
            last_successful_time: 0.0,
            discarded: false,
            warned: false,
            warning: None,
            model_exchange: false,
            scratch: Vec::new(),
        }
    }

    /// A reset: exactly the session [`Session::new`] made for `n` links and `defaults`, in
    /// state `state`; only the logger and the instance name are kept, debug logging as at
    /// instantiation.
    pub fn reset(&mut self, n: usize, defaults: Params, state: S) -> CallResult {
        self.inst = Instance::from_defaults(defaults.clone());
        self.n = n;
        self.defaults = defaults;
        self.state = state;
        self.experiment = Experiment::default();
        self.last_successful_time = 0.0;
        self.clear_discard();
        self.log
            .set_debug_logging(self.logging_on_at_instantiate, &[]);
        Ok(Outcome::Ok)
    }

    /// Replaces the beam with a fresh one for `n` links and `defaults` (FMI 3.0's structural
    /// parameter `N`), state and experiment unchanged.
    pub fn reconfigure(&mut self, n: usize, defaults: Params) {
        self.inst = Instance::from_defaults(defaults.clone());
        self.n = n;
        self.defaults = defaults;
    }

    /// Stores the experiment; the start time becomes the beam's.
    pub fn set_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        let (experiment, outcome) = Experiment::new(tolerance, start, stop)?;
        self.experiment = experiment;
        self.inst.set_t_start(start);
        self.last_successful_time = start;
        Ok(outcome)
    }

    /// Validates every parameter and computes the initial state (the static equilibrium when
    /// `init_static`), then enters `next`.
    pub fn initialize(&mut self, next: S) -> CallResult {
        self.inst
            .initialize()
            .map_err(|e| format!("cannot initialise: {e}"))?;
        self.last_successful_time = self.inst.time();
        self.clear_discard();
        self.state = next;
        Ok(Outcome::Ok)
    }

    /// A communication step from the master's `t` over `h` (s), [`step`]; returns the outcome
    /// and the time the beam reached. A Discard enters `discarded` if given (FMI 2.0's
    /// StepFailed), else leaves the state as it is (FMI 3.0 stays in Step Mode).
    pub fn do_step(
        &mut self,
        t: f64,
        h: f64,
        last_time: &str,
        discarded: Option<S>,
    ) -> CallResult<(Outcome, f64)> {
        match step(&mut self.inst, &self.experiment, t, h, last_time)? {
            Stepped::Completed => {
                self.last_successful_time = t + h;
                self.clear_discard();
                Ok((Outcome::Ok, t + h))
            }
            Stepped::Discarded {
                t_last_good,
                reason,
            } => {
                if let Some(s) = discarded {
                    self.state = s;
                }
                self.last_successful_time = t_last_good;
                self.discarded = true;
                self.warned = false;
                Ok((Outcome::Discard(reason), t_last_good))
            }
        }
    }

    /// Marks a refused evaluation (a Model Exchange call with a non-finite input): outputs read
    /// at the last finite inputs until the next success, as after a discarded step.
    pub(crate) fn mark_discarded(&mut self) {
        if !self.discarded {
            self.discarded = true;
            self.warned = false;
        }
    }

    fn clear_discard(&mut self) {
        self.discarded = false;
        self.warned = false;
        self.warning = None;
    }

    /// Reads variable `v`; refuses a non-finite value rather than publishing it, except an
    /// input, which reads back as set. In the Error state every variable reads at the last good
    /// state (FMI allows the getters there for the host's diagnostics; see
    /// [`Instance::get_last_good`]). After a discarded step an output that the inputs as set
    /// make non-finite (a feedthrough of a NaN input) reads as the last finite inputs give it,
    /// so that a master reading every output in one call gets them all; the first such read
    /// owes a warning ([`Session::reads_done`]).
    pub fn read(&mut self, v: &Variable) -> CallResult<f64> {
        let x = if self.state == S::ERROR {
            self.inst.get_last_good(v)
        } else {
            self.inst.get_var(v)
        }
        .map_err(|e| e.to_string())?;
        if x.is_finite() || v.family.causality == Causality::Input {
            return Ok(x);
        }
        if self.discarded {
            let good = self.inst.get_last_good(v).map_err(|e| e.to_string())?;
            if !self.warned {
                self.warned = true;
                self.warning = Some(format!(
                    "{} = {x} with the inputs as set; after the discarded step it reads {good}, \
                     as the last finite inputs give it ({}) (this warning is given once)",
                    v.name(),
                    self.refused_inputs()
                ));
            }
            return Ok(good);
        }
        Err(format!(
            "{} = {x} is not finite with the inputs as set; not published",
            v.name()
        ))
    }

    /// The end of a getter's reads: OK, or the warning one of them owes.
    pub fn reads_done(&mut self) -> Outcome {
        match self.warning.take() {
            Some(msg) => Outcome::Warning(msg),
            None => Outcome::Ok,
        }
    }

    /// "T_r = NaN read as 0.5, ..." for every input that is not finite as set.
    fn refused_inputs(&self) -> String {
        let inputs = self.inst.table().iter().filter_map(|v| {
            if v.family.causality != Causality::Input {
                return None;
            }
            let now = self.inst.get_var(&v).ok()?;
            let good = self.inst.get_last_good(&v).ok()?;
            (!now.is_finite()).then(|| format!("{} = {now} read as {good}", v.name()))
        });
        inputs.collect::<Vec<_>>().join(", ")
    }

    /// `Err` with the reason when `f` may not be called in the current state.
    pub fn check(&self, f: Function<S>) -> Result<(), String> {
        f.check(self.state)
    }

    /// Enters the Error state (unless Fatal), or the Fatal state. A warning a failed getter's
    /// reads owed is dropped with the call.
    pub fn fail(&mut self, fatal: bool) {
        self.warning = None;
        if fatal {
            self.state = S::FATAL;
        } else if self.state != S::FATAL {
            self.state = S::ERROR;
        }
    }

    /// A copy of the instance's state (`fmi2GetFMUstate`, `fmi3GetFMUState`).
    pub fn snapshot(&self) -> Snapshot<S> {
        Snapshot {
            magic: S::SNAPSHOT_MAGIC,
            n: self.n,
            inst: self.inst.clone(),
            state: self.state,
            experiment: self.experiment,
            last_successful_time: self.last_successful_time,
        }
    }

    /// Restores `s` (taken from an instance of the same FMU and `N`), FMI state included, so a
    /// restore right after instantiation can go straight to a step.
    pub fn restore(&mut self, s: &Snapshot<S>) -> CallResult<()> {
        if s.n != self.n {
            let (context, hint) = S::RESTORE_N;
            return Err(format!(
                "the FMU state is for N = {} links, {context} N = {}{hint}",
                s.n, self.n
            ));
        }
        if let Some(me) = s.state.model_exchange() {
            if me != self.model_exchange {
                let kind = |me: bool| {
                    if me {
                        "Model Exchange"
                    } else {
                        "Co-Simulation"
                    }
                };
                return Err(format!(
                    "the FMU state was taken in {} state {}; this is a {} instance",
                    kind(me),
                    s.state.name(),
                    kind(self.model_exchange)
                ));
            }
        }
        self.inst = s.inst.clone();
        self.state = s.state;
        self.experiment = s.experiment;
        self.last_successful_time = s.last_successful_time;
        self.clear_discard();
        Ok(())
    }
}

/// `Ok` if `ok`, else the refusal to set `name` (of family `f`) in state `state`, with `hint`
/// on what can be set there.
pub fn settable<S: MachineState>(
    name: &str,
    f: &Family,
    state: S,
    ok: bool,
    hint: &str,
) -> CallResult<()> {
    if ok {
        return Ok(());
    }
    Err(format!(
        "{name} is {} and cannot be set in state {}{hint}",
        kind_of(f),
        state.name()
    ))
}

/// What family `f` is, for a refusal to set it: "a constant", "an output", ...
fn kind_of(f: &Family) -> &'static str {
    match (f.causality, f.variability) {
        (_, Variability::Constant) => "a constant",
        (Causality::Parameter, _) => "a fixed parameter",
        (Causality::CalculatedParameter, _) => "a calculated parameter",
        (Causality::Output, _) => "an output",
        (Causality::Independent, _) => "the independent variable",
        (Causality::Input, _) => "an input",
        (Causality::Local, _) => "a local variable (a continuous state or its derivative)",
    }
}
