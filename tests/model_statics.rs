//! Statics: the Newton solver against the closed forms of MODEL.md, the yield loads against the
//! knee of the numerical sweep, mirror symmetry at g = 0 and the stiff-to-compliant transition.

mod model_support;

use model_support::max_abs_diff;
use sstruct::model::chain::Chain;
use sstruct::model::dense::q_from_nodes;
use sstruct::model::statics::{self, bending_moment, closed_form, equilibrium, yield_loads};
use sstruct::{Loads, Params, Simulation};
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

fn params(n: usize, g: f64) -> Params {
    Params {
        g,
        ..Params::defaults(n)
    }
}

/// Equilibrium coordinates `q` from Newton.
fn newton_q(chain: &Chain, loads: Loads) -> (Vec<f64>, Vec<f64>) {
    let sol = equilibrium(chain, loads, None).unwrap();
    (q_from_nodes(&sol.p, chain.l()), sol.p)
}

/// Newton agrees with the decoupled closed forms over a sweep of both signs of `T_r`, three
/// `M_r`, with and without gravity, at N = 2, 6, 50.
///
/// Tolerance. The closed form is exact for the linear model, so only rounding separates them.
/// (1) Newton in node heights ends at a backward error of the node heights' own rounding,
/// `ε ‖p‖∞`; through the stiffest joint (`K_max = max 2 M0 f/pi + k`) that is a torque error of
/// up to `ε K_max ‖p‖∞/l`, which a joint of tangent stiffness `K_i` turns into
/// `Δalpha_i = ε (‖p‖∞/l) K_max/K_i` (the ground springs likewise, with `K = k_gnd_r` for
/// `theta_1` and `k_gnd_l l` for `y_l`). (2) Reading `q` back from the node heights costs the
/// second difference `(p_{i+1} − 2p_i + p_{i−1})/l`, ≤ 4ε ‖p‖∞/l, and the closed form's own
/// inverse of Eq. 1 is good to a few ε of `|alpha|`. Each term gets a factor 4 of margin.
#[test]
fn newton_matches_closed_form_over_a_load_sweep() {
    for n in [2usize, 6, 50] {
        for g in [0.0, 9.81] {
            let p = params(n, g);
            let chain = Chain::new(&p).unwrap();
            let k_max = (0..p.joints())
                .map(|i| p.joint(i).max_stiffness())
                .fold(0.0f64, f64::max);
            let mut worst = 0.0f64;
            for m_r in [0.0, 0.07, -0.15] {
                for j in -20..=20 {
                    let loads = Loads::tip(2.0 * 2.977 * j as f64 / 20.0, m_r);
                    let (q, nodes) = newton_q(&chain, loads);
                    let exact = closed_form(&p, loads);
                    let p_l = nodes.iter().fold(0.0f64, |a, b| a.max(b.abs())) / p.l;
                    let q_max = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                    for k in 0..q.len() {
                        let stiffness = match k {
                            0 => p.k_gnd_l * p.l,
                            1 => p.k_gnd_r,
                            _ => p.joint(k - 2).stiffness(exact[k]),
                        };
                        let tol = 4.0 * EPS * (p_l + q_max) + 4.0 * EPS * p_l * k_max / stiffness;
                        let err = (q[k] - exact[k]).abs();
                        assert!(
                            err <= tol,
                            "N = {n}, g = {g}, {loads:?}, q[{k}]: |Δq| = {err:e} > {tol:e}"
                        );
                        worst = worst.max(err / tol);
                    }
                }
            }
            println!("N = {n}, g = {g}: max |Δq|/tolerance = {worst:.3}");
        }
    }
}

/// Joint angle `alpha_i` (1-based joint) at equilibrium under tip load `t_r`.
fn alpha_at(chain: &Chain, i: usize, t_r: f64, m_r: f64) -> f64 {
    newton_q(chain, Loads::tip(t_r, m_r)).0[i + 1]
}

/// Each joint's analytic yield load agrees with the knee of the numerical `alpha_i(T_r)` curve,
/// found by intersecting its tangent lines well below (|Mb_i| = M0/2) and well above
/// (|Mb_i| = 3 M0/2) the knee; slopes by central differences of Newton solutions.
///
/// Tolerance. With `mu = |Mb_i|`, the lower tangent reaches `alpha ≈ (1 + pi/2)/f ≤ 3/f` at
/// `mu = M0` (the atan's stiff zone has slope ≈ pi/(M0 f) there), so the knee moves by
/// `≤ 3 k/f`; the upper tangent sits on the atan's tail `M ≈ M0 − 2 M0/(pi f alpha) + k alpha`,
/// whose offset and extra slope `2 M0/(pi f alpha²)` move the intersection by
/// `≤ 4 M0/(pi f alpha_b)`, `alpha_b ≈ M0/(2k)`. In units of the joint's own scale these are
/// `≈ 1.6 k/(2 M0 f/pi)` each; the bound in load is their sum over the lever arm `d_i`.
#[test]
fn yield_loads_match_the_knee_of_the_newton_sweep() {
    for (n, g, m_r) in [
        (6usize, 9.81, 0.0),
        (6, 0.0, 0.0),
        (6, 9.81, 0.2),
        (4, 9.81, -0.1),
    ] {
        let p = params(n, g);
        let chain = Chain::new(&p).unwrap();
        for y in yield_loads(&p, m_r) {
            let i = y.joint;
            let law = p.joint(i - 1);
            let d = (n - i) as f64 * p.l;
            let rest = bending_moment(&p, i, Loads::tip(0.0, m_r));
            for (side, t_yield) in [(1.0, y.down), (-1.0, y.up)] {
                // the load at which |Mb_i| = frac M0 on this side
                let t_of = |frac: f64| (side * frac * law.m0 - rest) / d;
                let tangent = |t: f64| {
                    let dt = 1e-4 * law.m0 / d;
                    let slope = (alpha_at(&chain, i, t + dt, m_r)
                        - alpha_at(&chain, i, t - dt, m_r))
                        / (2.0 * dt);
                    (alpha_at(&chain, i, t, m_r), slope)
                };
                let (ta, tb) = (t_of(0.5), t_of(1.5));
                let ((aa, sa), (ab, sb)) = (tangent(ta), tangent(tb));
                let knee = (ab - aa + sa * ta - sb * tb) / (sa - sb);
                let alpha_b = law.m0 / (2.0 * law.k);
                let tol = (3.0 * law.k / law.f + 4.0 * law.m0 / (PI * law.f * alpha_b)) / d;
                let err = (knee - t_yield).abs();
                assert!(
                    err <= tol,
                    "N = {n}, g = {g}, M_r = {m_r}, joint {i}, side {side}: knee {knee} N vs \
                     yield {t_yield} N (err {err:e} > {tol:e})"
                );
                // and the knee is real: the slope grows by the ratio of the tangent stiffnesses
                let ratio = sb / sa;
                let expect = law.stiffness(aa) / law.stiffness(ab);
                assert!(
                    (ratio / expect - 1.0).abs() < 0.05,
                    "slope ratio {ratio} vs {expect}"
                );
                if n == 6 && g > 0.0 && m_r == 0.0 {
                    println!(
                        "joint {i} side {side:+}: yield {t_yield:.4} N, knee {knee:.4} N, \
                         |Δ| = {err:.2e} ≤ {tol:.2e}"
                    );
                }
            }
        }
    }
}

/// With g = 0 the model is odd in the loads: the equilibrium under `(−T_r, −M_r)` is the mirror
/// of that under `(T_r, M_r)`. Every operation of the force evaluation and of Newton commutes
/// with negation in IEEE arithmetic (atan is odd), so the mirror is exact; 2ε ‖p‖∞ of margin
/// covers a libm whose atan were odd only to an ulp.
#[test]
fn static_response_is_mirror_symmetric_without_gravity() {
    for n in [2usize, 6, 50] {
        let chain = Chain::new(&params(n, 0.0)).unwrap();
        for (t_r, m_r) in [(0.3, 0.0), (2.0, 0.1), (5.0, -0.2), (12.0, 0.0)] {
            let (_, up) = newton_q(&chain, Loads::tip(t_r, m_r));
            let (_, down) = newton_q(&chain, Loads::tip(-t_r, -m_r));
            let mirror: Vec<f64> = down.iter().map(|v| -v).collect();
            let scale = up.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            assert!(scale > 0.0);
            assert!(max_abs_diff(&up, &mirror) <= 2.0 * EPS * scale);
        }
    }
}

/// The dynamic response to a step `(T_r, M_r)` from rest at g = 0 is the mirror of the response
/// to `(−T_r, −M_r)`, the dissipated energy and the external work are equal, for 0.3 s through
/// every joint's knee (at g = 0 they yield at 3.9–5.4 N; exact for the same reason as the static mirror).
#[test]
fn dynamic_response_is_mirror_symmetric_without_gravity() {
    let p = params(6, 0.0);
    let loads = Loads::tip(7.0, 0.1);
    let run = |l: Loads| {
        let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
        sim.set_loads(l);
        let mut traj = Vec::new();
        for k in 1..=30 {
            sim.advance_to(k as f64 * 1e-2).unwrap();
            traj.push(sim.state().to_vec());
        }
        traj
    };
    let (up, down) = (run(loads), run(Loads::tip(-7.0, -0.1)));
    let lay = Chain::new(&p).unwrap().layout();
    let mut max_tip = 0.0f64;
    for (a, b) in up.iter().zip(&down) {
        let motion = lay.y_m();
        let scale = a[..motion].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..motion {
            assert!(
                (a[k] + b[k]).abs() <= 2.0 * EPS * scale,
                "state {k}: {} vs {}",
                a[k],
                b[k]
            );
        }
        for k in [lay.e_diss(), lay.w_ext()] {
            assert!((a[k] - b[k]).abs() <= 2.0 * EPS * a[k].abs());
        }
        max_tip = max_tip.max(a[p.n].abs());
    }
    assert!(
        max_tip > 0.05,
        "the beam must pass the knee (tip moved {max_tip} m)"
    );
}

/// Below the preload the beam is stiff, above it compliant (Fig. 11): the tip compliance
/// d(deflection)/dT_r for tiny loads is ≥ 100× smaller than past every joint's yield load, and
/// each matches its series-spring value `Σ d_i²/K_i + (N l)²/k_gnd_r + 1/k_gnd_l` with `K_i`
/// the tangent stiffness of Eq. 1 at the operating point (closed-form angles at the interval's
/// mid load): `≈ 2 M0_i f/pi + k_i` below (less where gravity already bends the joint into the
/// atan's shoulder), `≈ k_i` above. Within 1 %: the secant over the interval differs from the
/// tangent by the curvature of the atan over it.
#[test]
fn stiff_below_the_preload_compliant_above() {
    for g in [9.81, 0.0] {
        let p = params(6, g);
        let chain = Chain::new(&p).unwrap();
        let t_star = yield_loads(&p, 0.0)
            .iter()
            .fold(0.0f64, |a, y| a.max(y.down));
        let loads = [0.0, 0.05, 1.5 * t_star, 2.0 * t_star];
        let curve = statics::stiffness_curve(&chain, &loads, 0.0).unwrap();
        let secant = |a: usize| {
            (curve[a + 1].deflection - curve[a].deflection) / (curve[a + 1].t_r - curve[a].t_r)
        };
        let (below, above) = (secant(0), secant(2));
        let series = |t_r: f64| {
            let q = closed_form(&p, Loads::tip(t_r, 0.0));
            let n = p.n as f64;
            let mut c = 1.0 / p.k_gnd_l + (n * p.l).powi(2) / p.k_gnd_r;
            for i in 1..p.n {
                let k = p.joint(i - 1).stiffness(q[i + 1]);
                c += ((p.n - i) as f64 * p.l).powi(2) / k;
            }
            -c // T_r > 0 pushes the tip down
        };
        let (s_below, s_above) = (series(0.025), series(1.75 * t_star));
        println!(
            "g = {g}: compliance below {below:.4e} m/N (series {s_below:.4e}), above \
             {above:.4e} m/N (series {s_above:.4e}), ratio {:.0}",
            above / below
        );
        assert!(above / below >= 100.0);
        assert!((below / s_below - 1.0).abs() < 0.01);
        assert!((above / s_above - 1.0).abs() < 0.01);
    }
}

/// A design the preload optimizer drew (issue 18's robot study): strongly preloaded middle
/// joints (25 and 13 N m beside 0.4 N m), the study's stiff clamp and end stops. Newton reaches
/// a residual of a few 1e-12 N and then takes steps that each lower it by a rounding error
/// without ever passing the step-size test; it used to spend its budget and refuse the design.
/// At the budget's end a residual at rounding level (1e-9 of the applied forces, the test of a
/// stalled line search) is converged: the equilibrium is found, and it is one (forces checked).
#[test]
fn a_residual_at_rounding_level_is_converged_when_the_budget_ends() {
    let mut p = Params::defaults(6);
    p.m0 = vec![1.17167347, 3.26100136, 25.28138539, 12.78381746, 0.43760368];
    p.k_gnd_l = 1e9;
    p.k_gnd_r = 1e7;
    p.alpha_stop = vec![0.05; 5];
    p.k_stop = 1e4;
    let chain = Chain::new(&p).unwrap();
    let sol = equilibrium(&chain, Loads::default(), None).expect("the equilibrium");
    // the residual against the applied forces: 6 links' weight, 5.8 N
    let weight = 6.0 * p.m * p.g;
    assert!(sol.residual <= 1e-9 * weight, "{sol:?}");
    let mut q = vec![0.0; 7];
    chain.forces(&sol.p, &[0.0; 7], 0.0, 0.0, &mut q);
    chain.add_base_forces(Loads::default(), &mut q);
    assert!(q.iter().all(|f| f.abs() <= 1e-9 * weight), "{q:?}");
    // and the FMU's initialisation takes it (at a substep below this stiff clamp's limit)
    p.h_int = 2e-6;
    Simulation::new(p, Loads::default(), 0.0).expect("initialised");
}
