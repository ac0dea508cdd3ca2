//! Parameters of the S-structure and their defaults (MODEL.md, Table 1 of the paper).
//!
//! **Joint numbering.** Joint `i` sits between link `i` and link `i+1`; joint 1 is next to the
//! grounded (left) end, link `N` carries the free tip. Table 1 numbers its joints from the free
//! end, so in this order its preloads are *reversed*: `M0 = (2.72, 1.91, 1.32, 0.80, 0.39)` N m.
//! Evidence (MODEL.md): with it every joint yields at about the same tip load (≈3 N, a designed
//! beam), while numbered from the clamp joint 1 would already yield under the beam's own weight
//! (1.20 N m > 0.39 N m); the paper's ≈1.5 % small-angle error and its `alpha < 0.2 rad` bound
//! hold only with it; and with it the impactor's cable goes slack over the very interval the paper
//! singles out (t = 0.65–0.85 s).

use super::joint::{f_from_tolerance, JointLaw};
use std::fmt;

/// Number of links of the paper's prototype (a 6-segment beam, 5 preloaded joints).
pub const DEFAULT_LINKS: usize = 6;
/// Largest number of links the model accepts; beyond it a request is refused, not allocated.
pub const MAX_LINKS: usize = 1_000_000;
/// Table 1's preloads `M0_i` (N m) in the model's order, joint 1 at the clamp.
pub const TABLE1_M0: [f64; 5] = [2.72, 1.91, 1.32, 0.80, 0.39];
/// Design tip load (N) at which every joint of the prototype yields, gravity included (MODEL.md).
pub const DESIGN_YIELD_LOAD: f64 = 2.977;
/// Tolerance `eps_rel` of the atan law at `ALPHA_REF` used for the default `f` (Section 3.1).
pub const EPS_REL_DEFAULT: f64 = 0.01;
/// Reference angle (rad) of the default `f` rule.
pub const ALPHA_REF_DEFAULT: f64 = 0.01;
/// The paper's impact time (s): the default drop height makes the cable go taut then.
pub const PAPER_IMPACT_TIME: f64 = 0.225;
/// Default body region at the tip: ISO/TS 15066 Table A.3, "hands and fingers" (effective mass
/// `m_H` in kg, contact stiffness `K_H` in N/m = 75 N/mm), the region a cobot link most often
/// meets; its permissible transient force is 280 N (2 × 140 N, Table A.2).
pub const HAND_M_H: f64 = 0.6;
/// `K_H` of the default body region, the hand (N/m), ISO/TS 15066 Table A.3.
pub const HAND_K_H: f64 = 75_000.0;
/// Default stiffness of the joint end stops (N m/rad): 300 times the joints' own `k`, so a stop
/// holds a 100 N m joint torque within ≈ 0.036 rad of `alpha_stop`, and soft enough that the
/// paper's `h_int = 1e-5 s` stays within the RK4 stability limit with a stop on every joint.
pub const K_STOP_DEFAULT: f64 = 2_800.0;
/// Default effective robot mass at the clamp `m_R` (kg): ISO/TS 15066's `M/2 + m_L` for an arm
/// of the 5–10 kg payload class (docs/collision.md gives the source).
pub const ROBOT_M_R: f64 = 20.0;
/// Default commanded speed `v_R` (m/s).
pub const ROBOT_V_R: f64 = 0.25;
/// Default servo bandwidth `omega_R` (rad/s): a velocity loop of about 16 Hz.
pub const ROBOT_OMEGA_R: f64 = 100.0;
/// Default drive force limit at the clamp `F_R_max` (N).
pub const ROBOT_F_R_MAX: f64 = 500.0;
/// Default reaction time from detection to the stop's start `t_react` (s).
pub const ROBOT_T_REACT: f64 = 0.02;
/// Default deceleration of the controlled stop `a_brake` (m/s²).
pub const ROBOT_A_BRAKE: f64 = 5.0;

/// The kinematics of the chain (issue 17): the paper's linearised model or the exact planar one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kinematics {
    /// The paper's small-angle model (Eq. 6, 12): node heights `p_k = p_{k−1} + l theta_k`, no
    /// horizontal motion, a constant mass matrix; valid to `theta_valid` = 0.4 rad.
    #[default]
    SmallAngle,
    /// A geometrically exact planar chain of rigid links ([`super::exact`]): node positions
    /// with `cos theta_k`, `sin theta_k`, kinetic energy in both directions, exact gravity;
    /// valid while no link folds back, `|theta_k| < pi/2`.
    Exact,
}

impl Kinematics {
    /// The FMU's names of the items, in the order of their values (1, 2 in FMI).
    pub const NAMES: [&'static str; 2] = ["small_angle", "exact"];

    /// The item's FMU name.
    pub fn name(self) -> &'static str {
        Kinematics::NAMES[self.index()]
    }

    /// The item's 0-based index (`small_angle` = 0, `exact` = 1).
    pub fn index(self) -> usize {
        match self {
            Kinematics::SmallAngle => 0,
            Kinematics::Exact => 1,
        }
    }

    /// The item of 0-based index `i`, if any.
    pub fn from_index(i: usize) -> Option<Kinematics> {
        match i {
            0 => Some(Kinematics::SmallAngle),
            1 => Some(Kinematics::Exact),
            _ => None,
        }
    }

    /// The item named `name` (`small_angle` or `exact`), if any.
    pub fn from_name(name: &str) -> Option<Kinematics> {
        Kinematics::NAMES
            .iter()
            .position(|&k| k == name)
            .and_then(Kinematics::from_index)
    }
}

/// Every parameter of the model, SI units; built by [`Params::defaults`], checked by
/// [`Params::validate`].
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Number of links `N` (≥ 2); there are `N − 1` joints.
    pub n: usize,
    /// Link length `l` (m).
    pub l: f64,
    /// Link mass `m` (kg).
    pub m: f64,
    /// Link rotational inertia `J` about its barycenter (kg m²).
    pub j: f64,
    /// Joint viscous damping `c0` (N m s/rad), the same for every joint (`S = c0 EᵀE`).
    pub c0: f64,
    /// Gravity `g` (m/s²), acting in −y on every barycenter; 0 switches it off.
    pub g: f64,
    /// Ground spring on the left-end height `y_l` (N/m), Eq. 15.
    pub k_gnd_l: f64,
    /// Ground spring on the first link's angle `theta_1` (N m/rad), Eq. 15.
    pub k_gnd_r: f64,
    /// Joint stiffness `k_i` (N m/rad), one per joint, joint 1 at the clamp.
    pub k: Vec<f64>,
    /// Joint preload `M0_i` (N m), one per joint, joint 1 at the clamp.
    pub m0: Vec<f64>,
    /// Joint approximation factor `f_i` (1/rad), one per joint.
    pub f: Vec<f64>,
    /// Largest RK4 step `h_int` (s); a communication step is split into equal substeps ≤ `h_int`.
    pub h_int: f64,
    /// Start at the static equilibrium under gravity and the start loads (true), or at `q_start`.
    pub init_static: bool,
    /// Locate the switches of the piecewise laws (the cable's) inside the RK4 substeps and
    /// integrate each smooth piece on its own (true: fourth order through the switches), or
    /// integrate across them with the law's sign tests (false: the paper's plain RK4).
    pub locate_events: bool,
    /// Switch on the built-in impactor: a drop mass on a pull-only cable hanging from the tip.
    pub impactor: bool,
    /// Drop mass `m_d` (kg).
    pub m_d: f64,
    /// Cable stiffness `k_d` (N/m).
    pub k_d: f64,
    /// Cable damping `c_d` (N s/m).
    pub c_d: f64,
    /// Slack of the cable at release (m): the mass falls this far before the cable goes taut.
    pub drop_height: f64,
    /// Rest length of the cable `L_d` (m); only places the drop mass, the dynamics ignore it.
    pub l_d: f64,
    /// Start coordinates `q = (y_l, theta_1, alpha_1 … alpha_{N−1})` (m, rad) used when
    /// `init_static` is false; velocities start at zero.
    pub q_start: Vec<f64>,
    /// Switch on the human body region at the tip (ISO/TS 15066 Annex A two-body model): a
    /// point mass `m_h` approaching the tip along −y, on a compression-only spring `k_h`.
    pub contact: bool,
    /// Effective mass of the body region `m_H` (kg, > 0).
    pub m_h: f64,
    /// Contact stiffness of the body region `K_H` (N/m, > 0).
    pub k_h: f64,
    /// Approach speed `v_H` (m/s, > 0): the body starts moving at `−v_H` (downward, toward the tip).
    pub v_h: f64,
    /// Initial gap `d_H` (m, ≥ 0) between the tip and the body: `y_H(0) = y_tip(0) + d_H`.
    pub d_h: f64,
    /// End-stop angle of each joint (rad, ≥ 0); `0` means no stop. Beyond
    /// `|alpha_i| > alpha_stop_i` the one-sided spring `k_stop` acts.
    pub alpha_stop: Vec<f64>,
    /// Stiffness of every end stop `k_stop` (N m/rad, ≥ 0).
    pub k_stop: f64,
    /// Switch on the robot at the clamp (issue 18, [`super::robot`]): the ground springs'
    /// anchor moves with its position `y_R`.
    pub robot: bool,
    /// The robot's effective mass at the clamp `m_R` (kg, > 0; ISO/TS 15066: `M/2 + m_L`).
    pub m_r: f64,
    /// Its commanded speed toward the body `v_R` (m/s, ≥ 0, along +y).
    pub v_r: f64,
    /// Bandwidth of its velocity servo `omega_R` (rad/s, ≥ 0; 0 = a free mass).
    pub omega_r: f64,
    /// The drive's force limit at the clamp `F_R_max` (N, > 0).
    pub f_r_max: f64,
    /// Force-detection threshold on `|F_base − F_base(0)|` (N, ≥ 0; 0 = off).
    pub f_detect: f64,
    /// Yield-switch threshold on `|alpha_i − alpha_i(0)|` (rad, ≥ 0; 0 = off).
    pub alpha_detect: f64,
    /// Reaction time from detection to the stop's start `t_react` (s, ≥ 0).
    pub t_react: f64,
    /// Deceleration of the controlled stop `a_brake` (m/s², > 0).
    pub a_brake: f64,
    /// The body region backed by a rigid wall (ISO/TS 15066 quasi-static contact): `y_H` fixed.
    pub clamped: bool,
    /// The kinematics (issue 17): `SmallAngle` (the paper's, default) or `Exact`.
    pub kinematics: Kinematics,
}

impl Params {
    // `Params::defaults(n)`, which chooses `h_int` by the stability analysis of the assembled
    // beam, lives in `super::stability`, the room above the chain: this module knows no chain.

    /// MODEL.md's defaults for `n` links with the default substep `h_int` (s) already known
    /// (recorded when the FMU was packaged, `description::Stamp`): no stability analysis.
    pub fn defaults_at_step(n: usize, h_int: f64) -> Params {
        Params {
            h_int,
            ..Params::defaults_unchecked_step(n)
        }
    }

    /// MODEL.md's defaults with the paper's `h_int = 1e-5 s` whatever `n`.
    fn defaults_unchecked_step(n: usize) -> Params {
        let (l, m, g) = (0.100, 0.098, 9.81);
        let joints = n.saturating_sub(1);
        let m0 = if n == DEFAULT_LINKS {
            TABLE1_M0.to_vec()
        } else {
            default_preloads(n, l, m, g)
        };
        let f = f_from_tolerance(EPS_REL_DEFAULT, ALPHA_REF_DEFAULT);
        Params {
            n,
            l,
            m,
            j: 8.167e-5,
            c0: 0.3,
            g,
            k_gnd_l: 1e6,
            k_gnd_r: 1e4,
            k: vec![9.1875; joints],
            m0,
            f: vec![f; joints],
            h_int: 1e-5,
            init_static: true,
            locate_events: false,
            impactor: false,
            m_d: 0.220,
            k_d: 400.0,
            c_d: 0.5,
            drop_height: 0.5 * g * PAPER_IMPACT_TIME * PAPER_IMPACT_TIME,
            l_d: 0.3,
            q_start: vec![0.0; n + 1],
            contact: false,
            m_h: HAND_M_H,
            k_h: HAND_K_H,
            v_h: 1.0,
            d_h: 0.001,
            alpha_stop: vec![0.0; joints],
            k_stop: K_STOP_DEFAULT,
            robot: false,
            m_r: ROBOT_M_R,
            v_r: ROBOT_V_R,
            omega_r: ROBOT_OMEGA_R,
            f_r_max: ROBOT_F_R_MAX,
            f_detect: 0.0,
            alpha_detect: 0.0,
            t_react: ROBOT_T_REACT,
            a_brake: ROBOT_A_BRAKE,
            clamped: false,
            kinematics: Kinematics::SmallAngle,
        }
    }

    /// The defaults for `n` links, refusing `n < 2` or `n > MAX_LINKS` before allocating anything.
    pub fn for_links(n: usize) -> Result<Params, ParamError> {
        check_links(n)?;
        Ok(Params::defaults(n))
    }

    /// The paper's test rig (Section 3.3): the defaults with the impactor switched on.
    pub fn paper_rig() -> Params {
        Params {
            impactor: true,
            ..Params::defaults(DEFAULT_LINKS)
        }
    }

    /// Whether any joint has an end stop (`alpha_stop_i > 0`).
    pub fn has_stops(&self) -> bool {
        self.alpha_stop.iter().any(|&a| a > 0.0)
    }

    /// Number of joints, `N − 1`.
    pub fn joints(&self) -> usize {
        self.n.saturating_sub(1)
    }

    /// The law of joint `i` (0-based here: `i = 0` is the paper's joint 1, at the clamp).
    pub fn joint(&self, i: usize) -> JointLaw {
        JointLaw {
            m0: self.m0[i],
            k: self.k[i],
            f: self.f[i],
        }
    }

    /// Checks every parameter; the error names the first bad one (FMU naming, 1-based indices).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_links(self.n)?;
        let nj = self.joints();
        for (name, v) in [
            ("k", &self.k),
            ("M0", &self.m0),
            ("f", &self.f),
            ("alpha_stop", &self.alpha_stop),
        ] {
            if v.len() != nj {
                return Err(ParamError::WrongLength {
                    name,
                    expected: nj,
                    got: v.len(),
                });
            }
        }
        if self.q_start.len() != self.n + 1 {
            return Err(ParamError::WrongLength {
                name: "q_start",
                expected: self.n + 1,
                got: self.q_start.len(),
            });
        }
        for &(name, rule) in RULES {
            match self.field(name) {
                Field::Scalar(v) => rule.check(name.to_string(), v)?,
                Field::PerJoint(values) => {
                    for (i, &v) in values.iter().enumerate() {
                        rule.check(format!("{name}[{}]", i + 1), v)?;
                    }
                }
            }
        }
        for (i, &v) in self.q_start.iter().enumerate() {
            Rule::Finite.check(q_start_name(i), v)?;
        }
        // without the robot the body region must approach (issue 11); with it, it may be at rest
        if !self.robot {
            Rule::Positive.check("v_H".to_string(), self.v_h)?;
        }
        Ok(())
    }
}

/// The admissible range of every real parameter, by FMU name (the start coordinates are only
/// required to be finite).
pub const RULES: &[(&str, Rule)] = &[
    ("l", Rule::Positive),
    ("m", Rule::Positive),
    ("J", Rule::Positive),
    ("c0", Rule::NonNegative),
    ("g", Rule::Finite),
    ("k_gnd_l", Rule::Positive),
    ("k_gnd_r", Rule::Positive),
    ("k", Rule::Positive),
    ("M0", Rule::NonNegative),
    ("f", Rule::Positive),
    ("h_int", Rule::Positive),
    ("m_d", Rule::Positive),
    ("k_d", Rule::Positive),
    ("c_d", Rule::NonNegative),
    ("drop_height", Rule::NonNegative),
    ("L_d", Rule::NonNegative),
    ("m_H", Rule::Positive),
    ("K_H", Rule::Positive),
    // > 0 unless the robot moves (checked in `validate`): with it the body may be at rest
    ("v_H", Rule::NonNegative),
    ("d_H", Rule::NonNegative),
    ("alpha_stop", Rule::NonNegative),
    ("k_stop", Rule::NonNegative),
    ("m_R", Rule::Positive),
    ("v_R", Rule::NonNegative),
    ("omega_R", Rule::NonNegative),
    ("F_R_max", Rule::Positive),
    ("F_detect", Rule::NonNegative),
    ("alpha_detect", Rule::NonNegative),
    ("t_react", Rule::NonNegative),
    ("a_brake", Rule::Positive),
];

/// The rule for the real parameter family `name` (FMU name without index); start coordinates
/// and unknown names are only required to be finite.
pub fn rule_of(name: &str) -> Rule {
    RULES
        .iter()
        .find(|(n, _)| *n == name)
        .map_or(Rule::Finite, |&(_, r)| r)
}

enum Field<'a> {
    Scalar(f64),
    PerJoint(&'a [f64]),
}

impl Params {
    fn field(&self, name: &str) -> Field<'_> {
        match name {
            "l" => Field::Scalar(self.l),
            "m" => Field::Scalar(self.m),
            "J" => Field::Scalar(self.j),
            "c0" => Field::Scalar(self.c0),
            "g" => Field::Scalar(self.g),
            "k_gnd_l" => Field::Scalar(self.k_gnd_l),
            "k_gnd_r" => Field::Scalar(self.k_gnd_r),
            "k" => Field::PerJoint(&self.k),
            "M0" => Field::PerJoint(&self.m0),
            "f" => Field::PerJoint(&self.f),
            "h_int" => Field::Scalar(self.h_int),
            "m_d" => Field::Scalar(self.m_d),
            "k_d" => Field::Scalar(self.k_d),
            "c_d" => Field::Scalar(self.c_d),
            "drop_height" => Field::Scalar(self.drop_height),
            "L_d" => Field::Scalar(self.l_d),
            "m_H" => Field::Scalar(self.m_h),
            "K_H" => Field::Scalar(self.k_h),
            "v_H" => Field::Scalar(self.v_h),
            "d_H" => Field::Scalar(self.d_h),
            "alpha_stop" => Field::PerJoint(&self.alpha_stop),
            "k_stop" => Field::Scalar(self.k_stop),
            "m_R" => Field::Scalar(self.m_r),
            "v_R" => Field::Scalar(self.v_r),
            "omega_R" => Field::Scalar(self.omega_r),
            "F_R_max" => Field::Scalar(self.f_r_max),
            "F_detect" => Field::Scalar(self.f_detect),
            "alpha_detect" => Field::Scalar(self.alpha_detect),
            "t_react" => Field::Scalar(self.t_react),
            "a_brake" => Field::Scalar(self.a_brake),
            _ => unreachable!("RULES names only fields of Params"),
        }
    }
}

/// Largest `N` up to which the paper's `h_int = 1e-5 s` is within the RK4 stability limit of
/// the defaults (checked for every such `N` by a unit test), so [`Params::defaults`] skips the
/// stability analysis there.
pub const PAPER_STEP_STABLE_UP_TO: usize = 64;

/// The largest step of the series 1, 2, 5 × 10^k (s) not above `limit` (s).
pub fn step_below(limit: f64) -> f64 {
    let k = libm::log10(limit).floor() as i32;
    // written as decimal literals so that e.g. 5e-6 is the double nearest to 5·10⁻⁶
    let step = |m: u32, k: i32| {
        format!("{m}e{k}")
            .parse::<f64>()
            .unwrap_or(f64::MIN_POSITIVE)
    };
    [5, 2, 1]
        .into_iter()
        .map(|m| step(m, k))
        .find(|&h| h <= limit)
        .unwrap_or_else(|| step(5, k - 1))
}

/// Refuses a structure size outside `2..=MAX_LINKS`.
pub fn check_links(n: usize) -> Result<(), ParamError> {
    if n < 2 {
        Err(ParamError::TooFewLinks(n))
    } else if n > MAX_LINKS {
        Err(ParamError::TooManyLinks(n))
    } else {
        Ok(())
    }
}

/// FMU name of start coordinate `i` of `q` (0-based): `y_l_start`, `theta_1_start`,
/// `alpha_start[i−1]`.
pub fn q_start_name(i: usize) -> String {
    match i {
        0 => "y_l_start".to_string(),
        1 => "theta_1_start".to_string(),
        _ => format!("alpha_start[{}]", i - 1),
    }
}

/// MODEL.md's design rule for `N ≠ 6`: `M0_i = T* d_i + m g d_i²/(2 l)`, `d_i = (N − i) l` (N m).
pub fn default_preloads(n: usize, l: f64, m: f64, g: f64) -> Vec<f64> {
    (1..n)
        .map(|i| {
            let d = (n - i) as f64 * l;
            DESIGN_YIELD_LOAD * d + m * g * d * d / (2.0 * l)
        })
        .collect()
}

/// The admissible range of one real parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
}

impl Rule {
    /// Checks `value` against the rule; the error carries `name`.
    pub fn check(self, name: String, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError::NotFinite { name, value });
        }
        match self {
            Rule::Positive if value <= 0.0 => Err(ParamError::NotPositive { name, value }),
            Rule::NonNegative if value < 0.0 => Err(ParamError::Negative { name, value }),
            _ => Ok(()),
        }
    }
}

/// Why a set of parameters was refused; [`ParamError::name`] gives the parameter's FMU name.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// `N < 2`: a beam needs two links and one joint.
    TooFewLinks(usize),
    /// `N > MAX_LINKS`.
    TooManyLinks(usize),
    /// A per-joint or per-coordinate vector has the wrong length.
    WrongLength {
        /// Parameter family.
        name: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// NaN or ±inf.
    NotFinite {
        /// Parameter name, e.g. `M0[2]`.
        name: String,
        /// The value given.
        value: f64,
    },
    /// Must be > 0.
    NotPositive {
        /// Parameter name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// Must be ≥ 0.
    Negative {
        /// Parameter name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// `h_int` beyond the RK4 stability limit of the stiffest mode (s).
    StepTooLarge {
        /// The value given (s).
        h_int: f64,
        /// The largest stable step (s), from the stiffest mode at `alpha = 0`.
        limit: f64,
    },
    /// `m`, `J` and `l` are each valid but the node mass matrix (link k adds
    /// `[[a+b, a−b], [a−b, a+b]]`, `a = m/4`, `b = J/l²`) has a pivot that is not finite and
    /// positive in double precision: a term overflows, or one swamps the other so far that the
    /// mass of a motion (the beam's translation `a`, or its links' rotation `b`) is lost to
    /// round-off.
    MassSingular {
        /// The parameter of the dominant term: `m` when `m/4 ≥ J/l²`, else `J`, or `l` when
        /// `l²` is below the normal range.
        name: &'static str,
        /// Link mass (kg), as given.
        m: f64,
        /// Link inertia (kg m²).
        j: f64,
        /// Link length (m).
        l: f64,
    },
}

impl ParamError {
    /// FMU name of the offending parameter (`N` for the structure size).
    pub fn name(&self) -> &str {
        match self {
            ParamError::TooFewLinks(_) | ParamError::TooManyLinks(_) => "N",
            ParamError::WrongLength { name, .. } => name,
            ParamError::NotFinite { name, .. }
            | ParamError::NotPositive { name, .. }
            | ParamError::Negative { name, .. } => name,
            ParamError::StepTooLarge { .. } => "h_int",
            ParamError::MassSingular { name, .. } => name,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::TooFewLinks(n) => {
                write!(f, "N = {n}: the structure needs at least 2 links (1 joint)")
            }
            ParamError::TooManyLinks(n) => {
                write!(
                    f,
                    "N = {n}: more than the {MAX_LINKS} links this model accepts"
                )
            }
            ParamError::WrongLength {
                name,
                expected,
                got,
            } => write!(f, "{name} has {got} entries, expected {expected}"),
            ParamError::NotFinite { name, value } => {
                write!(f, "{name} = {value}: must be a finite number")
            }
            ParamError::NotPositive { name, value } => {
                write!(f, "{name} = {value}: must be > 0")
            }
            ParamError::Negative { name, value } => write!(f, "{name} = {value}: must be >= 0"),
            ParamError::StepTooLarge { h_int, limit } => write!(
                f,
                "h_int = {h_int:e} s exceeds the RK4 stability limit {limit:.3e} s of the stiffest \
                 mode (joint stiffness 2 M0 f/pi + k at alpha = 0); choose h_int <= {limit:.3e} s"
            ),
            ParamError::MassSingular { name, m, j, l } => write!(
                f,
                "{name}: m = {m:e} kg, J = {j:e} kg m^2, l = {l:e} m give a node mass matrix \
                 (m/4 = {:e} kg, J/l^2 = {:e} kg) that is singular in double precision: both \
                 terms must be finite, above the subnormal range and not so far apart that the \
                 smaller is lost (a uniform rod has J/l^2 = m/12)",
                0.25 * m,
                j / (l * l)
            ),
        }
    }
}

impl std::error::Error for ParamError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_for_many_sizes() {
        for n in [2, 3, 6, 7, 50, 600] {
            let p = Params::defaults(n);
            p.validate().unwrap();
            assert_eq!(p.m0.len(), n - 1);
        }
    }

    #[test]
    fn design_rule_reproduces_table1_within_12_percent() {
        let rule = default_preloads(6, 0.1, 0.098, 9.81);
        for (r, t) in rule.iter().zip(TABLE1_M0) {
            // MODEL.md says "within 11 %"; joint 5 is 11.3 % off (0.346 vs 0.39 N m).
            assert!((r - t).abs() / t < 0.12, "rule {r} vs table {t}");
        }
    }

    #[test]
    fn each_bad_parameter_is_named() {
        type Case = (fn(&mut Params), &'static str);
        let cases: [Case; 21] = [
            (|p| p.n = 1, "N"),
            (|p| p.l = 0.0, "l"),
            (|p| p.m = -1.0, "m"),
            (|p| p.j = f64::NAN, "J"),
            (|p| p.c0 = -0.1, "c0"),
            (|p| p.g = f64::INFINITY, "g"),
            (|p| p.k[2] = 0.0, "k[3]"),
            (|p| p.m0[1] = -1.0, "M0[2]"),
            (|p| p.f[4] = 0.0, "f[5]"),
            (|p| p.h_int = 0.0, "h_int"),
            (|p| p.c_d = -1.0, "c_d"),
            (|p| p.m_d = 0.0, "m_d"),
            (|p| p.q_start[3] = f64::NAN, "alpha_start[2]"),
            (|p| p.k.pop().map(drop).unwrap_or(()), "k"),
            (|p| p.m_h = 0.0, "m_H"),
            (|p| p.k_h = -75e3, "K_H"),
            (|p| p.v_h = 0.0, "v_H"),
            (|p| p.d_h = -1e-3, "d_H"),
            (|p| p.alpha_stop[2] = -0.1, "alpha_stop[3]"),
            (|p| p.k_stop = -1.0, "k_stop"),
            (|p| p.alpha_stop.push(0.1), "alpha_stop"),
        ];
        for (mutate, name) in cases {
            let mut p = Params::defaults(6);
            mutate(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.name(), name, "{e}");
            assert!(e.to_string().contains(name.trim_end_matches(|c| c != '[')) || name == "N");
        }
        let mut p = Params::defaults(6);
        p.n = MAX_LINKS + 1;
        assert!(matches!(p.validate(), Err(ParamError::TooManyLinks(_))));
    }
}
