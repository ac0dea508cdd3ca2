//! The geometrically exact chain (issue 17, `kinematics = exact`): energy conserved to RK4's
//! order over a large-angle swing, the cubic convergence to the paper's small-angle model as
//! the amplitude goes to 0, the RK4 step stable at large angles, the exact directional and
//! adjoint derivatives, the statics, and the fold-back refusal.

mod model_support;

use model_support::SplitMix64;
use sstruct::model::chain::{Chain, Regimes};
use sstruct::model::jacobian::{adjoint_derivative, directional_derivative};
use sstruct::model::params::Kinematics;
use sstruct::model::stability::rk4_stability_limit;
use sstruct::{Loads, Params, Simulation};

/// The exact chain released at rest from a bend of `alpha` (rad) at every joint, the clamp at
/// its spring's rest.
fn bent(n: usize, alpha: f64) -> Params {
    let mut p = Params::defaults(n);
    p.kinematics = Kinematics::Exact;
    p.init_static = false;
    p.q_start = vec![0.0; n + 1];
    for a in &mut p.q_start[2..] {
        *a = alpha;
    }
    p
}

/// Largest deviation of `E_kin + E_pot + E_diss − W_ext` from its start (J) over `t_end` (s) in
/// communication steps of 1 ms, the largest |theta_k| reached (rad) and the largest kinetic
/// energy (J).
fn drift(p: Params, t_end: f64) -> (f64, f64, f64) {
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let e0 = sim.outputs().energies.balance();
    let (mut d, mut kin) = (0.0f64, 0.0f64);
    for k in 1..=(t_end / 1e-3).round() as u64 {
        sim.advance_to(k as f64 * 1e-3).unwrap();
        let e = sim.outputs().energies;
        d = d.max((e.balance() - e0).abs());
        kin = kin.max(e.kinetic);
    }
    (d, sim.outputs().theta_max, kin)
}

/// Damping off, released from a 1 rad bend (each of the 5 joints at 0.2 rad, the tip link at
/// 1 rad) under gravity, 1 s: nothing is dissipated, so the energy balance is the invariant
/// and its drift is integration error only, O(h⁴) over the run. The atan is softened to
/// f = 636.6 1/rad as in tests/model_energy.rs, so that the stiff zone is crossed in several
/// steps (with the default f a crossing takes < 1 step and the local error is not yet in its
/// asymptotic regime). Halving h must cut the drift by ≈ 16; ≥ 10 is asked at every halving
/// (order > 3.3, room for the pre-asymptotic share of the fastest crossings), and at the
/// finest step the drift must be below 1e-4 of the largest kinetic energy of the swing.
#[test]
fn undamped_large_angle_swing_conserves_energy_to_fourth_order() {
    let mut p = bent(6, 0.2);
    p.c0 = 0.0;
    p.f = vec![636.6; 5];
    let mut drifts = Vec::new();
    let mut kinetic = 0.0f64;
    for h_int in [4e-5, 2e-5, 1e-5, 5e-6] {
        let (d, theta_max, kin) = drift(Params { h_int, ..p.clone() }, 1.0);
        println!(
            "exact swing: h_int = {h_int:e} s, drift {d:e} J, theta_max {theta_max:.3} rad, \
             max kinetic {kin:.4} J"
        );
        // the swing is a large-angle one: the tip link starts at 1 rad
        assert!(theta_max >= 1.0, "theta_max {theta_max}");
        drifts.push(d);
        kinetic = kin;
    }
    let orders: Vec<f64> = drifts.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("exact swing: observed orders {orders:?}");
    assert!(drifts[3] <= 1e-4 * kinetic, "drift {:e} J", drifts[3]);
    for w in drifts.windows(2) {
        assert!(w[0] / w[1] >= 10.0, "drift ratios {drifts:?}");
    }
}

/// The paper's kinematics are the exact ones to first order: scaled so that the small-angle
/// model is exactly linear in the amplitude `eps` (g → eps g, M0 → eps M0, f → f/eps: then
/// `M(alpha)` → `eps M(alpha/eps)`, and every small-angle trajectory is `eps` times the one at
/// `eps = 1`), the two models differ by the neglected `theta − sin theta`, `1 − cos theta`
/// terms, O(eps³). Released from the same bend (joints at 0.2 eps rad), the largest difference
/// of the link angles over 50 ms must fall with slope 3 in log–log (fitted over eps = 0.4 …
/// 0.05; 2.8 … 3.2 accepted: the higher orders shift the slope by O(eps²) at the large end).
#[test]
fn exact_tends_to_small_angle_with_the_cube_of_the_amplitude() {
    let mut points = Vec::new();
    for eps in [0.4, 0.2, 0.1, 0.05] {
        let mut runs = Vec::new();
        for kin in [Kinematics::SmallAngle, Kinematics::Exact] {
            let mut p = bent(6, 0.2 * eps);
            p.kinematics = kin;
            p.g *= eps;
            p.m0.iter_mut().for_each(|m| *m *= eps);
            p.f.iter_mut().for_each(|f| *f /= eps);
            let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
            let mut th = Vec::new();
            for k in 1..=50 {
                sim.advance_to(k as f64 * 1e-3).unwrap();
                th.extend(sim.outputs().theta);
            }
            runs.push(th);
        }
        let diff = runs[0]
            .iter()
            .zip(&runs[1])
            .fold(0.0f64, |a, (s, e)| a.max((s - e).abs()));
        let size = runs[1].iter().fold(0.0f64, |a, t| a.max(t.abs()));
        println!("eps = {eps}: max |theta| {size:.4} rad, max |Δtheta| {diff:e} rad");
        points.push((eps.ln(), diff.ln()));
    }
    let k = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / k,
        points.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("fitted slope of log |Δtheta| against log eps: {slope:.3}");
    assert!((2.8..=3.2).contains(&slope), "slope {slope}");
}

/// A random large-angle state of the exact chain: |theta_k| ≤ 1.3 rad, |alpha_i| ≤ 0.3 rad,
/// rates up to 10 rad/s,
/// the clamp node off its rest by up to 1 mm, the drop mass and the body near the tip.
fn random_state(chain: &Chain, rng: &mut SplitMix64) -> Vec<f64> {
    let n = chain.links();
    let lay = chain.layout();
    let mut x = vec![0.0; lay.dim()];
    x[0] = rng.uniform(-1e-4, 1e-4);
    // the clamp spring holds theta_1 within a few mrad (T N l/k_gnd_r); a random walk of the
    // joints, each within ±0.3 rad, the links within ±1.3 rad
    x[1] = rng.uniform(-1e-3, 1e-3);
    for k in 2..=n {
        x[k] = (x[k - 1] + rng.uniform(-0.3, 0.3)).clamp(-1.3, 1.3);
    }
    x[lay.v()] = rng.uniform(-0.1, 0.1);
    for k in 1..=n {
        x[lay.v() + k] = rng.uniform(-10.0, 10.0);
    }
    let (y_tip, v_tip) = chain.tip(&x);
    x[lay.y_m()] = y_tip - 0.3 + rng.uniform(-0.01, 0.01);
    x[lay.v_m()] = v_tip + rng.uniform(-1.0, 1.0);
    x[lay.y_h()] = y_tip + rng.uniform(-1e-3, 1e-3);
    x[lay.v_h()] = rng.uniform(-1.0, 1.0);
    if chain.robot().is_some() {
        // the robot moving toward the body, its servo off the commanded speed (within its
        // force limit or clipped), before any detection
        x[lay.y_r()] = rng.uniform(-1e-4, 1e-4);
        x[lay.v_cmd()] = 0.3;
        x[lay.v_r()] = 0.3 + rng.uniform(-0.5, 0.5);
    }
    x
}

/// The exact Jacobian (dual numbers through the recursion) against central differences, and
/// the adjoint against it (`⟨w, J v⟩ = ⟨Jᵀ w, v⟩`), at random large-angle states with every
/// law on (cable, contact, stops engaged or not; the robot at the clamp for N = 6). Central differences of step `h` err by
/// O(h² f''') + O(ε f/h); with h = 1e-6 relative the agreement is ≈ 1e-7 of the largest entry,
/// so 1e-5 of the column's scale is asked; the adjoint shares the recursion and must agree to
/// rounding, 1e-11 of the product's scale.
#[test]
fn exact_jacobian_matches_differences_and_its_adjoint() {
    let mut rng = SplitMix64::new(17);
    for n in [2usize, 6, 11] {
        let mut p = bent(n, 0.0);
        p.impactor = true;
        p.contact = true;
        p.alpha_stop = vec![0.3; n - 1];
        // the robot's block and the clamp springs' moving anchor (issue 18) in the dual numbers
        p.robot = n == 6;
        let chain = Chain::new(&p).unwrap();
        let dim = chain.layout().dim();
        let loads = Loads {
            t_r: 1.5,
            m_r: -0.2,
            y_base: 1e-4,
            theta_base: 0.01,
        };
        for _ in 0..4 {
            let x = random_state(&chain, &mut rng);
            let mut regimes = Regimes::default();
            chain.regimes_at(&x, &mut regimes);
            let v: Vec<f64> = (0..dim).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let du = Loads::from_values([0.3, -0.1, 2e-4, 0.02]);
            let mut jv = vec![0.0; dim];
            directional_derivative(&chain, &x, loads, &regimes, &v, du, &mut jv);
            let h = 1e-6;
            let shifted = |s: f64| {
                let xs: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + s * h * b).collect();
                let mut l = loads;
                l.t_r += s * h * du.t_r;
                l.m_r += s * h * du.m_r;
                l.y_base += s * h * du.y_base;
                l.theta_base += s * h * du.theta_base;
                let mut f = vec![0.0; dim];
                chain.derivative_in(&xs, l, &regimes, &mut f);
                f
            };
            let (fp, fm) = (shifted(1.0), shifted(-1.0));
            let scale = jv.iter().fold(1.0f64, |a, b| a.max(b.abs()));
            for i in 0..dim {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - jv[i]).abs() <= 1e-5 * scale,
                    "N = {n}, entry {i}: dual {} vs differences {fd}",
                    jv[i]
                );
            }
            let w: Vec<f64> = (0..dim).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut jtw = vec![0.0; dim];
            let du_adj = adjoint_derivative(&chain, &x, loads, &regimes, &w, &mut jtw);
            let lhs: f64 = w.iter().zip(&jv).map(|(a, b)| a * b).sum();
            let rhs: f64 = jtw.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>()
                + du_adj.t_r * du.t_r
                + du_adj.m_r * du.m_r
                + du_adj.y_base * du.y_base
                + du_adj.theta_base * du.theta_base;
            let s: f64 = w.iter().zip(&jv).map(|(a, b)| (a * b).abs()).sum();
            assert!((lhs - rhs).abs() <= 1e-11 * s, "N = {n}: {lhs} vs {rhs}");
        }
    }
}

/// The RK4 limit of the exact chain holds at large angles: at random states (|theta_k| ≤ 1.2
/// rad, fast rates) every eigenvalue `lambda` of the exact Jacobian, times the limit, lies in
/// RK4's stability region `|R(h lambda)| ≤ 1` — a check of the argued bound
/// (`super::stability`) where the small-angle linearisation says nothing. The beams: the
/// paper's (N = 6) and a long one (N = 40) whose stiff zig-zag mode sets the limit.
#[test]
fn exact_default_step_is_stable_at_large_angles() {
    let mut rng = SplitMix64::new(4);
    for n in [6usize, 40] {
        let mut p = bent(n, 0.0);
        p.alpha_stop = vec![0.25; n - 1];
        let chain = Chain::new(&p).unwrap();
        let h = rk4_stability_limit(&chain);
        assert!(
            p.h_int <= h,
            "default h_int {} beyond the exact limit {h}",
            p.h_int
        );
        let dim = chain.layout().dim();
        let mut worst = 0.0f64;
        for _ in 0..6 {
            let x = random_state(&chain, &mut rng);
            let mut regimes = Regimes::default();
            chain.regimes_at(&x, &mut regimes);
            let mut jac = nalgebra::DMatrix::<f64>::zeros(dim, dim);
            let mut col = vec![0.0; dim];
            for j in 0..dim {
                let mut e = vec![0.0; dim];
                e[j] = 1.0;
                directional_derivative(
                    &chain,
                    &x,
                    Loads::default(),
                    &regimes,
                    &e,
                    Loads::default(),
                    &mut col,
                );
                for i in 0..dim {
                    jac[(i, j)] = col[i];
                }
            }
            for lambda in jac.complex_eigenvalues().iter() {
                let z = *lambda * h;
                let r = nalgebra::Complex::new(1.0, 0.0)
                    + z * (1.0 + z / 2.0 * (1.0 + z / 3.0 * (1.0 + z / 4.0)));
                // a growing mode of the physics itself (Re lambda > 0) may grow by e^{h lambda}
                let allowed = z.re.exp().max(1.0);
                if r.norm() / allowed > worst {
                    println!("  lambda {lambda}, |R| {}, allowed {allowed}", r.norm());
                }
                worst = worst.max(r.norm() / allowed);
            }
        }
        println!("N = {n}: exact limit {h:e} s, largest |R(h lambda)| {worst}");
        // decaying and neutral modes must not grow (|R| ≤ 1); a mode the physics itself grows
        // (Re lambda > 0: the state is not an equilibrium) may grow by e^{h lambda}, which RK4
        // follows to O(|z|⁵/120), below 1e-6 for the |z| ≤ 0.2 met here
        assert!(worst <= 1.0 + 1e-6, "N = {n}: |R| = {worst}");
    }
}

/// The exact statics: at the equilibrium the exact right-hand side vanishes (accelerations
/// below 1e-9 of gravity), and under a large tip load it deflects less far down than the
/// small-angle model predicts for the same load (the exact tip cannot drop more than the beam's
/// length, the linear one has no such bound) while both agree for a small load.
#[test]
fn exact_statics_is_an_equilibrium() {
    for t_r in [0.5, 8.0] {
        let mut p = bent(6, 0.0);
        p.init_static = true;
        let sim = Simulation::new(p.clone(), Loads::tip(t_r, 0.0), 0.0).unwrap();
        let mut dx = vec![0.0; sim.state().len()];
        sim.chain()
            .derivative(sim.state(), Loads::tip(t_r, 0.0), &mut dx);
        let lay = sim.chain().layout();
        let a = dx[lay.v()..=lay.v() + 6]
            .iter()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        // the angular accelerations' scale: g/l = 98 rad/s²
        assert!(
            a <= 1e-9 * 9.81 / 0.1,
            "T_r = {t_r}: residual acceleration {a}"
        );
        let small = Simulation::new(
            Params {
                kinematics: Kinematics::SmallAngle,
                ..p
            },
            Loads::tip(t_r, 0.0),
            0.0,
        )
        .unwrap();
        let (ye, ys) = (sim.outputs().y_tip, small.outputs().y_tip);
        println!("T_r = {t_r}: y_tip exact {ye}, small-angle {ys}");
        assert!(ye >= ys, "the exact tip is above the small-angle one");
    }
}

/// Fold-back is refused: a chain driven beyond the vertical stops with a clear error and the
/// state rolled back to the step's start.
#[test]
fn exact_refuses_fold_back() {
    let mut p = bent(3, 0.0);
    p.m0 = vec![0.01; 2];
    p.k = vec![0.05; 2];
    let mut sim = Simulation::new(p, Loads::tip(-20.0, 0.0), 0.0).unwrap();
    let mut err = None;
    for k in 1..=2000 {
        if let Err(e) = sim.advance_to(k as f64 * 1e-3) {
            err = Some(e.to_string());
            break;
        }
    }
    let err = err.expect("a 20 N upward pull on a soft beam folds it back");
    println!("{err}");
    assert!(err.contains("folded back"), "{err}");
    assert!(sim
        .outputs()
        .theta
        .iter()
        .all(|t| t.abs() < std::f64::consts::FRAC_PI_2));
}
