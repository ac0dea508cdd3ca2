//! Directional derivatives of the right-hand side: `J v = ∂f/∂x · δx + ∂f/∂u · δu` at a state
//! `x` with the mode frozen, analytic (no finite differences), O(N) and allocation-free — what
//! an implicit solver of an importer (Model Exchange, `providesDirectionalDerivative`) needs,
//! since the clamp's springs make the beam stiff.
//!
//! Each law contributes its tangent: the joints `M_i'(alpha_i) = 2 M0 f/(pi (1 + f² alpha²)) + k`
//! (Eq. 1), the dampers `c0`, the end stops `k_stop` where engaged, the ground springs, the
//! cable `k_d`, `c_d` while pulling, the contact `K_H` while compressed; the mass matrix is
//! constant, so `δa = M⁻¹ δQ`. The running maxima are observers (zero derivative).

use super::cable::CableRegime;
use super::chain::{Chain, Layout, Loads, Regimes};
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
    g.add_base_forces(du, inv_l, da);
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
}
