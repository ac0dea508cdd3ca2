//! The FMI 2.0 Co-Simulation face: the C types, the exported `fmi2*` functions, the FMI 2.0
//! state table and instance, over the version-neutral core [`crate::fmi`] (entry-point shape,
//! session, logger, FMU state).
//!
//! - [`types`]: the C types of the official headers.
//! - [`functions`]: the 34 exported functions, each of the same shape.
//! - [`machine`]: the states and, per function, where it may be called.
//! - [`component`]: one FMU instance (the core's session plus the GUID) and its safe methods.
//! - [`resource`]: `fmuResourceLocation` and the `resources/sstruct.cfg` file.

pub mod component;
pub mod functions;
pub mod machine;
pub mod resource;
pub mod types;
