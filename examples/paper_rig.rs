//! Runs the paper's impact rig (Section 3.3) through the Rust API and prints its key figures.
use sstruct::{Loads, Params, Simulation};

fn main() {
    let mut sim = Simulation::new(Params::paper_rig(), Loads::default(), 0.0).expect("valid rig");
    let h = 1e-4;
    let (mut peak, mut t_peak, mut y_min) = (0.0f64, 0.0, f64::INFINITY);
    let (mut max_eps, mut max_alpha) = (0.0f64, 0.0f64);
    let mut taut = false;
    let mut events = Vec::new();
    let e0 = sim.outputs().energies.balance();
    let mut drift = 0.0f64;
    for k in 1..=10_000 {
        sim.advance_to(k as f64 * h).expect("stable");
        let o = sim.outputs();
        if o.f_d > peak {
            peak = o.f_d;
            t_peak = sim.time();
        }
        y_min = y_min.min(o.y_tip);
        max_eps = max_eps.max(o.eps_rel.abs());
        max_alpha = o.alpha.iter().fold(max_alpha, |a, b| a.max(b.abs()));
        let now = o.f_d > 0.0;
        if now != taut {
            events.push((sim.time(), now));
            taut = now;
        }
        drift = drift.max((o.energies.balance() - e0).abs());
    }
    println!("peak F_d = {peak:.4} N at t = {t_peak:.4} s; min y_tip = {y_min:.5} m");
    println!(
        "max eps_rel = {:.3} %, max |alpha| = {max_alpha:.4} rad",
        100.0 * max_eps
    );
    println!("cable events (t, taut): {events:?}");
    println!("energy drift = {drift:e} J");
}
