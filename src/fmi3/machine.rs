//! The FMI 3.0 state machine of Co-Simulation (FMI 3.0 §4.2) and Model Exchange (§3.2), the
//! masks of Reference-FMUs' `fmi3Functions.c`: the states of an instance and, for every
//! function, the set of states in which it may be called. A Co-Simulation instance goes from
//! Initialization Mode to Step Mode, a Model Exchange one to Event Mode (then Continuous-Time
//! Mode); neither ever enters the other's states, so one table serves both, as in
//! [`crate::fmi2::machine`]. Co-Simulation offers no event mode, intermediate update or tunable
//! structural parameter, so its Event Mode, Intermediate Update Mode and Reconfiguration Mode
//! never occur; a step that returns `fmi3Discard` leaves the instance in Step Mode at the last
//! good time (FMI 3.0 has no StepFailed state). Error and Fatal are explicit, as in [`crate::fmi2::machine`]; the
//! shape is the core's, [`crate::fmi::machine`].

use crate::fmi::machine::{funcs, states, Function, MachineState};

states! {
    /// State of an FMI 3.0 instance.
    pub enum State {
        /// After `fmi3InstantiateCoSimulation`, `fmi3Reset` or `fmi3ExitConfigurationMode`:
        /// parameters and start values may be set.
        Instantiated = 0,
        /// Between `fmi3EnterConfigurationMode` and `fmi3ExitConfigurationMode`: only the
        /// structural parameters (`N`) may be set.
        ConfigurationMode = 1,
        /// Between `fmi3EnterInitializationMode` and `fmi3ExitInitializationMode`.
        InitializationMode = 2,
        /// Ready for `fmi3DoStep`.
        StepMode = 3,
        /// After `fmi3Terminate`.
        Terminated = 4,
        /// After a call returned `fmi3Error`: getters, FMU state, reset, free only.
        Error = 5,
        /// After `fmi3Fatal`: only `fmi3FreeInstance`.
        Fatal = 6,
        /// Model Exchange: after `fmi3ExitInitializationMode` or `fmi3EnterEventMode`, where
        /// `fmi3UpdateDiscreteStates` switches the mode.
        EventMode = 7,
        /// Model Exchange: after `fmi3EnterContinuousTimeMode`, while the importer integrates.
        ContinuousTimeMode = 8,
    }
}

impl MachineState for State {
    const INSTANCE_MAGIC: u64 = super::component::COMPONENT3_MAGIC;
    const FREE: &'static str = "fmi3FreeInstance";
    const ERROR: Self = State::Error;
    const FATAL: Self = State::Fatal;
    const SNAPSHOT_MAGIC: u64 = 0x5353_5452_5543_3353; // "SSTRUC3S"
    const N_CONTEXT: &'static str = "this instance is configured with";
    const RESTORE_N: (&'static str, &'static str) = (
        "this instance is configured with",
        " (set N in Configuration Mode first)",
    );
    fn code(self) -> u8 {
        self as u8
    }
    fn restorable(c: u8) -> Option<Self> {
        // a state is never taken in Configuration Mode (see GET_FMU_STATE), nor after Fatal
        State::from_code(c).filter(|s| !matches!(s, State::ConfigurationMode | State::Fatal))
    }
    fn initialized(self) -> Option<bool> {
        match self {
            State::Instantiated | State::ConfigurationMode | State::InitializationMode => {
                Some(false)
            }
            State::Error => None,
            _ => Some(true),
        }
    }
    fn name(self) -> &'static str {
        self.spec_name()
    }
    fn model_exchange(self) -> Option<bool> {
        match self {
            State::EventMode | State::ContinuousTimeMode => Some(true),
            State::StepMode => Some(false),
            _ => None,
        }
    }
}

const I: u16 = State::Instantiated.bit();
const C: u16 = State::ConfigurationMode.bit();
const IM: u16 = State::InitializationMode.bit();
const S: u16 = State::StepMode.bit();
const T: u16 = State::Terminated.bit();
const E: u16 = State::Error.bit();
const F: u16 = State::Fatal.bit();
const EM: u16 = State::EventMode.bit();
const CT: u16 = State::ContinuousTimeMode.bit();
/// The states after initialisation where a Model Exchange instance answers calls.
const ME: u16 = EM | CT;
/// Every state but Fatal: where a function that is not offered may be called, to be answered
/// with a logged "not supported".
const LIVE: u16 = I | C | IM | S | ME | T | E;

/// An exported FMI 3.0 function and the states in which it may be called.
pub type Func = Function<State>;

funcs! {
    SET_DEBUG_LOGGING = "fmi3SetDebugLogging": LIVE;
    FREE_INSTANCE = "fmi3FreeInstance": LIVE | F;
    ENTER_INITIALIZATION_MODE = "fmi3EnterInitializationMode": I;
    EXIT_INITIALIZATION_MODE = "fmi3ExitInitializationMode": IM;
    // Model Exchange from Event or Continuous-Time Mode; Co-Simulation has no Event Mode and
    // is answered "not supported" wherever it calls it
    ENTER_EVENT_MODE = "fmi3EnterEventMode": LIVE;
    TERMINATE = "fmi3Terminate": S | ME;
    RESET = "fmi3Reset": LIVE;
    // getters: where FMI 3.0 allows them, and in Error (for diagnosis, as FMI 3.0 §2.2.3 lets
    // an importer inspect an instance before it resets or frees it)
    GET = "fmi3Get{VariableType}": IM | S | ME | T | E;
    SET = "fmi3Set{VariableType}": I | C | IM | S | ME;
    GET_NUMBER_OF_VARIABLE_DEPENDENCIES = "fmi3GetNumberOfVariableDependencies": LIVE;
    GET_VARIABLE_DEPENDENCIES = "fmi3GetVariableDependencies": LIVE;
    GET_FMU_STATE = "fmi3GetFMUState": I | IM | S | ME | T | E;
    SET_FMU_STATE = "fmi3SetFMUState": I | IM | S | ME | T | E;
    FREE_FMU_STATE = "fmi3FreeFMUState": LIVE | F;
    SERIALIZED_FMU_STATE_SIZE = "fmi3SerializedFMUStateSize": I | IM | S | ME | T | E;
    SERIALIZE_FMU_STATE = "fmi3SerializeFMUState": I | IM | S | ME | T | E;
    DESERIALIZE_FMU_STATE = "fmi3DeserializeFMUState": I | IM | S | ME | T | E;
    GET_DIRECTIONAL_DERIVATIVE = "fmi3GetDirectionalDerivative": IM | S | ME | T | E;
    GET_ADJOINT_DERIVATIVE = "fmi3GetAdjointDerivative": IM | S | ME | T | E;
    // from Step Mode it would enter Reconfiguration Mode: refused in the body with the reason
    ENTER_CONFIGURATION_MODE = "fmi3EnterConfigurationMode": I | S;
    EXIT_CONFIGURATION_MODE = "fmi3ExitConfigurationMode": C;
    CLOCKS = "fmi3{Get,Set}{Clock,Interval*,Shift*}": LIVE;
    EVALUATE_DISCRETE_STATES = "fmi3EvaluateDiscreteStates": LIVE;
    // Co-Simulation has no Event Mode: answered "not supported" (LIVE); Model Exchange checks
    // for Event Mode in the body
    UPDATE_DISCRETE_STATES = "fmi3UpdateDiscreteStates": LIVE;
    ENTER_STEP_MODE = "fmi3EnterStepMode": LIVE;
    GET_OUTPUT_DERIVATIVES = "fmi3GetOutputDerivatives": S | T | E;
    DO_STEP = "fmi3DoStep": S;
    ACTIVATE_MODEL_PARTITION = "fmi3ActivateModelPartition": LIVE;
    // Model Exchange (FMI 3.0 §3.2.1; the masks of Reference-FMUs' fmi3Functions.c)
    ENTER_CONTINUOUS_TIME_MODE = "fmi3EnterContinuousTimeMode": EM;
    COMPLETED_INTEGRATOR_STEP = "fmi3CompletedIntegratorStep": CT;
    SET_TIME = "fmi3SetTime": ME;
    SET_CONTINUOUS_STATES = "fmi3SetContinuousStates": CT;
    GET_CONTINUOUS_STATE_DERIVATIVES = "fmi3GetContinuousStateDerivatives": ME | T | E;
    GET_EVENT_INDICATORS = "fmi3GetEventIndicators": ME | T | E;
    GET_CONTINUOUS_STATES = "fmi3GetContinuousStates": ME | T | E;
    GET_NOMINALS_OF_CONTINUOUS_STATES = "fmi3GetNominalsOfContinuousStates": I | ME | T | E;
    GET_NUMBER_OF_EVENT_INDICATORS = "fmi3GetNumberOfEventIndicators": I | C | IM | ME | T | E;
    GET_NUMBER_OF_CONTINUOUS_STATES = "fmi3GetNumberOfContinuousStates": I | C | IM | ME | T | E;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fatal_allows_only_freeing_and_error_no_progress() {
        let in_fatal: Vec<&str> = ALL_FUNCS
            .iter()
            .filter(|f| f.allows(State::Fatal))
            .map(|f| f.name)
            .collect();
        assert_eq!(in_fatal, ["fmi3FreeInstance", "fmi3FreeFMUState"]);
        for f in [
            DO_STEP,
            SET,
            ENTER_INITIALIZATION_MODE,
            EXIT_INITIALIZATION_MODE,
            TERMINATE,
            ENTER_CONFIGURATION_MODE,
        ] {
            assert!(!f.allows(State::Error), "{}", f.name);
        }
        assert!(GET.allows(State::Error) && RESET.allows(State::Error));
    }

    #[test]
    fn codes_round_trip_except_transient_states() {
        for s in State::ALL {
            let back = State::restorable(s.code());
            match s {
                State::ConfigurationMode | State::Fatal => assert_eq!(back, None),
                _ => assert_eq!(back, Some(s)),
            }
        }
        assert_eq!(State::restorable(9), None);
    }
}
