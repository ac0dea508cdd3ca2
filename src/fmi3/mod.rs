//! The FMI 3.0 Co-Simulation face: C types, the exported `fmi3*` functions, the instance state
//! machine. The version-neutral core [`crate::fmi`] gives it the logger ([`crate::fmi::log`]),
//! the FMU-state byte format ([`crate::fmi::state`]), the session with the experiment, step and
//! variable-read logic ([`crate::fmi::session`]) and the shape of every entry point
//! ([`crate::fmi::entry`]); only what FMI 3.0 changes lives here.
//!
//! - [`types`]: the C types of the official headers.
//! - [`functions`]: every `fmi3*` function of `fmi3Functions.h`, each of the same shape.
//! - [`machine`]: the states and, per function, where it may be called.
//! - [`component`]: one FMI 3.0 instance and its safe methods.

pub mod component;
pub mod functions;
pub mod machine;
pub mod types;
