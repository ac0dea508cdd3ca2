//! Issue 11, items 1–3 in the model: a base that moves with the robot, a human body region hitting
//! the tip (ISO/TS 15066 Annex A two-body model) and joint end stops.

use sstruct::model::chain::{Chain, Switch};
use sstruct::model::outputs::SMALL_ANGLE_VALIDITY;
use sstruct::model::params::step_below;
use sstruct::model::stability::rk4_stability_limit;
use sstruct::model::statics::{bending_moment, closed_form};
use sstruct::{Loads, Params, Simulation};

/// Body regions of ISO/TS 15066 Table A.3 used here: (name, m_H kg, K_H N/m).
const HAND: (&str, f64, f64) = ("hand", 0.6, 75e3);
const UPPER_ARM: (&str, f64, f64) = ("upper arm", 3.0, 30e3);
const NECK: (&str, f64, f64) = ("neck", 1.2, 50e3);
const CHEST: (&str, f64, f64) = ("chest", 40.0, 25e3);

/// The defaults with the body region `region` approaching at `v_h` (m/s), 1 mm away.
fn with_contact(region: (&str, f64, f64), v_h: f64) -> Params {
    Params {
        contact: true,
        m_h: region.1,
        k_h: region.2,
        v_h,
        d_h: 1e-3,
        ..Params::defaults(6)
    }
}

/// Runs `sim` for `t_end` (s) in 1 ms communication steps; returns the largest deviation of the
/// energy balance from its start (J) and the largest F_c seen at the communication points (N).
fn run(sim: &mut Simulation, t_end: f64) -> (f64, f64) {
    let e0 = sim.outputs().energies.balance();
    let (mut drift, mut f_c) = (0.0f64, 0.0f64);
    let steps = (t_end / 1e-3).round() as u64;
    for k in 1..=steps {
        sim.advance_to(k as f64 * 1e-3).unwrap();
        let o = sim.outputs();
        drift = drift.max((o.energies.balance() - e0).abs());
        f_c = f_c.max(o.f_c);
    }
    (drift, f_c)
}

/// The Annex A energy bound on the peak contact force, `v_H sqrt(m_H K_H)` (N).
fn bound(p: &Params) -> f64 {
    p.v_h * (p.m_h * p.k_h).sqrt()
}

#[test]
fn a_static_base_offset_moves_the_equilibrium_rigidly_and_the_reactions_are_the_static_ones() {
    let p = Params::defaults(6);
    let tip = Loads::tip(1.0, 0.05);
    let moved = Loads {
        y_base: 0.02,
        theta_base: -0.03,
        ..tip
    };
    let q0 = closed_form(&p, tip);
    let sim = Simulation::new(p.clone(), moved, 0.0).unwrap();
    let o = sim.outputs();
    // rigid motion of the small-angle model: y_l and theta_1 shift by the base, the joints
    // keep their angles. The Newton solve is converged to rounding of the ground-spring
    // forces (k_gnd_l 0.02 m = 2e4 N, so ≈ 1e-11 m) and the closed form's atan inverse.
    assert!(
        (o.y_l - (q0[0] + 0.02)).abs() < 1e-12,
        "{} vs {}",
        o.y_l,
        q0[0]
    );
    assert!((o.theta[0] - (q0[1] - 0.03)).abs() < 1e-10);
    for (i, a) in o.alpha.iter().enumerate() {
        assert!(
            (a - q0[i + 2]).abs() < 1e-10,
            "alpha[{}] {a} vs {}",
            i + 1,
            q0[i + 2]
        );
    }
    // the reactions on the robot: the weight plus T_r (down), and the bending moment at the
    // clamp (clockwise), MODEL.md's statics with i = 0
    let w = p.n as f64 * p.m * p.g + tip.t_r;
    let mb = bending_moment(&p, 0, tip);
    println!(
        "F_base {} N (static {w}), M_base {} N m (static {mb})",
        o.f_base, o.m_base
    );
    assert!(
        (o.f_base - w).abs() < 1e-6 * w,
        "F_base {} vs {w}",
        o.f_base
    );
    assert!(
        (o.m_base - mb).abs() < 1e-6 * mb,
        "M_base {} vs {mb}",
        o.m_base
    );
    // and it is an equilibrium of the integrated equations: nothing moves
    let mut sim = sim;
    sim.advance(0.01).unwrap();
    let after = sim.outputs();
    assert!((after.y_tip - o.y_tip).abs() < 1e-12 && after.v_tip.abs() < 1e-9);
}

#[test]
fn zero_base_inputs_change_nothing_and_a_moved_base_drives_the_beam() {
    let p = Params::paper_rig();
    let mut a = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let mut b = Simulation::new(p, Loads::tip(0.0, 0.0), 0.0).unwrap();
    let mut c = b.clone();
    a.advance(0.3).unwrap();
    b.advance(0.3).unwrap();
    assert!(a
        .state()
        .iter()
        .zip(b.state())
        .all(|(x, y)| x.to_bits() == y.to_bits()));
    // the robot lifts by 1 mm: the clamp follows, and pulls the beam up
    c.set_loads(Loads {
        y_base: 1e-3,
        ..Loads::default()
    });
    c.advance(0.3).unwrap();
    assert!(c.outputs().y_l > a.outputs().y_l + 5e-4);
}

#[test]
fn contact_and_end_stops_keep_the_energy_balance() {
    // Hand at 1 m/s on the default beam, then chest at 1 m/s against stops at 0.1 rad. The
    // balance E_kin + E_pot + E_diss − W_ext (contact spring and body in it) must hold to
    // integration error. Away from kinks RK4's energy error is O(h⁴) and at h = 1e-5 s far
    // below 1e-9 J (the damped paper run closes to 1e-8 J). Each step that straddles a kink
    // (contact on/off, stop on/off: the force is continuous, its slope jumps by K_H or k_stop)
    // is only locally O(h³)-accurate in position, O(h²) in velocity: an energy error of order
    // K_H v² h² ≈ 75e3 · 1 · 1e-10 ≈ 1e-5 J per crossing for the hand, times a small
    // coefficient (measured: 2.6e-8 J for the hand at 1e-5 s). The bound below is 4e-5 J, and
    // the convergence with h (at least 2× per halving: the kinks' first order at least;
    // measured ≈ 2.8×, between the kinks' order and the smooth parts' fourth) proves it is
    // integration error.
    let mut stops = with_contact(CHEST, 1.0);
    stops.alpha_stop = vec![0.1; 5];
    for (name, p, t_end) in [
        ("hand", with_contact(HAND, 1.0), 0.03),
        ("chest + stops", stops, 0.2),
    ] {
        let mut drifts = Vec::new();
        for h_int in [1e-5, 5e-6] {
            let mut sim =
                Simulation::new(Params { h_int, ..p.clone() }, Loads::default(), 0.0).unwrap();
            let (drift, _) = run(&mut sim, t_end);
            let o = sim.outputs();
            assert!(o.f_c_max > 0.5 * bound(&p) * 0.1, "{name}: no real contact");
            if p.has_stops() {
                assert!(o.alpha_max > 0.1, "{name}: the stops were not reached");
            }
            drifts.push(drift);
            println!(
                "{name}: h {h_int:e} s: drift {drift:e} J, F_c_max {} N, alpha_max {} rad, \
                 E_diss {} J",
                o.f_c_max, o.alpha_max, o.energies.dissipated
            );
        }
        assert!(
            drifts[0] <= 4e-5,
            "{name}: energy drifted by {:e} J",
            drifts[0]
        );
        assert!(
            drifts[1] <= drifts[0] / 2.0 || drifts[1] <= 1e-10,
            "{name}: drift does not converge: {drifts:?}"
        );
    }
}

#[test]
fn the_peak_contact_force_never_exceeds_the_energy_bound() {
    // The structure starts at rest in its static equilibrium, the minimum of its (convex)
    // potential — gravity on the beam included, so its weight can give the body no energy —
    // and the body carries ½ m_H v_H²; whatever the beam does, ½ F_c²/K_H ≤ ½ m_H v_H², i.e.
    // F_c ≤ v_H sqrt(m_H K_H). The tolerance is RK4's: the balance closes to ≈ 1e-5 J of the
    // ≥ 0.3 J exchanged, so F_c is bounded to well within 1e-4 relative.
    let mut cases = vec![
        with_contact(HAND, 0.5),
        with_contact(HAND, 1.0),
        with_contact(NECK, 0.8),
        with_contact(UPPER_ARM, 0.5),
    ];
    // undamped joints: nothing dissipated, the bound must still hold
    cases.push(Params {
        c0: 0.0,
        ..with_contact(HAND, 1.0)
    });
    // stops: the beam stiffens, still below the bound
    let mut stopped = with_contact(CHEST, 0.5);
    stopped.alpha_stop = vec![0.05; 5];
    cases.push(stopped);
    for p in cases {
        let b = bound(&p);
        let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
        // long enough for the body to bounce off (contact lasts a few π sqrt(m_H/K_H))
        let t_end = 0.002 + 6.0 * std::f64::consts::PI * (p.m_h / p.k_h).sqrt();
        run(&mut sim, (t_end * 1e3).ceil() * 1e-3);
        let o = sim.outputs();
        println!(
            "m_H {} kg, K_H {} N/m, v_H {} m/s, c0 {}: F_c_max {:.2} N, bound {b:.2} N, \
             ratio {:.4}, theta_max {:.3} rad",
            p.m_h,
            p.k_h,
            p.v_h,
            p.c0,
            o.f_c_max,
            o.f_c_max / b,
            o.theta_max
        );
        assert!(o.f_c_max > 0.0);
        assert!(o.f_c_max <= b * (1.0 + 1e-4), "{} > {b}", o.f_c_max);
    }
}

#[test]
fn a_rigid_link_approaches_the_bound() {
    // Huge preloads (the joints never leave their stiff zone) and stiff ground springs: the
    // body meets an almost immovable tip, so F_c_max → v sqrt(m_H K_H). The series compliance
    // of the beam and the clamp (≈ 2e-8 m/N against 1/K_H = 1.3e-5 m/N for the hand) and the
    // energy left in the link's vibration keep the ratio below 1 by ≈ 1e-3. The RK4 limit of
    // this stiff beam forces a small h_int.
    for (region, v_h) in [(HAND, 1.0), (UPPER_ARM, 0.5)] {
        let mut p = with_contact(region, v_h);
        p.m0 = vec![1e4; 5];
        p.k_gnd_l = 1e9;
        p.k_gnd_r = 1e8;
        let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
        p.h_int = step_below(limit);
        let b = bound(&p);
        let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
        let t_end = 0.002 + 1.2 * std::f64::consts::PI * (p.m_h / p.k_h).sqrt();
        sim.advance((t_end * 1e3).ceil() * 1e-3).unwrap();
        let o = sim.outputs();
        let ratio = o.f_c_max / b;
        println!(
            "rigid link, {}: h_int {:e} s, F_c_max {:.3} N, bound {b:.3} N, ratio {ratio:.5}",
            region.0, p.h_int, o.f_c_max
        );
        assert!(
            ratio <= 1.0 + 1e-6 && ratio > 0.99,
            "{}: ratio {ratio}",
            region.0
        );
    }
}

#[test]
fn end_stops_limit_the_joint_angles() {
    // The hand at 3 m/s on the default beam turns its joints far; stops at 0.05 rad hold them
    // at about alpha_stop + torque/k_stop, the torque at most the bending moment of the peak
    // contact force, F_c_max (N − i) l, largest at joint 1.
    let free = with_contact(HAND, 3.0);
    let mut stopped = free.clone();
    stopped.alpha_stop = vec![0.05; 5];
    let mut alpha_max = Vec::new();
    let mut f_c_max = 0.0;
    for p in [free, stopped.clone()] {
        let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
        run(&mut sim, 0.06);
        alpha_max.push(sim.outputs().alpha_max);
        f_c_max = sim.outputs().f_c_max;
    }
    let torque = f_c_max * 5.0 * stopped.l;
    let allowed = 0.05 + torque / stopped.k_stop;
    println!(
        "hand 3 m/s: alpha_max {:.4} rad free, {:.4} rad with stops at 0.05 rad \
         (allowed {allowed:.4}, F_c_max {f_c_max:.1} N)",
        alpha_max[0], alpha_max[1]
    );
    assert!(
        alpha_max[0] > 0.1,
        "the free beam must pass the stop angle far"
    );
    assert!(
        alpha_max[1] > 0.05 && alpha_max[1] <= allowed,
        "{alpha_max:?}"
    );
}

#[test]
fn running_maxima_and_switching_functions_follow_the_state() {
    let mut p = with_contact(HAND, 1.0);
    p.alpha_stop = vec![0.0, 0.0, 0.005, 0.0, 0.01];
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let chain = sim.chain().clone();
    assert_eq!(
        chain.switches(),
        vec![Switch::Contact, Switch::Stop(2), Switch::Stop(4)]
    );
    let mut values = Vec::new();
    let (mut seen_contact, mut seen_stop) = (false, false);
    let (mut f_c, mut theta) = (0.0f64, 0.0f64);
    for k in 1..=40 {
        sim.advance_to(k as f64 * 5e-4).unwrap();
        let o = sim.outputs();
        chain.switching_values(sim.state(), &mut values);
        // the contact switch is positive exactly while F_c > 0
        assert_eq!(values[0] > 0.0, o.f_c > 0.0);
        assert!((values[1] - (o.alpha[2].abs() - 0.005)).abs() < 1e-15);
        assert!((values[2] - (o.alpha[4].abs() - 0.01)).abs() < 1e-15);
        seen_contact |= values[0] > 0.0;
        seen_stop |= values[2] > 0.0;
        f_c = f_c.max(o.f_c);
        theta = theta.max(o.theta.iter().fold(0.0, |a: f64, t| a.max(t.abs())));
        // the running maxima cover the sampled values (they see every substep)
        assert!(o.f_c_max >= f_c && o.theta_max >= theta);
        assert!(o.y_h == sim.state()[chain.layout().y_h()]);
    }
    assert!(seen_contact && seen_stop);
}

#[test]
fn the_small_angle_error_at_the_validity_bound_is_a_few_percent() {
    // Fig. 8's error eps_rel (Section 3.2) where the largest link angle reaches the documented
    // bound: (a) every link turned by the bound, the worst case for a given max |theta|
    // ((theta − sin theta)/sin theta = 2.72 % at 0.4 rad); (b) the default beam bent statically
    // by a downward tip load (bisection on T_r) until its tip link reaches the bound.
    let bound = SMALL_ANGLE_VALIDITY;
    let mut p = Params::defaults(6);
    p.init_static = false;
    p.q_start = vec![0.0; 7];
    p.q_start[1] = -bound;
    let uniform = Simulation::new(p, Loads::default(), 0.0)
        .unwrap()
        .outputs()
        .eps_rel;
    let theta_max = |t_r: f64| {
        let o = Simulation::new(Params::defaults(6), Loads::tip(t_r, 0.0), 0.0)
            .unwrap()
            .outputs();
        let m = o.theta.iter().fold(0.0f64, |a, t| a.max(t.abs()));
        (m, o.eps_rel)
    };
    let (mut lo, mut hi) = (0.0, 50.0);
    assert!(theta_max(hi).0 > bound);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if theta_max(mid).0 > bound {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (reached, bent) = theta_max(lo);
    println!(
        "small-angle error at max |theta| = {bound} rad: {:.3} % (all links), {:.3} % \
         (static bending, T_r = {lo:.3} N, max |theta| {reached:.6})",
        100.0 * uniform.abs(),
        100.0 * bent.abs()
    );
    let exact = (bound - bound.sin()) / bound.sin();
    assert!(
        (uniform.abs() - exact).abs() < 1e-12,
        "{uniform} vs {exact}"
    );
    assert!(bent.abs() < uniform.abs() && bent.abs() > 0.005);
    assert!(uniform.abs() < 0.03, "more than a few percent");
}

#[test]
fn stops_and_contact_keep_the_default_step_stable_and_off_changes_nothing() {
    // the default h_int stays within the RK4 limit with a stop on every joint and any
    // Table A.3 region; without stops the limit is the old one, bit for bit
    let base = rk4_stability_limit(&Chain::new(&Params::defaults(6)).unwrap());
    let mut p = with_contact(CHEST, 1.0);
    p.alpha_stop = vec![0.1; 5];
    let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
    println!("RK4 limit: {base:e} s without, {limit:e} s with stops and contact");
    assert!(limit >= 1e-5 && limit <= base);
    let p = Params {
        k_stop: 1e9,
        ..Params::defaults(6)
    };
    assert_eq!(
        rk4_stability_limit(&Chain::new(&p).unwrap()).to_bits(),
        base.to_bits()
    );
}
