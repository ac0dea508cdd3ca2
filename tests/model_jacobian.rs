//! The analytic directional derivative of the right-hand side (`model::jacobian`) against
//! central finite differences of the right-hand side itself, at random states of every law's
//! regimes, in state and input directions.

use sstruct::model::chain::{Chain, Layout, Loads, Regimes};
use sstruct::model::jacobian::directional_derivative;
use sstruct::Params;

/// A small deterministic generator (xorshift64*), uniform in [−1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        2.0 * (u as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// A state with joint angles of a few 1e-3 rad (through the atan's stiff zone and past it),
/// velocities of 0.1 m/s, the drop mass and the body region near the tip.
fn random_state(chain: &Chain, rng: &mut Rng, cable_e: f64, delta: f64) -> Vec<f64> {
    let n = chain.links();
    let lay = Layout { n };
    let l = chain.l();
    let mut x = vec![0.0; lay.dim()];
    let (mut theta, mut p) = (0.0, 0.0);
    for x_k in &mut x[1..=n] {
        theta += 3e-3 * rng.next();
        p += l * theta;
        *x_k = p;
    }
    x[0] = 1e-6 * rng.next();
    for v_k in &mut x[lay.v()..=lay.v() + n] {
        *v_k = 0.1 * rng.next();
    }
    if let Some(imp) = chain.impactor() {
        x[lay.y_m()] = x[n] - imp.l_d - cable_e;
        x[lay.v_m()] = 0.1 * rng.next();
    }
    x[lay.y_h()] = x[n] - delta;
    x[lay.v_h()] = -0.2 + 0.05 * rng.next();
    x
}

/// The defaults for `n` links with the impactor, the body region and end stops (at 2e-3 rad,
/// inside the states' range of joint angles) on or off.
fn beam(n: usize, impactor: bool, contact: bool, stops: bool) -> Params {
    let mut p = Params::defaults(n);
    p.impactor = impactor;
    p.contact = contact;
    if stops {
        p.alpha_stop = vec![2e-3; n - 1];
        p.k_stop = 500.0;
    }
    p
}

/// Inputs of every kind, the base moved.
const LOADS: Loads = Loads {
    t_r: 1.5,
    m_r: -0.2,
    y_base: 1e-6,
    theta_base: -1e-5,
};

/// Largest difference between `a` and `b` relative to the largest entry of `b`, over the
/// entries `range`.
fn rel_err(a: &[f64], b: &[f64], range: std::ops::Range<usize>) -> f64 {
    let scale = b[range.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = range.fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs()));
    if scale == 0.0 {
        err
    } else {
        err / scale
    }
}

/// Checks J·(dx, du) against the central difference `(f(x + h dx, u + h du) − f(x − h dx,
/// u − h du))/2h` in the regimes of `x`, frozen.
fn check(chain: &Chain, x: &[f64], loads: Loads, dx: &[f64], du: Loads, what: &str) {
    let dim = x.len();
    let mut regimes = Regimes::default();
    chain.regimes_at(x, &mut regimes);
    let mut jv = vec![0.0; dim];
    directional_derivative(chain, x, loads, &regimes, dx, du, &mut jv);
    // h: the direction moves each joint angle by about 3e-3 rad per unit h; 1e-5 keeps
    // f alpha's change (f ≈ 6366/rad) near 2e-4, where the atan's third derivative makes the
    // central difference's error O((f δalpha)²) ≈ 4e-8 relative, and far above the rounding of
    // f's differences (ε |f| / (h |Jv|) ≈ 1e-10)
    let h = 1e-5;
    let shifted = |s: f64| {
        let xs: Vec<f64> = x.iter().zip(dx).map(|(a, d)| a + s * d).collect();
        let us = Loads {
            t_r: loads.t_r + s * du.t_r,
            m_r: loads.m_r + s * du.m_r,
            y_base: loads.y_base + s * du.y_base,
            theta_base: loads.theta_base + s * du.theta_base,
        };
        let mut f = vec![0.0; dim];
        chain.derivative_in(&xs, us, &regimes, &mut f);
        f
    };
    let (fp, fm) = (shifted(h), shifted(-h));
    let fd: Vec<f64> = fp
        .iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect();
    let lay = chain.layout();
    let n = chain.links();
    for (block, range) in [
        ("velocities", 0..n + 1),
        ("accelerations", lay.v()..lay.v() + n + 1),
        ("drop mass, energies, body", lay.y_m()..lay.y_m() + 6),
        ("maxima", lay.y_m() + 6..dim),
    ] {
        let e = rel_err(&jv, &fd, range);
        assert!(e <= 1e-6, "{what}: {block} off by {e:e} ({regimes:?})");
    }
}

#[test]
fn the_directional_derivative_matches_finite_differences_in_every_regime() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for n in [2, 6, 9, 50] {
        for (impactor, contact, stops) in [
            (false, false, false),
            (true, false, false),
            (false, true, true),
            (true, true, true),
        ] {
            let p = beam(n, impactor, contact, stops);
            let chain = Chain::new(&p).unwrap();
            let loads = LOADS;
            // taut and pulling, taut and clipped (a fast shortening), slack; in contact or not
            for (e, delta) in [(2e-3, 1e-4), (1e-3, -1e-4), (-1e-2, 2e-4)] {
                for trial in 0..4 {
                    let mut x = random_state(&chain, &mut rng, e, delta);
                    if impactor && trial == 1 {
                        // clipped: ė so negative that k_d e + c_d ė < 0
                        let lay = chain.layout();
                        x[lay.v_m()] = x[lay.v() + n] + 2.0 * p.k_d * e.abs() / p.c_d;
                    }
                    let dx: Vec<f64> = (0..x.len()).map(|_| rng.next()).collect();
                    // the direction's joint angles: about 3e-3 rad per unit, as the state's
                    let dx: Vec<f64> = dx
                        .iter()
                        .enumerate()
                        .map(|(i, &d)| if i <= n { 3e-4 * d } else { d })
                        .collect();
                    let du = Loads {
                        t_r: rng.next(),
                        m_r: 0.1 * rng.next(),
                        y_base: 1e-6 * rng.next(),
                        theta_base: 1e-5 * rng.next(),
                    };
                    let what = format!("N = {n}, impactor {impactor}, contact {contact}");
                    check(&chain, &x, loads, &dx, Loads::default(), &what);
                    check(&chain, &x, loads, &vec![0.0; x.len()], du, &what);
                    check(&chain, &x, loads, &dx, du, &what);
                }
            }
        }
    }
}

#[test]
fn the_directional_derivative_is_linear_in_the_direction() {
    let mut rng = Rng(7);
    let mut p = Params::defaults(6);
    p.impactor = true;
    p.contact = true;
    let chain = Chain::new(&p).unwrap();
    let x = random_state(&chain, &mut rng, 1e-3, 1e-4);
    let mut regimes = Regimes::default();
    chain.regimes_at(&x, &mut regimes);
    let dim = x.len();
    let a: Vec<f64> = (0..dim).map(|_| rng.next()).collect();
    let b: Vec<f64> = (0..dim).map(|_| rng.next()).collect();
    let ab: Vec<f64> = a.iter().zip(&b).map(|(x, y)| 2.0 * x - 3.0 * y).collect();
    let jv = |d: &[f64]| {
        let mut out = vec![0.0; dim];
        directional_derivative(
            &chain,
            &x,
            Loads::tip(1.0, 0.0),
            &regimes,
            d,
            Loads::default(),
            &mut out,
        );
        out
    };
    let (ja, jb, jab) = (jv(&a), jv(&b), jv(&ab));
    for i in 0..dim {
        let want = 2.0 * ja[i] - 3.0 * jb[i];
        // a linear map in floating point: equal to rounding of the largest term
        let scale = 5.0 * ja[i].abs().max(jb[i].abs()) + f64::MIN_POSITIVE;
        assert!(
            (jab[i] - want).abs() <= 1e-12 * scale.max(1e-300),
            "entry {i}"
        );
    }
}

#[test]
fn the_adjoint_is_the_transpose_of_the_directional_derivative() {
    use sstruct::model::jacobian::adjoint_derivative;
    // ⟨w, J (d, du)⟩ = ⟨Jᵀ w, d⟩ + ⟨(∂f/∂u)ᵀ w, du⟩ for random w, d, du: both sides the same
    // bilinear form summed in a different order, equal to rounding (1e-12 of the sum of the
    // terms' magnitudes)
    let mut rng = Rng(0x51f1_5eed);
    for n in [2, 3, 6, 9, 50, 600] {
        for (impactor, contact, stops) in [(false, false, false), (true, true, true)] {
            let p = beam(n, impactor, contact, stops);
            let chain = Chain::new(&p).unwrap();
            let loads = LOADS;
            for (e, delta, clipped) in [
                (2e-3, 1e-4, false),
                (1e-3, -1e-4, true),
                (-1e-2, 2e-4, false),
            ] {
                let mut x = random_state(&chain, &mut rng, e, delta);
                if impactor && clipped {
                    let lay = chain.layout();
                    x[lay.v_m()] = x[lay.v() + n] + 2.0 * p.k_d * e.abs() / p.c_d;
                }
                let mut regimes = Regimes::default();
                chain.regimes_at(&x, &mut regimes);
                let dim = x.len();
                let d: Vec<f64> = (0..dim).map(|_| rng.next()).collect();
                let w: Vec<f64> = (0..dim).map(|_| rng.next()).collect();
                let du = Loads {
                    t_r: rng.next(),
                    m_r: rng.next(),
                    y_base: rng.next(),
                    theta_base: rng.next(),
                };
                let mut jd = vec![0.0; dim];
                directional_derivative(&chain, &x, loads, &regimes, &d, du, &mut jd);
                let mut jtw = vec![0.0; dim];
                let dut = adjoint_derivative(&chain, &x, loads, &regimes, &w, &mut jtw);
                let left: Vec<f64> = w.iter().zip(&jd).map(|(a, b)| a * b).collect();
                let mut right: Vec<f64> = jtw.iter().zip(&d).map(|(a, b)| a * b).collect();
                right.extend([
                    dut.t_r * du.t_r,
                    dut.m_r * du.m_r,
                    dut.y_base * du.y_base,
                    dut.theta_base * du.theta_base,
                ]);
                let (l, r): (f64, f64) = (left.iter().sum(), right.iter().sum());
                let mag: f64 = left.iter().chain(&right).map(|t| t.abs()).sum();
                assert!(
                    (l - r).abs() <= 1e-12 * mag,
                    "N = {n} ({regimes:?}): {l:e} vs {r:e} (terms {mag:e})"
                );
                assert!(mag > 0.0);
            }
        }
    }
}

/// The robot's terms (issue 18): its anchor on the ground springs, its servo linear and clipped
/// either way, its drive's work, in every phase of the stop (the clocks and the ramp have
/// constant rates; everything is frozen once stopped), against finite differences and as the
/// adjoint's transpose, as above.
#[test]
fn the_robots_terms_match_finite_differences_and_the_adjoint_in_every_phase_and_clip() {
    use sstruct::model::jacobian::adjoint_derivative;
    use sstruct::model::robot::{Drive, Phase, Reference};
    let mut rng = Rng(0x0b07);
    for n in [2, 6] {
        let mut p = beam(n, false, true, true);
        p.robot = true;
        p.t_react = 0.02;
        let mut chain = Chain::new(&p).unwrap();
        chain.set_reference(Reference {
            f_hold: 0.3,
            alpha0: (1..n).map(|_| 1e-3 * rng.next()).collect(),
        });
        let lay = chain.layout();
        // (c_R, v_cmd − v_R, v_cmd): moving, reacting, braking (linear, clipped high and low),
        // stopped; the servo's gain m_R omega_R = 2000 N s/m clips at 500 N beyond 0.25 m/s
        for (c_r, slip, v_cmd, phase, drive) in [
            (0.0, 0.01, 0.3, Phase::Moving, Drive::Linear),
            (0.01, -0.05, 0.3, Phase::Reacting, Drive::Linear),
            (0.03, 0.1, 0.2, Phase::Braking, Drive::Linear),
            (0.03, 0.4, 0.2, Phase::Braking, Drive::High),
            (0.03, -0.4, 0.2, Phase::Braking, Drive::Low),
            (0.05, 0.0, -1e-3, Phase::Stopped, Drive::Linear),
        ] {
            let mut x = random_state(&chain, &mut rng, 0.0, 1e-4);
            x[lay.y_r()] = 1e-6 * rng.next();
            x[lay.v_cmd()] = v_cmd;
            x[lay.v_r()] = v_cmd - slip;
            x[lay.w_drive()] = rng.next();
            x[lay.c_r()] = c_r;
            x[lay.t_r()] = 0.1;
            let mut regimes = Regimes::default();
            chain.regimes_at(&x, &mut regimes);
            assert_eq!((regimes.robot.phase, regimes.robot.drive), (phase, drive));
            let dim = x.len();
            let dx: Vec<f64> = (0..dim)
                .map(|i| {
                    if i <= n {
                        3e-4 * rng.next()
                    } else {
                        rng.next()
                    }
                })
                .collect();
            let du = Loads {
                t_r: rng.next(),
                m_r: 0.1 * rng.next(),
                y_base: 1e-6 * rng.next(),
                theta_base: 1e-5 * rng.next(),
            };
            let what = format!("N = {n}, robot {phase:?} {drive:?}");
            check(&chain, &x, LOADS, &dx, du, &what);
            // the robot's block alone, against the same finite differences: checked by
            // `check` within its last block; here that it is not trivially zero
            let mut jd = vec![0.0; dim];
            directional_derivative(&chain, &x, LOADS, &regimes, &dx, du, &mut jd);
            if phase != Phase::Stopped {
                assert!(jd[lay.v_r()] != 0.0 && jd[lay.w_drive()] != 0.0, "{what}");
            }
            let w: Vec<f64> = (0..dim).map(|_| rng.next()).collect();
            let mut jtw = vec![0.0; dim];
            let dut = adjoint_derivative(&chain, &x, LOADS, &regimes, &w, &mut jtw);
            let left: Vec<f64> = w.iter().zip(&jd).map(|(a, b)| a * b).collect();
            let mut right: Vec<f64> = jtw.iter().zip(&dx).map(|(a, b)| a * b).collect();
            right.extend([
                dut.t_r * du.t_r,
                dut.m_r * du.m_r,
                dut.y_base * du.y_base,
                dut.theta_base * du.theta_base,
            ]);
            let (l, r): (f64, f64) = (left.iter().sum(), right.iter().sum());
            let mag: f64 = left.iter().chain(&right).map(|t| t.abs()).sum();
            assert!((l - r).abs() <= 1e-12 * mag, "{what}: {l:e} vs {r:e}");
        }
    }
}
