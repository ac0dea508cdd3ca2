//! Every function of the official `fmi3Functions.h` (75), exported with its exact C signature
//! (checked against the header by `examples/c/fmi3_signatures.c`). Importers such as FMPy load
//! every one by name, whatever the capability flags say, so those this FMU does not offer
//! (Scheduled Execution, clocks, Co-Simulation's event mode, the other numeric types) are
//! exported too and answer with a logged error. Model Exchange runs on the core's
//! `fmi::exchange`, as FMI 2.0's does.
//!
//! Every function that takes an instance has the shape of FMI 2.0's
//! (the core's `guarded`, [`crate::fmi::entry`]): a NULL or foreign instance is refused, the body runs
//! inside `catch_unwind` (a panic becomes `fmi3Fatal`), the call is checked against the state
//! machine ([`super::machine`]), pointer arguments are checked for NULL, a safe method of
//! [`Component3`] runs and its `Result` becomes the status with the reason logged.

#![allow(non_snake_case, non_upper_case_globals)]
#![allow(clippy::missing_safety_doc)]
// one argument per C parameter of the official signatures
#![allow(clippy::too_many_arguments)]
// every function is written out (no macro), so that cbindgen sees it for the signature check

use super::component::Component3;
use super::machine::{self as m, Func, State};
use super::types::*;
use crate::fmi::entry::{
    deserialize_fmu_state, free_fmu_state, free_instance, get_fmu_state, guarded, instantiate,
    opt_str, out, serialize_fmu_state, serialized_fmu_state_size, set_debug_logging, set_fmu_state,
    shown, slice, slice_mut, step_args, unsupported, NO_OUTPUT_DERIVATIVES,
};
use crate::fmi::exchange::Role;
use crate::fmi::log::{Category, Logger, Sink};
use crate::fmi::machine::MachineState;
use crate::fmi::session::{CallResult, Outcome};
use crate::variables3::Type3;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// The shape of every FMI 3.0 entry point that takes an instance (see the module doc).
unsafe fn with_instance(
    c: fmi3Instance,
    f: Func,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Component3) -> CallResult,
) -> fmi3Status {
    guarded::<State>(c, f, args, body)
}

/// [`with_instance`] for a function of one interface only (`model_exchange` says which): on an
/// instance of the other it is refused with `fmi3Error` — the masks cannot tell, as
/// Instantiated, Initialization Mode, Terminated and Error are shared by both machines.
unsafe fn with_interface(
    model_exchange: bool,
    c: fmi3Instance,
    f: Func,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Component3) -> CallResult,
) -> fmi3Status {
    with_instance(c, f, args, |comp| {
        comp.core.require_interface(model_exchange, f.name)?;
        body(comp)
    })
}

/// `n` input Booleans at `p`, read as bytes (any non-zero byte is true; a C `bool` is one byte
/// on every FMI platform).
unsafe fn bools<'a>(p: *const fmi3Boolean, n: usize, what: &str) -> CallResult<&'a [u8]> {
    slice(p as *const u8, n, what)
}

/// A status argument written through `p` if it is not NULL (out-arguments of `fmi3DoStep`).
unsafe fn put<T>(p: *mut T, v: T) {
    if let Some(p) = p.as_mut() {
        *p = v;
    }
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers and set debug logging

/// `fmi3GetVersion`: `"3.0"`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVersion() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

/// `fmi3SetDebugLogging`: switches call logging and selects categories (all when none are
/// given); unknown categories give a warning and are ignored.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    with_instance(
        instance,
        m::SET_DEBUG_LOGGING,
        || format!("loggingOn = {loggingOn}, nCategories = {nCategories}"),
        |comp| set_debug_logging(&mut comp.core.log, loggingOn, categories, nCategories),
    )
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// Logs `msg` as an instantiation failure through the importer's callback and returns NULL.
unsafe fn refuse_instance(
    env: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    name: Option<&str>,
    msg: &str,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let sink = Sink::Fmi3 {
            environment: env,
            log_message: logMessage,
        };
        Logger::with_sink(Some(sink), name.unwrap_or("sstruct"), false).log(
            fmi3Error,
            Category::Error,
            msg,
        );
    }));
    ptr::null_mut()
}

/// `fmi3InstantiateModelExchange`: a new Model Exchange instance for the default `N` = 6, or
/// NULL with the reason logged; the checks of `fmi3InstantiateCoSimulation` (instance name,
/// token; the resource path is not needed and may be NULL).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    instantiate3(
        "fmi3InstantiateModelExchange",
        Sink::Fmi3 {
            environment: instanceEnvironment,
            log_message: logMessage,
        },
        [instanceName, instantiationToken, resourcePath],
        loggingOn,
        || format!("visible = {visible}, loggingOn = {loggingOn}"),
        0,
        true,
    )
}

/// The body of both instantiation functions: the call logged (with `args`, the function's own
/// arguments after the three strings `[instanceName, instantiationToken, resourcePath]`), then
/// [`Component3::instantiate`] for Model Exchange or Co-Simulation.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate3(
    function: &'static str,
    sink: Sink,
    [instance_name, token, path]: [fmi3String; 3],
    logging_on: fmi3Boolean,
    args: impl FnOnce() -> String,
    n_required_intermediate: usize,
    model_exchange: bool,
) -> fmi3Instance {
    instantiate(
        function,
        Some(sink),
        instance_name,
        logging_on,
        |name, log| {
            let token = opt_str(token);
            let path = opt_str(path);
            log.call(|| {
                format!(
                    "{function}(instanceName = {}, instantiationToken = {}, resourcePath = {}, {})",
                    shown(&name.map(str::to_string)),
                    shown(&token),
                    shown(&path),
                    args()
                )
            });
            Component3::instantiate(
                name,
                token.as_deref(),
                n_required_intermediate,
                model_exchange,
                log.clone(),
            )
        },
    )
}

/// `fmi3InstantiateScheduledExecution`: NULL (this FMU has no Scheduled Execution), with the reason
/// logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (instantiationToken, resourcePath, visible, loggingOn);
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    let name = catch_unwind(|| opt_str(instanceName)).ok().flatten();
    refuse_instance(
        instanceEnvironment,
        logMessage,
        name.as_deref(),
        "fmi3InstantiateScheduledExecution: this FMU implements Co-Simulation and Model \
         Exchange only (no <ScheduledExecution> in modelDescription.xml); use \
         fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange; no instance was created",
    )
}

/// `fmi3InstantiateCoSimulation`: a new instance for the default `N` = 6, or NULL with the
/// reason logged. The resource path is not needed (`N` is a structural parameter, not a
/// resource) and may be NULL; `eventModeUsed` and `earlyReturnAllowed` are accepted, and no
/// event or early return ever happens.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let _ = (requiredIntermediateVariables, intermediateUpdate);
    instantiate3(
        "fmi3InstantiateCoSimulation",
        Sink::Fmi3 {
            environment: instanceEnvironment,
            log_message: logMessage,
        },
        [instanceName, instantiationToken, resourcePath],
        loggingOn,
        || {
            format!(
                "visible = {visible}, loggingOn = {loggingOn}, eventModeUsed = {eventModeUsed}, \
                 earlyReturnAllowed = {earlyReturnAllowed}, nRequiredIntermediateVariables = \
                 {nRequiredIntermediateVariables}"
            )
        },
        nRequiredIntermediateVariables,
        false,
    )
}

/// `fmi3FreeInstance`: destroys the instance, in any state; NULL is ignored.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    free_instance::<State>(instance)
}

// ---------------------------------------------------------------------------------------------
// Enter and exit initialization mode, enter event mode, terminate and reset

/// `fmi3EnterInitializationMode`: stores tolerance, start and (optional) stop time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    with_instance(
        instance,
        m::ENTER_INITIALIZATION_MODE,
        || {
            format!(
                "toleranceDefined = {toleranceDefined}, tolerance = {tolerance}, startTime = \
                 {startTime}, stopTimeDefined = {stopTimeDefined}, stopTime = {stopTime}"
            )
        },
        |comp| {
            comp.enter_initialization_mode(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        },
    )
}

/// `fmi3ExitInitializationMode`: validates the parameters and computes the initial state;
/// the instance enters Step Mode (Co-Simulation) or Event Mode (Model Exchange).
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::EXIT_INITIALIZATION_MODE, String::new, |comp| {
        comp.exit_initialization_mode()
    })
}

/// `fmi3EnterEventMode`: Model Exchange, from Continuous-Time Mode (or again in Event Mode);
/// not offered to Co-Simulation (`hasEventMode = false`).
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::ENTER_EVENT_MODE, String::new, |comp| {
        in_model_exchange_modes(comp, "fmi3EnterEventMode", false)?;
        comp.enter_event_mode()
    })
}

/// `Err` unless a Model Exchange instance is in Event Mode (`event_only`) or in Event or
/// Continuous-Time Mode; on a Co-Simulation instance "not supported" (`hasEventMode = false`).
/// The masks of these functions, which Co-Simulation answers in every state, cannot tell.
fn in_model_exchange_modes(comp: &Component3, name: &str, event_only: bool) -> CallResult<()> {
    if !comp.core.is_model_exchange() {
        return unsupported("Co-Simulation has no Event Mode here (hasEventMode = false)")
            .map(|_| ());
    }
    let s = comp.core.state;
    let ok = s == State::EventMode || (!event_only && s == State::ContinuousTimeMode);
    if ok {
        return Ok(());
    }
    Err(format!(
        "{name} is not allowed in state {} (only in {})",
        s.name(),
        if event_only {
            "EventMode"
        } else {
            "EventMode and ContinuousTimeMode"
        }
    ))
}

/// `fmi3Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::TERMINATE, String::new, |comp| comp.terminate())
}

/// `fmi3Reset`: the instance becomes exactly as after instantiation (`N` = 6).
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::RESET, String::new, |comp| comp.reset())
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values

/// The shape of every getter `fmi3Get<Type>(instance, valueReferences, nValueReferences,
/// values, nValues)`: the arguments logged, both arrays checked for NULL, then `body` with the
/// value references and the `nValues` outputs.
unsafe fn get_values<T>(
    instance: fmi3Instance,
    name: &'static str,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut T,
    nValues: usize,
    body: impl FnOnce(&mut Component3, &[u32], &mut [T]) -> CallResult,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::GET, name),
        || format!("nValueReferences = {nValueReferences}, nValues = {nValues}"),
        |comp| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            let out = slice_mut(values, nValues, "values")?;
            body(comp, vrs, out)
        },
    )
}

/// The shape of every setter `fmi3Set<Type>(instance, valueReferences, nValueReferences,
/// values, nValues)`: as [`get_values`], with the `nValues` inputs.
unsafe fn set_values<T>(
    instance: fmi3Instance,
    name: &'static str,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const T,
    nValues: usize,
    body: impl FnOnce(&mut Component3, &[u32], &[T]) -> CallResult,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::SET, name),
        || format!("nValueReferences = {nValueReferences}, nValues = {nValues}"),
        |comp| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            let v = slice(values, nValues, "values")?;
            body(comp, vrs, v)
        },
    )
}

/// `fmi3GetFloat64`: scalars and arrays, `nValues` values in all.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetFloat64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, out| comp.get(vrs, Type3::Float64, nValues, |k, x| out[k] = x),
    )
}

/// `fmi3SetFloat64`: scalars and arrays, `nValues` values in all.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetFloat64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, v| comp.set(vrs, Type3::Float64, nValues, |k| v[k]),
    )
}

/// `fmi3GetInt32`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, out| {
            // an Int32 family holds whole numbers within i32 (the setter refuses others)
            comp.get(vrs, Type3::Int32, nValues, |k, x| out[k] = x as fmi3Int32)
        },
    )
}

/// `fmi3SetInt32`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, v| comp.set(vrs, Type3::Int32, nValues, |k| f64::from(v[k])),
    )
}

/// `fmi3GetUInt64`: the structural parameters `N` and `N_joints`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetUInt64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, out| {
            // N <= MAX_FMI3_LINKS, exact in f64
            comp.get(vrs, Type3::UInt64, nValues, |k, x| out[k] = x as fmi3UInt64)
        },
    )
}

/// `fmi3SetUInt64`: `N` (in Configuration Mode); `N_joints` only to `N − 1`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetUInt64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, v| {
            // beyond 2^53 the conversion rounds, but every such N is out of bounds either way
            comp.set(vrs, Type3::UInt64, nValues, |k| v[k] as f64)
        },
    )
}

/// `fmi3GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetBoolean",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, out| comp.get(vrs, Type3::Boolean, nValues, |k, x| out[k] = x != 0.0),
    )
}

/// `fmi3SetBoolean`: any non-zero byte is true.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetBoolean",
        valueReferences,
        nValueReferences,
        values as *const u8,
        nValues,
        |comp, vrs, v| {
            // read as bytes (see [`bools`])
            comp.set(vrs, Type3::Boolean, nValues, |k| {
                f64::from(u8::from(v[k] != 0))
            })
        },
    )
}

/// Refuses every value reference of an access of a type this FMU has no variable of; only
/// `nValueReferences = 0` succeeds.
fn no_variables_of(vrs: &[u32], ty: &str) -> CallResult {
    match vrs.first() {
        None => Ok(Outcome::Ok),
        Some(&vr) => match crate::variables3::by_vr(vr) {
            Some(v) => Err(format!(
                "variable {} (vr {vr}) is {}, not {ty} (this FMU has no {ty} variables)",
                v.name(),
                v.ty().name()
            )),
            None => Err(format!(
                "unknown value reference {vr} (this FMU has no {ty} variables)"
            )),
        },
    }
}

/// `fmi3GetFloat32`: this FMU has no Float32 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetFloat32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Float32"),
    )
}

/// `fmi3SetFloat32`: this FMU has no Float32 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetFloat32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Float32"),
    )
}

/// `fmi3GetInt8`: this FMU has no Int8 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetInt8",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Int8"),
    )
}

/// `fmi3SetInt8`: this FMU has no Int8 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetInt8",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Int8"),
    )
}

/// `fmi3GetUInt8`: this FMU has no UInt8 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetUInt8",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt8"),
    )
}

/// `fmi3SetUInt8`: this FMU has no UInt8 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetUInt8",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt8"),
    )
}

/// `fmi3GetInt16`: this FMU has no Int16 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetInt16",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Int16"),
    )
}

/// `fmi3SetInt16`: this FMU has no Int16 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetInt16",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "Int16"),
    )
}

/// `fmi3GetUInt16`: this FMU has no UInt16 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetUInt16",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt16"),
    )
}

/// `fmi3SetUInt16`: this FMU has no UInt16 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetUInt16",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt16"),
    )
}

/// `fmi3GetUInt32`: this FMU has no UInt32 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetUInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt32"),
    )
}

/// `fmi3SetUInt32`: this FMU has no UInt32 variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetUInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "UInt32"),
    )
}

/// `fmi3GetInt64`: the Enumeration `kinematics` (its item's value, 1-based).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetInt64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |comp, vrs, out| {
            comp.get(vrs, Type3::Enumeration, nValues, |k, x| {
                out[k] = x as fmi3Int64
            })
        },
    )
}

/// `fmi3SetInt64`: the Enumeration `kinematics` (an item's value, 1-based).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetInt64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        // an Int64 beyond 2^53 is no item either way; the setter refuses every non-item
        |comp, vrs, v| comp.set(vrs, Type3::Enumeration, nValues, |k| v[k] as f64),
    )
}

/// `fmi3GetString`: this FMU has no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    get_values(
        instance,
        "fmi3GetString",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "String"),
    )
}

/// `fmi3SetString`: this FMU has no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    set_values(
        instance,
        "fmi3SetString",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |_, vrs, _| no_variables_of(vrs, "String"),
    )
}

/// `fmi3GetBinary`: this FMU has no Binary variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::GET, "fmi3GetBinary"),
        || format!("nValueReferences = {nValueReferences}, nValues = {nValues}"),
        |_| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            slice_mut(valueSizes, nValues, "valueSizes")?;
            slice_mut(values, nValues, "values")?;
            no_variables_of(vrs, "Binary")
        },
    )
}

/// `fmi3SetBinary`: this FMU has no Binary variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::SET, "fmi3SetBinary"),
        || format!("nValueReferences = {nValueReferences}, nValues = {nValues}"),
        |_| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            slice(valueSizes, nValues, "valueSizes")?;
            slice(values, nValues, "values")?;
            no_variables_of(vrs, "Binary")
        },
    )
}

/// `fmi3GetClock`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::CLOCKS, "fmi3GetClock"),
        || format!("nValueReferences = {nValueReferences}"),
        |_| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            slice_mut(values, nValueReferences, "values")?;
            no_variables_of(vrs, "Clock")
        },
    )
}

/// `fmi3SetClock`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::CLOCKS, "fmi3SetClock"),
        || format!("nValueReferences = {nValueReferences}"),
        |_| {
            let vrs = slice(valueReferences, nValueReferences, "valueReferences")?;
            bools(values, nValueReferences, "values")?;
            no_variables_of(vrs, "Clock")
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Getting variable dependency information

/// `fmi3GetNumberOfVariableDependencies`: how many (element, known) pairs output
/// `valueReference` depends on for the configured `N` (see
/// [`crate::variables3::output_dependencies`]).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    with_instance(
        instance,
        m::GET_NUMBER_OF_VARIABLE_DEPENDENCIES,
        || format!("valueReference = {valueReference}"),
        |comp| {
            let n = out(nDependencies, "nDependencies")?;
            *n = comp.dependencies(valueReference)?.len();
            Ok(Outcome::Ok)
        },
    )
}

/// `fmi3GetVariableDependencies`: the dependencies of output `dependent`, per element, all of
/// kind `fmi3Dependent`; `nDependencies` must be what `fmi3GetNumberOfVariableDependencies`
/// gave.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    with_instance(
        instance,
        m::GET_VARIABLE_DEPENDENCIES,
        || format!("dependent = {dependent}, nDependencies = {nDependencies}"),
        |comp| {
            let deps = comp.dependencies(dependent)?;
            if deps.len() != nDependencies {
                return Err(format!(
                    "nDependencies = {nDependencies}, but vr {dependent} has {} dependencies \
                     (fmi3GetNumberOfVariableDependencies)",
                    deps.len()
                ));
            }
            let e_dep = slice_mut(
                elementIndicesOfDependent,
                nDependencies,
                "elementIndicesOfDependent",
            )?;
            let ind = slice_mut(independents, nDependencies, "independents")?;
            let e_ind = slice_mut(
                elementIndicesOfIndependents,
                nDependencies,
                "elementIndicesOfIndependents",
            )?;
            let kinds = slice_mut(dependencyKinds, nDependencies, "dependencyKinds")?;
            for (k, &(e, u, ue)) in deps.iter().enumerate() {
                e_dep[k] = e;
                ind[k] = u;
                e_ind[k] = ue;
                kinds[k] = fmi3Dependent;
            }
            Ok(Outcome::Ok)
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Getting and setting the internal FMU state

/// `fmi3GetFMUState`: a copy of the instance's state in `*FMUState` (a new one if NULL, else
/// the given one overwritten).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    get_fmu_state::<State>(instance, m::GET_FMU_STATE, FMUState)
}

/// `fmi3SetFMUState`: restores a state of this FMU taken at the same `N`, FMI state included.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    set_fmu_state::<State>(instance, m::SET_FMU_STATE, FMUState)
}

/// `fmi3FreeFMUState`: frees `*FMUState` and sets it to NULL (NULL is ignored).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    free_fmu_state::<State>(instance, m::FREE_FMU_STATE, FMUState)
}

/// `fmi3SerializedFMUStateSize`: the size (bytes) of the serialized state.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    serialized_fmu_state_size::<State>(instance, m::SERIALIZED_FMU_STATE_SIZE, FMUState, size)
}

/// `fmi3SerializeFMUState`: writes the state (the FMI 2.0 record format, with this FMU's
/// token) into `serializedState`, at least the size of `fmi3SerializedFMUStateSize`; the rest
/// is zeroed.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    serialize_fmu_state::<State>(
        instance,
        m::SERIALIZE_FMU_STATE,
        FMUState,
        serializedState,
        size,
        "fmi3SerializedFMUStateSize",
    )
}

/// `fmi3DeserializeFMUState`: rebuilds a state from bytes of `fmi3SerializeFMUState`, possibly
/// of another process; corrupt or foreign bytes, or a state of another `N` than the instance is
/// configured with, are refused with the reason.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    deserialize_fmu_state::<State>(
        instance,
        m::DESERIALIZE_FMU_STATE,
        serializedState,
        size,
        FMUState,
    )
}

// ---------------------------------------------------------------------------------------------
// Getting partial derivatives

/// `fmi3GetDirectionalDerivative`: `sensitivity = J seed` for unknowns that are state
/// derivatives (`der(p)`, `der(v)`, `der(y_m)`, …, whole variables: an array gives all its
/// elements) and knowns that are continuous states (`p`, `v`, `y_m`, …) or inputs; `nSeed`
/// and `nSensitivity` are the knowns' and the unknowns' element counts. Analytic, in the
/// current mode ([`crate::model::jacobian`]); outputs as unknowns are refused by name. Answered
/// for Model Exchange and (the same right-hand side) Co-Simulation instances.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    with_instance(
        instance,
        m::GET_DIRECTIONAL_DERIVATIVE,
        || {
            format!("nUnknowns = {nUnknowns}, nKnowns = {nKnowns}, nSeed = {nSeed}, nSensitivity = {nSensitivity}")
        },
        |comp| {
            let (u, k) = partial_roles(comp, unknowns, nUnknowns, knowns, nKnowns)?;
            check_len(nSeed, k.len(), "nSeed", "the knowns")?;
            check_len(nSensitivity, u.len(), "nSensitivity", "the unknowns")?;
            let seed = slice(seed, nSeed, "seed")?;
            let sens = slice_mut(sensitivity, nSensitivity, "sensitivity")?;
            comp.core.directional_derivative(&u, &k, seed, sens)
        },
    )
}

/// `fmi3GetAdjointDerivative`: `sensitivity = Jᵀ seed` with the unknowns and knowns of
/// [`fmi3GetDirectionalDerivative`]; `nSeed` and `nSensitivity` are the unknowns' and the
/// knowns' element counts. Analytic, O(N) ([`crate::model::jacobian::adjoint_derivative`]).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    with_instance(
        instance,
        m::GET_ADJOINT_DERIVATIVE,
        || {
            format!("nUnknowns = {nUnknowns}, nKnowns = {nKnowns}, nSeed = {nSeed}, nSensitivity = {nSensitivity}")
        },
        |comp| {
            let (u, k) = partial_roles(comp, unknowns, nUnknowns, knowns, nKnowns)?;
            check_len(nSeed, u.len(), "nSeed", "the unknowns")?;
            check_len(nSensitivity, k.len(), "nSensitivity", "the knowns")?;
            let seed = slice(seed, nSeed, "seed")?;
            let sens = slice_mut(sensitivity, nSensitivity, "sensitivity")?;
            comp.core.adjoint_derivative(&u, &k, seed, sens)
        },
    )
}

/// The roles of every element of the unknowns and of the knowns of a partial derivative.
unsafe fn partial_roles(
    comp: &Component3,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
) -> CallResult<(Vec<Role>, Vec<Role>)> {
    let u = comp.roles(slice(unknowns, n_unknowns, "unknowns")?, true)?;
    let k = comp.roles(slice(knowns, n_knowns, "knowns")?, false)?;
    Ok((u, k))
}

/// `Err` unless the array length `got` (named `what`) is `want`, the element count of `whose`.
fn check_len(got: usize, want: usize, what: &str, whose: &str) -> CallResult<()> {
    if got == want {
        Ok(())
    } else {
        Err(format!(
            "{what} = {got}, but {whose} have {want} elements (every element of an array \
             variable counts)"
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Entering and exiting the Configuration or Reconfiguration Mode

/// `fmi3EnterConfigurationMode`: from Instantiated, to set `N`; from Step Mode (Reconfiguration
/// Mode) refused, `N` being fixed.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::ENTER_CONFIGURATION_MODE, String::new, |comp| {
        comp.enter_configuration_mode()
    })
}

/// `fmi3ExitConfigurationMode`: back to Instantiated, with the arrays of the configured `N`.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::EXIT_CONFIGURATION_MODE, String::new, |comp| {
        comp.exit_configuration_mode()
    })
}

// ---------------------------------------------------------------------------------------------
// Clocks, discrete states: not offered

const NO_CLOCKS: &str = "this FMU has no clocks";

/// The body of every clock function: this FMU has no clocks.
unsafe fn no_clocks(
    instance: fmi3Instance,
    name: &'static str,
    nValueReferences: usize,
) -> fmi3Status {
    with_instance(
        instance,
        Func::named(m::CLOCKS, name),
        || format!("nValueReferences = {nValueReferences}"),
        |_| unsupported(NO_CLOCKS),
    )
}

/// `fmi3GetIntervalDecimal`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, intervals, qualifiers);
    no_clocks(instance, "fmi3GetIntervalDecimal", nValueReferences)
}

/// `fmi3GetIntervalFraction`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, counters, resolutions, qualifiers);
    no_clocks(instance, "fmi3GetIntervalFraction", nValueReferences)
}

/// `fmi3GetShiftDecimal`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, shifts);
    no_clocks(instance, "fmi3GetShiftDecimal", nValueReferences)
}

/// `fmi3GetShiftFraction`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, counters, resolutions);
    no_clocks(instance, "fmi3GetShiftFraction", nValueReferences)
}

/// `fmi3SetIntervalDecimal`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, intervals);
    no_clocks(instance, "fmi3SetIntervalDecimal", nValueReferences)
}

/// `fmi3SetIntervalFraction`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, counters, resolutions);
    no_clocks(instance, "fmi3SetIntervalFraction", nValueReferences)
}

/// `fmi3SetShiftDecimal`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, shifts);
    no_clocks(instance, "fmi3SetShiftDecimal", nValueReferences)
}

/// `fmi3SetShiftFraction`: this FMU has no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, counters, resolutions);
    no_clocks(instance, "fmi3SetShiftFraction", nValueReferences)
}

/// `fmi3EvaluateDiscreteStates`: not offered (`providesEvaluateDiscreteStates = false`).
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::EVALUATE_DISCRETE_STATES, String::new, |_| {
        unsupported("providesEvaluateDiscreteStates = false")
    })
}

/// `fmi3UpdateDiscreteStates` (Model Exchange, Event Mode): switches the mode of every
/// piecewise law to the one its sign test gives at the current state, in one pass
/// (`discreteStatesNeedUpdate` false); the states and nominals never jump, no time events.
/// Not offered to Co-Simulation (no Event Mode). Every out-argument is required.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    with_instance(instance, m::UPDATE_DISCRETE_STATES, String::new, |comp| {
        in_model_exchange_modes(comp, "fmi3UpdateDiscreteStates", true)?;
        let need = out(discreteStatesNeedUpdate, "discreteStatesNeedUpdate")?;
        let terminate = out(terminateSimulation, "terminateSimulation")?;
        let nominals = out(
            nominalsOfContinuousStatesChanged,
            "nominalsOfContinuousStatesChanged",
        )?;
        let values = out(
            valuesOfContinuousStatesChanged,
            "valuesOfContinuousStatesChanged",
        )?;
        let time_defined = out(nextEventTimeDefined, "nextEventTimeDefined")?;
        let time = out(nextEventTime, "nextEventTime")?;
        let (outcome, update) = comp.core.new_discrete_states()?;
        comp.core.log.call(|| {
            format!(
                "  mode changed = {}, terminate = {}",
                update.mode_changed, update.terminate
            )
        });
        *need = false;
        *terminate = update.terminate;
        *nominals = false;
        *values = false;
        *time_defined = false;
        *time = 0.0;
        Ok(outcome)
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange (FMI 3.0 §3.2): the importer integrates, the core's `fmi::exchange` answers

/// `fmi3EnterContinuousTimeMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::ENTER_CONTINUOUS_TIME_MODE,
        String::new,
        |comp| comp.enter_continuous_time_mode(),
    )
}

/// `fmi3CompletedIntegratorStep`: raises the running maxima to the accepted state; never asks
/// for an event (every switch has an indicator), asks to terminate when the state has left the
/// model.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::COMPLETED_INTEGRATOR_STEP,
        || format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}"),
        |comp| {
            let enter = out(enterEventMode, "enterEventMode")?;
            let terminate = out(terminateSimulation, "terminateSimulation")?;
            let (outcome, stop) = comp.core.completed_integrator_step()?;
            *enter = false;
            *terminate = stop;
            Ok(outcome)
        },
    )
}

/// `fmi3SetTime`: the time (s) of the states and inputs that follow.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::SET_TIME,
        || format!("time = {time}"),
        |comp| comp.core.set_time(time),
    )
}

/// `fmi3SetContinuousStates`: `2 (N + 1) + 12` states in the order of the
/// `<ContinuousStateDerivative>` elements (`p`, `v`, `y_m`, `v_m`, `E_diss`, `W_ext`, `y_H`,
/// `v_H_now`); Discard (nothing taken) if one is not finite.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::SET_CONTINUOUS_STATES,
        || format!("nContinuousStates = {nContinuousStates}"),
        |comp| {
            comp.core.set_continuous_states(slice(
                continuousStates,
                nContinuousStates,
                "continuousStates",
            )?)
        },
    )
}

/// `fmi3GetContinuousStateDerivatives`: the right-hand side in the current mode.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_CONTINUOUS_STATE_DERIVATIVES,
        || format!("nContinuousStates = {nContinuousStates}"),
        |comp| {
            comp.core
                .get_derivatives(slice_mut(derivatives, nContinuousStates, "derivatives")?)
        },
    )
}

/// `fmi3GetEventIndicators`: `N + 4` indicators (the variable `z`), each ≥ 0 while the mode
/// holds.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_EVENT_INDICATORS,
        || format!("nEventIndicators = {nEventIndicators}"),
        |comp| {
            comp.core.get_event_indicators(slice_mut(
                eventIndicators,
                nEventIndicators,
                "eventIndicators",
            )?)
        },
    )
}

/// `fmi3GetContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_CONTINUOUS_STATES,
        || format!("nContinuousStates = {nContinuousStates}"),
        |comp| {
            comp.core.get_continuous_states(slice_mut(
                continuousStates,
                nContinuousStates,
                "continuousStates",
            )?)
        },
    )
}

/// `fmi3GetNominalsOfContinuousStates`: the states' scales, from the parameters as set.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_NOMINALS_OF_CONTINUOUS_STATES,
        || format!("nContinuousStates = {nContinuousStates}"),
        |comp| {
            comp.core
                .get_nominals(slice_mut(nominals, nContinuousStates, "nominals")?)
        },
    )
}

/// `fmi3GetNumberOfEventIndicators`: `N + 4` for the configured `N`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_NUMBER_OF_EVENT_INDICATORS,
        String::new,
        |comp| {
            let count = out(nEventIndicators, "nEventIndicators")?;
            *count = crate::integrate::exchange::event_indicator_count(comp.core.n);
            Ok(Outcome::Ok)
        },
    )
}

/// `fmi3GetNumberOfContinuousStates`: `2 (N + 1) + 12` for the configured `N`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    with_interface(
        true,
        instance,
        m::GET_NUMBER_OF_CONTINUOUS_STATES,
        String::new,
        |comp| {
            let count = out(nContinuousStates, "nContinuousStates")?;
            *count = crate::integrate::exchange::continuous_state_count(comp.core.n);
            Ok(Outcome::Ok)
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation

/// `fmi3EnterStepMode`: only after Event Mode, which this FMU does not have
/// (`fmi3ExitInitializationMode` enters Step Mode directly).
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, m::ENTER_STEP_MODE, String::new, |_| {
        unsupported(
            "this FMU has no Event Mode (hasEventMode = false): fmi3ExitInitializationMode \
             enters Step Mode directly",
        )
    })
}

/// `fmi3GetOutputDerivatives`: not offered (`maxOutputDerivativeOrder = 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueReferences, orders, values);
    with_instance(
        instance,
        m::GET_OUTPUT_DERIVATIVES,
        || format!("nValueReferences = {nValueReferences}, nValues = {nValues}"),
        |_| unsupported(NO_OUTPUT_DERIVATIVES),
    )
}

/// `fmi3DoStep`: advances from `currentCommunicationPoint` by `communicationStepSize` (s).
/// `eventHandlingNeeded`, `terminateSimulation` and `earlyReturn` are always false (no events;
/// a step is never ended early on purpose); `lastSuccessfulTime` is `t + h` after a completed
/// step, the last good time after a Discard (a non-finite input, a diverging state), and the
/// FMU's unchanged time after an Error. Every out-argument is required (NULL is an error).
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    with_instance(
        instance,
        m::DO_STEP,
        || {
            step_args(
                currentCommunicationPoint,
                communicationStepSize,
                noSetFMUStatePriorToCurrentPoint,
            )
        },
        |comp| {
            // answered even when the step fails: nothing happened, the time did not move
            put(eventHandlingNeeded, false);
            put(terminateSimulation, false);
            put(earlyReturn, false);
            put(lastSuccessfulTime, comp.core.inst.time());
            out(eventHandlingNeeded, "eventHandlingNeeded")?;
            out(terminateSimulation, "terminateSimulation")?;
            out(earlyReturn, "earlyReturn")?;
            let last = out(lastSuccessfulTime, "lastSuccessfulTime")?;
            let (outcome, t) = comp.do_step(currentCommunicationPoint, communicationStepSize)?;
            *last = t;
            Ok(outcome)
        },
    )
}

/// `fmi3ActivateModelPartition`: Scheduled Execution only.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    with_instance(
        instance,
        m::ACTIVATE_MODEL_PARTITION,
        || format!("clockReference = {clockReference}, activationTime = {activationTime}"),
        |_| unsupported("Scheduled Execution only (no <ScheduledExecution>)"),
    )
}
