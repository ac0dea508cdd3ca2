//! Time integration: RK4's order, the exact landing of the substeps, the stability limit and
//! the roll-back on divergence.

mod model_support;

use model_support::max_abs_diff;
use sstruct::integrate::InitError;
use sstruct::integrate::{substeps, LoadedChain, Rk4, StepError};
use sstruct::model::chain::Chain;
use sstruct::model::params::ParamError;
use sstruct::model::stability::rk4_stability_limit;
use sstruct::model::statics;
use sstruct::{Loads, Params, Simulation};

/// A smooth case: a soft atan (f = 10 1/rad, so `M(alpha)` bends over ±0.1 rad instead of
/// ±1.6e-4 rad), no impactor (its cable law has a kink at e = 0), released at rest from a bent
/// shape under constant tip loads. Every right-hand side is analytic along the orbit.
fn smooth_params(h_int: f64) -> Params {
    let mut p = Params::defaults(6);
    p.f = vec![10.0; p.joints()];
    p.init_static = false;
    p.q_start = vec![0.0, 0.01, 0.05, -0.04, 0.03, -0.02, 0.05];
    p.h_int = h_int;
    p
}

fn run_smooth(h_int: f64, t_end: f64) -> Vec<f64> {
    let loads = Loads::tip(1.0, 0.05);
    let mut sim = Simulation::new(smooth_params(h_int), loads, 0.0).unwrap();
    sim.advance_to(t_end).unwrap();
    sim.state().to_vec()
}

/// Classic RK4 is fourth order: on the smooth case, halving h divides the global error by
/// 2⁴ = 16. The fastest mode is the clamp on its ground springs (k_gnd_l and k_gnd_r/l², both
/// 1e6 N/m, on ≈ 0.025 kg: ω ≈ 1.3e4 rad/s, ≈ 2.8/h_lim by the RK4 stability limit); the next
/// term of the error expansion changes the ratio by O((h ω)²), measured 20 % at h ω = 0.26
/// (h = 2e-5 s) and 6 % at h ω = 0.13, so h = 1e-5 → 5e-6 s and the ratio must lie in
/// [13, 19]. The reference is the run at h/16, 16⁴ = 65536× more accurate than the coarse run;
/// all errors stay ≫ the rounding floor (≈ 1e-14 after 5e3 … 8e4 steps).
#[test]
fn rk4_is_fourth_order_on_a_smooth_case() {
    let t_end = 0.05;
    let h = 1e-5;
    let omega_max = 2.8 / rk4_stability_limit(&Chain::new(&smooth_params(h)).unwrap());
    assert!(
        h * omega_max <= 0.15,
        "h ω = {} is not small",
        h * omega_max
    );
    let coarse = run_smooth(h, t_end);
    let fine = run_smooth(h / 2.0, t_end);
    let reference = run_smooth(h / 16.0, t_end);
    let dim = 14; // node heights and velocities
    let e1 = max_abs_diff(&coarse[..dim], &reference[..dim]);
    let e2 = max_abs_diff(&fine[..dim], &reference[..dim]);
    let ratio = e1 / e2;
    println!("RK4 errors {e1:e}, {e2:e}: ratio {ratio:.3}");
    assert!(
        e2 > 1e-13,
        "errors at rounding level, the test would be meaningless"
    );
    assert!((13.0..=19.0).contains(&ratio), "error ratio {ratio}");
}

/// `substeps` splits an interval into equal substeps no longer than `h_int` (up to the 1e-9
/// relative slack that absorbs the rounding of `H/h_int`), so the last lands exactly on the end.
#[test]
fn substeps_land_exactly_on_the_end() {
    assert_eq!(substeps(1e-3, 1e-5), 100);
    // 0.1 + 0.2 − 0.2: one ulp-level excess must not cost an extra substep
    assert_eq!(substeps(0.30000000000000004 - 0.2, 1e-5), 10_000);
    assert_eq!(0.30000000000000004 - 0.2, 0.10000000000000003);
    assert_eq!(substeps(0.1 - 0.09, 1e-5), 1_000);
    assert_eq!(substeps(1e-5, 1e-5), 1);
    assert_eq!(substeps(1e-12, 1e-5), 1);
    assert_eq!(substeps(2e-5 * (1.0 + 1e-12), 1e-5), 2);
    // a genuine excess does cost one
    assert_eq!(substeps(2e-5 * (1.0 + 1e-6), 1e-5), 3);
    assert_eq!(substeps(1.5e-5, 1e-5), 2);
    assert_eq!(substeps(1.0, 1e-5), 100_000);
    // every substep is at most h_int (to the slack) and they sum to the interval
    let mut rng = model_support::SplitMix64::new(7);
    for _ in 0..10_000 {
        let h_int = rng.uniform(1e-6, 1e-4);
        let big_h = h_int * rng.uniform(0.01, 1e4);
        let n = substeps(big_h, h_int);
        assert!(big_h / n as f64 <= h_int * (1.0 + 1e-9 / n as f64) * (1.0 + 4.0 * f64::EPSILON));
        assert!(n == 1 || big_h / (n - 1) as f64 > h_int);
    }
}

/// Through the simulation: communication points `k · 1 ms` (whose differences vary by an ulp)
/// take exactly 100 substeps each, and the time is set to the requested end point exactly, never
/// accumulated.
#[test]
fn advance_to_lands_on_the_communication_points() {
    let mut sim = Simulation::new(Params::paper_rig(), Loads::default(), 0.0).unwrap();
    for k in 1..=300u32 {
        let t = f64::from(k) * 1e-3;
        assert_eq!(sim.advance_to(t).unwrap(), 100);
        assert_eq!(sim.time(), t);
    }
    // a start time far from 0: t0 + H is not exactly representable as a multiple of H
    let mut sim = Simulation::new(Params::defaults(6), Loads::default(), 1234.567).unwrap();
    let t_end = 1234.567 + 1e-3;
    let n = sim.advance_to(t_end).unwrap();
    assert_eq!(n, substeps(t_end - 1234.567, 1e-5));
    assert!((99..=101).contains(&n));
    assert_eq!(sim.time(), t_end);
}

/// A linear beam (M0 = 0, so Eq. 1 is `k alpha`), bent and released, whose stiffest mode is
/// either the clamp on its ground springs (k = 9.19) or the joints' zig-zag (k = 2e4 N m/rad).
/// Being linear, RK4 is stable exactly up to the limit.
fn linear_beam(k: f64) -> Params {
    let mut p = Params::defaults(6);
    p.m0 = vec![0.0; p.joints()];
    p.k = vec![k; p.joints()];
    p.init_static = false;
    p.q_start = vec![1e-5, 0.01, 0.02, -0.03, 0.01, 0.02, -0.02];
    p
}

/// `h_int` beyond `stability::rk4_stability_limit` is refused with `ParamError::StepTooLarge`; the
/// limit is real: at 0.9× a linear beam released off equilibrium stays near it for 0.05 s (thousands of periods of its
/// fastest mode), at 1.5× it diverges (|R(h λ)| ≈ 9 per step) and `advance_to` returns
/// `StepError::Diverged` with the state rolled back and finite.
#[test]
fn the_rk4_stability_limit_is_enforced_and_real() {
    for p in [Params::paper_rig(), linear_beam(9.1875), linear_beam(2e4)] {
        let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
        let refused = Simulation::new(
            Params {
                h_int: 1.01 * limit,
                ..p.clone()
            },
            Loads::default(),
            0.0,
        );
        match refused {
            Err(InitError::Param(ParamError::StepTooLarge { h_int, limit: l })) => {
                assert_eq!(h_int, 1.01 * limit);
                assert_eq!(l, limit);
            }
            other => panic!("expected StepTooLarge, got {other:?}"),
        }
        Simulation::new(
            Params {
                h_int: 0.99 * limit,
                ..p
            },
            Loads::default(),
            0.0,
        )
        .unwrap();
    }
    for k in [9.1875, 2e4] {
        let p = linear_beam(k);
        let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
        // bounded at 0.9×: the distance of the node heights from the static equilibrium stays
        // within twice its start value (a stable, damped, linear system decays towards it, up
        // to the physical overshoot of its modes' superposition in the max-norm; unstable, it
        // would grow ≈ 9× per step). The energy balance is no criterion here: RK4 is stable but
        // inaccurate on the overdamped modes at |h lambda| ≈ 2.5, so E_diss is off.
        let mut sim = Simulation::new(
            Params {
                h_int: 0.9 * limit,
                ..p.clone()
            },
            Loads::default(),
            0.0,
        )
        .unwrap();
        let x0 = sim.state().to_vec();
        let eq = statics::equilibrium(sim.chain(), Loads::default(), None)
            .unwrap()
            .p;
        let d0 = max_abs_diff(&x0[..=p.n], &eq);
        let mut worst = 0.0f64;
        for j in 1..=50 {
            sim.advance_to(f64::from(j) * 1e-3).unwrap();
            worst = worst.max(max_abs_diff(&sim.state()[..=p.n], &eq) / d0);
        }
        assert!(worst <= 2.0, "k = {k}: grew {worst}× at 0.9× the limit");
        // diverges at 1.5×. `Simulation::new` refuses that step, so the same start state is
        // restored into a simulation with the larger h_int.
        let fast = Params {
            h_int: 1.5 * limit,
            ..p
        };
        let mut sim = Simulation::restore(fast, x0.clone(), 0.0, Loads::default()).unwrap();
        match sim.advance_to(0.05) {
            Err(StepError::Diverged { t_last_good, .. }) => assert_eq!(t_last_good, 0.0),
            other => panic!("k = {k}: expected divergence at 1.5× the limit, got {other:?}"),
        }
        assert_eq!(sim.state(), &x0[..], "state rolled back");
        assert_eq!(sim.time(), 0.0);
        let o = sim.outputs();
        assert!(o.y_tip.is_finite() && o.energies.balance().is_finite());
    }
}

/// The RK4 step itself refuses a non-finite result: the state is left untouched.
#[test]
fn rk4_step_keeps_the_state_when_the_result_is_not_finite() {
    let p = linear_beam(2e4);
    let chain = Chain::new(&p).unwrap();
    let sys = LoadedChain {
        chain: &chain,
        loads: Loads::tip(0.0, 0.0),
    };
    let mut rk4 = Rk4::new(chain.layout().dim());
    let mut x = vec![0.0; chain.layout().dim()];
    x[3] = 1e300; // a node height whose forces overflow
    let before = x.clone();
    assert!(!rk4.step(&sys, &mut x, 1e-5));
    assert_eq!(x, before);
}

/// The stability limit against the exact one: the eigenvalues `lambda_j` of the linearised
/// first-order system `[[0, I], [−H⁻¹K, −H⁻¹S]]` built from the dense matrices of Eq. 13
/// (`K = Eᵀ diag(2 M0 f/pi + k) E + diag(k_gnd_l, k_gnd_r, 0 …)`, an independent transcription),
/// and `h_exact = min_j r(arg lambda_j)/|lambda_j|` with `r` the RK4 region's radius. The
/// limit must be safe (≤ h_exact, to the 1e-9 of the eigen-solver) and useful (≥ 0.9 h_exact:
/// its Rayleigh-quotient box loses at most ≈ 6 % where stiffness and damping peak on different
/// modes). Cases: the rig's beam, weak preloads (damping-limited), no damping, heavy damping,
/// N = 2 and 20.
#[test]
fn the_stability_limit_is_safe_and_tight_against_the_dense_eigenvalues() {
    use nalgebra::DMatrix;
    use sstruct::model::dense::DenseModel;
    use sstruct::model::stability::rk4_boundary_radius;
    let mut cases = vec![
        Params::defaults(6),
        Params::defaults(2),
        Params::defaults(20),
    ];
    let mut p = Params::defaults(6);
    p.m0 = vec![0.0; 5];
    cases.push(p);
    cases.push(Params {
        c0: 0.0,
        ..Params::defaults(6)
    });
    cases.push(Params {
        c0: 30.0,
        ..Params::defaults(6)
    });
    for p in cases {
        let dense = DenseModel::new(&p);
        let nq = p.n + 1;
        let mut k = DMatrix::zeros(nq, nq);
        k[(0, 0)] = p.k_gnd_l;
        k[(1, 1)] = p.k_gnd_r;
        for i in 0..p.joints() {
            k[(i + 2, i + 2)] = p.joint(i).max_stiffness();
        }
        let h_inv = dense.h.clone().try_inverse().unwrap();
        let mut a = DMatrix::zeros(2 * nq, 2 * nq);
        a.view_mut((0, nq), (nq, nq))
            .copy_from(&DMatrix::<f64>::identity(nq, nq));
        a.view_mut((nq, 0), (nq, nq)).copy_from(&(-&h_inv * &k));
        a.view_mut((nq, nq), (nq, nq))
            .copy_from(&(-&h_inv * &dense.s));
        let exact = a
            .complex_eigenvalues()
            .iter()
            .map(|l| rk4_boundary_radius(l.im.abs().atan2(l.re)) / l.norm())
            .fold(f64::INFINITY, f64::min);
        let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
        let ratio = limit / exact;
        assert!(
            (0.9..=1.0 + 1e-9).contains(&ratio),
            "N = {}, c0 = {}, M0 = {:?}: limit {limit:e} vs exact {exact:e}",
            p.n,
            p.c0,
            p.m0
        );
    }
}

/// Bit stability: two runs of the impact rig from the same parameters, one through a clone of
/// a simulation and one through 1 ms communication steps of a fresh one, give bit-identical
/// states at every shared communication point (nothing depends on addresses, hashing or
/// threads; the substep of each interval is computed from its own end points).
#[test]
fn runs_are_bit_stable() {
    let a = Simulation::new(Params::paper_rig(), Loads::default(), 0.0).unwrap();
    let mut b = a.clone();
    let mut c = Simulation::new(Params::paper_rig(), Loads::default(), 0.0).unwrap();
    let mut a = a;
    for k in 1..=300u32 {
        let t = f64::from(k) * 1e-3;
        for sim in [&mut a, &mut b, &mut c] {
            sim.advance_to(t).unwrap();
        }
        let bits = |s: &Simulation| s.state().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(bits(&a), bits(&c));
    }
}

/// The RK4 radii cached per process are the bisected ones, bit for bit, and the cached scan
/// gives the same limit as the scan that bisected every angle (its code before the cache).
#[test]
fn the_cached_rk4_radii_are_the_bisected_ones() {
    use sstruct::model::stability::{
        rk4_boundary_radius, rk4_limit_bounded, rk4_scan_radii, scan_angle, ScanRadii, SCAN_ANGLES,
    };
    use std::f64::consts::{FRAC_PI_2, PI};
    let cached = rk4_scan_radii();
    assert_eq!(*cached, ScanRadii::compute());
    assert_eq!(cached.scan.len(), SCAN_ANGLES - 1);
    assert_eq!(
        cached.real_axis.to_bits(),
        rk4_boundary_radius(PI).to_bits()
    );
    for (j, r) in cached.scan.iter().enumerate() {
        let phi = FRAC_PI_2 * (j + 1) as f64 / SCAN_ANGLES as f64;
        assert_eq!(scan_angle(j + 1).to_bits(), phi.to_bits());
        assert_eq!(
            r.to_bits(),
            rk4_boundary_radius(PI - phi).to_bits(),
            "j = {}",
            j + 1
        );
    }
    let uncached = |omega2_max: f64, sigma_max: f64| {
        let omega = omega2_max.max(0.0).sqrt();
        let sigma = sigma_max.max(0.0);
        let mut h = f64::INFINITY;
        if sigma > 0.0 {
            h = rk4_boundary_radius(PI) / sigma;
        }
        if omega > 0.0 {
            h = h.min(rk4_boundary_radius(FRAC_PI_2) / omega);
        }
        let rho = |phi: f64| omega.min(0.5 * sigma / phi.cos());
        let kink = if sigma < 2.0 * omega {
            (0.5 * sigma / omega).acos()
        } else {
            0.0
        };
        let samples = (1..1024)
            .map(|j| FRAC_PI_2 * j as f64 / 1024.0)
            .chain([kink]);
        for phi in samples {
            let r = rho(phi);
            if r > 0.0 {
                h = h.min(rk4_boundary_radius(PI - phi) / r);
            }
        }
        h
    };
    // the rig's order of magnitude, stiff and overdamped extremes, and the degenerate cases
    for (omega2, sigma) in [
        (3.6e10, 1.47e4),
        (9.5e14, 1.47e4),
        (1e4, 1e6),
        (1e6, 2e3),
        (0.0, 5.0),
        (7.0, 0.0),
        (0.0, 0.0),
    ] {
        assert_eq!(
            rk4_limit_bounded(omega2, sigma).to_bits(),
            uncached(omega2, sigma).to_bits(),
            "omega2 = {omega2}, sigma = {sigma}"
        );
    }
}
