//! The physics of the preloaded n-DoF S-structure (paper Section 3.1, fixed by MODEL.md).
//!
//! Nothing here knows about FMI or C. Symbols follow the paper: `y_l`, `theta`, `alpha`, `M0`,
//! `k`, `f`, `c0`, `k_gnd_l`, `k_gnd_r`, `T_r`, `M_r`; y points up, angles are positive
//! counter-clockwise, SI units throughout.
//!
//! One law, one room; each knows only the rooms listed before it:
//! - [`params`]: the parameters, MODEL.md's defaults and their validation;
//! - the laws, each with its force, potential, regimes, event indicators and stiffness bound:
//!   [`joint`] (Eq. 1, and its SIMD kernel), [`stops`] (end stops), [`loads`] (tip loads and
//!   the clamp's ground springs, Eq. 15), [`cable`] (the impactor, Eq. 14), [`contact`] (the
//!   body region, ISO/TS 15066 Annex A), [`robot`] (the robot at the clamp: drive, detection,
//!   the stop; issue 18);
//! - [`layout`] (the state vector), [`mode`] (the discrete mode and switching functions),
//!   [`energy`] (the energy budget);
//! - [`chain`]: the assembler — mass matrix, the laws put together into one right-hand side,
//!   its modes and guards;
//! - above the chain: [`maxima`] (the running maxima, an observer), [`rhs`] (the traits every
//!   integrator uses), [`stability`] (the RK4 stability limit and the default step),
//!   [`statics`], [`dense`] (the paper's dense formulation, a cross-check), [`outputs`].
//!
//! Every transcendental function (sin, cos, tan, acos, log1p, log10) comes from the `libm`
//! crate, a pure-Rust port of musl's libm, never from the platform's C library, and atan from
//! [`atan`]: glibc, MinGW's msvcrt and macOS's libm may round the last bit differently, and the
//! FMU must give the same bits on every platform it ships for (issue 9). Only IEEE-exact
//! operations (+, −, ×, ÷, sqrt) are left to the hardware.

pub mod atan;
pub(crate) mod banded;
pub mod cable;
pub mod chain;
pub mod contact;
pub mod dense;
pub mod energy;
pub mod exact;
pub mod jacobian;
pub mod joint;
pub mod layout;
pub mod loads;
pub mod maxima;
pub mod mode;
pub mod outputs;
pub mod params;
pub mod rhs;
pub mod robot;
pub mod scalar;
pub mod simd;
pub mod sincos;
pub mod stability;
pub mod statics;
pub mod stops;
pub(crate) mod tridiag;

pub use chain::Chain;
pub use energy::Energies;
pub use joint::JointLaw;
pub use loads::Loads;
pub use outputs::Outputs;
pub use params::{ParamError, Params};
