//! One beam behind the variable table: parameters and inputs as set, and, once initialised, its
//! [`Simulation`]. This is what the FMU instance and the C API's handle both wrap; it knows
//! nothing of FMI states or C types, only which variable may be read or written when.
//!
//! Reading an output before initialisation gives the value the initial state would have with
//! the parameters as set so far (the equilibrium is computed on demand and cached), which is
//! what an importer reading outputs in Initialization Mode expects.
//!
//! **The last good state.** After a failure (an FMI call that returned `fmi2Error`, a failed step
//! of the C API) a host may still read every variable for its diagnostics: [`Instance::get_last_good`]
//! reads them at the last good state, never a non-finite number. That state is the simulation's
//! (a failed advance has already rolled it back to the start of its interval; any other failure
//! left it untouched) with each input at the last finite value it was set to (0 if none was).

use crate::integrate::{InitError, Simulation, StepError};
use crate::model::chain::{Chain, Loads};
use crate::model::outputs::{horizontal, Outputs};
use crate::model::params::{rule_of, Kinematics, ParamError, Params};
use crate::model::statics::{self, YieldLoad};
use crate::variables::{
    derivative_index, param_mut, param_value, state_index, Causality, LookupError, Place, Table,
    Var, VarType, Variable,
};
use std::cell::RefCell;
use std::fmt;

/// Why a variable could not be read or written.
#[derive(Clone, Debug, PartialEq)]
pub enum AccessError {
    /// No such value reference or name.
    Lookup(LookupError),
    /// The variable has another FMI type than the accessor.
    WrongType {
        /// Variable name.
        name: String,
        /// Its type.
        actual: VarType,
        /// The accessor's type.
        requested: VarType,
    },
    /// The variable cannot be written now (an output, a constant, a parameter after
    /// initialisation).
    NotSettable {
        /// Variable name.
        name: String,
        /// Why.
        why: &'static str,
    },
    /// The value is outside the parameter's range.
    Invalid(ParamError),
    /// A Boolean was given something other than 0 or 1.
    NotBoolean {
        /// Variable name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// An Enumeration was given a value that is none of its items'.
    NotAnItem {
        /// Variable name.
        name: String,
        /// The value given.
        value: f64,
        /// The items, value 1 first.
        items: &'static [&'static str],
    },
    /// The initial state could not be computed with the parameters as set.
    Init(InitError),
    /// The value is not finite even at the last good state (see [`Instance::get_last_good`]).
    NotFinite {
        /// Variable name.
        name: String,
    },
}

impl fmt::Display for AccessError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AccessError::Lookup(e) => write!(f, "{e}"),
            AccessError::WrongType {
                name,
                actual,
                requested,
            } => write!(f, "variable {name} is {actual:?}, not {requested:?}"),
            AccessError::NotSettable { name, why } => write!(f, "variable {name} {why}"),
            AccessError::Invalid(e) => write!(f, "{e}"),
            AccessError::NotBoolean { name, value } => {
                write!(f, "{name} = {value}: a Boolean takes 0 (false) or 1 (true)")
            }
            AccessError::NotAnItem { name, value, items } => {
                let list: Vec<String> = items
                    .iter()
                    .enumerate()
                    .map(|(i, item)| format!("{} ({item})", i + 1))
                    .collect();
                write!(f, "{name} = {value}: the items are {}", list.join(", "))
            }
            AccessError::Init(e) => write!(f, "{e}"),
            AccessError::NotFinite { name } => write!(
                f,
                "{name} is not finite even at the last good state (the last finite inputs); \
                 not published"
            ),
        }
    }
}

impl std::error::Error for AccessError {}

impl From<LookupError> for AccessError {
    fn from(e: LookupError) -> Self {
        AccessError::Lookup(e)
    }
}

/// Values derived on demand and dropped whenever anything is set or stepped.
#[derive(Clone, Debug, Default)]
struct Cache {
    /// The initial state for the parameters as set, before `initialize`.
    provisional: Option<Simulation>,
    outputs: Option<Outputs>,
    /// The derivatives of the continuous states at the inputs as set (Model Exchange order).
    derivatives: Option<Vec<f64>>,
    /// The outputs at the last good inputs, when they differ from the inputs as set.
    good_outputs: Option<Outputs>,
    h_stable: Option<f64>,
    yields: Option<Vec<YieldLoad>>,
}

/// A beam with by-variable access (see the module doc).
#[derive(Clone, Debug)]
pub struct Instance {
    table: Table,
    params: Params,
    loads: Loads,
    /// Each input's last finite value (N, N m), the inputs of the last good state.
    good_loads: Loads,
    t_start: f64,
    sim: Option<Simulation>,
    cache: RefCell<Cache>,
}

impl Instance {
    /// A beam of `n` links with MODEL.md's defaults, not yet initialised.
    pub fn new(n: usize) -> Result<Instance, ParamError> {
        let params = Params::for_links(n)?;
        Ok(Instance {
            table: Table::new(n),
            params,
            loads: Loads::default(),
            good_loads: Loads::default(),
            t_start: 0.0,
            sim: None,
            cache: RefCell::default(),
        })
    }

    /// A fresh instance like [`Instance::new`] from the defaults already built for its `N`
    /// (`Params::defaults(n)`, e.g. from the FMU's recorded stamp).
    pub fn from_defaults(params: Params) -> Instance {
        Instance::from_parts(params, Loads::default(), 0.0, None)
    }

    /// Rebuilds an instance from its parts (FMU state restore): parameters, inputs, start time
    /// and, when initialised, the simulation. A non-finite input's last good value is taken as 0.
    pub fn from_parts(params: Params, loads: Loads, t_start: f64, sim: Option<Simulation>) -> Self {
        let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
        Instance {
            table: Table::new(params.n),
            params,
            loads,
            good_loads: Loads {
                t_r: finite_or_zero(loads.t_r),
                m_r: finite_or_zero(loads.m_r),
                y_base: finite_or_zero(loads.y_base),
                theta_base: finite_or_zero(loads.theta_base),
            },
            t_start,
            sim,
            cache: RefCell::default(),
        }
    }

    /// Back to the state of [`Instance::new`]: defaults, zero inputs, not initialised.
    pub fn reset(&mut self) {
        let n = self.params.n;
        self.params = Params::defaults(n);
        self.loads = Loads::default();
        self.good_loads = Loads::default();
        self.t_start = 0.0;
        self.sim = None;
        self.invalidate();
    }

    /// The variable table for this `N`.
    pub fn table(&self) -> &Table {
        &self.table
    }
    /// The parameters as set.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The inputs as set.
    pub fn loads(&self) -> Loads {
        self.loads
    }
    /// Start time (s) used by [`Instance::initialize`].
    pub fn t_start(&self) -> f64 {
        self.t_start
    }
    /// Sets the start time (s) (before initialisation).
    pub fn set_t_start(&mut self, t: f64) {
        self.t_start = t;
        self.invalidate();
    }
    /// The running simulation, once initialised.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }
    /// The running simulation for changes (Model Exchange: `Simulation::set_continuous_states`,
    /// `update_mode`, …), once initialised. Drops the cached outputs and derivatives first:
    /// they are computed again from whatever the caller leaves in the simulation.
    pub fn simulation_mut(&mut self) -> Option<&mut Simulation> {
        self.invalidate();
        self.sim.as_mut()
    }
    /// Whether [`Instance::initialize`] has succeeded.
    pub fn is_initialized(&self) -> bool {
        self.sim.is_some()
    }
    /// Current time (s): the simulation's, or the start time before initialisation.
    pub fn time(&self) -> f64 {
        self.sim.as_ref().map_or(self.t_start, Simulation::time)
    }

    /// Validates every parameter and computes the initial state at the start time.
    pub fn initialize(&mut self) -> Result<(), InitError> {
        let provisional = self.cache.get_mut().provisional.take();
        let sim = match provisional {
            Some(s) => s,
            None => Simulation::new(self.params.clone(), self.loads, self.t_start)?,
        };
        self.sim = Some(sim);
        self.invalidate();
        Ok(())
    }

    /// Advances the simulation to `t_end` (s), re-anchored at `t_from` (s), with the inputs as set;
    /// a refused interval leaves the time as it was.
    pub fn advance(&mut self, t_from: f64, t_end: f64) -> Result<u64, StepError> {
        let loads = self.loads;
        let sim = self
            .sim
            .as_mut()
            .ok_or(StepError::BadInterval { t: t_from, t_end })?;
        let t_before = sim.time();
        sim.set_time(t_from);
        sim.set_loads(loads);
        let r = sim.advance_to(t_end);
        if let Err(StepError::BadInterval { .. } | StepError::TooMuchWork { .. }) = r {
            // a refused interval changes nothing, not even the re-anchored time
            sim.set_time(t_before);
        }
        self.invalidate();
        r
    }

    fn invalidate(&mut self) {
        let c = self.cache.get_mut();
        c.outputs = None;
        c.derivatives = None;
        c.good_outputs = None;
        if self.sim.is_some() {
            c.provisional = None;
        }
    }

    fn invalidate_all(&mut self) {
        *self.cache.get_mut() = Cache::default();
    }

    /// Reads any variable as a real number (Booleans as 0/1, `N` as its value).
    pub fn get(&self, vr: u32) -> Result<f64, AccessError> {
        let v = self.table.by_vr(vr)?;
        self.get_var(&v)
    }

    /// Reads a variable by name.
    pub fn get_by_name(&self, name: &str) -> Result<f64, AccessError> {
        let v = self.table.by_name(name)?;
        self.get_var(&v)
    }

    /// Reads variable `v`.
    pub fn get_var(&self, v: &Variable) -> Result<f64, AccessError> {
        let i = v.element();
        if let Some(x) = param_value(&self.params, v.family.var, i) {
            return Ok(x);
        }
        Ok(match v.family.var {
            Var::Time => self.time(),
            Var::HStable => self.h_stable()?,
            Var::ThetaLimit => crate::model::outputs::theta_valid(self.params.kinematics),
            // the horizontal positions read the state only (no input)
            Var::X => self.with_simulation(|sim| horizontal(sim.chain(), sim.state()).0[i])?,
            Var::XTip => self.with_simulation(|sim| horizontal(sim.chain(), sim.state()).1)?,
            Var::TYieldDown => self.yield_load(i)?.down,
            Var::TYieldUp => self.yield_load(i)?.up,
            Var::TR => self.loads.t_r,
            Var::MR => self.loads.m_r,
            Var::YBase => self.loads.y_base,
            Var::ThetaBase => self.loads.theta_base,
            Var::P | Var::V => {
                let s = state_index(v, self.table.links()).expect("p and v are states");
                self.with_simulation(|sim| sim.state()[s])?
            }
            // the robot's states that are no outputs (issue 18)
            Var::VCmd | Var::TSinceDetect | Var::TClock => self.with_simulation(|sim| {
                let lay = sim.chain().layout();
                let at = match v.family.var {
                    Var::VCmd => lay.v_cmd(),
                    Var::TSinceDetect => lay.c_r(),
                    _ => lay.t_r(),
                };
                sim.state()[at]
            })?,
            var if crate::variables::derivative_of(var).is_some() => {
                self.derivative(v, self.loads)?
            }
            _ => return self.with_outputs(|o| output(o, v.family.var, i)),
        })
    }

    /// `f` of the running simulation, or before initialisation of the provisional initial state
    /// (computed on demand and cached) under the inputs as set.
    fn with_simulation<R>(&self, f: impl FnOnce(&Simulation) -> R) -> Result<R, AccessError> {
        if let Some(sim) = &self.sim {
            return Ok(f(sim));
        }
        let mut cache = self.cache.borrow_mut();
        if cache.provisional.is_none() {
            let sim = Simulation::new(self.params.clone(), self.loads, self.t_start)
                .map_err(AccessError::Init)?;
            cache.provisional = Some(sim);
        }
        let sim = cache.provisional.as_mut().expect("just set");
        sim.set_loads(self.loads);
        Ok(f(sim))
    }

    /// The state derivative variable `v` under `loads`: from the cache for the inputs as set
    /// (computed once per state and inputs), from a copy of the simulation otherwise (the last
    /// good inputs after a failure).
    fn derivative(&self, v: &Variable, loads: Loads) -> Result<f64, AccessError> {
        let s = derivative_index(v, self.table.links()).expect("a derivative variable");
        let eval = |sim: &Simulation| {
            let m = sim.continuous_state_count();
            let mut scratch = vec![0.0; sim.state().len()];
            let mut out = vec![0.0; m];
            sim.continuous_derivatives(&mut scratch, &mut out);
            out
        };
        if loads != self.loads {
            let d = self.with_simulation(|sim| {
                let mut sim = sim.clone();
                sim.set_loads(loads);
                eval(&sim)[s]
            })?;
            return Ok(d);
        }
        if let Some(d) = &self.cache.borrow().derivatives {
            return Ok(d[s]);
        }
        let d = self.with_simulation(eval)?;
        let x = d[s];
        self.cache.borrow_mut().derivatives = Some(d);
        Ok(x)
    }

    /// Reads variable `v` at the last good state (see the module doc): as [`Instance::get_var`]
    /// while every input is finite; otherwise the inputs read as their last finite values and the
    /// outputs are those at that state. A value that is not finite even there (absurd but finite
    /// inputs) is refused, never returned.
    pub fn get_last_good(&self, v: &Variable) -> Result<f64, AccessError> {
        let x = if self.loads == self.good_loads {
            self.get_var(v)?
        } else {
            match v.family.var {
                Var::TR => self.good_loads.t_r,
                Var::MR => self.good_loads.m_r,
                Var::YBase => self.good_loads.y_base,
                Var::ThetaBase => self.good_loads.theta_base,
                Var::X | Var::XTip => self.get_var(v)?,
                var if var_is_output(var) => {
                    self.with_good_outputs(|o| output(o, var, v.element()))?
                }
                var if crate::variables::derivative_of(var).is_some() => {
                    self.derivative(v, self.good_loads)?
                }
                _ => self.get_var(v)?,
            }
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(AccessError::NotFinite { name: v.name() })
        }
    }

    /// `f` of the outputs at the simulation's state (or the provisional initial state) under
    /// the last good inputs; cached apart from the outputs under the inputs as set.
    fn with_good_outputs<R>(&self, f: impl FnOnce(&Outputs) -> R) -> Result<R, AccessError> {
        if let Some(o) = &self.cache.borrow().good_outputs {
            return Ok(f(o));
        }
        let outputs = match &self.sim {
            Some(sim) => Outputs::compute(sim.chain(), sim.state(), self.good_loads),
            None => Simulation::new(self.params.clone(), self.good_loads, self.t_start)
                .map_err(AccessError::Init)?
                .outputs(),
        };
        let r = f(&outputs);
        self.cache.borrow_mut().good_outputs = Some(outputs);
        Ok(r)
    }

    fn h_stable(&self) -> Result<f64, AccessError> {
        if let Some(h) = self.cache.borrow().h_stable {
            return Ok(h);
        }
        let chain = Chain::new(&self.params).map_err(AccessError::Invalid)?;
        let h = crate::model::stability::rk4_stability_limit(&chain);
        self.cache.borrow_mut().h_stable = Some(h);
        Ok(h)
    }

    fn yield_load(&self, i: usize) -> Result<YieldLoad, AccessError> {
        if let Some(y) = &self.cache.borrow().yields {
            return Ok(y[i]);
        }
        self.params.validate().map_err(AccessError::Invalid)?;
        let y = statics::yield_loads(&self.params, 0.0);
        let out = y[i];
        self.cache.borrow_mut().yields = Some(y);
        Ok(out)
    }

    fn with_outputs<R>(&self, f: impl FnOnce(&Outputs) -> R) -> Result<R, AccessError> {
        if let Some(o) = &self.cache.borrow().outputs {
            return Ok(f(o));
        }
        let outputs = self.with_simulation(Simulation::outputs)?;
        let r = f(&outputs);
        self.cache.borrow_mut().outputs = Some(outputs);
        Ok(r)
    }

    /// Writes any settable variable from a real number (Booleans take 0/1). Parameters only
    /// before initialisation; inputs at any time (a non-finite input is refused when stepping).
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), AccessError> {
        let v = self.table.by_vr(vr)?;
        self.set_var(&v, value)
    }

    /// Writes a variable by name.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), AccessError> {
        let v = self.table.by_name(name)?;
        self.set_var(&v, value)
    }

    /// Writes variable `v`.
    pub fn set_var(&mut self, v: &Variable, value: f64) -> Result<(), AccessError> {
        let fam = v.family;
        let not_settable = |why| AccessError::NotSettable {
            name: v.name(),
            why,
        };
        // a constant (N, an output constant in FMI 2.0) is refused as such, whatever its causality
        if fam.variability == crate::variables::Variability::Constant {
            return Err(not_settable("is a constant"));
        }
        match fam.causality {
            Causality::Input => {
                let (now, good) = match fam.var {
                    Var::TR => (&mut self.loads.t_r, &mut self.good_loads.t_r),
                    Var::MR => (&mut self.loads.m_r, &mut self.good_loads.m_r),
                    Var::YBase => (&mut self.loads.y_base, &mut self.good_loads.y_base),
                    Var::ThetaBase => (&mut self.loads.theta_base, &mut self.good_loads.theta_base),
                    _ => return Err(not_settable("is not a known input")),
                };
                *now = value;
                if value.is_finite() {
                    *good = value;
                }
                if let Some(sim) = self.sim.as_mut() {
                    sim.set_loads(self.loads);
                }
                // the provisional equilibrium depends on the start loads
                if self.sim.is_none() {
                    self.invalidate_all();
                } else {
                    self.invalidate();
                }
                return Ok(());
            }
            Causality::Parameter if fam.variability != crate::variables::Variability::Constant => {}
            Causality::Parameter => return Err(not_settable("is a constant")),
            Causality::CalculatedParameter => {
                return Err(not_settable("is a calculated parameter"))
            }
            Causality::Output => return Err(not_settable("is an output")),
            Causality::Independent => return Err(not_settable("is the independent variable")),
            Causality::Local => {
                return Err(not_settable(
                    "is a local variable (a continuous state or its derivative)",
                ))
            }
        }
        if self.sim.is_some() {
            return Err(not_settable(
                "is a fixed parameter and cannot change after initialisation",
            ));
        }
        if fam.ty == VarType::Boolean {
            if value != 0.0 && value != 1.0 {
                return Err(AccessError::NotBoolean {
                    name: v.name(),
                    value,
                });
            }
        } else if fam.ty == VarType::Enumeration {
            if !(value == 1.0 || value == 2.0) {
                return Err(AccessError::NotAnItem {
                    name: v.name(),
                    value,
                    items: &Kinematics::NAMES,
                });
            }
        } else {
            rule_of(fam.name)
                .check(v.name(), value)
                .map_err(AccessError::Invalid)?;
        }
        match param_mut(&mut self.params, fam.var, v.element()) {
            Some(Place::Real(x)) => *x = value,
            Some(Place::Flag(b)) => *b = value == 1.0,
            Some(Place::Item(k)) => {
                *k = Kinematics::from_index(value as usize - 1).expect("checked above")
            }
            None => return Err(not_settable("is not a settable parameter")),
        }
        self.invalidate_all();
        Ok(())
    }
}

/// Whether `var` is read from the [`Outputs`] (it depends on the state and the inputs).
fn var_is_output(var: Var) -> bool {
    crate::variables::FAMILIES.iter().any(|f| {
        f.var == var
            && f.causality == Causality::Output
            && f.variability != crate::variables::Variability::Constant
    })
}

/// The output `var` (element `i`) of `o`.
fn output(o: &Outputs, var: Var, i: usize) -> f64 {
    let e = &o.energies;
    match var {
        Var::YL => o.y_l,
        Var::Theta => o.theta[i],
        Var::Alpha => o.alpha[i],
        Var::Y => o.y[i],
        Var::YExact => o.y_exact[i],
        Var::MJoint => o.m_joint[i],
        Var::YTip => o.y_tip,
        Var::VTip => o.v_tip,
        Var::ATip => o.a_tip,
        Var::ThetaTip => o.theta_tip,
        Var::OmegaTip => o.omega_tip,
        Var::FD => o.f_d,
        Var::ECable => o.cable_e,
        Var::YM => o.y_m,
        Var::VM => o.v_m,
        Var::EpsN => o.eps_n,
        Var::EpsRel => o.eps_rel,
        Var::EKin => e.kinetic,
        Var::EPot => e.potential(),
        Var::EDiss => e.dissipated,
        Var::WExt => e.external_work,
        Var::EJoint => e.joints,
        Var::EGround => e.ground,
        Var::EGrav => e.gravity,
        Var::EImpactor => e.impactor,
        Var::EBalance => e.balance(),
        Var::FBase => o.f_base,
        Var::MBase => o.m_base,
        Var::FC => o.f_c,
        Var::YH => o.y_h,
        Var::VHNow => o.v_h,
        Var::EContact => e.contact(),
        Var::FCMax => o.f_c_max,
        Var::ThetaMax => o.theta_max,
        Var::AlphaMax => o.alpha_max,
        Var::YR => o.robot.y_r,
        Var::VRNow => o.robot.v_r_now,
        Var::WDrive => o.robot.w_drive,
        Var::FDrive => o.robot.f_drive,
        Var::Detected => f64::from(u8::from(o.robot.detected)),
        Var::TDetect => o.robot.t_detect,
        Var::Stopped => f64::from(u8::from(o.robot.stopped)),
        Var::DR => o.robot.d_r,
        Var::FCEnd => o.robot.f_c_end,
        // every non-output Var is handled by `Instance::get_var` before it reaches here
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_reads_finite_before_and_after_init() {
        let mut inst = Instance::new(6).unwrap();
        for v in inst.table().clone().iter() {
            let x = inst.get_var(&v).unwrap();
            assert!(x.is_finite(), "{} = {x}", v.name());
        }
        inst.set_by_name("impactor", 1.0).unwrap();
        inst.initialize().unwrap();
        inst.advance(0.0, 0.25).unwrap();
        for v in inst.table().clone().iter() {
            assert!(inst.get_var(&v).unwrap().is_finite(), "{}", v.name());
        }
        assert!(inst.get_by_name("F_d").unwrap() > 0.0);
    }

    #[test]
    fn set_rules() {
        let mut inst = Instance::new(6).unwrap();
        let e = inst.set_by_name("m", -1.0).unwrap_err();
        assert!(
            matches!(e, AccessError::Invalid(ParamError::NotPositive { .. })),
            "{e}"
        );
        assert!(inst.set_by_name("M0[2]", f64::NAN).is_err());
        assert!(inst.set_by_name("impactor", 0.5).is_err());
        assert!(inst.set_by_name("y_tip", 1.0).is_err());
        assert!(inst.set_by_name("N", 7.0).is_err());
        inst.set_by_name("M0[2]", 2.0).unwrap();
        assert_eq!(inst.get_by_name("M0[2]").unwrap(), 2.0);
        inst.initialize().unwrap();
        assert!(inst.set_by_name("M0[2]", 2.5).is_err());
        inst.set_by_name("T_r", 1.0).unwrap();
        assert_eq!(inst.get_by_name("T_r").unwrap(), 1.0);
    }
}
