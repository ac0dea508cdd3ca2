//! Post-processing: everything a user reads off one state (Section 3.1 kinematics, Section 3.2
//! error analysis, energies). Computed in O(N), never on the integration hot path.

use super::chain::Chain;
use super::energy::Energies;
use super::loads::Loads;
use super::params::Kinematics;
use super::robot::Phase;

/// Largest link angle `|theta_k|` (rad) up to which the model's small-angle kinematics are
/// trusted (issue 11). The Fig. 8 error `eps_rel` (Section 3.2) there, measured
/// (tests/model_collision.rs): 2.72 % when every link has turned 0.4 rad (the worst case for a
/// given largest angle, `(theta − sin theta)/sin theta`), 1.81 % for the default beam bent
/// statically until its tip link reaches 0.4 rad (T_r = 5.44 N). A result whose `theta_max`
/// exceeds it is outside the model: flag it, never use it silently. The FMU exposes it as the
/// constant `theta_valid`.
pub const SMALL_ANGLE_VALIDITY: f64 = 0.4;

/// The largest `|theta_k|` (rad) the model in use is trusted to: [`SMALL_ANGLE_VALIDITY`] for
/// the paper's kinematics, the fold-back bound [`super::exact::FOLD_BACK`] (pi/2) for the exact
/// ones. The FMU's `theta_valid`.
pub fn theta_valid(kinematics: Kinematics) -> f64 {
    match kinematics {
        Kinematics::SmallAngle => SMALL_ANGLE_VALIDITY,
        Kinematics::Exact => super::exact::FOLD_BACK,
    }
}

/// The horizontal positions measured from the clamp (m) at state `x`: each link's barycentre
/// `x_k` and the tip `x_tip` — exact in the exact chain, the straight beam's `(k − ½) l` and
/// `N l` in the small-angle one (which has no horizontal motion).
pub fn horizontal(chain: &Chain, x: &[f64]) -> (Vec<f64>, f64) {
    let (n, l) = (chain.links(), chain.l());
    if chain.is_exact() {
        super::exact::horizontal(l, &x[..=n])
    } else {
        let xs = (1..=n).map(|k| (k as f64 - 0.5) * l).collect();
        (xs, n as f64 * l)
    }
}

/// All outputs at one instant. Angles in rad (counter-clockwise positive), heights in m (+y up),
/// torques in N m, forces in N, energies in J. Per-link vectors have `N` entries (link 1 at the
/// clamp), per-joint vectors `N − 1` (joint 1 at the clamp).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Left-end height `y_l = p_0` (m).
    pub y_l: f64,
    /// Absolute link angles `theta_k` (rad), Eq. 9.
    pub theta: Vec<f64>,
    /// Joint angles `alpha_i = theta_{i+1} − theta_i` (rad).
    pub alpha: Vec<f64>,
    /// Barycenter heights `y_k` of the links, small-angle (m), Eq. 6.
    pub y: Vec<f64>,
    /// Barycenter heights with exact trigonometry, `y_l + l Σ_{j<k} sin theta_j + (l/2) sin theta_k` (m).
    pub y_exact: Vec<f64>,
    /// Elastic joint torques `M_i(alpha_i)` of Eq. 1 (N m), damping excluded.
    pub m_joint: Vec<f64>,
    /// Tip height `y_tip = p_N` (m).
    pub y_tip: f64,
    /// Tip vertical velocity (m/s).
    pub v_tip: f64,
    /// Tip vertical acceleration under the current inputs (m/s²).
    pub a_tip: f64,
    /// Tip angle `theta_tip = theta_N` (rad).
    pub theta_tip: f64,
    /// Tip angular velocity (rad/s).
    pub omega_tip: f64,
    /// Cable force `F_d` (N), ≥ 0, pulling the tip down; 0 without the impactor.
    pub f_d: f64,
    /// Cable elongation `e = y_tip − y_m − L_d` (m); slack for `e ≤ 0`.
    pub cable_e: f64,
    /// Drop-mass height `y_m` (m).
    pub y_m: f64,
    /// Drop-mass velocity `v_m` (m/s).
    pub v_m: f64,
    /// Small-angle error of the last barycenter, `eps_n` (m), Section 3.2.
    pub eps_n: f64,
    /// Relative small-angle error `eps_n,rel` (–), Section 3.2; 0 for a straight beam.
    pub eps_rel: f64,
    /// Force the link puts on the robot through the clamp (N), **positive down** (like `T_r`).
    pub f_base: f64,
    /// Torque the link puts on the robot through the clamp (N m), **positive clockwise**.
    pub m_base: f64,
    /// Contact force of the body region `F_c` (N, ≥ 0), pushing the tip down; 0 without it.
    pub f_c: f64,
    /// Height of the body region `y_H` (m, +y up).
    pub y_h: f64,
    /// Velocity of the body region (m/s, +y up; it approaches at `−v_H`).
    pub v_h: f64,
    /// Running maximum of `F_c` since the start (N).
    pub f_c_max: f64,
    /// Running maximum of `|theta_k|` over the links since the start (rad).
    pub theta_max: f64,
    /// Running maximum of `|alpha_i|` over the joints since the start (rad).
    pub alpha_max: f64,
    /// Energies (J).
    pub energies: Energies,
    /// The robot at the clamp (issue 18; zeros and false without it).
    pub robot: RobotOutputs,
}

/// The robot's outputs (issue 18): SI units, +y toward the body region.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotOutputs {
    /// Position of the robot `y_R` (m), 0 at t = 0.
    pub y_r: f64,
    /// Velocity of the robot `v_R_now` (m/s); 0 while the brakes hold it.
    pub v_r_now: f64,
    /// Drive force `F_drive` (N, +y): `F_hold + clip(m_R omega_R (v_cmd − v_R_now), ±F_R_max)`;
    /// 0 once stopped (the brakes hold the robot).
    pub f_drive: f64,
    /// Whether a contact has been detected.
    pub detected: bool,
    /// Time of detection (s), 0 until detected.
    pub t_detect: f64,
    /// Whether the brakes hold the robot.
    pub stopped: bool,
    /// Travel since t = 0, `y_R(t) − y_R(0)` (m).
    pub d_r: f64,
    /// The contact force while the brakes hold the robot (N), 0 before: at the end of a long
    /// enough run, the residual clamping force.
    pub f_c_end: f64,
    /// Work done by the drive so far `W_drive` (J).
    pub w_drive: f64,
}

impl Outputs {
    /// Computes every output at state `x` under `loads` (see [`Chain`] for the layout).
    pub fn compute(chain: &Chain, x: &[f64], loads: Loads) -> Outputs {
        let n = chain.links();
        let lay = chain.layout();
        let l = chain.l();
        let (p, v) = (&x[..=n], &x[lay.v()..lay.v() + n + 1]);
        let exact = chain.is_exact();
        let theta: Vec<f64> = if exact {
            // the exact chain's state holds the angles themselves (super::exact)
            p[1..].to_vec()
        } else {
            (1..=n).map(|k| (p[k] - p[k - 1]) / l).collect()
        };
        let alpha: Vec<f64> = (1..n).map(|i| theta[i] - theta[i - 1]).collect();
        let y = if exact {
            // the paper's heights (Eq. 6) at the exact chain's angles, so that eps_n compares
            // the paper's kinematics with the exact ones
            let mut at = p[0];
            theta
                .iter()
                .map(|&t| {
                    let y = at + 0.5 * l * t;
                    at += l * t;
                    y
                })
                .collect()
        } else {
            (1..=n).map(|k| 0.5 * (p[k - 1] + p[k])).collect()
        };
        let m_joint = alpha
            .iter()
            .enumerate()
            .map(|(i, &a)| chain.joint(i).torque(a))
            .collect();
        // Exact trigonometry (Section 3.2) and the error of the last barycenter.
        let mut y_exact = Vec::with_capacity(n);
        let (mut sum_sin, mut sum_err) = (0.0, 0.0);
        for &t in &theta {
            y_exact.push(p[0] + l * (sum_sin + 0.5 * libm::sin(t)));
            sum_sin += libm::sin(t);
            sum_err += libm::sin(t) - t;
        }
        let t_n = theta[n - 1];
        let eps_n = l * (sum_err - 0.5 * (libm::sin(t_n) - t_n));
        let denom = l * (sum_sin - 0.5 * libm::sin(t_n));
        let eps_rel = if denom != 0.0 { eps_n / denom } else { 0.0 };
        let mut dx = vec![0.0; lay.dim()];
        chain.derivative(x, loads, &mut dx);
        let cable = chain.cable(x);
        let (f_base, m_base) = chain.base_reaction(x, loads);
        let robot = match chain.robot() {
            Some(_) => {
                let phase = chain.robot_regime(x, loads).phase;
                let stopped = phase == Phase::Stopped;
                let detected = phase != Phase::Moving;
                let c_r = x[lay.c_r()];
                RobotOutputs {
                    y_r: x[lay.y_r()],
                    v_r_now: if stopped { 0.0 } else { x[lay.v_r()] },
                    f_drive: chain.drive_force(x, loads),
                    detected,
                    t_detect: if detected { x[lay.t_r()] - c_r } else { 0.0 },
                    stopped,
                    d_r: x[lay.y_r()],
                    f_c_end: if stopped { chain.contact_force(x) } else { 0.0 },
                    w_drive: x[lay.w_drive()],
                }
            }
            None => RobotOutputs::default(),
        };
        let (y_tip, v_tip) = chain.tip(x);
        Outputs {
            robot,
            f_base,
            m_base,
            f_c: chain.contact_force(x),
            y_h: x[lay.y_h()],
            v_h: x[lay.v_h()],
            f_c_max: x[lay.f_c_max()],
            theta_max: x[lay.theta_max()],
            alpha_max: x[lay.alpha_max()],
            y_l: p[0],
            y_tip,
            v_tip,
            a_tip: chain.tip_acceleration(x, &dx),
            theta_tip: t_n,
            omega_tip: if exact { v[n] } else { (v[n] - v[n - 1]) / l },
            f_d: cable.f_d,
            cable_e: cable.e,
            y_m: x[lay.y_m()],
            v_m: x[lay.v_m()],
            eps_n,
            eps_rel,
            energies: chain.energies_at(x, loads),
            theta,
            alpha,
            y,
            y_exact,
            m_joint,
        }
    }
}
