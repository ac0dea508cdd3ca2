//! The FMI 2.0 Co-Simulation state machine (of the shape [`crate::fmi::machine`]): the states of
//! an instance and, for every function, the set of states in which it may be called (a bitmask,
//! like Reference-FMUs' `MASK_fmi2*`, `src/fmi2Functions.c`; FMI-NOTES §6). Steps are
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
}

/// Tag of a live FMI 2.0 FMU state ([`crate::fmi::state::Snapshot`]), checked before an
/// `fmi2FMUstate` is used.
pub const SNAPSHOT_MAGIC: u64 = 0x5353_5452_5543_5453; // "SSTRUCTS"

const I: u8 = FmiState::Instantiated.bit();
const IM: u8 = FmiState::InitializationMode.bit();
const SC: u8 = FmiState::StepComplete.bit();
const SF: u8 = FmiState::StepFailed.bit();
const T: u8 = FmiState::Terminated.bit();
const E: u8 = FmiState::Error.bit();
const F: u8 = FmiState::Fatal.bit();

/// An exported FMI 2.0 function and the states in which it may be called.
pub type Func = Function<FmiState>;

funcs! {
    SET_DEBUG_LOGGING = "fmi2SetDebugLogging": I | IM | SC | SF | T | E;
    FREE_INSTANCE = "fmi2FreeInstance": I | IM | SC | SF | T | E | F;
    SETUP_EXPERIMENT = "fmi2SetupExperiment": I;
    ENTER_INITIALIZATION_MODE = "fmi2EnterInitializationMode": I;
    EXIT_INITIALIZATION_MODE = "fmi2ExitInitializationMode": IM;
    TERMINATE = "fmi2Terminate": SC | SF;
    RESET = "fmi2Reset": I | IM | SC | SF | T | E;
    GET_REAL = "fmi2GetReal": IM | SC | SF | T | E;
    GET_INTEGER = "fmi2GetInteger": IM | SC | SF | T | E;
    GET_BOOLEAN = "fmi2GetBoolean": IM | SC | SF | T | E;
    GET_STRING = "fmi2GetString": IM | SC | SF | T | E;
    SET_REAL = "fmi2SetReal": I | IM | SC;
    SET_INTEGER = "fmi2SetInteger": I | IM | SC;
    SET_BOOLEAN = "fmi2SetBoolean": I | IM | SC;
    SET_STRING = "fmi2SetString": I | IM | SC;
    GET_FMU_STATE = "fmi2GetFMUstate": I | IM | SC | SF | T | E;
    SET_FMU_STATE = "fmi2SetFMUstate": I | IM | SC | SF | T | E;
    FREE_FMU_STATE = "fmi2FreeFMUstate": I | IM | SC | SF | T | E | F;
    SERIALIZED_FMU_STATE_SIZE = "fmi2SerializedFMUstateSize": I | IM | SC | SF | T | E;
    SERIALIZE_FMU_STATE = "fmi2SerializeFMUstate": I | IM | SC | SF | T | E;
    DESERIALIZE_FMU_STATE = "fmi2DeSerializeFMUstate": I | IM | SC | SF | T | E;
    GET_DIRECTIONAL_DERIVATIVE = "fmi2GetDirectionalDerivative": IM | SC | SF | T | E;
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
        assert_eq!(FmiState::from_code(7), None);
    }
}
