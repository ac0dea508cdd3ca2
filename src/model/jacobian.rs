//! Directional derivatives of the right-hand side: `J v = ∂f/∂x · δx + ∂f/∂u · δu` at a state
//! `x` with the mode frozen, analytic (no finite differences), O(N) and allocation-free — what
//! an implicit solver of an importer (Model Exchange, `providesDirectionalDerivative`) needs,
//! since the clamp's springs make the beam stiff.
//!
//! Each law contributes its tangent: the joints `M_i'(alpha_i) = 2 M0 f/(pi (1 + f² alpha²)) + k`
//! (Eq. 1), the dampers `c0`, the end stops `k_stop` where engaged, the ground springs, the
//! cable `k_d`, `c_d` while pulling, the contact `K_H` while compressed; the mass matrix is
//! constant, so `δa = M⁻¹ δQ`. The running maxima are observers (zero derivative). The robot
//! (issue 18, [`super::robot`]) moves the ground springs' anchor by `δy_R` and feels
//! `δF_base = −k_gnd_l (δp_0 − δy_R − δy_base)`; its drive's tangent is `m_R omega_R` on
//! `δv_cmd − δv_R` while linear, 0 while clipped, and everything of it is frozen once stopped.

use super::cable::CableRegime;
use super::chain::{Chain, Layout, Loads, Regimes};
use super::robot::{Drive, Phase};
use super::stops::StopRegime;

/// `out = J(x; loads, regimes) · dx + ∂f/∂u · du`: the derivative of
/// [`Chain::derivative_in`] at `x` in the state direction `dx` and the input direction `du`
/// (same units as `x`, `ẋ` and [`Loads`]). `out` has the state's length.
pub fn directional_derivative(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: &Regimes,
    dx: &[f64],
    du: Loads,
    out: &mut [f64],
) {
    if chain.is_exact() {
        return super::exact::directional_derivative(chain, x, loads, regimes, dx, du, out);
    }
    let n = chain.links();
    let lay = Layout { n };
    let inv_l = chain.inv_l();
    let (p, v) = (&x[..=n], &x[lay.v()..lay.v() + n + 1]);
    let (dp, dv) = (&dx[..=n], &dx[lay.v()..lay.v() + n + 1]);
    let (out_pv, out_ext) = out.split_at_mut(lay.y_m());
    let (out_p, da) = out_pv.split_at_mut(n + 1);
    // δṗ = δv
    out_p.copy_from_slice(dv);
    // the tip's extra loads: the cable (Eq. 14 corrected) and the contact, regimes frozen
    let (mut dt_tip, mut dv_m, mut dissipation) = (du.t_r, 0.0, 0.0);
    if let Some(imp) = chain.impactor() {
        let (y_m, v_m) = (x[lay.y_m()], x[lay.v_m()]);
        let (dy_m, dvm) = (dx[lay.y_m()], dx[lay.v_m()]);
        let (e, e_dot) = (p[n] - y_m - imp.l_d, v[n] - v_m);
        let (de, de_dot) = (dp[n] - dy_m, dv[n] - dvm);
        // dissipation (F_d − k_d e) ė: c_d ė² pulling, −k_d e ė clipped
        let (df_d, d_diss) = match regimes.cable {
            CableRegime::Slack => (0.0, 0.0),
            CableRegime::Pulling => (
                imp.k_d * de + imp.c_d * de_dot,
                2.0 * imp.c_d * e_dot * de_dot,
            ),
            CableRegime::Clipped => (0.0, -imp.k_d * (de * e_dot + e * de_dot)),
        };
        dt_tip += df_d;
        dv_m = df_d / imp.m_d;
        dissipation = d_diss;
        out_ext[0] = dvm;
    } else {
        out_ext[0] = 0.0;
    }
    out_ext[1] = dv_m;
    let dv_h = match chain.contact() {
        Some(c) => {
            let df_c = if regimes.contact {
                c.k_h * (dp[n] - dx[lay.y_h()])
            } else {
                0.0
            };
            dt_tip += df_c;
            df_c / c.m_h
        }
        None => 0.0,
    };
    // δQ: s_i = (M_i'(alpha_i) δalpha_i + c0 δalpha_dot_i)/l through the stencil Eᵀ, and the
    // damper power's derivative 2 c0 Σ alpha_dot_i δalpha_dot_i
    let c0 = chain.c0();
    let stops = chain.stops();
    da.iter_mut().for_each(|q| *q = 0.0);
    let mut d_power = 0.0;
    for i in 1..n {
        let stencil = |y: &[f64]| (y[i + 1] - 2.0 * y[i] + y[i - 1]) * inv_l;
        let (alpha, d_alpha) = (stencil(p), stencil(dp));
        let (alpha_dot, d_alpha_dot) = (stencil(v), stencil(dv));
        let mut tangent = chain.joint(i - 1).stiffness(alpha);
        if stops.any() {
            tangent += match regimes.stops[i - 1] {
                StopRegime::Free => 0.0,
                StopRegime::Upper | StopRegime::Lower => stops.stiffness(i - 1, f64::INFINITY),
            };
        }
        let s = (tangent * d_alpha + c0 * d_alpha_dot) * inv_l;
        da[i - 1] -= s;
        da[i] += 2.0 * s;
        da[i + 1] -= s;
        d_power += 2.0 * c0 * alpha_dot * d_alpha_dot;
    }
    // ground springs about the anchor, and the anchor's own motion (Eq. 15)
    let g = chain.ground_springs();
    g.add_forces(dp[0], dp[1], inv_l, da);
    // the anchor is y_base + y_R with the robot on
    let d_anchor = match chain.robot() {
        Some(_) => Loads {
            y_base: du.y_base + dx[lay.y_r()],
            ..du
        },
        None => du,
    };
    g.add_base_forces(d_anchor, inv_l, da);
    // tip loads (Eq. 12, 14): T on the tip node, M_r on the last link
    let dmr = du.m_r * inv_l;
    da[n] -= dt_tip + dmr;
    da[n - 1] += dmr;
    chain.solve_mass(da);
    // the energy budget's quadratures
    let (omega_tip, d_omega_tip) = ((v[n] - v[n - 1]) * inv_l, (dv[n] - dv[n - 1]) * inv_l);
    out_ext[2] = d_power + dissipation;
    out_ext[3] = -loads.t_r * dv[n] - du.t_r * v[n] - loads.m_r * d_omega_tip - du.m_r * omega_tip;
    out_ext[4] = if chain.contact().is_some() {
        dx[lay.v_h()]
    } else {
        0.0
    };
    out_ext[5] = dv_h;
    out_ext[6..9].iter_mut().for_each(|d| *d = 0.0);
    // the robot: [v_R, (F_drive − F_base)/m_R, F_drive v_R, ramp, clocks]; ramp and clocks
    // have constant rates
    let robot = robot_tangent(chain, x, regimes, &|i| dx[i], du.y_base);
    out_ext[9..15].copy_from_slice(&robot);
}

/// The robot block's tangent `[δẏ_R, δv̇_R, δẆ_drive, 0, 0, 0]` at `x` in the state direction
/// `dx` (by index) and the anchor input's `du_y_base` (m), regimes frozen; zeros without the
/// robot or once stopped. The same in both kinematics: the robot sees the link only through
/// `F_base = −k_gnd_l (y_l − y_R − y_base)` and `y_l` is `x[0]` in both.
pub(crate) fn robot_tangent(
    chain: &Chain,
    x: &[f64],
    regimes: &Regimes,
    dx: &dyn Fn(usize) -> f64,
    du_y_base: f64,
) -> [f64; 6] {
    let lay = chain.layout();
    let mut out = [0.0; 6];
    if let Some(r) = chain.robot() {
        if regimes.robot.phase != Phase::Stopped {
            let s = chain.robot_state(x);
            let (k_gnd_l, _) = chain.ground();
            let d_f_base = -k_gnd_l * (dx(0) - dx(lay.y_r()) - du_y_base);
            let d_f_drive = match regimes.robot.drive {
                Drive::Linear => r.m_r * r.omega_r * (dx(lay.v_cmd()) - dx(lay.v_r())),
                Drive::High | Drive::Low => 0.0,
            };
            let f_drive = r.force_in(regimes.robot, &s, chain.reference().f_hold);
            out[0] = dx(lay.v_r());
            out[1] = (d_f_drive - d_f_base) / r.m_r;
            out[2] = d_f_drive * s.v_r + f_drive * dx(lay.v_r());
        }
    }
    out
}

/// The adjoint of [`directional_derivative`]: `dx = Jᵀ w` (the state part) and the input part
/// `(∂f/∂u)ᵀ w`, returned as [`Loads`], so that `⟨w, J·(d, du)⟩ = ⟨dx, d⟩ + ⟨du_out, du⟩` for
/// every direction. O(N), no allocation: `dx`'s velocity block holds `z = M⁻¹ w_v` (the mass
/// matrix is symmetric) until the velocities' gradient replaces it, node by node.
pub fn adjoint_derivative(
    chain: &Chain,
    x: &[f64],
    loads: Loads,
    regimes: &Regimes,
    w: &[f64],
    dx: &mut [f64],
) -> Loads {
    if chain.is_exact() {
        return super::exact::adjoint_derivative(chain, x, loads, regimes, w, dx);
    }
    let n = chain.links();
    let lay = Layout { n };
    let inv_l = chain.inv_l();
    let il2 = inv_l * inv_l;
    let (p, v) = (&x[..=n], &x[lay.v()..lay.v() + n + 1]);
    let (w_p, w_v) = (&w[..=n], &w[lay.v()..lay.v() + n + 1]);
    let w_ext = &w[lay.y_m()..];
    let (w_diss, w_work) = (w_ext[2], w_ext[3]);
    let (gx_pv, gx_ext) = dx.split_at_mut(lay.y_m());
    let (g_p, z) = gx_pv.split_at_mut(n + 1);
    gx_ext.iter_mut().for_each(|g| *g = 0.0);
    g_p.iter_mut().for_each(|g| *g = 0.0);
    // z = M⁻¹ w_v: the accelerations' weights carried back through the mass matrix, so that
    // ⟨w_v, δa⟩ = ⟨z, δQ⟩
    z.copy_from_slice(w_v);
    chain.solve_mass(z);
    // the tip force δT enters node N as −δT: weight −z_N (the cable and the contact add theirs)
    let lambda_tip = -z[n];
    let omega_tip = (v[n] - v[n - 1]) * inv_l;
    let g = chain.ground_springs();
    // inputs: T_r, M_r at the tip (and W_ext = −T_r v_N − M_r omega_tip); the anchor (Eq. 15,
    // q_0 += k_gnd_l y_base − r, q_1 += r, r = k_gnd_r theta_base/l)
    let du = Loads {
        t_r: lambda_tip - v[n] * w_work,
        m_r: (z[n - 1] - z[n]) * inv_l - omega_tip * w_work,
        y_base: g.k_gnd_l * z[0],
        theta_base: g.k_gnd_r * (z[1] - z[0]) * inv_l,
    };
    let mut du = du;
    // the robot: its anchor (as y_base) and its own rates, with weights w_ext[9..12]
    if let Some(r) = chain.robot() {
        gx_ext[9] = g.k_gnd_l * z[0];
        if regimes.robot.phase != Phase::Stopped {
            let s = chain.robot_state(x);
            let (w_y, w_v, w_w) = (w_ext[9], w_ext[10], w_ext[11]);
            let f_drive = r.force_in(regimes.robot, &s, chain.reference().f_hold);
            // ∂F_drive/∂v_cmd = −∂F_drive/∂v_R = m_R omega_R while linear
            let gain = match regimes.robot.drive {
                Drive::Linear => r.m_r * r.omega_r,
                Drive::High | Drive::Low => 0.0,
            };
            // F_base = −k_gnd_l (p_0 − y_R − y_base) enters dv_R as −F_base/m_R
            let w_f_base = -w_v / r.m_r;
            g_p[0] += -g.k_gnd_l * w_f_base;
            gx_ext[9] += g.k_gnd_l * w_f_base;
            du.y_base += g.k_gnd_l * w_f_base;
            // F_drive enters dv_R as F/m_R and dW_drive as F v_R
            let w_f_drive = w_v / r.m_r + w_w * s.v_r;
            gx_ext[10] = w_y - gain * w_f_drive + w_w * f_drive;
            gx_ext[12] = gain * w_f_drive;
        }
    }
    // the joints' springs: s_i = M_i' alpha_i(dp)/l enters ⟨z, δQ⟩ as −sigma_i(z) s_i, sigma
    // the stencil y_{i+1} − 2 y_i + y_{i−1}: the stencil's transpose of −M_i' sigma_i(z)/l²
    let stops = chain.stops();
    for i in 1..n {
        let sigma_z = z[i + 1] - 2.0 * z[i] + z[i - 1];
        let alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * inv_l;
        let mut tangent = chain.joint(i - 1).stiffness(alpha);
        if stops.any() {
            tangent += match regimes.stops[i - 1] {
                StopRegime::Free => 0.0,
                StopRegime::Upper | StopRegime::Lower => stops.stiffness(i - 1, f64::INFINITY),
            };
        }
        let c = -tangent * sigma_z * il2;
        g_p[i - 1] += c;
        g_p[i] -= 2.0 * c;
        g_p[i + 1] += c;
    }
    // the ground springs about the anchor: q_0 += r − k_gnd_l p_0, q_1 −= r, r = k_gnd_r Δp/l²
    let r = g.k_gnd_r * (z[0] - z[1]) * il2;
    g_p[0] += -r - g.k_gnd_l * z[0];
    g_p[1] += r;
    // the cable: F_d acts on the tip (weight lambda_tip) and the drop mass (w_ext[1]/m_d),
    // its dissipation on E_diss; δe = δp_N − δy_m, δė = δv_N − δv_m
    let mut g_v_tip = 0.0;
    if let Some(imp) = chain.impactor() {
        let (e, e_dot) = (p[n] - x[lay.y_m()] - imp.l_d, v[n] - x[lay.v_m()]);
        let lambda_f = lambda_tip + w_ext[1] / imp.m_d;
        let (w_e, w_e_dot) = match regimes.cable {
            CableRegime::Slack => (0.0, 0.0),
            CableRegime::Pulling => (
                lambda_f * imp.k_d,
                lambda_f * imp.c_d + w_diss * 2.0 * imp.c_d * e_dot,
            ),
            CableRegime::Clipped => (-w_diss * imp.k_d * e_dot, -w_diss * imp.k_d * e),
        };
        g_p[n] += w_e;
        gx_ext[0] = -w_e;
        g_v_tip += w_e_dot;
        gx_ext[1] = w_ext[0] - w_e_dot; // ẏ_m = v_m
    }
    // the contact: F_c = K_H (y_tip − y_H) on the tip and the body (w_ext[5]/m_H)
    if let Some(c) = chain.contact() {
        if regimes.contact {
            let lambda_c = (lambda_tip + w_ext[5] / c.m_h) * c.k_h;
            g_p[n] += lambda_c;
            gx_ext[4] = -lambda_c;
        }
        gx_ext[5] = w_ext[4]; // ẏ_H = v_H
    }
    // the velocities: the dampers c0 alpha_i(dv)/l (weight −sigma_i(z)/l, as the springs) and
    // E_diss's power 2 c0 alpha_dot_i alpha_i(dv), the same stencil's transpose of
    // c_i = (−c0 sigma_i(z) + 2 c0 alpha_dot_i w_diss l)/l². z is overwritten by the gradient
    // one node behind the joint being read: node i − 1 is complete once joint i is added, and
    // z_{i−1}, z_i are kept in a rolling window
    let c0 = chain.c0();
    let (mut z_prev, mut z_cur) = (z[0], z[1]); // z_{i−1}, z_i
    let (mut pending_prev, mut pending_cur) = (0.0, 0.0); // nodes i − 1, i so far
    for i in 1..n {
        let z_next = z[i + 1];
        let sigma_z = z_next - 2.0 * z_cur + z_prev;
        let alpha_dot = (v[i + 1] - 2.0 * v[i] + v[i - 1]) * inv_l;
        let c = (-c0 * sigma_z + 2.0 * c0 * alpha_dot * w_diss / inv_l) * il2;
        z[i - 1] = pending_prev + c;
        (pending_prev, pending_cur) = (pending_cur - 2.0 * c, c);
        (z_prev, z_cur) = (z_cur, z_next);
    }
    z[n - 1] = pending_prev;
    z[n] = pending_cur;
    let g_v = z;
    g_v.iter_mut().zip(w_p).for_each(|(g, wp)| *g += wp); // ṗ = v
                                                          // W_ext: −T_r v_N − M_r (v_N − v_{N−1})/l
    g_v[n] += g_v_tip - (loads.t_r + loads.m_r * inv_l) * w_work;
    g_v[n - 1] += loads.m_r * inv_l * w_work;
    du
}
