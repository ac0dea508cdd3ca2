//! One FMU instance: a [`crate::instance::Instance`] plus everything FMI adds — the state
//! machine state, the copy of the importer's logger, the experiment (start, stop, tolerance),
//! the last successful time — and the safe methods the exported functions call. Every method
//! returns a `Result`; the `Err` text is logged by the caller and puts the instance in the Error
//! state.

use super::log::Logger;
use super::machine::FmiState;
use super::resource;
use crate::description;
use crate::instance::Instance;
use crate::integrate::StepError;
use crate::model::params::{Params, DEFAULT_LINKS};
use crate::variables::{Causality, Initial, VarType, Variability, Variable};

/// What a call achieved, when it did not fail.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`, with the message to log.
    Warning(String),
    /// `fmi2Discard`, with the message to log.
    Discard(String),
}

/// Result of a safe method: an [`Outcome`], or the reason of an `fmi2Error`.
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

/// Start time, stop time and tolerance given by `fmi2SetupExperiment`.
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

/// Tag stored first in every [`Component`], checked before an `fmi2Component` is used, so that a
/// foreign or freed-and-reused pointer is refused rather than misread where it can be.
pub const COMPONENT_MAGIC: u64 = 0x5353_5452_5543_5446; // "SSTRUCTF"

/// An FMU instance (see the module doc).
#[derive(Debug)]
// repr(C): the tag is the first 8 bytes, so checking it reads inside any tagged allocation
#[repr(C)]
pub struct Component {
    /// [`COMPONENT_MAGIC`] while alive.
    pub(crate) magic: u64,
    /// The beam behind the variable table.
    pub(crate) inst: Instance,
    /// FMI state-machine state.
    pub(crate) state: FmiState,
    /// The importer's logger (copied), instance name and debug-logging settings.
    pub(crate) log: Logger,
    /// `loggingOn` as given to `fmi2Instantiate`, restored by `fmi2Reset`.
    logging_on_at_instantiate: bool,
    /// Structure size `N`, read from the resources.
    pub(crate) n: usize,
    /// The GUID of this FMU, `description::guid(n)` (as recorded in its resources).
    pub(crate) guid: String,
    /// The parameters' defaults for `N` (`Params::defaults(n)`), kept for `fmi2Reset` and
    /// `fmi2DeSerializeFMUstate`.
    pub(crate) defaults: Params,
    /// Start, stop, tolerance.
    pub(crate) experiment: Experiment,
    /// Time (s) of the last successful step (or the start), reported after a Discard.
    pub(crate) last_successful_time: f64,
}

impl Component {
    /// `fmi2Instantiate`: checks the interface type, the instance name, the resources and the
    /// GUID, in that order, before allocating the beam.
    pub fn instantiate(
        instance_name: Option<&str>,
        co_simulation: bool,
        guid: Option<&str>,
        resource_location: Option<&str>,
        log: Logger,
    ) -> CallResult<Component> {
        if !co_simulation {
            return Err(
                "fmuType is not fmi2CoSimulation: this FMU implements Co-Simulation only".into(),
            );
        }
        match instance_name {
            Some(s) if !s.is_empty() => {}
            _ => return Err("instanceName is NULL or empty".into()),
        }
        let guid = guid.ok_or("fmuGUID is NULL")?;
        let config = match resource::resource_dir(resource_location)? {
            Some(dir) => Some(resource::read_config(&dir)?),
            None => None,
        };
        // the GUID and the defaults' substep as packaged (the stamp), checked to be this
        // build's own; without a stamp both are computed (O(N) hashing and power iterations)
        let (n, expected, defaults) = match config {
            Some(resource::Config {
                stamp: Some(stamp), ..
            }) => {
                stamp.check_build()?;
                let defaults = stamp.defaults();
                (stamp.links, stamp.guid, defaults)
            }
            Some(resource::Config { links, stamp: None }) => (
                links,
                description::guid(links),
                Params::for_links(links).map_err(|e| e.to_string())?,
            ),
            None => (
                DEFAULT_LINKS,
                description::guid(DEFAULT_LINKS),
                Params::defaults(DEFAULT_LINKS),
            ),
        };
        if guid != expected {
            return Err(format!(
                "fmuGUID '{guid}' does not match this binary's GUID '{expected}' for N = {n} links \
                 (from {}): the modelDescription.xml and the binary come from different builds",
                match resource_location {
                    Some(s) if !s.is_empty() => "the FMU's resources",
                    _ => "the default, no resource location was given",
                }
            ));
        }
        let inst = Instance::from_defaults(defaults.clone());
        let logging_on_at_instantiate = log.debug();
        Ok(Component {
            magic: COMPONENT_MAGIC,
            inst,
            state: FmiState::Instantiated,
            log,
            logging_on_at_instantiate,
            n,
            guid: expected,
            defaults,
            experiment: Experiment::default(),
            last_successful_time: 0.0,
        })
    }

    /// `fmi2Reset`: exactly the state after `fmi2Instantiate` (defaults, time, state machine,
    /// debug logging as given then); only the logger and the instance name are kept.
    pub fn reset(&mut self) -> CallResult {
        self.inst = Instance::from_defaults(self.defaults.clone());
        self.state = FmiState::Instantiated;
        self.experiment = Experiment::default();
        self.last_successful_time = 0.0;
        self.log
            .set_debug_logging(self.logging_on_at_instantiate, &[]);
        Ok(Outcome::Ok)
    }

    /// `fmi2SetupExperiment`: stores the experiment; the start time becomes the FMU's time.
    pub fn setup_experiment(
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

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.state = FmiState::InitializationMode;
        Ok(Outcome::Ok)
    }

    /// `fmi2ExitInitializationMode`: validates every parameter and computes the initial state
    /// (the static equilibrium when `init_static`).
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.inst
            .initialize()
            .map_err(|e| format!("cannot initialise: {e}"))?;
        self.last_successful_time = self.inst.time();
        self.state = FmiState::StepComplete;
        Ok(Outcome::Ok)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.state = FmiState::Terminated;
        Ok(Outcome::Ok)
    }

    /// The variable with value reference `vr`, which must have type `ty`.
    fn variable(&self, vr: u32, ty: VarType) -> CallResult<Variable> {
        let v = self.inst.table().by_vr(vr).map_err(|e| e.to_string())?;
        if v.family.ty != ty {
            return Err(format!(
                "variable {} (vr {vr}) is {:?}, not {ty:?}",
                v.name(),
                v.family.ty
            ));
        }
        Ok(v)
    }

    /// Reads variables of type `ty` into `out` as reals (Booleans 0/1); refuses a non-finite
    /// value rather than publishing it, except an input, which reads back as set. In the Error
    /// state every variable reads at the last good state (FMI 2.0 allows the getters there for
    /// the host's diagnostics; see [`Instance::get_last_good`]), never a non-finite number.
    pub fn get(&self, vrs: &[u32], ty: VarType, mut out: impl FnMut(usize, f64)) -> CallResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.variable(vr, ty)?;
            let x = if self.state == FmiState::Error {
                self.inst.get_last_good(&v)
            } else {
                self.inst.get_var(&v)
            }
            .map_err(|e| e.to_string())?;
            // an input reads back as the master set it; anything else must be finite
            if !x.is_finite() && v.family.causality != Causality::Input {
                return Err(format!(
                    "{} = {x} is not finite with the inputs as set; not published",
                    v.name()
                ));
            }
            self.log.call(|| format!("  {} = {x} (vr {vr})", v.name()));
            out(k, x);
        }
        Ok(Outcome::Ok)
    }

    /// Whether variable `v` may be set in the current state (FMI 2.0 §4.2.4, as FMPy applies
    /// it: in Instantiated inputs and non-constant variables with initial exact or approx; in
    /// InitializationMode inputs and variables with initial exact; in StepComplete inputs).
    fn check_settable(&self, v: &Variable) -> CallResult<()> {
        let f = v.family;
        let input = f.causality == Causality::Input;
        let exact = f.initial == Some(Initial::Exact);
        let ok = match self.state {
            FmiState::Instantiated => input || (f.variability != Variability::Constant && exact),
            FmiState::InitializationMode => input || exact,
            FmiState::StepComplete => input,
            _ => false,
        };
        if ok {
            return Ok(());
        }
        let what = match (f.causality, f.variability) {
            (_, Variability::Constant) => "a constant",
            (Causality::Parameter, _) => "a fixed parameter",
            (Causality::CalculatedParameter, _) => "a calculated parameter",
            (Causality::Output, _) => "an output",
            (Causality::Independent, _) => "the independent variable",
            (Causality::Input, _) => "an input",
        };
        Err(format!(
            "{} is {what} and cannot be set in state {}{}",
            v.name(),
            self.state.name(),
            match self.state {
                FmiState::StepComplete => " (only inputs can)",
                _ => " (only inputs and parameters with initial=\"exact\" can)",
            }
        ))
    }

    /// Writes variables of type `ty` from reals; stops at the first refused one.
    pub fn set(&mut self, vrs: &[u32], ty: VarType, value: impl Fn(usize) -> f64) -> CallResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.variable(vr, ty)?;
            self.check_settable(&v)?;
            let x = value(k);
            self.log.call(|| format!("  {} := {x} (vr {vr})", v.name()));
            self.inst.set_var(&v, x).map_err(|e| e.to_string())?;
        }
        Ok(Outcome::Ok)
    }

    /// `fmi2DoStep` from the master's `t` (s) over `h` (s): `t` must match the FMU's time up to
    /// [`same_time`] (then the FMU re-anchors to it), `h` must be positive and finite, and
    /// `t + h` must not pass a defined stop time. A non-finite input or a diverging state gives
    /// Discard, the state StepFailed, and the beam left at the step's start.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        let stepped = step(
            &mut self.inst,
            &self.experiment,
            t,
            h,
            "fmi2LastSuccessfulTime",
        )?;
        match stepped {
            Stepped::Completed => {
                self.last_successful_time = t + h;
                Ok(Outcome::Ok)
            }
            Stepped::Discarded {
                t_last_good,
                reason,
            } => {
                self.state = FmiState::StepFailed;
                self.last_successful_time = t_last_good;
                Ok(Outcome::Discard(reason))
            }
        }
    }
}
