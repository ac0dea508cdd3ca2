//! One FMI 3.0 instance: a [`crate::instance::Instance`] for the configured `N`, the FMI 3.0
//! state, the logger, the experiment and the last successful time, and the safe methods the
//! exported functions call. Every method returns a `Result`; the `Err` text is logged by the
//! caller and puts the instance in the Error state.
//!
//! Values are exchanged per FMI 3.0 variable ([`crate::variables3`]): a variable contributes
//! one value if scalar, `N` or `N − 1` if an array, in element order, and the `nValues` of a
//! call must be the sum over its value references; otherwise nothing is read or written and the
//! error names each variable with its size.

use super::machine::State;
use crate::description3;
use crate::fmi::component::{step, CallResult, Experiment, Outcome, Stepped};
use crate::fmi::log::Logger;
use crate::fmi::state::Snapshot;
use crate::instance::Instance;
use crate::model::params::{Params, DEFAULT_LINKS};
use crate::variables::{Causality, Initial, Shape, Variability, Variable};
use crate::variables3::{self as v3, Kind3, Type3, Variable3, MAX_FMI3_LINKS};

/// Tag stored first in every [`Component3`].
pub const COMPONENT3_MAGIC: u64 = 0x5353_5452_5543_3346; // "SSTRUC3F"

/// An FMI 3.0 instance (see the module doc).
#[derive(Debug)]
#[repr(C)]
pub struct Component3 {
    /// [`COMPONENT3_MAGIC`] while alive.
    pub(crate) magic: u64,
    /// The beam, for the configured `N`.
    pub(crate) inst: Instance,
    /// FMI 3.0 state.
    pub(crate) state: State,
    /// Logger, instance name, debug-logging settings.
    pub(crate) log: Logger,
    /// `loggingOn` at instantiation, restored by `fmi3Reset`.
    logging_on_at_instantiate: bool,
    /// The configured structure size `N`.
    pub(crate) n: usize,
    /// MODEL.md's defaults for `N` (what a reset or a deserialized state starts from).
    pub(crate) defaults: Params,
    /// The instantiation token of the description, [`description3::token`].
    pub(crate) token: String,
    /// Start, stop, tolerance of `fmi3EnterInitializationMode`.
    pub(crate) experiment: Experiment,
    /// Time (s) the beam reached at the end of the last step (or the start).
    pub(crate) last_successful_time: f64,
}

/// The values of the variables `vrs` in one call: each variable and where its values start.
type Layout = Vec<(Variable3, usize)>;

impl Component3 {
    /// `fmi3InstantiateCoSimulation`: checks the instance name, the token and the intermediate
    /// variables, then builds the beam for the default `N`.
    pub fn instantiate(
        instance_name: Option<&str>,
        token: Option<&str>,
        n_required_intermediate: usize,
        log: Logger,
    ) -> CallResult<Component3> {
        match instance_name {
            Some(s) if !s.trim().is_empty() => {}
            _ => return Err("instanceName is NULL or empty".into()),
        }
        let token = token.ok_or("instantiationToken is NULL")?;
        let expected = description3::token();
        if token != expected {
            return Err(format!(
                "instantiationToken '{token}' does not match this binary's '{expected}': the \
                 modelDescription.xml and the binary come from different builds"
            ));
        }
        if n_required_intermediate > 0 {
            return Err(format!(
                "{n_required_intermediate} requiredIntermediateVariables given, but this FMU has \
                 no intermediate update (providesIntermediateUpdate = false)"
            ));
        }
        let defaults = Params::defaults(DEFAULT_LINKS);
        let inst = Instance::from_defaults(defaults.clone());
        let logging_on_at_instantiate = log.debug();
        Ok(Component3 {
            magic: COMPONENT3_MAGIC,
            inst,
            state: State::Instantiated,
            log,
            logging_on_at_instantiate,
            n: DEFAULT_LINKS,
            defaults,
            token: expected,
            experiment: Experiment::default(),
            last_successful_time: 0.0,
        })
    }

    /// `fmi3Reset`: exactly the state after instantiation (the default `N` and its defaults,
    /// time, state machine, debug logging as given then).
    pub fn reset(&mut self) -> CallResult {
        self.defaults = Params::defaults(DEFAULT_LINKS);
        self.inst = Instance::from_defaults(self.defaults.clone());
        self.n = DEFAULT_LINKS;
        self.state = State::Instantiated;
        self.experiment = Experiment::default();
        self.last_successful_time = 0.0;
        self.log
            .set_debug_logging(self.logging_on_at_instantiate, &[]);
        Ok(Outcome::Ok)
    }

    /// `fmi3EnterConfigurationMode`: from Instantiated; from Step Mode it would be
    /// Reconfiguration Mode, which needs a tunable structural parameter, and `N` is fixed.
    pub fn enter_configuration_mode(&mut self) -> CallResult {
        if self.state == State::StepMode {
            return Err(
                "Reconfiguration Mode is not supported: the structural parameter N has \
                        variability=\"fixed\" (a beam cannot change its number of links while it \
                        moves); call fmi3Reset, then fmi3EnterConfigurationMode"
                    .into(),
            );
        }
        self.state = State::ConfigurationMode;
        Ok(Outcome::Ok)
    }

    /// `fmi3ExitConfigurationMode`.
    pub fn exit_configuration_mode(&mut self) -> CallResult {
        self.state = State::Instantiated;
        Ok(Outcome::Ok)
    }

    /// `fmi3EnterInitializationMode`: stores the experiment; the start time becomes the beam's.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        let (experiment, outcome) = Experiment::new(tolerance, start, stop)?;
        self.experiment = experiment;
        self.inst.set_t_start(start);
        self.last_successful_time = start;
        self.state = State::InitializationMode;
        Ok(outcome)
    }

    /// `fmi3ExitInitializationMode`: validates every parameter and computes the initial state.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.inst
            .initialize()
            .map_err(|e| format!("cannot initialise: {e}"))?;
        self.last_successful_time = self.inst.time();
        self.state = State::StepMode;
        Ok(Outcome::Ok)
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.state = State::Terminated;
        Ok(Outcome::Ok)
    }

    /// The variables `vrs` of type `ty` and where each one's values start; `Err` unless the
    /// call's `n_values` is exactly their total number of values.
    fn layout(&self, vrs: &[u32], ty: Type3, n_values: usize) -> CallResult<Layout> {
        let mut out = Vec::with_capacity(vrs.len());
        let mut at = 0usize;
        for &vr in vrs {
            let v = v3::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
            if v.ty() != ty {
                return Err(format!(
                    "variable {} (vr {vr}) is {}, not {}",
                    v.name(),
                    v.ty().name(),
                    ty.name()
                ));
            }
            out.push((v, at));
            at += v.count(self.n);
        }
        if at != n_values {
            let sizes: Vec<String> = out
                .iter()
                .map(|(v, _)| format!("{} has {}", v.name(), self.size_text(v)))
                .collect();
            return Err(format!(
                "nValues = {n_values}, but {} value{} expected: {}",
                at,
                if at == 1 { " is" } else { "s are" },
                sizes.join(", ")
            ));
        }
        Ok(out)
    }

    /// "1 value", "9 elements (N - 1 with N = 10)", ...
    fn size_text(&self, v: &Variable3) -> String {
        let c = v.count(self.n);
        match v.shape() {
            Shape::Scalar => "1 value (scalar)".to_string(),
            Shape::PerLink => format!("{c} elements (N = {})", self.n),
            Shape::PerJoint => format!("{c} elements (N - 1 with N = {})", self.n),
        }
    }

    /// The table variable behind element `e` (0-based) of family variable `v`.
    fn element(&self, v: &Variable3, e: usize) -> Variable {
        let f = v.family().expect("only families have table variables");
        let index = if f.shape == Shape::Scalar { 0 } else { e + 1 };
        Variable {
            family: f,
            index,
            vr: self.inst.table().vr_of(f.var, index),
        }
    }

    /// Reads variables of type `ty` into `out` (position, value as a real; Booleans 0/1, the
    /// structural parameters as their value); refuses a non-finite value of anything but an
    /// input rather than publishing it. In the Error state every variable reads at the last good
    /// state ([`Instance::get_last_good`]), for the host's diagnostics.
    pub fn get(
        &self,
        vrs: &[u32],
        ty: Type3,
        n_values: usize,
        mut out: impl FnMut(usize, f64),
    ) -> CallResult {
        let layout = self.layout(vrs, ty, n_values)?;
        for (v, at) in &layout {
            if v.is_structural() {
                let x = match v.kind {
                    Kind3::NJoints => self.n - 1,
                    _ => self.n,
                };
                out(*at, x as f64);
                continue;
            }
            for e in 0..v.count(self.n) {
                let var = self.element(v, e);
                // in Error every variable reads at the last good state, as FMI 2.0's getters do
                let x = if self.state == State::Error {
                    self.inst.get_last_good(&var)
                } else {
                    self.inst.get_var(&var)
                }
                .map_err(|e| e.to_string())?;
                if !x.is_finite() && var.family.causality != Causality::Input {
                    return Err(format!(
                        "{} = {x} is not finite with the inputs as set; not published",
                        var.name()
                    ));
                }
                out(at + e, x);
            }
            self.log
                .call(|| format!("  {} ({} values)", v.name(), v.count(self.n)));
        }
        Ok(Outcome::Ok)
    }

    /// Whether `v` may be set now (FMI 3.0 §2.3: in Configuration Mode the structural
    /// parameters only; in Instantiated the variables with initial exact and inputs; in
    /// Initialization Mode the same; in Step Mode inputs only).
    fn check_settable(&self, v: &Variable3) -> CallResult<()> {
        if v.is_structural() {
            return match self.state {
                State::ConfigurationMode => Ok(()),
                s => Err(format!(
                    "{} is a structural parameter and cannot be set in state {}: set it in \
                     Configuration Mode (fmi3EnterConfigurationMode after instantiation or \
                     fmi3Reset)",
                    v.name(),
                    s.name()
                )),
            };
        }
        let f = v.family().expect("non-structural variables are families");
        let input = f.causality == Causality::Input;
        let exact = f.initial == Some(Initial::Exact) && f.variability != Variability::Constant;
        let ok = match self.state {
            State::Instantiated | State::InitializationMode => input || exact,
            State::StepMode => input,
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
                State::ConfigurationMode => " (only the structural parameters N, N_joints can)",
                State::StepMode => " (only inputs can)",
                _ => " (only inputs and parameters with initial=\"exact\" can)",
            }
        ))
    }

    /// Writes variables of type `ty` from `value(position)`; the sizes and every variable's
    /// settability are checked before anything is written, then stops at the first refused
    /// value.
    pub fn set(
        &mut self,
        vrs: &[u32],
        ty: Type3,
        n_values: usize,
        value: impl Fn(usize) -> f64,
    ) -> CallResult {
        let layout = self.layout(vrs, ty, n_values)?;
        for (v, _) in &layout {
            self.check_settable(v)?;
        }
        for (v, at) in &layout {
            if v.is_structural() {
                self.set_structural(v, value(*at))?;
                continue;
            }
            for e in 0..v.count(self.n) {
                let var = self.element(v, e);
                let x = value(at + e);
                self.log.call(|| format!("  {} := {x}", var.name()));
                self.inst.set_var(&var, x).map_err(|e| e.to_string())?;
            }
        }
        Ok(Outcome::Ok)
    }

    /// Sets `N` (rebuilding the beam with the defaults for the new `N` when it changes) or
    /// checks `N_joints = N − 1`.
    fn set_structural(&mut self, v: &Variable3, x: f64) -> CallResult<()> {
        // the value came from a uint64_t; f64 holds every value up to 2^53 exactly, and any
        // larger one is out of bounds anyway
        match v.kind {
            Kind3::NJoints => {
                if x != (self.n - 1) as f64 {
                    return Err(format!(
                        "N_joints = {x} is refused: it is N - 1 = {} and follows N (set N instead)",
                        self.n - 1
                    ));
                }
                Ok(())
            }
            _ => {
                if !(x >= 2.0 && x <= MAX_FMI3_LINKS as f64) {
                    return Err(format!(
                        "N = {x} is out of bounds: 2 <= N <= {MAX_FMI3_LINKS} (modelDescription.xml \
                         min and max); N stays {}",
                        self.n
                    ));
                }
                let n = x as usize;
                self.log.call(|| format!("  N := {n}"));
                if n != self.n {
                    self.defaults = Params::defaults(n);
                    self.inst = Instance::from_defaults(self.defaults.clone());
                    self.n = n;
                }
                Ok(())
            }
        }
    }

    /// `fmi3DoStep` from the master's `t` over `h` (s): the step of FMI 2.0
    /// ([`step`]); returns the status and the time the beam reached (`lastSuccessfulTime`). A
    /// Discard leaves the instance in Step Mode at the last good time (FMI 3.0 has no
    /// StepFailed state): the master may roll back with `fmi3SetFMUState`, retry from that
    /// time, or terminate.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult<(Outcome, f64)> {
        let stepped = step(&mut self.inst, &self.experiment, t, h, "lastSuccessfulTime")?;
        match stepped {
            Stepped::Completed => {
                self.last_successful_time = t + h;
                Ok((Outcome::Ok, t + h))
            }
            Stepped::Discarded {
                t_last_good,
                reason,
            } => {
                self.last_successful_time = t_last_good;
                Ok((Outcome::Discard(reason), t_last_good))
            }
        }
    }

    /// `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies`: the dependencies
    /// of output `vr` for the configured `N`, per element (see
    /// [`v3::output_dependencies`]); any other variable is refused with the reason.
    pub fn dependencies(&self, vr: u32) -> CallResult<Vec<(usize, u32, usize)>> {
        let v = v3::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        match v.family() {
            Some(_) if v.is_output() => Ok(v3::output_dependencies(&v, self.n)),
            _ => Err(format!(
                "{} (vr {vr}) is a {}, not an output: ModelStructure gives dependencies of the \
                 outputs (the initial unknowns may depend on every parameter and input)",
                v.name(),
                v.causality()
            )),
        }
    }
}

impl Component3 {
    /// `fmi3GetFMUState`: a copy of the instance's state.
    pub fn snapshot(&self) -> Snapshot<State> {
        Snapshot {
            magic: <State as crate::fmi::state::MachineState>::SNAPSHOT_MAGIC,
            n: self.n,
            inst: self.inst.clone(),
            state: self.state,
            experiment: self.experiment,
            last_successful_time: self.last_successful_time,
        }
    }

    /// `fmi3SetFMUState`: restores `s`, FMI state included; refused when `s` was taken at
    /// another `N` than the instance is configured with.
    pub fn restore(&mut self, s: &Snapshot<State>) -> CallResult<()> {
        if s.n != self.n {
            return Err(format!(
                "the FMU state is for N = {} links, this instance is configured with N = {} \
                 (set N in Configuration Mode first)",
                s.n, self.n
            ));
        }
        self.inst = s.inst.clone();
        self.state = s.state;
        self.experiment = s.experiment;
        self.last_successful_time = s.last_successful_time;
        Ok(())
    }
}
