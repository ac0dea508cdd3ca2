//! # sstruct — a preloaded compliant link for collaborative robots
//!
//! The n-DoF preloaded "S-structure" of *Development of n-DoF preloaded structures for impact
//! mitigation in cobots* (Section 3.1), as exactly specified by MODEL.md, shipped as an FMI 2.0
//! Co-Simulation FMU and a C library.
//!
//! Layers, each knowing only those above it in this list:
//! - [`model`]: the physics — one module per law, the assembled right-hand side with its modes
//!   and event indicators ([`model::chain`], [`model::rhs`]), its Jacobians, the stability
//!   analysis, statics, outputs. No FMI, no C types.
//! - [`integrate`]: the integrators of that right-hand side (RK4, RK4 with located switches)
//!   and the [`integrate::Simulation`] that owns a beam's state and time.
//! - [`variables`]: the one table of variables (names, value references, units, descriptions).
//! - [`instance`]: a beam behind that table, read and written by variable.
//! - [`log_categories`]: the log categories both model descriptions declare and the FMI logger
//!   files its messages under.
//! - [`description`]: the generated `modelDescription.xml` and its GUID.
//! - [`variables3`]: the FMI 3.0 view of that table (one array variable per family, `N`
//!   structural).
//! - [`description3`]: the FMI 3.0 `modelDescription.xml` and its instantiation token.
//! - [`fmi`]: the version-neutral FMI core: the shape of a state machine and of every entry
//!   point, the instance session (experiment, step, variable reads, FMU state), the logger, the
//!   FMU-state format.
//! - [`fmi2`]: the FMI 2.0 Co-Simulation face: C types, exported `fmi2*` functions, states.
//! - [`fmi3`]: the FMI 3.0 Co-Simulation face: C types, exported `fmi3*` functions, states.
//! - [`capi`]: the native C API.
//! - [`package`]: the `.fmu` archive.

#![warn(missing_docs)]

pub mod capi;
pub mod description;
pub mod description3;
pub mod fmi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod integrate;
pub mod log_categories;
pub mod model;
pub mod package;
pub mod variables;
pub mod variables3;

pub use integrate::Simulation;
pub use model::{Loads, Params};
