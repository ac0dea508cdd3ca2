//! The physics of the preloaded n-DoF S-structure (paper Section 3.1, fixed by MODEL.md).
//!
//! Nothing here knows about FMI or C. Symbols follow the paper: `y_l`, `theta`, `alpha`, `M0`,
//! `k`, `f`, `c0`, `k_gnd_l`, `k_gnd_r`, `T_r`, `M_r`; y points up, angles are positive
//! counter-clockwise, SI units throughout.
//!
//! Every transcendental function (sin, cos, tan, acos, log1p, log10) comes from the `libm`
//! crate, a pure-Rust port of musl's libm, never from the platform's C library, and atan from
//! [`atan`]: glibc, MinGW's msvcrt and macOS's libm may round the last bit differently, and the
//! FMU must give the same bits on every platform it ships for (issue 9). Only IEEE-exact
//! operations (+, −, ×, ÷, sqrt) are left to the hardware.

pub mod atan;
pub mod chain;
pub mod dense;
pub mod joint;
pub mod outputs;
pub mod params;
pub mod simd;
pub mod statics;
pub(crate) mod tridiag;

pub use chain::{Chain, Energies, Loads};
pub use joint::JointLaw;
pub use outputs::Outputs;
pub use params::{ParamError, Params};
