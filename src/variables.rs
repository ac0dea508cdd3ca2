//! The one table of variables: the single source of truth for the generated
//! `modelDescription.xml`, the value-reference dispatch of `fmi2Get/Set*`, the C API's by-name
//! access and the documentation.
//!
//! The table lists variable *families* ([`FAMILIES`]): a scalar, or one variable per link
//! (`theta[1]` … `theta[N]`) or per joint (`M0[1]` … `M0[N−1]`), indices 1-based with link 1 and
//! joint 1 at the clamp. For a structure size `N`, [`Table`] lays the families out in order and
//! gives every variable its value reference: its 0-based position in that order, one space shared
//! by all types. Nothing per variable is stored, so a table for 60 000 links costs nothing.

use crate::model::outputs::SMALL_ANGLE_VALIDITY;
use crate::model::params::{Kinematics, Params};
use std::fmt;

/// FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2Real` (C `double`).
    Real,
    /// `fmi2Integer` (C `int`).
    Integer,
    /// `fmi2Boolean` (C `int`, 0 or 1).
    Boolean,
    /// An Enumeration (issue 17: `kinematics`), read and written through `fmi2Get/SetInteger`
    /// (FMI 2.0) or `fmi3Get/SetInt64` (FMI 3.0) as the item's value, 1-based: `1` =
    /// `small_angle`, `2` = `exact` ([`crate::model::params::Kinematics::NAMES`]).
    Enumeration,
}

impl VarType {
    /// The FMI 2.0 accessor type: an Enumeration is read and written as an Integer.
    pub fn accessor(self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => t,
        }
    }
}

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// The independent variable, time.
    Independent,
    /// Set by the user before initialisation.
    Parameter,
    /// Computed from parameters during initialisation.
    CalculatedParameter,
    /// Set by the master every communication step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal to the FMU, readable only (FMI 2.0 `local`): the continuous states of Model
    /// Exchange and their derivatives.
    Local,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// Changes continuously in time.
    Continuous,
}

/// FMI 2.0 `initial` attribute; `None` where the standard forbids it (inputs, independent).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// Computed during initialisation.
    Calculated,
}

/// How many variables a family has for `N` links.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// One variable.
    Scalar,
    /// One per link, `[1]` … `[N]`.
    PerLink,
    /// One per joint, `[1]` … `[N − 1]`.
    PerJoint,
    /// One per node, `[0]` … `[N]` (node 0 is the clamped end, node N the tip).
    PerNode,
}

impl Shape {
    /// Number of variables for `n` links.
    pub fn count(self, n: usize) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::PerLink => n,
            Shape::PerJoint => n - 1,
            Shape::PerNode => n + 1,
        }
    }

    /// Index of the first variable: 0 for scalars and nodes, 1 for links and joints.
    pub fn first_index(self) -> usize {
        match self {
            Shape::Scalar | Shape::PerNode => 0,
            Shape::PerLink | Shape::PerJoint => 1,
        }
    }
}

/// Physical unit of a Real variable, with its FMI `BaseUnit` exponents and display unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Unit {
    /// Time, s.
    Second,
    /// Length, m.
    Metre,
    /// Velocity, m/s.
    MetrePerSecond,
    /// Acceleration, m/s2.
    MetrePerSecond2,
    /// Mass, kg.
    Kilogram,
    /// Rotational inertia, kg.m2.
    KilogramMetre2,
    /// Force, N.
    Newton,
    /// Torque, N.m.
    NewtonMetre,
    /// Angle, rad (displayed in deg).
    Radian,
    /// Angular velocity, rad/s (displayed in deg/s).
    RadianPerSecond,
    /// Inverse angle, 1/rad.
    PerRadian,
    /// Translational stiffness, N/m.
    NewtonPerMetre,
    /// Rotational stiffness, N.m/rad.
    NewtonMetrePerRadian,
    /// Translational damping, N.s/m.
    NewtonSecondPerMetre,
    /// Rotational damping, N.m.s/rad.
    NewtonMetreSecondPerRadian,
    /// Energy, J.
    Joule,
    /// Power, W.
    Watt,
    /// Dimensionless ratio, 1.
    One,
}

impl Unit {
    /// Every unit, in the order of `UnitDefinitions`.
    pub const ALL: [Unit; 18] = [
        Unit::Second,
        Unit::Metre,
        Unit::MetrePerSecond,
        Unit::MetrePerSecond2,
        Unit::Kilogram,
        Unit::KilogramMetre2,
        Unit::Newton,
        Unit::NewtonMetre,
        Unit::Radian,
        Unit::RadianPerSecond,
        Unit::PerRadian,
        Unit::NewtonPerMetre,
        Unit::NewtonMetrePerRadian,
        Unit::NewtonSecondPerMetre,
        Unit::NewtonMetreSecondPerRadian,
        Unit::Joule,
        Unit::Watt,
        Unit::One,
    ];

    /// The FMI unit name.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Second => "s",
            Unit::Metre => "m",
            Unit::MetrePerSecond => "m/s",
            Unit::MetrePerSecond2 => "m/s2",
            Unit::Kilogram => "kg",
            Unit::KilogramMetre2 => "kg.m2",
            Unit::Newton => "N",
            Unit::NewtonMetre => "N.m",
            Unit::Radian => "rad",
            Unit::RadianPerSecond => "rad/s",
            Unit::PerRadian => "1/rad",
            Unit::NewtonPerMetre => "N/m",
            Unit::NewtonMetrePerRadian => "N.m/rad",
            Unit::NewtonSecondPerMetre => "N.s/m",
            Unit::NewtonMetreSecondPerRadian => "N.m.s/rad",
            Unit::Joule => "J",
            Unit::Watt => "W",
            Unit::One => "1",
        }
    }

    /// SI base-unit exponents `(kg, m, s, rad)` of the FMI `BaseUnit` element.
    pub fn exponents(self) -> (i32, i32, i32, i32) {
        match self {
            Unit::Second => (0, 0, 1, 0),
            Unit::Metre => (0, 1, 0, 0),
            Unit::MetrePerSecond => (0, 1, -1, 0),
            Unit::MetrePerSecond2 => (0, 1, -2, 0),
            Unit::Kilogram => (1, 0, 0, 0),
            Unit::KilogramMetre2 => (1, 2, 0, 0),
            Unit::Newton => (1, 1, -2, 0),
            Unit::NewtonMetre | Unit::Joule => (1, 2, -2, 0),
            Unit::Radian => (0, 0, 0, 1),
            Unit::RadianPerSecond => (0, 0, -1, 1),
            Unit::PerRadian => (0, 0, 0, -1),
            Unit::NewtonPerMetre => (1, 0, -2, 0),
            Unit::NewtonMetrePerRadian => (1, 2, -2, -1),
            Unit::NewtonSecondPerMetre => (1, 0, -1, 0),
            Unit::NewtonMetreSecondPerRadian => (1, 2, -1, -1),
            Unit::Watt => (1, 2, -3, 0),
            Unit::One => (0, 0, 0, 0),
        }
    }

    /// Display unit `(name, factor)` with `display = factor × value`, if any.
    pub fn display(self) -> Option<(&'static str, f64)> {
        let deg = 180.0 / std::f64::consts::PI;
        match self {
            Unit::Radian => Some(("deg", deg)),
            Unit::RadianPerSecond => Some(("deg/s", deg)),
            Unit::Metre => Some(("mm", 1000.0)),
            _ => None,
        }
    }

    /// Name of the `TypeDefinitions` entry (`SimpleType`) for this unit, and its quantity.
    pub fn declared_type(self) -> (&'static str, &'static str) {
        match self {
            Unit::Second => ("Time", "Time"),
            Unit::Metre => ("Length", "Length"),
            Unit::MetrePerSecond => ("Velocity", "Velocity"),
            Unit::MetrePerSecond2 => ("Acceleration", "Acceleration"),
            Unit::Kilogram => ("Mass", "Mass"),
            Unit::KilogramMetre2 => ("Inertia", "MomentOfInertia"),
            Unit::Newton => ("Force", "Force"),
            Unit::NewtonMetre => ("Torque", "Torque"),
            Unit::Radian => ("Angle", "Angle"),
            Unit::RadianPerSecond => ("AngularVelocity", "AngularVelocity"),
            Unit::PerRadian => ("InverseAngle", "InverseAngle"),
            Unit::NewtonPerMetre => ("TranslationalStiffness", "TranslationalSpringConstant"),
            Unit::NewtonMetrePerRadian => ("RotationalStiffness", "RotationalSpringConstant"),
            Unit::NewtonSecondPerMetre => ("TranslationalDamping", "TranslationalDampingConstant"),
            Unit::NewtonMetreSecondPerRadian => ("RotationalDamping", "RotationalDampingConstant"),
            Unit::Joule => ("Energy", "Energy"),
            Unit::Watt => ("Power", "Power"),
            Unit::One => ("Ratio", "Ratio"),
        }
    }
}

/// Which quantity a family is. The accessors in [`crate::instance`] match on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // each variant is documented by its family's description in FAMILIES
pub enum Var {
    Time,
    N,
    ThetaValidity,
    L,
    M,
    J,
    C0,
    G,
    KGndL,
    KGndR,
    K,
    M0,
    F,
    HInt,
    InitStatic,
    LocateEvents,
    Impactor,
    MD,
    KD,
    CD,
    DropHeight,
    LD,
    Contact,
    MH,
    KH,
    VH,
    DH,
    AlphaStop,
    KStop,
    YLStart,
    Theta1Start,
    AlphaStart,
    HStable,
    TYieldDown,
    TYieldUp,
    TR,
    MR,
    YBase,
    ThetaBase,
    YL,
    Theta,
    Alpha,
    Y,
    YExact,
    MJoint,
    YTip,
    VTip,
    ATip,
    ThetaTip,
    OmegaTip,
    FD,
    ECable,
    YM,
    VM,
    EpsN,
    EpsRel,
    EKin,
    EPot,
    EDiss,
    WExt,
    EJoint,
    EGround,
    EGrav,
    EImpactor,
    EBalance,
    FBase,
    MBase,
    FC,
    YH,
    VHNow,
    EContact,
    FCMax,
    ThetaMax,
    AlphaMax,
    P,
    V,
    DerP,
    DerV,
    DerYM,
    DerVM,
    DerEDiss,
    DerWExt,
    DerYH,
    DerVHNow,
    Robot,
    MRobot,
    VR,
    OmegaR,
    FRMax,
    FDetect,
    AlphaDetect,
    TReact,
    ABrake,
    Clamped,
    YR,
    VRNow,
    WDrive,
    VCmd,
    TSinceDetect,
    TClock,
    FDrive,
    Detected,
    TDetect,
    Stopped,
    DR,
    FCEnd,
    DerYR,
    DerVRNow,
    DerWDrive,
    DerVCmd,
    DerTSinceDetect,
    DerTClock,
    Kinematics,
    X,
    XTip,
    ThetaLimit,
}

/// One family of variables: everything the model description says about them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Family {
    /// Which quantity.
    pub var: Var,
    /// Base name; indexed families are named `name[i]`, and a derivative `der(x)` of an
    /// indexed family `der(x[i])`.
    pub name: &'static str,
    /// Scalar, per link or per joint.
    pub shape: Shape,
    /// FMI type.
    pub ty: VarType,
    /// FMI causality.
    pub causality: Causality,
    /// FMI variability.
    pub variability: Variability,
    /// FMI initial attribute, if the standard allows one.
    pub initial: Option<Initial>,
    /// Unit of a Real variable.
    pub unit: Option<Unit>,
    /// Description; `{i}` stands for the index of an indexed variable. States every sign
    /// convention that applies.
    pub description: &'static str,
    /// Direct feedthrough: the inputs whose values set at a communication point this output (or
    /// state derivative) depends on directly, not only through the state (ModelStructure
    /// `dependencies`, with the states of [`state_dependencies`]); empty for a function of the
    /// state alone.
    pub feedthrough: &'static [Var],
}

impl Family {
    /// Whether the FMI `start` attribute is written (initial exact, inputs, constants).
    pub fn has_start(&self) -> bool {
        matches!(self.initial, Some(Initial::Exact))
            || matches!(self.causality, Causality::Input)
            || matches!(self.variability, Variability::Constant)
    }
}

macro_rules! family {
    ($var:ident, $name:literal, $shape:ident, $ty:ident, $caus:ident, $vari:ident, $init:expr, $unit:expr, $desc:literal) => {
        family!($var, $name, $shape, $ty, $caus, $vari, $init, $unit, $desc, &[])
    };
    ($var:ident, $name:literal, $shape:ident, $ty:ident, $caus:ident, $vari:ident, $init:expr, $unit:expr, $desc:literal, feedthrough($($input:ident),+)) => {
        family!($var, $name, $shape, $ty, $caus, $vari, $init, $unit, $desc, &[$(Var::$input),+])
    };
    ($var:ident, $name:literal, $shape:ident, $ty:ident, $caus:ident, $vari:ident, $init:expr, $unit:expr, $desc:literal, $feed:expr) => {
        Family {
            var: Var::$var,
            name: $name,
            shape: Shape::$shape,
            ty: VarType::$ty,
            causality: Causality::$caus,
            variability: Variability::$vari,
            initial: $init,
            unit: $unit,
            description: $desc,
            feedthrough: $feed,
        }
    };
}

const EX: Option<Initial> = Some(Initial::Exact);
const CALC: Option<Initial> = Some(Initial::Calculated);

/// The table. Order fixes the value references; append new families at the end of their group
/// only when a new FMU version is acceptable (the GUID changes with the table anyway).
pub static FAMILIES: &[Family] = &[
    family!(Time, "time", Scalar, Real, Independent, Continuous, None, Some(Unit::Second),
        "Simulation time"),
    // A constant must be an output or a local in FMI 2.0 (a constant parameter is illegal);
    // as an output it is visible to every importer.
    family!(N, "N", Scalar, Integer, Output, Constant, EX, None,
        "Number of links N of the beam (N - 1 preloaded joints); fixed when the FMU is packaged"),
    // ---- parameters (fixed, set before initialisation) ----
    family!(L, "l", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Metre),
        "Length l of every link (Table 1)"),
    family!(M, "m", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Kilogram),
        "Mass m of every link (Table 1)"),
    family!(J, "J", Scalar, Real, Parameter, Fixed, EX, Some(Unit::KilogramMetre2),
        "Rotational inertia J of every link about its barycenter (Table 1)"),
    family!(C0, "c0", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonMetreSecondPerRadian),
        "Viscous damping c0 of every joint, torque -c0*der(alpha) (Table 1)"),
    family!(G, "g", Scalar, Real, Parameter, Fixed, EX, Some(Unit::MetrePerSecond2),
        "Gravity g acting in -y on every barycenter (bending plane vertical); 0 switches it off"),
    family!(KGndL, "k_gnd_l", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonPerMetre),
        "Ground spring on the left-end height y_l (Eq. 15)"),
    family!(KGndR, "k_gnd_r", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonMetrePerRadian),
        "Ground spring on the first link's angle theta[1] (Eq. 15)"),
    family!(K, "k", PerJoint, Real, Parameter, Fixed, EX, Some(Unit::NewtonMetrePerRadian),
        "Linear stiffness k of joint {i} past its preload (Eq. 1; joint 1 at the clamp)"),
    family!(M0, "M0", PerJoint, Real, Parameter, Fixed, EX, Some(Unit::NewtonMetre),
        "Preload torque M0 of joint {i}: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)"),
    family!(F, "f", PerJoint, Real, Parameter, Fixed, EX, Some(Unit::PerRadian),
        "Approximation factor f of joint {i}'s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad"),
    family!(HInt, "h_int", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Second),
        "Largest RK4 substep; a communication step is split into ceil(H/h_int) equal substeps. Refused above the stability limit h_stable"),
    family!(InitStatic, "init_static", Scalar, Boolean, Parameter, Fixed, EX, None,
        "Start at the static equilibrium under gravity and the start values of T_r, M_r (true), or at the start coordinates *_start at rest (false)"),
    family!(Impactor, "impactor", Scalar, Boolean, Parameter, Fixed, EX, None,
        "Switch on the built-in impactor: drop mass m_d released from rest at t = 0 on a pull-only cable (k_d, c_d) hanging from the tip; its force F_d adds to T_r"),
    family!(MD, "m_d", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Kilogram),
        "Impactor drop mass m_d (Table 1)"),
    family!(KD, "k_d", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonPerMetre),
        "Impactor cable stiffness k_d (Table 1)"),
    family!(CD, "c_d", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonSecondPerMetre),
        "Impactor cable damping c_d (Table 1); F_d = max(0, k_d e + c_d der(e)) while the elongation e > 0"),
    family!(DropHeight, "drop_height", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Metre),
        "Slack of the impactor cable at release: the mass falls this far before the cable goes taut (default g 0.225^2/2: taut at t = 0.225 s)"),
    family!(LD, "L_d", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Metre),
        "Rest length of the impactor cable; places the drop mass (y_m), does not change the dynamics"),
    family!(YLStart, "y_l_start", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Metre),
        "Start height of the left end y_l, used when init_static = false"),
    family!(Theta1Start, "theta_1_start", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Radian),
        "Start angle of link 1 (counter-clockwise positive), used when init_static = false"),
    family!(AlphaStart, "alpha_start", PerJoint, Real, Parameter, Fixed, EX, Some(Unit::Radian),
        "Start angle of joint {i} (counter-clockwise positive), used when init_static = false"),
    family!(HStable, "h_stable", Scalar, Real, CalculatedParameter, Fixed, CALC, Some(Unit::Second),
        "RK4 stability limit of the stiffest mode (joints at alpha = 0, stiffness 2 M0 f/pi + k); h_int must not exceed it"),
    family!(TYieldDown, "T_yield_down", PerJoint, Real, CalculatedParameter, Fixed, CALC, Some(Unit::Newton),
        "Downward tip load T_r > 0 at which joint {i} reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)"),
    family!(TYieldUp, "T_yield_up", PerJoint, Real, CalculatedParameter, Fixed, CALC, Some(Unit::Newton),
        "Upward tip load (T_r < 0) at which joint {i} reaches its preload (gravity included, M_r = 0)"),
    // ---- inputs ----
    family!(TR, "T_r", Scalar, Real, Input, Continuous, None, Some(Unit::Newton),
        "External force at the tip; positive pushes the tip DOWN (-y), potential +T_r*y_tip (paper Eq. 4); held over each step"),
    family!(MR, "M_r", Scalar, Real, Input, Continuous, None, Some(Unit::NewtonMetre),
        "External torque at the tip; positive turns the last link CLOCKWISE, potential +M_r*theta_tip (paper Eq. 4); held over each step"),
    // ---- outputs ----
    family!(YL, "y_l", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the left (grounded) end, +y up"),
    family!(Theta, "theta", PerLink, Real, Output, Continuous, CALC, Some(Unit::Radian),
        "Absolute angle of link {i}, counter-clockwise positive (Eq. 9)"),
    family!(Alpha, "alpha", PerJoint, Real, Output, Continuous, CALC, Some(Unit::Radian),
        "Angle of joint {i}, theta[i+1] - theta[i], counter-clockwise positive"),
    family!(Y, "y", PerLink, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the barycenter of link {i} (small-angle kinematics, Eq. 6), +y up"),
    family!(YExact, "y_exact", PerLink, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the barycenter of link {i} with exact trigonometry (Section 3.2), +y up"),
    family!(MJoint, "M", PerJoint, Real, Output, Continuous, CALC, Some(Unit::NewtonMetre),
        "Elastic torque of joint {i}, M(alpha) of Eq. 1 (damping excluded), same sign as alpha"),
    family!(YTip, "y_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the free tip P_N+1, +y up"),
    family!(VTip, "v_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Vertical velocity of the tip, +y up"),
    family!(ATip, "a_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Vertical acceleration of the tip under the current inputs, +y up (direct feedthrough of T_r, M_r, y_base, theta_base)", feedthrough(TR, MR, YBase, ThetaBase)),
    family!(ThetaTip, "theta_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::Radian),
        "Angle of the last link at the tip, counter-clockwise positive"),
    family!(OmegaTip, "omega_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::RadianPerSecond),
        "Angular velocity of the last link, counter-clockwise positive"),
    family!(FD, "F_d", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Impactor cable force (>= 0), pulling the tip down; 0 while slack or without the impactor"),
    family!(ECable, "e_d", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Impactor cable elongation y_tip - y_m - L_d; the cable is slack while e_d <= 0"),
    family!(YM, "y_m", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the impactor's drop mass, +y up (constant without the impactor)"),
    family!(VM, "v_m", Scalar, Real, Output, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Vertical velocity of the drop mass, +y up"),
    family!(EpsN, "eps_n", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Small-angle error of the last barycenter's height, eps_n (Section 3.2)"),
    family!(EpsRel, "eps_rel", Scalar, Real, Output, Continuous, CALC, Some(Unit::One),
        "Relative small-angle error eps_n,rel of the last barycenter (Section 3.2; the paper reports about 1.5 % at most)"),
    family!(EKin, "E_kin", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Kinetic energy of the links (and of the drop mass with the impactor, of the body region with contact)"),
    family!(EPot, "E_pot", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Potential energy: joints + ground springs + gravity + impactor + contact spring (E_joint + E_ground + E_grav + E_imp + the spring part of E_contact)", feedthrough(YBase, ThetaBase)),
    family!(EDiss, "E_diss", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Energy dissipated so far by the joint and cable damping"),
    family!(WExt, "W_ext", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Work done on the beam so far by the inputs T_r and M_r"),
    family!(EJoint, "E_joint", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Elastic energy stored in the preloaded joints and their end stops"),
    family!(EGround, "E_ground", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Elastic energy stored in the two ground springs, stretched from the base's anchor (y_base, theta_base)", feedthrough(YBase, ThetaBase)),
    family!(EGrav, "E_grav", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Gravitational energy of the links, m g sum(y), zero at y = 0"),
    family!(EImpactor, "E_imp", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Impactor energy: cable elastic energy plus the drop mass's gravitational energy"),
    family!(EBalance, "E_balance", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Energy balance E_kin + E_pot + E_diss - W_ext (with the robot also + the energy its brakes took - W_drive): constant in time up to integration error while the inputs are held; a jump of y_base or theta_base changes it by the work the robot does moving the anchor", feedthrough(YBase, ThetaBase)),

    // ---- issue 11 (appended, so every earlier value reference stays as it was): the moving
    // base, the human body region at the tip, the joint end stops ----
    family!(YBase, "y_base", Scalar, Real, Input, Continuous, None, Some(Unit::Metre),
        "Height of the robot carrying the clamp, +y up: the ground spring k_gnd_l acts on y_l - y_base; held over each step"),
    family!(ThetaBase, "theta_base", Scalar, Real, Input, Continuous, None, Some(Unit::Radian),
        "Angle of the robot carrying the clamp, counter-clockwise positive: the ground spring k_gnd_r acts on theta[1] - theta_base; held over each step"),
    family!(Contact, "contact", Scalar, Boolean, Parameter, Fixed, EX, None,
        "Switch on the human body region at the tip (ISO/TS 15066 Annex A two-body model): a mass m_H starting d_H above the tip at speed v_H downward, on a compression-only spring K_H; its force F_c pushes the tip down (adds to T_r). No gravity on the body"),
    family!(MH, "m_H", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Kilogram),
        "Effective mass m_H of the body region (ISO/TS 15066 Table A.3; default: hands and fingers, 0.6 kg)"),
    family!(KH, "K_H", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonPerMetre),
        "Contact stiffness K_H of the body region (ISO/TS 15066 Table A.3; default: hands and fingers, 75 N/mm)"),
    family!(VH, "v_H", Scalar, Real, Parameter, Fixed, EX, Some(Unit::MetrePerSecond),
        "Approach speed v_H > 0 of the body region toward the tip (it starts moving in -y at v_H)"),
    family!(DH, "d_H", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Metre),
        "Initial gap d_H >= 0 between the tip and the body region: y_H(0) = y_tip(0) + d_H"),
    family!(AlphaStop, "alpha_stop", PerJoint, Real, Parameter, Fixed, EX, Some(Unit::Radian),
        "End stop of joint {i}: beyond |alpha| > alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop"),
    family!(KStop, "k_stop", Scalar, Real, Parameter, Fixed, EX, Some(Unit::NewtonMetrePerRadian),
        "Stiffness k_stop of every joint end stop (acts only on joints with alpha_stop > 0)"),
    family!(FBase, "F_base", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Force the link puts on the robot through the clamp, positive pushes the robot DOWN (like T_r): -k_gnd_l (y_l - y_base); at rest N m g + T_r", feedthrough(YBase)),
    family!(MBase, "M_base", Scalar, Real, Output, Continuous, CALC, Some(Unit::NewtonMetre),
        "Torque the link puts on the robot through the clamp, positive CLOCKWISE (like M_r): -k_gnd_r (theta[1] - theta_base); at rest the bending moment at the clamp, T_r N l + m g l N^2/2 + M_r", feedthrough(ThetaBase)),
    family!(FC, "F_c", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Contact force of the body region (>= 0), K_H max(y_tip - y_H, 0), pushing the tip down; 0 without contact"),
    family!(YH, "y_H", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Height of the body region, +y up; in contact while y_H < y_tip"),
    family!(VHNow, "v_H_now", Scalar, Real, Output, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Velocity of the body region, +y up (starts at -v_H; 0 without contact)"),
    family!(EContact, "E_contact", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Contact energy: spring energy K_H max(y_tip - y_H, 0)^2/2 (in E_pot) plus the body's kinetic energy m_H v_H_now^2/2 (in E_kin)"),
    family!(FCMax, "F_c_max", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Running maximum of F_c since the start, over every RK4 substep"),
    family!(ThetaMax, "theta_max", Scalar, Real, Output, Continuous, CALC, Some(Unit::Radian),
        "Running maximum of |theta[k]| over the links since the start, over every RK4 substep. Compare with theta_valid"),
    family!(AlphaMax, "alpha_max", Scalar, Real, Output, Continuous, CALC, Some(Unit::Radian),
        "Running maximum of |alpha[i]| over the joints since the start, over every RK4 substep"),
    family!(ThetaValidity, "theta_valid", Scalar, Real, Output, Constant, EX, Some(Unit::Radian),
        "Validity bound of the small-angle model: a result whose theta_max exceeds it is outside the model (at 0.4 rad the small-angle height error of a link is 2.7 %)"),
    // ---- issue 12 (appended, so every earlier value reference stays as it was) ----
    family!(LocateEvents, "locate_events", Scalar, Boolean, Parameter, Fixed, EX, None,
        "Locate the switches of the piecewise laws (the impactor cable: slack/taut at e_d = 0, force clipped at k_d e_d + c_d der(e_d) = 0; the body region's contact at y_tip = y_H; the end stops at |alpha| = alpha_stop) inside the RK4 substeps to near machine precision and integrate each smooth piece on its own: fourth order through the switches instead of first (true), or the paper's plain RK4 across them (false)"),
    // ---- issue 16: Model Exchange (appended, so every earlier value reference stays as it
    // was). The continuous states in the order of fmi2GetContinuousStates: p[0..N], v[0..N],
    // then the outputs y_m, v_m, E_diss, W_ext, y_H, v_H_now (an output may be a state) ----
    family!(P, "p", PerNode, Real, Local, Continuous, CALC, Some(Unit::Metre),
        "Height of node {i} (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state"),
    family!(V, "v", PerNode, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Vertical velocity of node {i} (node 0 the clamped end, node N the tip), +y up; a continuous state"),
    family!(DerP, "der(p)", PerNode, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Derivative of the height of node {i}, der(p[{i}]) = v[{i}]"),
    family!(DerV, "der(v)", PerNode, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Vertical acceleration of node {i} under the current inputs (the inverse mass matrix couples every node)", feedthrough(TR, MR, YBase, ThetaBase)),
    family!(DerYM, "der(y_m)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Derivative of the drop mass's height, v_m"),
    family!(DerVM, "der(v_m)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Acceleration of the drop mass (gravity and the cable force; 0 without the impactor)"),
    family!(DerEDiss, "der(E_diss)", Scalar, Real, Local, Continuous, CALC, Some(Unit::Watt),
        "Power dissipated by the joint and cable damping"),
    family!(DerWExt, "der(W_ext)", Scalar, Real, Local, Continuous, CALC, Some(Unit::Watt),
        "Power of the inputs T_r and M_r on the beam", feedthrough(TR, MR)),
    family!(DerYH, "der(y_H)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Derivative of the body region's height, v_H_now"),
    family!(DerVHNow, "der(v_H_now)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Acceleration of the body region, -F_c/m_H (0 without contact)"),
    // ---- issue 18: the robot at the clamp and the clamped body region (appended, so every
    // earlier value reference stays as it was). The robot's six continuous states follow
    // v_H_now in the order of fmi2GetContinuousStates ----
    family!(Robot, "robot", Scalar, Boolean, Parameter, Fixed, EX, None,
        "Switch on the robot at the clamp: a mass m_R moving along y that carries the ground springs' anchor (y_R + y_base), driven toward the body at v_R by a velocity servo, with collision detection (F_detect, alpha_detect), a reaction time t_react and a controlled stop at a_brake, after which its brakes hold it"),
    family!(MRobot, "m_R", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Kilogram),
        "Effective mass m_R > 0 of the robot at the clamp, moving along y (ISO/TS 15066: M/2 + m_L, half the moving arm's mass plus the payload)"),
    family!(VR, "v_R", Scalar, Real, Parameter, Fixed, EX, Some(Unit::MetrePerSecond),
        "Commanded speed v_R >= 0 of the robot toward the body region (+y); at t = 0 the robot and the link move together at v_R"),
    family!(OmegaR, "omega_R", Scalar, Real, Parameter, Fixed, EX, Some(Unit::RadianPerSecond),
        "Bandwidth omega_R >= 0 of the robot's velocity servo: F_drive = F_hold + clip(m_R omega_R (v_cmd - v_R_now), +-F_R_max); 0 = a free mass (no stop possible)"),
    family!(FRMax, "F_R_max", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Newton),
        "Force limit F_R_max > 0 of the robot's drive at the clamp"),
    family!(FDetect, "F_detect", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Newton),
        "Force detection: a contact is detected when |F_base - F_base(0)| exceeds F_detect (the robot's joint-torque observer); 0 = off"),
    family!(AlphaDetect, "alpha_detect", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Radian),
        "Yield detection: a contact is detected when any joint turns more than alpha_detect from its angle at t = 0 (a yield switch); 0 = off"),
    family!(TReact, "t_react", Scalar, Real, Parameter, Fixed, EX, Some(Unit::Second),
        "Reaction time t_react >= 0 from detection to the start of the stop"),
    family!(ABrake, "a_brake", Scalar, Real, Parameter, Fixed, EX, Some(Unit::MetrePerSecond2),
        "Deceleration a_brake > 0 of the controlled stop (IEC 60204-1 category 1/2): v_cmd ramps from v_R to 0, then the brakes hold the robot"),
    family!(Clamped, "clamped", Scalar, Boolean, Parameter, Fixed, EX, None,
        "The body region backed by a rigid wall (ISO/TS 15066 quasi-static contact): y_H does not move, m_H and v_H do not act"),
    family!(YR, "y_R", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Position of the robot along y (0 at t = 0); the ground springs' anchor is y_R + y_base; a continuous state"),
    family!(VRNow, "v_R_now", Scalar, Real, Output, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Velocity of the robot along y; a continuous state (frozen at its value at the stop while the brakes hold the robot, whose velocity is then 0)"),
    family!(WDrive, "W_drive", Scalar, Real, Output, Continuous, CALC, Some(Unit::Joule),
        "Work done by the robot's drive so far (in W_ext's share of the energy balance); a continuous state"),
    family!(VCmd, "v_cmd", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "The robot's commanded speed: v_R, ramping down at a_brake from the stop's start (and on below 0, unused, once stopped); a continuous state"),
    family!(TSinceDetect, "t_since_detect", Scalar, Real, Local, Continuous, CALC, Some(Unit::Second),
        "Time since the contact was detected (0 before); a continuous state"),
    family!(TClock, "t_clock", Scalar, Real, Local, Continuous, CALC, Some(Unit::Second),
        "The robot's clock (the time, with the robot on; 0 without it); a continuous state"),
    family!(FDrive, "F_drive", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Drive force of the robot along +y: F_hold + clip(m_R omega_R (v_cmd - v_R_now), +-F_R_max), F_hold = F_base(0); 0 once stopped (the brakes hold the robot)"),
    family!(Detected, "detected", Scalar, Boolean, Output, Continuous, CALC, None,
        "Whether the robot has detected the contact"),
    family!(TDetect, "t_detect", Scalar, Real, Output, Continuous, CALC, Some(Unit::Second),
        "Time at which the contact was detected (0 until detected)"),
    family!(Stopped, "stopped", Scalar, Boolean, Output, Continuous, CALC, None,
        "Whether the robot has stopped and its brakes hold it"),
    family!(DR, "d_R", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Travel of the robot since t = 0, y_R(t) - y_R(0)"),
    family!(FCEnd, "F_c_end", Scalar, Real, Output, Continuous, CALC, Some(Unit::Newton),
        "Contact force F_c while the brakes hold the robot (0 before): at the end of a run long enough for the link to settle, the residual clamping force"),
    family!(DerYR, "der(y_R)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond),
        "Derivative of the robot's position, v_R_now (0 once stopped)"),
    family!(DerVRNow, "der(v_R_now)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Acceleration of the robot, (F_drive - F_base)/m_R (0 once stopped)", feedthrough(YBase)),
    family!(DerWDrive, "der(W_drive)", Scalar, Real, Local, Continuous, CALC, Some(Unit::Watt),
        "Power of the robot's drive, F_drive v_R_now (0 once stopped)"),
    family!(DerVCmd, "der(v_cmd)", Scalar, Real, Local, Continuous, CALC, Some(Unit::MetrePerSecond2),
        "Rate of the commanded speed: -a_brake from the stop's start, else 0"),
    family!(DerTSinceDetect, "der(t_since_detect)", Scalar, Real, Local, Continuous, CALC, Some(Unit::One),
        "Rate of the time since detection: 1 once detected, else 0"),
    family!(DerTClock, "der(t_clock)", Scalar, Real, Local, Continuous, CALC, Some(Unit::One),
        "Rate of the robot's clock: 1 with the robot on, else 0"),
    // ---- issue 17: the exact kinematics (appended, so every earlier value reference stays as
    // it was) ----
    family!(Kinematics, "kinematics", Scalar, Enumeration, Parameter, Fixed, EX, None,
        "Kinematics of the chain: small_angle (1, the paper's linearised model, Eq. 6 and 12; valid to theta_valid = 0.4 rad) or exact (2, a planar chain of rigid links with exact kinematics, both directions, O(N) articulated-body dynamics; valid while no link folds back, |theta| < pi/2). In exact the continuous states p[0] = y_l (m), p[k] = theta[k] (rad) and v[k] their rates"),
    family!(X, "x", PerLink, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Horizontal position of the barycenter of link {i} from the clamp: exact in kinematics = exact, the straight beam's (i - 1/2) l in small_angle"),
    family!(XTip, "x_tip", Scalar, Real, Output, Continuous, CALC, Some(Unit::Metre),
        "Horizontal position of the tip from the clamp: exact in kinematics = exact (N l for a straight beam), N l in small_angle"),
    family!(ThetaLimit, "theta_limit", Scalar, Real, CalculatedParameter, Fixed, CALC, Some(Unit::Radian),
        "Largest |theta| the kinematics in use are trusted to: theta_valid (0.4 rad) in small_angle, pi/2 in exact (a link beyond the vertical folds the structure back and is refused). Compare with theta_max"),
];

/// One variable of a laid-out table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its family.
    pub family: &'static Family,
    /// Index of an indexed variable (1-based per link and joint, 0-based per node), 0 for
    /// scalars.
    pub index: usize,
    /// Value reference.
    pub vr: u32,
}

impl Variable {
    /// Full name, e.g. `M0[2]`, `T_r`, `p[0]` or `der(p[3])` (FMI's convention: the index
    /// inside the `der(…)`).
    pub fn name(&self) -> String {
        let f = self.family;
        match (f.shape, derivative_base(f.name)) {
            (Shape::Scalar, _) => f.name.to_string(),
            (_, Some(base)) => format!("der({base}[{}])", self.index),
            (_, None) => format!("{}[{}]", f.name, self.index),
        }
    }
    /// Description with the index filled in.
    pub fn description(&self) -> String {
        self.family
            .description
            .replace("{i}", &self.index.to_string())
    }
    /// The 0-based element index into the family's vector (0 for scalars).
    pub fn element(&self) -> usize {
        self.index.saturating_sub(self.family.shape.first_index())
    }
}

/// The variable table laid out for `N` links: value references and by-name lookup.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Table {
    n: usize,
    offsets: Vec<u32>,
    len: u32,
}

/// Why a variable could not be found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LookupError {
    /// No variable has this value reference.
    UnknownVr(u32),
    /// No variable has this name.
    UnknownName(String),
}

impl fmt::Display for LookupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LookupError::UnknownVr(vr) => write!(f, "unknown value reference {vr}"),
            LookupError::UnknownName(name) => write!(f, "unknown variable name '{name}'"),
        }
    }
}

impl std::error::Error for LookupError {}

impl Table {
    /// The table for `n ≥ 2` links.
    ///
    /// # Panics
    /// If `n < 2`, or if the value references would not fit in 32 bits (`n` beyond ~390 million,
    /// far above `MAX_LINKS`); every caller checks `n` first.
    pub fn new(n: usize) -> Table {
        assert!(n >= 2, "a table needs N >= 2");
        let mut offsets = Vec::with_capacity(FAMILIES.len());
        let mut next = 0u64;
        for fam in FAMILIES {
            offsets.push(u32::try_from(next).expect("value references fit in u32"));
            next += fam.shape.count(n) as u64;
        }
        Table {
            n,
            offsets,
            len: u32::try_from(next).expect("value references fit in u32"),
        }
    }

    /// Number of links `N`.
    pub fn links(&self) -> usize {
        self.n
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether the table is empty (never: it always holds `time` and `N`).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The variable with value reference `vr`.
    pub fn by_vr(&self, vr: u32) -> Result<Variable, LookupError> {
        if vr >= self.len {
            return Err(LookupError::UnknownVr(vr));
        }
        // the last family whose offset is ≤ vr
        let f = self.offsets.partition_point(|&o| o <= vr) - 1;
        let family = &FAMILIES[f];
        let index = (vr - self.offsets[f]) as usize + family.shape.first_index();
        Ok(Variable { family, index, vr })
    }

    /// The variable named `name` (e.g. `M0[2]`, `T_r`, `p[0]`, `der(v[3])`).
    pub fn by_name(&self, name: &str) -> Result<Variable, LookupError> {
        let unknown = || LookupError::UnknownName(name.to_string());
        // `der(x[i])` is element i of the family `der(x)`
        let (der, plain) = match name.strip_prefix("der(").and_then(|r| r.strip_suffix(')')) {
            Some(inner) => (true, inner),
            None => (false, name),
        };
        let (base, index) = match plain.find('[') {
            Some(open) => {
                let inner = plain[open + 1..].strip_suffix(']').ok_or_else(unknown)?;
                // structured naming: a plain unsigned integer, no sign, no leading zeros
                if inner.is_empty()
                    || !inner.bytes().all(|b| b.is_ascii_digit())
                    || (inner.len() > 1 && inner.starts_with('0'))
                {
                    return Err(unknown());
                }
                let i: usize = inner.parse().map_err(|_| unknown())?;
                (&plain[..open], Some(i))
            }
            None => (plain, None),
        };
        let f = FAMILIES
            .iter()
            .position(|fam| match derivative_base(fam.name) {
                Some(b) => der && b == base,
                None => !der && fam.name == base,
            })
            .ok_or_else(unknown)?;
        let family = &FAMILIES[f];
        let (first, count) = (family.shape.first_index(), family.shape.count(self.n));
        let (offset, index) = match (family.shape, index) {
            (Shape::Scalar, None) => (0, 0),
            (Shape::Scalar, Some(_)) | (_, None) => return Err(unknown()),
            (_, Some(i)) if i >= first && i < first + count => ((i - first) as u32, i),
            _ => return Err(unknown()),
        };
        Ok(Variable {
            family,
            index,
            vr: self.offsets[f] + offset,
        })
    }

    /// The value reference of variable `index` of family `var` (its index as in
    /// [`Variable::index`]: 1-based per link and joint, 0-based per node; ignored for scalars).
    pub fn vr_of(&self, var: Var, index: usize) -> u32 {
        let f = FAMILIES
            .iter()
            .position(|fam| fam.var == var)
            .expect("every Var has a family");
        let shape = FAMILIES[f].shape;
        let offset = match shape {
            Shape::Scalar => 0,
            _ => index.saturating_sub(shape.first_index()) as u32,
        };
        self.offsets[f] + offset
    }

    /// The variable of continuous state `s` (0-based, in the order of
    /// `fmi2GetContinuousStates`, [`crate::model::layout::Layout`]).
    pub fn state_variable(&self, s: usize) -> Variable {
        let nodes = self.n + 1;
        let (var, index) = match s {
            _ if s < nodes => (Var::P, s),
            _ if s < 2 * nodes => (Var::V, s - nodes),
            _ => (SCALAR_STATES[s - 2 * nodes], 0),
        };
        self.by_vr(self.vr_of(var, index))
            .expect("a state is in the table")
    }

    /// Every variable, in value-reference order (the order of `ModelVariables`).
    pub fn iter(&self) -> impl Iterator<Item = Variable> + '_ {
        (0..self.len).map(|vr| self.by_vr(vr).expect("vr in range"))
    }
}

/// The state families after the node heights and velocities, in the state order.
const SCALAR_STATES: [Var; 12] = [
    Var::YM,
    Var::VM,
    Var::EDiss,
    Var::WExt,
    Var::YH,
    Var::VHNow,
    Var::YR,
    Var::VRNow,
    Var::WDrive,
    Var::VCmd,
    Var::TSinceDetect,
    Var::TClock,
];

/// `x` for a family named `der(x)`, `None` for any other name.
pub fn derivative_base(name: &str) -> Option<&str> {
    name.strip_prefix("der(")?.strip_suffix(')')
}

/// The state family whose derivative family `var` is (`DerP` → `P`), `None` for any other.
pub fn derivative_of(var: Var) -> Option<Var> {
    Some(match var {
        Var::DerP => Var::P,
        Var::DerV => Var::V,
        Var::DerYM => Var::YM,
        Var::DerVM => Var::VM,
        Var::DerEDiss => Var::EDiss,
        Var::DerWExt => Var::WExt,
        Var::DerYH => Var::YH,
        Var::DerVHNow => Var::VHNow,
        Var::DerYR => Var::YR,
        Var::DerVRNow => Var::VRNow,
        Var::DerWDrive => Var::WDrive,
        Var::DerVCmd => Var::VCmd,
        Var::DerTSinceDetect => Var::TSinceDetect,
        Var::DerTClock => Var::TClock,
        _ => return None,
    })
}

/// Position of element `index` of state family `var` among the continuous states.
fn exchange_position(var: Var, index: usize, n: usize) -> Option<usize> {
    let nodes = n + 1;
    match var {
        Var::P => Some(index),
        Var::V => Some(nodes + index),
        var => SCALAR_STATES
            .iter()
            .position(|&s| s == var)
            .map(|i| 2 * nodes + i),
    }
}

/// The continuous state (0-based, in the order of `fmi2GetContinuousStates`) that variable `v`
/// is, if it is one: `p[k]` is `k`, `v[k]` is `N + 1 + k`, then `y_m` … `v_H_now`.
pub fn state_index(v: &Variable, n: usize) -> Option<usize> {
    exchange_position(v.family.var, v.index, n)
}

/// The continuous state (0-based, in the order of `fmi2GetContinuousStates`) whose derivative
/// variable `v` is (`der(p[k])` → `k`, `der(y_m)` → `2 (N + 1)`), if it is a derivative.
pub fn derivative_index(v: &Variable, n: usize) -> Option<usize> {
    exchange_position(derivative_of(v.family.var)?, v.index, n)
}

/// The continuous states (0-based, ascending, in the order of `fmi2GetContinuousStates`) that
/// output or state derivative `v` depends on at one instant, for `n` links: the state part of
/// its ModelStructure `dependencies` (the input part is [`Family::feedthrough`]). Read off the
/// formulas of [`crate::model::outputs::Outputs::compute`], `Chain::energies_at` and the
/// right-hand side; the running maxima are not continuous states, so outputs of them alone
/// depend on none. Empty for any other variable.
pub fn state_dependencies(v: &Variable, n: usize) -> Vec<usize> {
    let nodes = n + 1;
    let (p, vel) = (|k: usize| k, |k: usize| nodes + k);
    let [y_m, v_m, e_diss, w_ext, y_h, v_h] = [0, 1, 2, 3, 4, 5].map(|i| 2 * nodes + i);
    // the robot's states (issue 18)
    let [y_r, v_r, w_drive, v_cmd, t_since, t_clock] = [6, 7, 8, 9, 10, 11].map(|i| 2 * nodes + i);
    let all_p = || (0..nodes).map(p);
    let all_v = || (0..nodes).map(vel);
    let k = v.index;
    let mut s: Vec<usize> = match v.family.var {
        Var::YL => vec![p(0)],
        // link k between nodes k-1 and k
        Var::Theta | Var::Y => vec![p(k - 1), p(k)],
        // joint i between links i and i+1
        Var::Alpha | Var::MJoint => vec![p(k - 1), p(k), p(k + 1)],
        // y_l plus the sines of links 1..=k
        Var::YExact => (0..=k).map(p).collect(),
        Var::YTip => vec![p(n)],
        Var::VTip => vec![vel(n)],
        Var::ThetaTip => vec![p(n - 1), p(n)],
        Var::OmegaTip => vec![vel(n - 1), vel(n)],
        Var::FD => vec![p(n), vel(n), y_m, v_m],
        Var::ECable | Var::EImpactor => vec![p(n), y_m],
        Var::YM => vec![y_m],
        Var::VM | Var::DerYM => vec![v_m],
        Var::EDiss => vec![e_diss],
        Var::WExt => vec![w_ext],
        Var::YH => vec![y_h],
        Var::VHNow | Var::DerYH => vec![v_h],
        Var::EpsN | Var::EpsRel | Var::EJoint | Var::EGrav => all_p().collect(),
        Var::EKin => all_v().chain([v_m, v_h, v_r]).collect(),
        Var::EPot => all_p().chain([y_m, y_h, y_r]).collect(),
        Var::EGround => vec![p(0), p(1), y_r],
        Var::MBase => vec![p(0), p(1)],
        Var::FBase => vec![p(0), y_r],
        Var::FC => vec![p(n), y_h],
        Var::EContact => vec![p(n), y_h, v_h],
        Var::EBalance => all_p()
            .chain(all_v())
            .chain([y_m, v_m, e_diss, w_ext, y_h, v_h, y_r, v_r, w_drive])
            .collect(),
        // the inverse mass matrix is dense: every acceleration sees every node, the cable,
        // the contact and the robot's anchor
        Var::ATip | Var::DerV => all_p().chain(all_v()).chain([y_m, v_m, y_h, y_r]).collect(),
        // the robot (issue 18): the drive on v_cmd − v_R_now (while linear); its reaction F_base
        Var::YR | Var::DR => vec![y_r],
        Var::VRNow | Var::DerYR => vec![v_r],
        Var::WDrive => vec![w_drive],
        Var::VCmd => vec![v_cmd],
        Var::TSinceDetect => vec![t_since],
        Var::TClock => vec![t_clock],
        Var::TDetect => vec![t_since, t_clock],
        Var::FDrive => vec![v_r, v_cmd],
        Var::DerVRNow => vec![p(0), y_r, v_r, v_cmd],
        Var::DerWDrive => vec![v_r, v_cmd],
        Var::FCEnd => vec![p(n), y_h],
        Var::DerP => vec![vel(k)],
        Var::DerVM => vec![p(n), vel(n), y_m, v_m],
        Var::DerEDiss => all_v().chain([p(n), y_m, v_m]).collect(),
        Var::DerWExt => vec![vel(n - 1), vel(n)],
        Var::DerVHNow => vec![p(n), y_h],
        _ => Vec::new(),
    };
    // one model description serves both kinematics: the union of their dependencies
    s.extend(exact_state_dependencies(v, n));
    s.sort_unstable();
    s.dedup();
    s
}

/// The state dependencies of `v` in `kinematics = exact` (issue 17) beyond the small-angle
/// ones of [`state_dependencies`]: the exact chain's states are `p = (y_l, theta_1 …
/// theta_N)` and their rates, so the tip's height reads every `p`, its velocity every `p` and
/// `v`, the paper's heights `y[k]` at the exact angles `p[0..=k]`, the kinetic energy the angles.
fn exact_state_dependencies(v: &Variable, n: usize) -> Vec<usize> {
    let nodes = n + 1;
    let vel = |k: usize| nodes + k;
    let [y_m, v_m, _, _, y_h, v_h] = [0, 1, 2, 3, 4, 5].map(|i| 2 * nodes + i);
    let all_p = || 0..nodes;
    let all_pv = || 0..2 * nodes;
    // the angles and every rate: what a velocity reads (y_l's height is not in it)
    let angles_rates = || (1..nodes).chain((0..nodes).map(vel));
    let k = v.index;
    match v.family.var {
        Var::Y => (0..=k).collect(),
        Var::X => (1..=k).collect(),
        Var::XTip => (1..nodes).collect(),
        Var::YTip => all_p().collect(),
        Var::VTip | Var::DerWExt => angles_rates().collect(),
        Var::FD | Var::DerVM | Var::DerEDiss => all_pv().chain([y_m, v_m]).collect(),
        Var::ECable | Var::EImpactor => all_p().chain([y_m]).collect(),
        Var::EKin => angles_rates().chain([v_m, v_h]).collect(),
        Var::FC | Var::DerVHNow | Var::FCEnd => all_p().chain([y_h]).collect(),
        Var::EContact => all_p().chain([y_h, v_h]).collect(),
        Var::ATip | Var::DerV => all_pv().chain([y_m, v_m, y_h]).collect(),
        _ => Vec::new(),
    }
}

/// Where a parameter is stored in [`Params`]: a real field or a Boolean flag.
#[derive(Debug, PartialEq)]
pub enum Place<R, F, E> {
    /// A real parameter.
    Real(R),
    /// A Boolean parameter.
    Flag(F),
    /// An Enumeration parameter (`kinematics`).
    Item(E),
}

/// The one mapping from a settable parameter family (element `i`, 0-based) to its field in
/// [`Params`], expanded for shared and for mutable access.
macro_rules! param_place {
    ($p:expr, $var:expr, $i:expr, $get:ident, $($mut_:ident)?) => {{
        let (p, i) = ($p, $i);
        match $var {
            Var::L => Some(Place::Real(& $($mut_)? p.l)),
            Var::M => Some(Place::Real(& $($mut_)? p.m)),
            Var::J => Some(Place::Real(& $($mut_)? p.j)),
            Var::C0 => Some(Place::Real(& $($mut_)? p.c0)),
            Var::G => Some(Place::Real(& $($mut_)? p.g)),
            Var::KGndL => Some(Place::Real(& $($mut_)? p.k_gnd_l)),
            Var::KGndR => Some(Place::Real(& $($mut_)? p.k_gnd_r)),
            Var::K => p.k.$get(i).map(Place::Real),
            Var::M0 => p.m0.$get(i).map(Place::Real),
            Var::F => p.f.$get(i).map(Place::Real),
            Var::HInt => Some(Place::Real(& $($mut_)? p.h_int)),
            Var::InitStatic => Some(Place::Flag(& $($mut_)? p.init_static)),
            Var::Kinematics => Some(Place::Item(& $($mut_)? p.kinematics)),
            Var::LocateEvents => Some(Place::Flag(& $($mut_)? p.locate_events)),
            Var::Impactor => Some(Place::Flag(& $($mut_)? p.impactor)),
            Var::MD => Some(Place::Real(& $($mut_)? p.m_d)),
            Var::KD => Some(Place::Real(& $($mut_)? p.k_d)),
            Var::CD => Some(Place::Real(& $($mut_)? p.c_d)),
            Var::DropHeight => Some(Place::Real(& $($mut_)? p.drop_height)),
            Var::LD => Some(Place::Real(& $($mut_)? p.l_d)),
            Var::Contact => Some(Place::Flag(& $($mut_)? p.contact)),
            Var::MH => Some(Place::Real(& $($mut_)? p.m_h)),
            Var::KH => Some(Place::Real(& $($mut_)? p.k_h)),
            Var::VH => Some(Place::Real(& $($mut_)? p.v_h)),
            Var::DH => Some(Place::Real(& $($mut_)? p.d_h)),
            Var::AlphaStop => p.alpha_stop.$get(i).map(Place::Real),
            Var::KStop => Some(Place::Real(& $($mut_)? p.k_stop)),
            Var::Robot => Some(Place::Flag(& $($mut_)? p.robot)),
            Var::MRobot => Some(Place::Real(& $($mut_)? p.m_r)),
            Var::VR => Some(Place::Real(& $($mut_)? p.v_r)),
            Var::OmegaR => Some(Place::Real(& $($mut_)? p.omega_r)),
            Var::FRMax => Some(Place::Real(& $($mut_)? p.f_r_max)),
            Var::FDetect => Some(Place::Real(& $($mut_)? p.f_detect)),
            Var::AlphaDetect => Some(Place::Real(& $($mut_)? p.alpha_detect)),
            Var::TReact => Some(Place::Real(& $($mut_)? p.t_react)),
            Var::ABrake => Some(Place::Real(& $($mut_)? p.a_brake)),
            Var::Clamped => Some(Place::Flag(& $($mut_)? p.clamped)),
            Var::YLStart => p.q_start.$get(0).map(Place::Real),
            Var::Theta1Start => p.q_start.$get(1).map(Place::Real),
            Var::AlphaStart => p.q_start.$get(2 + i).map(Place::Real),
            _ => None,
        }
    }};
}

/// The field of settable parameter family `var` (element `i`, 0-based) in `p`; `None` for any
/// other variable.
pub fn param_ref(p: &Params, var: Var, i: usize) -> Option<Place<&f64, &bool, &Kinematics>> {
    param_place!(p, var, i, get,)
}

/// The field of settable parameter family `var` (element `i`, 0-based) in `p`, writable.
pub fn param_mut(
    p: &mut Params,
    var: Var,
    i: usize,
) -> Option<Place<&mut f64, &mut bool, &mut Kinematics>> {
    param_place!(p, var, i, get_mut, mut)
}

/// The value of a parameter (Booleans as 0/1, the constant `N` as its value), or `None` for any
/// other variable.
pub fn param_value(p: &Params, var: Var, i: usize) -> Option<f64> {
    if var == Var::N {
        return Some(p.n as f64);
    }
    if var == Var::ThetaValidity {
        return Some(SMALL_ANGLE_VALIDITY);
    }
    param_ref(p, var, i).map(|place| match place {
        Place::Real(x) => *x,
        Place::Flag(b) => f64::from(u8::from(*b)),
        // the Enumeration's item value, 1-based
        Place::Item(k) => (k.index() + 1) as f64,
    })
}

/// The start value of a variable as the model description states it, from the defaults for the
/// table's `N` (parameters) or zero (inputs); `None` where no start is written.
pub fn start_value(v: &Variable, defaults: &Params) -> Option<f64> {
    if !v.family.has_start() {
        return None;
    }
    match v.family.var {
        Var::TR | Var::MR | Var::YBase | Var::ThetaBase => Some(0.0),
        var => param_value(defaults, var, v.element()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_vrs_round_trip() {
        for n in [2, 6, 50] {
            let t = Table::new(n);
            let mut seen = std::collections::HashSet::new();
            for v in t.iter() {
                let name = v.name();
                assert!(seen.insert(name.clone()), "duplicate {name}");
                assert_eq!(t.by_name(&name).unwrap().vr, v.vr);
            }
            assert_eq!(seen.len(), t.len());
        }
    }

    #[test]
    fn bad_names_and_vrs_are_refused() {
        let t = Table::new(6);
        for bad in [
            "", "M0", "M0[0]", "M0[6]", "M0[01]", "M0[-1]", "M0[1", "T_r[1]", "nope",
        ] {
            assert!(t.by_name(bad).is_err(), "{bad}");
        }
        assert!(t.by_vr(t.len() as u32).is_err());
        assert_eq!(t.by_name("theta[6]").unwrap().family.var, Var::Theta);
    }

    #[test]
    fn nodes_count_from_zero_and_derivatives_follow_fmi_naming() {
        let t = Table::new(6);
        let p0 = t.by_name("p[0]").unwrap();
        assert_eq!((p0.family.var, p0.index, p0.element()), (Var::P, 0, 0));
        assert_eq!(t.by_name("p[6]").unwrap().element(), 6);
        let d = t.by_name("der(v[3])").unwrap();
        assert_eq!(
            (d.family.var, d.index, d.name()),
            (Var::DerV, 3, "der(v[3])".into())
        );
        assert_eq!(t.by_name("der(W_ext)").unwrap().family.var, Var::DerWExt);
        for bad in [
            "p[7]",
            "p[01]",
            "p",
            "der(p)[3]",
            "der(p)",
            "der(p[7])",
            "der(M0[1])",
            "der(T_r)",
            "der(p[3]",
            "der(W_ext[0])",
            "v[-1]",
        ] {
            assert!(t.by_name(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn states_and_derivatives_are_in_the_exchange_order() {
        for n in [2, 6] {
            let t = Table::new(n);
            let m = crate::integrate::exchange::continuous_state_count(n);
            let ders: Vec<Variable> = t
                .iter()
                .filter(|v| derivative_of(v.family.var).is_some())
                .collect();
            assert_eq!(ders.len(), m);
            for (s, d) in ders.iter().enumerate() {
                let state = t.state_variable(s);
                assert_eq!(state_index(&state, n), Some(s), "{}", state.name());
                assert_eq!(derivative_index(d, n), Some(s), "{}", d.name());
                assert_eq!(derivative_of(d.family.var), Some(state.family.var));
                assert_eq!(d.name(), format!("der({})", state.name()));
            }
            assert_eq!(t.state_variable(m - 1).name(), "t_clock");
        }
    }

    #[test]
    fn every_var_has_exactly_one_family() {
        let t = Table::new(3);
        for fam in FAMILIES {
            assert_eq!(
                FAMILIES.iter().filter(|f| f.var == fam.var).count(),
                1,
                "{}",
                fam.name
            );
            let v = t.by_vr(t.vr_of(fam.var, 1)).unwrap();
            assert_eq!(v.family.var, fam.var);
        }
    }

    #[test]
    fn huge_tables_cost_nothing() {
        let t = Table::new(60_000);
        assert!(t.len() > 6 * 60_000);
        let v = t.by_name("alpha[59999]").unwrap();
        assert_eq!(t.by_vr(v.vr).unwrap().name(), "alpha[59999]");
    }
}
