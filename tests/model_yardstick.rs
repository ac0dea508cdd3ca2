//! The O(N) path against an independent transcription of the same scheme in C
//! (`benches/c/yardstick.c`, built here with gcc): the two trajectories of the paper's impact
//! run, and of a 60-link beam under a tip load, agree to 1e-12 relative.

#[path = "../benches/support/yardstick.rs"]
mod yardstick;

use sstruct::integrate::{LoadedChain, Rk4};
use sstruct::model::chain::Chain;
use sstruct::model::stability::rk4_stability_limit;
use sstruct::{Loads, Params, Simulation};

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Tolerance: the C uses libm's atan, Rust its own (≤ 1 ulp apart, `model::atan`); every other
/// operation is the same, in the same order. An ulp-level change in the joint torques is not
/// amplified by this damped, non-chaotic system: changing the substep by an ulp moves the 1 s
/// impact run by ≈ 6e-15 relative. 1e-12 leaves two orders of magnitude for that.
#[test]
fn rust_and_c_trajectories_agree() {
    let Some(ys) = yardstick::Yardstick::build() else {
        eprintln!("no gcc: skipping the C yardstick comparison");
        return;
    };
    // the impact run, 1 s at 1e-5 s
    let p = Params::paper_rig();
    let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let mut xc = sim.state().to_vec();
    sim.advance_to(1.0).unwrap();
    let c = ys.chain(&p);
    assert_eq!(c.steps(&mut xc, 100_000, 1e-5, Loads::default()), 100_000);
    // the yardstick integrates the first release's state (beam, drop mass, E_diss, W_ext); the
    // body region and the running maxima after it are the Simulation's own
    let yard = sim.chain().layout().y_h();
    let d = rel_diff(&sim.state()[..yard], &xc[..yard]);
    assert!(d <= 1e-12, "impact run: Rust and C differ by {d:e}");
    // 60 links, constant 1 N tip load from the straight beam, 2000 steps
    let p = Params::defaults(60);
    let chain = Chain::new(&p).unwrap();
    let h = 0.5 * rk4_stability_limit(&chain);
    let loads = Loads::tip(1.0, 0.0);
    let sys = LoadedChain {
        chain: &chain,
        loads,
    };
    let mut rk4 = Rk4::new(chain.layout().dim());
    let mut xr = vec![0.0; chain.layout().dim()];
    let mut xc = xr.clone();
    for _ in 0..2000 {
        assert!(rk4.step(&sys, &mut xr, h));
    }
    let c = ys.chain(&p);
    assert_eq!(c.steps(&mut xc, 2000, h, loads), 2000);
    let d = rel_diff(&xr, &xc);
    assert!(d <= 1e-12, "N = 60: Rust and C differ by {d:e}");
    assert!(xr[p.n].abs() > 1e-6, "the beam must have moved");
}
