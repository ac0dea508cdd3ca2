//! The FMI 2.0 Co-Simulation glue: C types, exported `fmi2*` functions, the instance state
//! machine, FMU-state serialisation.
//!
//! - [`types`]: the C types of the official headers.
//! - [`functions`]: the 34 exported functions, each of the same shape.
//! - [`machine`]: the states and, per function, where it may be called.
//! - [`component`]: one FMU instance and its safe methods.
//! - [`state`]: FMU state snapshots and their byte format.
//! - [`log`]: the logger copy, message formatting and filtering by category.
//! - [`resource`]: `fmuResourceLocation` and the `resources/sstruct.cfg` file.
//!
//! No global mutable state, no thread-locals: the library may be unloaded after every
//! `fmi2FreeInstance` (FMPy does).

pub mod component;
pub mod functions;
pub mod log;
pub mod machine;
pub mod resource;
pub mod state;
pub mod types;
