//! Return codes of the C API and the failures they stand for.

use crate::instance::AccessError;
use crate::integrate::{InitError, StepError};
use std::os::raw::c_int;

/// Return code of every `int`-returning `sstruct_*` function: `SSTRUCT_OK` (0) on success, a
/// negative code otherwise; `sstruct_last_error` then gives a message naming the cause. The
/// functions return plain `int` so that C callers may compare with these constants directly.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(non_camel_case_types)] // the variants carry their C names: SSTRUCT_OK, SSTRUCT_ERR_…
pub enum SstructStatus {
    /// Success.
    SSTRUCT_OK = 0,
    /// A pointer argument (handle, name, output or array) is NULL. With a NULL handle there is
    /// nowhere to store a message; `sstruct_last_error(NULL)` returns a fixed one.
    SSTRUCT_ERR_NULL = -1,
    /// No variable, family or value reference of this name or number (or the name is not UTF-8).
    SSTRUCT_ERR_UNKNOWN_NAME = -2,
    /// The variable cannot be written now: an output, a calculated parameter, `N` (fixed by
    /// `sstruct_new`), `time`, or a parameter after `sstruct_initialize`.
    SSTRUCT_ERR_NOT_SETTABLE = -3,
    /// A value is out of its range: non-finite, a parameter outside its rule (e.g. `m <= 0`),
    /// a Boolean other than 0/1, or a step `dt` that is not finite and > 0.
    SSTRUCT_ERR_INVALID_VALUE = -4,
    /// The call needs an initialised model (`sstruct_step` before `sstruct_initialize`).
    SSTRUCT_ERR_NOT_INITIALIZED = -5,
    /// `sstruct_initialize` was already called successfully on this handle.
    SSTRUCT_ERR_ALREADY_INITIALIZED = -6,
    /// The parameters as set do not make a valid model (e.g. `h_int` above the RK4 stability
    /// limit), or its static equilibrium cannot be found, or a value read is not finite with
    /// the inputs as set (e.g. an energy under `T_r = 1e300`): it is refused, never published.
    SSTRUCT_ERR_INVALID_MODEL = -7,
    /// The integration diverged (non-finite state or an angle beyond pi/2); the state and time
    /// were restored to the start of the failed step, and the model can still be read.
    SSTRUCT_ERR_STEP_FAILED = -8,
    /// An array's length does not match the variable family (see `sstruct_array_len`).
    SSTRUCT_ERR_LENGTH = -9,
    /// An internal error (a Rust panic) was caught. The handle is then refused by every call
    /// except `sstruct_last_error`, `sstruct_reset` (which makes it usable again) and
    /// `sstruct_free`.
    SSTRUCT_ERR_PANIC = -10,
}

impl SstructStatus {
    /// The code as the C `int` the functions return.
    pub fn code(self) -> c_int {
        self as c_int
    }
}

/// A failed call: its code and the message `sstruct_last_error` will return.
#[derive(Clone, Debug, PartialEq)]
pub struct Fail {
    /// The return code.
    pub status: SstructStatus,
    /// Why, in words (without the function name, which the boundary prefixes).
    pub message: String,
}

impl Fail {
    /// A failure with `status` and `message`.
    pub fn new(status: SstructStatus, message: impl Into<String>) -> Fail {
        Fail {
            status,
            message: message.into(),
        }
    }

    /// A failure of reading (`reading = true`) or writing a variable. Reading can only fail on
    /// an unknown name or on a model the parameters as set cannot make; writing fails on the
    /// value itself.
    pub fn access(e: AccessError, reading: bool) -> Fail {
        use SstructStatus::*;
        let status = match &e {
            AccessError::Lookup(_) => SSTRUCT_ERR_UNKNOWN_NAME,
            AccessError::NotSettable { .. } => SSTRUCT_ERR_NOT_SETTABLE,
            AccessError::Init(_) | AccessError::NotFinite { .. } => SSTRUCT_ERR_INVALID_MODEL,
            AccessError::Invalid(_) if reading => SSTRUCT_ERR_INVALID_MODEL,
            AccessError::Invalid(_)
            | AccessError::NotBoolean { .. }
            | AccessError::NotAnItem { .. }
            | AccessError::WrongType { .. } => SSTRUCT_ERR_INVALID_VALUE,
        };
        Fail::new(status, e.to_string())
    }
}

/// The value `v` of variable `name` as published to the caller: a non-finite one (absurd
/// inputs make e.g. the energies `inf - inf`) is refused with `SSTRUCT_ERR_INVALID_MODEL`, as the
/// FMI layer refuses it, never written out.
pub fn published(name: &str, v: f64) -> Result<f64, Fail> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Fail::new(
            SstructStatus::SSTRUCT_ERR_INVALID_MODEL,
            format!(
                "{name} = {v} is not finite with the parameters and inputs as set; not published"
            ),
        ))
    }
}

impl From<InitError> for Fail {
    fn from(e: InitError) -> Fail {
        Fail::new(SstructStatus::SSTRUCT_ERR_INVALID_MODEL, e.to_string())
    }
}

impl From<StepError> for Fail {
    fn from(e: StepError) -> Fail {
        let status = match &e {
            StepError::Diverged { .. } => SstructStatus::SSTRUCT_ERR_STEP_FAILED,
            StepError::NonFiniteInput(..)
            | StepError::BadInterval { .. }
            | StepError::TooMuchWork { .. } => SstructStatus::SSTRUCT_ERR_INVALID_VALUE,
        };
        Fail::new(status, e.to_string())
    }
}
