//! The reference for the Model Exchange importers (`tests/fmi_exchange.rs` in Rust,
//! `examples/c/me_importer.c` in `tests/c_fmi.rs`): the paper's rig in the located Rust core.

use sstruct::{Loads, Params, Simulation};

/// The rig (impactor on, N = 6) in the Rust core with its switches located, `y_tip` compared
/// with an importer's `(t, y_tip)` samples (times increasing from 0): the largest difference
/// (m) and the number of switches the core located.
pub fn difference_to_located_core(samples: &[(f64, f64)]) -> (f64, u64) {
    let p = Params {
        impactor: true,
        locate_events: true,
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let mut worst: f64 = 0.0;
    for &(t, y) in samples {
        if t > 0.0 {
            sim.advance_to(t).unwrap();
        }
        worst = worst.max((sim.state()[6] - y).abs());
    }
    (worst, sim.located_events())
}

/// The rig's switches in the located core over `0 ..= t_end` (s): the instants at which its
/// count of located events steps up, each bracketed on a 1e-5 s grid (the switches are at
/// least 1.3 ms apart) and bisected on clones of the simulation to 1e-11 s.
pub fn located_switch_times(t_end: f64) -> Vec<f64> {
    const GRID: f64 = 1e-5;
    let p = Params {
        impactor: true,
        locate_events: true,
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let mut times = Vec::new();
    let steps = (t_end / GRID).round() as u64;
    for k in 1..=steps {
        let (t0, t1) = ((k - 1) as f64 * GRID, k as f64 * GRID);
        let before = sim.located_events();
        let mut next = sim.clone();
        next.advance_to(t1).unwrap();
        if next.located_events() > before {
            let (mut lo, mut hi) = (t0, t1);
            while hi - lo > 1e-11 {
                let mid = 0.5 * (lo + hi);
                let mut probe = sim.clone();
                probe.advance_to(mid).unwrap();
                if probe.located_events() > before {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            times.push(hi);
        }
        sim = next;
    }
    times
}
