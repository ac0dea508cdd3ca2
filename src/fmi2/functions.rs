//! The 44 exported FMI 2.0 functions — the common ones, Co-Simulation's and Model
//! Exchange's — with the exact C signatures of `fmi2FunctionTypes.h`.
//!
//! Every function that takes an instance has the same shape, [`with_component`]: a NULL or
//! foreign instance is refused, the body runs inside `catch_unwind` (a panic becomes `fmi2Fatal`
//! with a logged message), the call is checked against the state machine
//! ([`super::machine`]), pointer arguments are checked for NULL, then a safe method of
//! [`Component`] runs and its `Result` is mapped to an `fmi2Status` with the reason logged. Any
//! `fmi2Error` leaves the instance in the Error state; `fmi2Fatal` in the Fatal state.

#![allow(non_snake_case, non_upper_case_globals)]
// the C names of the FMI headers
// Every exported function is `unsafe extern "C"` and takes raw pointers by the FMI contract:
// the importer guarantees they are valid for the stated lengths; each is checked for NULL here.
#![allow(clippy::missing_safety_doc)]

use super::component::Component;
use super::machine::{self as m, FmiState, Func};
use super::types::*;
use crate::fmi::entry::{
    deserialize_fmu_state, free_fmu_state, free_instance, get_fmu_state, guarded, instantiate,
    opt_str, out, serialize_fmu_state, serialized_fmu_state_size, set_debug_logging, set_fmu_state,
    shown, slice, slice_mut, step_args, unsupported, NO_OUTPUT_DERIVATIVES,
};
use crate::fmi::log::Sink;
use crate::fmi::session::{CallResult, Outcome};
use crate::variables::VarType;
use std::os::raw::c_char;

/// The shape of every FMI 2.0 entry point that takes an instance (see the module doc and
/// the core's `guarded`). `args` builds the `logCalls` text only when call logging is on.
pub unsafe fn with_component(
    c: fmi2Component,
    f: Func,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Component) -> CallResult,
) -> fmi2Status {
    guarded::<FmiState>(c, f, args, body)
}

/// [`with_component`] for a function of one interface only (`model_exchange` says which): on
/// an instance of the other it is refused with `fmi2Error` — its states' masks cannot tell, as
/// Instantiated, Terminated and Error are shared by both machines.
unsafe fn with_interface(
    model_exchange: bool,
    c: fmi2Component,
    f: Func,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Component) -> CallResult,
) -> fmi2Status {
    with_component(c, f, args, |comp| {
        comp.core.require_interface(model_exchange, f.name)?;
        body(comp)
    })
}

// ---------------------------------------------------------------------------------------------
// Inquire platform and version

/// `fmi2GetTypesPlatform`: `"default"`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

/// `fmi2GetVersion`: `"2.0"`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

/// `fmi2SetDebugLogging`: switches call logging and selects categories (all when none are
/// given); unknown categories give a warning and are ignored.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_component(
        c,
        m::SET_DEBUG_LOGGING,
        || format!("loggingOn = {loggingOn}, nCategories = {nCategories}"),
        |comp| {
            set_debug_logging(
                &mut comp.core.log,
                loggingOn != fmi2False,
                categories,
                nCategories,
            )
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// `fmi2Instantiate`: a new instance, or NULL with the reason logged through the caller's
/// logger (category `logStatusError`). See [`Component::instantiate`].
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: a non-NULL `functions` points at a valid struct for the duration of the call;
    // it is copied by value and the pointer is not kept.
    let callbacks = functions.as_ref().copied();
    let sink = callbacks.map(|cb| Sink::Fmi2 {
        environment: cb.componentEnvironment,
        logger: cb.logger,
    });
    instantiate(
        "fmi2Instantiate",
        sink,
        instanceName,
        loggingOn != fmi2False,
        |name, log| {
            let guid = opt_str(fmuGUID);
            let location = opt_str(fmuResourceLocation);
            log.call(|| {
                format!(
                    "fmi2Instantiate(instanceName = {}, fmuType = {fmuType}, fmuGUID = {}, \
                     fmuResourceLocation = {}, visible = {visible}, loggingOn = {loggingOn})",
                    shown(&name.map(str::to_string)),
                    shown(&guid),
                    shown(&location)
                )
            });
            if callbacks.is_none() {
                return Err("functions (the callback struct) is NULL".to_string());
            }
            Component::instantiate(
                name,
                fmuType,
                guid.as_deref(),
                location.as_deref(),
                log.clone(),
            )
        },
    )
}

/// `fmi2FreeInstance`: destroys the instance, in any state; NULL is ignored.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    free_instance::<FmiState>(c)
}

// ---------------------------------------------------------------------------------------------
// Initialisation, termination, reset

/// `fmi2SetupExperiment`: stores tolerance, start and (optional) stop time.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_component(
        c,
        m::SETUP_EXPERIMENT,
        || {
            format!(
                "toleranceDefined = {toleranceDefined}, tolerance = {tolerance}, startTime = \
                 {startTime}, stopTimeDefined = {stopTimeDefined}, stopTime = {stopTime}"
            )
        },
        |comp| {
            comp.setup_experiment(
                (toleranceDefined != fmi2False).then_some(tolerance),
                startTime,
                (stopTimeDefined != fmi2False).then_some(stopTime),
            )
        },
    )
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, m::ENTER_INITIALIZATION_MODE, String::new, |comp| {
        comp.enter_initialization_mode()
    })
}

/// `fmi2ExitInitializationMode`: validates the parameters and computes the initial state.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_component(c, m::EXIT_INITIALIZATION_MODE, String::new, |comp| {
        comp.exit_initialization_mode()
    })
}

/// `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_component(c, m::TERMINATE, String::new, |comp| comp.terminate())
}

/// `fmi2Reset`: the instance becomes exactly as after `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_component(c, m::RESET, String::new, |comp| comp.reset())
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values

/// `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_component(
        c,
        m::GET_REAL,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice_mut(value, nvr, "value")?;
            comp.get(vrs, VarType::Real, |k, x| values[k] = x)
        },
    )
}

/// `fmi2GetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_component(
        c,
        m::GET_INTEGER,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice_mut(value, nvr, "value")?;
            // the only Integer is N ≤ MAX_FMU_LINKS, exactly representable
            comp.get(vrs, VarType::Integer, |k, x| values[k] = x as fmi2Integer)
        },
    )
}

/// `fmi2GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_component(
        c,
        m::GET_BOOLEAN,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice_mut(value, nvr, "value")?;
            comp.get(vrs, VarType::Boolean, |k, x| {
                values[k] = if x != 0.0 { fmi2True } else { fmi2False }
            })
        },
    )
}

/// Refuses every value reference of a String access: this FMU has no String variables.
fn no_strings(comp: &Component, vrs: &[fmi2ValueReference]) -> CallResult {
    match vrs.first() {
        None => Ok(Outcome::Ok),
        Some(&vr) => match comp.core.inst.table().by_vr(vr) {
            Ok(v) => Err(format!(
                "variable {} (vr {vr}) is {:?}, not String (this FMU has no String variables)",
                v.name(),
                v.family.ty
            )),
            Err(e) => Err(format!("{e} (this FMU has no String variables)")),
        },
    }
}

/// `fmi2GetString`: there are no String variables; only `nvr = 0` succeeds.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with_component(
        c,
        m::GET_STRING,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            slice_mut(value, nvr, "value")?;
            no_strings(comp, vrs)
        },
    )
}

/// `fmi2SetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with_component(
        c,
        m::SET_REAL,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice(value, nvr, "value")?;
            comp.set(vrs, VarType::Real, |k| values[k])
        },
    )
}

/// `fmi2SetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with_component(
        c,
        m::SET_INTEGER,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice(value, nvr, "value")?;
            comp.set(vrs, VarType::Integer, |k| f64::from(values[k]))
        },
    )
}

/// `fmi2SetBoolean`: any non-zero value is true.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with_component(
        c,
        m::SET_BOOLEAN,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice(value, nvr, "value")?;
            comp.set(vrs, VarType::Boolean, |k| {
                if values[k] != fmi2False {
                    1.0
                } else {
                    0.0
                }
            })
        },
    )
}

/// `fmi2SetString`: there are no String variables; only `nvr = 0` succeeds.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with_component(
        c,
        m::SET_STRING,
        || format!("nvr = {nvr}"),
        |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            slice(value, nvr, "value")?;
            no_strings(comp, vrs)
        },
    )
}

// ---------------------------------------------------------------------------------------------
// FMU state

/// `fmi2GetFMUstate`: a copy of the instance's state in `*FMUstate` (a new one if NULL, else
/// the given one overwritten).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    get_fmu_state::<FmiState>(c, m::GET_FMU_STATE, FMUstate)
}

/// `fmi2SetFMUstate`: restores a state taken from this FMU, FMI state included.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    set_fmu_state::<FmiState>(c, m::SET_FMU_STATE, FMUstate)
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL (NULL is ignored).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    free_fmu_state::<FmiState>(c, m::FREE_FMU_STATE, FMUstate)
}

/// `fmi2SerializedFMUstateSize`: the size (bytes) of the serialized state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    serialized_fmu_state_size::<FmiState>(c, m::SERIALIZED_FMU_STATE_SIZE, FMUstate, size)
}

/// `fmi2SerializeFMUstate`: writes the state into `serializedState` (at least the size given
/// by `fmi2SerializedFMUstateSize`; the rest is zeroed).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    serialize_fmu_state::<FmiState>(
        c,
        m::SERIALIZE_FMU_STATE,
        FMUstate,
        serializedState as *mut u8,
        size,
        "fmi2SerializedFMUstateSize",
    )
}

/// `fmi2DeSerializeFMUstate`: rebuilds a state from bytes written by `fmi2SerializeFMUstate`,
/// possibly in another process; corrupt or foreign bytes are refused with the reason.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    deserialize_fmu_state::<FmiState>(
        c,
        m::DESERIALIZE_FMU_STATE,
        serializedState as *const u8,
        size,
        FMUstate,
    )
}

// ---------------------------------------------------------------------------------------------
// Derivatives: the state derivatives' directional derivative; no input or output derivatives

/// `fmi2GetDirectionalDerivative`: `dvUnknown = J dvKnown` for unknowns that are state
/// derivatives (`der(p[k])`, …) and knowns that are continuous states or inputs — analytic, in
/// the current mode ([`crate::model::jacobian`]); outputs as unknowns are refused by name.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    with_component(
        c,
        m::GET_DIRECTIONAL_DERIVATIVE,
        || format!("nUnknown = {nUnknown}, nKnown = {nKnown}"),
        |comp| {
            if !comp.core.is_model_exchange() {
                return unsupported(
                    "directional derivatives in Co-Simulation (its providesDirectionalDerivative \
                     is false; the Model Exchange interface provides them)",
                );
            }
            let unknowns = slice(vUnknown_ref, nUnknown, "vUnknown_ref")?;
            let knowns = slice(vKnown_ref, nKnown, "vKnown_ref")?;
            let seeds = slice(dvKnown, nKnown, "dvKnown")?;
            let out = slice_mut(dvUnknown, nUnknown, "dvUnknown")?;
            let unknowns = comp.roles(unknowns, true)?;
            let knowns = comp.roles(knowns, false)?;
            comp.core
                .directional_derivative(&unknowns, &knowns, seeds, out)
        },
    )
}

/// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs = false`).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    with_interface(
        false,
        c,
        m::SET_REAL_INPUT_DERIVATIVES,
        || format!("nvr = {nvr}"),
        |_| unsupported("inputs are held constant over a step (canInterpolateInputs = false)"),
    )
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder = 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    with_interface(
        false,
        c,
        m::GET_REAL_OUTPUT_DERIVATIVES,
        || format!("nvr = {nvr}"),
        |_| unsupported(NO_OUTPUT_DERIVATIVES),
    )
}

// ---------------------------------------------------------------------------------------------
// Stepping

/// `fmi2DoStep`: advances from `currentCommunicationPoint` by `communicationStepSize` (s). See
/// [`Component::do_step`].
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::DO_STEP,
        || {
            step_args(
                currentCommunicationPoint,
                communicationStepSize,
                noSetFMUStatePriorToCurrentPoint,
            )
        },
        |comp| comp.do_step(currentCommunicationPoint, communicationStepSize),
    )
}

/// `fmi2CancelStep`: there is never a pending step to cancel.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_interface(false, c, m::CANCEL_STEP, String::new, |_| {
        unsupported(
            "fmi2DoStep is synchronous and never returns fmi2Pending, so no step can be cancelled",
        )
    })
}

const NO_ASYNC: &str = "fmi2DoStep is synchronous and never returns fmi2Pending";

/// `fmi2GetStatus`: no status kind applies (no asynchronous steps).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::GET_STATUS,
        || format!("s = {s}"),
        |_| {
            out(value, "value")?;
            match s {
                fmi2DoStepStatus => unsupported(&format!("fmi2DoStepStatus: {NO_ASYNC}")),
                _ => Err(format!("status kind {s} is not answered by fmi2GetStatus")),
            }
        },
    )
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (s).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::GET_REAL_STATUS,
        || format!("s = {s}"),
        |comp| {
            let value = out(value, "value")?;
            match s {
            fmi2LastSuccessfulTime => {
                *value = comp.core.last_successful_time;
                Ok(Outcome::Ok)
            }
            _ => Err(format!(
                "status kind {s} is not a Real status (only fmi2LastSuccessfulTime = {fmi2LastSuccessfulTime})"
            )),
        }
        },
    )
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::GET_INTEGER_STATUS,
        || format!("s = {s}"),
        |_| {
            out(value, "value")?;
            unsupported(&format!(
                "status kind {s}: FMI 2.0 defines no Integer status"
            ))
        },
    )
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (always false: the FMU never asks to stop).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::GET_BOOLEAN_STATUS,
        || format!("s = {s}"),
        |_| {
            let value = out(value, "value")?;
            match s {
                fmi2Terminated => {
                    *value = fmi2False;
                    Ok(Outcome::Ok)
                }
                _ => Err(format!(
                "status kind {s} is not a Boolean status (only fmi2Terminated = {fmi2Terminated})"
            )),
            }
        },
    )
}

/// `fmi2GetStringStatus`: `fmi2PendingStatus` never applies (no asynchronous steps).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    with_interface(
        false,
        c,
        m::GET_STRING_STATUS,
        || format!("s = {s}"),
        |_| {
            out(value, "value")?;
            match s {
                fmi2PendingStatus => unsupported(&format!("fmi2PendingStatus: {NO_ASYNC}")),
                _ => Err(format!("status kind {s} is not a String status")),
            }
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Model Exchange (FMI 2.0 §3.2): the importer integrates, the core's `fmi::exchange` answers

/// `fmi2EnterEventMode`: from Continuous-Time Mode (or again in Event Mode).
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    with_component(c, m::ENTER_EVENT_MODE, String::new, |comp| {
        comp.enter_event_mode()
    })
}

/// `fmi2NewDiscreteStates`: switches the mode of every piecewise law to the one its sign test
/// gives at the current state (one pass: `newDiscreteStatesNeeded` false); no time events.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    with_component(c, m::NEW_DISCRETE_STATES, String::new, |comp| {
        let info = out(fmi2eventInfo, "fmi2eventInfo")?;
        let (outcome, update) = comp.core.new_discrete_states()?;
        comp.core.log.call(|| {
            format!(
                "  mode changed = {}, terminate = {}",
                update.mode_changed, update.terminate
            )
        });
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: fmi2Boolean::from(update.terminate),
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: fmi2False,
            nextEventTimeDefined: fmi2False,
            nextEventTime: 0.0,
        };
        Ok(outcome)
    })
}

/// `fmi2EnterContinuousTimeMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    with_component(c, m::ENTER_CONTINUOUS_TIME_MODE, String::new, |comp| {
        comp.enter_continuous_time_mode()
    })
}

/// `fmi2CompletedIntegratorStep`: raises the running maxima to the accepted state; never asks
/// for an event (every switch has an indicator), asks to terminate when the state has left the
/// model.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    with_component(
        c,
        m::COMPLETED_INTEGRATOR_STEP,
        || format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}"),
        |comp| {
            let enter = out(enterEventMode, "enterEventMode")?;
            let terminate = out(terminateSimulation, "terminateSimulation")?;
            let (outcome, stop) = comp.core.completed_integrator_step()?;
            *enter = fmi2False;
            *terminate = fmi2Boolean::from(stop);
            Ok(outcome)
        },
    )
}

/// `fmi2SetTime`: the time (s) of the states and inputs that follow.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    with_component(
        c,
        m::SET_TIME,
        || format!("time = {time}"),
        |comp| comp.core.set_time(time),
    )
}

/// `fmi2SetContinuousStates`: `nx` states in the order of `<Derivatives>`; Discard (nothing
/// taken) if one is not finite.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_component(
        c,
        m::SET_CONTINUOUS_STATES,
        || format!("nx = {nx}"),
        |comp| comp.core.set_continuous_states(slice(x, nx, "x")?),
    )
}

/// `fmi2GetDerivatives`: the right-hand side in the current mode.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_interface(
        true,
        c,
        m::GET_DERIVATIVES,
        || format!("nx = {nx}"),
        |comp| {
            comp.core
                .get_derivatives(slice_mut(derivatives, nx, "derivatives")?)
        },
    )
}

/// `fmi2GetEventIndicators`: `N + 4` indicators, each ≥ 0 while the mode holds.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    with_interface(
        true,
        c,
        m::GET_EVENT_INDICATORS,
        || format!("ni = {ni}"),
        |comp| {
            comp.core
                .get_event_indicators(slice_mut(eventIndicators, ni, "eventIndicators")?)
        },
    )
}

/// `fmi2GetContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_interface(
        true,
        c,
        m::GET_CONTINUOUS_STATES,
        || format!("nx = {nx}"),
        |comp| comp.core.get_continuous_states(slice_mut(x, nx, "x")?),
    )
}

/// `fmi2GetNominalsOfContinuousStates`: the states' scales, from the parameters as set.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_interface(
        true,
        c,
        m::GET_NOMINALS_OF_CONTINUOUS_STATES,
        || format!("nx = {nx}"),
        |comp| {
            comp.core
                .get_nominals(slice_mut(x_nominal, nx, "x_nominal")?)
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description;
    use crate::fmi::log::Logger;
    use std::ptr;

    fn component() -> Box<Component> {
        let log = Logger::with_sink(None, "t", false);
        let comp = Component::instantiate(Some("t"), 1, Some(&description::guid(6)), None, log);
        Box::new(comp.expect("instantiate"))
    }

    #[test]
    fn a_panic_becomes_fatal_and_only_freeing_remains() {
        let c = Box::into_raw(component()) as fmi2Component;
        unsafe {
            let st = with_component(c, m::RESET, String::new, |_| panic!("boom"));
            assert_eq!(st, fmi2Fatal);
            assert_eq!((*(c as *mut Component)).core.state, FmiState::Fatal);
            // everything but freeing is now refused, and the state stays Fatal
            assert_eq!(fmi2Reset(c), fmi2Error);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
            assert_eq!((*(c as *mut Component)).core.state, FmiState::Fatal);
            let mut s: fmi2FMUstate = ptr::null_mut();
            assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
            fmi2FreeInstance(c);
        }
    }
}
