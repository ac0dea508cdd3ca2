//! Issue 18 in the model: the robot at the clamp (its mass, servo, collision detection,
//! reaction and controlled stop) and the clamped body region. The four invariants, each
//! against its closed form, on N = 6 over a few tens of milliseconds.

use sstruct::model::params::{step_below, Kinematics};
use sstruct::model::stability::rk4_stability_limit;
use sstruct::model::Chain;
use sstruct::{Loads, Params, Simulation};

/// ISO/TS 15066 Table A.3: hands and fingers (m_H kg, K_H N/m), chest.
const HAND: (f64, f64) = (0.6, 75e3);
const CHEST: (f64, f64) = (40.0, 25e3);

/// The study's rigid link (sstruct_study/designs.py: joints of stiffness 1e7 N m/rad, no stops,
/// the clamp 1e9 N/m, 1e7 N m/rad), the body region `region` `d_H` = 1 mm from the tip, the
/// robot on; `h_int` below the stability limit.
fn rigid_with_robot(region: (f64, f64)) -> Params {
    let mut p = Params {
        contact: true,
        m_h: region.0,
        k_h: region.1,
        v_h: 0.0,
        d_h: 1e-3,
        k_gnd_l: 1e9,
        k_gnd_r: 1e7,
        k: vec![1e7; 5],
        robot: true,
        g: 0.0,
        ..Params::defaults(6)
    };
    stable(&mut p);
    p
}

/// Sets `h_int` to the round step below the RK4 stability limit of `p`.
fn stable(p: &mut Params) {
    p.h_int = 1.0;
    let chain = Chain::new(p).unwrap();
    p.h_int = step_below(rk4_stability_limit(&chain)).min(1e-5);
}

/// Runs to `t_end` (s) in steps of `dt` (s); returns the largest `F_c` seen at the
/// communication points (N) and the largest drift of the energy balance (J).
fn run(sim: &mut Simulation, t_end: f64, dt: f64) -> (f64, f64) {
    let e0 = sim.outputs().energies.balance();
    let (mut f_c, mut drift) = (0.0f64, 0.0f64);
    let steps = (t_end / dt).round() as u64;
    for k in 1..=steps {
        sim.advance_to(k as f64 * dt).unwrap();
        let o = sim.outputs();
        f_c = f_c.max(o.f_c);
        drift = drift.max((o.energies.balance() - e0).abs());
    }
    (f_c, drift)
}

/// Invariant 1: a free robot mass (omega_R = 0, no detection) with a rigid link hits a free
/// body at rest: the two-body model with the robot's mass plus the link's, peak
/// `v_R sqrt(mu K_H)`, `mu = (1/m_H + 1/(m_R + m_link))⁻¹`. 1 % allows the rigid link's own
/// compliance (its tip compliance 5.5e-8 m/N is 1/240 of the hand's: 0.2 % on the peak,
/// sstruct_study/designs.py) and the link's rotary inertia, which the formula leaves out.
#[test]
fn a_free_robot_mass_and_a_rigid_link_hit_as_one_body_of_m_r_plus_m_link() {
    for (region, v_r) in [(HAND, 0.5), (CHEST, 0.3)] {
        let mut p = rigid_with_robot(region);
        p.omega_r = 0.0;
        p.v_r = v_r;
        p.locate_events = true;
        let m_link = p.n as f64 * p.m;
        let mu = 1.0 / (1.0 / p.m_h + 1.0 / (p.m_r + m_link));
        let formula = v_r * (mu * p.k_h).sqrt();
        // the half period of the contact, pi sqrt(mu/K_H), and the approach d_H/v_R
        let t_end = p.d_h / v_r + 1.2 * std::f64::consts::PI * (mu / p.k_h).sqrt();
        let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
        run(&mut sim, t_end, 1e-3);
        let peak = sim.outputs().f_c_max;
        let err = peak / formula - 1.0;
        println!(
            "free robot: peak {peak:.3} N, formula {formula:.3} N, error {:.3} %",
            100.0 * err
        );
        assert!(err.abs() <= 0.01, "peak {peak} N vs {formula} N");
    }
}

/// Invariant 2: clamped (the body against a wall), rigid link, stiff servo, force detection: the
/// robot presses on until it detects F_detect, goes on for t_react, then ramps to 0 at a_brake;
/// the wall holds, so `F_c = K_H × travel into the body`: peak
/// `F_detect + K_H v_R t_react + K_H v_R²/(2 a_brake)`, and the brakes hold it: `F_c_end` = the
/// peak. 2 %: the servo's velocity error under the contact force, `F/(m_R omega_R)`, integrates
/// into a position deficit of at most `F t_stop/(m_R omega_R)` (0.6 % here), and the link's
/// inertia at 0.05 m/s is negligible.
#[test]
fn clamped_with_force_detection_the_peak_is_the_stopping_distance_times_k_h() {
    let mut p = rigid_with_robot(HAND);
    p.clamped = true;
    p.omega_r = 1e4;
    p.f_r_max = 1e9;
    p.v_r = 0.05;
    p.f_detect = 20.0;
    p.t_react = 0.02;
    p.a_brake = 5.0;
    p.locate_events = true;
    stable(&mut p);
    let (k_h, v, t_react, a) = (p.k_h, p.v_r, p.t_react, p.a_brake);
    let formula = p.f_detect + k_h * v * t_react + k_h * v * v / (2.0 * a);
    let t_end = p.d_h / v + p.f_detect / (k_h * v) + t_react + v / a + 0.01;
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    run(&mut sim, t_end, 1e-3);
    let o = sim.outputs();
    let (peak, end) = (o.f_c_max, o.robot.f_c_end);
    println!(
        "clamped: peak {peak:.3} N, F_c_end {end:.3} N, formula {formula:.3} N ({:.3} %, {:.3} %), \
         detected at {:.4} s, stopped {}, d_R {:.5} m",
        100.0 * (peak / formula - 1.0),
        100.0 * (end / formula - 1.0),
        o.robot.t_detect,
        o.robot.stopped,
        o.robot.d_r
    );
    assert!(o.robot.detected && o.robot.stopped);
    assert!(
        (peak / formula - 1.0).abs() <= 0.02,
        "peak {peak} vs {formula}"
    );
    assert!(
        (end / formula - 1.0).abs() <= 0.02,
        "F_c_end {end} vs {formula}"
    );
    // detection is at F_detect: the contact began at d_H/v_R and F_c grows at K_H v_R (less
    // the rigid link's and the clamp's compliance in series, ≈ 9e-8 m/N against the hand's
    // 1.3e-5 m/N: 0.7 % slower); the sensor reads F_base, which rings about F_c at the link's
    // lowest mode on the clamp (the rotation about it, ω ≈ sqrt(k_gnd_r/(m L²/3)) ≈ 1.2e4 rad/s)
    // with an amplitude of order K_H v_R/ω ≈ 0.3 N (0.5 N seen), 2.5 % of F_detect: 5 % on the
    // time from contact to detection
    let (t_contact, t_rise) = (1e-3 / v, 20.0 / (k_h * v));
    let late = (o.robot.t_detect - t_contact) / t_rise - 1.0;
    println!("detection {:.2} % after F_c = F_detect", 100.0 * late);
    assert!(
        late.abs() <= 0.05,
        "t_detect {} s: {late}",
        o.robot.t_detect
    );
}

/// Invariant 3: a stiff servo (omega_R = 1e5) without detection carries the clamp at v_R as a
/// fixed clamp would stand still: the frame change. The same peak as the body approaching the
/// fixed clamp at the same relative speed, within 0.5 %: the servo gives under the link's
/// reaction by `F_base/(m_R omega_R)` (1e-5 of v at the rigid link's 100 N), which integrates
/// over the contact into a recoil of `impulse/(m_R omega_R)` ≈ 1e-7 m, 2e-4 of the hand's
/// compression. The S-structure (its yield keeps F_base at a few newtons) and the rigid link.
#[test]
fn a_stiff_servo_gives_the_peak_of_a_fixed_clamp_at_the_same_relative_speed() {
    let s_structure = Params {
        contact: true,
        m_h: HAND.0,
        k_h: HAND.1,
        d_h: 1e-3,
        alpha_stop: vec![0.05; 5],
        k_stop: 1e4,
        locate_events: true,
        ..Params::defaults(6)
    };
    let rigid = Params {
        robot: false,
        g: 9.81,
        ..rigid_with_robot(HAND)
    };
    for (link, hand, v) in [("S-structure", s_structure, 0.8), ("rigid", rigid, 0.5)] {
        let fixed = Params {
            v_h: v,
            locate_events: true,
            ..hand.clone()
        };
        let mut moving = Params {
            v_h: 0.0,
            robot: true,
            omega_r: 1e5,
            f_r_max: 1e9,
            v_r: v,
            locate_events: true,
            ..hand
        };
        stable(&mut moving);
        let fixed = Params {
            h_int: moving.h_int,
            ..fixed
        };
        let t_end = 0.03;
        let mut a = Simulation::new(fixed, Loads::default(), 0.0).unwrap();
        let mut b = Simulation::new(moving, Loads::default(), 0.0).unwrap();
        run(&mut a, t_end, 1e-3);
        run(&mut b, t_end, 1e-3);
        let (fa, fb) = (a.outputs().f_c_max, b.outputs().f_c_max);
        println!(
            "frame change, {link}: fixed clamp {fa:.6} N, moving robot {fb:.6} N, {:.2e} %",
            100.0 * (fb / fa - 1.0)
        );
        assert!(fa > 5.0, "the contact must load the link: {fa} N");
        assert!((fb / fa - 1.0).abs() <= 0.005, "{link}: {fb} vs {fa}");
    }
}

/// Invariant 4a: the energy balance with the robot on closes at the level tests/model_energy.rs
/// asks of the damped rig (1e-8 J over a run): the drive's work, the robot's kinetic energy,
/// its brakes' share, through detection, the stop and the hold; S-structure, gravity on; in
/// both kinematics (issue 17: the exact chain's clamp springs pull toward the robot too, and
/// its energies carry the robot's terms). The yield switch trips at 3 mrad, where the two
/// kinematics differ by O(alpha²) ~ 1e-5 relative: their detection times agree to 1e-3.
#[test]
fn the_energy_balance_holds_through_detection_braking_and_the_hold() {
    let mut t_detect = Vec::new();
    for kinematics in [Kinematics::SmallAngle, Kinematics::Exact] {
        let mut p = Params {
            contact: true,
            m_h: HAND.0,
            k_h: HAND.1,
            v_h: 0.0,
            d_h: 1e-3,
            alpha_stop: vec![0.05; 5],
            k_stop: 1e4,
            robot: true,
            v_r: 0.3,
            alpha_detect: 0.003,
            t_react: 0.01,
            a_brake: 20.0,
            locate_events: true,
            kinematics,
            ..Params::defaults(6)
        };
        stable(&mut p);
        let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
        let (_, drift) = run(&mut sim, 0.06, 1e-3);
        let o = sim.outputs();
        println!(
            "{kinematics:?}: drift {drift:e} J, W_drive {} J, detected {} at {} s, stopped {}, E_diss {} J, F_c_max {} alpha_max {}",
            o.robot.w_drive, o.robot.detected, o.robot.t_detect, o.robot.stopped, o.energies.dissipated, o.f_c_max, o.alpha_max
        );
        assert!(
            o.robot.detected && o.robot.stopped,
            "{kinematics:?}: {:?}",
            o.robot
        );
        assert!(
            o.robot.w_drive.abs() > 1e-4,
            "{kinematics:?}: the drive must work: {} J",
            o.robot.w_drive
        );
        assert!(
            drift <= 1e-8,
            "{kinematics:?}: energy balance drifted by {drift:e} J"
        );
        t_detect.push(o.robot.t_detect);
    }
    assert!(
        (t_detect[1] / t_detect[0] - 1.0).abs() <= 1e-3,
        "detection: small-angle {} s, exact {} s",
        t_detect[0],
        t_detect[1]
    );
}

/// Invariant 4b: a state saved mid-stop (after detection, while braking) and restored continues
/// bit for bit, phase, reference and all.
#[test]
fn a_state_saved_mid_stop_continues_bit_for_bit() {
    let mut p = rigid_with_robot(HAND);
    p.clamped = true;
    p.v_r = 0.05;
    p.f_detect = 20.0;
    p.t_react = 0.005;
    p.a_brake = 5.0;
    p.g = 9.81;
    p.locate_events = true;
    let t_stop_start = 1e-3 / 0.05 + 20.0 / (p.k_h * 0.05) + 0.005;
    let mut a = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let t_save = (t_stop_start * 1e3).ceil() * 1e-3 + 2e-3;
    a.advance_to(t_save).unwrap();
    let o = a.outputs();
    assert!(
        o.robot.detected && !o.robot.stopped,
        "mid-stop: {:?}",
        o.robot
    );
    let mut b = Simulation::restore(p, a.saved_state(), a.time(), a.loads()).unwrap();
    for k in 1..=20 {
        let t = t_save + k as f64 * 1e-3;
        a.advance_to(t).unwrap();
        b.advance_to(t).unwrap();
        let (sa, sb) = (a.state(), b.state());
        assert!(
            sa.iter().zip(sb).all(|(x, y)| x.to_bits() == y.to_bits()),
            "t = {t}"
        );
    }
    assert!(a.outputs().robot.stopped);
}

/// Bad robot parameters are refused by name.
#[test]
fn bad_robot_parameters_are_refused_by_name() {
    type Case = (fn(&mut Params), &'static str);
    let cases: [Case; 9] = [
        (|p| p.m_r = 0.0, "m_R"),
        (|p| p.m_r = -1.0, "m_R"),
        (|p| p.v_r = -0.1, "v_R"),
        (|p| p.omega_r = -1.0, "omega_R"),
        (|p| p.t_react = -0.01, "t_react"),
        (|p| p.f_detect = -1.0, "F_detect"),
        (|p| p.alpha_detect = f64::NAN, "alpha_detect"),
        (|p| p.a_brake = 0.0, "a_brake"),
        (|p| p.f_r_max = 0.0, "F_R_max"),
    ];
    for (set, name) in cases {
        let mut p = Params {
            robot: true,
            ..Params::defaults(6)
        };
        set(&mut p);
        let e = Simulation::new(p, Loads::default(), 0.0).unwrap_err();
        assert!(e.to_string().starts_with(name), "{name}: {e}");
    }
    // v_H = 0 is a body at rest: allowed with the robot, refused without it
    let at_rest = Params {
        contact: true,
        v_h: 0.0,
        ..Params::defaults(6)
    };
    assert!(Simulation::new(at_rest.clone(), Loads::default(), 0.0).is_err());
    let with_robot = Params {
        robot: true,
        ..at_rest
    };
    assert!(Simulation::new(with_robot, Loads::default(), 0.0).is_ok());
}
