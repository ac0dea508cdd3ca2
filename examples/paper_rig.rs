//! Runs the paper's impact rig (Section 3.3) through the Rust API and prints its key figures:
//! the static state under gravity, the yield loads, and the impact run's peak cable force, tip
//! excursion, cable events, small-angle error, joint angles and energy balance.
use sstruct::model::statics::{self, yield_loads};
use sstruct::{Loads, Params, Simulation};

fn main() {
    let params = Params::paper_rig();
    let mut sim = Simulation::new(params.clone(), Loads::default(), 0.0).expect("valid rig");
    let n = params.n;
    let sag = statics::equilibrium(sim.chain(), Loads::default(), None).expect("statics");
    println!(
        "static tip height under gravity (N = {n}): {:.4e} m",
        sag.p[n]
    );
    for y in yield_loads(&params, 0.0) {
        println!(
            "joint {} yields at T_r = {:+.4} N (down), {:+.4} N (up)",
            y.joint, y.down, y.up
        );
    }
    println!(
        "RK4 stability limit {:.4e} s (h_int = {:e} s)",
        sstruct::model::stability::rk4_stability_limit(sim.chain()),
        params.h_int
    );
    // sample every integration step (1e-5 s) so that the events are resolved to a step
    let h = params.h_int;
    let (mut peak, mut t_peak, mut y_min, mut t_min) = (0.0f64, 0.0, f64::INFINITY, 0.0);
    let (mut max_eps, mut max_alpha) = (0.0f64, 0.0f64);
    let mut taut = false;
    let mut events = Vec::new();
    let e0 = sim.outputs().energies.balance();
    let mut drift = 0.0f64;
    let steps = (1.0 / h).round() as u32;
    for k in 1..=steps {
        sim.advance_to(f64::from(k) * h).expect("stable");
        let o = sim.outputs();
        if o.f_d > peak {
            peak = o.f_d;
            t_peak = sim.time();
        }
        if o.y_tip < y_min {
            y_min = o.y_tip;
            t_min = sim.time();
        }
        max_eps = max_eps.max(o.eps_rel.abs());
        max_alpha = o.alpha.iter().fold(max_alpha, |a, b| a.max(b.abs()));
        let now = o.f_d > 0.0;
        if now != taut {
            events.push(format!(
                "{} at t = {:.5} s",
                if now { "taut" } else { "slack" },
                sim.time()
            ));
            taut = now;
        }
        drift = drift.max((o.energies.balance() - e0).abs());
    }
    let e = sim.outputs().energies;
    println!("peak F_d = {peak:.4} N at t = {t_peak:.5} s");
    println!("min y_tip = {y_min:.5} m at t = {t_min:.5} s");
    println!(
        "max |eps_n,rel| = {:.3} %, max |alpha| = {max_alpha:.4} rad",
        100.0 * max_eps
    );
    println!("cable: {}", events.join(", "));
    println!(
        "energy: dissipated {:.5} J by t = 1 s; balance drift {drift:.2e} J",
        e.dissipated
    );
}
