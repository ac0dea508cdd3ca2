//! Model Exchange in the version-neutral core: what an importer's solver calls between and at
//! events, on the [`Session`] of either version ([`crate::integrate::exchange`] does the
//! physics). The faces check the call sequence and move the state machine; these methods check
//! the arguments, refuse what would publish a non-finite number, and log why.

use super::machine::MachineState;
use super::session::{CallResult, Outcome, Session};
use crate::integrate::exchange::{self, StateError};
use crate::integrate::Simulation;
use crate::model::loads::Loads;
use crate::variables::{derivative_index, state_index, Var, Variable};

/// What `NewDiscreteStates` reports: the mode is switched in one pass, so no further iteration
/// is needed, the states and their nominals never jump, and there are no time events.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EventUpdate {
    /// Whether the laws' mode changed (each piecewise law's regime).
    pub mode_changed: bool,
    /// Whether the importer should stop: the state has left the model.
    pub terminate: bool,
}

impl<S: MachineState> Session<S> {
    /// Whether this instance was made for Model Exchange.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    /// `Err` unless the instance was made for `model_exchange` (true: Model Exchange, false:
    /// Co-Simulation): a function of one interface called on an instance of the other, which
    /// the state masks cannot tell in the states both machines share (Instantiated,
    /// Terminated, Error, …).
    pub fn require_interface(&self, model_exchange: bool, function: &str) -> CallResult<()> {
        if self.model_exchange == model_exchange {
            return Ok(());
        }
        let kind = |me: bool| {
            if me {
                "Model Exchange"
            } else {
                "Co-Simulation"
            }
        };
        Err(format!(
            "{function} is a {} function; this instance was instantiated for {}",
            kind(model_exchange),
            kind(self.model_exchange)
        ))
    }

    /// The initialised simulation, its outputs dropped (the importer is about to change or read
    /// the state).
    fn sim_mut(&mut self) -> CallResult<&mut Simulation> {
        self.inst
            .simulation_mut()
            .ok_or_else(|| "the instance is not initialised".to_string())
    }

    /// The initialised simulation.
    fn sim(&self) -> CallResult<&Simulation> {
        self.inst
            .simulation()
            .ok_or_else(|| "the instance is not initialised".to_string())
    }

    /// `f` of the initialised simulation and `len` values of the session's workspace, which is
    /// kept between calls: once it has grown, an evaluation allocates nothing.
    fn with_scratch<R>(
        &mut self,
        len: usize,
        f: impl FnOnce(&Simulation, &mut [f64]) -> R,
    ) -> CallResult<R> {
        let mut scratch = std::mem::take(&mut self.scratch);
        if scratch.len() < len {
            scratch.resize(len, 0.0);
        }
        let r = self.sim().map(|sim| f(sim, &mut scratch[..len]));
        self.scratch = scratch;
        r
    }

    /// `Err` unless `got` is the expected count `want` of `what`.
    fn check_count(got: usize, want: usize, what: &str) -> CallResult<()> {
        if got == want {
            Ok(())
        } else {
            Err(format!(
                "{what}: {got} values asked for, this instance has {want}"
            ))
        }
    }

    /// Discard (with the reason) when an input as set is not finite: the right-hand side
    /// would be NaN. The outputs then read at the last finite inputs, as after a discarded
    /// Co-Simulation step.
    fn refuse_non_finite_inputs(&mut self) -> Option<Outcome> {
        let bad = self
            .inst
            .loads()
            .named()
            .into_iter()
            .find(|(_, v)| !v.is_finite())?;
        self.mark_discarded();
        Some(Outcome::Discard(format!(
            "input {} = {} is not finite: the derivatives and event indicators are not defined",
            bad.0, bad.1
        )))
    }

    /// `SetTime`: the time (s) of the states that follow; must be finite.
    pub fn set_time(&mut self, t: f64) -> CallResult {
        if !t.is_finite() {
            return Err(format!("time = {t} is not finite"));
        }
        self.sim_mut()?.set_time(t);
        Ok(Outcome::Ok)
    }

    /// `SetContinuousStates`: the importer's states, refused whole (Discard) if one is not
    /// finite, so that the solver can retry a smaller step.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        let want = exchange::continuous_state_count(self.n);
        Self::check_count(x.len(), want, "continuous states")?;
        match self.sim_mut()?.set_continuous_states(x) {
            Ok(()) => Ok(Outcome::Ok),
            Err(e @ StateError::NonFinite { .. }) => {
                Ok(Outcome::Discard(format!("{e}: the states were not taken")))
            }
            Err(e) => Err(e.to_string()),
        }
    }

    /// `GetContinuousStates`.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> CallResult {
        let want = exchange::continuous_state_count(self.n);
        Self::check_count(out.len(), want, "continuous states")?;
        self.sim()?.continuous_states(out);
        Ok(Outcome::Ok)
    }

    /// `GetNominalsOfContinuousStates`: from the parameters as set (before initialisation too).
    pub fn get_nominals(&mut self, out: &mut [f64]) -> CallResult {
        let want = exchange::continuous_state_count(self.n);
        Self::check_count(out.len(), want, "nominals of continuous states")?;
        exchange::nominals(self.inst.params(), out);
        Ok(Outcome::Ok)
    }

    /// `GetDerivatives`: the right-hand side in the held mode, or Discard when an input as set
    /// or the result is not finite.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> CallResult {
        let want = exchange::continuous_state_count(self.n);
        Self::check_count(out.len(), want, "derivatives")?;
        if let Some(refused) = self.refuse_non_finite_inputs() {
            return Ok(refused);
        }
        // the full state's derivative, the three maxima included
        self.with_scratch(want + 3, |sim, full| sim.continuous_derivatives(full, out))?;
        Ok(Self::finite_or_discard(out, "derivative"))
    }

    /// `GetEventIndicators`: the guards of the held mode (see
    /// [`crate::model::chain::Chain::event_indicators`]).
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> CallResult {
        let want = exchange::event_indicator_count(self.n);
        Self::check_count(out.len(), want, "event indicators")?;
        if let Some(refused) = self.refuse_non_finite_inputs() {
            return Ok(refused);
        }
        self.sim()?.event_indicators(out);
        Ok(Self::finite_or_discard(out, "event indicator"))
    }

    /// OK if every value of `v` is finite, else Discard naming the first that is not.
    fn finite_or_discard(v: &[f64], what: &str) -> Outcome {
        match v.iter().position(|x| !x.is_finite()) {
            None => Outcome::Ok,
            Some(i) => {
                Outcome::Discard(format!("{what} {i} = {} is not finite at this state", v[i]))
            }
        }
    }

    /// `NewDiscreteStates`: the mode the laws give at the current state (each piecewise law's
    /// sign test), and the running maxima raised to it.
    pub fn new_discrete_states(&mut self) -> CallResult<(Outcome, EventUpdate)> {
        let sim = self.sim_mut()?;
        let mode_changed = sim.update_mode();
        let (outcome, terminate) = Self::left_the_model(sim);
        Ok((
            outcome,
            EventUpdate {
                mode_changed,
                terminate,
            },
        ))
    }

    /// OK and go on, or a Warning that the state has left the model (a link or joint beyond
    /// pi/2) and the importer should terminate.
    fn left_the_model(sim: &Simulation) -> (Outcome, bool) {
        match sim.angle_out_of_range() {
            None => (Outcome::Ok, false),
            Some(reason) => (
                Outcome::Warning(format!("{reason}: the simulation should terminate")),
                true,
            ),
        }
    }

    /// `CompletedIntegratorStep`: the running maxima raised to the accepted state (they are
    /// sampled at steps and events in Model Exchange); asks to terminate if the state has left
    /// the model. Never asks for an event: every switch has an indicator.
    pub fn completed_integrator_step(&mut self) -> CallResult<(Outcome, bool)> {
        let sim = self.sim_mut()?;
        sim.completed_integrator_step();
        Ok(Self::left_the_model(sim))
    }
}

/// What a variable is to the Jacobian of the right-hand side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Continuous state `i` (0-based, the exchange order).
    State(usize),
    /// The derivative of continuous state `i`.
    Derivative(usize),
    /// An input: 0 `T_r`, 1 `M_r`, 2 `y_base`, 3 `theta_base`.
    Input(usize),
}

/// The inputs' families in the order of [`Loads::named`], the index of [`Role::Input`].
const INPUTS: [Var; 4] = [Var::TR, Var::MR, Var::YBase, Var::ThetaBase];

impl Role {
    /// The role of variable `v` (of a table for `n` links) as an unknown (`unknown`: a state
    /// derivative) or as a known (a continuous state or an input), if it has that role.
    pub fn of(v: &Variable, n: usize, unknown: bool) -> Option<Role> {
        if unknown {
            derivative_index(v, n).map(Role::Derivative)
        } else {
            state_index(v, n).map(Role::State).or_else(|| {
                INPUTS
                    .iter()
                    .position(|&input| input == v.family.var)
                    .map(Role::Input)
            })
        }
    }

    /// Why variable `name` (value reference `vr`) cannot be an unknown (`unknown`) or a known
    /// of a `call` ("directional derivative", "partial derivative").
    pub fn refusal(name: &str, vr: u32, unknown: bool, call: &str) -> String {
        let what = if unknown {
            "an unknown must be a state derivative der(...)"
        } else {
            "a known must be a continuous state or an input"
        };
        format!("{name} (vr {vr}) in a {call}: {what}")
    }
}

impl<S: MachineState> Session<S> {
    /// `GetDirectionalDerivative`: `dv_unknown = J dv_known` for unknowns that are state
    /// derivatives and knowns that are states or inputs (analytic, in the held mode; see
    /// [`crate::model::jacobian`]). `roles` gives each value reference's role, or why it has
    /// none.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[Role],
        knowns: &[Role],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        let m = exchange::continuous_state_count(self.n);
        for (role, &d) in knowns.iter().zip(dv_known) {
            if !d.is_finite() {
                return Err(format!("a seed dvKnown = {d} is not finite"));
            }
            if let Role::Derivative(_) = role {
                return Err(
                    "a known of a directional derivative must be a continuous state or an input"
                        .into(),
                );
            }
        }
        if let Some(refused) = self.refuse_non_finite_inputs() {
            return Ok(refused);
        }
        // workspace: the state direction dx, the result J dx, the Jacobian's two full states
        self.with_scratch(2 * m + 2 * (m + 3), |sim, ws| {
            let (dx, rest) = ws.split_at_mut(m);
            let (jv, work) = rest.split_at_mut(m);
            dx.iter_mut().for_each(|v| *v = 0.0);
            let mut du = [0.0f64; 4];
            for (role, &d) in knowns.iter().zip(dv_known) {
                match *role {
                    Role::State(i) => dx[i] += d,
                    Role::Input(j) => du[j] += d,
                    Role::Derivative(_) => unreachable!("refused above"),
                }
            }
            sim.directional_derivative(dx, Loads::from_values(du), work, jv);
            for (out, role) in dv_unknown.iter_mut().zip(unknowns) {
                *out = match *role {
                    Role::Derivative(i) => jv[i],
                    _ => {
                        return Err("an unknown of a directional derivative must be the derivative of a continuous state (outputs are not provided)".to_string())
                    }
                };
            }
            Ok(())
        })??;
        Ok(Self::finite_or_discard(
            dv_unknown,
            "directional derivative",
        ))
    }

    /// `GetAdjointDerivative` (FMI 3.0): `sensitivity = Jᵀ seed` — the seeds weigh the
    /// unknowns (state derivatives), the sensitivities are those of the knowns (states or
    /// inputs); analytic, in the held mode ([`Simulation::adjoint_derivative`]). A known given
    /// twice gets the same sensitivity twice; an unknown given twice adds its seeds.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[Role],
        knowns: &[Role],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult {
        let m = exchange::continuous_state_count(self.n);
        for (role, &s) in unknowns.iter().zip(seed) {
            if !s.is_finite() {
                return Err(format!("a seed = {s} is not finite"));
            }
            if !matches!(role, Role::Derivative(_)) {
                return Err("an unknown of an adjoint derivative must be the derivative of a continuous state (outputs are not provided)".into());
            }
        }
        if knowns.iter().any(|r| matches!(r, Role::Derivative(_))) {
            return Err(
                "a known of an adjoint derivative must be a continuous state or an input".into(),
            );
        }
        if let Some(refused) = self.refuse_non_finite_inputs() {
            return Ok(refused);
        }
        // workspace: the weights w, the result Jᵀ w, the Jacobian's two full states
        self.with_scratch(2 * m + 2 * (m + 3), |sim, ws| {
            let (w, rest) = ws.split_at_mut(m);
            let (dx, work) = rest.split_at_mut(m);
            w.iter_mut().for_each(|v| *v = 0.0);
            for (role, &s) in unknowns.iter().zip(seed) {
                if let Role::Derivative(i) = *role {
                    w[i] += s;
                }
            }
            let du = sim.adjoint_derivative(w, work, dx);
            let du = du.named().map(|(_, v)| v);
            for (out, role) in sensitivity.iter_mut().zip(knowns) {
                *out = match *role {
                    Role::State(i) => dx[i],
                    Role::Input(j) => du[j],
                    Role::Derivative(_) => unreachable!("refused above"),
                };
            }
        })?;
        Ok(Self::finite_or_discard(sensitivity, "adjoint derivative"))
    }
}
