//! The FMI 2.0 state machine of both interfaces (of the shape [`crate::fmi::machine`]): the
//! states of an instance and, for every function, the set of states in which it may be called
//! (a bitmask, like Reference-FMUs' `MASK_fmi2*`, `src/fmi2Functions.c`; FMI-NOTES §6). A
//! Co-Simulation instance goes from InitializationMode to StepComplete, a Model Exchange one to
//! EventMode; neither ever enters the other's states, so one table serves both. Steps are
//! synchronous, so StepInProgress and StepCanceled never occur and are not represented.

use crate::fmi::machine::{funcs, states, Function, MachineState};

states! {
    /// State of an FMI 2.0 instance.
    pub enum FmiState {
        /// After `fmi2Instantiate` or `fmi2Reset`: parameters and start values may be set.
        Instantiated = 0,
        /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
        InitializationMode = 1,
        /// Ready for `fmi2DoStep` (the spec's "slaveInitialized").
        StepComplete = 2,
        /// After a step returned `fmi2Discard`: outputs are those of the last successful time.
        StepFailed = 3,
        /// After `fmi2Terminate`.
        Terminated = 4,
        /// After any call returned `fmi2Error`: sticky (get, status, reset, FMU state, free only).
        Error = 5,
        /// After `fmi2Fatal`: only `fmi2FreeInstance`.
        Fatal = 6,
        /// Model Exchange: after `fmi2ExitInitializationMode` or `fmi2EnterEventMode`, where
        /// `fmi2NewDiscreteStates` switches the mode.
        EventMode = 7,
        /// Model Exchange: after `fmi2EnterContinuousTimeMode`, while the importer integrates.
        ContinuousTimeMode = 8,
    }
}

impl MachineState for FmiState {
    const INSTANCE_MAGIC: u64 = super::component::COMPONENT_MAGIC;
    const FREE: &'static str = "fmi2FreeInstance";
    const ERROR: Self = FmiState::Error;
    const FATAL: Self = FmiState::Fatal;
    const SNAPSHOT_MAGIC: u64 = SNAPSHOT_MAGIC;
    const N_CONTEXT: &'static str = "this FMU has";
    const RESTORE_N: (&'static str, &'static str) = ("this instance has", "");
    fn code(self) -> u8 {
        self as u8
    }
    fn restorable(c: u8) -> Option<Self> {
        FmiState::from_code(c).filter(|s| *s != FmiState::Fatal)
    }
    fn initialized(self) -> Option<bool> {
        match self {
            FmiState::Instantiated | FmiState::InitializationMode => Some(false),
            FmiState::Error => None,
            _ => Some(true),
        }
    }
    fn name(self) -> &'static str {
        self.spec_name()
    }
    fn model_exchange(self) -> Option<bool> {
        match self {
            FmiState::EventMode | FmiState::ContinuousTimeMode => Some(true),
            FmiState::StepComplete | FmiState::StepFailed => Some(false),
            _ => None,
        }
    }
}

/// Tag of a live FMI 2.0 FMU state ([`crate::fmi::state::Snapshot`]), checked before an
/// `fmi2FMUstate` is used.
pub const SNAPSHOT_MAGIC: u64 = 0x5353_5452_5543_5453; // "SSTRUCTS"

const I: u16 = FmiState::Instantiated.bit();
const IM: u16 = FmiState::InitializationMode.bit();
const SC: u16 = FmiState::StepComplete.bit();
const SF: u16 = FmiState::StepFailed.bit();
const T: u16 = FmiState::Terminated.bit();
const E: u16 = FmiState::Error.bit();
const F: u16 = FmiState::Fatal.bit();
const EM: u16 = FmiState::EventMode.bit();
const CT: u16 = FmiState::ContinuousTimeMode.bit();
/// The states after initialisation where a Model Exchange instance answers calls.
const ME: u16 = EM | CT;

/// An exported FMI 2.0 function and the states in which it may be called.
pub type Func = Function<FmiState>;

funcs! {
    SET_DEBUG_LOGGING = "fmi2SetDebugLogging": I | IM | SC | SF | ME | T | E;
    FREE_INSTANCE = "fmi2FreeInstance": I | IM | SC | SF | ME | T | E | F;
    SETUP_EXPERIMENT = "fmi2SetupExperiment": I;
    ENTER_INITIALIZATION_MODE = "fmi2EnterInitializationMode": I;
    EXIT_INITIALIZATION_MODE = "fmi2ExitInitializationMode": IM;
    TERMINATE = "fmi2Terminate": SC | SF | ME;
    RESET = "fmi2Reset": I | IM | SC | SF | ME | T | E;
    GET_REAL = "fmi2GetReal": IM | SC | SF | ME | T | E;
    GET_INTEGER = "fmi2GetInteger": IM | SC | SF | ME | T | E;
    GET_BOOLEAN = "fmi2GetBoolean": IM | SC | SF | ME | T | E;
    GET_STRING = "fmi2GetString": IM | SC | SF | ME | T | E;
    SET_REAL = "fmi2SetReal": I | IM | SC | ME;
    SET_INTEGER = "fmi2SetInteger": I | IM | SC | ME;
    SET_BOOLEAN = "fmi2SetBoolean": I | IM | SC | ME;
    SET_STRING = "fmi2SetString": I | IM | SC | ME;
    GET_FMU_STATE = "fmi2GetFMUstate": I | IM | SC | SF | ME | T | E;
    SET_FMU_STATE = "fmi2SetFMUstate": I | IM | SC | SF | ME | T | E;
    FREE_FMU_STATE = "fmi2FreeFMUstate": I | IM | SC | SF | ME | T | E | F;
    SERIALIZED_FMU_STATE_SIZE = "fmi2SerializedFMUstateSize": I | IM | SC | SF | ME | T | E;
    SERIALIZE_FMU_STATE = "fmi2SerializeFMUstate": I | IM | SC | SF | ME | T | E;
    DESERIALIZE_FMU_STATE = "fmi2DeSerializeFMUstate": I | IM | SC | SF | ME | T | E;
    GET_DIRECTIONAL_DERIVATIVE = "fmi2GetDirectionalDerivative": IM | SC | SF | ME | T | E;
    SET_REAL_INPUT_DERIVATIVES = "fmi2SetRealInputDerivatives": I | IM | SC;
    GET_REAL_OUTPUT_DERIVATIVES = "fmi2GetRealOutputDerivatives": SC | SF | T | E;
    DO_STEP = "fmi2DoStep": SC;
    // no step is ever pending; allowed wherever the call can be answered with "not supported"
    CANCEL_STEP = "fmi2CancelStep": I | IM | SC | SF | T | E;
    GET_STATUS = "fmi2GetStatus": SC | SF | T | E;
    GET_REAL_STATUS = "fmi2GetRealStatus": SC | SF | T | E;
    GET_INTEGER_STATUS = "fmi2GetIntegerStatus": SC | SF | T | E;
    GET_BOOLEAN_STATUS = "fmi2GetBooleanStatus": SC | SF | T | E;
    GET_STRING_STATUS = "fmi2GetStringStatus": SC | SF | T | E;
    // Model Exchange (FMI 2.0 §3.2.3; the masks of Reference-FMUs' fmi2Functions.c)
    ENTER_EVENT_MODE = "fmi2EnterEventMode": ME;
    NEW_DISCRETE_STATES = "fmi2NewDiscreteStates": EM;
    ENTER_CONTINUOUS_TIME_MODE = "fmi2EnterContinuousTimeMode": EM;
    COMPLETED_INTEGRATOR_STEP = "fmi2CompletedIntegratorStep": CT;
    SET_TIME = "fmi2SetTime": ME;
    SET_CONTINUOUS_STATES = "fmi2SetContinuousStates": CT;
    GET_DERIVATIVES = "fmi2GetDerivatives": ME | T | E;
    GET_EVENT_INDICATORS = "fmi2GetEventIndicators": ME | T | E;
    GET_CONTINUOUS_STATES = "fmi2GetContinuousStates": ME | T | E;
    GET_NOMINALS_OF_CONTINUOUS_STATES = "fmi2GetNominalsOfContinuousStates": I | ME | T | E;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_sticky_and_fatal_allows_only_freeing() {
        let in_error: Vec<&str> = ALL_FUNCS
            .iter()
            .filter(|f| f.allows(FmiState::Error))
            .map(|f| f.name)
            .collect();
        for name in &in_error {
            assert!(
                name.starts_with("fmi2Get")
                    || name.contains("FMUstate")
                    || [
                        "fmi2Reset",
                        "fmi2FreeInstance",
                        "fmi2SetDebugLogging",
                        "fmi2CancelStep"
                    ]
                    .contains(name),
                "{name} must not be allowed after an error"
            );
        }
        assert!(!DO_STEP.allows(FmiState::Error) && !SET_REAL.allows(FmiState::Error));
        let in_fatal: Vec<&str> = ALL_FUNCS
            .iter()
            .filter(|f| f.allows(FmiState::Fatal))
            .map(|f| f.name)
            .collect();
        assert_eq!(in_fatal, ["fmi2FreeInstance", "fmi2FreeFMUstate"]);
    }

    #[test]
    fn codes_round_trip() {
        for s in FmiState::ALL {
            assert_eq!(FmiState::from_code(s.code()), Some(s));
        }
        assert_eq!(FmiState::from_code(9), None);
    }
}
