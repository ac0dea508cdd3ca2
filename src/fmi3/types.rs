//! The C types of the official FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`),
//! spelled as there so that signatures can be compared line by line.
//!
//! As in FMI 2.0 ([`crate::fmi2::types`]), the enumerations (`fmi3Status`,
//! `fmi3DependencyKind`, `fmi3IntervalQualifier`) are plain `c_int`s with named constants: a C
//! caller may pass any `int`. `fmi3Boolean` is C `bool`; arrays of it that the importer passes
//! in are read as bytes (any non-zero byte is true), so a malformed byte is never a Rust `bool`.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

/// Opaque pointer to one FMU instance (`void*`).
pub type fmi3Instance = *mut c_void;
/// Opaque pointer to the importer's environment, passed back to its callbacks (`void*`).
pub type fmi3InstanceEnvironment = *mut c_void;
/// Opaque pointer to a saved FMU state (`void*`).
pub type fmi3FMUState = *mut c_void;
/// Value reference of a variable (`uint32_t`).
pub type fmi3ValueReference = u32;
/// 32-bit float (`float`).
pub type fmi3Float32 = f32;
/// 64-bit float (`double`).
pub type fmi3Float64 = f64;
/// `int8_t`.
pub type fmi3Int8 = i8;
/// `uint8_t`.
pub type fmi3UInt8 = u8;
/// `int16_t`.
pub type fmi3Int16 = i16;
/// `uint16_t`.
pub type fmi3UInt16 = u16;
/// `int32_t`.
pub type fmi3Int32 = i32;
/// `uint32_t`.
pub type fmi3UInt32 = u32;
/// `int64_t`.
pub type fmi3Int64 = i64;
/// `uint64_t`.
pub type fmi3UInt64 = u64;
/// `bool`.
pub type fmi3Boolean = bool;
/// A character (`char`).
pub type fmi3Char = c_char;
/// NUL-terminated string (`const char*`).
pub type fmi3String = *const fmi3Char;
/// A byte (`uint8_t`).
pub type fmi3Byte = u8;
/// Binary data (`const uint8_t*`).
pub type fmi3Binary = *const fmi3Byte;
/// A clock's activation (`bool`).
pub type fmi3Clock = bool;

/// Status returned by every function (`enum fmi3Status`, an `int`); the same numbers as FMI 2.0.
pub type fmi3Status = c_int;
/// All well.
pub const fmi3OK: fmi3Status = 0;
/// Things are not quite right, but the computation can continue; see the log.
pub const fmi3Warning: fmi3Status = 1;
/// The step could not be completed (a non-finite input or a diverging state).
pub const fmi3Discard: fmi3Status = 2;
/// The call failed; the instance is in the Error state.
pub const fmi3Error: fmi3Status = 3;
/// The instance is irreparably corrupted (only free).
pub const fmi3Fatal: fmi3Status = 4;

/// Kind of a variable dependency (`enum fmi3DependencyKind`, an `int`).
pub type fmi3DependencyKind = c_int;
/// The unknown does not depend on the known.
pub const fmi3Independent: fmi3DependencyKind = 0;
/// Constant factor.
pub const fmi3Constant: fmi3DependencyKind = 1;
/// Fixed factor.
pub const fmi3Fixed: fmi3DependencyKind = 2;
/// Tunable factor.
pub const fmi3Tunable: fmi3DependencyKind = 3;
/// Discrete factor.
pub const fmi3Discrete: fmi3DependencyKind = 4;
/// Any functional dependency (the default of `dependenciesKind`).
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// Qualifier of a clock interval (`enum fmi3IntervalQualifier`, an `int`; no clocks here).
pub type fmi3IntervalQualifier = c_int;
/// Interval not yet known.
pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = 0;
/// Interval unchanged.
pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = 1;
/// Interval changed.
pub const fmi3IntervalChanged: fmi3IntervalQualifier = 2;

/// The importer's logger (`fmi3LogMessageCallback`): environment, status, category, message.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;
/// `fmi3ClockUpdateCallback` (Scheduled Execution; never called).
pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;
/// `fmi3IntermediateUpdateCallback` (never called: no intermediate update).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;
/// `fmi3LockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// Value of `fmi3GetVersion`.
pub const fmi3Version: &[u8] = b"3.0\0";
