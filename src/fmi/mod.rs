//! The version-neutral FMI core: what FMI 2.0 and FMI 3.0 share, so that each
//! version's face ([`crate::fmi2`], [`crate::fmi3`]) keeps only its C types, its exported
//! functions, its state table and what its standard changes.
//!
//! - [`machine`]: the shape of a state machine (states as mask bits, a [`machine::Function`] per
//!   exported function).
//! - [`session`]: the instance state both versions keep (beam, state, logger, experiment, last
//!   successful time) and its safe methods: experiment, initialisation, the communication step,
//!   reading a variable, the FMU state.
//! - [`exchange`]: Model Exchange on a session (states, derivatives, event indicators, the mode
//!   switched at events).
//! - [`entry`]: the shape of every exported function (tag, `catch_unwind`, state check, status
//!   and logged reason) and the pointer helpers.
//! - [`log`]: the copy of the importer's logger, message formatting and filtering by category
//!   (the categories themselves are [`crate::log_categories`]).
//! - [`state`]: FMU-state snapshots and their byte format.
//!
//! No global mutable state, no thread-locals: the library may be unloaded after every free
//! (FMPy does).

use std::os::raw::c_int;

pub mod entry;
pub mod exchange;
pub mod log;
pub mod machine;
pub mod session;
pub mod state;

/// A status as both FMI versions number it (`fmi2Status`, `fmi3Status`, an `int`).
pub type Status = c_int;
/// OK (`fmi2OK`, `fmi3OK`).
pub const OK: Status = 0;
/// Warning (`fmi2Warning`, `fmi3Warning`).
pub const WARNING: Status = 1;
/// Discard (`fmi2Discard`, `fmi3Discard`).
pub const DISCARD: Status = 2;
/// Error (`fmi2Error`, `fmi3Error`).
pub const ERROR: Status = 3;
/// Fatal (`fmi2Fatal`, `fmi3Fatal`).
pub const FATAL: Status = 4;
