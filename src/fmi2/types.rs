//! The C types of the official FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! spelled as there so that signatures can be compared line by line.
//!
//! Enumerations that the importer passes *in* (`fmi2Type`, `fmi2StatusKind`) and `fmi2Status`
//! are plain `c_int`s with named constants, not Rust enums: a C caller may pass any `int`, and
//! an out-of-range value in a Rust enum would be undefined behaviour.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_double, c_int, c_uint, c_void};

/// Opaque pointer to one FMU instance (`void*`).
pub type fmi2Component = *mut c_void;
/// Opaque pointer to the importer's environment, passed back to its callbacks (`void*`).
pub type fmi2ComponentEnvironment = *mut c_void;
/// Opaque pointer to a saved FMU state (`void*`).
pub type fmi2FMUstate = *mut c_void;
/// Value reference of a variable (`unsigned int`).
pub type fmi2ValueReference = c_uint;
/// Real number (`double`).
pub type fmi2Real = c_double;
/// Integer (`int`).
pub type fmi2Integer = c_int;
/// Boolean (`int`, [`fmi2True`] or [`fmi2False`]).
pub type fmi2Boolean = c_int;
/// Character (`char`).
pub type fmi2Char = c_char;
/// NUL-terminated string (`const char*`).
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized FMU state (`char`).
pub type fmi2Byte = c_char;

/// `fmi2Boolean` true.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2Boolean` false.
pub const fmi2False: fmi2Boolean = 0;

/// Status returned by every function (`enum fmi2Status`, an `int`).
pub type fmi2Status = c_int;
/// All well.
pub const fmi2OK: fmi2Status = 0;
/// Things are not quite right, but the computation can continue; see the log.
pub const fmi2Warning: fmi2Status = 1;
/// The step could not be done (a non-finite input or a diverging state); retry or roll back.
pub const fmi2Discard: fmi2Status = 2;
/// The call failed; the instance is in the Error state (only get, reset, set-FMU-state, free).
pub const fmi2Error: fmi2Status = 3;
/// The instance is irreparably corrupted (only free).
pub const fmi2Fatal: fmi2Status = 4;
/// An asynchronous step is running (never returned: steps are synchronous).
pub const fmi2Pending: fmi2Status = 5;

/// Interface type requested at instantiation (`enum fmi2Type`, an `int`).
pub type fmi2Type = c_int;
/// Model Exchange (not provided by this FMU).
pub const fmi2ModelExchange: fmi2Type = 0;
/// Co-Simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// Which status `fmi2Get*Status` asks for (`enum fmi2StatusKind`, an `int`).
pub type fmi2StatusKind = c_int;
/// Status of an asynchronous `fmi2DoStep` (Status).
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// Description of a pending asynchronous step (String).
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// Time of the last successful step after a Discard (Real).
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the FMU wants to end the simulation (Boolean).
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The importer's logger (`fmi2CallbackLogger`): a C-variadic function whose `message` is a
/// printf format for the trailing arguments.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
/// The importer's `calloc` (`fmi2CallbackAllocateMemory`); unused: this FMU allocates with Rust.
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
/// The importer's `free` (`fmi2CallbackFreeMemory`); unused.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// Called when an asynchronous step ends (`fmi2StepFinished`); unused: steps are synchronous.
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// The callbacks given to `fmi2Instantiate` (`fmi2CallbackFunctions`). The instance copies
/// this struct by value; the importer's pointer is never kept.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Logger; may be NULL, then nothing is logged.
    pub logger: fmi2CallbackLogger,
    /// Memory allocation (not used).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release (not used).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// End of an asynchronous step (not used).
    pub stepFinished: fmi2StepFinished,
    /// The importer's pointer, passed back unchanged to every callback.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// Value of `fmi2GetTypesPlatform`: the standard type definitions.
pub const fmi2TypesPlatform: &[u8] = b"default\0";
/// Value of `fmi2GetVersion`.
pub const fmi2Version: &[u8] = b"2.0\0";

/// `fmi2EventInfo` of `fmi2FunctionTypes.h`: what `fmi2NewDiscreteStates` reports.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct fmi2EventInfo {
    /// Whether another `fmi2NewDiscreteStates` is needed (event iteration).
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// Whether the simulation should stop.
    pub terminateSimulation: fmi2Boolean,
    /// Whether the nominals of the continuous states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// Whether the continuous states changed (then re-read them).
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// Whether `nextEventTime` is a time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event (s), if defined.
    pub nextEventTime: fmi2Real,
}
