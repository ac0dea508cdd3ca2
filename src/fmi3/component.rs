//! One FMI 3.0 instance: the core's [`Session`] (beam for the configured `N`, FMI 3.0 state,
//! logger, experiment, last successful time) plus the instantiation token, and the safe methods
//! the exported functions call. Every method returns a `Result`; the `Err` text is logged by the
//! caller and puts the instance in the Error state.
//!
//! Values are exchanged per FMI 3.0 variable ([`crate::variables3`]): a variable contributes
//! one value if scalar, `N` or `N − 1` if an array, in element order, and the `nValues` of a
//! call must be the sum over its value references; otherwise nothing is read or written and the
//! error names each variable with its size.

use super::machine::State;
use crate::description3;
use crate::fmi::entry::FmuInstance;
use crate::fmi::exchange::Role;
use crate::fmi::log::Logger;
use crate::fmi::machine::MachineState;
use crate::fmi::session::{settable, CallResult, Outcome, Session};
use crate::model::params::{Params, DEFAULT_LINKS};
use crate::variables::{Causality, Initial, Shape, Variability, Variable};
use crate::variables3::{self as v3, Kind3, Type3, Variable3, MAX_FMI3_LINKS};

/// Tag stored first in every [`Component3`]
/// ([`crate::fmi::machine::MachineState::INSTANCE_MAGIC`]).
pub const COMPONENT3_MAGIC: u64 = 0x5353_5452_5543_3346; // "SSTRUC3F"

/// An FMI 3.0 instance (see the module doc): the core's instance for the FMI 3.0 machine
/// (its beam for the configured `N`), its identity the instantiation token
/// ([`description3::token`]).
pub type Component3 = FmuInstance<State>;

/// The values of the variables `vrs` in one call: each variable and where its values start.
type Layout = Vec<(Variable3, usize)>;

impl Component3 {
    /// `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange` (`model_exchange`):
    /// checks the instance name, the token and the intermediate variables, then builds the beam
    /// for the default `N`.
    pub fn instantiate(
        instance_name: Option<&str>,
        token: Option<&str>,
        n_required_intermediate: usize,
        model_exchange: bool,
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
        let mut core = Session::new(
            DEFAULT_LINKS,
            Params::defaults(DEFAULT_LINKS),
            State::Instantiated,
            log,
        );
        core.model_exchange = model_exchange;
        Ok(Component3 {
            magic: COMPONENT3_MAGIC,
            core,
            id: expected,
        })
    }

    /// `fmi3Reset`: exactly the state after instantiation (the default `N` and its defaults,
    /// time, state machine, debug logging as given then).
    pub fn reset(&mut self) -> CallResult {
        self.core.reset(
            DEFAULT_LINKS,
            Params::defaults(DEFAULT_LINKS),
            State::Instantiated,
        )
    }

    /// `fmi3EnterConfigurationMode`: from Instantiated; from Step Mode it would be
    /// Reconfiguration Mode, which needs a tunable structural parameter, and `N` is fixed.
    pub fn enter_configuration_mode(&mut self) -> CallResult {
        if self.core.state == State::StepMode {
            return Err(
                "Reconfiguration Mode is not supported: the structural parameter N has \
                        variability=\"fixed\" (a beam cannot change its number of links while it \
                        moves); call fmi3Reset, then fmi3EnterConfigurationMode"
                    .into(),
            );
        }
        self.core.state = State::ConfigurationMode;
        Ok(Outcome::Ok)
    }

    /// `fmi3ExitConfigurationMode`.
    pub fn exit_configuration_mode(&mut self) -> CallResult {
        self.core.state = State::Instantiated;
        Ok(Outcome::Ok)
    }

    /// `fmi3EnterInitializationMode`: stores the experiment; the start time becomes the beam's.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        let outcome = self.core.set_experiment(tolerance, start, stop)?;
        self.core.state = State::InitializationMode;
        Ok(outcome)
    }

    /// `fmi3ExitInitializationMode`: validates every parameter and computes the initial state;
    /// then Step Mode (Co-Simulation) or Event Mode (Model Exchange).
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let next = if self.core.model_exchange {
            State::EventMode
        } else {
            State::StepMode
        };
        self.core.initialize(next)
    }

    /// `fmi3EnterEventMode` (Model Exchange).
    pub fn enter_event_mode(&mut self) -> CallResult {
        self.core.state = State::EventMode;
        Ok(Outcome::Ok)
    }

    /// `fmi3EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.core.state = State::ContinuousTimeMode;
        Ok(Outcome::Ok)
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.core.state = State::Terminated;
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
            at += v.count(self.core.n);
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
        let c = v.count(self.core.n);
        match v.shape() {
            Some(Shape::Scalar) => "1 value (scalar)".to_string(),
            Some(Shape::PerLink) => format!("{c} elements (N = {})", self.core.n),
            Some(Shape::PerJoint) => format!("{c} elements (N - 1 with N = {})", self.core.n),
            Some(Shape::PerNode) => format!("{c} elements (N + 1 with N = {})", self.core.n),
            None => format!("{c} elements (N + 4 with N = {})", self.core.n),
        }
    }

    /// The table variable behind element `e` (0-based) of family variable `v`.
    fn element(&self, v: &Variable3, e: usize) -> Variable {
        let f = v.family().expect("only families have table variables");
        let index = e + f.shape.first_index();
        Variable {
            family: f,
            index,
            vr: self.core.inst.table().vr_of(f.var, index),
        }
    }

    /// Reads variables of type `ty` into `out` (position, value as a real; Booleans 0/1, the
    /// structural parameters as their value), each element as [`Session::read`] gives it: an
    /// input as set, anything else finite (at the last good state in the Error state, at the
    /// last finite inputs after a discarded step).
    pub fn get(
        &mut self,
        vrs: &[u32],
        ty: Type3,
        n_values: usize,
        mut out: impl FnMut(usize, f64),
    ) -> CallResult {
        let layout = self.layout(vrs, ty, n_values)?;
        let n = self.core.n;
        let mut outcome = Outcome::Ok;
        for (v, at) in &layout {
            if v.is_structural() {
                let x = v.structural_value(n).expect("a structural parameter");
                out(*at, x as f64);
                continue;
            }
            if v.is_event_indicators() {
                let mut z = vec![0.0; v.count(n)];
                let o = self.core.get_event_indicators(&mut z)?;
                if o != Outcome::Ok {
                    outcome = o;
                }
                z.iter().enumerate().for_each(|(e, &x)| out(at + e, x));
                continue;
            }
            for e in 0..v.count(n) {
                let var = self.element(v, e);
                out(at + e, self.core.read(&var)?);
            }
            self.core
                .log
                .call(|| format!("  {} ({} values)", v.name(), v.count(n)));
        }
        let done = self.core.reads_done();
        Ok(if outcome == Outcome::Ok {
            done
        } else {
            outcome
        })
    }

    /// Whether `v` may be set now (FMI 3.0 §2.3: in Configuration Mode the structural
    /// parameters only; in Instantiated the variables with initial exact and inputs; in
    /// Initialization Mode the same; in Step Mode inputs only).
    fn check_settable(&self, v: &Variable3) -> CallResult<()> {
        if v.is_structural() {
            return match self.core.state {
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
        let Some(f) = v.family() else {
            return Err(format!(
                "{} is calculated (the event indicators) and cannot be set",
                v.name()
            ));
        };
        let input = f.causality == Causality::Input;
        let exact = f.initial == Some(Initial::Exact) && f.variability != Variability::Constant;
        let ok = match self.core.state {
            State::Instantiated | State::InitializationMode => input || exact,
            State::StepMode | State::EventMode | State::ContinuousTimeMode => input,
            _ => false,
        };
        let hint = match self.core.state {
            State::ConfigurationMode => {
                " (only the structural parameters N, N_joints, N_nodes, N_indicators can)"
            }
            State::StepMode | State::EventMode | State::ContinuousTimeMode => " (only inputs can)",
            _ => " (only inputs and parameters with initial=\"exact\" can)",
        };
        settable(v.name(), f, self.core.state, ok, hint)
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
            for e in 0..v.count(self.core.n) {
                let var = self.element(v, e);
                let x = value(at + e);
                self.core.log.call(|| format!("  {} := {x}", var.name()));
                self.core.inst.set_var(&var, x).map_err(|e| e.to_string())?;
            }
        }
        Ok(Outcome::Ok)
    }

    /// Sets `N` (rebuilding the beam with the defaults for the new `N` when it changes) or
    /// checks `N_joints = N − 1`, `N_nodes = N + 1`.
    fn set_structural(&mut self, v: &Variable3, x: f64) -> CallResult<()> {
        // the value came from a uint64_t; f64 holds every value up to 2^53 exactly, and any
        // larger one is out of bounds anyway
        match v.kind {
            Kind3::NJoints | Kind3::NNodes | Kind3::NIndicators => {
                let (n, name) = (self.core.n, v.name());
                let want = v.structural_value(n).expect("a structural parameter");
                if x != want as f64 {
                    let rule = match v.kind {
                        Kind3::NJoints => "N - 1",
                        Kind3::NNodes => "N + 1",
                        _ => "N + 4",
                    };
                    return Err(format!(
                        "{name} = {x} is refused: it is {rule} = {want} and follows N (set N \
                         instead)"
                    ));
                }
                Ok(())
            }
            _ => {
                if !(x >= 2.0 && x <= MAX_FMI3_LINKS as f64) {
                    return Err(format!(
                        "N = {x} is out of bounds: 2 <= N <= {MAX_FMI3_LINKS} (modelDescription.xml \
                         min and max); N stays {}",
                        self.core.n
                    ));
                }
                let n = x as usize;
                self.core.log.call(|| format!("  N := {n}"));
                if n != self.core.n {
                    self.core.reconfigure(n, Params::defaults(n));
                }
                Ok(())
            }
        }
    }

    /// The Jacobian roles of every element of the variables `vrs` (whole variables, arrays
    /// element by element, in order) for `fmi3GetDirectionalDerivative` and
    /// `fmi3GetAdjointDerivative`: state derivatives (`der(p)`, `der(v)`, `der(y_m)`, …) as
    /// unknowns (`unknown`), continuous states (`p`, `v`, `y_m`, …) or inputs as knowns;
    /// anything else is refused by name.
    pub fn roles(&self, vrs: &[u32], unknown: bool) -> CallResult<Vec<Role>> {
        let n = self.core.n;
        let mut out = Vec::new();
        for &vr in vrs {
            let v = v3::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
            let refuse = || Role::refusal(v.name(), vr, unknown, "partial derivative");
            if v.family().is_none() || v.is_structural() {
                return Err(refuse());
            }
            for e in 0..v.count(n) {
                let role = Role::of(&self.element(&v, e), n, unknown);
                out.push(role.ok_or_else(refuse)?);
            }
        }
        Ok(out)
    }

    /// `fmi3DoStep` from the master's `t` over `h` (s): the step of FMI 2.0
    /// ([`Session::do_step`]); returns the status and the time the beam reached (`lastSuccessfulTime`). A
    /// Discard leaves the instance in Step Mode at the last good time (FMI 3.0 has no
    /// StepFailed state): the master may roll back with `fmi3SetFMUState`, retry from that
    /// time, or terminate.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult<(Outcome, f64)> {
        self.core.do_step(t, h, "lastSuccessfulTime", None)
    }

    /// `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies`: the dependencies
    /// of output `vr` for the configured `N`, per element (see
    /// [`v3::output_dependencies`]); any other variable is refused with the reason.
    pub fn dependencies(&self, vr: u32) -> CallResult<Vec<(usize, u32, usize)>> {
        let v = v3::by_vr(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        match v.family() {
            Some(_) if v.is_output() => v3::output_dependencies(&v, self.core.n).map_err(|_| {
                format!(
                    "{} (vr {vr}) has more than {} per-element dependencies at N = {}, more \
                     than this FMU lists: it depends on the whole known variables its \
                     ModelStructure <Output> names",
                    v.name(),
                    v3::MAX_DEPENDENCY_PAIRS,
                    self.core.n
                )
            }),
            _ => Err(format!(
                "{} (vr {vr}) is a {}, not an output: ModelStructure gives dependencies of the \
                 outputs (the initial unknowns may depend on every parameter and input)",
                v.name(),
                v.causality()
            )),
        }
    }
}
