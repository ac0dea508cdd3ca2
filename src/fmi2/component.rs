//! One FMI 2.0 instance: the core's [`Session`] (beam, state, logger, experiment, last
//! successful time) for the FMI 2.0 machine, plus the GUID ([`FmuInstance`]), and the safe
//! methods the exported
//! functions call. Every method returns a `Result`; the `Err` text is logged by the caller and
//! puts the instance in the Error state.

use super::machine::FmiState;
use super::resource;
use crate::description;
use crate::fmi::entry::FmuInstance;
use crate::fmi::exchange::Role;
use crate::fmi::log::Logger;
use crate::fmi::session::{settable, CallResult, Outcome, Session};
use crate::model::params::{Params, DEFAULT_LINKS};
use crate::variables::{Causality, Initial, VarType, Variability, Variable};

/// Tag stored first in every [`Component`]
/// ([`crate::fmi::machine::MachineState::INSTANCE_MAGIC`]).
pub const COMPONENT_MAGIC: u64 = 0x5353_5452_5543_5446; // "SSTRUCTF"

/// An FMI 2.0 instance (see the module doc): the core's instance for the FMI 2.0 machine, its
/// identity the GUID.
pub type Component = FmuInstance<FmiState>;

impl Component {
    /// `fmi2Instantiate`: checks the interface type (`fmi2ModelExchange` = 0 or
    /// `fmi2CoSimulation` = 1), the instance name, the resources and the GUID, in that order,
    /// before allocating the beam.
    pub fn instantiate(
        instance_name: Option<&str>,
        fmu_type: i32,
        guid: Option<&str>,
        resource_location: Option<&str>,
        log: Logger,
    ) -> CallResult<Component> {
        let model_exchange = match fmu_type {
            0 => true,
            1 => false,
            other => {
                return Err(format!(
                    "fmuType = {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        };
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
        let mut core = Session::new(n, defaults, FmiState::Instantiated, log);
        core.model_exchange = model_exchange;
        Ok(Component {
            magic: COMPONENT_MAGIC,
            core,
            id: expected,
        })
    }

    /// `fmi2Reset`: exactly the state after `fmi2Instantiate` (defaults, time, state machine,
    /// debug logging as given then); only the logger and the instance name are kept.
    pub fn reset(&mut self) -> CallResult {
        let (n, defaults) = (self.core.n, self.core.defaults.clone());
        self.core.reset(n, defaults, FmiState::Instantiated)
    }

    /// `fmi2SetupExperiment`: stores the experiment; the start time becomes the FMU's time.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        self.core.set_experiment(tolerance, start, stop)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.core.state = FmiState::InitializationMode;
        Ok(Outcome::Ok)
    }

    /// `fmi2ExitInitializationMode`: validates every parameter and computes the initial state
    /// (the static equilibrium when `init_static`); then StepComplete (Co-Simulation) or
    /// EventMode (Model Exchange).
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let next = if self.core.model_exchange {
            FmiState::EventMode
        } else {
            FmiState::StepComplete
        };
        self.core.initialize(next)
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> CallResult {
        self.core.state = FmiState::EventMode;
        Ok(Outcome::Ok)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.core.state = FmiState::ContinuousTimeMode;
        Ok(Outcome::Ok)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.core.state = FmiState::Terminated;
        Ok(Outcome::Ok)
    }

    /// The variable with value reference `vr`, which must have type `ty`.
    fn variable(&self, vr: u32, ty: VarType) -> CallResult<Variable> {
        let v = self
            .core
            .inst
            .table()
            .by_vr(vr)
            .map_err(|e| e.to_string())?;
        if v.family.ty.accessor() != ty {
            return Err(format!(
                "variable {} (vr {vr}) is {:?}, not {ty:?}",
                v.name(),
                v.family.ty
            ));
        }
        Ok(v)
    }

    /// Reads variables of type `ty` into `out` as reals (Booleans 0/1), each as
    /// [`Session::read`] gives it: an input as set, anything else finite (at the last good
    /// state in the Error state, at the last finite inputs after a discarded step).
    pub fn get(&mut self, vrs: &[u32], ty: VarType, mut out: impl FnMut(usize, f64)) -> CallResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.variable(vr, ty)?;
            let x = self.core.read(&v)?;
            self.core
                .log
                .call(|| format!("  {} = {x} (vr {vr})", v.name()));
            out(k, x);
        }
        Ok(self.core.reads_done())
    }

    /// Whether variable `v` may be set in the current state (FMI 2.0 §4.2.4, as FMPy applies
    /// it: in Instantiated inputs and non-constant variables with initial exact or approx; in
    /// InitializationMode inputs and variables with initial exact; in StepComplete inputs).
    fn check_settable(&self, v: &Variable) -> CallResult<()> {
        let f = v.family;
        let input = f.causality == Causality::Input;
        let exact = f.initial == Some(Initial::Exact);
        let ok = match self.core.state {
            FmiState::Instantiated => input || (f.variability != Variability::Constant && exact),
            FmiState::InitializationMode => input || exact,
            FmiState::StepComplete | FmiState::EventMode | FmiState::ContinuousTimeMode => input,
            _ => false,
        };
        let hint = match self.core.state {
            FmiState::StepComplete | FmiState::EventMode | FmiState::ContinuousTimeMode => {
                " (only inputs can)"
            }
            _ => " (only inputs and parameters with initial=\"exact\" can)",
        };
        settable(&v.name(), f, self.core.state, ok, hint)
    }

    /// Writes variables of type `ty` from reals; stops at the first refused one.
    pub fn set(&mut self, vrs: &[u32], ty: VarType, value: impl Fn(usize) -> f64) -> CallResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.variable(vr, ty)?;
            self.check_settable(&v)?;
            let x = value(k);
            self.core
                .log
                .call(|| format!("  {} := {x} (vr {vr})", v.name()));
            self.core.inst.set_var(&v, x).map_err(|e| e.to_string())?;
        }
        Ok(Outcome::Ok)
    }

    /// The Jacobian roles of value references `vrs` for `fmi2GetDirectionalDerivative`: state
    /// derivatives as unknowns (`unknown`), continuous states or inputs as knowns; anything else
    /// is refused by name.
    pub fn roles(&self, vrs: &[u32], unknown: bool) -> CallResult<Vec<Role>> {
        vrs.iter()
            .map(|&vr| {
                let v = self.variable(vr, VarType::Real)?;
                Role::of(&v, self.core.n, unknown)
                    .ok_or_else(|| Role::refusal(&v.name(), vr, unknown, "directional derivative"))
            })
            .collect()
    }

    /// `fmi2DoStep` from the master's `t` (s) over `h` (s), the core's step
    /// ([`Session::do_step`]). A non-finite input or a diverging state gives Discard, the state
    /// StepFailed, and the beam left at the step's start.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        let (outcome, _) =
            self.core
                .do_step(t, h, "fmi2LastSuccessfulTime", Some(FmiState::StepFailed))?;
        Ok(outcome)
    }
}
